"""Eigen-analysis of the spinning beam: the quadratic eigenproblem (M s^2 + C s + K) x = 0 of eq. (13) with
the gyroscopic and spin matrices, in state-space form, in the rotating (body) frame.

For each mode: ``frequency_hz`` = |Im s| / (2 pi) (rotating frame), ``growth_rate_1_s`` = Re s, ``stable``
(Re s <= 0 to round-off), ``type`` by the kinetic-energy share of the DOF groups ('lateral', 'transverse',
'bending' for a circular whirl with both, 'torsion', 'extension') and ``whirl``: the sense of the tip orbit
in the *inertial* frame relative to the spin ('forward': the orbit turns with the spin; 'backward';
'none' for modes without bending). In the rotating frame an axisymmetric beam's bending frequency omega_n
splits into |omega_n - Omega| (the forward whirl, zero at the critical speed Omega = omega_n) and
omega_n + Omega (the backward whirl) (structure-notes §4.3).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla

GROUPS = {"extension": (0,), "lateral": (1, 3), "transverse": (2, 4), "torsion": (5, 6)}


def spinning_modes(model, count: int) -> list[dict]:  # noqa: ANN001 - BeamModel
    n = model.n_free
    M, C, K = model.M, model.C, model.K
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    s, vecs = sla.eig(A, B)
    finite = np.isfinite(s)
    s, vecs = s[finite], vecs[:n, finite]
    scale = np.max(np.abs(s)) if s.size else 1.0
    tol = 1e-9 * scale
    keep = (s.imag > tol) | ((np.abs(s.imag) <= tol) & (s.real >= -tol))
    s, vecs = s[keep], vecs[:, keep]
    order = np.lexsort((-s.real, np.abs(s.imag)))
    s, vecs = s[order][:count], vecs[:, order][:, :count]
    field = model.dof_field
    iv, iw = model._tip_index["tip_V"], model._tip_index["tip_W"]
    out = []
    for k in range(s.size):
        x = vecs[:, k]
        share = {}
        for name, fields in GROUPS.items():
            sel = np.isin(field, fields)
            share[name] = float(np.real(np.conj(x[sel]) @ (M[np.ix_(sel, sel)] @ x[sel])))
        total = sum(share.values()) or 1.0
        share = {k2: v / total for k2, v in share.items()}
        bend = share["lateral"] + share["transverse"]
        if bend >= 0.5 and min(share["lateral"], share["transverse"]) > 0.3 * bend:
            mtype = "bending"
        else:
            mtype = max(share, key=share.get)
        xv, xw = x[iv], x[iw]
        orbit = float(np.imag(np.conj(xv) * xw))
        amp = float(abs(xv) ** 2 + abs(xw) ** 2)
        omega_r = float(abs(s[k].imag))
        whirl = "none"
        if bend >= 0.5 and amp > 0 and abs(orbit) > 1e-6 * amp and omega_r > 0:
            body_rate = -math.copysign(omega_r, orbit)  # signed orbit rate in the body frame, + = from Y to Z
            inertial = body_rate + model.Omega
            whirl = "forward" if inertial * math.copysign(1.0, model.Omega) > 0 else "backward"
        out.append({
            "frequency_hz": omega_r / (2 * math.pi),
            "omega_rad_s": omega_r,
            "growth_rate_1_s": float(s[k].real),
            "stable": bool(s[k].real <= max(tol, 1e-12)),
            "type": mtype,
            "whirl": whirl,
            "energy_share": share,
        })
    return out


def spin_sweep(params, section, spin_rates: np.ndarray, count: int, n_basis: int = 40) -> np.ndarray:  # noqa: ANN001
    """Rotating-frame frequencies (rad/s, shape (len(spin_rates), count)) for a sweep of spin rates, by a
    Galerkin projection of eq. (13) on the lowest ``n_basis`` non-rotating modes (M-orthonormal):
    (I s^2 + (Phi^T C Phi + Omega Phi^T G_1 Phi) s + diag(omega^2) + Omega^2 Phi^T K_1 Phi) y = 0.
    Used for the frequency-versus-spin-rate plot (Ko & Kim Fig. 4); ``spinning_modes`` solves the full
    problem for one spin rate."""
    import dataclasses

    from .model import BeamModel

    ref = BeamModel(dataclasses.replace(params, Omega=1.0, inertial_damping=False), section=section)
    omega, phi = ref.eigensolution(min(n_basis, int(ref._massive.sum())))
    g1 = phi.T @ ref.G_spin @ phi
    k1 = phi.T @ ref.K_spin @ phi
    cd = phi.T @ ref.C_D @ phi
    m = omega.size
    out = np.zeros((len(spin_rates), count))
    for i, om in enumerate(spin_rates):
        A = np.block([[np.zeros((m, m)), np.eye(m)],
                      [-(np.diag(omega**2) + om**2 * k1), -(cd + om * g1)]])
        s = np.linalg.eigvals(A)
        w = np.sort(np.abs(s[s.imag >= -1e-12 * np.max(np.abs(s))].imag))
        out[i, :] = w[:count]
    return out
