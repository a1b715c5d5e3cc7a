"""The master's time grid: fixed steps land on t0 + k h computed from the step count (correctly rounded, no
``t += h`` drift), every doStep spans exactly its grid interval (communicationStepSize = t_(k+1) - t_k, so
that t_k + h_k == t_(k+1) in doubles, the FMI contract between consecutive steps), a stop time that is not a
whole number of steps ends with one shorter step, and step cuts and adaptive runs still end exactly on the
grid.

The reference value of a grid point is the double nearest to the exact decimal t0 + k h (``Fraction`` of the
decimals typed): 3 steps of 0.1 s end at 0.3, which is also libcosim's point (nanosecond count / 1e9), where
accumulation gives 0.30000000000000004.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from cosim_master import Connection, CoSimulation, CouplingOptions, StepRejected
from cosim_master.timegrid import TimeGrid, grid_step


def exact(t0: str, h: str, k: int) -> float:
    """The correctly rounded t0 + k h of the decimals t0, h."""
    return float(Fraction(t0) + k * Fraction(h))


def assert_contiguous(calls: list[tuple[float, float]], t0: float, t_end: float, nominal: float) -> None:
    """The doSteps cover [t0, t_end] end to end in doubles: the first starts at t0, each next one starts
    exactly where the previous ended (t + h, one rounding-free addition), the last ends at t_end; and each
    step size is its nominal value to the rounding of the grid points (an ulp of the end point each)."""
    assert calls[0][0] == t0
    for (t, h), (t_next, _) in zip(calls, calls[1:], strict=False):
        assert t + h == t_next, (t, h, t_next)
    assert calls[-1][0] + calls[-1][1] == t_end
    for t, h in calls:
        assert abs(h - nominal) <= 2 * np.spacing(t + h), (t, h)


class Recorder:
    """z' = u - z (explicit Euler); records every doStep's (currentCommunicationPoint, communicationStepSize).

    ``reject(t, h)`` True makes doStep raise StepRejected (for step cuts); ``capabilities`` as an FMU's."""

    def __init__(self, name: str, reject=None, capabilities: dict | None = None) -> None:
        self.name = name
        self.z = self.u = 0.0
        self.calls: list[tuple[float, float]] = []  # every doStep, rejected ones included
        self.accepted: list[tuple[float, float]] = []
        self.reject = reject
        self.capabilities = capabilities or {"canHandleVariableCommunicationStepSize": True}
        self._states: dict[int, tuple] = {}

    def reference(self, variable: str) -> int:
        return {"u": 0, "z": 1}[variable]

    def variable_names(self, causality=None):
        return ["u", "z"]

    def enter_initialization(self, start_time, parameters):
        self.z = 1.0 if self.name == "A" else 0.0

    def exit_initialization(self):
        pass

    def set(self, refs, values):
        self.u = float(values[0])

    def get(self, refs):
        return np.array([self.z if r == 1 else self.u for r in refs])

    def do_step(self, t, h):
        self.calls.append((t, h))
        if self.reject is not None and self.reject(t, h):
            raise StepRejected(self.name, t, "too large a step (test)")
        self.z += h * (self.u - self.z)
        self.accepted.append((t, h))

    def save_state(self):
        key = len(self._states) + 1
        self._states[key] = (self.z, self.u, len(self.accepted))
        return key

    def restore_state(self, s):
        self.z, self.u, n = self._states[s]
        del self.accepted[n:]

    def free_state(self, s):
        self._states.pop(s, None)

    def terminate(self):
        pass


CONNS = [Connection("A", "z", "B", "u"), Connection("B", "z", "A", "u")]


def pair(t0: float = 0.0, reject=None, capabilities=None, **options) -> tuple[CoSimulation, dict]:
    comps = {"A": Recorder("A", reject, capabilities), "B": Recorder("B", None, capabilities)}
    co = CoSimulation(comps, CONNS, CouplingOptions(**({"scheme": "jacobi", "iterative": False} | options)))
    co.setup(t0, {})
    return co, comps


# ------------------------------------------------------------------------------------------- the grid itself
def test_grid_points_are_the_correctly_rounded_t0_plus_k_h() -> None:
    g = TimeGrid(0.0, 0.1)
    assert g(3) == 0.3 == exact("0", "0.1", 3) == 300_000_000 / 1e9  # libcosim's point
    assert 0.1 + 0.1 + 0.1 == 0.30000000000000004 != g(3)  # what accumulation gives
    assert all(g(k) == exact("0", "0.1", k) for k in range(0, 100_001, 7))
    g = TimeGrid(1.7, 0.01)
    assert all(g(k) == exact("1.7", "0.01", k) for k in range(2000))
    assert g(0) == 1.7
    g = TimeGrid(-2.5, 0.25)  # binary-exact values: the grid is exact
    assert [g(k) for k in range(5)] == [-2.5, -2.25, -2.0, -1.75, -1.5]


def test_step_count_and_whole_spans() -> None:
    assert TimeGrid(0.0, 0.1).steps(300.0) == (3000, True)
    assert TimeGrid(0.0, 0.1).steps(0.25) == (3, False)
    assert TimeGrid(0.0, 0.1).steps(0.05) == (1, False)
    assert TimeGrid(0.0, 1 / 3).steps(100.0) == (300, True)  # 0.3333333333333333: whole to rounding
    assert TimeGrid(0.0, 0.1).steps(300.0 + 1e-12) == (3000, True)
    assert TimeGrid(10.0, 0.1).steps(10.35) == (4, False)


# ------------------------------------------------------------------------------------------- fixed steps
@pytest.mark.parametrize("options", [{}, {"scheme": "gauss-seidel"}, {"iterative": True, "rtol": 1e-12, "atol": 1e-15}])
def test_n_steps_end_at_t0_plus_n_h_and_every_do_step_spans_its_grid_interval(options: dict) -> None:
    co, comps = pair(**options)
    for _ in range(3):
        co.step(0.1)
    assert co.t == exact("0", "0.1", 3) == 0.3
    co, comps = pair(**options)
    times = []
    for _ in range(10_000):
        times.append(co.step(0.1).time)
    assert co.t == 1000.0  # no drift after 10000 steps (accumulation gives 1000.0000000001588)
    assert times == [exact("0", "0.1", k) for k in range(1, 10_001)]
    for c in comps.values():
        points = sorted({t for t, _ in c.calls})
        assert points == [exact("0", "0.1", k) for k in range(10_000)]
        # every pass of a step gets the same size, the difference of its grid points
        assert all(h == grid_step(t, exact("0", "0.1", round(t / 0.1) + 1)) for t, h in c.calls)
        assert_contiguous(c.accepted, 0.0, 1000.0, 0.1)
        assert len({h for _, h in c.calls}) > 1  # 0.1, 0.09999999999999998, ...: the grid's rounding


def test_a_start_time_off_zero_is_on_the_grid_too() -> None:
    co, comps = pair(t0=12.3)
    recs = co.run(12.3, 15.3, 0.01)
    assert [r.time for r in recs] == [exact("12.3", "0.01", k) for k in range(1, 301)]
    assert co.t == 15.3
    assert_contiguous(comps["A"].calls, 12.3, 15.3, 0.01)
    assert [t for t, _ in comps["B"].calls] == [exact("12.3", "0.01", k) for k in range(300)]


def test_run_passes_h_on_the_last_step_too_and_ends_at_the_stop_time() -> None:
    """The last step of a whole number of steps is h to the rounding of the grid (the old
    ``min(h, stop - (t0 + k h))`` passed 0.0999999999999659 at 300 s) and the run ends exactly at the stop
    time."""
    co, comps = pair()
    recs = co.run(0.0, 300.0, 0.1)
    assert len(recs) == 3000 and co.t == 300.0 and recs[-1].time == 300.0
    assert_contiguous(comps["A"].calls, 0.0, 300.0, 0.1)
    assert [r.time for r in recs] == [exact("0", "0.1", k) for k in range(1, 3001)]


def test_a_fixed_step_component_runs_to_a_stop_where_the_old_last_step_was_ulps_short() -> None:
    """4100 s in 0.1 s steps: the old last step, 4100 - 40999 * 0.1 = 0.0999999999994543, was refused by a
    component that declares canHandleVariableCommunicationStepSize = false."""
    co, comps = pair(capabilities={"canHandleVariableCommunicationStepSize": False})
    co.run(0.0, 4100.0, 0.1, on_step=lambda t, rec: None)
    assert co.t == 4100.0
    assert_contiguous(comps["A"].calls, 0.0, 4100.0, 0.1)


def test_a_stop_time_off_the_grid_ends_with_one_shorter_step() -> None:
    co, comps = pair()
    recs = co.run(0.0, 0.25, 0.1)
    assert [r.h for r in recs] == [0.1, 0.1, 0.25 - 0.2]
    assert [r.time for r in recs] == [0.1, 0.2, 0.25] and co.t == 0.25
    assert comps["A"].calls == [(0.0, 0.1), (0.1, 0.1), (0.2, 0.25 - 0.2)]
    co, _ = pair(capabilities={"canHandleVariableCommunicationStepSize": False})
    with pytest.raises(ValueError, match="differs from the first one"):  # a fixed-step FMU refuses it
        co.run(0.0, 0.25, 0.1)


def test_a_change_of_step_size_starts_a_new_grid_at_the_present_time() -> None:
    co, comps = pair()
    for _ in range(3):
        co.step(0.1)
    for _ in range(7):
        co.step(0.05)
    assert co.t == exact("0.3", "0.05", 7) == 0.65
    calls = comps["A"].calls
    assert [t for t, _ in calls] == [0.0, 0.1, 0.2] + [exact("0.3", "0.05", j) for j in range(7)]
    assert_contiguous(calls[:3], 0.0, 0.3, 0.1)
    assert_contiguous(calls[3:], 0.3, 0.65, 0.05)


# ------------------------------------------------------------------------------------------- step cuts
@pytest.mark.parametrize("limit, sub", [(0.06, 0.05), (0.03, 0.02)])
def test_step_cuts_keep_the_outer_grid_and_give_the_sub_steps_their_nominal_size(limit: float, sub: float) -> None:
    """Steps from [0.2, 0.5) are rejected above ``limit``: they are covered by sub-steps h/2 (or h/5 = 0.02,
    after h/2 fails too), on their own grid from the outer grid point; the accepted steps cover [0, 1] end to
    end, each of its nominal size to the grid's rounding, and each macro step, as the run, ends exactly on
    the outer grid point."""

    def reject(t: float, h: float) -> bool:
        return 0.2 - 1e-12 <= t < 0.5 - 1e-12 and h > limit

    for options in ({}, {"iterative": True, "rtol": 1e-12, "atol": 1e-15}):
        co, comps = pair(reject=reject, step_cut=True, **options)
        recs = co.run(0.0, 1.0, 0.1)
        assert [r.time for r in recs] == [exact("0", "0.1", k) for k in range(1, 11)] and co.t == 1.0
        assert [r.substeps for r in recs] == [1, 1] + [round(0.1 / sub)] * 3 + [1] * 5
        acc = comps["A"].accepted
        n = round(0.1 / sub)
        assert len(acc) == 7 + 3 * n
        assert_contiguous(acc[:2], 0.0, 0.2, 0.1)
        assert_contiguous(acc[2 + 3 * n :], 0.5, 1.0, 0.1)
        for k in (2, 3, 4):  # the sub-steps of each cut step are on their own grid from the grid point
            seg = acc[2 + (k - 2) * n : 2 + (k - 1) * n]
            start = exact("0", "0.1", k)
            assert [t for t, _ in seg] == [exact(repr(start), repr(sub), j) for j in range(n)]
            assert_contiguous(seg, start, exact("0", "0.1", k + 1), sub)


# ------------------------------------------------------------------------------------------- adaptive
@pytest.mark.parametrize("estimate", ["extrapolation", "doubling"])
def test_an_adaptive_run_ends_exactly_at_the_stop_time(estimate: str) -> None:
    co, _ = pair(
        iterative=True,
        scheme="gauss-seidel",
        rtol=1e-12,
        atol=1e-15,
        adaptive=True,
        error_estimate=estimate,
        error_rtol=1e-3,
        max_step=0.7,
    )
    recs = co.run(0.0, 5.3, 1e-3)
    assert co.t == 5.3 and recs[-1].time == 5.3
    assert len({r.h for r in recs}) > 3  # the steps did vary


def test_a_step_cut_failure_keeps_each_attempts_last_residual() -> None:
    """The attempts of a failed step cut are listed with their reasons, the earlier ones shortened by cutting
    out their middle: what failed (the start) and the last pass's residual (the end) both stay."""
    from cosim_master.time_control import _attempt_list

    history = "; ".join(f"pass {k}: structure->thermal {1.0 / k:.3e}" for k in range(1, 12))
    why = f"coupling did not converge at t = 50 s (step 1, h = 50 s) within 11 iterations; residual history: {history}"
    text = _attempt_list([(50.0, why), (25.0, "the last reason, whole")])
    first = text.split("; h = 25 s: ")[0]
    assert first.startswith("h = 50 s: coupling did not converge at t = 50 s") and " ... " in first
    assert first.endswith("pass 11: structure->thermal 9.091e-02") and len(first) <= len("h = 50 s: ") + 160
    assert text.endswith("h = 25 s: the last reason, whole")
