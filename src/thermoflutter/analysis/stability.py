"""Thermal-flutter stability of the non-spinning boom: the one-mode criterion of Ko & Kim eqs. (14)-(15)
with its parameters taken from the FE models.

One bending mode q(t) psi(x) (eq. (14)) and the first-harmonic wall temperature as a first-order lag driven
by the slope (docs/theory.md §T6):

    q'' + 2 zeta omega_1 q' + omega_1^2 q = -omega_1^2 p,      tau p' + p = eta q

In units of 1/omega_1 the characteristic polynomial is the cubic (docs/theory.md §T6)

    lambda^3 + (kappa + 2 zeta) lambda^2 + (1 + 2 zeta kappa) lambda + kappa (1 + eta) = 0,

kappa = 1/(omega_1 tau). Routh–Hurwitz gives stability for -1 < eta < (2 zeta kappa^2 + 4 zeta^2 kappa +
2 zeta)/kappa (eq. (15)); on the boundary the roots cross the imaginary axis at omega_f = omega_1
sqrt(1 + 2 zeta kappa). The parameters:

* omega_1, psi: the first lateral (sun-plane) bending mode of the structural FE model (mass-normalized);
* B = Phi_1^T EI int B_theta^T B_v dx Phi_1 / omega_1^2 (the definition under eq. (15)) = EI psi'(L)^2 /
  (2 omega_1^2), with EI = a22 the lateral bending stiffness of the section;
* tau = rho c h / (k_s h / R^2 + 4 sigma eps Tbar^3) and Theta* = alpha_s S0 / (2 (k_s h / R^2 + 4 sigma eps
  Tbar^3)), the response time and the normal-incidence steady perturbation temperature of the wall
  linearized about the steady mean temperature Tbar of the thermal FE model at beta (docs/theory.md §T2,
  §T6: Theta* is defined with S0, so that eta ~ sin beta);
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
    """zeta_crit with eta = eta_crit(kappa, zeta) (docs/theory.md §T6); 0 for eta <= 0."""
    if eta <= 0:
        return 0.0
    return (-(kappa**2 + 1) + math.sqrt((kappa**2 + 1) ** 2 + 4 * eta * kappa**2)) / (4 * kappa)


#: growth rates within this fraction of the oscillation frequency (1/s per rad/s) are neutral: a growth that
#: e-folds in more than 1e9 radians (1.6e8 periods). It is some six orders above the round-off of the eigenvalue
#: solvers on these models (|sigma| / omega of 1e-15 to 4e-15 on the undamped uncoupled system, which has no
#: feedback; the coupled boom at beta = 0 is not neutral, its static slope gives a small physical feedback) and
#: three below the smallest physical rates the project reports (4.5e-6 1/s at 1.2 rad/s)
NEUTRAL_GROWTH_PER_RADIAN = 1e-9
#: the same for the one-mode criterion's margin eta_crit - eta, relative to |eta| + |eta_crit| (closed forms:
#: a few roundings each)
NEUTRAL_MARGIN = 64 * np.finfo(float).eps


def growth_verdict(growth_rate_1_s: float, omega_rad_s: float) -> str:
    """``"unstable"``, ``"neutral"`` or ``"stable"`` for an eigenvalue's growth rate at its frequency, with
    :data:`NEUTRAL_GROWTH_PER_RADIAN` (a non-oscillating eigenvalue: against 1 rad/s)."""
    if not math.isfinite(growth_rate_1_s):
        return "unstable"
    if abs(growth_rate_1_s) <= NEUTRAL_GROWTH_PER_RADIAN * max(abs(omega_rad_s), 1.0):
        return "neutral"
    return "unstable" if growth_rate_1_s > 0 else "stable"


def margin_verdict(eta: float, eta_critical: float) -> str:
    """The verdict of eq. (15): ``"stable"`` for -1 < eta < eta_crit, ``"neutral"`` on the boundary (within
    :data:`NEUTRAL_MARGIN`; eta = eta_crit = 0 is the undamped boom without feedback), else ``"unstable"``."""
    if eta <= -1.0:
        return "unstable"
    margin = eta_critical - eta
    if abs(margin) <= NEUTRAL_MARGIN * (abs(eta) + abs(eta_critical)):
        return "neutral"
    return "stable" if margin > 0 else "unstable"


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
    verdict: str
    zeta: float
    zeta_critical: float
    flutter_frequency_rad_s: float
    growth_rate_one_mode_1_s: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def check_mean_temperature(T_mean: float, name: str = "T_mean") -> None:
    """A mean wall temperature of the linearization must be finite and > 0 K (ValueError naming ``name``)."""
    if not (math.isfinite(T_mean) and T_mean > 0.0):
        raise ValueError(f"{name} = {T_mean!r} K is out of range: the mean wall temperature must be finite and > 0 K")


def one_mode_stability(thermal_params, beam_params, section=None, T_mean: float | None = None) -> OneModeStability:
    """The eq. (15) criterion for the boom described by the solver parameters (ThermalParams, BeamParams and
    an optional composite CrossSection). ``T_mean``: the mean wall temperature of the linearization [K], finite
    and > 0 (default: the steady mean temperature of the thermal FE model at the given beta). An uncoupled thermal
    model (``coupled = False``: the heating does not see the slope) has no feedback: eta = 0."""
    if T_mean is not None:
        check_mean_temperature(T_mean)
    else:
        check_heated(thermal_params)  # before any work: the default linearizes about the heated steady state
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
    # the slope feedback of the heating: none when the thermal model heats with cos(beta) whatever the slope
    eta = curvature_per_K * theta_star * B * math.sin(p.beta) if p.coupled else 0.0
    kappa = 1.0 / (omega1 * tau)
    zeta = float(beam_params.zeta)
    eta_c = eta_critical(kappa, zeta)
    roots = cubic_roots(kappa, eta, zeta)
    return OneModeStability(
        omega1_rad_s=omega1,
        tau_s=tau,
        theta_star_K=theta_star,
        T_mean_K=T_mean,
        B_m=B,
        kappa=kappa,
        eta=eta,
        eta_critical=eta_c,
        margin=eta_c - eta,
        stable=bool(-1.0 < eta < eta_c),
        verdict=margin_verdict(eta, eta_c),
        zeta=zeta,
        zeta_critical=critical_damping(kappa, eta),
        flutter_frequency_rad_s=omega1 * math.sqrt(1 + 2 * zeta * kappa),
        growth_rate_one_mode_1_s=float(np.max(roots.real)) * omega1,
    )


class SteadyStateError(RuntimeError):
    """The thermal model has no steady state that Newton finds: the boom absorbs no sunlight (alpha_s S0 cos(beta)
    = 0, the mean temperature falls to 0 K) or does not radiate (epsilon = 0, it heats without bound)."""


#: the step of the backward-Euler residual whose zero is the steady state (C / dt is 1e-15 of C per second)
BIG_DT = 1e15


def check_not_spinning(thermal_params, beam_params) -> None:
    """The one-mode criterion of eq. (15) and the full linear model are for the non-spinning boom: ValueError
    naming both components' Omega otherwise (a spinning boom's stability is the Floquet analysis of eq. (16))."""
    if thermal_params.Omega != 0.0 or beam_params.Omega != 0.0:
        raise ValueError(
            "the one-mode criterion of eq. (15) and the full linear model are for the non-spinning boom: "
            f"thermal.Omega = {thermal_params.Omega!r} rad/s, structure.Omega = {beam_params.Omega!r} rad/s (both "
            "must be 0; a spinning boom's stability: thermoflutter paper fig15, fig16, by Floquet)"
        )


#: the least cos(beta) of a boom the stability analyses take (:func:`check_heated`)
GRAZING_COS = 1e-6


def check_heated(thermal_params) -> None:
    """A steady state to linearize about needs sunlight on the boom and radiation from it: ValueError naming the
    parameter otherwise (before any work). beta counts as grazing when cos(beta) < GRAZING_COS = 1e-6
    (|beta| within 0.2 arc seconds of 90 deg): the boom's steady state is then below a twentieth of its
    temperature at normal incidence (T ~ cos(beta)^(1/4): 13 K for the HST boom), and its Newton correction
    stalls at 1e-8-1e-6 K from cos(beta) ~ 6e-8 on (measured), where the round-off of a nearly radiation-free
    ring dominates; 1e-6 keeps a factor of 17 from that."""
    p = thermal_params
    if not p.alpha_s * p.S0 > 0.0:
        raise ValueError(
            f"alpha_s S0 = {p.alpha_s!r} x {p.S0!r} W/m^2 is out of range for the stability analysis: a boom that "
            "absorbs no sunlight has no heated steady state (both must be > 0)"
        )
    if not math.cos(p.beta) >= GRAZING_COS:
        raise ValueError(
            f"beta = {p.beta!r} rad ({math.degrees(p.beta):.6g} deg) is out of range for the stability analysis: the "
            f"sun grazes the boom (cos(beta) = {math.cos(p.beta):.2g} < {GRAZING_COS:g}), which has no heated "
            "steady state to linearize about; |beta| must be below 90 deg by more than 0.2 arc seconds"
        )
    if not p.epsilon > 0.0:
        raise ValueError(
            f"epsilon = {p.epsilon!r} is out of range for the stability analysis: a boom that does not radiate has "
            "no steady state (epsilon > 0)"
        )


def steady_temperature(thermal, slope_map=None, tol: float = 1e-9, max_iterations: int = 40) -> np.ndarray:
    """T* of the steady problem K_T T + F_rad(T) = F_sol(V') (eq. (1) with dT/dt = 0): ``thermal`` (theta = 1,
    no spin, the eclipse off) marched towards it (:func:`march_to_steady`), then Newton on its backward-Euler
    residual with an infinite step. ``slope_map`` (Q, q0): the slopes of the coupled static boom, V' = Q T + q0,
    with the exact Jacobian J_T + J_s Q; None: the undeformed boom (V' = 0). :class:`SteadyStateError` with the
    iteration, the last correction and the mean temperature when Newton does not converge in
    ``max_iterations``."""
    march_to_steady(thermal)
    T = thermal.T.copy()
    zero = np.zeros(thermal.n_stations)
    step, iteration = math.inf, 0
    while iteration < max_iterations:
        iteration += 1
        sV = zero if slope_map is None else slope_map[0] @ T + slope_map[1]
        r = thermal.residual(T, sV, BIG_DT)
        J = thermal.jacobian_T(T, BIG_DT).toarray()
        if slope_map is not None:
            J = J + thermal.jacobian_slope(sV, BIG_DT).toarray() @ slope_map[0]
        try:
            dT = np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            dT = np.full_like(T, np.nan)
        T -= dT
        step = float(np.max(np.abs(dT)))
        if not np.isfinite(step):
            break
        if step < tol:
            return T
    raise SteadyStateError(
        f"no steady state of the heated boom: Newton stopped at iteration {iteration} of {max_iterations} with "
        f"max |dT| = {step:.3g} K (tolerance {tol:g} K), mean wall temperature {float(np.mean(T)):.4g} K; a steady "
        "state needs sunlight on the boom and radiation from it (alpha_s S0 cos(beta) > 0, epsilon > 0)"
    )


def steady_mean_temperature(thermal_params) -> float:
    """Steady circumferential-mean wall temperature of the thermal FE model of the uncoupled, undeformed boom in
    full sunlight (the eclipse off: eq. (15) linearizes about the sunlit steady state), by
    :func:`steady_temperature`."""
    import dataclasses

    from thermal_fe import ThermalModel

    p = dataclasses.replace(thermal_params.sunlit(), n_x=1, Omega=0.0, coupled=False, theta=1.0, newton_tol=1e-8)
    m = ThermalModel(p)
    m.T = steady_temperature(m)
    return float(np.mean(m.outputs()["T_mean"]))


def march_to_steady(thermal) -> None:
    """Drive a thermal model from its initial condition towards the steady state of the undeformed boom (zero
    slopes) by implicit steps of growing length (1 s to 1000 s, ~2.3e4 s in all, many times the
    mean-temperature time constant of ~400 s at the HST's temperatures): the starting point of
    :func:`steady_temperature`'s Newton iterations."""
    z = np.zeros(thermal.n_stations)
    thermal.initialize(0.0, z, z)
    for dt in [1.0] * 20 + [10.0] * 50 + [100.0] * 50 + [1000.0] * 20:
        thermal.step(dt, z, z)


# ------------------------------------------------------------------------------------ spinning, two modes
_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def _feedback_rotating(t: float, mu: float, feedback: str) -> np.ndarray:
    """F(t) of the heating perturbation in the rotating frame: n n^T with n = (cos mu t, -sin mu t) (KK: the
    flux magnitude sees only the inertial in-plane slope) or I (ISO: exact first-order geometry)."""
    if feedback == "ISO":
        return np.eye(2)
    n = np.array([math.cos(mu * t), -math.sin(mu * t)])
    return np.outer(n, n)


def rotating_frame_matrix(
    t: float, kappa: float, eta: float, zeta: float, mu: float, feedback: str = "KK", damping: str = "rotating"
) -> np.ndarray:
    """A(t) of x' = A(t) x, x = (q1, q2, q1', q2', p1, p2), time in units of 1/omega_1: Ko & Kim eq. (16)
    in the rotating frame (docs/theory.md §T8),

        q'' + 2 zeta (q' [+ mu J q]) + 2 mu J q' + (1 - mu^2) q = -p,   kappa^-1 p' + p = eta F(t) q

    ([+ mu J q] with damping on the inertial velocity, damping="inertial"); F periodic with period pi/mu (KK)."""
    I2, Z2 = np.eye(2), np.zeros((2, 2))
    F = _feedback_rotating(t, mu, feedback)
    K = (1 - mu**2) * I2 + (2 * zeta * mu * _J if damping == "inertial" else Z2)
    C = 2 * zeta * I2 + 2 * mu * _J
    return np.block([[Z2, I2, Z2], [-K, -C, -I2], [kappa * eta * F, Z2, -kappa * I2]])


def inertial_frame_matrix(
    kappa: float, eta: float, zeta: float, mu: float, feedback: str = "KK", damping: str = "rotating"
) -> np.ndarray:
    """The same system in the inertial frame (Q = R(mu t) q, P = R(mu t) p), constant coefficients:
    Q'' + 2 zeta (Q' [- mu J Q]) + Q = -P,  kappa^-1 (P' - mu J P) + P = eta E Q, E = e_Y e_Y^T (KK) or I (ISO);
    [- mu J Q] with damping in the rotating frame (material damping)."""
    I2, Z2 = np.eye(2), np.zeros((2, 2))
    E = np.diag([1.0, 0.0]) if feedback == "KK" else I2
    K = I2 - (2 * zeta * mu * _J if damping == "rotating" else Z2)
    return np.block([[Z2, I2, Z2], [-K, -2 * zeta * I2, -I2], [kappa * eta * E, Z2, -kappa * I2 + mu * _J]])


def floquet_multipliers(
    kappa: float,
    eta: float,
    zeta: float,
    mu: float,
    feedback: str = "KK",
    damping: str = "rotating",
    period: float | None = None,
    rtol: float = 1e-12,
) -> np.ndarray:
    """Floquet multipliers: eigenvalues of the monodromy matrix of the rotating-frame periodic system over
    ``period`` (default 2 pi / mu, a whole turn, over which the frame returns to itself), by integrating the
    fundamental matrix (DOP853)."""
    from scipy.integrate import solve_ivp

    if mu == 0:
        raise ValueError("mu = 0: the system has constant coefficients; use the eigenvalues of A")
    T = 2 * math.pi / abs(mu) if period is None else period

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        X = y.reshape(6, 6)
        return (rotating_frame_matrix(t, kappa, eta, zeta, mu, feedback, damping) @ X).ravel()

    sol = solve_ivp(rhs, (0.0, T), np.eye(6).ravel(), method="DOP853", rtol=rtol, atol=rtol * 1e-2)
    return np.linalg.eigvals(sol.y[:, -1].reshape(6, 6))


def spinning_growth_rate(
    kappa: float, eta: float, zeta: float, mu: float, feedback: str = "KK", damping: str = "rotating"
) -> float:
    """Largest real part (units of omega_1) of the inertial-frame LTI system: > 0 unstable."""
    return float(np.max(np.linalg.eigvals(inertial_frame_matrix(kappa, eta, zeta, mu, feedback, damping)).real))
