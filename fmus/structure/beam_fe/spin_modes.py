"""Eigen-analysis of the spinning beam: the quadratic eigenproblem (M s^2 + C s + K) x = 0 of eq. (13) with
the gyroscopic and spin matrices, in state-space form, in the rotating (body) frame.

For each mode: ``frequency_hz`` = |Im s| / (2 pi) (rotating frame), ``growth_rate_1_s`` = Re s, ``stable``
(Re s <= 0 to round-off), ``type`` by the kinetic-energy share of the DOF groups of ``modal.MODE_TYPES``
('lateral', 'transverse', 'bending' for a circular whirl with both, 'torsion', 'extension') and ``whirl``: the
sense of the tip orbit in the *inertial* frame relative to the spin ('forward': the orbit turns with the spin;
'backward'; 'none' for modes without bending). In the rotating frame an axisymmetric beam's bending frequency
omega_n splits into |omega_n - Omega| (the forward whirl, zero at the critical speed Omega = omega_n) and
omega_n + Omega (the backward whirl) (docs/theory.md §S6).

The functions work on arrays and on the public attributes of a spinning system (:class:`GyroscopicSystem`,
which :class:`~.model.BeamModel` satisfies); this module does not import the model.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from .modal import FIELD_GROUP, MODE_TYPES, Mode
from .section import FloatArray, IntArray


class GyroscopicSystem(Protocol):
    """What :func:`spinning_modes` reads of a spinning model (``BeamModel`` with Omega != 0): the matrices of
    ``M U'' + C U' + K U = F`` on the free DOFs, their field indices, the free-DOF index of the tip
    displacements ``tip_V`` and ``tip_W`` and the spin rate (rad/s)."""

    @property
    def n_free(self) -> int: ...
    @property
    def M(self) -> FloatArray: ...
    @property
    def C(self) -> FloatArray: ...
    @property
    def K(self) -> FloatArray: ...
    @property
    def dof_field(self) -> IntArray: ...
    @property
    def tip_index(self) -> dict[str, int]: ...
    @property
    def Omega(self) -> float: ...


def spinning_modes(model: GyroscopicSystem, count: int) -> list[Mode]:
    """Lowest ``count`` modes of the rotating-frame quadratic eigenproblem of ``model`` (Omega != 0)."""
    n = model.n_free
    M, C, K = model.M, model.C, model.K
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    s: npt.NDArray[np.complex128]
    vecs: npt.NDArray[np.complex128]
    s, vecs = sla.eig(A, B)
    finite = np.isfinite(s)
    s, vecs = s[finite], vecs[:n, finite]
    scale = np.max(np.abs(s)) if s.size else 1.0
    tol = 1e-9 * scale
    keep = (s.imag > tol) | ((np.abs(s.imag) <= tol) & (s.real >= -tol))
    s, vecs = s[keep], vecs[:, keep]
    order = np.lexsort((-s.real, np.abs(s.imag)))
    s, vecs = s[order][:count], vecs[:, order][:, :count]
    groups = FIELD_GROUP[model.dof_field]
    iv, iw = model.tip_index["tip_V"], model.tip_index["tip_W"]
    out: list[Mode] = []
    for k in range(s.size):
        x = vecs[:, k]
        share: dict[str, float] = {}
        for g, name in enumerate(MODE_TYPES):
            sel = groups == g
            share[name] = float(np.real(np.conj(x[sel]) @ (M[np.ix_(sel, sel)] @ x[sel])))
        total = sum(share.values()) or 1.0
        share = {k2: v / total for k2, v in share.items()}
        bend = share["lateral"] + share["transverse"]
        if bend >= 0.5 and min(share["lateral"], share["transverse"]) > 0.3 * bend:
            mtype = "bending"
        else:
            mtype = max(share, key=lambda name: share[name])
        xv, xw = x[iv], x[iw]
        orbit = float(np.imag(np.conj(xv) * xw))
        amp = float(abs(xv) ** 2 + abs(xw) ** 2)
        omega_r = float(abs(s[k].imag))
        whirl = "none"
        if bend >= 0.5 and amp > 0 and abs(orbit) > 1e-6 * amp and omega_r > 0:
            body_rate = -math.copysign(omega_r, orbit)  # signed orbit rate in the body frame, + = from Y to Z
            inertial = body_rate + model.Omega
            whirl = "forward" if inertial * math.copysign(1.0, model.Omega) > 0 else "backward"
        out.append(
            {
                "frequency_hz": omega_r / (2 * math.pi),
                "omega_rad_s": omega_r,
                "growth_rate_1_s": float(s[k].real),
                "stable": bool(s[k].real <= max(tol, 1e-12)),
                "type": mtype,
                "whirl": whirl,
                "energy_share": share,
            }
        )
    return out


def projected_spin_frequencies(
    omega: FloatArray,
    damping: FloatArray,
    gyroscopic: FloatArray,
    spin_stiffness: FloatArray,
    spin_rates: npt.ArrayLike,
    count: int,
) -> FloatArray:
    """Rotating-frame frequencies (rad/s, shape (len(spin_rates), count)) of eq. (13) projected on ``m``
    M-orthonormal non-rotating modes with the natural frequencies ``omega`` (m,) and the projected
    ``damping`` = Phi^T C_D Phi, ``gyroscopic`` = Phi^T G_1 Phi and ``spin_stiffness`` = Phi^T K_1 Phi (m, m):
    (I s^2 + (Phi^T C_D Phi + Omega Phi^T G_1 Phi) s + diag(omega^2) + Omega^2 Phi^T K_1 Phi) y = 0."""
    m = omega.size
    rates = np.atleast_1d(np.asarray(spin_rates, dtype=float))
    out = np.zeros((rates.size, count))
    for i, om in enumerate(rates):
        A = np.block(
            [
                [np.zeros((m, m)), np.eye(m)],
                [-(np.diag(omega**2) + om**2 * spin_stiffness), -(damping + om * gyroscopic)],
            ]
        )
        s = np.linalg.eigvals(A)
        w = np.sort(np.abs(s[s.imag >= -1e-12 * np.max(np.abs(s))].imag))
        out[i, :] = w[:count]
    return out
