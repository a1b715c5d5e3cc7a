"""Classical lamination theory for the wall of a thin-walled composite beam.

Provides the wall stiffnesses that enter the Librescu-Song thin-walled beam model (Librescu & Song,
*Thin-Walled Composite Beams: Theory and Application*, Springer 2006, ch. 2; Ko & Kim, AIAA J. ~2003,
eq. (5): the "modified stiffnesses" K_ij, A44 and thermal resultants N_i^T "as in Ref. 17"). Only numpy.

Conventions
-----------
* **Wall frame** ``(1, 2, 3) = (s, x, n)``: 1 = s, the contour direction (positive about the beam axis +X by
  the right-hand rule, i.e. counter-clockwise when the section is drawn with Y to the right and Z up);
  2 = x, the beam axis; 6 = the engineering shear ``gamma_sx``; n = the outward wall normal, so ``(s, x, n)``
  is right-handed. All 3x3 matrices are ordered ``(1, 2, 6) = (s, x, sx)``.
* **Ply angle** ``theta`` (degrees) is measured **from s toward the beam axis x** (Librescu-Song): 0 deg puts
  the fibres along the contour (hoop), 90 deg along the beam axis. :func:`parse_stacking` also accepts the
  usual boom convention, angles measured from the beam axis (``angle_from="axis"``): ``theta_s = 90 - theta``.
* **Stacking order**: plies are listed **outermost first**. Ply k occupies ``z[k+1] <= n <= z[k]`` with
  ``z[0] = +h/2`` (outer surface) and ``z[-1] = -h/2`` (inner surface); n is measured from the mid-surface
  along the outward normal.
* **Reduced stiffnesses** (Librescu & Song 2006, sec. 2.x; docs/theory.md §S2): the hoop resultant
  ``N_ss = 0`` is imposed and the hoop strain ``eps_ss`` is eliminated, the hoop curvature ``kappa_ss`` is
  dropped (set to zero). With ``[eps0, gamma0, kappa_xx, kappa_sx]`` the mid-surface axial strain, mid-surface
  shear strain, axial bending curvature and (engineering) twist curvature of the wall::

      [N_xx, N_sx, M_xx, M_sx] = Kw @ [eps0, gamma0, kappa_xx, kappa_sx] - [n_T, n_sT, m_T, m_sT] dT
      Kw = [[K11, K12, K14, K13],
            [K12, K22, K24, K23],
            [K14, K24, K44, K43],
            [K13, K23, K43, K53]]
      K11 = A22 - A12^2/A11    K12 = A26 - A12 A16/A11    K13 = B26 - A12 B16/A11    K14 = B22 - A12 B12/A11
      K22 = A66 - A16^2/A11    K23 = B66 - A16 B16/A11    K24 = B26 - A16 B12/A11
      K43 = D26 - B12 B16/A11  K44 = D22 - B12^2/A11      K53 = D66 - B16^2/A11

  Sign convention: every K_ij is written "coupling term minus the N_ss-condensation term" (the book writes some,
  e.g. K13, with the opposite overall sign; only the pairing with the strains matters and this pairing is the
  one above). ``A44 = sum_k h_k (G13 sin^2 theta_k + G23 cos^2 theta_k)`` (no shear-correction factor), the
  transverse-shear stiffness of ``N_nx = A44 gamma_nx``.
* **Thermal resultants** per unit uniform temperature rise: ``N_T = sum_k Qbar_k alpha_k h_k`` and
  ``M_T = sum_k Qbar_k alpha_k (z_k^2 - z_{k+1}^2)/2`` with ``alpha = (alpha_s, alpha_x, gamma_sx)``. The
  reduced (``N_ss = 0``) ones are ``n_T = N_T,x - A12/A11 N_T,s``, ``n_sT = N_T,6 - A16/A11 N_T,s``,
  ``m_T = M_T,x - B12/A11 N_T,s``, ``m_sT = M_T,6 - B16/A11 N_T,s`` (isotropic: ``n_T = E alpha h``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .section import FloatArray

__all__ = ["LaminateError", "Material", "Ply", "Laminate", "parse_stacking", "REDUCED_STRAIN_NAMES"]

#: Order of the wall strains/resultants of :meth:`Laminate.reduced_stiffness`.
REDUCED_STRAIN_NAMES: tuple[str, ...] = ("eps0", "gamma0", "kappa_xx", "kappa_sx")


class LaminateError(ValueError):
    """Invalid material, ply or stacking-sequence input."""


def _check_finite(owner: str, name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise LaminateError(f"{owner}.{name} = {value!r} is not a number") from exc
    if not math.isfinite(v):
        raise LaminateError(f"{owner}.{name} = {value!r} is not finite")
    return v


@dataclass
class Material:
    """Orthotropic ply material (1 = fibre, 2 = in-plane transverse, 3 = through-thickness), SI units.

    ``E3``, ``G13``, ``nu23`` default to ``E2``, ``G12``, ``nu12`` (transversely isotropic) and ``G23`` to
    ``E2 / (2 (1 + nu23))``. ``alpha1``, ``alpha2`` (1/K), conductivities ``k1`` (fibre), ``k2`` (transverse)
    (W/(m K)) and specific heat ``c`` (J/(kg K)) are optional.
    """

    name: str
    E1: float
    E2: float
    G12: float
    nu12: float
    rho: float
    E3: float | None = None
    G13: float | None = None
    G23: float | None = None
    nu23: float | None = None
    alpha1: float = 0.0
    alpha2: float = 0.0
    k1: float = 0.0
    k2: float = 0.0
    c: float = 0.0

    def __post_init__(self) -> None:
        if self.E3 is None:
            self.E3 = self.E2
        if self.G13 is None:
            self.G13 = self.G12
        if self.nu23 is None:
            self.nu23 = self.nu12
        if self.G23 is None:
            self.G23 = self.E2 / (2.0 * (1.0 + self.nu23))
        self.validate()

    def validate(self) -> None:
        """Raise :class:`LaminateError` naming the constant, its value and the violated condition."""
        owner = f"Material {self.name!r}"
        v: dict[str, float] = {}  # the constants as checked floats (also stored back as such)
        for key in ("E1", "E2", "E3", "G12", "G13", "G23", "nu12", "nu23", "rho", "alpha1", "alpha2", "k1", "k2", "c"):
            v[key] = _check_finite(owner, key, getattr(self, key))
            setattr(self, key, v[key])
        for key in ("E1", "E2", "E3", "G12", "G13", "G23", "rho"):
            if v[key] <= 0.0:
                raise LaminateError(f"{owner}: {key} = {v[key]!r} violates {key} > 0")
        for key in ("k1", "k2", "c"):
            if v[key] < 0.0:
                raise LaminateError(f"{owner}: {key} = {v[key]!r} violates {key} >= 0")
        det = 1.0 - v["nu12"] ** 2 * v["E2"] / v["E1"]
        if det <= 0.0:
            raise LaminateError(
                f"{owner}: nu12 = {v['nu12']!r} violates the plane-stress positive-definiteness condition "
                f"1 - nu12^2 E2/E1 > 0 (got {det:.6g}); |nu12| must be < sqrt(E1/E2) = "
                f"{math.sqrt(v['E1'] / v['E2']):.6g}"
            )
        if abs(v["nu23"]) >= 1.0:
            raise LaminateError(f"{owner}: nu23 = {v['nu23']!r} violates |nu23| < 1")

    @classmethod
    def isotropic(
        cls, name: str, E: float, nu: float, rho: float, alpha: float = 0.0, k: float = 0.0, c: float = 0.0
    ) -> Material:
        """Isotropic material, ``G = E / (2 (1 + nu))`` for every shear modulus."""
        g = E / (2.0 * (1.0 + nu))
        return cls(name, E, E, g, nu, rho, E3=E, G13=g, G23=g, nu23=nu, alpha1=alpha, alpha2=alpha, k1=k, k2=k, c=c)

    def Q(self) -> FloatArray:
        """Reduced (plane-stress) stiffness in the material axes, ordering (1, 2, 6)."""
        nu21 = self.nu12 * self.E2 / self.E1
        d = 1.0 - self.nu12 * nu21
        return np.array(
            [
                [self.E1 / d, self.nu12 * self.E2 / d, 0.0],
                [self.nu12 * self.E2 / d, self.E2 / d, 0.0],
                [0.0, 0.0, self.G12],
            ]
        )


@dataclass
class Ply:
    """One ply: material, thickness (m) and angle (degrees, measured from s toward the beam axis)."""

    material: Material
    thickness: float
    angle: float


class Laminate:
    """Laminated wall (classical lamination theory), plies listed outermost first; see the module docstring."""

    def __init__(self, plies: Sequence[Ply]) -> None:
        plies = list(plies)
        if not plies:
            raise LaminateError("Laminate needs at least one ply, got none")
        for i, ply in enumerate(plies):
            t = _check_finite(f"Ply {i}", "thickness", ply.thickness)
            if t <= 0.0:
                raise LaminateError(f"Ply {i}: thickness = {ply.thickness!r} violates thickness > 0")
            _check_finite(f"Ply {i}", "angle", ply.angle)
            if not isinstance(ply.material, Material):
                raise LaminateError(f"Ply {i}: material must be a Material, got {type(ply.material).__name__}")
        self.plies: list[Ply] = plies
        thicknesses = np.array([p.thickness for p in plies], dtype=float)
        self.thickness: float = float(thicknesses.sum())
        #: ply interfaces, z[0] = +h/2 (outer surface) ... z[-1] = -h/2.
        self.z: FloatArray = self.thickness / 2.0 - np.concatenate([[0.0], np.cumsum(thicknesses)])
        zt, zb = self.z[:-1], self.z[1:]
        self.Qbar: FloatArray = np.array([_qbar(p.material.Q(), p.angle) for p in plies])  # (n, 3, 3)
        self.A: FloatArray = np.einsum("kij,k->ij", self.Qbar, zt - zb)
        self.B: FloatArray = np.einsum("kij,k->ij", self.Qbar, (zt**2 - zb**2) / 2.0)
        self.D: FloatArray = np.einsum("kij,k->ij", self.Qbar, (zt**3 - zb**3) / 3.0)
        th = np.radians([p.angle for p in plies])
        g13 = np.array([p.material.G13 for p in plies])
        g23 = np.array([p.material.G23 for p in plies])
        #: transverse shear stiffness A44 = sum h_k (G13 sin^2 + G23 cos^2) (theta from s; docs/theory.md §S2).
        self.A44: float = float(np.sum((zt - zb) * (g13 * np.sin(th) ** 2 + g23 * np.cos(th) ** 2)))
        rho = np.array([p.material.rho for p in plies])
        self.m0: float = float(np.sum(rho * (zt - zb)))
        self.m1: float = float(np.sum(rho * (zt**2 - zb**2) / 2.0))
        self.m2: float = float(np.sum(rho * (zt**3 - zb**3) / 3.0))
        self._reduce()

    # ------------------------------------------------------------------ reduced stiffnesses (docs/theory.md §S2)
    def _reduce(self) -> None:
        A, B, D = self.A, self.B, self.D
        a11 = A[0, 0]
        self.K11 = float(A[1, 1] - A[0, 1] ** 2 / a11)
        self.K12 = float(A[1, 2] - A[0, 1] * A[0, 2] / a11)
        self.K13 = float(B[1, 2] - A[0, 1] * B[0, 2] / a11)
        self.K14 = float(B[1, 1] - A[0, 1] * B[0, 1] / a11)
        self.K22 = float(A[2, 2] - A[0, 2] ** 2 / a11)
        self.K23 = float(B[2, 2] - A[0, 2] * B[0, 2] / a11)
        self.K24 = float(B[1, 2] - A[0, 2] * B[0, 1] / a11)
        self.K43 = float(D[1, 2] - B[0, 1] * B[0, 2] / a11)
        self.K44 = float(D[1, 1] - B[0, 1] ** 2 / a11)
        self.K53 = float(D[2, 2] - B[0, 2] ** 2 / a11)

    def reduced_stiffness(self) -> FloatArray:
        """4x4 wall matrix ``Kw`` over :data:`REDUCED_STRAIN_NAMES` (module docstring)."""
        return np.array(
            [
                [self.K11, self.K12, self.K14, self.K13],
                [self.K12, self.K22, self.K24, self.K23],
                [self.K14, self.K24, self.K44, self.K43],
                [self.K13, self.K23, self.K43, self.K53],
            ]
        )

    @property
    def ABD(self) -> FloatArray:
        """6x6 ``[[A, B], [B, D]]``."""
        return np.block([[self.A, self.B], [self.B, self.D]])

    # ------------------------------------------------------------------ thermal
    def thermal_resultants(self) -> tuple[FloatArray, FloatArray]:
        """Unreduced ``(N_T, M_T)`` (3,) each, per unit uniform temperature rise (N/(m K), N/K).

        Isotropic ply: ``N_T = E alpha h / (1 - nu) [1, 1, 0]``.
        """
        zt, zb = self.z[:-1], self.z[1:]
        alpha = np.array([_alpha_bar(p.material.alpha1, p.material.alpha2, p.angle) for p in self.plies])
        qa = np.einsum("kij,kj->ki", self.Qbar, alpha)
        n_t: FloatArray = np.einsum("ki,k->i", qa, zt - zb)
        m_t: FloatArray = np.einsum("ki,k->i", qa, (zt**2 - zb**2) / 2.0)
        return n_t, m_t

    def reduced_thermal_all(self) -> FloatArray:
        """Reduced (``N_ss = 0``) thermal resultants ``[n_T, n_sT, m_T, m_sT]`` per unit temperature rise.

        Conjugate to :data:`REDUCED_STRAIN_NAMES`; see the module docstring.
        """
        n_t, m_t = self.thermal_resultants()
        a11 = self.A[0, 0]
        return np.array(
            [
                n_t[1] - self.A[0, 1] / a11 * n_t[0],
                n_t[2] - self.A[0, 2] / a11 * n_t[0],
                m_t[1] - self.B[0, 1] / a11 * n_t[0],
                m_t[2] - self.B[0, 2] / a11 * n_t[0],
            ]
        )

    def reduced_thermal(self) -> tuple[float, float]:
        """``(n_T, m_T)``: reduced axial thermal force (N/(m K)) and moment (N/K) per unit temperature rise.

        These enter the beam thermal loads ``T^T = oint n_T dT ds`` etc. (docs/theory.md §S3; Ko & Kim eq. (5)).
        Isotropic: ``n_T = E alpha h`` exactly.
        """
        r = self.reduced_thermal_all()
        return float(r[0]), float(r[2])

    def conductivity(self) -> tuple[float, float]:
        """Through-thickness averaged conductivities ``(k_s, k_x)`` (W/(m K)) along the contour and the axis."""
        th = np.radians([p.angle for p in self.plies])
        t = np.array([p.thickness for p in self.plies])
        k1 = np.array([p.material.k1 for p in self.plies])
        k2 = np.array([p.material.k2 for p in self.plies])
        c2, s2 = np.cos(th) ** 2, np.sin(th) ** 2
        k_s = float(np.sum(t * (k1 * c2 + k2 * s2)) / self.thickness)
        k_x = float(np.sum(t * (k1 * s2 + k2 * c2)) / self.thickness)
        return k_s, k_x

    def c_rho(self) -> float:
        """Areal heat capacity ``sum rho_k c_k h_k`` (J/(m^2 K))."""
        return float(sum(p.material.rho * p.material.c * p.thickness for p in self.plies))

    def mirrored(self) -> Laminate:
        """Same stack with every ply angle negated (used for Librescu's CAS walls)."""
        return Laminate([Ply(p.material, p.thickness, -p.angle) for p in self.plies])

    def __repr__(self) -> str:
        angles = "/".join(f"{p.angle:g}" for p in self.plies)
        return f"Laminate([{angles}] from s, h={self.thickness:.6g} m)"


def _qbar(Q: FloatArray, angle_deg: float) -> FloatArray:
    """Transformed reduced stiffness for a ply at ``angle_deg`` from axis 1 (= s) toward axis 2 (= x)."""
    th = math.radians(angle_deg)
    c, s = math.cos(th), math.sin(th)
    q11, q12, q22, q66 = Q[0, 0], Q[0, 1], Q[1, 1], Q[2, 2]
    c2, s2 = c * c, s * s
    b11 = q11 * c2 * c2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * s2 * s2
    b12 = (q11 + q22 - 4.0 * q66) * s2 * c2 + q12 * (s2 * s2 + c2 * c2)
    b22 = q11 * s2 * s2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * c2 * c2
    b16 = (q11 - q12 - 2.0 * q66) * s * c2 * c + (q12 - q22 + 2.0 * q66) * s2 * s * c
    b26 = (q11 - q12 - 2.0 * q66) * s2 * s * c + (q12 - q22 + 2.0 * q66) * s * c2 * c
    b66 = (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2)
    return np.array([[b11, b12, b16], [b12, b22, b26], [b16, b26, b66]])


def _alpha_bar(alpha1: float, alpha2: float, angle_deg: float) -> FloatArray:
    """Thermal expansion ``(alpha_s, alpha_x, gamma_sx)`` of a ply at ``angle_deg`` from s (engineering shear)."""
    th = math.radians(angle_deg)
    c, s = math.cos(th), math.sin(th)
    return np.array([alpha1 * c * c + alpha2 * s * s, alpha1 * s * s + alpha2 * c * c, 2.0 * (alpha1 - alpha2) * s * c])


_STACK_RE = re.compile(r"^\[(?P<body>[^\[\]]+)\]\s*(?P<rep>\d+)?\s*(?P<sym>[sS])?\s*(?P<tot>[tT])?$")
_ANGLE_RE = re.compile(r"^(?P<pm>±|\+-|\+/-|-\+|∓)?\s*(?P<val>[+-]?\d+(?:\.\d*)?|[+-]?\.\d+)$")


def parse_stacking(text: str, material: Material, ply_thickness: float, angle_from: str = "s") -> list[Ply]:
    """Parse a stacking-sequence string into plies (outermost first).

    Grammar: ``[a1/a2/.../ak]`` optionally followed by a repeat count ``n`` and/or ``s`` (symmetric about
    the mid-surface), e.g. ``"[45/-45]s"`` -> 45/-45/-45/45, ``"[15]6"`` -> six plies of 15,
    ``"[0/90]2s"`` -> 0/90/0/90/90/0/90/0, ``"[45/-45]"`` -> 45/-45; ``±45`` (or ``+-45``) expands to 45/-45.
    ``angle_from="s"`` (default, Librescu): angles from the contour s toward the axis; ``angle_from="axis"``:
    angles from the beam axis, converted with ``theta_s = 90 - theta_axis``.
    """
    if angle_from not in ("s", "axis"):
        raise LaminateError(f"angle_from = {angle_from!r}: expected 's' or 'axis'")
    expected = (
        "expected a stacking sequence like '[45/-45]s', '[0/45/-45/90]s', '[15]6' or '[0/90]2s': "
        "angles in degrees separated by '/' inside brackets, then an optional repeat count and 's'"
    )
    if not isinstance(text, str):
        raise LaminateError(f"stacking sequence {text!r} is not a string; {expected}")
    m = _STACK_RE.match(text.strip().replace(" ", ""))
    if m is None:
        raise LaminateError(f"cannot parse stacking sequence {text!r}; {expected}")
    angles: list[float] = []
    for token in m.group("body").split("/"):
        a = _ANGLE_RE.match(token.strip())
        if a is None:
            raise LaminateError(f"cannot parse ply angle {token!r} in stacking sequence {text!r}; {expected}")
        val = float(a.group("val"))
        pm = a.group("pm")
        if pm in ("±", "+-", "+/-"):
            angles += [abs(val), -abs(val)]
        elif pm in ("∓", "-+"):
            angles += [-abs(val), abs(val)]
        else:
            angles.append(val)
    rep = int(m.group("rep")) if m.group("rep") else 1
    if rep < 1:
        raise LaminateError(f"repeat count {rep} in stacking sequence {text!r} must be >= 1; {expected}")
    angles = angles * rep
    if m.group("sym"):
        angles = angles + angles[::-1]
    if angle_from == "axis":
        angles = [90.0 - a for a in angles]
    t = _check_finite("parse_stacking", "ply_thickness", ply_thickness)
    if t <= 0.0:
        raise LaminateError(f"parse_stacking: ply_thickness = {ply_thickness!r} violates ply_thickness > 0")
    return [Ply(material, t, a) for a in angles]
