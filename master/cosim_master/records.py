"""What the master reports: the record of a macro step, the timers of its work, and its error.

:class:`StepRecord` is one accepted macro step (the per-step and per-iteration logs are written from it),
:class:`Timers` the wall time the master spent, by kind, over a run, and :class:`CouplingError` a macro step
that could not be completed (no convergence, a component failure, no step down to ``min_step``), with the
time, the step, the passes made and the residual history.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .acceleration import AccelerationStats


@dataclass
class StepRecord:
    """What happened in one macro step (for the per-step and per-iteration logs).

    ``residuals`` has one dict per pass (field -> relative fixed-point residual), ``pass_times_s`` the wall
    time of each pass; ``attempts`` lists the rejected attempts (h, reason) before this step was accepted;
    ``error`` is the adaptive step's normalized error estimate (<= 1 accepted), ``qn`` the IQN-ILS columns
    used and deleted in the last pass; ``h_next`` the adaptive step's proposal for the next step;
    ``substeps`` and ``substep_sizes`` the steps that covered this one (step cut, step doubling).
    """

    step: int
    time: float
    h: float
    iterations: int
    converged: bool
    residuals: list[dict[str, float]] = field(default_factory=list)
    wall_time_s: float = 0.0
    pass_times_s: list[float] = field(default_factory=list)
    attempts: list[tuple[float, str]] = field(default_factory=list)
    error: float = math.nan
    qn: AccelerationStats = field(default_factory=AccelerationStats)
    h_next: float = math.nan
    substeps: int = 1
    substep_sizes: list[float] = field(default_factory=list)
    # (passes, converged) of each attempt or sub-step whose passes are in ``residuals``, in order; empty for
    # a plain step (one attempt with ``iterations`` passes)
    segments: list[tuple[int, bool]] = field(default_factory=list)


class CouplingError(RuntimeError):
    """The coupling iterations did not converge (or a component failed) in a macro step: ``time`` the end of the
    step tried [s], ``step`` its number (from 1), ``iterations`` the passes of the last attempt, ``residuals``
    the relative fixed-point residuals of the passes made (one dict per pass), ``component``/``variable`` the
    culprit where one is known."""

    def __init__(
        self,
        message: str,
        time: float,
        step: int,
        iterations: int,
        residuals: list[dict[str, float]] | None = None,
        component: str | None = None,
        variable: str | None = None,
        segments: list[tuple[int, bool]] | None = None,
        h: float | None = None,
        attempts: list[tuple[float, str]] | None = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.iterations = iterations
        self.residuals = residuals or []
        # (passes, converged) of each attempt whose passes are in ``residuals`` (a step cut's tries), as
        # StepRecord.segments; empty: one attempt
        self.segments = segments or []
        self.h = h  # the macro step tried [s] (None: not known)
        self.attempts = attempts or []  # a step control's failed tries (h, why), as StepRecord.attempts
        self.component = component  # the component (and variable) at fault, where one is known
        self.variable = variable


@dataclass
class Timers:
    """Accumulated wall time (s) of the master's work, by kind (for the run summary)."""

    do_step: dict[str, float] = field(default_factory=dict)  # by component
    exchange: float = 0.0  # get/set of the coupled variables
    state: float = 0.0  # get/set/free FMU state
    acceleration: float = 0.0
    total: float = 0.0
    passes: int = 0
