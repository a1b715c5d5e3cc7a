"""Eclipse transients of the thermal model: the flux fraction (thermal_fe.eclipse), its parameters, and the
lumped radiative cooling of the wall in the shadow."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from thermal_fe import ParameterError, ThermalModel, ThermalParams
from thermal_fe.eclipse import sun_fraction


def test_no_eclipse_by_default() -> None:
    p = ThermalParams()
    assert (p.eclipse_start, p.eclipse_end, p.orbit_period, p.penumbra) == (0.0, 0.0, 0.0, 0.0)
    assert all(sun_fraction(t, 0.0, 0.0, 0.0, 0.0) == 1.0 for t in (0.0, 1.0, 1e6))


def test_window_ramps_and_repeat() -> None:
    f = lambda t: sun_fraction(t, 100.0, 200.0, 1000.0, 10.0)  # noqa: E731
    assert f(99.999) == 1.0 and f(100.0) == 1.0 and f(105.0) == pytest.approx(0.5) and f(110.0) == 0.0
    assert f(150.0) == 0.0 and f(195.0) == pytest.approx(0.5) and f(200.0) == 1.0 and f(500.0) == 1.0
    for k in (1, 7):  # every orbit
        for t in (99.0, 103.0, 150.0, 197.0, 250.0):
            assert sun_fraction(t + k * 1000.0, 100.0, 200.0, 1000.0, 10.0) == pytest.approx(f(t), abs=1e-9)
    once = lambda t: sun_fraction(t, 100.0, 200.0, 0.0, 0.0)  # noqa: E731
    assert once(150.0) == 0.0 and once(1150.0) == 1.0  # orbit_period = 0: no repeat


@pytest.mark.parametrize(
    "changes, culprit",
    [
        ({"eclipse_start": 200.0, "eclipse_end": 100.0}, "eclipse_end"),
        ({"eclipse_start": 100.0, "eclipse_end": 200.0, "orbit_period": 150.0}, "orbit_period"),
        ({"eclipse_start": 100.0, "eclipse_end": 200.0, "penumbra": 60.0}, "penumbra"),
        ({"eclipse_start": -1.0}, "eclipse_start"),
    ],
)
def test_inconsistent_eclipse_parameters_are_refused(changes: dict, culprit: str) -> None:
    with pytest.raises(ParameterError, match=culprit):
        ThermalModel(dataclasses.replace(ThermalParams(n_x=2, n_phi=8), **changes))


def test_shadow_cooling_follows_the_lumped_radiation_law() -> None:
    """Sun off after 300 s (HST wall, beta = 0, adiabatic root): the ring-mean temperature then follows
    rho c h dT/dt = sigma eps (T_med^4 - T^4). The perturbation decays with tau ~ 24 s, and what is left of the
    mean equation is the T_m^2 emission term (6 sigma eps T^2 T_m^2 / 2 on average: < 0.1 K after the decay),
    so the FE mean stays within 0.5 K of the lumped law over the 1200 s shadow (the issue's tolerance)."""
    p = ThermalParams(n_x=4, n_phi=24, eclipse_start=300.0, eclipse_end=5000.0)
    m = ThermalModel(p)
    dt, t = 1.0, 0.0
    times, means = [], []
    while t < 1500.0 - 1e-9:
        m.step(dt, np.zeros(m.n_stations), np.zeros(m.n_stations))
        t += dt
        times.append(t)
        means.append(float(m.outputs()["T_mean"].mean()))
    times, means = np.array(times), np.array(means)
    off = times >= 300.0
    t0, T0 = times[off][0], means[off][0]
    rch = p.rho * p.c * p.h
    sol = solve_ivp(
        lambda _t, T: p.sigma * p.epsilon * (p.T_med**4 - T**4) / rch,
        (t0, times[-1]),
        [T0],
        t_eval=times[off],
        rtol=1e-10,
        atol=1e-8,
    )
    assert np.max(np.abs(means[off] - sol.y[0])) < 0.5
    assert means[-1] < means[off][0] - 20.0  # it does cool
