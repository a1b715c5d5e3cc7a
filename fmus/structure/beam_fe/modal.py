"""Eigen-analysis, mode classification and modal damping.

Free vibration of the semi-discrete system (Ko & Kim eq. (13), non-spinning): ``K phi = omega^2 M phi`` with
mass-normalized eigenvectors (``Phi^T M Phi = I``). DOFs without mass (rotations when the rotary inertia is
switched off) are statically condensed: ``K_c = K_mm - K_ms K_ss^-1 K_sm``, ``phi_s = -K_ss^-1 K_sm phi_m``.

Modes are classified by the kinetic-energy share ``e_g = phi_g . (M phi)_g`` of the DOF groups
(extension: u; lateral: V, psi_V; transverse: W, psi_W; torsion: phi, theta_w); the shares sum to 1. The isotropic
tube has degenerate lateral/transverse pairs: inside each cluster of relatively equal eigenvalues the
eigenvectors are rotated (mass-orthogonally) to diagonalize the lateral-group mass, so each member of a pair
is pure V or pure W bending before it is classified.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

#: the DOF groups by which modes are classified (also those of the spinning modes, ``spin_modes``)
MODE_TYPES: tuple[str, ...] = ("extension", "lateral", "transverse", "torsion")
#: the mode-group map: DOF field index (u, V, W, psi_V, psi_W, phi, theta_w) -> group index in MODE_TYPES
FIELD_GROUP = np.array([0, 1, 2, 1, 2, 3, 3])


def eigensolve(K: np.ndarray, M: np.ndarray, n_modes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` (all if None) eigenpairs: ``omega`` (rad/s, ascending), mass-normalized ``Phi``."""
    n = K.shape[0]
    massive = np.any(M != 0.0, axis=1)
    if massive.all():
        kc, mc, x = K, M, None
    else:
        s, m = ~massive, massive
        ksm = K[np.ix_(s, m)]
        x = sla.cho_solve(sla.cho_factor(K[np.ix_(s, s)]), ksm)
        kc = K[np.ix_(m, m)] - ksm.T @ x
        kc = 0.5 * (kc + kc.T)
        mc = M[np.ix_(m, m)]
    nm = kc.shape[0]
    k = nm if n_modes is None else max(1, min(int(n_modes), nm))
    lam = None
    if k < nm:
        # The lowest k as the largest k of the inverse problem M phi = mu K phi (mu = 1/omega^2). A dense
        # symmetric eigensolver finds every eigenvalue to an absolute error ~ eps * (largest eigenvalue) (the
        # reduction to tridiagonal form and the bisection of the subset driver alike); for K phi = lam M phi
        # that is eps * omega_max^2, and the beam is stiff (omega_max^2 / omega_1^2 ~ 1e11 for the HST boom:
        # shear and rotary-inertia DOFs), so omega_1 came out with a relative error up to ~1e-5 that changed
        # with the BLAS kernels, the thread count and k. In the inverse problem the wanted eigenvalues are the
        # largest, mu_1 = 1/omega_1^2 sets the error scale, and omega_1 agrees to ~1e-9 across those (omega_k
        # to ~ eps omega_k^2 / omega_1^2). The full spectrum (k = nm, e.g. for modal damping) needs the top
        # of it as accurately as the bottom and stays with the direct problem.
        try:
            mu, vec = sla.eigh(mc, kc, subset_by_index=[nm - k, nm - 1])
        except np.linalg.LinAlgError:  # K not positive definite: keep the direct problem
            mu = None
        if mu is not None and mu[0] > 0.0:
            mu, vec = mu[::-1], vec[:, ::-1]
            lam = 1.0 / mu
            vec = vec / np.sqrt(np.einsum("ij,ij->j", vec, mc @ vec))  # eigh gives vec^T K vec = 1
    if lam is None:
        lam, vec = sla.eigh(kc, mc, subset_by_index=None if k == nm else [0, k - 1])
    if x is None:
        phi = vec
    else:
        phi = np.zeros((n, k))
        phi[massive] = vec
        phi[~massive] = -x @ vec
    omega = np.sqrt(np.clip(lam, 0.0, None))
    return omega, phi


def modal_damping_matrix(M: np.ndarray, omega: np.ndarray, phi: np.ndarray, zeta: float) -> np.ndarray:
    """Modal damping ``C = M Phi diag(2 zeta omega_i) Phi^T M`` (dense, symmetric).

    With mass-normalized ``Phi`` of *all* modes of the constrained system,
    ``Phi^T C Phi = diag(2 zeta omega)``: every mode gets the damping ratio ``zeta``.
    ``zeta = 0`` gives ``C = 0``.
    """
    n = M.shape[0]
    if zeta == 0.0:
        return np.zeros((n, n))
    mphi = M @ phi
    c = (mphi * (2.0 * zeta * omega)) @ mphi.T
    return 0.5 * (c + c.T)


def group_energy_shares(M: np.ndarray, phi: np.ndarray, dof_field: np.ndarray) -> np.ndarray:
    """Kinetic-energy share of each group in MODE_TYPES for each mode: (n_modes, 4)."""
    mphi = M @ phi
    dens = phi * mphi  # (n, k)
    groups = FIELD_GROUP[dof_field]
    shares = np.zeros((phi.shape[1], len(MODE_TYPES)))
    for g in range(len(MODE_TYPES)):
        shares[:, g] = dens[groups == g].sum(axis=0)
    total = shares.sum(axis=1, keepdims=True)
    return shares / np.where(total > 0.0, total, 1.0)


def separate_degenerate(M: np.ndarray, omega: np.ndarray, phi: np.ndarray, dof_field: np.ndarray,
                        rtol: float = 1e-6) -> np.ndarray:
    """Rotate eigenvectors inside clusters of equal ``omega^2`` to diagonalize the lateral-group mass.

    Returns a new ``Phi`` (still mass-orthonormal); in each cluster the most lateral vector comes first and
    every vector has its largest-magnitude component positive.
    """
    phi = phi.copy()
    lam = omega**2
    lat = FIELD_GROUP[dof_field] == 1
    m_lat = M[np.ix_(lat, lat)]
    k = lam.size
    i = 0
    while i < k:
        j = i + 1
        while j < k and (lam[j] - lam[j - 1]) <= rtol * max(abs(lam[j]), 1e-300):
            j += 1
        if j - i > 1:
            pc = phi[:, i:j]
            q = pc[lat].T @ m_lat @ pc[lat]
            _, z = np.linalg.eigh(0.5 * (q + q.T))
            phi[:, i:j] = pc @ z[:, ::-1]
        i = j
    idx = np.argmax(np.abs(phi), axis=0)
    signs = np.sign(phi[idx, np.arange(k)])
    phi *= np.where(signs == 0.0, 1.0, signs)
    return phi


def classify(shares: np.ndarray) -> list[str]:
    """Mode type = group with the largest kinetic-energy share."""
    return [MODE_TYPES[int(g)] for g in np.argmax(shares, axis=1)]


def modes(model, count: int) -> list[dict]:
    """Lowest ``count`` modes of a :class:`~.model.BeamModel` as dicts.

    Keys: ``frequency_hz``, ``omega_rad_s``, ``type`` (one of MODE_TYPES) and ``energy_share`` (dict type ->
    kinetic-energy share).
    """
    data = model.mode_shapes(count)
    out = []
    for i in range(len(data["types"])):
        out.append({
            "frequency_hz": float(data["frequency_hz"][i]),
            "omega_rad_s": float(data["omega_rad_s"][i]),
            "type": data["types"][i],
            "energy_share": {t: float(data["energy_share"][i, g]) for g, t in enumerate(MODE_TYPES)},
        })
    return out
