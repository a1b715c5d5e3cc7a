"""The one-mode thermal-flutter criterion (Ko & Kim eqs. (14)-(15)) against the cubic, the
paper's HST statements and the coupled time-domain simulation."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from beam_fe import BeamParams
from thermal_fe import ThermalParams
from thermoflutter.analysis.stability import (
    SteadyStateError,
    critical_damping,
    cubic_roots,
    eta_critical,
    one_mode_stability,
    steady_mean_temperature,
    steady_temperature,
)


@pytest.mark.parametrize("kappa", [0.0353, 0.3, 1.0, 3.0])
@pytest.mark.parametrize("zeta", [1e-4, 1e-3, 1e-2])
def test_routh_hurwitz_boundary_is_where_the_cubic_roots_cross_the_axis(kappa: float, zeta: float) -> None:
    ec = eta_critical(kappa, zeta)
    assert ec == pytest.approx(2 * zeta * (kappa + 1 / kappa + 2 * zeta), rel=1e-14)
    on = cubic_roots(kappa, ec, zeta)
    assert np.max(on.real) == pytest.approx(0.0, abs=1e-9)
    # the crossing pair sits at the flutter frequency sqrt(1 + 2 zeta kappa)
    assert np.max(np.abs(on.imag)) == pytest.approx(math.sqrt(1 + 2 * zeta * kappa), rel=1e-9)
    assert np.max(cubic_roots(kappa, 0.99 * ec, zeta).real) < 0 < np.max(cubic_roots(kappa, 1.01 * ec, zeta).real)
    assert critical_damping(kappa, ec) == pytest.approx(zeta, rel=1e-9)


def test_least_stable_kappa_is_one() -> None:
    kappas = np.logspace(-2, 2, 2001)
    for zeta in (1e-4, 1e-3, 1e-2):
        ec = eta_critical(kappas, zeta)
        assert kappas[np.argmin(ec)] == pytest.approx(1.0, rel=5e-3)
        assert np.min(ec) == pytest.approx(4 * zeta * (1 + zeta), rel=1e-5)


def test_hst_time_ratio_and_eta_against_the_one_mode_analytic_values() -> None:
    """docs/theory.md §T5, §T6: omega_1 tau = 28.36 (linearized at Tbar = 413.2 K), eta = 0.0328 sin(beta)."""
    beta = math.radians(80)
    r = one_mode_stability(ThermalParams(beta=beta), BeamParams(), T_mean=413.2)
    assert 1 / r.kappa == pytest.approx(28.36, rel=0.01)
    assert r.B_m == pytest.approx(2.186, rel=2e-3)
    assert r.eta == pytest.approx(0.0328 * math.sin(beta), rel=0.02)
    # the default linearizes at the FE steady mean temperature at beta (266.7 K here): a few per cent apart
    r2 = one_mode_stability(ThermalParams(beta=beta), BeamParams())
    assert r2.eta == pytest.approx(0.0328 * math.sin(beta), rel=0.06)


def test_paper_fig6_case_is_unstable_and_1e3_damping_is_enough() -> None:
    beta = math.radians(80)
    assert not one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=1e-4)).stable  # Ko & Kim Fig. 6
    r = one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=1e-3))
    assert r.stable and 4e-4 < r.zeta_critical < 7e-4  # docs/theory.md §T6: ~0.057 %


def test_one_mode_growth_rate_matches_the_coupled_fe_time_history() -> None:
    """The coupled FE simulation (tests/integration/test_coupled_physics.py) grows at 6.79e-4 1/s over
    120-340 s (beta = 80 deg, zeta = 0; its mean wall temperature over 120-300 s is 284-288 K): the one-mode
    growth rate linearized at 286 K within 5 % (it moves by 5e-5 relative between 267 K, the steady state, and
    340 K)."""
    r = one_mode_stability(ThermalParams(beta=math.radians(80)), BeamParams(zeta=0.0), T_mean=286.0)
    assert r.growth_rate_one_mode_1_s == pytest.approx(6.79e-4, rel=0.05)


@pytest.mark.parametrize("beta_deg", [0.0, 45.0, 80.0, 89.0])
def test_the_steady_state_balances_the_absorbed_and_radiated_power(beta_deg: float) -> None:
    """The undeformed boom's steady state (Newton on the backward-Euler residual with an infinite step) absorbs
    what it radiates: the FE model's two powers agree to the Newton tolerance's share of either. Its mean
    temperature sits just below the ring's radiation balance T_b^4 = alpha_s S0 cos(beta) / (pi sigma eps)
    (an isothermal ring's): for T = T_mean + d(phi), <T^4> = T_b^4 gives T_mean / T_b - 1 = -(3/4) (T_pert /
    T_mean)^2 to first order in the ring's cos(phi) part; the lit half-cosine's higher harmonics add to it, so the
    bound is twice that."""
    from thermal_fe import ThermalModel

    p = ThermalParams(beta=math.radians(beta_deg), n_x=1, coupled=False, theta=1.0, newton_tol=1e-8)
    m = ThermalModel(p)
    m.T = steady_temperature(m)
    out = m.outputs()
    powers = m.powers()
    assert powers["absorbed_power"] == pytest.approx(powers["emitted_power"], rel=1e-8)
    T_mean, T_pert = float(np.mean(out["T_mean"])), float(np.mean(out["T_pert"]))
    balance = (p.alpha_s * p.S0 * math.cos(p.beta) / (math.pi * p.sigma * p.epsilon)) ** 0.25
    assert T_mean <= balance and 1 - T_mean / balance <= 1.5 * (T_pert / T_mean) ** 2
    assert steady_mean_temperature(ThermalParams(beta=p.beta)) == pytest.approx(T_mean, rel=1e-12)


def test_the_least_incidence_the_analyses_take_still_has_its_steady_state() -> None:
    """At cos(beta) = GRAZING_COS (1e-6, the edge of check_heated) the steady state is found, at the radiation
    balance of a nearly isothermal ring (13.07 K), to 1e-3 (the first-order ring correction is below 1e-4 here)."""
    from thermoflutter.analysis.stability import GRAZING_COS, check_heated

    # beta is resolved to an ulp of pi/2 (2.2e-16 rad), cos(beta) near 1e-6 to 2e-10 of itself: just inside
    p = ThermalParams(beta=math.acos(GRAZING_COS * (1 + 1e-8)))
    check_heated(p)
    balance = (p.alpha_s * p.S0 * math.cos(p.beta) / (math.pi * p.sigma * p.epsilon)) ** 0.25
    assert steady_mean_temperature(p) == pytest.approx(balance, rel=1e-3)


def test_the_criterion_linearizes_about_the_sunlit_steady_state_whatever_the_eclipse() -> None:
    """An eclipse in the orbit leaves the one-mode criterion and the full model as they are without it (eq. (15):
    the steady-state perturbation temperature of the sunlit boom); before, the thermal march ended wherever the
    orbit's phase left it (252.5 K instead of 266.7 K on the spacecraft system)."""
    from thermoflutter.analysis.linear_stability import linear_stability

    beta = math.radians(80)
    eclipsed = ThermalParams(beta=beta, orbit_period=6000.0, eclipse_start=1000.0, eclipse_end=5000.0, penumbra=10.0)
    sunlit = ThermalParams(beta=beta)
    assert one_mode_stability(eclipsed, BeamParams()) == one_mode_stability(sunlit, BeamParams())
    assert (
        linear_stability(eclipsed, BeamParams()).growth_rate_1_s
        == linear_stability(sunlit, BeamParams()).growth_rate_1_s
    )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"beta": math.radians(90)}, r"beta = 1.5707963267948966 rad \(90 deg\) is out of range.*sun grazes"),
        ({"beta": -math.pi / 2}, r"beta = -1.5707963267948966 rad \(-90 deg\) is out of range"),
        ({"beta": math.acos(1e-7)}, r"\(90 deg\) is out of range.*cos\(beta\) = 1e-07 < 1e-06"),
        ({"S0": 0.0}, r"alpha_s S0 = .* x 0.0 W/m\^2 is out of range"),
        ({"epsilon": 0.0}, r"epsilon = 0.0 is out of range.*does not radiate"),
    ],
    ids=["grazing", "grazing below", "within 0.2 arcsec", "no sun", "no radiation"],
)
def test_a_boom_without_a_heated_steady_state_is_refused_before_any_work(change: dict, message: str) -> None:
    """Without sunlight on the boom its steady mean temperature is 0 K, without radiation there is none: the
    criterion and the full model have nothing to linearize about and say so up front (they used to print a
    verdict about wherever a march had ended, or raise a RuntimeError)."""
    from thermoflutter.analysis.linear_stability import linear_stability

    with pytest.raises(ValueError, match=message):
        one_mode_stability(ThermalParams(**change), BeamParams())
    with pytest.raises(ValueError, match=message):
        linear_stability(ThermalParams(**change), BeamParams())
    # a given linearization temperature needs no steady state
    assert one_mode_stability(ThermalParams(**change), BeamParams(), T_mean=266.7).T_mean_K == 266.7


def test_newton_that_does_not_converge_says_where_it_stopped() -> None:
    """The steady-state Newton iterations: an error with the iteration, the last correction and the mean
    temperature, not a number (here a limit of 2 iterations from a march that is not yet steady)."""
    from thermal_fe import ThermalModel

    m = ThermalModel(ThermalParams(beta=math.radians(80), n_x=1, coupled=False, theta=1.0, newton_tol=1e-8))
    with pytest.raises(SteadyStateError, match=r"iteration 2 of 2 with max \|dT\| = .* K .*mean wall temperature"):
        steady_temperature(m, tol=1e-300, max_iterations=2)


@pytest.mark.parametrize(
    ("settings", "code", "message"),
    [
        (["thermal.beta=90deg"], 2, "stability: beta = 1.5707963267948966 rad (90 deg) is out of range"),
        (["thermal.Omega=0.6"], 2, "thermal.Omega = 0.6 rad/s, structure.Omega = 0.0 rad/s"),
    ],
)
def test_the_stability_command_refuses_what_it_cannot_linearize(
    dist: Path, settings: list[str], code: int, message: str
) -> None:
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "stability", str(dist / "hst_coupled.ssp")]
    for s in settings:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == code and message in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_stability_command_json(dist: Path) -> None:
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "thermoflutter.app.cli",
            "stability",
            str(dist / "hst_coupled.ssp"),
            "--set",
            "thermal.beta=80deg",
            "--set",
            "structure.zeta=1e-4",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in (
        "omega1_rad_s",
        "tau_s",
        "theta_star_K",
        "B_m",
        "kappa",
        "eta",
        "eta_critical",
        "stable",
        "growth_rate_1_s",
    ):
        assert key in d
    assert d["stable"] is False and d["eta"] > d["eta_critical"]
    assert d["growth_rate_1_s"] > 0 and d["full_model_stable"] is False


def test_full_model_growth_rate_agrees_with_the_one_mode_estimate() -> None:
    """The least stable eigenvalue of the coupled FE model linearized about its coupled steady
    state (beta = 80 deg, zeta = 0) against the one-mode cubic at the same mean temperature: 0.7 % apart here
    (the paper reports about 2 % between its analytical and FE results); the structural modal basis converged
    (10, 20, 40 modes)."""
    from thermoflutter.analysis.linear_stability import linear_stability

    beta = math.radians(80)
    g = {m: linear_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0), n_modes=m) for m in (10, 20, 40)}
    full = g[40]
    # Modal truncation of the structure, measured from the mode series itself. The growth rate is the small
    # real part (|Re/Im| = 6e-4) of an eigenvalue next to i omega_1, so an absolute error of omega_1 shows
    # 1700-fold in it: when omega_1 came from the direct subset eigensolver (absolute error eps omega_max^2,
    # omega_max^2 / omega_1^2 ~ 1e11, i.e. ~1e-5 of omega_1) the 20/40-mode difference was that round-off
    # (2e-6 on one machine, 1.2e-5 on another, not monotone in the number of modes); beam_fe.modal.eigensolve
    # now solves the inverse problem. What is left is truncation (~1e-8 of g; spread over BLAS kernels and
    # threads ~1e-12, dgeev's kappa eps ||A_balanced|| ~ 1e-12 for kappa ~ 1.3): each doubling of the basis
    # must at least halve the change of g (a converging series; if it goes on so, the tail beyond 40 modes is
    # below |d40|), and the 20-mode truncation must be negligible against the 2 % comparison below.
    d20 = g[20].growth_rate_1_s - g[10].growth_rate_1_s
    d40 = full.growth_rate_1_s - g[20].growth_rate_1_s
    assert abs(d40) < 0.5 * abs(d20)  # measured d40 / d20 = 0.15
    assert abs(d40) <= 1e-5 * abs(full.growth_rate_1_s)  # measured 1e-8
    one = one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0), T_mean=full.T_mean_K)
    assert full.growth_rate_1_s == pytest.approx(one.growth_rate_one_mode_1_s, rel=0.02)
    assert full.frequency_rad_s == pytest.approx(one.omega1_rad_s, rel=1e-3)


def test_the_full_model_names_the_plane_of_its_mode_and_gives_the_lateral_one() -> None:
    """At beta = -80 deg (eta < 0: the heating damps the lateral mode) the least stable mode near omega_1 is the
    transverse one, which the heating does not feed: its rate is the structural damping alone, -zeta omega_1
    (to 1e-6: the rate is compared with zeta times the damped frequency, which differs from omega_1 by zeta^2 / 2
    = 5e-7; the eigensolver's round-off is 3e-11); the lateral mode, the one eq. (15) describes, is
    reported beside it and agrees with the one-mode cubic as at +80 deg (2 %). At +80 deg the least stable
    mode is the lateral one."""
    from thermoflutter.analysis.linear_stability import linear_stability

    zeta = 1e-3
    down = linear_stability(ThermalParams(beta=math.radians(-80)), BeamParams(zeta=zeta))
    assert down.plane == "transverse"
    assert down.growth_rate_1_s == pytest.approx(-zeta * down.frequency_rad_s, rel=1e-6)
    one = one_mode_stability(ThermalParams(beta=math.radians(-80)), BeamParams(zeta=zeta), T_mean=down.T_mean_K)
    assert one.growth_rate_one_mode_1_s < down.growth_rate_1_s
    assert down.lateral_eigenvalue.real == pytest.approx(one.growth_rate_one_mode_1_s, rel=0.02)
    up = linear_stability(ThermalParams(beta=math.radians(80)), BeamParams(zeta=zeta))
    assert up.plane == "lateral" and up.lateral_eigenvalue == up.eigenvalue
    # without feedback (the uncoupled thermal model) both planes decay alike: neither is singled out
    free = linear_stability(ThermalParams(beta=math.radians(80), coupled=False), BeamParams(zeta=zeta))
    assert free.plane == "lateral and transverse" and free.lateral_eigenvalue == free.eigenvalue


def test_the_damping_search_does_not_ask_for_the_planes(monkeypatch: pytest.MonkeyPatch) -> None:
    """The plane costs a dense solve per mode looked at; the secant search of the critical damping needs only the
    growth rates."""
    from thermoflutter.analysis.linear_stability import LinearModel

    model = LinearModel(ThermalParams(beta=math.radians(80)), BeamParams(zeta=0.0), None, 40, None)
    monkeypatch.setattr(LinearModel, "_plane", lambda *a: pytest.fail("the damping search computed a plane"))
    assert 4e-4 < model.critical_damping() < 7e-4


def test_full_model_boundary_is_at_the_one_mode_critical_damping() -> None:
    from thermoflutter.analysis.linear_stability import linear_stability

    beta = math.radians(80)
    full0 = linear_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0))
    zc = one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0), T_mean=full0.T_mean_K).zeta_critical
    assert linear_stability(ThermalParams(beta=beta), BeamParams(zeta=0.95 * zc)).growth_rate_1_s > 0
    assert linear_stability(ThermalParams(beta=beta), BeamParams(zeta=1.05 * zc)).growth_rate_1_s < 0


@pytest.mark.slow
def test_time_domain_growth_through_the_fmus_matches_the_full_model_eigenvalue(dist: Path, full_length: bool) -> None:
    """Ko & Kim Figs. 12a/b: one point on each side of the boundary (zeta = zeta_crit/2 and
    2 zeta_crit, beta = 80 deg), run through the FMUs with the Gauss–Seidel master from the steady mean
    temperature: one grows, one decays, and the growth rate of the oscillation about the quasi-static path
    matches the full-model eigenvalue within 5 %: from the amplitudes at 150-200 s and 540-590 s (--all;
    measured in-process: 0.4 % / 0.5 %), or at 150-200 s and 340-390 s (reduced: the same amplitude errors
    over half the span, about twice the rate error)."""

    from thermoflutter.analysis.linear_stability import linear_stability
    from thermoflutter.analysis.signals import oscillation_amplitude
    from thermoflutter.app.observers import ArrayRecorder
    from thermoflutter.app.runner import RunOptions, run
    from thermoflutter.io.system import prepare

    beta = math.radians(80)
    full0 = linear_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0))
    zc = one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0), T_mean=full0.T_mean_K).zeta_critical
    rates = []
    stop = 600.0 if full_length else 400.0
    for f in (0.5, 2.0):
        zeta = f * zc
        predicted = linear_stability(ThermalParams(beta=beta), BeamParams(zeta=zeta)).growth_rate_1_s
        recorder = ArrayRecorder()
        p = prepare(
            dist / "hst_coupled.ssp",
            ["thermal.beta=80deg", f"structure.zeta={zeta!r}", f"thermal.T0={round(full0.T_mean_K, 1)}"],
        )
        try:
            res = run(p, RunOptions(stop=stop, step=0.1, progress=False, output_interval=1), [recorder])
        finally:
            p.close()
        assert res.ok, res.summary.get("message")
        t, v = recorder.time, recorder.values[:, recorder.variables.index(("structure", "tip_V"))]
        a1 = oscillation_amplitude(t, v, 150, 200, 1 / 0.19)
        a2 = oscillation_amplitude(t, v, stop - 60.0, stop - 10.0, 1 / 0.19)
        measured = math.log(a2 / a1) / (stop - 210.0)
        rates.append(measured)
        assert measured == pytest.approx(predicted, rel=0.05)
    assert rates[0] > 0 > rates[1]


def test_verdicts_call_round_off_neutral_and_nothing_else() -> None:
    """A growth rate within NEUTRAL_GROWTH_PER_RADIAN of the frequency is neutral (round-off of the eigenvalue
    solvers: |sigma|/omega of 1e-15 to 4e-15 on neutral systems); the smallest physical rates the project reports
    (4.5e-6 1/s at 1.19 rad/s) are not. eq. (15)'s boundary eta = eta_crit is neutral."""
    from thermoflutter.analysis.stability import NEUTRAL_GROWTH_PER_RADIAN, growth_verdict, margin_verdict

    w = 1.194
    assert growth_verdict(3.8e-15, w) == growth_verdict(-3.4e-15, w) == "neutral"
    assert growth_verdict(4.5e-6, w) == "unstable" and growth_verdict(-9.0e-5, w) == "stable"
    assert growth_verdict(0.999 * NEUTRAL_GROWTH_PER_RADIAN * w, w) == "neutral"
    assert growth_verdict(1.001 * NEUTRAL_GROWTH_PER_RADIAN * w, w) == "unstable"
    assert growth_verdict(math.nan, w) == "unstable"
    assert margin_verdict(0.0, 0.0) == "neutral"
    assert margin_verdict(0.0338, 0.0) == "unstable" and margin_verdict(0.0338, 0.05) == "stable"
    ec = eta_critical(0.0337, 1e-4)
    assert margin_verdict(ec, ec) == "neutral" and margin_verdict(-1.0, 1.0) == "unstable"


def test_an_uncoupled_thermal_model_has_no_feedback() -> None:
    """The uncoupled thermal model heats with cos(beta) whatever the slope: eta = 0, neutral undamped and stable
    damped, where the coupled one at beta = 80 deg is unstable."""
    beta = math.radians(80)
    free = one_mode_stability(ThermalParams(beta=beta, coupled=False), BeamParams(zeta=0.0))
    assert free.eta == 0.0 and free.verdict == "neutral" and free.growth_rate_one_mode_1_s <= 1e-12
    damped = one_mode_stability(ThermalParams(beta=beta, coupled=False), BeamParams(zeta=1e-4))
    assert damped.verdict == "stable" and damped.stable
    coupled = one_mode_stability(ThermalParams(beta=beta), BeamParams(zeta=0.0))
    assert coupled.eta > 0.03 and coupled.verdict == "unstable"


def _stability(dist: Path, ssp: str, *extra: str) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "stability", str(dist / ssp), *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def test_stability_command_verdicts_on_neutral_and_bus_systems(dist: Path) -> None:
    """The uncoupled system is neutral in both models (not flutter); on the spacecraft the final line gives the
    full model's verdict (stable: the bus's damping) beside the one-mode criterion's (the clamped boom at
    beta = 0: neutral)."""
    p = _stability(dist, "hst_uncoupled.ssp", "--set", "thermal.beta=80deg", "--set", "structure.zeta=0", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["eta"] == 0.0 and d["verdict"] == "neutral"
    assert d["full_model_verdict"] == "neutral" and d["full_model_stable"] is False  # strictly, as "stable"
    p = _stability(dist, "hst_spacecraft.ssp")
    assert p.returncode == 0, p.stderr
    last = [line for line in p.stdout.splitlines() if line.strip().startswith("->")][-1]
    assert "full linear model stable" in last and "one-mode criterion (eq. (15)) neutral" in last, last


@pytest.mark.parametrize("value", ["-5", "0", "nan", "inf"])
def test_stability_refuses_a_mean_temperature_out_of_range(dist: Path, value: str) -> None:
    p = _stability(dist, "hst_coupled.ssp", "--T-mean", value)
    assert p.returncode == 2 and "--T-mean" in p.stderr and "finite and > 0 K" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
