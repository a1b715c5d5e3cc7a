"""Rollback: the master's memory across macro steps and the checkpoint that saves and restores it with the
components' states.

A macro step that is repeated (every pass of an implicit step after the first, a step cut, a rejected
adaptive step, the half steps of step doubling) must start from exactly the state it started from the first
time: the components' FMU states (FMI 2.0 ``fmi2GetFMUstate``/``fmi2SetFMUstate``/``fmi2FreeFMUstate``)
*and* what the master itself carries from step to step, :class:`MasterMemory` (the exchanged values at t and
one step before, for the prediction; the previous step size; t and the step index) together with the
acceleration's memory of past steps (IQN-ILS's reused columns). preCICE does the same with its
checkpoints: ``writeCheckpoint``/``readCheckpoint`` for the solvers, its own copy of the coupling data and of
the acceleration's past iterations for itself.

A :class:`Checkpoint` saves all of it when it is made, :meth:`Checkpoint.restore` puts it back (any number of
times: the restored values are copies, so a step that updates them in place leaves the checkpoint intact),
and :meth:`Checkpoint.free` releases the component states. The wall time of the component state calls is
added to :attr:`Timers.state <cosim_master.records.Timers.state>`.
"""

from __future__ import annotations

import time as _time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .acceleration import Acceleration
from .component import Component
from .records import Timers
from .topology import FloatArray


@dataclass
class MasterMemory:
    """What the master carries from one macro step to the next (besides the acceleration's memory)."""

    latest: dict[str, FloatArray] = field(default_factory=dict)  # field -> its values at t
    previous: dict[str, FloatArray] = field(default_factory=dict)  # the accepted values one step before latest
    h_previous: float = 1.0  # the step from previous to latest (for the extrapolation)
    t: float | None = None  # the simulated time (None before initialization)
    step_index: int = 0  # macro steps completed

    def now(self) -> float:
        """The simulated time t; RuntimeError before the master was initialized."""
        if self.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called first")
        return self.t


class Checkpoint:
    """The state of a co-simulation at one time: the master's memory, the acceleration's memory of past steps
    and (with ``states``, the default) every component's FMU state, saved when the checkpoint is made.

    :meth:`restore` puts it back, as often as needed; :meth:`free` releases the component states (after which
    only the master's part can be restored). Without ``states`` the checkpoint holds the master's part only
    (for an attempt that rolls its components back itself).
    """

    def __init__(
        self,
        components: Mapping[str, Component],
        memory: MasterMemory,
        acceleration: Acceleration,
        timers: Timers,
        *,
        states: bool = True,
    ) -> None:
        self._components = components
        self._memory = memory
        self._acceleration = acceleration
        self._timers = timers
        self._latest = dict(memory.latest)
        self._previous = dict(memory.previous)
        self._h_previous = memory.h_previous
        self._t = memory.t
        self._step_index = memory.step_index
        self._acceleration_memory = acceleration.snapshot()
        self._states: dict[str, Any] | None = None
        self._freed = False
        if states:
            t0 = _time.perf_counter()
            self._states = {n: c.save_state() for n, c in components.items()}
            self._timers.state += _time.perf_counter() - t0

    @property
    def holds_states(self) -> bool:
        """True while the checkpoint holds component states (made with ``states`` and not freed)."""
        return self._states is not None

    def restore(self, *, master: bool = True, components: bool = True) -> None:
        """Put the saved state back: the master's memory and the acceleration's (``master``), then every
        component's state (``components``; a component's error propagates, the master's part is restored by
        then). RuntimeError for the component states of a freed checkpoint."""
        if master:
            memory = self._memory
            memory.latest, memory.previous = dict(self._latest), dict(self._previous)
            memory.h_previous, memory.t, memory.step_index = self._h_previous, self._t, self._step_index
            self._acceleration.restore(self._acceleration_memory)
        if not components:
            return
        if self._freed:
            raise RuntimeError("the checkpoint's component states were freed: they cannot be restored")
        states = self._states
        if states is not None:
            t0 = _time.perf_counter()
            for n, c in self._components.items():
                c.restore_state(states[n])
            self._timers.state += _time.perf_counter() - t0

    def free(self) -> None:
        """Release the component states, every one also when one of them fails (freeing after a failed
        component must not hide the failure being reported). A second call does nothing."""
        states = self._states
        if states is None:
            return
        self._states = None
        self._freed = True
        t0 = _time.perf_counter()
        for n, c in self._components.items():
            try:
                c.free_state(states[n])
            except Exception:  # the failure that led here, if any, is the one to report
                pass
        self._timers.state += _time.perf_counter() - t0
