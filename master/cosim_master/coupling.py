"""The co-simulation master: :class:`CoSimulation`, a façade over the topology, the coupling iteration and
the time control.

``CoSimulation(components, connections, options)`` validates the options, groups the connections into fields
(:mod:`cosim_master.topology`), makes the acceleration (:mod:`cosim_master.acceleration`), the coupling
iteration of one macro step (:mod:`cosim_master.iteration`: implicit and explicit Gauss–Seidel and Jacobi
after preCICE, with IQN-ILS after Degroote et al. 2009) and the time control (:mod:`cosim_master.time_control`:
fixed grid, step cut, adaptive), which share the master's memory and roll back with checkpoints
(:mod:`cosim_master.checkpoint`). The façade initializes the components (:meth:`CoSimulation.setup`) and runs
them (:meth:`CoSimulation.step`, :meth:`CoSimulation.adaptive_step`, :meth:`CoSimulation.run`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from .acceleration import Acceleration, make_acceleration
from .checkpoint import MasterMemory
from .component import Component
from .iteration import CouplingIteration
from .options import CouplingOptions
from .records import CouplingError, StepRecord, Timers
from .time_control import TimeControl
from .topology import Connection, Field, Topology

__all__ = ["CoSimulation", "Connection", "CouplingError", "CouplingOptions", "StepRecord", "Timers"]


class CoSimulation:
    """Couple components (by name) with the given connections and options.

    Attributes: ``options``, ``components``, ``order`` (the Gauss–Seidel order), ``fields`` (the connections
    grouped by source and destination), ``fixed_step_components`` (those that cannot change their step size),
    ``acceleration``, ``timers`` (wall time by kind), ``t`` (the simulated time, None before
    :meth:`initialize`) and ``step_index`` (macro steps completed); the parts: ``topology``, ``memory``,
    ``iteration``, ``time_control``.
    """

    def __init__(
        self,
        components: dict[str, Component],
        connections: Sequence[Connection],
        options: CouplingOptions | None = None,
    ) -> None:
        self.options = options or CouplingOptions()
        self.options.validate()
        self.components = dict(components)
        self.topology = Topology(self.components, connections, self.options.scheme, self.options.order)
        opts = self.options
        self.acceleration: Acceleration = make_acceleration(
            opts.acceleration,
            list(self.topology.slices.values()),
            opts.relaxation,
            reuse=opts.iqn_reuse,
            max_columns=opts.iqn_columns,
            filter_limit=opts.iqn_filter,
        )
        self.timers = Timers()
        self.memory = MasterMemory()
        self.iteration = CouplingIteration(
            self.components, self.topology, opts, self.acceleration, self.memory, self.timers
        )
        self.time_control = TimeControl(self.iteration)

    @property
    def order(self) -> tuple[str, ...]:
        """The Gauss–Seidel order of the components."""
        return self.topology.order

    @property
    def fields(self) -> list[Field]:
        """The exchanged fields (all connections from one component to another)."""
        return self.topology.fields

    @property
    def fixed_step_components(self) -> list[str]:
        """The components that declare canHandleVariableCommunicationStepSize = false."""
        return self.topology.fixed_step_components

    @property
    def t(self) -> float | None:
        """The simulated time (None before :meth:`initialize`)."""
        return self.memory.t

    @t.setter
    def t(self, value: float | None) -> None:
        self.memory.t = value

    @property
    def step_index(self) -> int:
        """The number of macro steps completed."""
        return self.memory.step_index

    @step_index.setter
    def step_index(self, value: int) -> None:
        self.memory.step_index = value

    def setup(self, t0: float, parameters: dict[str, dict[str, Any]]) -> None:
        """Initialize the components in coupling order: each one enters initialization mode, gets its
        parameters and the initial outputs of the components already initialized (the others' inputs
        keep their start values), and leaves initialization mode. Then :meth:`initialize`."""
        done: set[str] = set()
        for name in self.order:
            comp = self.components[name]
            comp.enter_initialization(t0, parameters.get(name, {}))
            for f in self.topology.into[name]:
                if f.src in done:
                    self.iteration.write[f.name](self.iteration.read[f.name]())
            comp.exit_initialization()
            done.add(name)
        self.initialize(t0)

    def initialize(self, t0: float) -> None:
        """Read the initial outputs (after the components' initialization) as the values at t0."""
        self.memory.t = float(t0)
        self.time_control.restart()
        for f in self.fields:
            self.memory.latest[f.name] = self.iteration.read[f.name]()

    def step(self, h: float, end: float | None = None) -> StepRecord:
        """Advance every component by one macro step h; returns the step record.

        The components get the difference of the grid points as the step size (``grid_step``, h to an ulp of t).
        The step ends at the next point of the
        uniform grid t_k = t0 + k h of the steps of this size taken since the last change of size
        (:class:`cosim_master.timegrid.TimeGrid`: correctly rounded, no accumulation), or at ``end`` when
        given (a last, shorter step to a stop time; the end of a full last step that is a stop time).

        With ``step_cut`` a failed step (no convergence, or a component rejecting it) is rolled back and
        the interval [t, t + h] is covered by sub-steps h/2, h/5, h/10, ... instead; the record then
        summarizes the sub-steps (``substeps``, ``attempts``)."""
        if self.memory.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called before step()")
        return self.time_control.step(h, end)

    def adaptive_step(self, h_try: float, h_limit: float) -> StepRecord:
        """One error-controlled macro step: tries ``min(h_try, h_limit)``, rolls back and retries smaller
        while the normalized error estimate exceeds 1 (or the step fails), and returns the record of the
        accepted step with the proposed next step in ``record.h_next``."""
        if self.memory.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called before adaptive_step()")
        return self.time_control.adaptive_step(h_try, h_limit)

    def run(
        self, t0: float, t_end: float, h: float, on_step: Callable[[float, StepRecord], None] | None = None
    ) -> list[StepRecord]:
        """Initialize and advance from t0 to t_end with macro steps h (the last one may be shorter); with
        ``adaptive`` h is the first step and the steps follow the error control. Returns the step records,
        or, with ``on_step``, hands each to ``on_step(t, record)`` and keeps none (long runs)."""
        self.initialize(t0)
        records: list[StepRecord] = []

        def deliver(rec: StepRecord) -> None:
            if on_step is None:
                records.append(rec)
            else:
                on_step(self.memory.now(), rec)

        self.time_control.run(t0, t_end, h, deliver)
        return records

    def reached(self, t_end: float) -> bool:
        """True when the simulated time is at ``t_end`` (to the rounding of summed steps)."""
        return self.time_control.reached(t_end)
