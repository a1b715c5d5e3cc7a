"""Eclipse transients through the thermal FMU (the HST boom, uncoupled, beta = 0, zeta = 0.01): the sun goes off
at 200 s and returns at 500 s (`thermal.eclipse_start`, `thermal.eclipse_end`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from thermal_fe import ThermalParams
from thermoflutter import simulate
from thermoflutter.analysis.signals import oscillation_about_mean

OFF, ON, STOP = 200.0, 500.0, 700.0
ZETA = 0.01
F1 = 0.190011  # Hz, the HST boom's first bending frequency (exact tip-mass root, docs/theory.md §T5)


@pytest.fixture(scope="module")
def run(dist: Path):
    sets = {"thermal.beta": 0.0, "structure.zeta": ZETA, "thermal.eclipse_start": OFF, "thermal.eclipse_end": ON}
    return simulate(dist / "hst_uncoupled.ssp", STOP, 0.1, parameters=sets)


def _mid(result, name: str) -> np.ndarray:
    keys = [k for k in result.keys() if k.startswith(f"thermal.{name}[")]
    return result[keys[len(keys) // 2]]


def test_mean_temperature_in_the_shadow_follows_lumped_radiative_cooling(run) -> None:
    """rho c h dT/dt = sigma eps (T_med^4 - T^4) from the temperature at the entry (adiabatic root, no axial
    gradient at mid-span): within 0.5 K (the issue's bound; the T_m^2 emission term, < 0.2 K while T_m decays with
    tau ~ 24 s, is what the lumped law leaves out)."""
    p = ThermalParams()
    t, T = run.time, _mid(run, "T_mean")
    shadow = (t >= OFF) & (t <= ON)
    rch = p.rho * p.c * p.h
    sol = solve_ivp(
        lambda _t, y: p.sigma * p.epsilon * (p.T_med**4 - y**4) / rch,
        (t[shadow][0], t[shadow][-1]),
        [T[shadow][0]],
        t_eval=t[shadow],
        rtol=1e-10,
        atol=1e-8,
    )
    assert np.max(np.abs(T[shadow] - sol.y[0])) < 0.5
    assert T[shadow][-1] < T[shadow][0] - 20.0  # 325.7 K -> 300.2 K
    assert np.max(np.abs(_mid(run, "T_pert")[t >= OFF + 10 * 24.0][: int(50 / 0.1)])) < 0.2  # the gradient decays


def test_the_sun_returning_snaps_the_tip(run) -> None:
    """The exit is a sudden heating of a cold wall: the tip returns to its quasi-static deflection with a
    vibration of amplitude delta_qs / sqrt(1 + (omega_1 tau)^2) (Boley's result, docs/theory.md §T4), tau and
    Theta* at the exit's mean temperature. Measured over the first two periods after the exit: within 10 % (the
    damping takes <= zeta omega_1 2 T = 12.5 % off by the window's end, ~3 % at the first peak)."""
    p = ThermalParams()
    t, v = run.time, run["structure.tip_V"]
    T_exit = float(np.interp(ON, t, _mid(run, "T_mean")))
    cond = p.k * p.h / p.R**2 + 4 * p.sigma * p.epsilon * T_exit**3
    tau = p.rho * p.c * p.h / cond
    theta_star = p.alpha_s * p.S0 / (2 * cond)
    delta_qs = p.alpha_T * theta_star * p.L**2 / (2 * p.R)
    expected = delta_qs / math.sqrt(1 + (2 * math.pi * F1 * tau) ** 2)
    period = 1 / F1
    t_osc, dev = oscillation_about_mean(t, v, period)
    after = (t_osc >= ON) & (t_osc <= ON + 2 * period)
    amplitude = 0.5 * (dev[after].max() - dev[after].min())
    assert amplitude == pytest.approx(expected, rel=0.10)
    # in the shadow the boom straightens (the gradient is gone) and after the exit it bends back
    assert abs(float(np.interp(ON, t, v))) < 0.01 * abs(v[-1])
    assert v[-1] == pytest.approx(float(np.interp(OFF, t, v)), rel=0.02)
