"""Input parameters of the boom model (HST solar-array boom defaults, Ko & Kim Table 2, SI units)."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import ClassVar

from .section import CrossSection, circular_tube


class ParameterError(ValueError):
    """Invalid model parameter; the message names the parameter, its value and the valid range."""


def _fmt(value: object) -> str:
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return repr(float(value)) if not isinstance(value, numbers.Integral) else repr(int(value))
    return repr(value)


@dataclass
class BeamParams:
    """Clamped-free tube boom with a tip point mass.

    Defaults: HST boom (Thornton & Kim 1993 data as used by Ko & Kim, Table 2): steel tube R = 10.92 mm,
    h = 0.235 mm, L = 5.91 m, tip mass 1.734 kg. First bending frequency 0.190 Hz (notes thermal §1.4).
    """

    E: float = 1.93e11
    nu: float = 0.3
    rho: float = 7010.0
    R: float = 1.092e-2
    h: float = 2.35e-4
    L: float = 5.91
    tip_mass: float = 1.734
    zeta: float = 0.0
    shear_correction: float = 0.5
    rotary_inertia: bool = True
    Omega: float = 0.0
    inertial_damping: bool = False
    n_el: int = 30

    PARAMETER_INFO: ClassVar[dict[str, tuple[str, str]]] = {
        "E": ("Pa", "Young's modulus of the tube wall"),
        "nu": ("1", "Poisson's ratio of the tube wall"),
        "rho": ("kg/m3", "density of the tube wall"),
        "R": ("m", "mid-wall radius of the tube"),
        "h": ("m", "wall thickness of the tube"),
        "L": ("m", "boom length (clamped root to free tip)"),
        "tip_mass": ("kg", "point mass at the free tip (translations only)"),
        "zeta": ("1", "modal damping ratio applied to every mode"),
        "shear_correction": ("1", "transverse shear correction factor k (0.5 for a thin circular tube)"),
        "rotary_inertia": ("1", "include the rotary inertia rho*I of the section rotations"),
        "Omega": ("rad/s", "spin rate about the boom axis X (sign = sense; equations in the rotating frame)"),
        "inertial_damping": ("1", "modal damping acting on the inertial velocity (default: on the body-frame "
                             "velocity, material damping)"),
        "n_el": ("1", "number of 3-node beam elements"),
    }

    def _fail(self, name: str, value: object, rule: str) -> ParameterError:
        unit = self.PARAMETER_INFO[name][0]
        unit_txt = "" if unit == "1" else f" {unit}"
        return ParameterError(f"{name} = {_fmt(value)}{unit_txt} is out of range: {rule}")

    def validate(self) -> BeamParams:
        """Check every field; raise :class:`ParameterError` naming the first bad one. Returns ``self``."""
        rules = {
            "E": ("must be > 0", lambda v: v > 0.0),
            "nu": ("must be -1 < nu < 0.5", lambda v: -1.0 < v < 0.5),
            "rho": ("must be > 0", lambda v: v > 0.0),
            "R": ("must be > 0", lambda v: v > 0.0),
            "h": ("must be > 0", lambda v: v > 0.0),
            "L": ("must be > 0", lambda v: v > 0.0),
            "tip_mass": ("must be >= 0", lambda v: v >= 0.0),
            "zeta": ("must be 0 <= zeta < 1", lambda v: 0.0 <= v < 1.0),
            "shear_correction": ("must be > 0", lambda v: v > 0.0),
            "Omega": ("must be finite", lambda v: True),
        }
        for name, (rule, ok) in rules.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise self._fail(name, value, f"must be a finite real number and {rule[5:]}")
            if not math.isfinite(float(value)):
                raise self._fail(name, value, f"must be finite and {rule[5:]}")
            if not ok(float(value)):
                raise self._fail(name, value, rule)
        for flag in ("rotary_inertia", "inertial_damping"):
            value = getattr(self, flag)
            if not isinstance(value, bool | int) or value not in (0, 1):
                raise self._fail(flag, value, "must be True or False")
        n_el = self.n_el
        if isinstance(n_el, bool) or not isinstance(n_el, numbers.Integral) or int(n_el) < 1:
            raise self._fail("n_el", n_el, "must be an integer >= 1")
        return self

    def section(self) -> CrossSection:
        """Cross-section of the isotropic tube (rotary inertias zeroed when ``rotary_inertia`` is False)."""
        sec = circular_tube(float(self.E), float(self.nu), float(self.rho), float(self.R), float(self.h),
                            shear_correction=float(self.shear_correction))
        if not self.rotary_inertia:
            sec = dataclasses.replace(sec, rotary_inertia_V=0.0, rotary_inertia_W=0.0)
        return sec
