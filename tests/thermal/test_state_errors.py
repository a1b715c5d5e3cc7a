"""Bit-exact rollback (get_state/set_state) and solver failure reporting."""

import io
import math

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams, ThermalSolverError


def _model(**kw):
    return ThermalModel(ThermalParams(n_x=4, n_phi=12, Omega=0.05, beta=0.6, **kw))


def _steps(m, dts, s):
    for k, dt in enumerate(dts):
        m.step(dt, s * (k + 1), s)
    return m.T.copy()


def test_rollback_bit_identical():
    m = _model()
    s = np.linspace(0, 0.01, m.n_stations)
    m.step(0.1, s, s)
    st = m.get_state()
    dts = (0.1, 0.25, 0.1)  # dt changes force refactorizations inside the replayed segment
    Ta = _steps(m, dts, s)
    m.set_state(st)
    Tb = _steps(m, dts, s)
    assert np.array_equal(Ta, Tb)  # bit-identical
    for v in st.values():
        assert isinstance(v, float | np.ndarray)
        if isinstance(v, np.ndarray):
            assert v.dtype == np.float64


def test_set_state_from_another_instance_via_npz():
    m1 = _model()
    s = np.full(m1.n_stations, 0.003)
    for _ in range(5):
        m1.step(0.2, s, s)
    buf = io.BytesIO()
    np.savez(buf, **m1.get_state())
    buf.seek(0)
    with np.load(buf, allow_pickle=False) as f:
        st = {k: f[k] for k in f.files}
    m2 = _model()
    m2.set_state(st)
    Ta = _steps(m1, (0.2, 0.2, 0.3), s)
    Tb = _steps(m2, (0.2, 0.2, 0.3), s)
    assert np.array_equal(Ta, Tb)
    assert m1.t == m2.t


def test_state_is_a_copy():
    m = _model()
    st = m.get_state()
    st["T"][:] = 0.0
    assert np.all(m.T == 290.0)


def test_non_convergence_raises_with_time_iteration_residual():
    m = _model(max_newton=1, newton_tol=1e-14)
    z = np.zeros(m.n_stations)
    with pytest.raises(ThermalSolverError) as exc:
        m.step(1.0, z, z)
    e = exc.value
    msg = str(e)
    assert "time = 1.0 s" in msg and "iteration = 1" in msg and "residual =" in msg
    assert e.time == 1.0 and e.iteration == 1 and math.isfinite(e.residual) and e.residual > 0
    assert m.t == 0.0 and np.all(m.T == 290.0)  # state untouched by a failed step


def test_nan_input_raises():
    m = _model()
    s = np.zeros(m.n_stations)
    s[2] = np.nan
    with pytest.raises(ThermalSolverError, match="NaN"):
        m.step(0.1, s, s)
    with pytest.raises(ValueError):
        m.step(-0.1, np.zeros(m.n_stations), np.zeros(m.n_stations))
    with pytest.raises(ValueError):
        m.step(0.1, np.zeros(m.n_stations + 1), np.zeros(m.n_stations))


def test_own_state_restores_like_set_state_and_keeps_the_state_intact():
    """set_own_state (the FMU's rollback of a state it took: no checks) gives the path set_state gives, bit for bit,
    across refactorizations; the model takes copies, so the state restores again after the steps."""
    m = _model()
    s = np.linspace(0, 0.01, m.n_stations)
    m.step(0.1, s, s)
    st = m.get_state()
    dts = (0.1, 0.25, 0.1)
    Ta = _steps(m, dts, s)
    for _ in range(2):  # twice from the same state: the first restore's steps must not have changed it
        m.set_own_state(st)
        assert m.t == st["t"] and m.T.tobytes() == st["T"].tobytes()
        assert _steps(m, dts, s).tobytes() == Ta.tobytes()
    m.set_state(st)
    assert _steps(m, dts, s).tobytes() == Ta.tobytes()
