"""Thermal-flutter stability of the non-spinning boom: the one-mode criterion of Ko & Kim eqs. (14)-(15)
with its parameters taken from the FE models.

One bending mode q(t) psi(x) (eq. (14)) and the first-harmonic wall temperature as a first-order lag driven
by the slope (thermal-notes §3.1):

    q'' + 2 zeta omega_1 q' + omega_1^2 q = -omega_1^2 p,      tau p' + p = eta q

In units of 1/omega_1 the characteristic polynomial is the cubic (thermal-notes §3.2)

    lambda^3 + (kappa + 2 zeta) lambda^2 + (1 + 2 zeta kappa) lambda + kappa (1 + eta) = 0,

kappa = 1/(omega_1 tau). Routh–Hurwitz gives stability for -1 < eta < (2 zeta kappa^2 + 4 zeta^2 kappa +
2 zeta)/kappa (eq. (15)); on the boundary the roots cross the imaginary axis at omega_f = omega_1
sqrt(1 + 2 zeta kappa). The parameters:

* omega_1, psi: the first lateral (sun-plane) bending mode of the structural FE model (mass-normalized);
* B = Phi_1^T EI int B_theta^T B_v dx Phi_1 / omega_1^2 (the definition under eq. (15)) = EI psi'(L)^2 /
  (2 omega_1^2), with EI = a22 the lateral bending stiffness of the section;
* tau = rho c h / (k_s h / R^2 + 4 sigma eps Tbar^3) and Theta* = alpha_s S0 / (2 (k_s h / R^2 + 4 sigma eps
  Tbar^3)), the response time and the normal-incidence steady perturbation temperature of the wall
  linearized about the steady mean temperature Tbar of the thermal FE model at beta (thermal-notes §1.2,
  §3.4: Theta* is defined with S0, so that eta ~ sin beta);
* eta = (n_T pi R^2 / a22) R Theta* (B/R) sin beta, i.e. alpha_T Theta* (B/R) sin beta for an isotropic
  wall (n_T = E alpha_T h, a22 = pi E R^3 h); composite walls use the laminate's n_T.

eta > 0 means the slope-induced change of the heating opposes the deflection (the lagged negative feedback
of the paper's geometry, docs/conventions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def eta_critical(kappa: float, zeta: float) -> float:
    """Ko & Kim eq. (15): the stability boundary eta_crit = (2 zeta kappa^2 + 4 zeta^2 kappa + 2 zeta)/kappa."""
    return (2 * zeta * kappa**2 + 4 * zeta**2 * kappa + 2 * zeta) / kappa


def cubic_roots(kappa: float, eta: float, zeta: float) -> np.ndarray:
    """Roots lambda (units of omega_1) of lambda^3 + (kappa + 2 zeta) lambda^2 + (1 + 2 zeta kappa) lambda +
    kappa (1 + eta)."""
    return np.roots([1.0, kappa + 2 * zeta, 1 + 2 * zeta * kappa, kappa * (1 + eta)])


def critical_damping(kappa: float, eta: float) -> float:
    """zeta_crit with eta = eta_crit(kappa, zeta) (thermal-notes §3.3); 0 for eta <= 0."""
    if eta <= 0:
        return 0.0
    return (-(kappa**2 + 1) + math.sqrt((kappa**2 + 1) ** 2 + 4 * eta * kappa**2)) / (4 * kappa)


@dataclass
class OneModeStability:
    omega1_rad_s: float
    tau_s: float
    theta_star_K: float
    T_mean_K: float
    B_m: float
    kappa: float
    eta: float
    eta_critical: float
    margin: float
    stable: bool
    zeta: float
    zeta_critical: float
    flutter_frequency_rad_s: float
    growth_rate_one_mode_1_s: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def one_mode_stability(thermal_params, beam_params, section=None, T_mean: float | None = None) -> OneModeStability:  # noqa: ANN001
    """The eq. (15) criterion for the boom described by the solver parameters (ThermalParams, BeamParams and
    an optional composite CrossSection). ``T_mean``: the mean wall temperature of the linearization (default:
    the steady mean temperature of the thermal FE model at the given beta)."""
    from beam_fe import BeamModel

    beam = BeamModel(beam_params, section=section)
    shapes = beam.mode_shapes(2)
    k = shapes["types"].index("lateral") if "lateral" in shapes["types"] else 0
    omega1 = float(shapes["omega_rad_s"][k])
    phi = shapes["shapes"][:, k]
    ns = beam.n_stations
    tip_slope = float((beam.S @ phi)[ns - 1])
    a22 = float(beam.section.stiffness[1, 1])
    B = a22 * tip_slope**2 / (2 * omega1**2)
    p = thermal_params
    if T_mean is None:
        T_mean = steady_mean_temperature(p)
    k_s = p.k if p.k_s is None else p.k_s
    cond = k_s * p.h / p.R**2 + 4 * p.sigma * p.epsilon * T_mean**3
    tau = p.rho * p.c * p.h / cond
    theta_star = p.alpha_s * p.S0 / (2 * cond)
    n_T = p.E * p.alpha_T * p.h if p.n_T is None else p.n_T
    curvature_per_K = n_T * math.pi * p.R**2 / a22  # thermal curvature per kelvin of T_c (alpha_T/R isotropic)
    eta = curvature_per_K * theta_star * B * math.sin(p.beta)
    kappa = 1.0 / (omega1 * tau)
    zeta = float(beam_params.zeta)
    eta_c = eta_critical(kappa, zeta)
    roots = cubic_roots(kappa, eta, zeta)
    return OneModeStability(
        omega1_rad_s=omega1, tau_s=tau, theta_star_K=theta_star, T_mean_K=T_mean, B_m=B, kappa=kappa, eta=eta,
        eta_critical=eta_c, margin=eta_c - eta, stable=bool(-1.0 < eta < eta_c), zeta=zeta,
        zeta_critical=critical_damping(kappa, eta), flutter_frequency_rad_s=omega1 * math.sqrt(1 + 2 * zeta * kappa),
        growth_rate_one_mode_1_s=float(np.max(roots.real)) * omega1)


def steady_mean_temperature(thermal_params) -> float:  # noqa: ANN001
    """Steady circumferential-mean wall temperature of the thermal FE model (uncoupled, undeformed boom), by
    implicit steps of growing length."""
    import dataclasses

    from thermal_fe import ThermalModel

    p = dataclasses.replace(thermal_params, n_x=1, Omega=0.0, coupled=False, newton_tol=1e-8)
    m = ThermalModel(p)
    z = np.zeros(m.n_stations)
    m.initialize(0.0, z, z)
    for dt in [1.0] * 20 + [10.0] * 50 + [100.0] * 50 + [1000.0] * 20:
        m.step(dt, z, z)
    return float(np.mean(m.outputs()["T_mean"]))
