"""Parameters of the thin-walled boom thermal model (paper eq. (1), (2)); defaults: HST boom data (SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from parameter_schema import DeclaredParameters, ParameterError, parameter

__all__ = ["ThermalParams", "ParameterError"]


@dataclass
class ThermalParams(DeclaredParameters):
    """Thermal model parameters (SI units; angles in rad).

    Governing equation (paper eq. (1), per unit middle-surface area):
        rho c h dT/dt = h (k_x T_xx + k_s T_phiphi / R^2) + sigma eps (T_med^4 - T^4)
                        + alpha_s S0 max(cos(phi + Omega t), 0) c_beta(x),
    initial condition T = T0 (eq. (2)). Each field is declared once with its unit, valid range and
    description (:func:`parameter_schema.parameter`); :meth:`validate` checks them in this order.
    """

    alpha_s: float = parameter(0.5, "1", "solar absorptivity of the outer surface", ge=0.0, le=1.0)
    S0: float = parameter(1350.0, "W/m2", "solar flux intensity", ge=0.0)
    sigma: float = parameter(5.670e-8, "W/(m2.K4)", "Stefan-Boltzmann constant", gt=0.0)
    epsilon: float = parameter(0.13, "1", "emissivity of the outer surface", ge=0.0, le=1.0)
    c: float = parameter(502.0, "J/(kg.K)", "specific heat of the wall", gt=0.0)
    rho: float = parameter(7010.0, "kg/m3", "density of the wall", gt=0.0)
    h: float = parameter(2.35e-4, "m", "wall thickness", gt=0.0)
    k: float = parameter(16.61, "W/(m.K)", "thermal conductivity of the wall", gt=0.0)
    k_x: float | None = parameter(None, "W/(m.K)", "axial conductivity; not given: k", gt=0.0, unset=None, kind=float)
    k_s: float | None = parameter(
        None, "W/(m.K)", "circumferential conductivity; not given: k", gt=0.0, unset=None, kind=float
    )
    R: float = parameter(1.092e-2, "m", "radius of the middle surface", gt=0.0)
    L: float = parameter(5.91, "m", "boom length", gt=0.0)
    beta: float = parameter(
        0.0, "rad", "angle between the sun rays and the plane normal to the boom axis", ge=-math.pi / 2, le=math.pi / 2
    )
    Omega: float = parameter(0.0, "rad/s", "spin rate about the boom axis")
    T0: float = parameter(290.0, "K", "initial temperature (eq. (2))", gt=0.0)
    T_med: float = parameter(0.0, "K", "temperature of the radiation environment", ge=0.0)
    T_root: float = parameter(
        math.nan, "K", "root temperature (Dirichlet at x = 0); not given: adiabatic root", gt=0.0, unset=math.nan
    )
    T_ref: float = parameter(
        math.nan, "K", "stress-free reference temperature of the thermal loads; not given: T0", gt=0.0, unset=math.nan
    )
    E: float = parameter(1.93e11, "Pa", "Young's modulus (thermal loads)", gt=0.0)
    alpha_T: float = parameter(1.692e-5, "1/K", "coefficient of thermal expansion")
    n_T: float | None = parameter(
        None,
        "N/(m.K)",
        "axial thermal force of the wall laminate per unit contour "
        "length and kelvin, reduced with N_ss = 0 (composite walls); not given: "
        "E alpha_T h (isotropic)",
        unset=None,
        kind=float,
    )
    coupled: bool = parameter(
        True,
        "1",
        "true: flux factor cos(beta - V'); false: cos(beta) (the FMU's variant: thermal.fmu or thermal_uncoupled.fmu)",
        fmi=False,
    )
    theta: float = parameter(
        0.5, "1", "theta of the time integrator (0.5 Crank-Nicolson, 1 backward Euler)", ge=0.5, le=1.0
    )
    n_x: int = parameter(30, "1", "number of axial elements (n_x + 1 stations)", ge=1, build_time=True)
    n_phi: int = parameter(24, "1", "number of circumferential elements", ge=8, multiple_of=4, build_time=True)
    newton_tol: float = parameter(1e-11, "K", "Newton convergence tolerance on max |dT|", gt=0.0)
    max_newton: int = parameter(50, "1", "maximum number of Newton iterations per step", ge=1)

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
