"""Cross-section properties of the thin-walled boom.

The beam element (``element.py``) is driven entirely by a symmetric 7x7 *section stiffness matrix* over the
canonical generalized strains :data:`STRAIN_NAMES_7` (Librescu & Song, *Thin-Walled Composite Beams*, Springer
2006, ch. 2-4; docs/theory.md §S2; Ko & Kim eqs. (3)-(6)) and by per-length inertia coefficients, so a
composite (CUS / CAS, any coupling) section only has to supply a different :class:`CrossSection`.

Nodal DOFs ``[u, V, W, psi_V, psi_W, phi, theta_w]`` (rotations "slope-like", ``theta_w = phi'`` the nodal
twist rate that carries the primary warping). Axial displacement of a wall point
``u - y psi_V - z psi_W - phi' F_w(s)``, and the generalized strains are::

    eps = [extension, bending_V, bending_W, shear_V, shear_W, warping, twist]
        = [u', psi_V', psi_W', V' - psi_V, W' - psi_W, -phi'', phi']

with conjugate generalized stresses ``sigma = A eps - sigma_T`` = [N, M_V, M_W, Q_V, Q_W, B_w, M_t] and

    sigma_T = [N_T, -M_T_V, -M_T_W, 0, 0, B_w^T, 0],
    N_T = int E alpha (T - T_ref) dA,   M_T_V = int E alpha (T - T_ref) y dA,   M_T_W = ... z dA,
    B_w^T = int E alpha (T - T_ref) F_w dA   (thermal bimoment; docs/theory.md §S3, zero for a circular tube).

Strain energy ``U = 1/2 int (eps^T A eps - 2 eps^T sigma_T) dx``. For a free beam sigma = 0 gives
``kappa_V = -M_T_V / EI``: the boom bends away from the hot +Y side. Isotropic tube:
``A = diag(EA, EI, EI, kGA, kGA, 0, GJ)`` (F_w = 0: no warping rigidity).

The legacy 6-strain order :data:`STRAIN_NAMES` ``[u', gamma_V, gamma_W, phi', kappa_V, kappa_W]`` is still
accepted (a 6x6 ``stiffness`` is converted, with zero warping row/column), and
:attr:`CrossSection.stiffness6` returns the legacy view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

#: Array types of beam_fe: float64 arrays; float64 or np.longdouble arrays where a function also runs in
#: extended precision (the element matrices of the refined static solve); index and mask arrays.
FloatArray: TypeAlias = npt.NDArray[np.float64]
RealArray: TypeAlias = npt.NDArray[np.floating[Any]]
IntArray: TypeAlias = npt.NDArray[np.intp]
BoolArray: TypeAlias = npt.NDArray[np.bool_]

#: Canonical generalized strains, the row/column order of :attr:`CrossSection.stiffness` (7x7):
#: ``[u', psi_V', psi_W', V' - psi_V, W' - psi_W, -phi'', phi']``.
STRAIN_NAMES_7: tuple[str, ...] = ("extension", "bending_V", "bending_W", "shear_V", "shear_W", "warping", "twist")

#: Legacy 6-strain order ``[u', V' - psi_V, W' - psi_W, phi', psi_V', psi_W']`` (accepted on input).
STRAIN_NAMES: tuple[str, ...] = ("u'", "gamma_V", "gamma_W", "phi'", "kappa_V", "kappa_W")

#: position in STRAIN_NAMES_7 of each legacy strain of STRAIN_NAMES
LEGACY_TO_7: tuple[int, ...] = (0, 3, 4, 6, 1, 2)

#: Names of the nodal degrees of freedom, in their per-node order (``theta_w = phi'``, the warping DOF).
DOF_NAMES: tuple[str, ...] = ("u", "V", "W", "psi_V", "psi_W", "phi", "theta_w")

#: Fields of the section inertia matrix :meth:`CrossSection.mass_matrix`.
INERTIA_FIELDS: tuple[str, ...] = ("u", "V", "W", "psi_V", "psi_W", "phi", "phi'")


def legacy_to_7(a6: npt.ArrayLike) -> FloatArray:
    """Re-order a 6x6 matrix over :data:`STRAIN_NAMES` into 7x7 over :data:`STRAIN_NAMES_7` (zero warping)."""
    a7 = np.zeros((7, 7))
    idx = np.array(LEGACY_TO_7)
    a7[np.ix_(idx, idx)] = np.asarray(a6, dtype=float)
    return a7


@dataclass
class CrossSection:
    """Section stiffness and inertia per unit length (SI).

    Attributes
    ----------
    stiffness:
        Symmetric positive semi-definite 7x7 matrix ``A = [a_ij]`` over :data:`STRAIN_NAMES_7` (N, N m, N m^2,
        N m^3 for the warping-twist/-bending terms, N m^4 for ``a66 = E Gamma``); generalized stresses
        ``A eps - sigma_T``. Every coupling is used by the element (a17 extension-twist, a25/a34
        bending-shear, a37 flap bending-twist, a14 extension-shear, ...). The 6x6 block without the warping
        row must be positive definite; ``a66 = 0`` (with a zero warping row) means no warping rigidity
        (circular tube), ``a66 > 0`` a warping-restrained root. A legacy 6x6 over :data:`STRAIN_NAMES` is
        converted on construction (``info["legacy_6x6"] = True``).
    mass_per_length:
        ``m`` (kg/m), acting on u, V and W.
    rotary_inertia_V, rotary_inertia_W:
        Rotary inertia per length (kg m) of the rotations psi_V and psi_W (``rho I``; 0 switches them off).
    polar_inertia:
        Polar mass moment per length (kg m) acting on the twist phi (``I_p``).
    warping_inertia:
        Warping inertia per length (kg m^3, i.e. kg m^4 per metre; Librescu's ``b10 + b18`` =
        ``rho int F_w^2 dA``), kinetic energy ``1/2 I_w (d phi'/dt)^2`` per length. Default 0.
    mass_couplings:
        Optional symmetric 7x7 *off-diagonal* inertia couplings over :data:`INERTIA_FIELDS`
        (e.g. b2, b3, b6 of an off-centroid or unsymmetric section); added to the diagonal inertia in
        :meth:`mass_matrix`, which must stay positive semi-definite. ``None`` = no couplings.
    """

    stiffness: FloatArray
    mass_per_length: float
    rotary_inertia_V: float
    rotary_inertia_W: float
    polar_inertia: float
    info: dict[str, Any] = field(default_factory=dict)
    warping_inertia: float = 0.0
    mass_couplings: FloatArray | None = None

    def __post_init__(self) -> None:
        a = np.array(self.stiffness, dtype=float)
        if a.shape == (6, 6):
            a = legacy_to_7(a)
            self.info = {**self.info, "legacy_6x6": True}
        if a.shape != (7, 7):
            raise ValueError(
                f"CrossSection.stiffness must be 7x7 over {STRAIN_NAMES_7} (or a legacy 6x6 over "
                f"{STRAIN_NAMES}), got shape {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError("CrossSection.stiffness contains non-finite entries")
        if not np.allclose(a, a.T, rtol=1e-12, atol=0.0):
            raise ValueError("CrossSection.stiffness must be symmetric")
        a = 0.5 * (a + a.T)
        keep = [0, 1, 2, 3, 4, 6]
        d = np.sqrt(np.abs(np.diag(a)))
        d = np.where(d > 0.0, d, 1.0)
        scaled = a / np.outer(d, d)
        if np.min(np.linalg.eigvalsh(scaled[np.ix_(keep, keep)])) <= 1e-12:
            raise ValueError("CrossSection.stiffness must be positive definite on the strains other than 'warping'")
        if a[5, 5] < 0.0 or (a[5, 5] == 0.0 and np.any(a[5] != 0.0)):
            raise ValueError(
                "CrossSection.stiffness: a66 (warping rigidity) must be >= 0, and a66 = 0 needs a zero warping row"
            )
        if a[5, 5] > 0.0 and np.min(np.linalg.eigvalsh(scaled)) <= -1e-12:
            raise ValueError("CrossSection.stiffness must be positive semi-definite")
        self.stiffness = a
        for name in ("mass_per_length", "rotary_inertia_V", "rotary_inertia_W", "polar_inertia", "warping_inertia"):
            value = float(getattr(self, name))
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"CrossSection.{name} = {value!r} is out of range: must be finite and >= 0")
            setattr(self, name, value)
        if self.mass_per_length <= 0.0:
            raise ValueError(f"CrossSection.mass_per_length = {self.mass_per_length!r} must be > 0")
        if self.mass_couplings is not None:
            c = np.array(self.mass_couplings, dtype=float)
            if c.shape != (7, 7) or not np.all(np.isfinite(c)) or not np.allclose(c, c.T, rtol=1e-12, atol=0.0):
                raise ValueError(f"CrossSection.mass_couplings must be a finite symmetric 7x7 over {INERTIA_FIELDS}")
            if np.any(np.diag(c) != 0.0):
                raise ValueError("CrossSection.mass_couplings must have a zero diagonal")
            self.mass_couplings = 0.5 * (c + c.T)
            ms = self.mass_matrix()
            dm = np.sqrt(np.where(np.diag(ms) > 0.0, np.diag(ms), 1.0))
            if np.min(np.linalg.eigvalsh(ms / np.outer(dm, dm))) < -1e-12:
                raise ValueError("CrossSection.mass_matrix() with mass_couplings is not positive semi-definite")

    @property
    def stiffness6(self) -> FloatArray:
        """Legacy 6x6 view over :data:`STRAIN_NAMES` (the warping row/column dropped)."""
        idx = np.array(LEGACY_TO_7)
        a6: FloatArray = self.stiffness[np.ix_(idx, idx)].copy()
        return a6

    @property
    def warping_rigidity(self) -> float:
        """``a66 = E Gamma`` (N m^4)."""
        return float(self.stiffness[5, 5])

    def mass_matrix(self) -> FloatArray:
        """Section inertia matrix (7x7) over :data:`INERTIA_FIELDS` ``[u, V, W, psi_V, psi_W, phi, phi']``.

        Kinetic energy per length ``T = 1/2 fdot^T M_s fdot`` with
        ``M_s = diag(m, m, m, rho I_V, rho I_W, I_p, I_w) + mass_couplings``
        (Librescu & Song's b1, b4+b14, b5+b15, I_p, b10+b18; docs/theory.md §S2).
        """
        m = self.mass_per_length
        ms: FloatArray = np.diag(
            [m, m, m, self.rotary_inertia_V, self.rotary_inertia_W, self.polar_inertia, self.warping_inertia]
        )
        if self.mass_couplings is not None:
            ms = ms + self.mass_couplings
        return ms


def circular_tube(E: float, nu: float, rho: float, R: float, h: float, shear_correction: float = 0.5) -> CrossSection:
    """Isotropic thin-walled circular tube (mid-radius ``R``, wall ``h``).

    Thin-wall formulas: ``A = 2 pi R h``, ``I = pi R^3 h`` (both axes), ``J = 2 pi R^3 h``,
    ``G = E / (2 (1 + nu))``. Stiffness over :data:`STRAIN_NAMES_7`
    ``diag(EA, E I, E I, k G A, k G A, 0, G J)`` (F_w = 0: no warping rigidity or inertia); the shear
    correction ``k = 0.5`` is the classical thin circular tube value (Cowper 1966: k = 2(1+nu)/(4+3nu) -> ~0.53;
    Timoshenko's 0.5). Librescu-Song's wall theory with transverse shear A44 gives k = 1 instead (docs/theory.md §S2).
    Inertia: ``m = rho A``, ``rho I`` on each rotation and ``rho J`` on twist.
    """
    area = 2.0 * math.pi * R * h
    inertia = math.pi * R**3 * h
    polar = 2.0 * math.pi * R**3 * h
    shear_modulus = E / (2.0 * (1.0 + nu))
    stiffness = np.diag(
        [
            E * area,
            E * inertia,
            E * inertia,
            shear_correction * shear_modulus * area,
            shear_correction * shear_modulus * area,
            0.0,
            shear_modulus * polar,
        ]
    )
    return CrossSection(
        stiffness=stiffness,
        mass_per_length=rho * area,
        rotary_inertia_V=rho * inertia,
        rotary_inertia_W=rho * inertia,
        polar_inertia=rho * polar,
        info={
            "kind": "circular_tube",
            "E": E,
            "nu": nu,
            "G": shear_modulus,
            "rho": rho,
            "R": R,
            "h": h,
            "A": area,
            "I": inertia,
            "J": polar,
            "shear_correction": shear_correction,
        },
    )
