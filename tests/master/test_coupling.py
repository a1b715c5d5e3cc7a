"""The coupling algorithms on in-process components with a known monolithic solution.

Two linear first-order systems, backward Euler in each component:
    A: x' = -a x + b y      (input y from B)
    B: y' = -c y + d x + e  (input x from A)
The monolithic backward-Euler step solves the 2x2 system exactly; converged Gauss–Seidel and Jacobi
iterations must reproduce it to the coupling tolerance, explicit coupling must not (it is a different,
first-order-lagged scheme), and rollback must be exact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim_master import Connection, CoSimulation, CouplingError, CouplingOptions, StepRejected


class LinearComponent:
    """z' = -k z + g u + f, backward Euler; input u, output z."""

    def __init__(self, name: str, k: float, g: float, f: float = 0.0, z0: float = 0.0) -> None:
        self.name, self.k, self.g, self.f = name, k, g, f
        self.z = z0
        self.u = 0.0
        self.t = 0.0
        self.steps = 0
        self.saved: dict[int, tuple] = {}
        self.fail_at: float | None = None

    def reference(self, variable: str) -> int:
        refs = {"u": 0, "z": 1}
        if variable not in refs:
            raise KeyError(variable)
        return refs[variable]

    def variable_names(self, causality=None):
        return ["u", "z"]

    def enter_initialization(self, start_time, parameters):
        self.t = start_time

    def exit_initialization(self):
        pass

    def set(self, refs, values):
        for r, v in zip(refs, values, strict=False):
            assert r == 0
            self.u = float(v)

    def get(self, refs):
        return np.array([self.z if r == 1 else self.u for r in refs])

    def do_step(self, t, h):
        assert abs(t - self.t) < 1e-12, "doStep must start where the state is"
        if self.fail_at is not None and t + h > self.fail_at:
            raise StepRejected(self.name, t, "Newton diverged (test)")
        self.z = (self.z + h * (self.g * self.u + self.f)) / (1 + h * self.k)
        self.t = t + h
        self.steps += 1

    def save_state(self):
        key = len(self.saved) + 1
        self.saved[key] = (self.z, self.u, self.t)
        return key

    def restore_state(self, s):
        self.z, self.u, self.t = self.saved[s]

    def free_state(self, s):
        del self.saved[s]

    def terminate(self):
        pass


CONNS = [Connection("A", "z", "B", "u"), Connection("B", "z", "A", "u")]


def monolithic(a, b, c, d, e, h, n):
    x = y = 0.0
    out = []
    M = np.array([[1 + h * a, -h * b], [-h * d, 1 + h * c]])
    for _ in range(n):
        x, y = np.linalg.solve(M, [x, y + h * e])
        out.append((x, y))
    return np.array(out)


def make(b=0.5, d=0.8, e=1.0):
    return {"A": LinearComponent("A", 1.0, b), "B": LinearComponent("B", 2.0, d, e)}


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_iterative_coupling_reproduces_monolithic(scheme: str) -> None:
    comps = make()
    co = CoSimulation(comps, CONNS, CouplingOptions(scheme=scheme, rtol=1e-13, atol=1e-15, max_iterations=100))
    co.setup(0.0, {})
    ref = monolithic(1.0, 0.5, 2.0, 0.8, 1.0, 0.1, 50)
    got = []
    for _ in range(50):
        co.step(0.1)
        got.append((comps["A"].z, comps["B"].z))
    # tolerance: rtol 1e-13 on each field -> 1e-12 on the states
    np.testing.assert_allclose(np.array(got), ref, rtol=1e-11, atol=1e-13)


def test_explicit_coupling_differs_from_monolithic_at_first_order() -> None:
    comps = make()
    co = CoSimulation(comps, CONNS, CouplingOptions(iterative=False))
    co.setup(0.0, {})
    for _ in range(10):
        rec = co.step(0.1)
        assert rec.iterations == 1
    ref = monolithic(1.0, 0.5, 2.0, 0.8, 1.0, 0.1, 10)[-1]
    err = abs(comps["A"].z - ref[0]) / abs(ref[0])
    assert 1e-4 < err < 0.2  # lagged coupling: an O(h) splitting error, not zero


def test_explicit_jacobi_uses_previous_step_outputs() -> None:
    comps = make()
    co = CoSimulation(comps, CONNS, CouplingOptions(scheme="jacobi", iterative=False))
    co.setup(0.0, {})
    co.step(0.1)
    # A saw y(0) = 0 -> x1 = 0; B saw x(0) = 0 -> y1 = h e / (1 + h c)
    assert comps["A"].z == 0.0
    assert comps["B"].z == pytest.approx(0.1 / 1.2, rel=1e-15)


def test_uncoupled_first_component_converges_at_first_check_with_zero_residual() -> None:
    comps = make(b=0.0)  # A ignores its input: no feedback
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-12))
    co.setup(0.0, {})
    for _ in range(20):
        rec = co.step(0.1)
        assert rec.converged and rec.iterations == 2
        assert all(v == 0.0 for v in rec.residuals[-1].values())


def test_rollback_restores_every_component_each_iteration() -> None:
    comps = make()
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-12))
    co.setup(0.0, {})
    rec = co.step(0.1)
    assert rec.iterations > 2
    assert comps["A"].steps == rec.iterations and comps["B"].steps == rec.iterations
    assert comps["A"].saved == {} and comps["B"].saved == {}  # every state freed


def test_nonconvergence_is_an_error_with_time_iterations_and_residual() -> None:
    comps = make(b=30.0, d=30.0)  # strong coupling: GS contraction factor > 1 at h = 0.1
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-10, max_iterations=8, acceleration="none"))
    co.setup(0.0, {})
    with pytest.raises(CouplingError) as info:
        co.step(0.1)
    err = info.value
    assert err.iterations == 8 and err.time == pytest.approx(0.1) and len(err.residuals) == 8
    assert "t = 0.1" in str(err) and "8 iterations" in str(err) and "B->A" in str(err)  # the fed-back field


def test_nonconvergence_warn_mode_accepts_with_warning() -> None:
    comps = make(b=30.0, d=30.0)
    co = CoSimulation(
        comps, CONNS, CouplingOptions(rtol=1e-10, max_iterations=3, on_nonconvergence="warn", acceleration="none")
    )
    co.setup(0.0, {})
    with pytest.warns(RuntimeWarning, match="did not converge"):
        rec = co.step(0.1)
    assert not rec.converged and rec.iterations == 3


def test_rejected_step_propagates_with_component_name() -> None:
    comps = make()
    comps["B"].fail_at = 0.25
    co = CoSimulation(comps, CONNS, CouplingOptions())
    co.setup(0.0, {})
    co.step(0.1)
    co.step(0.1)
    with pytest.raises(StepRejected, match="'B'.*Newton diverged"):
        co.step(0.1)
    assert comps["A"].saved == {}


@pytest.mark.parametrize(
    "kwargs, culprit",
    [
        ({"rtol": -1.0}, "rtol"),
        ({"atol": math.nan}, "atol"),
        ({"max_iterations": 0}, "max_iterations"),
        ({"scheme": "newton"}, "scheme"),
        ({"on_nonconvergence": "ignore"}, "on_nonconvergence"),
    ],
)
def test_bad_options_name_the_option(kwargs: dict, culprit: str) -> None:
    with pytest.raises(ValueError, match=culprit):
        CouplingOptions(**kwargs).validate()


def test_connection_to_missing_variable_is_named() -> None:
    comps = make()
    with pytest.raises(ValueError, match="no variable 'nope'"):
        CoSimulation(comps, [Connection("A", "nope", "B", "u")])
    with pytest.raises(ValueError, match="no component named 'C'"):
        CoSimulation(comps, [Connection("C", "z", "B", "u")])


@pytest.mark.parametrize(
    "acceleration, relaxation, d",
    [
        ("constant", 0.2, -30.0),
        ("aitken", 0.5, -30.0),
        ("aitken", 0.5, 30.0),
        ("iqn-ils", 0.5, 30.0),
        ("iqn-ils", 0.5, -30.0),
    ],
)
def test_acceleration_converges_where_plain_gauss_seidel_diverges(
    acceleration: str, relaxation: float, d: float
) -> None:
    """Strong coupling (b = 30, d = +-30, h = 0.1): the GS fixed-point map x -> H(x) has the factor
    rho = (h d/(1+2h)) (h b/(1+h)) = +-6.8, so plain GS diverges. Constant under-relaxation w converges when
    |1 + w (rho - 1)| < 1 (rho = -6.8, w = 0.2: -0.56), Aitken's dynamic relaxation for either sign; both to
    the monolithic solution."""
    comps = make(b=30.0, d=d)
    co = CoSimulation(
        comps, CONNS, CouplingOptions(rtol=1e-12, max_iterations=200, acceleration=acceleration, relaxation=relaxation)
    )
    co.setup(0.0, {})
    ref = monolithic(1.0, 30.0, 2.0, d, 1.0, 0.1, 5)
    iters = []
    for k in range(5):
        rec = co.step(0.1)
        assert rec.converged
        iters.append(rec.iterations)
        np.testing.assert_allclose([comps["A"].z, comps["B"].z], ref[k], rtol=1e-9)
    if acceleration == "aitken":
        assert max(iters) <= 10
    if acceleration == "iqn-ils":
        # scalar linear map: the first step is relaxation + one secant step (exact) + the check; from the
        # second step on the reused column makes the first quasi-Newton update exact
        assert iters[0] <= 3 and max(iters[1:]) <= 2


class VectorLinear:
    """z' = -K z + G u + f (vectors), backward Euler; inputs u[i], outputs z[i]."""

    def __init__(self, name: str, k: np.ndarray, g: np.ndarray, f: np.ndarray) -> None:
        self.name, self.k, self.g, self.f = name, k, g, f
        n = k.shape[0]
        self.z = np.zeros(n)
        self.u = np.zeros(g.shape[1])
        self.t = 0.0
        self.saved: dict[int, tuple] = {}
        self.capabilities = {"canHandleVariableCommunicationStepSize": True}

    def reference(self, variable: str) -> int:
        kind, i = variable.split("[")
        i = int(i.rstrip("]"))
        if kind == "u":
            return i
        if kind == "z":
            return 1000 + i
        raise KeyError(variable)

    def variable_names(self, causality=None):
        return []

    def enter_initialization(self, start_time, parameters):
        self.t = start_time

    def exit_initialization(self):
        pass

    def set(self, refs, values):
        self.u[np.asarray(refs)] = values

    def get(self, refs):
        return self.z[np.asarray(refs) - 1000].copy()

    def do_step(self, t, h):
        n = self.z.size
        self.z = np.linalg.solve(np.eye(n) + h * self.k, self.z + h * (self.g @ self.u + self.f))
        self.t = t + h

    def save_state(self):
        key = len(self.saved) + 1
        while key in self.saved:
            key += 1
        self.saved[key] = (self.z.copy(), self.u.copy(), self.t)
        return key

    def restore_state(self, s):
        z, u, t = self.saved[s]
        self.z, self.u, self.t = z.copy(), u.copy(), t

    def free_state(self, s):
        del self.saved[s]

    def terminate(self):
        pass


def _vector_pair(n: int = 6, gain: float = 25.0):
    rng = np.random.default_rng(7)
    ka = np.diag(rng.uniform(0.5, 2.0, n))
    kb = np.diag(rng.uniform(1.0, 3.0, n))
    ga = gain * rng.standard_normal((n, n)) / np.sqrt(n)
    gb = gain * rng.standard_normal((n, n)) / np.sqrt(n)
    fb = rng.standard_normal(n)
    comps = {"A": VectorLinear("A", ka, ga, np.zeros(n)), "B": VectorLinear("B", kb, gb, fb)}
    conns = [Connection("A", f"z[{i}]", "B", f"u[{i}]") for i in range(n)]
    conns += [Connection("B", f"z[{i}]", "A", f"u[{i}]") for i in range(n)]
    return comps, conns, (ka, kb, ga, gb, fb)


def _vector_monolithic(mats, h: float, steps: list[float] | None = None, n_steps: int = 0) -> np.ndarray:
    ka, kb, ga, gb, fb = mats
    n = ka.shape[0]
    x = np.zeros(2 * n)
    hs = steps if steps is not None else [h] * n_steps
    for hk in hs:
        m = np.block([[np.eye(n) + hk * ka, -hk * ga], [-hk * gb, np.eye(n) + hk * kb]])
        x = np.linalg.solve(m, x + hk * np.concatenate([np.zeros(n), fb]))
    return x


def test_iqn_ils_converges_on_a_strongly_coupled_vector_system_where_aitken_and_plain_gs_struggle() -> None:
    """Six coupled states each side, random coupling gain 25 at h = 0.1: the GS map's spectral radius is
    > 1 (plain GS diverges). IQN-ILS reproduces the monolithic backward-Euler solution, and with the reuse
    of past steps each later step needs at most 3 passes (the map is linear and the same every step, so
    the reused columns span it)."""
    comps, conns, mats = _vector_pair()
    ka, kb, ga, gb, _ = mats
    h = 0.1
    jac = np.linalg.solve(np.eye(6) + h * ka, h * ga)  # dx/du of A
    jbc = np.linalg.solve(np.eye(6) + h * kb, h * gb)
    rho = max(abs(np.linalg.eigvals(jbc @ jac)))
    assert rho > 1.5  # plain Gauss-Seidel diverges
    co = CoSimulation(comps, conns, CouplingOptions(rtol=1e-11, max_iterations=60, acceleration="iqn-ils"))
    co.setup(0.0, {})
    iters = [co.step(h).iterations for _ in range(20)]
    ref = _vector_monolithic(mats, h, n_steps=20)
    got = np.concatenate([comps["A"].z, comps["B"].z])
    assert np.linalg.norm(got - ref) <= 1e-9 * np.linalg.norm(ref)  # the tolerance is on field norms
    assert iters[0] <= 14 and max(iters[5:]) <= 3
    plain = _vector_pair()[0]
    co = CoSimulation(plain, conns, CouplingOptions(rtol=1e-11, max_iterations=60, acceleration="none"))
    co.setup(0.0, {})
    with pytest.raises(CouplingError):
        co.step(h)


def test_iqn_ils_without_reuse_and_with_column_limit_still_converges() -> None:
    comps, conns, mats = _vector_pair()
    co = CoSimulation(
        comps, conns, CouplingOptions(rtol=1e-11, max_iterations=60, acceleration="iqn-ils", iqn_reuse=0, iqn_columns=4)
    )
    co.setup(0.0, {})
    for _ in range(3):
        rec = co.step(0.1)
        assert rec.converged and rec.qn.columns <= 4
    ref = _vector_monolithic(mats, 0.1, n_steps=3)
    got = np.concatenate([comps["A"].z, comps["B"].z])
    assert np.linalg.norm(got - ref) <= 1e-9 * np.linalg.norm(ref)  # the tolerance is on field norms


def test_step_cut_on_nonconvergence_covers_the_step_with_smaller_substeps() -> None:
    """b = d = 30: the GS factor rho ~ 6.8 at h = 0.1, ~1.9 at h/2 and ~0.34 at h/5. With step_cut the master
    tries h, then h/2, then covers [t, t + h] with five steps h/5: the result is the monolithic solution of
    those five steps; without it the same step is an error."""
    comps = make(b=30.0, d=30.0)
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-12, max_iterations=30, step_cut=True, acceleration="none"))
    co.setup(0.0, {})
    rec = co.step(0.1)
    assert co.t == 0.1 and co.step_index == 1  # exactly on the grid after five sub-steps
    assert rec.substeps == 5 and [round(h, 12) for h, _ in rec.attempts] == [0.1, 0.05]
    assert all("did not converge" in why for _, why in rec.attempts)
    ref = monolithic(1.0, 30.0, 2.0, 30.0, 1.0, 0.02, 5)[-1]
    np.testing.assert_allclose([comps["A"].z, comps["B"].z], ref, rtol=1e-9)
    assert comps["A"].saved == {} and comps["B"].saved == {}


def test_step_cut_on_a_rejected_step_and_clear_error_below_min_step() -> None:
    comps = make()
    comps["B"].fail_at = 0.15  # B cannot step past t = 0.15 with a step that crosses it ... ever
    co = CoSimulation(comps, CONNS, CouplingOptions(step_cut=True, min_step=0.01))
    co.setup(0.0, {})
    co.step(0.1)
    with pytest.raises(CouplingError) as info:
        co.step(0.1)
    msg = str(info.value)
    assert "min_step = 0.01" in msg and "h = 0.1 s" in msg and "h = 0.05 s" in msg and "h = 0.02 s" in msg
    assert "h = 0.01 s" in msg and "Newton diverged" in msg
    assert info.value.component == "B"
    assert 0.14 - 1e-12 <= co.t <= 0.15 + 1e-12  # the substeps that succeeded are kept (0.12, 0.14, ...)


def test_variable_steps_are_refused_for_a_component_that_cannot_handle_them() -> None:
    comps, conns, _ = _vector_pair()
    comps["B"].capabilities = {"canHandleVariableCommunicationStepSize": False}
    with pytest.raises(ValueError, match="'B' declares canHandleVariableCommunicationStepSize = false"):
        CoSimulation(comps, conns, CouplingOptions(adaptive=True))
    co = CoSimulation(comps, conns, CouplingOptions())  # fixed steps are fine
    co.setup(0.0, {})
    co.step(0.1)
    co.step(0.1)
    with pytest.raises(ValueError, match="differs from the first one.*'B' declares"):
        co.step(0.05)  # e.g. a last, shorter step to reach a stop time


@pytest.mark.parametrize("estimate", ["extrapolation", "doubling"])
def test_adaptive_step_follows_the_transient_and_meets_its_tolerance(estimate: str) -> None:
    """Weak coupling (b = 0.5, d = 0.8), fast initial transient of B (c = 2): the adaptive master starts at
    h = 1e-3 and ends with steps more than 10x larger; every accepted step has an error estimate <= 1; the
    final state equals the monolithic backward Euler on the same (accepted) steps to the coupling tolerance,
    and halving error_rtol takes more steps."""
    counts = []
    for tol in (1e-3, 2.5e-4):
        comps = make()
        co = CoSimulation(
            comps,
            CONNS,
            CouplingOptions(
                rtol=1e-13,
                atol=1e-15,
                adaptive=True,
                error_estimate=estimate,
                error_rtol=tol,
                integrator_order=1,
                max_step=1.0,
            ),
        )
        co.setup(0.0, {})
        recs = co.run(0.0, 5.0, 1e-3)
        assert co.t == pytest.approx(5.0, abs=1e-12)
        assert all(r.error <= 1.0 for r in recs[1:])  # the first step has no extrapolation to compare
        hs = [r.h for r in recs]
        assert hs[-2] > 10 * hs[0]
        steps = [hh for r in recs for hh in ([r.h / 2, r.h / 2] if estimate == "doubling" else [r.h])]
        x = y = 0.0
        for hk in steps:
            m = np.array([[1 + hk * 1.0, -hk * 0.5], [-hk * 0.8, 1 + hk * 2.0]])
            x, y = np.linalg.solve(m, [x, y + hk * 1.0])
        np.testing.assert_allclose([comps["A"].z, comps["B"].z], [x, y], rtol=1e-10)
        counts.append(len(recs))
    assert counts[1] > counts[0]


def test_adaptive_step_rejects_and_retries_after_a_failure() -> None:
    comps = make(b=30.0, d=30.0)  # diverges at h >~ 0.05
    co = CoSimulation(
        comps, CONNS, CouplingOptions(rtol=1e-12, max_iterations=30, adaptive=True, error_rtol=1.0, acceleration="none")
    )
    co.setup(0.0, {})
    rec = co.adaptive_step(0.1, 1.0)
    assert rec.attempts and "did not converge" in rec.attempts[0][1] and rec.h < 0.05
    assert rec.h_next <= rec.h


def test_non_finite_outputs_name_the_component_and_the_variable() -> None:
    comps = make()
    comps["B"].f = math.nan
    co = CoSimulation(comps, CONNS, CouplingOptions())
    co.setup(0.0, {})
    pattern = r"component 'B' produced non-finite outputs at t = 0.1 s .*z = nan"
    with pytest.raises(CouplingError, match=pattern) as info:
        co.step(0.1)
    assert info.value.component == "B" and info.value.variable == "z"


def test_iqn_ils_keeps_its_columns_under_step_doubling() -> None:
    """Step doubling alternates h and h/2: IQN-ILS keeps the past columns of each step size."""
    comps, conns, _ = _vector_pair(gain=2.0)
    co = CoSimulation(
        comps,
        conns,
        CouplingOptions(
            rtol=1e-11, max_iterations=60, adaptive=True, error_rtol=10.0, acceleration="iqn-ils", max_step=0.1
        ),
    )
    co.setup(0.0, {})
    recs = co.run(0.0, 1.0, 0.1)
    assert max(r.qn.columns for r in recs[2:]) >= 2


def test_a_well_predicted_step_costs_one_pass() -> None:
    """The convergence check runs after every pass on the residual of the pass just made: started at the
    coupled equilibrium (x' = y' = 0), the extrapolated guess is exact and every step takes one pass of
    each component; perturbed, the first steps need more."""
    a, b, c, d, e = 1.0, 0.5, 2.0, 0.8, 1.0
    x_eq, y_eq = np.linalg.solve([[a, -b], [-d, c]], [0.0, e])
    comps = {"A": LinearComponent("A", a, b, z0=x_eq), "B": LinearComponent("B", c, d, e, z0=y_eq)}
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-12, acceleration="none"))
    co.setup(0.0, {})
    assert all(co.step(0.1).iterations == 1 for _ in range(20))
    comps["A"].z *= 1.01
    assert co.step(0.1).iterations > 1


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_explicit_step_doubling_retries_from_the_values_at_t(scheme: str) -> None:
    """Explicit coupling updates the exchanged values in place; step doubling rolls back to the same checkpoint
    twice (after the full step, and after a rejection), so the retry must start from the values at t, not from
    the rejected attempt's: an adaptive step accepted after rejections equals the same step taken at once."""

    def first_step(h_try: float) -> tuple[float, tuple[float, float]]:
        comps = make()
        co = CoSimulation(
            comps,
            CONNS,
            CouplingOptions(scheme=scheme, iterative=False, adaptive=True, error_rtol=1e-4, error_atol=1e-8),
        )
        co.setup(0.0, {})
        rec = co.adaptive_step(h_try, 10.0)
        assert bool(rec.attempts) == (h_try == 0.5)
        return rec.h, (comps["A"].z, comps["B"].z)

    h, after_rejections = first_step(0.5)
    assert first_step(h) == (h, after_rejections)


def test_prepared_reads_and_writes_serve_components_with_and_without_their_own() -> None:
    """The master reads and writes every field through a prepared accessor (cosim_master.component.reader/writer):
    a component's own ``reader``/``writer`` when it has them, else its ``get``/``set``; the run is the same."""
    from cosim_master.component import reader, writer

    plain = LinearComponent("a", 1.0, 0.5)
    plain.z = 2.5
    assert reader(plain, np.array([1]))().tolist() == [2.5]
    writer(plain, np.array([0]))(np.array([0.75]))
    assert plain.u == 0.75

    class Prepared(LinearComponent):
        made: list[str] = []

        def reader(self, refs):
            self.made.append(f"reader {refs.tolist()}")
            return lambda: self.get(refs)

        def writer(self, refs):
            self.made.append(f"writer {refs.tolist()}")
            return lambda values: self.set(refs, values)

    def run(cls):
        comps = {"a": cls("a", 1.0, 0.5, f=1.0), "b": cls("b", 2.0, -0.3, f=0.2)}
        conns = [Connection("a", "z", "b", "u"), Connection("b", "z", "a", "u")]
        co = CoSimulation(comps, conns, CouplingOptions(rtol=1e-12))
        co.setup(0.0, {})
        co.run(0.0, 1.0, 0.1)
        return comps["a"].z, comps["b"].z

    assert run(Prepared) == run(LinearComponent)
    assert sorted(Prepared.made) == ["reader [1]", "reader [1]", "writer [0]", "writer [0]"]  # made once, at the start
