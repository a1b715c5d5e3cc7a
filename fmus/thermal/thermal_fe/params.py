"""Parameters of the thin-walled boom thermal model (paper eq. (1), (2)); defaults: HST boom data (SI)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import ClassVar

__all__ = ["ThermalParams", "ParameterError"]


class ParameterError(ValueError):
    """Invalid thermal parameter; the message names the parameter, its value and the valid range."""


@dataclass
class ThermalParams:
    """Thermal model parameters (SI units; angles in rad).

    Governing equation (paper eq. (1), per unit middle-surface area):
        rho c h dT/dt = h (k_x T_xx + k_s T_phiphi / R^2) + sigma eps (T_med^4 - T^4)
                        + alpha_s S0 max(cos(phi + Omega t), 0) c_beta(x),
    initial condition T = T0 (eq. (2)).
    """

    alpha_s: float = 0.5
    S0: float = 1350.0
    sigma: float = 5.670e-8
    epsilon: float = 0.13
    c: float = 502.0
    rho: float = 7010.0
    h: float = 2.35e-4
    k: float = 16.61
    k_x: float | None = None
    k_s: float | None = None
    R: float = 1.092e-2
    L: float = 5.91
    beta: float = 0.0
    Omega: float = 0.0
    T0: float = 290.0
    T_med: float = 0.0
    T_root: float = math.nan
    T_ref: float = math.nan
    E: float = 1.93e11
    alpha_T: float = 1.692e-5
    n_T: float | None = None
    coupled: bool = True
    theta: float = 0.5
    n_x: int = 30
    n_phi: int = 24
    newton_tol: float = 1e-11
    max_newton: int = 50

    PARAMETER_INFO: ClassVar[dict[str, tuple[str, str]]] = {
        "alpha_s": ("1", "solar absorptivity of the outer surface"),
        "S0": ("W/m2", "solar flux intensity"),
        "sigma": ("W/(m2.K4)", "Stefan-Boltzmann constant"),
        "epsilon": ("1", "emissivity of the outer surface"),
        "c": ("J/(kg.K)", "specific heat of the wall"),
        "rho": ("kg/m3", "density of the wall"),
        "h": ("m", "wall thickness"),
        "k": ("W/(m.K)", "thermal conductivity of the wall"),
        "k_x": ("W/(m.K)", "axial conductivity (None: k)"),
        "k_s": ("W/(m.K)", "circumferential conductivity (None: k)"),
        "R": ("m", "radius of the middle surface"),
        "L": ("m", "boom length"),
        "beta": ("rad", "angle between the sun rays and the plane normal to the boom axis"),
        "Omega": ("rad/s", "spin rate about the boom axis"),
        "T0": ("K", "initial temperature (eq. (2))"),
        "T_med": ("K", "temperature of the radiation environment"),
        "T_root": ("K", "root temperature (Dirichlet at x = 0); NaN: adiabatic root"),
        "T_ref": ("K", "stress-free reference temperature of the thermal loads; NaN: T0"),
        "E": ("Pa", "Young's modulus (thermal loads)"),
        "alpha_T": ("1/K", "coefficient of thermal expansion"),
        "n_T": ("N/(m.K)", "axial thermal force of the wall laminate per unit contour length and kelvin, "
                "reduced with N_ss = 0 (composite walls; None: E alpha_T h, isotropic)"),
        "coupled": ("1", "True: flux factor cos(beta - V'); False: cos(beta)"),
        "theta": ("1", "theta of the time integrator (0.5 Crank-Nicolson, 1 backward Euler)"),
        "n_x": ("1", "number of axial elements (n_x + 1 stations)"),
        "n_phi": ("1", "number of circumferential elements (multiple of 4, >= 8)"),
        "newton_tol": ("K", "Newton convergence tolerance on max |dT|"),
        "max_newton": ("1", "maximum number of Newton iterations per step"),
    }

    # name -> (check, text of the valid range); checked in this order after the finiteness test
    _RANGES: ClassVar[dict[str, tuple]] = {
        "alpha_s": (lambda v: 0.0 <= v <= 1.0, "must be in [0, 1]"),
        "epsilon": (lambda v: 0.0 <= v <= 1.0, "must be in [0, 1]"),
        "S0": (lambda v: v >= 0.0, "must be >= 0"),
        "sigma": (lambda v: v > 0.0, "must be > 0"),
        "c": (lambda v: v > 0.0, "must be > 0"),
        "rho": (lambda v: v > 0.0, "must be > 0"),
        "h": (lambda v: v > 0.0, "must be > 0"),
        "k": (lambda v: v > 0.0, "must be > 0"),
        "k_x": (lambda v: v > 0.0, "must be > 0 (or None)"),
        "k_s": (lambda v: v > 0.0, "must be > 0 (or None)"),
        "n_T": (lambda v: True, "must be finite (or None)"),
        "R": (lambda v: v > 0.0, "must be > 0"),
        "L": (lambda v: v > 0.0, "must be > 0"),
        "beta": (lambda v: -math.pi / 2 <= v <= math.pi / 2, "must be in [-pi/2, pi/2]"),
        "Omega": (lambda v: True, "must be finite"),
        "T0": (lambda v: v > 0.0, "must be > 0"),
        "T_med": (lambda v: v >= 0.0, "must be >= 0"),
        "T_root": (lambda v: v > 0.0, "must be > 0 (or NaN for an adiabatic root)"),
        "T_ref": (lambda v: v > 0.0, "must be > 0 (or NaN for T0)"),
        "E": (lambda v: v > 0.0, "must be > 0"),
        "alpha_T": (lambda v: True, "must be finite"),
        "theta": (lambda v: 0.5 <= v <= 1.0, "must be in [0.5, 1]"),
        "newton_tol": (lambda v: v > 0.0, "must be > 0"),
    }
    # optional parameters and their "not given" value (the FMUs and SSP files write 0 for it)
    OPTIONAL: ClassVar[dict[str, float | None]] = {"T_root": math.nan, "T_ref": math.nan, "k_x": None, "k_s": None,
                                                    "n_T": None}
    _NAN_ALLOWED: ClassVar[tuple[str, ...]] = ("T_root", "T_ref")
    _NONE_ALLOWED: ClassVar[tuple[str, ...]] = ("k_x", "k_s", "n_T")

    def _fail(self, name: str, value, rule: str) -> None:
        unit = self.PARAMETER_INFO[name][0]
        unit_txt = "" if unit == "1" else f" {unit}"
        raise ParameterError(f"{name} = {value}{unit_txt} is out of range: {rule}")

    def validate(self) -> ThermalParams:
        """Check every field; raise ParameterError naming the parameter, its value and the valid range."""
        for f in fields(self):
            name = f.name
            v = getattr(self, name)
            if name == "coupled":
                if not isinstance(v, bool | numbers.Integral):
                    self._fail(name, v, "must be a bool")
                continue
            if name in ("n_x", "n_phi", "max_newton"):
                if (isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v)
                        or v != int(v)):
                    self._fail(name, v, "must be a finite integer")
                v = int(v)
                if name == "n_x" and v < 1:
                    self._fail(name, v, "must be an integer >= 1")
                if name == "max_newton" and v < 1:
                    self._fail(name, v, "must be an integer >= 1")
                if name == "n_phi" and (v < 8 or v % 4 != 0):
                    self._fail(name, v, "must be an integer >= 8 and a multiple of 4")
                continue
            if v is None and name in self._NONE_ALLOWED:
                continue
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                self._fail(name, v, "must be a real number")
            v = float(v)
            if math.isnan(v) and name in self._NAN_ALLOWED:
                continue
            if not math.isfinite(v):
                self._fail(name, v, "must be finite")
            ok, rule = self._RANGES[name]
            if not ok(v):
                self._fail(name, v, rule)
        return self

    @property
    def k_axial(self) -> float:
        """Axial conductivity k_x (k if None)."""
        return float(self.k if self.k_x is None else self.k_x)

    @property
    def k_circ(self) -> float:
        """Circumferential conductivity k_s (k if None)."""
        return float(self.k if self.k_s is None else self.k_s)

    @property
    def T_reference(self) -> float:
        """Stress-free temperature of the thermal loads (T0 if T_ref is NaN)."""
        return float(self.T0 if math.isnan(self.T_ref) else self.T_ref)
