"""The rollback checkpoint: the components' states and the master's memory saved, restored and freed together.

Two scalar components with backward-Euler dynamics (z' = -k z + g u + f) coupled both ways, with a state
store that counts what is held, so that a test sees every state saved, restored and freed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cosim_master import Connection, CoSimulation, CouplingError, CouplingOptions, StepRejected
from cosim_master.checkpoint import Checkpoint


class Scalar:
    """z' = -k z + g u + f, backward Euler; input u (ref 0), output z (ref 1); FMU-like state handles."""

    def __init__(self, name: str, k: float, g: float, f: float = 0.0) -> None:
        self.name, self.k, self.g, self.f = name, k, g, f
        self.z = self.u = self.t = 0.0
        self.states: dict[int, tuple[float, float, float]] = {}  # live state handles
        self._next = 0
        self.fail_on_call: int | None = None  # do_step call number (1-based) that is rejected
        self.calls = 0
        self.fail_free = False

    def reference(self, variable: str) -> int:
        return {"u": 0, "z": 1}[variable]

    def variable_names(self, causality: str | None = None) -> list[str]:
        return ["u", "z"]

    def enter_initialization(self, start_time: float, parameters: dict[str, Any]) -> None:
        self.t = start_time

    def exit_initialization(self) -> None:
        pass

    def set(self, refs: np.ndarray, values: np.ndarray) -> None:
        self.u = float(values[0])

    def get(self, refs: np.ndarray) -> np.ndarray:
        return np.array([self.z if r == 1 else self.u for r in refs])

    def do_step(self, t: float, h: float) -> None:
        self.calls += 1
        if self.calls == self.fail_on_call:
            raise StepRejected(self.name, t, "rejected (test)")
        self.z = (self.z + h * (self.g * self.u + self.f)) / (1 + h * self.k)
        self.t = t + h

    def save_state(self) -> int:
        self._next += 1
        self.states[self._next] = (self.z, self.u, self.t)
        return self._next

    def restore_state(self, s: int) -> None:
        self.z, self.u, self.t = self.states[s]

    def free_state(self, s: int) -> None:
        del self.states[s]
        if self.fail_free:
            raise RuntimeError("free failed (test)")

    def terminate(self) -> None:
        pass


CONNS = [Connection("A", "z", "B", "u"), Connection("B", "z", "A", "u")]


def make(**options: Any) -> CoSimulation:
    comps = {"A": Scalar("A", 1.0, 0.5), "B": Scalar("B", 2.0, 0.8, 1.0)}
    co = CoSimulation(comps, CONNS, CouplingOptions(**options))
    co.setup(0.0, {})
    return co


def state(co: CoSimulation) -> tuple[Any, ...]:
    """Everything a rollback must put back, comparable with ==."""
    comps = tuple((c.z, c.u, c.t) for c in co.components.values())
    mem = co.memory

    def values(d: dict[str, np.ndarray]) -> tuple[tuple[str, tuple[float, ...]], ...]:
        return tuple(sorted((k, tuple(v.tolist())) for k, v in d.items()))

    banks, h = co.acceleration.snapshot() or ({}, None)
    acc = (
        tuple(
            sorted(
                (k, tuple(tuple(v.ravel().tolist()) + tuple(w.ravel().tolist()) for v, w in cols))
                for k, cols in banks.items()
            )
        ),
        h,
    )
    return comps, values(mem.latest), values(mem.previous), mem.h_previous, mem.t, mem.step_index, acc


@pytest.mark.parametrize("iterative", [True, False])
def test_restore_twice_gives_the_same_state(iterative: bool) -> None:
    """Explicit steps update the exchanged values in place and IQN-ILS keeps columns across steps: a
    checkpoint restored, stepped from, and restored again is back at the same state, and the steps from
    either restore are the same to the bit."""
    co = make(iterative=iterative)
    for _ in range(3):
        co.step(0.1)
    cp = Checkpoint(co.components, co.memory, co.acceleration, co.timers)
    saved = state(co)
    runs = []
    for _ in range(2):
        for _ in range(4):
            co.step(0.1)
        runs.append(state(co))
        assert state(co) != saved
        cp.restore()
        assert state(co) == saved
    assert runs[0] == runs[1]
    cp.free()


def test_free_releases_the_component_states_and_restore_then_refuses_them() -> None:
    co = make()
    before = {n: dict(c.states) for n, c in co.components.items()}
    t_state = co.timers.state
    cp = Checkpoint(co.components, co.memory, co.acceleration, co.timers)
    assert cp.holds_states and all(len(c.states) == len(before[n]) + 1 for n, c in co.components.items())
    co.step(0.1)
    cp.free()
    assert not cp.holds_states
    assert {n: dict(c.states) for n, c in co.components.items()} == before
    assert co.timers.state > t_state  # the state calls are timed
    with pytest.raises(RuntimeError, match="freed"):
        cp.restore()
    cp.restore(components=False)  # the master's part is still there
    assert co.memory.step_index == 0 and co.memory.t == 0.0
    cp.free()  # a second free does nothing


def test_free_releases_every_state_when_one_component_fails_to_free() -> None:
    co = make()
    cp = Checkpoint(co.components, co.memory, co.acceleration, co.timers)
    co.components["A"].fail_free = True
    cp.free()
    assert all(not c.states for c in co.components.values())


def test_a_checkpoint_without_states_restores_the_master_only() -> None:
    co = make(iterative=False)
    co.step(0.1)
    cp = Checkpoint(co.components, co.memory, co.acceleration, co.timers, states=False)
    assert not cp.holds_states and all(not c.states for c in co.components.values())
    saved = state(co)
    co.step(0.1)
    cp.restore()
    assert state(co)[1:] == saved[1:]  # the master's memory
    assert state(co)[0] != saved[0]  # the components were not touched


def test_restore_after_an_exception_in_a_pass() -> None:
    """A component rejects pass 2 of an implicit step: the step puts the master's memory back itself (the
    components only under a step control that retries); the caller's checkpoint puts back everything, and
    the step from there equals the same step of a run that never failed."""
    co, ref = make(), make()
    for _ in range(3):
        co.step(0.1)
        ref.step(0.1)
    cp = Checkpoint(co.components, co.memory, co.acceleration, co.timers)
    saved = state(co)
    b = co.components["B"]
    b.fail_on_call = b.calls + 2
    with pytest.raises(StepRejected, match="rejected"):
        co.step(0.1)
    assert state(co)[1:] == saved[1:] and state(co)[0] != saved[0]
    cp.restore()
    cp.free()
    assert state(co) == saved
    assert co.step(0.1).residuals == ref.step(0.1).residuals
    assert state(co) == state(ref)


def test_an_implicit_step_under_a_retrying_step_control_rolls_its_components_back() -> None:
    """With step_cut (or adaptive) a failed implicit attempt leaves the components and the master at t."""
    co = make(step_cut=True, max_iterations=2, rtol=1e-15, atol=1e-300)
    saved = state(co)
    t = co.memory.now()
    with pytest.raises(CouplingError, match="did not converge"):
        co.iteration.attempt(t, 0.1)
    assert state(co) == saved
    assert all(len(c.states) == 0 for c in co.components.values())
