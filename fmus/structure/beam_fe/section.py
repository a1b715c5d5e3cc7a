"""Cross-section properties of the thin-walled boom.

The beam element (``element.py``) is driven entirely by a 6x6 *section stiffness matrix* over the generalized
strains ``STRAIN_NAMES`` and by per-length mass coefficients, so that a later Librescu-Song composite section
(Librescu & Song, *Thin-Walled Composite Beams*, Springer 2006, ch. 2-4; Ko & Kim eqs. (3)-(6)) only has to
supply a different :class:`CrossSection`.

Generalized strains (DOFs ``[u, V, W, psi_V, psi_W, phi]``, rotations "slope-like")::

    eps = [u', gamma_V, gamma_W, phi', kappa_V, kappa_W]
        = [u', V' - psi_V, W' - psi_W, phi', psi_V', psi_W']

with the axial strain of a wall fibre at (y, z): ``eps_xx = u' - y psi_V' - z psi_W'`` (the beam form of the
first of Ko & Kim eqs. (4) for a circular contour, where F_w = a = 0). The generalized stresses are

    sigma = A eps - sigma_T,   sigma_T = [N_T, 0, 0, 0, -M_T_V, -M_T_W],

    N_T = int E alpha (T - T_ref) dA,
    M_T_V = int E alpha (T - T_ref) y dA,   M_T_W = int E alpha (T - T_ref) z dA,

and the strain energy is ``U = 1/2 int (eps^T A eps - 2 eps^T sigma_T) dx`` (Ko & Kim eq. (6) integrated over
the contour). For a free beam sigma = 0 gives ``kappa_V = -M_T_V / EI``: the boom bends away from the hot
+Y side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Names of the generalized strains, the row/column order of :attr:`CrossSection.stiffness`.
STRAIN_NAMES: tuple[str, ...] = ("u'", "gamma_V", "gamma_W", "phi'", "kappa_V", "kappa_W")

#: Names of the nodal degrees of freedom, in their per-node order.
DOF_NAMES: tuple[str, ...] = ("u", "V", "W", "psi_V", "psi_W", "phi")


@dataclass
class CrossSection:
    """Section stiffness and inertia per unit length.

    Attributes
    ----------
    stiffness:
        Symmetric 6x6 matrix ``A`` (SI) over :data:`STRAIN_NAMES`; generalized stresses ``A eps - sigma_T``.
        Isotropic tube: ``diag(EA, kGA, kGA, GJ, EI, EI)``; a Librescu-Song composite section fills the
        coupling terms (a17, a25, a34, ... in Librescu's notation, re-ordered to :data:`STRAIN_NAMES`).
    mass_per_length:
        ``m`` (kg/m), acting on u, V and W.
    rotary_inertia_V, rotary_inertia_W:
        Rotary inertia per length (kg m) of the rotations psi_V and psi_W (``rho I``; 0 switches them off).
    polar_inertia:
        Polar mass moment per length (kg m) acting on the twist phi (``rho J``).
    """

    stiffness: np.ndarray
    mass_per_length: float
    rotary_inertia_V: float
    rotary_inertia_W: float
    polar_inertia: float
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        a = np.array(self.stiffness, dtype=float)
        if a.shape != (6, 6):
            raise ValueError(f"CrossSection.stiffness must be 6x6 over {STRAIN_NAMES}, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("CrossSection.stiffness contains non-finite entries")
        if not np.allclose(a, a.T, rtol=1e-12, atol=0.0):
            raise ValueError("CrossSection.stiffness must be symmetric")
        self.stiffness = 0.5 * (a + a.T)
        for name in ("mass_per_length", "rotary_inertia_V", "rotary_inertia_W", "polar_inertia"):
            value = float(getattr(self, name))
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"CrossSection.{name} = {value!r} is out of range: must be finite and >= 0")
            setattr(self, name, value)
        if self.mass_per_length <= 0.0:
            raise ValueError(f"CrossSection.mass_per_length = {self.mass_per_length!r} must be > 0")

    def mass_matrix(self) -> np.ndarray:
        """Section inertia matrix (6x6) over the DOF fields :data:`DOF_NAMES`.

        Kinetic energy per length ``T = 1/2 qdot^T M_s qdot`` with
        ``M_s = diag(m, m, m, rho I_V, rho I_W, rho J)``
        (Librescu & Song's b1, b4+b14, b5+b15, I_p; structure notes §2.5).
        """
        m = self.mass_per_length
        return np.diag([m, m, m, self.rotary_inertia_V, self.rotary_inertia_W, self.polar_inertia])


def circular_tube(E: float, nu: float, rho: float, R: float, h: float,
                  shear_correction: float = 0.5) -> CrossSection:
    """Isotropic thin-walled circular tube (mid-radius ``R``, wall ``h``).

    Thin-wall formulas: ``A = 2 pi R h``, ``I = pi R^3 h`` (both axes), ``J = 2 pi R^3 h``,
    ``G = E / (2 (1 + nu))``. Stiffness ``diag(EA, k G A, k G A, G J, E I, E I)``; the shear correction
    ``k = 0.5`` is the classical thin circular tube value (Cowper 1966: k = 2(1+nu)/(4+3nu) -> ~0.53;
    Timoshenko's 0.5). Librescu-Song's wall theory with transverse shear A44 gives k = 1 instead (notes §2.4).
    Inertia: ``m = rho A``, ``rho I`` on each rotation and ``rho J`` on twist.
    """
    area = 2.0 * math.pi * R * h
    inertia = math.pi * R**3 * h
    polar = 2.0 * math.pi * R**3 * h
    shear_modulus = E / (2.0 * (1.0 + nu))
    stiffness = np.diag([
        E * area,
        shear_correction * shear_modulus * area,
        shear_correction * shear_modulus * area,
        shear_modulus * polar,
        E * inertia,
        E * inertia,
    ])
    return CrossSection(
        stiffness=stiffness,
        mass_per_length=rho * area,
        rotary_inertia_V=rho * inertia,
        rotary_inertia_W=rho * inertia,
        polar_inertia=rho * polar,
        info={"kind": "circular_tube", "E": E, "nu": nu, "G": shear_modulus, "rho": rho, "R": R, "h": h,
              "A": area, "I": inertia, "J": polar, "shear_correction": shear_correction},
    )
