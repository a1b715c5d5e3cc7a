"""The three-FMU spacecraft system (dist/hst_spacecraft.ssp: thermal + structure + bus) through the master:
co-simulation = the monolithic reference with the bus DOF, the clamped limit, the angular momentum of a free bus,
and the boom + bus modes of ``thermoflutter modes`` against the exact hub-beam solution (docs/spacecraft.md)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from beam_fe import BeamParams
from thermoflutter import simulate
from thermoflutter.analysis.hub_beam import hub_beam_frequencies

FREE_BUS = {"bus.Kp": "0", "bus.Kd": "0", "bus.J_V": "100", "bus.J_W": "100"}


def _run(dist: Path, ssp: str, stop: float, parameters: dict[str, str], **kw):
    r = simulate(dist / ssp, stop, 0.1, parameters=parameters, raise_on_failure=False, **kw)
    assert r.ok, r.summary.get("message")
    return r


def _worst_relative(a, b, names: list[str], floor: float) -> dict[str, float]:
    """max |a - b| / max |b| per variable whose peak is above ``floor`` (the others are zero but for rounding)."""
    out = {}
    for n in names:
        peak = float(np.max(np.abs(b[n])))
        if peak > floor:
            out[n] = float(np.max(np.abs(a[n] - b[n]))) / peak
    return out


@pytest.mark.parametrize(
    "case, parameters, stop",
    [
        ("HST bus, PD control", {"thermal.beta": "80deg"}, 30.0),
        ("free bus, J = 100 kg m^2", {**FREE_BUS, "thermal.beta": "30deg"}, 60.0),
        ("free bus, r_attach = 2.1 m", {**FREE_BUS, "bus.r_attach": "2.1", "thermal.beta": "30deg"}, 30.0),
    ],
)
def test_cosimulation_equals_the_monolithic_reference(dist: Path, case: str, parameters: dict, stop: float) -> None:
    """Gauss-Seidel with IQN-ILS at rtol 1e-10 through the three FMUs against the monolithic Newton-Newmark
    solution with the bus attitude as two more unknowns: every recorded output (tip, slopes, temperatures, root
    loads, attitude and its rate, the boom's momentum) within 1e-8 of its peak. The converged coupling leaves
    ~rtol relative in the exchanged fields; the root loads and the attitude, differences of the boom's inertia
    terms integrated by the bus, come out at up to 1e-9 (measured)."""
    co = _run(dist, "hst_spacecraft.ssp", stop, parameters, rtol=1e-10)
    mono = _run(dist, "hst_spacecraft.ssp", stop, parameters, coupling="monolithic")
    worst = _worst_relative(co, mono, co.keys(), floor=1e-12)
    assert {"bus.attitude_V", "structure.root_moment_V", "structure.angular_momentum_V"} <= set(worst)
    bad = {n: e for n, e in worst.items() if e > 1e-8}
    assert not bad, (case, bad)


def test_clamped_limit_reproduces_the_clamped_boom(dist: Path) -> None:
    """J_V = J_W = 1e12 kg m^2 and r_attach = 0: the spacecraft system gives the clamped boom system's results
    (dist/hst_coupled.ssp) to 1e-9 of each output's peak, root loads included (the bus turns by ~1e-11 rad; the
    root loads, inertial only, carry its heating perturbation at up to ~1e-9 of their peak)."""
    big = {"bus.J_V": "1e12", "bus.J_W": "1e12", "bus.r_attach": "0", "thermal.beta": "80deg"}
    sc = _run(dist, "hst_spacecraft.ssp", 30.0, big, rtol=1e-10)
    clamped = _run(dist, "hst_coupled.ssp", 30.0, {"thermal.beta": "80deg"}, rtol=1e-10, record="all")
    shared = [n for n in sc.keys() if n in clamped and not n.startswith("bus.")]
    assert {"structure.tip_V", "structure.root_force_V", "structure.root_moment_V"} <= set(shared)
    worst = _worst_relative(sc, clamped, shared, floor=1e-12)
    assert worst["structure.tip_V"] < 1e-9
    bad = {n: e for n, e in worst.items() if e > (1e-8 if n.startswith("structure.root_") else 1e-9)}
    assert not bad, bad
    assert np.max(np.abs(sc["bus.attitude_V"])) < 1e-10


def test_angular_momentum_of_a_free_bus_is_conserved_through_the_fmus(dist: Path) -> None:
    """A free bus (Kp = Kd = 0, J = 100 kg m^2, r_attach = 0) and the boom heated from t = 0: no external torque,
    so J theta' + the boom's angular momentum about the clamp (the structural FMU's output, with the bus rates
    connected) stays 0 for 200 s, to 1e-9 of the momentum they exchange (measured 6e-11)."""
    r = _run(dist, "hst_spacecraft.ssp", 200.0, {**FREE_BUS, "thermal.beta": "30deg"}, rtol=1e-10)
    bus = 100.0 * r["bus.attitude_rate_V"]
    total = bus + r["structure.angular_momentum_V"]
    swing = float(np.max(np.abs(bus)))
    assert swing > 0.05
    assert float(np.max(np.abs(total))) < 1e-9 * swing


def test_modes_of_boom_and_free_bus_match_the_hub_beam_solution(dist: Path) -> None:
    """The issue's command: the first boom + bus frequency of a free bus of 100 kg m^2 against the exact
    Euler-Bernoulli hub-beam solution, within 0.5 % (the FE model's own error is 1.3e-5: test_spacecraft.py)."""
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "modes", str(dist / "hst_spacecraft.ssp"), "--json"]
    cmd += ["--set", "bus.Kp=0", "--set", "bus.Kd=0", "--set", "bus.J_V=100", "--set", "bus.J_W=100"]
    out = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    p = BeamParams()
    EI, m = p.E * math.pi * p.R**3 * p.h, p.rho * 2 * math.pi * p.R * p.h
    exact = hub_beam_frequencies(1, p.L, EI, m, J=100.0, tip_mass=p.tip_mass)[0]
    assert out["rigid_body_modes"] == 2
    assert out["modes"][0]["omega_rad_s"] == pytest.approx(exact, rel=5e-3)
    assert out["modes"][0]["omega_rad_s"] == pytest.approx(exact, rel=1e-4)
    assert out["modes"][0]["frequency_hz"] == pytest.approx(exact / (2 * math.pi), rel=1e-4)


def test_flutter_growth_on_a_free_bus_matches_the_linear_model(dist: Path) -> None:
    """HST boom at beta = 80 deg on a free bus of 100 kg m^2, through the three FMUs from the steady mean
    temperature: the tip's oscillation about its quasi-static path grows at the full linear model's rate with the
    bus (3.2e-4 1/s, half the clamped boom's 6.8e-4), within 5 % (amplitudes at 150-200 s and 340-390 s, as the
    clamped boom's test in tests/analysis/test_stability.py)."""
    from bus_dynamics import BusParams
    from thermal_fe import ThermalParams
    from thermoflutter.analysis.linear_stability import linear_stability
    from thermoflutter.analysis.signals import oscillation_amplitude

    tp = ThermalParams(beta=math.radians(80.0))
    predicted = linear_stability(tp, BeamParams(), bus_params=BusParams(J_V=100.0, J_W=100.0))
    clamped = linear_stability(tp, BeamParams())
    parameters = {**FREE_BUS, "thermal.beta": "80deg", "thermal.T0": repr(round(predicted.T_mean_K, 1))}
    r = _run(dist, "hst_spacecraft.ssp", 400.0, parameters, rtol=1e-8)
    period = 2 * math.pi / predicted.frequency_rad_s
    a1 = oscillation_amplitude(r.time, r["structure.tip_V"], 150.0, 200.0, period)
    a2 = oscillation_amplitude(r.time, r["structure.tip_V"], 340.0, 390.0, period)
    measured = math.log(a2 / a1) / 190.0
    assert measured == pytest.approx(predicted.growth_rate_1_s, rel=0.05)
    assert measured < 0.7 * clamped.growth_rate_1_s
