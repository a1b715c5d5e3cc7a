"""Steady state and transients against the two-term analytic solution (docs/theory.md §T2)."""

import math

import numpy as np
import pytest
from conftest import run_steady
from scipy.optimize import brentq

from thermal_fe import ThermalModel, ThermalParams


def test_steady_state_beta0_hst():
    # docs/theory.md §T2: mean 413.2 K (linearized), minus ~0.17 K from 3 sigma eps T^2 T_m^2 -> 413.0 +- 0.5 K;
    # first-harmonic amplitude 9.695 K (9.69 +- 0.1 K).  Default n_phi = 24.
    m = run_steady(n_x=2)
    o = m.outputs()
    assert np.allclose(o["T_mean"], 413.0, atol=0.5)
    assert np.allclose(o["T_pert"], 9.69, atol=0.1)
    assert np.allclose(o["T_s"], 0.0, atol=1e-9)  # symmetric about the sub-solar line phi = 0 at Omega = 0
    assert np.all(o["T_c"] > 0)  # hot side faces +Y
    # nonlinear shift of the mean: 413.2 - 413.02 ~ 0.17 K (docs/theory.md §T2), within 0.05 K
    Tstar = (0.5 * 1350.0 / (math.pi * 5.67e-8 * 0.13)) ** 0.25
    assert Tstar - o["T_mean"][0] == pytest.approx(0.17, abs=0.05)


def test_steady_state_by_crank_nicolson_integration():
    # same reference, reached by CN time integration (dt = 10 s to 6000 s, reduced mesh n_x = 1):
    # the residual transient of the mean is (413 - 290) exp(-6000/398) ~ 3e-5 K.
    m = ThermalModel(ThermalParams(n_x=1))
    z = np.zeros(m.n_stations)
    for _ in range(600):
        m.step(10.0, z, z)
    o = m.outputs()
    ref = run_steady().outputs()
    assert o["T_mean"][0] == pytest.approx(413.0, abs=0.5)
    assert o["T_pert"][0] == pytest.approx(9.69, abs=0.1)
    assert o["T_mean"][0] == pytest.approx(ref["T_mean"][0], abs=1e-3)
    assert o["T_pert"][0] == pytest.approx(ref["T_pert"][0], abs=1e-6)


def _closed_form_mean(t, T0=290.0):
    """docs/theory.md §T2: t = rho c h / (4 sigma eps a^3) [ln((a+T)/(a-T)) + 2 arctan(T/a)]_{T0}^{T}."""
    rch, se = 7010.0 * 502.0 * 2.35e-4, 5.67e-8 * 0.13
    a = (0.5 * 1350.0 / (math.pi * se)) ** 0.25

    def F(T):
        return math.log((a + T) / (a - T)) + 2 * math.atan(T / a)

    return brentq(lambda T: rch / (4 * se * a**3) * (F(T) - F(T0)) - t, T0, a - 1e-9)


def test_mean_temperature_rise_closed_form():
    # docs/theory.md §T2: 301.5 K (60 s), 340.7 K (300 s), 374.1 K (600 s) from 290 K; FE mean within 1 K
    m = ThermalModel(ThermalParams(n_x=1))
    z = np.zeros(m.n_stations)
    got = {}
    for k in range(1, 601):
        m.step(1.0, z, z)
        if k in (60, 300, 600):
            got[k] = m.outputs()["T_mean"][0]
    for tt, ref in ((60, 301.5), (300, 340.7), (600, 374.1)):
        cf = _closed_form_mean(float(tt))
        assert cf == pytest.approx(ref, abs=0.06)
        assert got[tt] == pytest.approx(cf, abs=1.0)


def test_sudden_heating_perturbation_lag():
    # docs/theory.md §T2: T_m ~ 10.09 (1 - exp(-t/24.7)) from 290 K (first-order lag, linearized at 290 K);
    # 'roughly': 0.25 K tolerance (the mean rises meanwhile and the FE harmonic is 0.6 % low at n_phi = 24)
    m = ThermalModel(ThermalParams(n_x=1))
    z = np.zeros(m.n_stations)
    for k in range(1, 241):
        m.step(0.5, z, z)
        if k % 40 == 0:
            t = 0.5 * k
            assert m.outputs()["T_pert"][0] == pytest.approx(10.09 * (1 - math.exp(-t / 24.7)), abs=0.25)


def test_steady_state_default_mesh_by_integration():
    # default mesh n_x = 30, n_phi = 24, CN dt = 10 s to 6000 s; same references as above (docs/theory.md §T2);
    # adiabatic ends and uniform heating => the field is uniform in x to roundoff
    m = ThermalModel(ThermalParams())
    z = np.zeros(m.n_stations)
    for _ in range(600):
        m.step(10.0, z, z)
    o = m.outputs()
    assert np.allclose(o["T_mean"], 413.0, atol=0.5)
    assert np.allclose(o["T_pert"], 9.69, atol=0.1)
    assert np.ptp(o["T_mean"]) < 1e-9 and np.ptp(o["T_pert"]) < 1e-9
