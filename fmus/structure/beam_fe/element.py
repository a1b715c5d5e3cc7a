"""3-node quadratic (Lagrange) shear-deformable beam element, vectorized over elements.

Element DOFs: 3 nodes (left, mid, right) x 6 fields ``[u, V, W, psi_V, psi_W, phi]``, local index ``6 a + f``.
All six fields use the quadratic Lagrange functions on xi in [-1, 1] (x = x_c + xi l_e / 2, J = l_e / 2)::

    N_1 = xi (xi - 1) / 2,   N_2 = 1 - xi^2,   N_3 = xi (xi + 1) / 2.

Generalized strains eps = B q (``STRAIN_NAMES``)::

    eps = [u', V' - psi_V, W' - psi_W, phi', psi_V', psi_W'].

Element matrices from the discretized Hamilton principle (Ko & Kim eq. (11) with the energy of eq. (6)),
giving the semi-discrete equation of motion (Ko & Kim eq. (13), non-spinning)::

    K_e = int B^T A B dx       (uniform 2-point Gauss: reduced, shear-locking free, no spurious modes)
    M_e = int N^T M_s N dx     (3-point Gauss: exact for quadratic fields)
    f_e = int B^T sigma_T dx   (3-point Gauss; sigma_T = [N_T, 0, 0, 0, -M_T_V, -M_T_W], linear in x)

A is the section stiffness (:class:`~.section.CrossSection`), M_s its inertia matrix. The 2-point rule
integrates the bending (kappa^2, quadratic) and axial/torsion terms exactly and under-integrates only the
transverse-shear term, whose rank then matches the bending deformation modes (the classical locking-free
quadratic Timoshenko element; cf. the reduced-integration C0 element of Librescu-type FE codes, notes §4.4b).
"""

from __future__ import annotations

import numpy as np

N_NODES = 3
N_FIELDS = 6
N_EDOF = N_NODES * N_FIELDS

# strain k is d/dx of field DERIV_FIELD[k]
DERIV_FIELD = (0, 1, 2, 5, 3, 4)
# strain k (gamma_V, gamma_W) has a  -N * field  term
SHEAR_TERMS = ((1, 3), (2, 4))
# thermal resultants [N_T, M_T_V, M_T_W] -> sigma_T (6)
THERMAL_MAP = np.zeros((6, 3))
THERMAL_MAP[0, 0] = 1.0
THERMAL_MAP[4, 1] = -1.0
THERMAL_MAP[5, 2] = -1.0


_GAUSS_EXACT = {
    2: ((-1.0, 1.0), (1.0, 1.0), 3),  # xi = +-1/sqrt(3), w = 1
    3: ((-1.0, 0.0, 1.0), (5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0), 5),  # xi = 0, +-sqrt(3/5)
}


def gauss(n: int, dtype=float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [-1, 1] (2 and 3 points evaluated in ``dtype``)."""
    if n in _GAUSS_EXACT:
        sgn, w, q = _GAUSS_EXACT[n]
        root = np.sqrt(np.asarray(3, dtype=dtype) / q) if n == 3 else 1 / np.sqrt(np.asarray(3, dtype=dtype))
        xi = np.asarray(sgn, dtype=dtype) * root
        wts = np.asarray([5, 8, 5], dtype=dtype) / 9 if n == 3 else np.ones(2, dtype=dtype)
        return xi, wts
    xi, w = np.polynomial.legendre.leggauss(n)
    return xi.astype(dtype), w.astype(dtype)


def lagrange3(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quadratic Lagrange shape functions and d/dxi, each of shape (len(xi), 3)."""
    xi = np.atleast_1d(np.asarray(xi))
    if xi.dtype.kind != "f":
        xi = xi.astype(float)
    n = np.stack([xi * (xi - 1) / 2, 1 - xi**2, xi * (xi + 1) / 2], axis=-1)
    dn = np.stack([xi - 0.5, -2 * xi, xi + 0.5], axis=-1)
    return n, dn


def interpolation_matrices(xi: np.ndarray) -> np.ndarray:
    """Field interpolation ``q(xi) = Nm q_e``: array (n_pts, 6, 18)."""
    n, _ = lagrange3(xi)
    nm = np.zeros((n.shape[0], N_FIELDS, N_EDOF), dtype=n.dtype)
    for a in range(N_NODES):
        for f in range(N_FIELDS):
            nm[:, f, N_FIELDS * a + f] = n[:, a]
    return nm


def strain_matrix_parts(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parts of ``B = Bd / J + Bn`` (each (n_pts, 6, 18)): Bd holds dN/dxi, Bn the -N shear terms."""
    n, dn = lagrange3(xi)
    bd = np.zeros((n.shape[0], 6, N_EDOF), dtype=n.dtype)
    bn = np.zeros((n.shape[0], 6, N_EDOF), dtype=n.dtype)
    for a in range(N_NODES):
        for k, f in enumerate(DERIV_FIELD):
            bd[:, k, N_FIELDS * a + f] = dn[:, a]
        for k, f in SHEAR_TERMS:
            bn[:, k, N_FIELDS * a + f] = -n[:, a]
    return bd, bn


def strain_matrices(xi: np.ndarray, le: np.ndarray) -> np.ndarray:
    """``B`` for every element and point: (n_el, n_pts, 6, 18)."""
    bd, bn = strain_matrix_parts(xi)
    le = np.asarray(le, dtype=bd.dtype)
    jac = le / 2
    return bd[None] / jac[:, None, None, None] + bn[None]


def _per_element(a: np.ndarray, n_el: int, dtype=float) -> np.ndarray:
    a = np.asarray(a, dtype=dtype)
    return np.broadcast_to(a, (n_el, 6, 6)) if a.ndim == 2 else a


def element_stiffness(stiffness: np.ndarray, le: np.ndarray, n_gauss: int = 2, dtype=float) -> np.ndarray:
    """``K_e = sum_g w_g J B_g^T A B_g`` for all elements, (n_el, 18, 18).

    ``stiffness`` is (6, 6) or (n_el, 6, 6). ``n_gauss = 2`` is the reduced (locking-free) rule; 3 gives the
    fully integrated element, which locks in shear for slender beams (kept for the locking test).
    ``dtype=np.longdouble`` evaluates the matrices in extended precision (used for the refined static solve).
    """
    le = np.asarray(le, dtype=dtype)
    xi, w = gauss(n_gauss, dtype)
    b = strain_matrices(xi, le)
    a = _per_element(stiffness, le.size, dtype)
    return np.einsum("g,e,egki,ekl,eglj->eij", w, le / 2, b, a, b)


def element_mass(section_mass: np.ndarray, le: np.ndarray, n_gauss: int = 3) -> np.ndarray:
    """Consistent mass ``M_e = sum_g w_g J Nm_g^T M_s Nm_g``, (n_el, 18, 18); 3 points are exact."""
    le = np.asarray(le, dtype=float)
    xi, w = gauss(n_gauss)
    nm = interpolation_matrices(xi)
    ms = _per_element(section_mass, le.size)
    return np.einsum("g,e,gki,ekl,glj->eij", w, 0.5 * le, nm, ms, nm)


def element_thermal_load(le: np.ndarray, n_gauss: int = 3) -> np.ndarray:
    """Consistent thermal load operator, (n_el, 18, 6).

    ``f_e = Ge @ [s_left, s_right]`` with ``s = [N_T, M_T_V, M_T_W]`` at the element end stations, linearly
    interpolated: ``s(xi) = (1 - xi)/2 s_left + (1 + xi)/2 s_right`` and ``f_e = int B^T P s dx`` with
    ``P`` the map to ``sigma_T = [N_T, 0, 0, 0, -M_T_V, -M_T_W]``.
    """
    le = np.asarray(le, dtype=float)
    xi, w = gauss(n_gauss)
    b = strain_matrices(xi, le)
    lin = np.stack([0.5 * (1.0 - xi), 0.5 * (1.0 + xi)], axis=-1)  # (ng, 2)
    bp = np.einsum("egki,kc->egic", b, THERMAL_MAP)  # (ne, ng, 18, 3)
    ge = np.einsum("g,e,egic,gs->eisc", w, 0.5 * le, bp, lin)  # (ne, 18, 2, 3)
    return ge.reshape(le.size, N_EDOF, 6)


def end_slope_weights(le: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """dN/dx of the 3 nodes at the left (xi = -1) and right (xi = +1) element end, each (n_el, 3)."""
    le = np.asarray(le, dtype=float)
    _, dn = lagrange3(np.array([-1.0, 1.0]))
    jac = (0.5 * le)[:, None]
    return dn[0][None] / jac, dn[1][None] / jac
