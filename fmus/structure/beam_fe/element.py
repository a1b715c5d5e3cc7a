"""3-node shear-deformable thin-walled beam element with restrained warping, vectorized over elements.

Element DOFs: 3 nodes (left, mid, right) x 7 fields ``[u, V, W, psi_V, psi_W, phi, theta_w]``, local index
``7 a + f``, on xi in [-1, 1] (x = x_c + xi l_e / 2, J = l_e / 2).

* ``u, V, W, psi_V, psi_W`` use the quadratic Lagrange functions
  ``N_1 = xi (xi - 1) / 2,  N_2 = 1 - xi^2,  N_3 = xi (xi + 1) / 2``.
* The twist ``phi`` is a **C1 quintic Hermite** field through the values ``phi_a`` *and the slopes*
  ``theta_w,a = phi'(x_a)`` of all three nodes: ``phi(xi) = sum_a H_a(xi) phi_a + J Ht_a(xi) theta_w,a``
  (``H_a`` = 1 at node a with zero slope at every node; ``Ht_a`` = unit d/dxi slope at node a). ``theta_w`` is
  the nodal twist rate, i.e. the amplitude of the primary warping displacement ``-phi' F_w(s)`` (Vlasov /
  Librescu-Song: warping is tied to phi', docs/theory.md §S1). ``phi'`` is continuous between elements,
  the warping strain ``-phi''`` is square-integrable, so the Vlasov energy ``a66 phi''^2`` is conforming: no
  constraint, no penalty and hence no locking whatever ``a66 / (a77 l_e^2)``. Restrained warping at a clamp
  is the essential condition ``theta_w = 0``; the free-end condition bimoment ``B_w = 0`` is natural.

Generalized strains ``eps = B q`` (``section.STRAIN_NAMES_7``)::

    eps = [u', psi_V', psi_W', V' - psi_V, W' - psi_W, -phi'', phi'].

Element matrices from the discretized Hamilton principle (Ko & Kim eq. (11), energy of eq. (6) / docs/theory.md §S2)::

    K_e = int Bb^T A Bb dx      (5-point Gauss: exact for the degree-8 integrand phi'^2)
    M_e = int Nm^T M_s Nm dx    (6-point Gauss: exact for phi^2, degree 10)
    f_e = int Bb^T sigma_T dx   (5-point Gauss; sigma_T = P [N_T, M_T_V, M_T_W], linear in x)

``A`` is the full 7x7 section stiffness (all couplings), ``M_s`` the 7x7 inertia over
``[u, V, W, psi_V, psi_W, phi, phi']``. ``Bb`` is the *assumed-shear-strain* operator: the two transverse shear
strains (quadratic in xi) are replaced by their linear L2 projection, i.e. the linear interpolant of their
values at the 2-point Gauss stations xi = +-1/sqrt(3). For the uncoupled Timoshenko terms this is identical
to the classical uniform 2-point reduced integration (shear-locking free, no spurious modes); unlike reduced
integration it is a B-bar method, so ``K_e`` stays positive semi-definite with exactly the rigid-body kernel for
any positive-definite coupled ``A`` (bending-shear a25/a34, extension-shear a14, ...), and it lets the C1
twist field be integrated exactly.
"""

from __future__ import annotations

from collections import OrderedDict
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from .section import FloatArray, RealArray

N_NODES = 3
N_FIELDS = 7
N_EDOF = N_NODES * N_FIELDS
N_STRAINS = 7
#: field indices
U, V, W, PSI_V, PSI_W, PHI, THETA = range(7)
#: inertia-field rows of :func:`interpolation_matrices`: [u, V, W, psi_V, psi_W, phi, phi']
N_INERTIA = 7

# strain k is d/dx of Lagrange field LAGRANGE_DERIV[k]
LAGRANGE_DERIV = {0: U, 1: PSI_V, 2: PSI_W, 3: V, 4: W}
# strain k (shear_V, shear_W) has a -N * field term
SHEAR_TERMS = ((3, PSI_V), (4, PSI_W))
SHEAR_ROWS = (3, 4)
# thermal resultants [N_T, M_T_V, M_T_W] -> sigma_T (7)
THERMAL_MAP = np.zeros((7, 3))
THERMAL_MAP[0, 0] = 1.0
THERMAL_MAP[1, 1] = -1.0
THERMAL_MAP[2, 2] = -1.0
# thermal bimoment B_w^T -> sigma_T (7)
BIMOMENT_MAP = np.zeros((7, 1))
BIMOMENT_MAP[5, 0] = 1.0

_RT3 = {2: ((-1.0, 1.0), (1.0, 1.0), 3), 3: ((-1.0, 0.0, 1.0), (5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0), 5)}


def gauss(n: int, dtype: npt.DTypeLike = float) -> tuple[RealArray, RealArray]:
    """Gauss-Legendre points and weights on [-1, 1], accurate in ``dtype`` (Newton-polished for longdouble)."""
    if n in _RT3:
        sgn, _, q = _RT3[n]
        root = np.sqrt(np.asarray(3, dtype=dtype) / q) if n == 3 else 1 / np.sqrt(np.asarray(3, dtype=dtype))
        xi = np.asarray(sgn, dtype=dtype) * root
        wts = np.asarray([5, 8, 5], dtype=dtype) / 9 if n == 3 else np.ones(2, dtype=dtype)
        return xi, wts
    x0, _ = np.polynomial.legendre.leggauss(n)
    x: RealArray = x0.astype(dtype)
    for _ in range(3):  # Newton on P_n in the target precision
        p, dp = _legendre_and_derivative(n, x)
        x = x - p / dp
    _, dp = _legendre_and_derivative(n, x)
    w: RealArray = 2 / ((1 - x * x) * dp * dp)
    return x, w


def _legendre_and_derivative(n: int, x: RealArray) -> tuple[RealArray, RealArray]:
    p0, p1 = np.ones_like(x), x.copy()
    for k in range(2, n + 1):
        p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
    dp = n * (x * p1 - p0) / (x * x - 1)
    return p1, dp


def _hermite5_coefficients() -> list[list[Fraction]]:
    """Monomial coefficients (6 x 6, exact) of the quintic Hermite functions on nodes xi = -1, 0, 1.

    Column order of the result rows: [H_1, H_2, H_3, Ht_1, Ht_2, Ht_3]; row j holds coefficients of xi^0..xi^5.
    """
    nodes = [Fraction(-1), Fraction(0), Fraction(1)]
    rows = []
    for x in nodes:  # value conditions
        rows.append([x**k for k in range(6)])
    for x in nodes:  # slope conditions
        rows.append([k * x ** (k - 1) if k > 0 else Fraction(0) for k in range(6)])
    # solve V c_j = e_j for every j (Gauss-Jordan in exact arithmetic)
    n = 6
    aug = [rows[i] + [Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    for col in range(n):
        piv = next(r for r in range(col, n) if aug[r][col] != 0)
        aug[col], aug[piv] = aug[piv], aug[col]
        pv = aug[col][col]
        aug[col] = [v / pv for v in aug[col]]
        for r in range(n):
            if r != col and aug[r][col] != 0:
                fac = aug[r][col]
                aug[r] = [a - fac * b for a, b in zip(aug[r], aug[col], strict=True)]
    inv = [row[n:] for row in aug]  # inv[k][j] = coefficient of xi^k in function j
    return [[inv[k][j] for k in range(n)] for j in range(n)]


_H5 = _hermite5_coefficients()


def hermite5(xi: npt.ArrayLike, dtype: npt.DTypeLike = float) -> tuple[RealArray, RealArray, RealArray]:
    """Quintic Hermite functions and their first two xi-derivatives, each (n_pts, 6).

    Columns ``[H_1, H_2, H_3, Ht_1, Ht_2, Ht_3]`` (value functions of the nodes xi = -1, 0, 1, then the
    unit-d/dxi-slope functions).
    """
    x: RealArray = np.atleast_1d(np.asarray(xi, dtype=dtype))
    c = (
        np.array([[float(v) for v in row] for row in _H5], dtype=dtype)
        if dtype is float
        else np.array(
            [
                [np.asarray(v.numerator, dtype=dtype) / np.asarray(v.denominator, dtype=dtype) for v in row]
                for row in _H5
            ],
            dtype=dtype,
        )
    )
    k = np.arange(6)
    powers = x[:, None] ** k[None, :]
    d1 = np.zeros_like(powers)
    d1[:, 1:] = k[1:] * x[:, None] ** (k[1:] - 1)
    d2 = np.zeros_like(powers)
    d2[:, 2:] = k[2:] * (k[2:] - 1) * x[:, None] ** (k[2:] - 2)
    return powers @ c.T, d1 @ c.T, d2 @ c.T


def lagrange3(xi: npt.ArrayLike) -> tuple[RealArray, RealArray]:
    """Quadratic Lagrange shape functions and d/dxi, each of shape (len(xi), 3)."""
    x = np.atleast_1d(np.asarray(xi))
    if x.dtype.kind != "f":
        x = x.astype(float)
    n: RealArray = np.stack([x * (x - 1) / 2, 1 - x**2, x * (x + 1) / 2], axis=-1)
    dn: RealArray = np.stack([x - 0.5, -2 * x, x + 0.5], axis=-1)
    return n, dn


def interpolation_matrices(xi: npt.ArrayLike, le: npt.ArrayLike, dtype: npt.DTypeLike = float) -> RealArray:
    """Inertia-field interpolation ``[u, V, W, psi_V, psi_W, phi, phi'](xi) = Nm q_e``: (n_el, n_pts, 7, 21)."""
    x: RealArray = np.atleast_1d(np.asarray(xi, dtype=dtype))
    lengths: RealArray = np.asarray(le, dtype=dtype)
    jac = lengths / 2
    n, _ = lagrange3(x)
    h, dh, _ = hermite5(x, dtype)
    nm: RealArray = np.zeros((lengths.size, x.size, N_INERTIA, N_EDOF), dtype=dtype)
    for a in range(N_NODES):
        for f in (U, V, W, PSI_V, PSI_W):
            nm[:, :, f, N_FIELDS * a + f] = n[None, :, a]
        nm[:, :, 5, N_FIELDS * a + PHI] = h[None, :, a]
        nm[:, :, 5, N_FIELDS * a + THETA] = jac[:, None] * h[None, :, 3 + a]
        nm[:, :, 6, N_FIELDS * a + PHI] = dh[None, :, a] / jac[:, None]
        nm[:, :, 6, N_FIELDS * a + THETA] = dh[None, :, 3 + a]
    return nm


def _raw_strain_matrices(xi: RealArray, le: npt.ArrayLike, dtype: npt.DTypeLike) -> RealArray:
    """Displacement-compatible ``B`` (n_el, n_pts, 7, 21), shear strains not projected."""
    lengths: RealArray = np.asarray(le, dtype=dtype)
    jac = lengths / 2
    n, dn = lagrange3(xi)
    _, dh, d2h = hermite5(xi, dtype)
    b: RealArray = np.zeros((lengths.size, xi.size, N_STRAINS, N_EDOF), dtype=dtype)
    for a in range(N_NODES):
        for k, f in LAGRANGE_DERIV.items():
            b[:, :, k, N_FIELDS * a + f] = dn[None, :, a] / jac[:, None]
        for k, f in SHEAR_TERMS:
            b[:, :, k, N_FIELDS * a + f] = -n[None, :, a]
        b[:, :, 5, N_FIELDS * a + PHI] = -d2h[None, :, a] / jac[:, None] ** 2
        b[:, :, 5, N_FIELDS * a + THETA] = -d2h[None, :, 3 + a] / jac[:, None]
        b[:, :, 6, N_FIELDS * a + PHI] = dh[None, :, a] / jac[:, None]
        b[:, :, 6, N_FIELDS * a + THETA] = dh[None, :, 3 + a]
    return b


def strain_matrices(
    xi: npt.ArrayLike, le: npt.ArrayLike, assumed_shear: bool = True, dtype: npt.DTypeLike = float
) -> RealArray:
    """``B`` for every element and point: (n_el, n_pts, 7, 21).

    With ``assumed_shear`` the shear rows are the linear interpolant of their values at the 2-point Gauss
    stations (B-bar, see the module docstring); otherwise the displacement-compatible (locking) strains.
    """
    x: RealArray = np.atleast_1d(np.asarray(xi, dtype=dtype))
    b = _raw_strain_matrices(x, le, dtype)
    if assumed_shear:
        xg, _ = gauss(2, dtype)
        bg = _raw_strain_matrices(xg, le, dtype)
        # linear Lagrange through xg: L_0 = (xg1 - xi) / (xg1 - xg0), L_1 = (xi - xg0) / (xg1 - xg0)
        lin = np.stack([(xg[1] - x) / (xg[1] - xg[0]), (x - xg[0]) / (xg[1] - xg[0])], axis=-1)
        rows = list(SHEAR_ROWS)
        b[:, :, rows, :] = np.einsum("pg,egki->epki", lin, bg[:, :, rows, :])
    return b


class _ElementMemo:
    """The element matrices of the last few (section, mesh) pairs, by the exact bytes of their inputs: a pure
    function of them, so a repeated build (a new FMU instance with the same or partly the same parameters in one
    process: a notebook re-running, a sweep over the thermal parameters or the damping) takes the stored result,
    bit for bit, instead of the 5-operand contraction (most of a BeamModel's construction). Returned read-only."""

    SIZE = 16

    def __init__(self) -> None:
        self._entries: OrderedDict[tuple[object, ...], RealArray] = OrderedDict()

    def get(self, key: tuple[object, ...]) -> RealArray | None:
        value = self._entries.get(key)
        if value is not None:
            self._entries.move_to_end(key)
        return value

    def put(self, key: tuple[object, ...], value: RealArray) -> RealArray:
        value.setflags(write=False)
        self._entries[key] = value
        while len(self._entries) > self.SIZE:
            self._entries.popitem(last=False)
        return value


_MEMO = _ElementMemo()


def _per_element(a: npt.ArrayLike, n_el: int, dtype: npt.DTypeLike = float) -> RealArray:
    arr: RealArray = np.asarray(a, dtype=dtype)
    return np.broadcast_to(arr, (n_el, *arr.shape[-2:])) if arr.ndim == 2 else arr


def element_stiffness(
    stiffness: npt.ArrayLike,
    le: npt.ArrayLike,
    n_gauss: int = 5,
    dtype: npt.DTypeLike = float,
    assumed_shear: bool = True,
) -> RealArray:
    """``K_e = sum_g w_g J Bb_g^T A Bb_g`` for all elements, (n_el, 21, 21).

    ``stiffness`` is the 7x7 section matrix over ``STRAIN_NAMES_7`` (or (n_el, 7, 7)). The default 5-point
    rule is exact; ``assumed_shear=False`` gives the displacement-compatible element, which locks in shear
    for slender beams (kept for the locking test). ``dtype=np.longdouble`` evaluates the matrices in extended
    precision (used for the refined static solve).
    """
    lengths: RealArray = np.asarray(le, dtype=dtype)
    a = _per_element(stiffness, lengths.size, dtype)
    # keyed by the inputs as given (float64 from the model): a long double's padding bytes are not its value
    given_le, given_a = np.ascontiguousarray(le), np.ascontiguousarray(stiffness)
    key: tuple[object, ...] = ("K", np.dtype(dtype).str, n_gauss, assumed_shear, given_le.dtype.str, given_a.dtype.str)
    key += (given_a.shape, given_le.tobytes(), given_a.tobytes())
    ke = _MEMO.get(key)
    if ke is None:
        xi, w = gauss(n_gauss, dtype)
        b = strain_matrices(xi, lengths, assumed_shear, dtype)
        ke = _MEMO.put(key, np.einsum("g,e,egki,ekl,eglj->eij", w, lengths / 2, b, a, b))
    return ke


def element_mass(section_mass: npt.ArrayLike, le: npt.ArrayLike, n_gauss: int = 6) -> FloatArray:
    """Consistent mass ``M_e = sum_g w_g J Nm_g^T M_s Nm_g``, (n_el, 21, 21); 6 points are exact."""
    lengths = np.asarray(le, dtype=float)
    ms = _per_element(section_mass, lengths.size)
    key = ("M", n_gauss, lengths.tobytes(), np.ascontiguousarray(ms).tobytes(), ms.shape)
    me = _MEMO.get(key)
    if me is None:
        xi, w = gauss(n_gauss)
        nm = interpolation_matrices(xi, lengths)
        me = _MEMO.put(key, np.einsum("g,e,egki,ekl,eglj->eij", w, 0.5 * lengths, nm, ms, nm))
    mass: FloatArray = me.astype(float, copy=False)  # float64 already: the same array
    return mass


def _thermal_operator(le: npt.ArrayLike, pmap: FloatArray, n_gauss: int) -> FloatArray:
    lengths = np.asarray(le, dtype=float)
    xi, w = gauss(n_gauss)
    b = strain_matrices(xi, lengths)
    lin = np.stack([0.5 * (1.0 - xi), 0.5 * (1.0 + xi)], axis=-1)  # (ng, 2)
    bp = np.einsum("egki,kc->egic", b, pmap)  # (ne, ng, 21, nc)
    ge: FloatArray = np.einsum("g,e,egic,gs->eisc", w, 0.5 * lengths, bp, lin)  # (ne, 21, 2, nc)
    return ge.reshape(lengths.size, N_EDOF, 2 * pmap.shape[1])


def element_thermal_load(le: npt.ArrayLike, n_gauss: int = 5) -> FloatArray:
    """Consistent thermal load operator, (n_el, 21, 6).

    ``f_e = Ge @ [s_left, s_right]`` with ``s = [N_T, M_T_V, M_T_W]`` at the element end stations, linearly
    interpolated: ``s(xi) = (1 - xi)/2 s_left + (1 + xi)/2 s_right`` and ``f_e = int Bb^T P s dx`` with
    ``P`` the map to ``sigma_T = [N_T, -M_T_V, -M_T_W, 0, 0, 0, 0]`` (``STRAIN_NAMES_7`` order).
    """
    return _thermal_operator(le, THERMAL_MAP, n_gauss)


def element_bimoment_load(le: npt.ArrayLike, n_gauss: int = 5) -> FloatArray:
    """Thermal bimoment load operator, (n_el, 21, 2): ``f_e = int (-phi'')_q B_w^T dx``, B_w^T linear."""
    return _thermal_operator(le, BIMOMENT_MAP, n_gauss)


def end_slope_weights(le: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """dN/dx of the 3 nodes at the left (xi = -1) and right (xi = +1) element end, each (n_el, 3)."""
    jac = (0.5 * np.asarray(le, dtype=float))[:, None]
    _, dn = lagrange3(np.array([-1.0, 1.0]))
    left: FloatArray = dn[0][None] / jac
    right: FloatArray = dn[1][None] / jac
    return left, right
