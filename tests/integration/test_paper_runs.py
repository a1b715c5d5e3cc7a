"""`thermoflutter paper` figures that co-simulate the dist/ systems through the FMUs (Figs. 5-9, 12), each against
its independent reference. CI runs them with --quick (shorter records); `scripts/test.sh --all` at full length."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from thermoflutter.app.paper_command import generate
from thermoflutter.paper import booms

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def items(dist: Path, tmp_path_factory: pytest.TempPathFactory, request: pytest.FixtureRequest) -> dict:
    """The six items on two Dask workers, as `thermoflutter paper` runs several (their JSON is what is checked)."""
    quick = not request.config.getoption("--all")
    out = tmp_path_factory.mktemp("paper_runs")
    names = ["fig5", "fig6", "fig7", "fig8", "fig9", "fig12"]
    summaries = generate(names, out, dist, workers=2, quick=quick, progress=False)
    assert [s["status"] for s in summaries if s["status"] == "failed"] == [], summaries
    return {name: json.loads((out / f"{name}.json").read_text()) for name in names}


def test_fig5_temperatures_follow_their_closed_forms(items: dict) -> None:
    """Mean temperature against the radiation ODE without axial conduction and without the T_m^2 emission term:
    that term lowers the steady mean by 0.17 K (docs/theory.md §T2) and less during the rise, so 0.3 K bounds
    it. T_m against Theta* after five time constants: e^-5 Theta* of transient plus the drift of Theta* with
    the radiation conductance 4 sigma eps T^3 as the mean still rises, computed here from the run."""
    d = items["fig5"]["data"]
    assert d["max_error_T_mean_K"] < 0.3
    th, _, _ = booms.boom(beta=0.0)
    t = np.array(d["time_s"])
    T = np.array(d["T_mean_K"])
    settled = t >= 5 * d["tau_s"]
    rad = 4 * th.sigma * th.epsilon
    cond_end = th.k * th.h / th.R**2 + rad * T[-1] ** 3
    drift = d["theta_star_K"] * rad * (T[-1] ** 3 - T[settled][0] ** 3) / cond_end
    assert d["max_error_T_pert_K"] <= math.exp(-5) * d["theta_star_K"] + drift + 0.01
    assert items["fig5"]["status"] == "reproduced"


def test_fig6_and_12_growth_rates_match_the_one_mode_model(items: dict) -> None:
    """Started at the steady mean temperature, the measured growth of the oscillation equals the eq. (15) cubic's
    within 5 %: the one-mode model's offset from the full model is <= 4 % of these rates (docs/stability.md) and
    the amplitude measurement over the windows adds < 1 %."""
    d6 = items["fig6"]["data"]
    assert d6["growth_rate_1_s"] > 0
    assert d6["growth_rate_1_s"] == pytest.approx(d6["one_mode"]["growth_rate_one_mode_1_s"], rel=0.05)
    d12 = items["fig12"]["data"]
    assert d12["A"]["growth_rate_1_s"] < 0 < d12["B"]["growth_rate_1_s"]
    for case in ("A", "B"):
        one_mode = d12[case]["one_mode"]["growth_rate_one_mode_1_s"]
        assert d12[case]["growth_rate_1_s"] == pytest.approx(one_mode, rel=0.05)


def test_fig7_coupling_pumps_the_oscillation_and_the_uncoupled_run_does_not(items: dict) -> None:
    d = items["fig7"]["data"]
    grow = {k: d[k]["amplitude_late_m"] / d[k]["amplitude_early_m"] for k in ("coupled", "uncoupled")}
    assert grow["coupled"] > 1.05 and abs(grow["uncoupled"] - 1) < 0.05


def test_fig8_deflection_falls_with_the_solar_incidence(items: dict) -> None:
    """Quasi-static and dynamic deflections fall monotonically with beta; to leading order the quasi-static
    deflection is proportional to the normal flux, cos beta; the radiation conductance (6 % of the wall's at the
    steady state, docs/theory.md §T2) and, in the reduced run, the unfinished rise bend it by < 10 %."""
    d = items["fig8"]["data"]
    qs = [abs(d["oscillation"][f"{b:g}"]["quasi_static_m"]) for b in d["beta_deg"]]
    amp = [d["oscillation"][f"{b:g}"]["amplitude_early_m"] for b in d["beta_deg"]]
    assert all(a > b for a, b in zip(qs, qs[1:], strict=False))
    assert all(a > b for a, b in zip(amp, amp[1:], strict=False))
    for b, r in zip(d["beta_deg"], d["quasi_static_over_beta0"], strict=True):
        assert r == pytest.approx(math.cos(math.radians(b)), rel=0.10)


def test_fig9_45_deflects_less_than_30_and_both_bend_away_from_the_sun(items: dict) -> None:
    osc = items["fig9"]["data"]["oscillation"]
    a, b = osc["[30/-30]s"], osc["[45/-45]s"]
    assert abs(b["quasi_static_m"]) < 0.5 * abs(a["quasi_static_m"])
    assert b["amplitude_early_m"] < a["amplitude_early_m"]
    assert a["quasi_static_m"] < 0 and b["quasi_static_m"] < 0
