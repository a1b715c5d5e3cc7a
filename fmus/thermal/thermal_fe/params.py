"""Parameters of the thin-walled boom thermal model (paper eq. (1), (2)); defaults: HST boom data (SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from parameter_schema import DeclaredParameters, ParameterError, parameter

from .eclipse import sun_fraction

__all__ = ["ThermalParams", "ParameterError"]


@dataclass
class ThermalParams(DeclaredParameters):
    """Thermal model parameters (SI units; angles in rad).

    Governing equation (paper eq. (1), per unit middle-surface area):
        rho c h dT/dt = h (k_x T_xx + k_s T_phiphi / R^2) + sigma eps (T_med^4 - T^4)
                        + alpha_s S0 s(t) max(cos(phi + Omega t), 0) c_beta(x),
    initial condition T = T0 (eq. (2)); s(t) is the sun fraction of an eclipse (thermal_fe.eclipse; 1 without).
    Each field is declared once with its unit, valid range and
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
    eclipse_start: float = parameter(
        0.0, "s", "start of the eclipse, in each orbit (t mod orbit_period); eclipse_end = eclipse_start: none", ge=0.0
    )
    eclipse_end: float = parameter(0.0, "s", "end of the eclipse, in each orbit; >= eclipse_start", ge=0.0)
    orbit_period: float = parameter(
        0.0, "s", "orbit period: the eclipse repeats every orbit; 0: one eclipse, no repeat", ge=0.0
    )
    penumbra: float = parameter(
        0.0, "s", "duration of the linear flux ramp at each end of the eclipse, inside it; 0: a sudden switch", ge=0.0
    )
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

    def validate(self) -> ThermalParams:
        """Each field against its declared range (:meth:`DeclaredParameters.validate`), then the eclipse window
        (thermal_fe.eclipse): it must end after it starts, fit the orbit, and hold both penumbra ramps."""
        super().validate()
        if self.eclipse_end < self.eclipse_start:
            raise ParameterError(
                f"eclipse_end = {self.eclipse_end!r} s is out of range: must be >= eclipse_start = "
                f"{self.eclipse_start!r} s"
            )
        if self.orbit_period > 0.0 and self.eclipse_end > self.orbit_period:
            raise ParameterError(
                f"orbit_period = {self.orbit_period!r} s is out of range: the eclipse (eclipse_end = "
                f"{self.eclipse_end!r} s) must fit in one orbit, orbit_period >= eclipse_end (or 0: no repeat)"
            )
        if self.eclipse_end > self.eclipse_start and 2.0 * self.penumbra > self.eclipse_end - self.eclipse_start:
            raise ParameterError(
                f"penumbra = {self.penumbra!r} s is out of range: the two ramps must fit in the eclipse, "
                f"penumbra <= (eclipse_end - eclipse_start) / 2 = {(self.eclipse_end - self.eclipse_start) / 2!r} s"
            )
        return self

    def sunlit(self) -> ThermalParams:
        """These parameters without the eclipse (the sun always on): the heating of the steady state about which
        the stability analyses linearize (Ko & Kim eq. (15): the steady-state perturbation temperature)."""
        import dataclasses

        return dataclasses.replace(self, eclipse_start=0.0, eclipse_end=0.0, penumbra=0.0)

    def sun_fraction(self, t: float) -> float:
        """The fraction of the solar flux at time ``t`` (thermal_fe.eclipse.sun_fraction)."""
        return sun_fraction(t, self.eclipse_start, self.eclipse_end, self.orbit_period, self.penumbra)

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
