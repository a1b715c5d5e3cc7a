"""Timoshenko section stiffness of single-cell closed thin-walled laminated beams by the shear-flow method.

Librescu-Song's transverse-shear stiffnesses (:func:`beam_fe.thinwall.section_properties`, rows ``shear_V``,
``shear_W``) come from a wall shear strain that follows the rigid section (``gamma0 = Y' gamma_V + Z' gamma_W +
psi phi'``); for boxes they are 40-160 % too stiff against VABS, and through the bending-shear couplings they also
stiffen the shear-condensed bending terms (docs/theory.md §S5, §S2). This module computes the 6x6 section
stiffness instead with the classical thin-walled *flexibility (shear-flow) method* (Megson's shear-flow analysis of
a closed single-cell section, generalized to laminated walls as in Kollar & Springer, *Mechanics of Composite
Structures*, ch. "thin-walled beams"; the same wall law as the abdbeam package):

1. **Wall law.** Each wall is a membrane with ``N_ss = 0`` (the hoop resultant vanishes, as in Librescu's reduced
   stiffnesses): ``[eps_xx, gamma_sx] = c [N_xx, N_sx]`` with the 2x2 compliance ``c = (A^-1)[x, sx]`` (wall
   frame of :mod:`beam_fe.laminate`, ``c = inv([[K11, K12], [K12, K22]])``). Only symmetric walls (``B = 0``)
   are accepted: for ``B != 0`` the membrane/plate coupling would require the wall moments as further unknowns
   (``M_ss = 0`` with a free hoop curvature), which this module does not model; :class:`ShearFlowError` is
   raised when ``max |B_ij| > 1e-9 max |A_ij| h`` in any wall.
2. **Statically admissible wall stresses** for the section forces ``F = [N, M_V, M_W, Q_V, Q_W, T]`` (conjugate to
   ``[extension, bending_V, bending_W, shear_V, shear_W, twist]``, the order of :data:`STRAIN_NAMES_6`) at a
   section where the shear forces are constant along the beam (``M_V' = -Q_V``, ``M_W' = -Q_W``):

   * axial: the beam-theory (plane-section) strain ``eps_xx(s) = e0 + e1 Y + e2 Z`` with the wall compliance,
     ``N_xx = (eps_xx - c_16 N_sx) / c_11``; the three ``e_k`` follow from ``oint N_xx = N``,
     ``-oint Y N_xx = M_V``, ``-oint Z N_xx = M_W`` (our convention: axial displacement ``u - Y psi_V - Z psi_W``,
     see :mod:`beam_fe.thinwall`). Among all x-invariant self-equilibrated corrections of ``N_xx`` this choice
     minimizes the complementary energy (the stationarity condition is exactly ``eps_xx`` in span{1, Y, Z}).
     The ``c_16 N_sx`` term couples the shear flow of a torque or a shear force into ``N_xx`` (e.g. the CAS
     flap bending-twist and extension-shear couplings);
   * shear flow: wall equilibrium ``dN_sx/ds = -dN_xx/dx`` with ``dN_xx/dx = E (b0 + b1 Y + b2 Z)``,
     ``E = 1/c_11``, and ``oint dN_xx/dx [1, Y, Z] ds = [0, Q_V, Q_W]``, integrated from the cut at ``s = 0``
     (the start of the first wall of ``section.segments()``) to the open-section flow ``q_o(s)``;
     ``N_sx = q = q_o + q_0``. For a single cell with the torque ``T`` prescribed, ``q_0`` is fixed by moment
     equilibrium, ``oint q r_n ds = T`` (``r_n = Y Z' - Z Y'``), so the stress field is statically determinate.
     The single-cell compatibility condition ``oint gamma_sx ds = 2 A_c phi'`` is then not an extra equation:
     it is the twist rate ``phi' = dU*/dT`` delivered by the complementary energy (and it would locate the shear
     centre, which is therefore *not* assumed at the reference point: the ``shear``-``twist`` couplings about
     the reference point come out of the energy).

3. **Complementary energy** per unit length ``U* = 1/2 oint [N_xx, q] c [N_xx, q]^T ds = 1/2 F^T C F`` gives the
   6x6 membrane compliance ``C`` (:func:`shear_flow_compliance`); its inverse is the membrane stiffness.
   The generalized strains are the energy conjugates ``dU*/dF`` (for the shear strains this is the usual
   energy-equivalent Timoshenko shear strain, the definition VABS uses).
4. **Wall bending** (``wall_bending``): the plate bending and twisting of the walls is added in parallel,
   displacement-based, to the inverted membrane compliance, with the plate curvatures of :mod:`beam_fe.thinwall`
   (``kappa_xx = -Z' kappa_V + Y' kappa_W``, ``kappa_sx = 2 phi'`` in our signs):

   * ``"librescu"`` (default): Librescu's ``[[K44, K43], [K43, K53]]`` (hoop curvature ``kappa_ss = 0``), the
     plate terms of :func:`section_properties`; EA, EI, GJ and extension-twist of a tube are then identical to
     Librescu's (the membrane part alone reproduces ``oint K11 Y^2``, Bredt ``4 A_c^2 / oint c_66 ds``, ...);
   * ``"free"``: ``inv((D^-1)[x, sx])`` (hoop moment ``M_ss = 0``), the wall plate law of abdbeam / Kollar &
     Springer. The two differ only by O(h^2/b^2) terms, except for thick walls with large ``D26``/``D66``
     (examples/sections/cas_box.toml, [45]6 wall with h/height = 0.2: GJ +12 %, flap bending-twist +14 %);
   * ``"none"``: membrane only.

Conventions (identical to :mod:`beam_fe.thinwall`)
----------------------------------------------------
* Reference point: the ``K11``-weighted centroid (Librescu's axes); ``Y``, ``Z`` below are relative to it.
* Contour ``s`` positive about +X, ``N_sx = q`` positive along ``s``; ``Q_V = oint q Y' ds``,
  ``Q_W = oint q Z' ds``, ``T = oint q r_n ds``, ``N = oint N_xx ds``, ``M_V = -oint Y N_xx ds``,
  ``M_W = -oint Z N_xx ds``.
* Row/column order :data:`STRAIN_NAMES_6` = ``STRAIN_NAMES_7`` without ``warping``; :func:`timoshenko_7x7`
  returns the ``STRAIN_NAMES_7`` order with the warping row/column taken from Librescu's ``a``.
  For every section tested (CUS/CAS boxes and tubes) the coupling pattern and the sign of every coupling agree
  with ``section_properties(...).a`` (CUS box: ``K[2, 3] > 0``, ``K[1, 4] < 0``, extension-twist ``K[0, 5]`` of
  the sign of K12; CAS: extension-lateral shear ``K[0, 3]`` and flap bending-twist ``K[2, 5]``); for a CUS tube
  every entry except the two shear stiffnesses equals Librescu's.

Librescu's rigid-contour shear strain also over-stiffens CAS boxes in extension and lateral bending (shear-condensed
EA 1.46x, EI_V 1.94x abdbeam's for the Chandra box with layup="CAS"); this module agrees with abdbeam within 5e-4 for
it and for the CUS box and the tubes (tests/structure/test_shearflow.py).

Quadrature: Gauss-Legendre with ``n_gauss`` points per wall (box, default 4) or per half circle (default 32).
For a straight wall ``N_xx`` and ``q`` are quadratic in ``s``, so ``n_gauss >= 3`` is exact; the open-section flow
at each point is integrated with a nested Gauss rule on ``[0, s]`` (exact for a straight wall).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt

from .laminate import Laminate
from .section import FloatArray
from .thinwall import (
    STRAIN_NAMES_7,
    BoxSection,
    CircularSection,
    SectionError,
    SectionProperties,
    WallSegment,
    section_properties,
)

__all__ = [
    "STRAIN_NAMES_6",
    "FORCE_NAMES_6",
    "WALL_BENDING_MODES",
    "ShearFlowError",
    "ShearFlowFields",
    "shear_flow_fields",
    "shear_flow_compliance",
    "shear_flow_stiffness",
    "classical_from_6x6",
    "timoshenko_7x7",
]

#: Row/column order of the 6x6 matrices of this module (STRAIN_NAMES_7 without "warping").
STRAIN_NAMES_6: tuple[str, ...] = ("extension", "bending_V", "bending_W", "shear_V", "shear_W", "twist")
#: Section forces conjugate to :data:`STRAIN_NAMES_6`.
FORCE_NAMES_6: tuple[str, ...] = ("N", "M_V", "M_W", "Q_V", "Q_W", "T")
_IDX7 = [0, 1, 2, 3, 4, 6]  # position of the STRAIN_NAMES_6 entries in STRAIN_NAMES_7
_B_TOL = 1e-9
#: Accepted values of the ``wall_bending`` argument.
WALL_BENDING_MODES: tuple[str, ...] = ("librescu", "free", "none")


class ShearFlowError(SectionError):
    """Section not supported by the shear-flow method (e.g. a wall with B != 0)."""


@dataclass
class ShearFlowFields:
    """Wall stress resultants of the six unit section forces at the Gauss points.

    ``N_xx[:, j]`` and ``q[:, j]`` (N/m) for the unit force ``FORCE_NAMES_6[j]`` (SI: 1 N or 1 N m);
    ``gamma`` (n, 6) / ``eps`` (n, 6): the wall strains ``c @ [N_xx, q]``; ``y``, ``z``, ``dy``, ``dz``
    (tangent), ``s``, ``weights``, ``r_n`` at the points (relative to the reference point ``centroid``);
    ``compliance`` the 6x6 membrane compliance ``C``; ``enclosed_area`` ``A_c``.
    """

    s: FloatArray
    y: FloatArray
    z: FloatArray
    dy: FloatArray
    dz: FloatArray
    weights: FloatArray
    r_n: FloatArray
    N_xx: FloatArray
    q: FloatArray
    eps: FloatArray
    gamma: FloatArray
    compliance: FloatArray
    centroid: tuple[float, float]
    enclosed_area: float


def _wall_compliance(lam: Laminate, where: str) -> FloatArray:
    """2x2 membrane compliance ``[eps_xx, gamma_sx] = c [N_xx, N_sx]`` at ``N_ss = 0``; B = 0 required."""
    amax = float(np.abs(lam.A).max())
    bmax = float(np.abs(lam.B).max())
    if bmax > _B_TOL * amax * lam.thickness:
        raise ShearFlowError(
            f"{where}: laminate {lam!r} has membrane-bending coupling max|B_ij| = {bmax:.6g} N "
            f"(> {_B_TOL:g} max|A_ij| h = {_B_TOL * amax * lam.thickness:.6g}); the shear-flow method of "
            "beam_fe.shearflow supports symmetric walls (B = 0) only"
        )
    return cast(FloatArray, np.linalg.inv(lam.A)[1:, 1:])  # inv of a float64 matrix is float64


def _geometry(seg: WallSegment, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Position (Y, Z) and unit tangent (Y', Z') of a thinwall segment at parameters ``t`` in [0, 1]."""
    if seg.kind == "line":
        (y0, z0), (y1, z1) = seg.p0, seg.p1
        length = seg.length
        y = y0 + t * (y1 - y0)
        z = z0 + t * (z1 - z0)
        return y, z, np.full_like(t, (y1 - y0) / length), np.full_like(t, (z1 - z0) / length)
    if seg.kind == "arc":
        ang = seg.t0 + t * (seg.t1 - seg.t0)
        return seg.radius * np.cos(ang), seg.radius * np.sin(ang), -np.sin(ang), np.cos(ang)
    raise ShearFlowError(f"unsupported segment kind {seg.kind!r}")  # pragma: no cover


def shear_flow_fields(section: CircularSection | BoxSection, n_gauss: int | None = None) -> ShearFlowFields:
    """Statically admissible wall stresses of the six unit section forces and the 6x6 membrane compliance.

    See the module docstring for the construction. ``n_gauss`` as in :func:`beam_fe.thinwall.section_properties`.
    """
    segs = section.segments()
    if not segs:  # pragma: no cover - the thinwall sections always have walls
        raise ShearFlowError("section has no walls")
    n_gauss = int(section.default_gauss if n_gauss is None else n_gauss)
    if n_gauss < 2:
        raise ShearFlowError(f"n_gauss = {n_gauss} must be >= 2")
    xi, wi = np.polynomial.legendre.leggauss(n_gauss)
    tg, wg = 0.5 * (xi + 1.0), 0.5 * wi
    nseg = len(segs)
    cw = np.array(
        [_wall_compliance(seg.laminate, f"wall {k} of {type(section).__name__}") for k, seg in enumerate(segs)]
    )  # (nseg, 2, 2)
    k11 = np.array([seg.laminate.K11 for seg in segs])
    lengths = np.array([seg.length for seg in segs])

    # Gauss points (nseg, ng) and nested points on [0, t_p] (nseg, ng, ng) in absolute coordinates
    geo = [_geometry(seg, tg) for seg in segs]
    y0 = np.array([g[0] for g in geo])
    z0 = np.array([g[1] for g in geo])
    dy = np.array([g[2] for g in geo])
    dz = np.array([g[3] for g in geo])
    w = wg[None, :] * lengths[:, None]
    sub_t = tg[:, None] * tg[None, :]  # (ng_p, ng_sub)
    sub_w = tg[:, None] * wg[None, :]
    sub = [_geometry(seg, sub_t) for seg in segs]
    ys0 = np.array([g[0] for g in sub])
    zs0 = np.array([g[1] for g in sub])

    # reference point: K11-weighted centroid, as thinwall (Librescu's axes)
    wk = w * k11[:, None]
    yc, zc = float(np.sum(wk * y0) / np.sum(wk)), float(np.sum(wk * z0) / np.sum(wk))
    y, z, ys, zs = y0 - yc, z0 - zc, ys0 - yc, zs0 - zc
    r_n = y * dz - z * dy
    two_ac = float(np.sum(w * r_n))
    if two_ac <= 0.0:  # pragma: no cover - thinwall contours are counter-clockwise
        raise ShearFlowError(f"enclosed area 2 A_c = {two_ac!r} must be > 0 (contour counter-clockwise)")

    e_mod = 1.0 / cw[:, 0, 0]  # axial membrane stiffness at N_sx = N_ss = 0
    r16 = cw[:, 0, 1] / cw[:, 0, 0]  # c16 / c11
    basis = np.stack([np.ones_like(y), y, z], axis=-1)  # (nseg, ng, 3)
    gram = np.einsum("kp,kpi,kpj->ij", w * e_mod[:, None], basis, basis)  # oint E [1,Y,Z]^T [1,Y,Z]

    # cumulative integrals oint_0^s E [1, Y, Z] ds at the Gauss points (cut at s = 0)
    sub_basis = np.stack([np.ones_like(ys), ys, zs], axis=-1)  # (nseg, ng, ng, 3)
    partial = np.einsum("kpm,kpmi->kpi", sub_w[None] * (lengths * e_mod)[:, None, None], sub_basis)
    full = np.einsum("kp,kpi->ki", w * e_mod[:, None], basis)  # (nseg, 3)
    start = np.concatenate([np.zeros((1, 3)), np.cumsum(full, axis=0)[:-1]])
    cum = start[:, None, :] + partial  # (nseg, ng, 3)

    # unit loads F_j, j over FORCE_NAMES_6; dN_xx/dx = E [1, Y, Z] @ coef, coef = gram^-1 [0, Q_V, Q_W]
    rhs = np.zeros((3, 6))
    rhs[1, 3] = rhs[2, 4] = 1.0
    coef = np.linalg.solve(gram, rhs)  # (3, 6)
    q_open = -np.einsum("kpi,ij->kpj", cum, coef)  # (nseg, ng, 6)
    q0 = (np.eye(6)[5] - np.einsum("kp,kpj->j", w * r_n, q_open)) / two_ac
    q = q_open + q0[None, None, :]
    # N_xx = (eps - c16 q) / c11 = E eps - r16 q, eps = [1, Y, Z] @ e, oint N_xx [1, Y, Z] = [N, -M_V, -M_W]
    res = np.zeros((3, 6))
    res[0, 0], res[1, 1], res[2, 2] = 1.0, -1.0, -1.0
    res += np.einsum("kp,kpi,kpj->ij", w * r16[:, None], basis, q)
    e = np.linalg.solve(gram, res)  # (3, 6)
    n_xx = e_mod[:, None, None] * np.einsum("kpi,ij->kpj", basis, e) - r16[:, None, None] * q

    eps = cw[:, None, 0, 0, None] * n_xx + cw[:, None, 0, 1, None] * q
    gam = cw[:, None, 1, 0, None] * n_xx + cw[:, None, 1, 1, None] * q
    comp = np.einsum("kp,kpi,kpj->ij", w, n_xx, eps) + np.einsum("kp,kpi,kpj->ij", w, q, gam)
    comp = 0.5 * (comp + comp.T)
    s_start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    n = nseg * n_gauss
    return ShearFlowFields(
        s=(s_start[:, None] + tg[None, :] * lengths[:, None]).ravel(),
        y=y.ravel(),
        z=z.ravel(),
        dy=dy.ravel(),
        dz=dz.ravel(),
        weights=w.ravel(),
        r_n=r_n.ravel(),
        N_xx=n_xx.reshape(n, 6),
        q=q.reshape(n, 6),
        eps=eps.reshape(n, 6),
        gamma=gam.reshape(n, 6),
        compliance=comp,
        centroid=(yc, zc),
        enclosed_area=0.5 * two_ac,
    )


def shear_flow_compliance(section: CircularSection | BoxSection, n_gauss: int | None = None) -> FloatArray:
    """6x6 membrane compliance ``C`` over :data:`FORCE_NAMES_6` (``U* = 1/2 F^T C F``; module docstring)."""
    return shear_flow_fields(section, n_gauss).compliance


def _wall_bending_stiffness(
    section: CircularSection | BoxSection, fields: ShearFlowFields, n_gauss: int, mode: str
) -> FloatArray:
    """Wall plate stiffness ``oint P_b^T Kb P_b ds`` (B = 0), our signs, 6x6; ``Kb`` over [kappa_xx, kappa_sx]:
    ``[[K44, K43], [K43, K53]]`` (mode "librescu", kappa_ss = 0) or ``inv((D^-1)[x, sx])`` (mode "free", M_ss = 0)."""
    segs = section.segments()
    if mode == "librescu":
        kb = np.array([[[lam.K44, lam.K43], [lam.K43, lam.K53]] for lam in (seg.laminate for seg in segs)])
    else:  # "free": M_ss = 0
        kb = np.array([np.linalg.inv(np.linalg.inv(seg.laminate.D)[1:, 1:]) for seg in segs])
    kb = np.repeat(kb, n_gauss, axis=0)  # (n, 2, 2)
    n = fields.y.size
    pb = np.zeros((n, 2, 6))
    pb[:, 0, 1], pb[:, 0, 2] = -fields.dz, fields.dy  # kappa_xx = Z' theta_y' - Y' theta_x' (Librescu), theta = -psi
    pb[:, 1, 5] = 2.0  # kappa_sx = 2 phi'
    kbend: FloatArray = np.einsum("pki,pkl,plj,p->ij", pb, kb, pb, fields.weights)
    return 0.5 * (kbend + kbend.T)


def shear_flow_stiffness(
    section: CircularSection | BoxSection, n_gauss: int | None = None, wall_bending: str = "librescu"
) -> FloatArray:
    """6x6 Timoshenko section stiffness over :data:`STRAIN_NAMES_6` by the shear-flow (flexibility) method.

    ``[N, M_V, M_W, Q_V, Q_W, T] = K @ [u', kappa_V, kappa_W, gamma_V, gamma_W, phi']`` in the conventions of
    :mod:`beam_fe.thinwall` (reference point the K11-weighted centroid): ``K = C^-1 + K_plate``, see the module
    docstring. ``wall_bending`` selects ``K_plate``: ``"librescu"`` (default; ``K44, K43, K53``, i.e. the hoop
    curvature ``kappa_ss = 0``, exactly the plate terms of :func:`section_properties`), ``"free"`` (``M_ss = 0``:
    ``inv((D^-1)[x, sx])``, the wall plate law of abdbeam/Kollar-Springer) or ``"none"`` (membrane only).
    Walls must be symmetric laminates (``B = 0``), else :class:`ShearFlowError`.
    """
    if wall_bending not in WALL_BENDING_MODES:
        raise ShearFlowError(f"wall_bending = {wall_bending!r}: expected one of {WALL_BENDING_MODES}")
    n_gauss = int(section.default_gauss if n_gauss is None else n_gauss)
    fields = shear_flow_fields(section, n_gauss)
    k = cast(FloatArray, np.linalg.inv(fields.compliance))  # float64 in, float64 out
    if wall_bending != "none":
        k = k + _wall_bending_stiffness(section, fields, n_gauss, wall_bending)
    return 0.5 * (k + k.T)


def classical_from_6x6(k6: npt.ArrayLike) -> FloatArray:
    """4x4 stiffness over ``[extension, bending_V, bending_W, twist]`` with the shear strains condensed out
    (``Q_V = Q_W = 0``; same as :meth:`beam_fe.thinwall.SectionProperties.classical_stiffness`)."""
    k = np.asarray(k6, dtype=float)
    e, g = [0, 1, 2, 5], [3, 4]
    condensed: FloatArray = k[np.ix_(e, e)] - k[np.ix_(e, g)] @ np.linalg.solve(k[np.ix_(g, g)], k[np.ix_(g, e)])
    return condensed


def timoshenko_7x7(
    section: CircularSection | BoxSection,
    include_warping_from: SectionProperties | None = None,
    n_gauss: int | None = None,
    wall_bending: str = "librescu",
) -> FloatArray:
    """7x7 section stiffness over ``STRAIN_NAMES_7`` for :mod:`beam_fe` elements.

    The 6x6 of :func:`shear_flow_stiffness` fills the extension, bending, shear and twist rows/columns; the
    ``warping`` (``-phi''``) row and column (``a66`` and its couplings ``a16, a26, a36, a46, a56, a67``) are
    copied from Librescu's ``include_warping_from.a`` (computed with :func:`section_properties` for the same
    section when ``None``). The result is symmetric; it is checked to be positive definite (the shear-flow 6x6 is
    softer in shear than Librescu's, so a strongly warping-coupled section could in principle lose definiteness,
    in which case :class:`ShearFlowError` is raised).
    """
    if include_warping_from is None:
        include_warping_from = section_properties(section, n_gauss=n_gauss)
    a_l = np.asarray(include_warping_from.a, dtype=float)
    if a_l.shape != (7, 7) or tuple(include_warping_from.strain_names) != STRAIN_NAMES_7:
        raise ShearFlowError(
            f"include_warping_from must be a SectionProperties with a 7x7 `a` over "
            f"{STRAIN_NAMES_7}, got shape {a_l.shape}"
        )
    k6 = shear_flow_stiffness(section, n_gauss=n_gauss, wall_bending=wall_bending)
    a7 = np.zeros((7, 7))
    a7[np.ix_(_IDX7, _IDX7)] = k6
    a7[5, :] = a_l[5, :]
    a7[:, 5] = a_l[:, 5]
    a7 = 0.5 * (a7 + a7.T)
    d = np.sqrt(np.abs(np.diag(a7)))
    keep = d > 1e-12 * d.max()  # a circle has a66 ~ 0: check the rest
    scaled = a7[np.ix_(keep, keep)] / np.outer(d[keep], d[keep])
    lam_min = float(np.linalg.eigvalsh(scaled).min())
    if not math.isfinite(lam_min) or lam_min <= 0.0:
        raise ShearFlowError(
            f"the 7x7 stiffness with Librescu's warping row is not positive definite "
            f"(smallest eigenvalue of the diagonally scaled matrix {lam_min:.3g})"
        )
    return a7
