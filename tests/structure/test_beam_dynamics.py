"""Newmark integration, modal damping, state rollback and parameter validation."""

import io
import math

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams, BeamSolverError, ParameterError


def zero_loads(model):
    return np.zeros(3 * model.n_stations)


def test_undamped_energy_conservation_1000_steps():
    """Average acceleration, zeta = 0, free vibration from a static tip-load shape: E conserved to 1e-10."""
    model = BeamModel(BeamParams())
    u0 = np.linalg.solve(model.K, 0.05 * model.tip["tip_V"] + 0.03 * model.tip["tip_W"])
    model.initialize(0.0, zero_loads(model), u0=u0)
    e0 = model.energy()
    assert e0 > 0.0
    drift = 0.0
    for _ in range(1000):
        model.step(0.1, zero_loads(model))
        drift = max(drift, abs(model.energy() - e0) / e0)
    assert drift < 1e-10
    assert model.t == pytest.approx(100.0, rel=1e-12)


def test_damped_free_decay_first_mode():
    """zeta = 0.01: peaks of the first-mode coordinate follow exp(-zeta omega t) within 2 %."""
    zeta = 0.01
    model = BeamModel(BeamParams(zeta=zeta))
    data = model.mode_shapes(2)
    omega, phi = data["omega_rad_s"][0], data["shapes"][:, 0]
    model.initialize(0.0, zero_loads(model), u0=0.01 * phi)
    dt = 2 * math.pi / omega / 200
    t, q = [0.0], [float(phi @ model.M @ model.u)]
    for _ in range(1200):
        model.step(dt, zero_loads(model))
        t.append(model.t)
        q.append(float(phi @ model.M @ model.u))
    t, q = np.array(t), np.array(q)
    peaks = [i for i in range(1, len(q) - 1) if q[i] > q[i - 1] and q[i] >= q[i + 1]]
    assert len(peaks) >= 5
    for i in peaks:
        envelope = q[0] * math.exp(-zeta * omega * t[i])
        assert q[i] == pytest.approx(envelope, rel=2e-2)
    # total decay over ~6 periods is visible (~31 %), so the 2 % check is meaningful
    assert q[peaks[-1]] / q[0] < 0.75


def test_modal_damping_matrix_is_diagonal_in_modal_space():
    """Phi^T C Phi = diag(2 zeta omega) for all modes; zeta = 0 -> C = 0."""
    zeta = 0.02
    model = BeamModel(BeamParams(zeta=zeta, n_el=6))
    omega, phi = model.eigensolution()
    assert phi.shape == (model.n_free, model.n_free)
    np.testing.assert_allclose(phi.T @ model.M @ phi, np.eye(model.n_free), atol=1e-9)
    modal_c = phi.T @ model.C @ phi
    scale = np.abs(modal_c).max()
    np.testing.assert_allclose(modal_c, np.diag(2 * zeta * omega), rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(np.diag(modal_c)[:6], 2 * zeta * omega[:6], rtol=1e-6)
    assert not BeamModel(BeamParams(n_el=6)).C.any()


def test_step_equals_predictor_solve_commit_and_rollback_is_bit_exact():
    model = BeamModel(BeamParams(zeta=0.005, n_el=10))
    ns = model.n_stations
    rng = np.random.default_rng(3)
    load_seq = [np.concatenate([np.zeros(ns), rng.normal(2.0, 0.1, ns), rng.normal(0.0, 0.1, ns)]) for _ in range(20)]
    model.initialize(0.0, load_seq[0])
    for ld in load_seq[:5]:
        model.step(0.1, ld)
    state = model.get_state()
    assert isinstance(state["t"], float) and all(state[k].dtype == float for k in ("u", "v", "a"))
    buf = io.BytesIO()
    np.savez(buf, **state)  # the lead serializes with npz, no pickle
    buf.seek(0)
    with np.load(buf, allow_pickle=False) as npz:
        restored = {k: npz[k] for k in npz.files}
    first = []
    for ld in load_seq[5:]:
        model.step(0.1, ld)
        first.append(model.get_state())
    model.set_state(restored)
    assert model.t == state["t"]
    for ld, ref in zip(load_seq[5:], first, strict=True):
        b = model.predictor_rhs(0.1) + model.G @ ld  # monolithic path of the lead
        model.commit(model.effective_solve(0.1, b), 0.1)
        cur = model.get_state()
        assert cur["t"] == ref["t"]
        for k in ("u", "v", "a"):
            assert np.array_equal(cur[k], ref[k])
    # state copies are independent of the model
    state["u"][:] = 1.0
    assert not np.array_equal(model.u, state["u"])


def test_effective_matrix_factorized_once_per_dt():
    model = BeamModel(BeamParams(n_el=4))
    model.initialize(0.0, zero_loads(model))
    model.step(0.1, zero_loads(model))
    fac = model.effective_factor(0.1)
    model.step(0.1, zero_loads(model))
    assert model.effective_factor(0.1) is fac
    model.step(0.05, zero_loads(model))
    assert len(model._keff_cache) == 2


def test_initial_acceleration_satisfies_equilibrium():
    """M a0 = f0 - C v0 - K u0 (thermal step load from rest), also with rotary inertia switched off."""
    for rotary in (True, False):
        model = BeamModel(BeamParams(rotary_inertia=rotary, zeta=0.01, n_el=5))
        ld = np.concatenate([np.zeros(model.n_stations), np.full(model.n_stations, 2.8), np.zeros(model.n_stations)])
        model.initialize(1.5, ld)
        assert model.t == 1.5 and not model.u.any() and not model.v.any()
        mass = np.any(model.M != 0, axis=1)
        np.testing.assert_allclose((model.M @ model.a)[mass], (model.G @ ld)[mass], rtol=1e-10, atol=1e-12)
        model.step(0.1, ld)
        assert np.isfinite(model.energy())


def test_nan_load_raises_solver_error():
    model = BeamModel(BeamParams(n_el=3))
    model.initialize(0.0, zero_loads(model))
    bad = zero_loads(model)
    bad[2] = np.nan
    with pytest.raises(BeamSolverError, match=r"t = 0\.0 s.*residual"):
        model.step(0.1, bad)


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("h", -0.001, r"^h = -0\.001 m is out of range: must be > 0$"),
        ("zeta", 1.5, r"^zeta = 1\.5 is out of range: must be in \[0, 1\)$"),
        ("n_el", 0, r"^n_el = 0 is out of range: must be an integer >= 1$"),
        ("E", float("nan"), r"^E = nan Pa is out of range: must be finite"),
        ("nu", 0.5, r"^nu = 0\.5 is out of range"),
        ("tip_mass", -1.0, r"^tip_mass = -1\.0 kg is out of range: must be >= 0$"),
    ],
)
def test_bad_parameters_are_named(field, value, pattern):
    params = BeamParams(**{field: value})
    with pytest.raises(ParameterError, match=pattern):
        params.validate()
    with pytest.raises(ValueError, match=f"^{field} "):
        BeamModel(params)


def test_parameter_info_covers_every_field():
    import dataclasses

    names = [f.name for f in dataclasses.fields(BeamParams)]
    assert BeamParams.schema().names == names
    assert all(p.unit and p.description for p in BeamParams.schema())
    assert BeamParams().validate() is not None


def test_an_overflow_of_valid_parameters_is_an_error_naming_them():
    """rho = 1e308 kg/m3 is in range, but the modal analysis of M overflows: a ParameterError naming the
    parameters the matrices are made of, not scipy's "array must not contain infs or NaNs"."""
    model = BeamModel(BeamParams(rho=1e308))
    with pytest.raises(ParameterError, match=r"modal analysis overflows.*rho = 1e\+308"):
        model.frequencies_hz(6)


def test_own_state_restores_like_set_state_and_keeps_the_state_intact():
    """set_own_state (the FMU's rollback of a state it took: no checks) continues exactly like set_state, and takes
    copies: the state restores again after the steps."""
    model = BeamModel(BeamParams(zeta=0.01))
    rng = np.random.default_rng(5)
    loads = [rng.normal(size=3 * model.n_stations) for _ in range(6)]
    base = np.array([0.0, 1e-3, -2e-3, 1e-4, 0.0])
    model.initialize(0.0, loads[0])
    model.step(0.1, loads[0], base, base)
    state = model.get_state()

    def run() -> list[bytes]:
        out = []
        for ld in loads[1:]:
            model.step(0.1, ld, base, base)
            out.append(model.u.tobytes() + model.v.tobytes() + model.a.tobytes())
        return out

    ref = run()
    for _ in range(2):
        model.set_own_state(state)
        assert model.t == state["t"] and model.base.tobytes() == state["base"].tobytes()
        assert run() == ref
    model.set_state(state)
    assert run() == ref


class _CountingOperator:
    """A matrix that counts its products (to see which parts of a step are computed)."""

    def __init__(self, matrix):
        self.matrix, self.products = matrix, 0

    def __matmul__(self, x):
        self.products += 1
        return self.matrix @ x


def test_a_restep_from_the_same_state_reuses_the_predictor_and_equals_a_fresh_step():
    """The passes of an implicitly coupled step restart from one state with new loads: the state part of the
    Newmark right-hand side, M (4/h^2 u + 4/h v + a) + C (2/h u + v), is computed once for the bits of (u, v, a, h)
    and reused. The re-step equals, bit for bit, the same step of a model that never saw that state; a changed
    state (even in place) or step size is computed anew, and callers get copies."""
    model = BeamModel(BeamParams(zeta=0.01))
    rng = np.random.default_rng(11)
    first, second = (rng.normal(size=3 * model.n_stations) for _ in range(2))
    model.initialize(0.0, first)
    model.step(0.1, first)
    state = model.get_state()
    fresh = BeamModel(BeamParams(zeta=0.01))
    fresh.initialize(0.0, first)
    fresh.set_state(state)
    fresh.step(0.1, second)  # never saw a step from this state before: no reuse

    m_op, c_op = _CountingOperator(model._M_op), _CountingOperator(model._C_op)
    model._M_op, model._C_op = m_op, c_op
    model.step(0.1, first)  # pass 1: the predictor is computed
    computed = (m_op.products, c_op.products)
    model.set_own_state(state)
    model.step(0.1, second)  # pass 2, from the same state: reused
    again = (m_op.products - computed[0], c_op.products - computed[1])
    assert computed == (1, 2) and again == (0, 1)  # the predictor's M and C products; the refinement's C one
    assert model.u.tobytes() == fresh.u.tobytes() and model.a.tobytes() == fresh.a.tobytes()

    def direct(h: float) -> np.ndarray:
        b = m_op.matrix @ ((4.0 / h**2) * model.u + (4.0 / h) * model.v + model.a)
        return b + c_op.matrix @ ((2.0 / h) * model.u + model.v)

    b = model.predictor_rhs(0.1)
    b[:] = np.nan  # a copy: the kept one is untouched
    assert np.array_equal(model.predictor_rhs(0.1), direct(0.1))
    model.u[3] += 1e-6  # changed in place
    assert np.array_equal(model.predictor_rhs(0.1), direct(0.1))
    assert np.array_equal(model.predictor_rhs(0.05), direct(0.05))
