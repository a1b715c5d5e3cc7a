"""Input parameters of the boom model (HST solar-array boom defaults, Ko & Kim Table 2, SI units)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from parameter_schema import DeclaredParameters, ParameterError, parameter

from .section import CrossSection, circular_tube

__all__ = ["BeamParams", "ParameterError"]


@dataclass
class BeamParams(DeclaredParameters):
    """Clamped-free tube boom with a tip point mass.

    Defaults: HST boom (Thornton & Kim 1993 data as used by Ko & Kim, Table 2): steel tube R = 10.92 mm,
    h = 0.235 mm, L = 5.91 m, tip mass 1.734 kg. First bending frequency 0.190 Hz (docs/theory.md §T5).
    Each field is declared once with its unit, valid range and description
    (:func:`parameter_schema.parameter`); :meth:`validate` checks them in this order.
    """

    E: float = parameter(1.93e11, "Pa", "Young's modulus of the tube wall", gt=0.0)
    nu: float = parameter(0.3, "1", "Poisson's ratio of the tube wall", gt=-1.0, lt=0.5)
    rho: float = parameter(7010.0, "kg/m3", "density of the tube wall", gt=0.0)
    R: float = parameter(1.092e-2, "m", "mid-wall radius of the tube", gt=0.0)
    h: float = parameter(2.35e-4, "m", "wall thickness of the tube", gt=0.0)
    L: float = parameter(5.91, "m", "boom length (clamped root to free tip)", gt=0.0)
    tip_mass: float = parameter(1.734, "kg", "point mass at the free tip (translations only)", ge=0.0)
    zeta: float = parameter(0.0, "1", "modal damping ratio applied to every mode", ge=0.0, lt=1.0)
    shear_correction: float = parameter(
        0.5, "1", "transverse shear correction factor k (0.5 for a thin circular tube)", gt=0.0
    )
    rotary_inertia: bool = parameter(True, "1", "include the rotary inertia rho*I of the section rotations")
    Omega: float = parameter(
        0.0, "rad/s", "spin rate about the boom axis X (sign = sense; equations in the rotating frame)"
    )
    inertial_damping: bool = parameter(
        False,
        "1",
        "modal damping acting on the inertial velocity (default: on the body-frame velocity, material damping)",
    )
    n_el: int = parameter(30, "1", "number of 3-node beam elements", ge=1, build_time=True)

    def section(self) -> CrossSection:
        """Cross-section of the isotropic tube (rotary inertias zeroed when ``rotary_inertia`` is False)."""
        sec = circular_tube(
            float(self.E),
            float(self.nu),
            float(self.rho),
            float(self.R),
            float(self.h),
            shear_correction=float(self.shear_correction),
        )
        if not self.rotary_inertia:
            sec = dataclasses.replace(sec, rotary_inertia_V=0.0, rotary_inertia_W=0.0)
        return sec
