"""Spinning boom (Omega != 0), slope coupling cos(beta - V') and the monolithic-solver Jacobians."""

import math

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams, geometry


def test_spinning_amplitude_and_phase_lag():
    # docs/theory.md §T7: Omega tau = 1 (Omega = 0.0421 rad/s): |T_1| = 6.86 K, hot spot shifted 45 deg.
    # Flux max(cos(phi + Omega t), 0): sub-solar generator at phi_ss = -Omega t (geometry.subsolar_angle); the
    # hot spot lags it, i.e. sits at phi_ss + 45 deg (carried forward in the spin direction +phi).  2 % /
    # 2 deg.
    Omega = 0.0421
    m = ThermalModel(ThermalParams(n_x=1, Omega=Omega, T0=413.0))
    z = np.zeros(m.n_stations)
    dt = 0.5
    amps, lags = [], []
    for k in range(1, 801):
        m.step(dt, z, z)
        if k > 700 and k % 20 == 0:
            o = m.outputs()
            amps.append(o["T_pert"][0])
            hot = math.atan2(o["T_s"][0], o["T_c"][0])
            lag = geometry.wrap_angle(hot - geometry.subsolar_angle(Omega, m.t))
            lags.append(math.degrees(float(lag)))
    assert np.allclose(amps, 6.86, rtol=0.02)
    assert np.allclose(lags, 45.0, atol=2.0)


def test_slope_changes_flux_by_sin_beta():
    # dF_sol/dV' = alpha_s S0 sin(beta - V') (Mx kron g): at beta = 80 deg a slope V' = 1e-3 changes the
    # absorbed power by alpha_s S0 sin(beta) V' * (projected area 2 R L), to O(V'^2) (docs/theory.md §T3)
    beta = math.radians(80.0)
    p = ThermalParams(n_x=4, beta=beta)
    m = ThermalModel(p)
    s = np.full(m.n_stations, 1e-3)
    F0 = m.solar_load(np.zeros(m.n_stations), 0.0)
    F1 = m.solar_load(s, 0.0)
    dP = np.sum(F1 - F0)
    lin = p.alpha_s * p.S0 * math.sin(beta) * 1e-3 * 2 * p.R * p.L
    assert dP == pytest.approx(lin, rel=2e-3)  # O(V' cot beta / 2) relative second-order term
    assert dP == pytest.approx(p.alpha_s * p.S0 * (math.cos(beta - 1e-3) - math.cos(beta)) * 2 * p.R * p.L, rel=1e-10)


def _prepared(**kw):
    m = ThermalModel(ThermalParams(n_x=3, n_phi=8, **kw))
    rng = np.random.default_rng(7)
    s0 = 0.02 * rng.standard_normal(m.n_stations)
    m.initialize(0.0, s0, s0)
    for _ in range(3):
        m.step(0.7, s0, s0)
    return m, rng


@pytest.mark.parametrize("T_root", [math.nan, 280.0])
def test_jacobians_against_finite_differences(T_root):
    m, rng = _prepared(beta=math.radians(80.0), Omega=0.05, T_root=T_root, theta=0.5)
    dt = 0.9
    s1 = 0.02 * rng.standard_normal(m.n_stations)
    T1 = m.T + rng.standard_normal(m.n_dof)
    J = m.jacobian_T(T1, dt).toarray()
    h = 1e-4
    Jfd = np.empty_like(J)
    for i in range(m.n_dof):
        e = np.zeros(m.n_dof)
        e[i] = h
        Jfd[:, i] = (m.residual(T1 + e, s1, dt) - m.residual(T1 - e, s1, dt)) / (2 * h)
    # central differences: truncation O(h^2 * 24 sigma eps T |M|) ~ 1e-14, roundoff ~1e-12 / h
    assert np.max(np.abs(J - Jfd)) <= 1e-7 * np.max(np.abs(J))
    Js = m.jacobian_slope(s1, dt).toarray()
    assert Js.shape == (m.n_dof, m.n_stations)
    Jsfd = np.empty_like(Js)
    for i in range(m.n_stations):
        e = np.zeros(m.n_stations)
        e[i] = 1e-6
        Jsfd[:, i] = (m.residual(T1, s1 + e, dt) - m.residual(T1, s1 - e, dt)) / 2e-6
    assert np.max(np.abs(Js - Jsfd)) <= 1e-6 * np.max(np.abs(Js))
    assert np.max(np.abs(Js)) > 0
    if math.isfinite(T_root):
        root = np.arange(m.n_phi)
        assert np.array_equal(J[root], np.eye(m.n_dof)[root]) and np.all(Js[root] == 0)
        assert np.all(m.T[root] == 280.0)


def test_uncoupled_ignores_slope_exactly():
    m1, _ = _prepared(beta=math.radians(80.0), coupled=False)
    m2, _ = _prepared(beta=math.radians(80.0), coupled=False)
    # same history except for the slope inputs: bit-identical results
    m1.step(0.5, np.zeros(m1.n_stations), np.zeros(m1.n_stations))
    m2.step(0.5, np.full(m2.n_stations, 0.3), np.full(m2.n_stations, -0.2))
    assert np.array_equal(m1.T, m2.T)
    assert m1.jacobian_slope(np.ones(m1.n_stations), 0.5).nnz == 0


def test_newton_step_equals_residual_root_and_commit():
    m, rng = _prepared(beta=0.7, Omega=0.1)
    s1 = 0.01 * rng.standard_normal(m.n_stations)
    st = m.get_state()
    m.step(0.4, s1, s1)
    T_step, t_step = m.T.copy(), m.t
    m.set_state(st)
    # monolithic use: full Newton on residual/jacobian_T from the stored state, then commit
    T = m.T.copy()
    for _ in range(6):
        T -= np.linalg.solve(m.jacobian_T(T, 0.4).toarray(), m.residual(T, s1, 0.4))
    assert np.max(np.abs(T - T_step)) < 1e-10
    m.commit(T, s1, s1, 0.4)
    assert m.t == t_step
    m.step(0.4, s1, s1)  # continues from the committed state
    assert np.all(np.isfinite(m.T))
