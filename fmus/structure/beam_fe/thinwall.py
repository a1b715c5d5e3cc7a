"""Cross-section stiffness and inertia of closed thin-walled composite beams (Librescu-Song).

Implements the one-cell closed-section theory of Librescu & Song, *Thin-Walled Composite Beams: Theory and
Application* (Springer 2006, ch. 2-4), the model behind Ko & Kim (AIAA J. ~2003) eqs. (3) (displacement field),
(4) (strains), (5) (wall constitutive law with K_ij and A44) and (6) (strain energy), for a circular tube and a
rectangular box. Derivation and formulas: docs/theory.md §S1-§S4. Only numpy.

Conventions
-----------
* **Frames.** Project beam frame: X = beam axis (Librescu's z), Y = lateral section axis ("toward the sun",
  Librescu's x), Z = transverse axis (Librescu's y). A box has ``width`` along Y and ``height`` along Z.
* **Contour.** s runs in the positive sense about +X (right-hand rule; from +Y toward +Z: counter-clockwise
  with Y drawn to the right and Z up, i.e. seen from the tip looking back at the root), so the enclosed area
  ``A_c = 1/2 oint r_n ds > 0``. The wall normal n points outward, the wall frame is (s, x, n) and the ply
  angles follow :mod:`beam_fe.laminate` (theta from s toward the beam axis; 90 deg = fibres axial).
* **Generalized strains** (ours, :data:`STRAIN_NAMES_7`)::

      e = [u', kappa_V, kappa_W, gamma_V, gamma_W, -phi'', phi']

  with the axial displacement of a wall point ``u - Y psi_V - Z psi_W - phi' (F_w + n a)``,
  ``kappa_V = psi_V'``, ``gamma_V = V' - psi_V``. Librescu's vector is
  ``e_L = [w0', theta_y', theta_x', u0' + theta_y, v0' + theta_x, -phi'', phi'] = Dg e`` with
  ``Dg = diag(1, -1, -1, 1, 1, 1, 1)`` (``theta_y = -psi_V``, ``theta_x = -psi_W``), hence
  ``a = Dg a_L Dg`` and the generalized forces ``[T_x, M_V, M_W, Q_V, Q_W, B_w, M_x] = a e - f_T``.
* **Wall strains** (docs/theory.md §S1): ``[eps0, gamma0, kappa_xx, kappa_sx] = P(s) e_L`` and ``gamma_nx = g(s) e_L``::

      eps0     = w0' + x theta_y' + y theta_x' - F_w phi''
      gamma0   = x'(u0' + theta_y) + y'(v0' + theta_x) + psi phi'
      kappa_xx = y' theta_y' - x' theta_x' - a phi''
      kappa_sx = 2 phi'
      gamma_nx = y'(u0' + theta_y) - x'(v0' + theta_x)

  (x, y, x', y' in Librescu's letters, i.e. our Y, Z and their s-derivatives). Then
  ``a_L = oint (P^T Kw P + A44 g^T g) ds`` (docs/theory.md §S2; Kw from :meth:`Laminate.reduced_stiffness`), which
  reproduces every a_ij of docs/theory.md §S2 (a11 = oint K11, a17 = oint (K12 psi + 2 K13), a77 = oint (K22 psi^2 +
  4 K23 psi + 4 K53), ...). ``include_A44=False`` drops the wall transverse-shear term (Librescu keeps it; it
  makes the shear stiffness of a box web count for shear normal to it, docs/theory.md §S5).
* **Warping.** Torsion function ``psi = 2 A_c / (K22 oint ds/K22)``; primary warping
  ``F_w(s) = int_0^s (r_n - psi) ds`` minus its K11-weighted mean; secondary warping ``a(s) = -(x x' + y y')``;
  ``r_n = x y' - y x'`` about the K11-weighted centroid. The shear centre is assumed at the centroid (exact for
  doubly symmetric sections).
* **Thermal loads** (docs/theory.md §S3): ``f_T = oint P^T [n_T, n_sT, m_T, m_sT] dT ds`` (reduced thermal resultants of
  :meth:`Laminate.reduced_thermal_all`), i.e. ``T^T = oint n_T dT``, ``M_y^T = oint (n_T x + m_T y') dT``,
  ``M_x^T = oint (n_T y - m_T x') dT``, ``B_w^T = oint (n_T F_w + m_T a) dT`` in Librescu's frame; in ours
  ``M_V^T = -M_y^T``, ``M_W^T = -M_x^T`` (consistent with :mod:`beam_fe.section`: ``M_V^T = -int E alpha dT Y dA``).
* **Quadrature.** Gauss-Legendre on every straight wall (the box integrands are polynomials of degree <= 2 in
  s, so ``n_gauss >= 2`` is exact) and on each half of the circle (trigonometric integrands; 32 points per
  half converge to machine precision). The contour is evaluated with array operations, no loops over points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .laminate import Laminate, LaminateError
from .section import STRAIN_NAMES_7, FloatArray, IntArray  # STRAIN_NAMES_7: the one declaration of the strains

__all__ = [
    "STRAIN_NAMES_7",
    "LIBRESCU_STRAIN_NAMES",
    "SectionError",
    "WallSegment",
    "CircularSection",
    "BoxSection",
    "SectionProperties",
    "section_properties",
]

#: Our 7 generalized strains, the row/column order of :attr:`SectionProperties.a`.
#: Librescu's 7 generalized strains, the order of :attr:`SectionProperties.a_librescu`.
LIBRESCU_STRAIN_NAMES: tuple[str, ...] = ("w0'", "theta_y'", "theta_x'", "u0'+theta_y", "v0'+theta_x", "-phi''", "phi'")
_DG = np.array([1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
_BOX_WALLS = ("top", "bottom", "left", "right")


class SectionError(LaminateError):
    """Invalid cross-section input."""


def _positive(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise SectionError(f"{name} = {value!r} is not a number") from exc
    if not math.isfinite(v) or v <= 0.0:
        raise SectionError(f"{name} = {value!r} must be finite and > 0")
    return v


def _check_layup(layup: str) -> str:
    up = str(layup).upper()
    if up not in ("CUS", "CAS"):
        raise SectionError(f"layup = {layup!r}: expected 'CUS' or 'CAS'")
    return up


@dataclass
class WallSegment:
    """One wall of a section's contour (:meth:`CircularSection.segments`, :meth:`BoxSection.segments`): a
    straight wall (kind 'line', from p0 to p1) or a circular arc (kind 'arc', angles t0..t1, radius R)."""

    kind: str
    laminate: Laminate
    p0: tuple[float, float] = (0.0, 0.0)
    p1: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    t0: float = 0.0
    t1: float = 0.0

    @property
    def length(self) -> float:
        if self.kind == "line":
            return math.hypot(self.p1[0] - self.p0[0], self.p1[1] - self.p0[1])
        return self.radius * (self.t1 - self.t0)


class CircularSection:
    """Circular tube of mid-line radius ``R`` (m).

    ``layup="CUS"``: the laminate in the local (s, x) frame everywhere (circumferentially uniform stiffness).
    ``layup="CAS"``: upper half (Z > 0) the laminate, lower half (Z < 0) the laminate with all angles negated,
    Librescu's ``theta(y) = -theta(-y)`` (docs/theory.md §S4).
    """

    def __init__(self, R: float, laminate: Laminate, layup: str = "CUS") -> None:
        self.R = _positive("R", R)
        if not isinstance(laminate, Laminate):
            raise SectionError(f"laminate must be a Laminate, got {type(laminate).__name__}")
        self.laminate = laminate
        self.layup = _check_layup(layup)

    def segments(self) -> list[WallSegment]:
        lower = self.laminate if self.layup == "CUS" else self.laminate.mirrored()
        return [
            WallSegment("arc", self.laminate, radius=self.R, t0=0.0, t1=math.pi),
            WallSegment("arc", lower, radius=self.R, t0=math.pi, t1=2.0 * math.pi),
        ]

    default_gauss = 32


class BoxSection:
    """Rectangular single-cell box, ``width`` along Y and ``height`` along Z (m).

    Either one ``laminate`` with ``layup``:

    * ``"CUS"``: the same laminate in the local (s, x) frame of every wall (Librescu's circumferentially uniform
      stiffness, ``theta(y) = theta(-y)``, ``theta(x) = theta(-x)``);
    * ``"CAS"``: Librescu's ``theta(y) = -theta(-y)`` applied literally, as for the circle: the **top wall and
      the upper halves (Z > 0) of the left and right walls get +theta; the bottom wall and the lower halves
      (Z < 0) of the side walls get -theta** (all angles of the laminate negated). This gives the flap
      bending-twist (a37) and extension-lateral shear (a14) couplings of docs/theory.md §S3 and nothing else.

    or ``walls = {"top": L1, "bottom": L2, "left": L3, "right": L4}`` (``layup`` ignored), each laminate in the
    local wall frame. ``dimensions="midline"`` (default) takes width/height on the wall mid-line;
    ``"outer"`` takes outer dimensions and subtracts the wall thicknesses (width - (h_left + h_right)/2, ...).
    """

    default_gauss = 4

    def __init__(
        self,
        width: float,
        height: float,
        laminate: Laminate | None = None,
        walls: dict[str, Laminate] | None = None,
        layup: str = "CUS",
        dimensions: str = "midline",
    ) -> None:
        width = _positive("width", width)
        height = _positive("height", height)
        if walls is not None:
            missing = [k for k in _BOX_WALLS if k not in walls]
            extra = [k for k in walls if k not in _BOX_WALLS]
            if missing or extra:
                raise SectionError(
                    f"walls must have exactly the keys {_BOX_WALLS}; missing {missing}, unexpected {extra}"
                )
            self.walls = {k: walls[k] for k in _BOX_WALLS}
            self.layup = "walls"
        else:
            if laminate is None:
                raise SectionError("BoxSection needs either laminate= or walls=")
            up = _check_layup(layup)
            self.layup = up
            self.walls = {k: laminate for k in _BOX_WALLS}
        for k, lam in self.walls.items():
            if not isinstance(lam, Laminate):
                raise SectionError(f"wall {k!r}: expected a Laminate, got {type(lam).__name__}")
        if dimensions == "outer":
            width -= 0.5 * (self.walls["left"].thickness + self.walls["right"].thickness)
            height -= 0.5 * (self.walls["top"].thickness + self.walls["bottom"].thickness)
            if width <= 0.0 or height <= 0.0:
                raise SectionError(
                    f"outer dimensions leave a mid-line width = {width!r}, height = {height!r}: "
                    "walls thicker than the section"
                )
        elif dimensions != "midline":
            raise SectionError(f"dimensions = {dimensions!r}: expected 'midline' or 'outer'")
        self.width = width  # mid-line
        self.height = height  # mid-line

    def segments(self) -> list[WallSegment]:
        w2, h2 = self.width / 2.0, self.height / 2.0
        wl = dict(self.walls)
        upper_l, upper_r = wl["left"], wl["right"]
        lower_l, lower_r, bottom = wl["left"], wl["right"], wl["bottom"]
        if self.layup == "CAS":
            lower_l, lower_r, bottom = lower_l.mirrored(), lower_r.mirrored(), bottom.mirrored()
        return [
            WallSegment("line", upper_r, (w2, 0.0), (w2, h2)),
            WallSegment("line", wl["top"], (w2, h2), (-w2, h2)),
            WallSegment("line", upper_l, (-w2, h2), (-w2, 0.0)),
            WallSegment("line", lower_l, (-w2, 0.0), (-w2, -h2)),
            WallSegment("line", bottom, (-w2, -h2), (w2, -h2)),
            WallSegment("line", lower_r, (w2, -h2), (w2, 0.0)),
        ]


@dataclass
class SectionProperties:
    """Librescu-Song section coefficients (SI). See the module docstring for conventions.

    ``a``: 7x7 stiffness over :data:`STRAIN_NAMES_7` (ours); ``a_librescu``: the same in Librescu's order and
    signs. Contour data (``y``, ``z`` relative to the centroid, ``s``, ``weights``, ``psi``, ``F_w``,
    ``secondary_warping``) are at the Gauss points. ``thermal`` (4, n): rows ``[T_x, M_V, M_W, B_w]`` so that
    ``thermal @ dT`` gives the thermal beam loads for a wall temperature rise ``dT`` at the Gauss points;
    ``thermal_weights`` (7, n) is the full conjugate vector ``f_T`` over :data:`STRAIN_NAMES_7` (shear and
    twist rows are non-zero only for laminates with A16 != 0).
    """

    a: FloatArray
    a_librescu: FloatArray
    mass_per_length: float
    rotary_inertia_V: float
    rotary_inertia_W: float
    polar_inertia: float
    warping_inertia: float
    centroid: tuple[float, float]
    enclosed_area: float
    perimeter: float
    s: FloatArray
    y: FloatArray
    z: FloatArray
    weights: FloatArray
    psi: FloatArray
    F_w: FloatArray
    secondary_warping: FloatArray
    thermal: FloatArray
    thermal_weights: FloatArray
    include_A44: bool = True
    mass_terms: dict[str, float] = field(default_factory=dict)
    strain_names: tuple[str, ...] = STRAIN_NAMES_7

    @property
    def EA(self) -> float:
        """Axial stiffness a11 (N)."""
        return float(self.a[0, 0])

    @property
    def GJ(self) -> float:
        """Torsional stiffness a77 (N m^2)."""
        return float(self.a[6, 6])

    @property
    def EI_lateral(self) -> float:
        """Bending stiffness for bending in the Y direction, conjugate to kappa_V (Librescu a22) (N m^2)."""
        return float(self.a[1, 1])

    @property
    def EI_transverse(self) -> float:
        """Bending stiffness for bending in the Z direction, conjugate to kappa_W (Librescu a33) (N m^2)."""
        return float(self.a[2, 2])

    @property
    def extension_twist(self) -> float:
        """Extension-twist coupling a17 in our convention (equal to Librescu's a17) (N m)."""
        return float(self.a[0, 6])

    @property
    def GA_lateral(self) -> float:
        """Shear stiffness for shear in Y, conjugate to gamma_V (Librescu a44) (N)."""
        return float(self.a[3, 3])

    @property
    def GA_transverse(self) -> float:
        """Shear stiffness for shear in Z, conjugate to gamma_W (Librescu a55) (N)."""
        return float(self.a[4, 4])

    @property
    def warping_rigidity(self) -> float:
        """Warping rigidity a66 = E Gamma (N m^4), named as :attr:`beam_fe.section.CrossSection.warping_rigidity`."""
        return float(self.a[5, 5])

    def thermal_loads(self, dT: npt.ArrayLike) -> FloatArray:
        """Thermal generalized forces ``f_T`` (7,) over :data:`STRAIN_NAMES_7` for ``dT`` at the Gauss points."""
        f_t: FloatArray = self.thermal_weights @ np.asarray(dT, dtype=float)
        return f_t

    def classical_stiffness(self) -> FloatArray:
        """4x4 stiffness over ``[extension, bending_V, bending_W, twist]`` with the transverse shears condensed
        out (``Q_V = Q_W = 0``) and free warping (``-phi''`` dropped)."""
        e, g = [0, 1, 2, 6], [3, 4]
        a = self.a
        condensed: FloatArray = a[np.ix_(e, e)] - a[np.ix_(e, g)] @ np.linalg.solve(a[np.ix_(g, g)], a[np.ix_(g, e)])
        return condensed


def _contour_points(
    segments: list[WallSegment], n_gauss: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, IntArray, FloatArray, FloatArray]:
    """Gauss points of every segment: positions, tangents, weights, segment index, local arc length."""
    xi, wi = np.polynomial.legendre.leggauss(n_gauss)
    t = 0.5 * (xi + 1.0)  # (n_gauss,) in (0, 1)
    nseg = len(segments)
    lengths = np.array([seg.length for seg in segments])
    is_line = np.array([seg.kind == "line" for seg in segments])
    p0 = np.array([seg.p0 for seg in segments])
    p1 = np.array([seg.p1 for seg in segments])
    rad = np.array([seg.radius for seg in segments])
    t0 = np.array([seg.t0 for seg in segments])
    t1 = np.array([seg.t1 for seg in segments])
    # straight walls
    xl = p0[:, None, 0] + t[None, :] * (p1 - p0)[:, None, 0]
    yl = p0[:, None, 1] + t[None, :] * (p1 - p0)[:, None, 1]
    safe = np.where(lengths > 0.0, lengths, 1.0)
    dxl = np.broadcast_to(((p1 - p0)[:, 0] / safe)[:, None], (nseg, n_gauss))
    dyl = np.broadcast_to(((p1 - p0)[:, 1] / safe)[:, None], (nseg, n_gauss))
    # arcs (counter-clockwise about the origin)
    ang = t0[:, None] + t[None, :] * (t1 - t0)[:, None]
    xa, ya = rad[:, None] * np.cos(ang), rad[:, None] * np.sin(ang)
    dxa, dya = -np.sin(ang), np.cos(ang)
    line = is_line[:, None]
    x = np.where(line, xl, xa)
    y = np.where(line, yl, ya)
    dx = np.where(line, dxl, dxa)
    dy = np.where(line, dyl, dya)
    w = 0.5 * wi[None, :] * lengths[:, None]
    s_local = t[None, :] * lengths[:, None]
    seg_id = np.broadcast_to(np.arange(nseg)[:, None], (nseg, n_gauss))
    return (x.ravel(), y.ravel(), dx.ravel(), dy.ravel(), w.ravel(), seg_id.ravel(), s_local.ravel(), lengths)


def section_properties(
    section: CircularSection | BoxSection, n_gauss: int | None = None, include_A44: bool = True
) -> SectionProperties:
    """Librescu-Song stiffness ``a`` (7x7), inertia and thermal-load coefficients of a closed section.

    ``a_L = oint (P^T Kw P + A44 g^T g) ds`` (docs/theory.md §S2, Ko & Kim eqs. (4)-(6)); mass terms (same section):
    ``b1 = oint m0``, rotary ``b5 + b15`` (psi_V), ``b4 + b14`` (psi_W), polar ``b4 + b5 + b14 + b15``,
    warping ``b10 + b18``. ``n_gauss`` is per wall (box, default 4) or per half circle (default 32).
    """
    segs = section.segments()
    if n_gauss is None:
        n_gauss = section.default_gauss
    n_gauss = int(n_gauss)
    if n_gauss < 2:
        raise SectionError(f"n_gauss = {n_gauss} must be >= 2")
    x0, y0, dx, dy, w, seg_id, s_local, lengths = _contour_points(segs, n_gauss)
    lams = [seg.laminate for seg in segs]
    kw_seg = np.array([lam.reduced_stiffness() for lam in lams])  # (nseg, 4, 4)
    a44_seg = np.array([lam.A44 for lam in lams]) if include_A44 else np.zeros(len(lams))
    th_seg = np.array([lam.reduced_thermal_all() for lam in lams])  # (nseg, 4)
    m0_seg = np.array([lam.m0 for lam in lams])
    m2_seg = np.array([lam.m2 for lam in lams])
    k22_seg = kw_seg[:, 1, 1]
    kw, a44, tht = kw_seg[seg_id], a44_seg[seg_id], th_seg[seg_id]
    k11 = kw[:, 0, 0]

    # K11-weighted centroid (Librescu's reference axes)
    k11_int = np.sum(w * k11)
    xc, yc = np.sum(w * k11 * x0) / k11_int, np.sum(w * k11 * y0) / k11_int
    x, y = x0 - xc, y0 - yc

    # torsion function and warping (docs/theory.md §S1); r_n is constant on each segment (line, or arc about the centre)
    rn = x * dy - y * dx
    rn_seg = np.bincount(seg_id, weights=w * rn, minlength=len(segs)) / lengths
    two_ac = float(np.sum(rn_seg * lengths))
    psi_seg = two_ac / (k22_seg * np.sum(lengths / k22_seg))
    slope = rn_seg - psi_seg
    f_start = np.concatenate([[0.0], np.cumsum(slope * lengths)[:-1]])
    fw = f_start[seg_id] + slope[seg_id] * s_local
    fw = fw - np.sum(w * k11 * fw) / k11_int
    a_sec = -(x * dx + y * dy)
    psi = psi_seg[seg_id]

    # P (n, 4, 7), g (n, 7) in Librescu's order (module docstring)
    n = x.size
    P = np.zeros((n, 4, 7))
    P[:, 0, 0], P[:, 0, 1], P[:, 0, 2], P[:, 0, 5] = 1.0, x, y, fw
    P[:, 1, 3], P[:, 1, 4], P[:, 1, 6] = dx, dy, psi
    P[:, 2, 1], P[:, 2, 2], P[:, 2, 5] = dy, -dx, a_sec
    P[:, 3, 6] = 2.0
    g = np.zeros((n, 7))
    g[:, 3], g[:, 4] = dy, -dx
    a_l = np.einsum("pki,pkl,plj,p->ij", P, kw, P, w) + np.einsum("pi,pj,p->ij", g, g, w * a44)
    a_l = 0.5 * (a_l + a_l.T)
    a_ours = _DG[:, None] * a_l * _DG[None, :]
    tw_l = np.einsum("pki,pk,p->ip", P, tht, w)
    tw = _DG[:, None] * tw_l

    m0, m2 = m0_seg[seg_id], m2_seg[seg_id]
    b = {
        "b1": np.sum(w * m0),
        "b2": np.sum(w * m0 * y),
        "b3": np.sum(w * m0 * x),
        "b4": np.sum(w * m0 * y**2),
        "b5": np.sum(w * m0 * x**2),
        "b6": np.sum(w * m0 * x * y),
        "b13": np.sum(w * m2 * dx * dy),
        "b14": np.sum(w * m2 * dx**2),
        "b15": np.sum(w * m2 * dy**2),
        "b10": np.sum(w * m0 * fw**2),
        "b18": np.sum(w * m2 * a_sec**2),
    }
    b = {k: float(v) for k, v in b.items()}
    s_start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    return SectionProperties(
        a=a_ours,
        a_librescu=a_l,
        mass_per_length=b["b1"],
        rotary_inertia_V=b["b5"] + b["b15"],
        rotary_inertia_W=b["b4"] + b["b14"],
        polar_inertia=b["b4"] + b["b5"] + b["b14"] + b["b15"],
        warping_inertia=b["b10"] + b["b18"],
        centroid=(float(xc), float(yc)),
        enclosed_area=0.5 * two_ac,
        perimeter=float(np.sum(lengths)),
        s=s_start[seg_id] + s_local,
        y=x,
        z=y,
        weights=w,
        psi=psi,
        F_w=fw,
        secondary_warping=a_sec,
        thermal=tw[[0, 1, 2, 5]],
        thermal_weights=tw,
        include_A44=bool(include_A44),
        mass_terms=b,
    )
