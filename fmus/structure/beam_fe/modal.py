"""Eigen-analysis, mode classification and modal damping.

Free vibration of the semi-discrete system (Ko & Kim eq. (13), non-spinning): ``K phi = omega^2 M phi`` with
mass-normalized eigenvectors (``Phi^T M Phi = I``). A few of many modes come from a subspace iteration on the
inverse problem with a banded Cholesky factor of K (:func:`subspace_eigensolve`), the full spectrum from a
dense solver. DOFs without mass (rotations when the rotary inertia is switched off) follow statically: the
solves ``K z = M x`` give them directly; the dense solver condenses them, ``K_c = K_mm - K_ms K_ss^-1 K_sm``,
``phi_s = -K_ss^-1 K_sm phi_m``.

Modes are classified by the kinetic-energy share ``e_g = phi_g . (M phi)_g`` of the DOF groups
(extension: u; lateral: V, psi_V; transverse: W, psi_W; torsion: phi, theta_w); the shares sum to 1. The isotropic
tube has degenerate lateral/transverse pairs: inside each cluster of relatively equal eigenvalues the
eigenvectors are rotated (mass-orthogonally) to diagonalize the lateral-group mass, so each member of a pair
is pure V or pure W bending before it is classified.
"""

from __future__ import annotations

from typing import Protocol, TypedDict

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack

from .section import FloatArray, IntArray

#: the DOF groups by which modes are classified (also those of the spinning modes, ``spin_modes``)
MODE_TYPES: tuple[str, ...] = ("extension", "lateral", "transverse", "torsion")
#: the mode-group map: DOF field index (u, V, W, psi_V, psi_W, phi, theta_w) -> group index in MODE_TYPES
FIELD_GROUP: IntArray = np.array([0, 1, 2, 1, 2, 3, 3], dtype=np.intp)


class ClassifiedMode(TypedDict):
    """One mode of :func:`modes`: natural frequency, type (one of MODE_TYPES, or 'bending' for a spinning
    beam's circular whirl) and the kinetic-energy share of every group."""

    frequency_hz: float
    omega_rad_s: float
    type: str
    energy_share: dict[str, float]


class Mode(ClassifiedMode):
    """One mode of ``BeamModel.modes``: with the sense of the tip's whirl ('forward', 'backward' or 'none'),
    the growth rate Re s (1/s) and whether it is stable."""

    whirl: str
    stable: bool
    growth_rate_1_s: float


class ModeShapes(TypedDict):
    """The lowest modes with their shapes (``BeamModel.mode_shapes``): frequencies, mass-normalized shapes
    (n_free x count), energy shares (count x 4 over ``type_names`` = MODE_TYPES) and the types."""

    frequency_hz: FloatArray
    omega_rad_s: FloatArray
    shapes: FloatArray
    energy_share: FloatArray
    types: list[str]
    type_names: tuple[str, ...]


class HasModeShapes(Protocol):
    """What :func:`modes` needs of a model (``BeamModel`` has it)."""

    def mode_shapes(self, count: int, rtol: float = ...) -> ModeShapes: ...


#: subspace iteration: converged when every wanted Ritz pair has ||K^-1 M x_j - mu_j x_j||_M <= SUBSPACE_RTOL
#: mu_j + SUBSPACE_ATOL mu_1 (relative to its own mu_j, with a floor at the error scale of the largest: the
#: round-off of the solve), or within SUBSPACE_STALL of that and no longer shrinking (by 10 % an iteration)
SUBSPACE_RTOL = 1e-12
SUBSPACE_ATOL = 8.0 * float(np.finfo(float).eps)
SUBSPACE_STALL = 1e3
#: iterations before the subspace iteration gives up (then the dense solver answers)
SUBSPACE_MAX_ITERATIONS = 60


def _band_cholesky(a: FloatArray) -> FloatArray | None:
    """Banded Cholesky factor of the symmetric ``a`` (LAPACK dpbtrf, upper band storage), or None when the
    non-zero pattern is not narrow (bandwidth kd with 4 (2 kd + 1) > n) or ``a`` is not positive definite."""
    n = a.shape[0]
    rows, cols = np.nonzero(a)
    kd = int(np.max(np.abs(rows - cols), initial=0))
    if 4 * (2 * kd + 1) > n:
        return None
    up = rows <= cols
    ab = np.zeros((kd + 1, n))
    ab[kd + rows[up] - cols[up], cols[up]] = a[rows[up], cols[up]]
    factor: FloatArray
    factor, info = lapack.dpbtrf(ab)
    return factor if info == 0 else None


def subspace_eigensolve(K: FloatArray, M: FloatArray, n_modes: int) -> tuple[FloatArray, FloatArray] | None:
    """Lowest ``n_modes`` eigenpairs by subspace iteration on the inverse problem, or None where it does not
    apply (K not banded or not positive definite, a subspace of more than half the modes, no convergence).

    Iterates on ``p = max(2 k, k + 8)`` vectors X (Bathe, *Finite Element Procedures*, §11.6): ``Z = K^-1 M X``
    (one banded Cholesky solve), the Rayleigh-Ritz step for the operator K^-1 M on span(X) in the M inner
    product, ``X^T M Z c = mu X^T M X c``, gives Ritz pairs (mu, X c) and with ``Z c`` their residuals
    ``K^-1 M x - mu x`` for free; ``Z c`` is the next X. The stiffness enters only through the solve, never
    through a product with the shear-stiff K (whose rounding would cost ~1e-8 of the frequencies), and the
    reduced matrix ~ diag(mu) is solved with the well-conditioned X^T M X as metric: like the dense inverse
    problem it finds omega_k to ~ eps omega_k^2 / omega_1^2 (mu_1 = 1/omega_1^2 sets the error scale), with
    M-orthonormal vectors; the pairs of an isotropic tube stay equal. Converged when the residual
    ||K^-1 M x_j - mu_j x_j||_M of every wanted pair is below ``SUBSPACE_RTOL`` mu_j + ``SUBSPACE_ATOL`` mu_1,
    or near that and no longer shrinking (the round-off floor of the solve). Massless DOFs need no
    condensation: ``K Z = M X`` has zero right-hand sides there and Z carries their static response.

    Cost: a banded factorization, then per iteration one banded solve with p right-hand sides, sparse
    products and a p x p eigenproblem; the dense solver's reduction of the whole n x n pencil (thousands of
    small, threaded BLAS calls) is avoided. Deterministic: the start vectors come from a fixed seed.
    """
    n = K.shape[0]
    nm = int(np.count_nonzero(np.any(M != 0.0, axis=1)))
    k = int(n_modes)
    p = min(max(2 * k, k + 8), nm)
    if not 0 < k < nm or 2 * p > nm:
        return None
    factor = _band_cholesky(K)
    if factor is None:
        return None
    m_op = sp.csr_array(M)
    x = np.random.default_rng(0).standard_normal((n, p))
    previous = np.inf
    for _ in range(SUBSPACE_MAX_ITERATIONS):
        mx: FloatArray = m_op @ x
        z: FloatArray
        z, info = lapack.dpbtrs(factor, mx)
        if info != 0:
            return None
        gram = x.T @ mx
        h = z.T @ mx  # X^T M K^-1 M X
        mu: FloatArray
        c: FloatArray
        try:
            mu, c = sla.eigh(0.5 * (h + h.T), 0.5 * (gram + gram.T))
        except np.linalg.LinAlgError:
            return None
        if not mu[0] > 0.0:
            return None
        mu, c = mu[::-1], c[:, ::-1]
        x, z = x @ c, z @ c  # M-orthonormal Ritz vectors and K^-1 M of them
        r = z[:, :k] - x[:, :k] * mu[:k]
        res: FloatArray = np.sqrt(np.einsum("ij,ij->j", r, m_op @ r))
        err = float(np.max(res / (SUBSPACE_RTOL * mu[:k] + SUBSPACE_ATOL * mu[0])))
        if err <= 1.0 or (err <= SUBSPACE_STALL and err > 0.9 * previous):
            return np.sqrt(1.0 / mu[:k]), x[:, :k]
        previous = err
        x = z / mu  # the next subspace, columns of M-norm ~1
    return None


def eigensolve(K: FloatArray, M: FloatArray, n_modes: int | None = None) -> tuple[FloatArray, FloatArray]:
    """Lowest ``n_modes`` (all if None) eigenpairs: ``omega`` (rad/s, ascending), mass-normalized ``Phi``.

    A few of many modes come from :func:`subspace_eigensolve`; the full spectrum, or when that does not apply,
    from the dense solver below.
    """
    n = K.shape[0]
    if n_modes is not None:
        found = subspace_eigensolve(K, M, max(1, int(n_modes)))
        if found is not None:
            return found
    massive = np.any(M != 0.0, axis=1)
    x: FloatArray | None = None
    if massive.all():
        kc, mc = K, M
    else:
        s, m = ~massive, massive
        ksm = K[np.ix_(s, m)]
        x = sla.cho_solve(sla.cho_factor(K[np.ix_(s, s)]), ksm)
        kc = K[np.ix_(m, m)] - ksm.T @ x
        kc = 0.5 * (kc + kc.T)
        mc = M[np.ix_(m, m)]
    nm = kc.shape[0]
    k = nm if n_modes is None else max(1, min(int(n_modes), nm))
    lam: FloatArray | None = None
    vec: FloatArray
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
        mu: FloatArray | None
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


def modal_damping_matrix(M: FloatArray, omega: FloatArray, phi: FloatArray, zeta: float) -> FloatArray:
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


def group_energy_shares(M: FloatArray, phi: FloatArray, dof_field: IntArray) -> FloatArray:
    """Kinetic-energy share of each group in MODE_TYPES for each mode: (n_modes, 4)."""
    mphi = M @ phi
    dens = phi * mphi  # (n, k)
    groups = FIELD_GROUP[dof_field]
    shares = np.zeros((phi.shape[1], len(MODE_TYPES)))
    for g in range(len(MODE_TYPES)):
        shares[:, g] = dens[groups == g].sum(axis=0)
    total = shares.sum(axis=1, keepdims=True)
    normalized: FloatArray = shares / np.where(total > 0.0, total, 1.0)
    return normalized


def separate_degenerate(
    M: FloatArray, omega: FloatArray, phi: FloatArray, dof_field: IntArray, rtol: float = 1e-6
) -> FloatArray:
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


def classify(shares: FloatArray) -> list[str]:
    """Mode type = group with the largest kinetic-energy share."""
    return [MODE_TYPES[int(g)] for g in np.argmax(shares, axis=1)]


def modes(model: HasModeShapes, count: int) -> list[ClassifiedMode]:
    """Lowest ``count`` modes of a :class:`~.model.BeamModel` as dicts.

    Keys: ``frequency_hz``, ``omega_rad_s``, ``type`` (one of MODE_TYPES) and ``energy_share`` (dict type ->
    kinetic-energy share).
    """
    data = model.mode_shapes(count)
    out: list[ClassifiedMode] = []
    for i in range(len(data["types"])):
        out.append(
            {
                "frequency_hz": float(data["frequency_hz"][i]),
                "omega_rad_s": float(data["omega_rad_s"][i]),
                "type": data["types"][i],
                "energy_share": {t: float(data["energy_share"][i, g]) for g, t in enumerate(MODE_TYPES)},
            }
        )
    return out
