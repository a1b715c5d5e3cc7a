"""Discrete energy balance of the theta-scheme and the thermal-load operator (docs/theory.md §T4)."""

import math

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams
from thermal_fe.fem1d import first_harmonic_weights


@pytest.mark.parametrize("theta", [0.5, 1.0])
def test_energy_balance(theta):
    # 1^T K = 0 (adiabatic ends) => 1^T R = 0 gives
    # (stored1 - stored0)/dt = theta (absorbed1 - emitted1) + (1 - theta)(absorbed0 - emitted0); rel 1e-6
    p = ThermalParams(n_x=4, theta=theta, Omega=0.0421, beta=0.5, T_med=3.0)
    m = ThermalModel(p)
    rng = np.random.default_rng(1)
    s0 = 0.01 * rng.standard_normal(m.n_stations)
    m.initialize(0.0, s0, 0 * s0)
    dt = 2.0
    for k in range(30):
        e0 = m.energy()
        s1 = 0.01 * rng.standard_normal(m.n_stations) * math.cos(0.1 * k)
        m.step(dt, s1, 0 * s1)
        e1 = m.energy()
        lhs = (e1["stored"] - e0["stored"]) / dt
        rhs = theta * (e1["absorbed"] - e1["emitted"]) + (1 - theta) * (e0["absorbed"] - e0["emitted"])
        assert lhs == pytest.approx(rhs, rel=1e-6, abs=1e-6 * abs(e1["absorbed"]))


def test_load_operator_matches_outputs():
    m = ThermalModel(ThermalParams(n_x=3, Omega=0.2, T_ref=300.0))
    z = np.zeros(m.n_stations)
    for _ in range(20):
        m.step(1.0, z, z)
    L, off = m.load_operator()
    assert L.shape == (3 * m.n_stations, m.n_dof) and off.shape == (3 * m.n_stations,)
    loads = L @ m.T + off
    o = m.outputs()
    n = m.n_stations
    assert np.allclose(loads, np.concatenate([o["N_T"], o["M_T_V"], o["M_T_W"]]), rtol=1e-13, atol=0)
    p = m.params
    # isotropic tube, docs/theory.md §T4: M_T_V = pi E alpha_T R^2 h T_c, M_T_W = pi E alpha_T R^2 h T_s,
    # N_T = 2 pi E alpha_T R h (T_mean - T_ref); exact identities of the discrete operator (rel 1e-11)
    f = math.pi * p.E * p.alpha_T * p.R**2 * p.h
    assert np.allclose(o["M_T_V"], f * o["T_c"], rtol=1e-11, atol=1e-11 * f)
    assert np.allclose(o["M_T_W"], f * o["T_s"], rtol=1e-11, atol=1e-11 * f)
    ea = 2 * math.pi * p.E * p.alpha_T * p.R * p.h
    assert np.allclose(o["N_T"], ea * (o["T_mean"] - 300.0), rtol=1e-11)
    assert np.allclose(o["T_pert"], np.hypot(o["T_c"], o["T_s"]))
    assert n == p.n_x + 1


@pytest.mark.parametrize("n_phi", [8, 24, 96])
def test_harmonics_of_a_pure_cosine_field(n_phi):
    # T = T_ref + A cos(phi) + B sin(phi) at the nodes; piecewise-linear interpolant => exact discrete factor
    # T_c / A = 2 (1 - cos d) / d^2 = 1 - d^2/12 + O(d^4), d = 2 pi / n_phi (docs/theory.md §T4 in the limit)
    p = ThermalParams(n_x=2, n_phi=n_phi, T_ref=350.0)
    m = ThermalModel(p)
    A, B = 7.0, -3.0
    phi = np.tile(m.phi_nodes, m.n_stations)
    m.T = 350.0 + A * np.cos(phi) + B * np.sin(phi)
    o = m.outputs()
    fac = 1.0  # trapezoidal (nodal DFT) harmonic weights: exact for a sampled first harmonic
    assert np.allclose(o["T_c"], A * fac, rtol=1e-12)
    assert np.allclose(o["T_s"], B * fac, rtol=1e-12)
    assert np.allclose(o["T_mean"], 350.0, rtol=1e-14)
    assert np.allclose(o["N_T"], 0.0, atol=1e-9)
    f = math.pi * p.E * p.alpha_T * p.R**2 * p.h
    assert np.allclose(o["M_T_V"], f * A * fac, rtol=1e-11)
    # isotropic closed form M_T_V = pi E alpha_T R^2 h T_c (docs/theory.md §T4), exact here
    assert o["M_T_V"][0] == pytest.approx(f * A, rel=1e-12)
    _, wc, ws = first_harmonic_weights(n_phi)
    assert abs(wc.sum()) < 1e-14 and abs(ws.sum()) < 1e-14
