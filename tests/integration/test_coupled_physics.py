"""Coupled thermal-structural behaviour of the HST boom (Ko & Kim Fig. 7) against one-mode analytic
results, with the in-process monolithic solver (the same discrete equations as the FMUs; their equality
is tested in test_cosim.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from thermal_fe import ThermalModel, ThermalParams
from thermoflutter.analysis.monolithic import MonolithicSolver
from thermoflutter.analysis.signals import oscillation_amplitude

T_END = 350.0
DT = 0.1


def _simulate(coupled: bool, beta_deg: float = 80.0) -> tuple[np.ndarray, np.ndarray, MonolithicSolver]:
    s = MonolithicSolver(
        ThermalModel(ThermalParams(beta=math.radians(beta_deg), coupled=coupled)), BeamModel(BeamParams(zeta=0.0))
    )
    s.initialize(0.0)
    n = int(round(T_END / DT))
    t = np.zeros(n + 1)
    v = np.zeros(n + 1)
    for k in range(1, n + 1):
        s.step(DT)
        t[k] = s.t
        v[k] = s.beam.outputs()["tip_V"]
    return t, v, s


@pytest.fixture(scope="module")
def runs() -> dict[bool, tuple[np.ndarray, np.ndarray, MonolithicSolver]]:
    return {c: _simulate(c) for c in (True, False)}


def _one_mode(T_bar: float, beta: float) -> dict[str, float]:
    """docs/theory.md §T2, §T6: tau, Theta_0, kappa = 1/(omega_1 tau), eta = alpha_T Theta_0 (B/R) sin(beta)."""
    p = ThermalParams()
    cond = p.k * p.h / p.R**2 + 4 * p.sigma * p.epsilon * T_bar**3
    tau = p.rho * p.c * p.h / cond
    theta0 = p.alpha_s * p.S0 / (2 * cond)
    omega1 = 2 * math.pi * 0.190011  # exact tip-mass Euler-Bernoulli root (structure tests)
    B = 2.186  # modal length psi'(L)^2 / (2 int psi''^2) of the exact tip-mass mode, docs/theory.md §T6
    kappa = 1 / (omega1 * tau)
    eta = p.alpha_T * theta0 * B / p.R * math.sin(beta)
    return {"tau": tau, "theta0": theta0, "kappa": kappa, "eta": eta, "omega1": omega1}


def test_uncoupled_response_settles_to_a_constant_oscillation(runs) -> None:
    """Ko & Kim Fig. 7, uncoupled: after ~120 s a constant amplitude about the quasi-static path, of size
    delta_qs / sqrt(1 + (omega_1 tau)^2) (Boley-type result, docs/theory.md §T4) within 10 %."""
    t, v, _ = runs[False]
    a1 = oscillation_amplitude(t, v, 120, 170, 1 / 0.19)
    a2 = oscillation_amplitude(t, v, 290, 340, 1 / 0.19)
    assert a2 / a1 == pytest.approx(1.0, abs=0.01)
    m = _one_mode(290.0, math.radians(80))  # the transient starts from 290 K
    p = ThermalParams()
    theta_star = m["theta0"] * math.cos(math.radians(80))  # steady perturbation temperature at beta
    delta_qs = p.alpha_T * theta_star * p.L**2 / (2 * p.R)  # quasi-static tip deflection, docs/theory.md §T4
    expected = delta_qs / math.sqrt(1 + (m["omega1"] * m["tau"]) ** 2)
    assert a1 == pytest.approx(expected, rel=0.10)


def test_coupled_response_grows_at_the_one_mode_thermal_flutter_rate(runs) -> None:
    """Ko & Kim Fig. 7, coupled (beta = 80 deg, zeta = 0): the oscillation grows. One-mode model
    (docs/theory.md §T6): near lambda = i the cubic gives Re(lambda) = kappa eta / (2 (1 + kappa^2)) omega_1;
    the measured growth rate agrees within 15 % (measured: within ~1 %)."""
    t, v, _ = runs[True]
    a1 = oscillation_amplitude(t, v, 120, 170, 1 / 0.19)
    a2 = oscillation_amplitude(t, v, 290, 340, 1 / 0.19)
    assert a2 > 1.05 * a1
    sigma_measured = math.log(a2 / a1) / 170.0
    m = _one_mode(286.0, math.radians(80))  # the mean wall temperature over 120-300 s of this run: 284-288 K
    sigma_one_mode = m["omega1"] * m["kappa"] * m["eta"] / (2 * (1 + m["kappa"] ** 2))
    assert sigma_measured == pytest.approx(sigma_one_mode, rel=0.15)


def test_coupled_and_uncoupled_share_the_quasi_static_path(runs) -> None:
    (tc, vc, _), (_tu, vu, _) = runs[True], runs[False]
    sel = (tc > 100) & (tc < 340)
    w = int(round(1 / 0.19 / DT))
    k = np.ones(w) / w
    mc = np.convolve(vc, k, mode="same")[sel]
    mu = np.convolve(vu, k, mode="same")[sel]
    # the slope feedback changes the mean path only at second order in the slope (cos(beta - V') ~ cos beta
    # + V' sin beta with V' ~ 0.01): within 3 % of the path
    assert np.max(np.abs(mc - mu)) < 0.03 * np.max(np.abs(mu))


def test_quasi_static_tip_deflection_under_the_steady_beta0_temperature() -> None:
    """beta = 0 steady temperature (thermal FE, no axial gradient) -> thermal loads -> beam static solve:
    tip deflection alpha_T Theta_pert L^2 / (2 R) (docs/theory.md §T4, ~0.262 m) within 1 %."""
    th = ThermalModel(ThermalParams(beta=0.0, newton_tol=1e-8))
    n = th.n_stations
    th.initialize(0.0, np.zeros(n), np.zeros(n))
    for dt in [1.0] * 50 + [20.0] * 100 + [200.0] * 40:
        th.step(dt, np.zeros(n), np.zeros(n))
    L, off = th.load_operator()
    loads = L @ th.T + off
    beam = BeamModel(BeamParams())
    u = beam.static_solve(loads)
    tip = float(beam.tip["tip_V"] @ u)
    p = ThermalParams()
    theta = th.outputs()["T_pert"].mean()
    assert theta == pytest.approx(9.69, abs=0.1)
    assert tip == pytest.approx(-p.alpha_T * theta * p.L**2 / (2 * p.R), rel=1e-2)
    assert tip == pytest.approx(-0.262, rel=1e-2)
