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

    def variable_names(self, causality=None):  # noqa: ANN001, ANN201
        return ["u", "z"]

    def enter_initialization(self, start_time, parameters):  # noqa: ANN001, ANN201
        self.t = start_time

    def exit_initialization(self):  # noqa: ANN201
        pass

    def set(self, refs, values):  # noqa: ANN001, ANN201
        for r, v in zip(refs, values, strict=False):
            assert r == 0
            self.u = float(v)

    def get(self, refs):  # noqa: ANN001, ANN201
        return np.array([self.z if r == 1 else self.u for r in refs])

    def do_step(self, t, h):  # noqa: ANN001, ANN201
        assert abs(t - self.t) < 1e-12, "doStep must start where the state is"
        if self.fail_at is not None and t + h > self.fail_at:
            raise StepRejected(self.name, t, "Newton diverged (test)")
        self.z = (self.z + h * (self.g * self.u + self.f)) / (1 + h * self.k)
        self.t = t + h
        self.steps += 1

    def save_state(self):  # noqa: ANN201
        key = len(self.saved) + 1
        self.saved[key] = (self.z, self.u, self.t)
        return key

    def restore_state(self, s):  # noqa: ANN001, ANN201
        self.z, self.u, self.t = self.saved[s]

    def free_state(self, s):  # noqa: ANN001, ANN201
        del self.saved[s]

    def terminate(self):  # noqa: ANN201
        pass


CONNS = [Connection("A", "z", "B", "u"), Connection("B", "z", "A", "u")]


def monolithic(a, b, c, d, e, h, n):  # noqa: ANN001, ANN201
    x = y = 0.0
    out = []
    M = np.array([[1 + h * a, -h * b], [-h * d, 1 + h * c]])
    for _ in range(n):
        x, y = np.linalg.solve(M, [x, y + h * e])
        out.append((x, y))
    return np.array(out)


def make(b=0.5, d=0.8, e=1.0):  # noqa: ANN001, ANN201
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
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-10, max_iterations=8))
    co.setup(0.0, {})
    with pytest.raises(CouplingError) as info:
        co.step(0.1)
    err = info.value
    assert err.iterations == 8 and err.time == pytest.approx(0.1) and len(err.residuals) == 8
    assert "t = 0.1" in str(err) and "8 iterations" in str(err) and "A->B" in str(err)


def test_nonconvergence_warn_mode_accepts_with_warning() -> None:
    comps = make(b=30.0, d=30.0)
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-10, max_iterations=3, on_nonconvergence="warn"))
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
    [({"rtol": -1.0}, "rtol"), ({"atol": math.nan}, "atol"), ({"max_iterations": 0}, "max_iterations"),
     ({"scheme": "newton"}, "scheme"), ({"on_nonconvergence": "ignore"}, "on_nonconvergence")],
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


@pytest.mark.parametrize("acceleration, relaxation, d", [("constant", 0.2, -30.0), ("aitken", 0.5, -30.0),
                                                         ("aitken", 0.5, 30.0)])
def test_acceleration_converges_where_plain_gauss_seidel_diverges(acceleration: str, relaxation: float,
                                                                  d: float) -> None:
    """Strong coupling (b = 30, d = +-30, h = 0.1): the GS fixed-point map x -> H(x) has the factor
    rho = (h d/(1+2h)) (h b/(1+h)) = +-6.8, so plain GS diverges. Constant under-relaxation w converges when
    |1 + w (rho - 1)| < 1 (rho = -6.8, w = 0.2: -0.56), Aitken's dynamic relaxation for either sign; both to
    the monolithic solution."""
    comps = make(b=30.0, d=d)
    co = CoSimulation(comps, CONNS, CouplingOptions(rtol=1e-12, max_iterations=200, acceleration=acceleration,
                                                    relaxation=relaxation))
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
