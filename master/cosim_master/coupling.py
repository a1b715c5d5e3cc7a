"""Coupling algorithms: iterative (implicit) and explicit Gauss–Seidel and Jacobi, with rollback.

Semantics follow preCICE's implicit coupling (``serial-implicit`` = Gauss–Seidel, ``parallel-implicit``
= Jacobi). Per macro step [t, t + h]:

1. save the state of every component;
2. pass k = 1, 2, ...: (k > 1: restore every state) each component gets its inputs from the latest
   values of the connected outputs and steps — in Gauss–Seidel order the components later in the order
   see the outputs of this pass, in Jacobi they see the previous pass (pass 1: the values at t);
3. after pass k >= ``min_iterations`` the convergence measure is evaluated on every field whose values
   this pass took from a previous pass or from the prediction (Gauss–Seidel: the fields fed back to an
   earlier component; Jacobi: every field): with x_g^k the values delivered in pass k and x~_g^k = H(x^k)
   the values the pass produced for the same connections,

       ||x~_g^k - x_g^k||_2 <= atol   or   ||x~_g^k - x_g^k||_2 <= rtol ||x~_g^k||_2   for all g

   (preCICE's absolute-or-relative measure on the fixed-point residual of the pass just made). The fields
   passed forward within a Gauss–Seidel pass are consistent with their sources by construction and carry
   no residual. A well-predicted step therefore costs one pass; a component whose outputs do not depend
   on its inputs (the uncoupled thermal FMU) converges in the second pass with a residual of exactly zero.
4. non-convergence after ``max_iterations`` passes raises :class:`CouplingError` (time, step,
   iterations, residual history) unless ``on_nonconvergence="warn"``, which accepts with a warning, or
   ``step_cut``, which rolls the step back and retries it with h/2, h/5, h/10, ... (the same when a
   component rejects the step) down to ``min_step``, then raises with every attempt listed.

The input of pass k + 1 is chosen by the acceleration scheme (:mod:`cosim_master.acceleration`: none,
constant, Aitken, IQN-ILS). With ``adaptive`` the macro step is error-controlled
(:meth:`CoSimulation.adaptive_step`): the local error is estimated by the difference between the
extrapolated prediction and the converged values of the exchanged fields (``error_estimate =
"extrapolation"``, cheap) or by step doubling (``"doubling"``, the Richardson estimate of the FMUs' time
integration error); steps whose error exceeds the tolerance are rolled back and retried, and the next
step is ``h * clip(safety * err^(-1/q), shrink, growth)``, bounded by ``min_step`` and ``max_step``.
Variable steps are refused unless every component declares ``canHandleVariableCommunicationStepSize``.

Explicit coupling (``iterative=False``) makes one pass per step without rollback: Gauss–Seidel
(sequential, later components see this step's outputs) or Jacobi (every component steps with the others'
outputs at t, which is what libcosim's fixed-step master does).

Time grid (:mod:`cosim_master.timegrid`): repeated steps of one size h are points t_k = t0 + k h of a
uniform grid, computed from the step count (correctly rounded, no ``t += h`` drift), and every component gets
the difference of consecutive grid points as its communication step size (``grid_step``: t_k + h_k ==
t_(k+1) in doubles). A stop time that is not a whole number of steps ends with one
shorter step to the stop time; step cuts end on the grid point; adaptive runs end exactly at the stop time.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .acceleration import ACCELERATIONS, AccelerationStats, make_acceleration
from .component import Component, StepRejected
from .timegrid import TimeGrid, grid_step

SCHEMES = ("gauss-seidel", "jacobi")
NONCONVERGENCE = ("error", "warn")
ERROR_ESTIMATES = ("extrapolation", "doubling")


def cut_divisor(n: int) -> int:
    """The n-th step-cut divisor 2, 5, 10, 20, 50, 100, ... (the 1-2-5 sequence): the n-th cut tries h / divisor,
    the correctly rounded fraction of the macro step (h * 0.2 would give 0.020000000000000004 for h = 0.1)."""
    decade, pos = divmod(n, 3)
    return (2, 5, 10)[pos] * 10**decade


def _attempt_list(attempts: list[tuple[float, str]], width: int = 160) -> str:
    """'h = ... s: reason' for every failed attempt; all but the last reason shortened to ``width`` characters."""
    parts = []
    for i, (h, why) in enumerate(attempts):
        if i < len(attempts) - 1 and len(why) > width:
            why = why[: width - 3] + "..."
        parts.append(f"h = {h:g} s: {why}")
    return "; ".join(parts)


@dataclass(frozen=True)
class Connection:
    """One scalar connection ``src.src_var -> dst.dst_var`` (SSP ``ssd:Connection``)."""

    src: str
    src_var: str
    dst: str
    dst_var: str


def _finite_positive(name: str, v: object, allow_none: bool = False, allow_zero: bool = False) -> None:
    if v is None and allow_none:
        return
    ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ValueError(f"{name} = {v!r} is out of range: must be a finite number {'>=' if allow_zero else '>'} 0")


@dataclass
class CouplingOptions:
    """Coupling configuration (preCICE-style convergence measures, acceleration and MasterSim-style step control).

    Convergence: ``rtol``/``atol`` on the fixed-point residual of every fed-back field, ``min_iterations`` ..
    ``max_iterations`` passes per step, ``on_nonconvergence`` "error" or "warn". Acceleration: ``acceleration``
    (none | constant | aitken | iqn-ils; default iqn-ils), ``relaxation`` (constant w, Aitken's and IQN-ILS's
    initial w; default ``cosim_master.acceleration.DEFAULT_RELAXATION`` of the scheme),
    ``iqn_reuse`` (past steps whose columns IQN-ILS reuses), ``iqn_columns`` (maximum columns), ``iqn_filter``
    (QR2 filter limit). Predictor: ``extrapolation`` 0 or 1. Step cut: ``step_cut`` retries a failed step with
    h/2, h/5, h/10, ... down to ``min_step`` (default: the nominal step / 1000). Adaptive step (``adaptive``):
    ``error_estimate``, ``error_rtol``/``error_atol`` (local error tolerance on the exchanged fields),
    ``max_step``, ``growth``/``shrink`` (limits of the step ratio), ``safety``, ``integrator_order`` (of the
    components' time integrators, for step doubling). ``order``: the order in which Gauss–Seidel passes step
    the components (default: as given).
    """

    scheme: str = "gauss-seidel"
    iterative: bool = True
    order: tuple[str, ...] | None = None
    rtol: float = 1e-8
    atol: float = 1e-14
    max_iterations: int = 50
    min_iterations: int = 1
    on_nonconvergence: str = "error"
    extrapolation: int = 1
    acceleration: str = "iqn-ils"
    relaxation: float | None = None
    iqn_reuse: int = 8
    iqn_columns: int = 50
    iqn_filter: float = 1e-2
    step_cut: bool = False
    min_step: float | None = None
    adaptive: bool = False
    error_estimate: str = "doubling"
    error_rtol: float = 1e-3
    error_atol: float = 1e-6
    max_step: float | None = None
    growth: float = 2.0
    shrink: float = 0.2
    safety: float = 0.9
    integrator_order: int = 2

    def validate(self) -> None:
        if self.scheme not in SCHEMES:
            raise ValueError(f"coupling scheme {self.scheme!r} is not one of {', '.join(SCHEMES)}")
        for name in ("rtol", "atol", "error_atol"):
            _finite_positive(name, getattr(self, name), allow_zero=True)
        if self.rtol == 0 and self.atol == 0:
            raise ValueError("rtol = 0 and atol = 0: at least one convergence tolerance must be > 0")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ValueError(f"max_iterations = {self.max_iterations!r} is out of range: must be an integer >= 1")
        if not (isinstance(self.min_iterations, int) and 1 <= self.min_iterations <= self.max_iterations):
            raise ValueError(f"min_iterations = {self.min_iterations!r} is out of range: "
                             f"must be an integer in [1, max_iterations = {self.max_iterations}]")
        if self.extrapolation not in (0, 1):
            raise ValueError(f"extrapolation = {self.extrapolation!r} is out of range: must be 0 (previous value) "
                             "or 1 (linear extrapolation of the last two steps)")
        if self.acceleration not in ACCELERATIONS:
            raise ValueError(f"acceleration = {self.acceleration!r} is not one of {', '.join(ACCELERATIONS)}")
        if self.relaxation is not None and not (isinstance(self.relaxation, (int, float))
                                                and 0.0 < self.relaxation <= 1.0):
            raise ValueError(f"relaxation = {self.relaxation!r} is out of range: must be in (0, 1]")
        if not (isinstance(self.iqn_reuse, int) and self.iqn_reuse >= 0):
            raise ValueError(f"iqn_reuse = {self.iqn_reuse!r} is out of range: must be an integer >= 0 (steps)")
        if not (isinstance(self.iqn_columns, int) and self.iqn_columns >= 1):
            raise ValueError(f"iqn_columns = {self.iqn_columns!r} is out of range: must be an integer >= 1")
        if not (isinstance(self.iqn_filter, (int, float)) and 0.0 <= self.iqn_filter < 1.0):
            raise ValueError(f"iqn_filter = {self.iqn_filter!r} is out of range: must be in [0, 1)")
        if self.on_nonconvergence not in NONCONVERGENCE:
            raise ValueError(f"on_nonconvergence = {self.on_nonconvergence!r} is not one of "
                             f"{', '.join(NONCONVERGENCE)}")
        _finite_positive("min_step", self.min_step, allow_none=True)
        _finite_positive("max_step", self.max_step, allow_none=True)
        _finite_positive("error_rtol", self.error_rtol)
        if self.error_estimate not in ERROR_ESTIMATES:
            raise ValueError(f"error_estimate = {self.error_estimate!r} is not one of {', '.join(ERROR_ESTIMATES)}")
        if not (isinstance(self.growth, (int, float)) and 1.0 <= self.growth <= 10.0):
            raise ValueError(f"growth = {self.growth!r} is out of range: must be in [1, 10]")
        if not (isinstance(self.shrink, (int, float)) and 0.01 <= self.shrink < 1.0):
            raise ValueError(f"shrink = {self.shrink!r} is out of range: must be in [0.01, 1)")
        if not (isinstance(self.safety, (int, float)) and 0.1 <= self.safety <= 1.0):
            raise ValueError(f"safety = {self.safety!r} is out of range: must be in [0.1, 1]")
        if not (isinstance(self.integrator_order, int) and self.integrator_order >= 1):
            raise ValueError(f"integrator_order = {self.integrator_order!r} is out of range: must be an integer >= 1")
        if self.adaptive and not self.iterative and self.error_estimate == "extrapolation":
            raise ValueError("adaptive steps with error_estimate = 'extrapolation' need iterative coupling "
                             "(the prediction is compared with the converged values); use 'doubling'")


@dataclass
class StepRecord:
    """What happened in one macro step (for the per-step and per-iteration logs).

    ``residuals`` has one dict per pass (field -> relative fixed-point residual), ``pass_times_s`` the wall
    time of each pass; ``attempts`` lists the rejected attempts (h, reason) before this step was accepted;
    ``error`` is the adaptive step's normalized error estimate (<= 1 accepted), ``qn`` the IQN-ILS columns
    used and deleted in the last pass.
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
    """The coupling iterations did not converge (or a component failed) in a macro step."""

    def __init__(self, message: str, time: float, step: int, iterations: int,
                 residuals: list[dict[str, float]] | None = None, component: str | None = None,
                 variable: str | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.iterations = iterations
        self.residuals = residuals or []
        self.component = component  # the component (and variable) at fault, where one is known
        self.variable = variable


@dataclass
class _Field:
    """All connections from one component to another, exchanged as one vector."""

    name: str
    src: str
    dst: str
    src_refs: np.ndarray
    dst_refs: np.ndarray
    src_vars: list[str]
    dst_vars: list[str]


@dataclass
class Timers:
    """Accumulated wall time (s) of the master's work, by kind (for the run summary)."""

    do_step: dict[str, float] = field(default_factory=dict)
    exchange: float = 0.0  # get/set of the coupled variables
    state: float = 0.0  # get/set/free FMU state
    acceleration: float = 0.0
    total: float = 0.0
    passes: int = 0


class CoSimulation:
    """Couple components (by name) with the given connections and options."""

    def __init__(self, components: dict[str, Component], connections: Sequence[Connection],
                 options: CouplingOptions | None = None) -> None:
        self.options = options or CouplingOptions()
        self.options.validate()
        self.components = dict(components)
        order = self.options.order or tuple(self.components)
        missing = [n for n in order if n not in self.components]
        if missing or len(set(order)) != len(self.components):
            raise ValueError(f"coupling order {order!r} must name every component exactly once "
                             f"(components: {', '.join(self.components)})")
        self.order = tuple(order)
        self.fields = self._group(connections)
        # components that declare canHandleVariableCommunicationStepSize = false
        self.fixed_step_components = [name for name, comp in self.components.items()
                                 if getattr(comp, "capabilities", {})
                                 and not comp.capabilities.get("canHandleVariableCommunicationStepSize", False)]
        if (self.options.adaptive or self.options.step_cut) and self.fixed_step_components:
            raise ValueError(f"component {self.fixed_step_components[0]!r} declares "
                             "canHandleVariableCommunicationStepSize = false: adaptive steps and step cuts need "
                             "variable communication steps")
        self._into = {n: [f for f in self.fields if f.dst == n] for n in self.order}
        self._out_of = {n: [f for f in self.fields if f.src == n] for n in self.order}
        gs = self.options.scheme == "gauss-seidel"
        self._iterated = [f for f in self.fields if not gs or self._feeds_back(f)]  # fields with a residual
        self._slices: dict[str, slice] = {}
        start = 0
        for f in self._iterated:
            self._slices[f.name] = slice(start, start + len(f.src_refs))
            start += len(f.src_refs)
        self.acceleration = make_acceleration(self.options.acceleration, list(self._slices.values()),
                                              self.options.relaxation, reuse=self.options.iqn_reuse,
                                              max_columns=self.options.iqn_columns,
                                              filter_limit=self.options.iqn_filter)
        self._latest: dict[str, np.ndarray] = {}
        self._previous: dict[str, np.ndarray] = {}  # accepted values one step before _latest
        self._prediction: dict[str, np.ndarray] = {}
        self.step_index = 0
        self.t: float | None = None
        # the uniform grid of the current run of equal steps and the index of self.t on it
        self._grid: TimeGrid | None = None
        self._grid_k = 0
        self._h_previous = 1.0
        self._h_first: float | None = None
        self.timers = Timers()

    def _group(self, connections: Sequence[Connection]) -> list[_Field]:
        groups: dict[tuple[str, str], list[Connection]] = {}
        seen_inputs: set[tuple[str, str]] = set()
        for c in connections:
            for comp, var, role in ((c.src, c.src_var, "start"), (c.dst, c.dst_var, "end")):
                if comp not in self.components:
                    raise ValueError(f"connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var}: "
                                     f"no component named {comp!r} ({role} element)")
                try:
                    self.components[comp].reference(var)
                except KeyError:
                    raise ValueError(f"connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var}: component "
                                     f"{comp!r} has no variable {var!r}") from None
            if (c.dst, c.dst_var) in seen_inputs:
                raise ValueError(f"input {c.dst}.{c.dst_var} has more than one inbound connection")
            seen_inputs.add((c.dst, c.dst_var))
            groups.setdefault((c.src, c.dst), []).append(c)
        fields = []
        for (src, dst), conns in groups.items():
            fields.append(_Field(
                name=f"{src}->{dst}", src=src, dst=dst,
                src_refs=np.array([self.components[src].reference(c.src_var) for c in conns], dtype=np.int64),
                dst_refs=np.array([self.components[dst].reference(c.dst_var) for c in conns], dtype=np.int64),
                src_vars=[c.src_var for c in conns], dst_vars=[c.dst_var for c in conns],
            ))
        return fields

    # ----------------------------------------------------------------------------- public API
    def setup(self, t0: float, parameters: dict[str, dict]) -> None:
        """Initialize the components in coupling order: each one enters initialization mode, gets its
        parameters and the initial outputs of the components already initialized (the others' inputs
        keep their start values), and leaves initialization mode. Then :meth:`initialize`."""
        done: set[str] = set()
        for name in self.order:
            comp = self.components[name]
            comp.enter_initialization(t0, parameters.get(name, {}))
            for f in self._into[name]:
                if f.src in done:
                    comp.set(f.dst_refs, self.components[f.src].get(f.src_refs))
            comp.exit_initialization()
            done.add(name)
        self.initialize(t0)

    def initialize(self, t0: float) -> None:
        """Read the initial outputs (after the components' initialization) as the values at t0."""
        self.t = float(t0)
        self._grid = None
        for f in self.fields:
            self._latest[f.name] = self.components[f.src].get(f.src_refs)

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
        if self.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called before step()")
        if self._grid is None or self._grid.h != h or self._grid(self._grid_k) != self.t:
            self._grid, self._grid_k = TimeGrid(self.t, h), 0  # a new run of equal steps starts here
        t_next = self._grid(self._grid_k + 1) if end is None else float(end)
        if self.fixed_step_components:
            if self._h_first is None:
                self._h_first = h
            elif abs(h - self._h_first) > 1e-12 * self._h_first:
                raise ValueError(f"macro step {h!r} s differs from the first one ({self._h_first!r} s), but component "
                                 f"{self.fixed_step_components[0]!r} declares canHandleVariableCommunicationStepSize = "
                                 "false (choose a stop time that is a whole number of steps)")
        start = _time.perf_counter()
        if not self.options.step_cut:
            record = self._attempt(self.t, grid_step(self.t, t_next))
            self.t = t_next
            self.step_index += 1
        else:
            record = self._step_with_cuts(h, t_next)
        record.time = self.t
        if end is None:
            self._grid_k += 1
        else:
            self._grid = None  # off the grid: the next step starts a new one
        record.wall_time_s = _time.perf_counter() - start
        self.timers.total += record.wall_time_s
        return record

    def adaptive_step(self, h_try: float, h_limit: float) -> StepRecord:
        """One error-controlled macro step: tries ``min(h_try, h_limit)``, rolls back and retries smaller
        while the normalized error estimate exceeds 1 (or the step fails), and returns the record of the
        accepted step with the proposed next step in ``record.h_next``."""
        if self.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called before adaptive_step()")
        opts = self.options
        start = _time.perf_counter()
        if self._h_first is None:
            self._h_first = h_try
        # default floor: 1e-6 of the first step of the run (not of the current trial, which would let the
        # floor sink with every rejection)
        h_min = opts.min_step if opts.min_step is not None else 1e-6 * self._h_first
        h = min(h_try, h_limit)
        if opts.max_step is not None:
            h = min(h, opts.max_step)
        attempts: list[tuple[float, str]] = []
        q = 1.0 + (opts.integrator_order if opts.error_estimate == "doubling" else opts.extrapolation)
        while True:
            snap = self._snapshot()
            states = self._save_states()
            try:
                if opts.error_estimate == "doubling":
                    record, err = self._doubling(h, states, snap)
                else:
                    had_history = bool(self._previous) and opts.extrapolation == 1
                    record = self._attempt(self.t, h)
                    # the first step has no extrapolated prediction to compare with: it is taken as given
                    err = self._extrapolation_error() if had_history else math.nan
                failure = ""
            except (CouplingError, StepRejected) as exc:
                failure = str(exc)
                culprit = (getattr(exc, "component", None), getattr(exc, "variable", None))
                err = math.inf
            if failure or err > 1.0:
                self._restore_states(states)
                self._free_states(states)
                self._restore_snapshot(snap)
                reason = failure or f"error estimate {err:.3g} > 1"
                attempts.append((h, reason))
                h_new = h * min(opts.shrink if failure else self._step_ratio(err, q), 0.9)
                if h_new < h_min * (1 - 1e-12):
                    raise CouplingError(
                        f"adaptive step failed at t = {self.t:g} s (step {self.step_index + 1}): the step would "
                        f"go below min_step = {h_min:g} s; attempts: "
                        + _attempt_list(attempts), self.t + h, self.step_index + 1, 0, [],
                        *(culprit if failure else (None, None)))
                h = h_new
                continue
            self._free_states(states)
            if opts.error_estimate != "doubling":
                self._accept(h)
            break
        h_next = h * (1.0 if math.isnan(err) else self._step_ratio(err, q))
        if attempts:
            h_next = min(h_next, h)  # no growth right after a rejection
        if opts.max_step is not None:
            h_next = min(h_next, opts.max_step)
        record.error = err
        record.attempts = attempts
        record.h_next = max(h_next, h_min)
        record.wall_time_s = _time.perf_counter() - start
        self.timers.total += record.wall_time_s
        return record

    def run(self, t0: float, t_end: float, h: float,
            on_step: Callable[[float, StepRecord], None] | None = None) -> list[StepRecord]:
        """Initialize and advance from t0 to t_end with macro steps h (the last one may be shorter); with
        ``adaptive`` h is the first step and the steps follow the error control. Returns the step records,
        or, with ``on_step``, hands each to ``on_step(t, record)`` and keeps none (long runs)."""
        self.initialize(t0)
        records: list[StepRecord] = []

        def deliver(rec: StepRecord) -> None:
            if on_step is None:
                records.append(rec)
            else:
                on_step(self.t, rec)

        if self.options.adaptive:
            h_try = h
            while not self.reached(t_end):
                rec = self.adaptive_step(h_try, t_end - self.t)
                if self.reached(t_end):
                    self.t = rec.time = float(t_end)  # the sum of the steps' rounding must not miss the end
                h_try = rec.h_next
                deliver(rec)
            return records
        grid = TimeGrid(t0, h)
        n, whole = grid.steps(t_end)
        for _ in range(n - 1):
            deliver(self.step(h))  # ends at t0 + (k + 1) h, from the step count (step's grid from t0)
        # the last step: h when the span is a whole number of steps, else the shorter remainder; it ends at
        # t_end exactly (a fixed-step component refuses the shorter one, see step())
        deliver(self.step(h if whole else t_end - grid(n - 1), end=t_end))
        return records

    # ----------------------------------------------------------------------------- step control
    def _step_ratio(self, err: float, q: float) -> float:
        """Next step over this one for the normalized error ``err`` of a method whose local error goes as
        h^q: ``clip(safety err^(-1/q), shrink, growth)`` (growth for err = 0)."""
        opts = self.options
        if err == 0.0:
            return opts.growth
        return min(opts.growth, max(opts.shrink, opts.safety * err ** (-1.0 / q)))

    def _normalized_error(self, difference: np.ndarray, values: np.ndarray) -> float:
        """``|difference| / (error_atol sqrt(n) + error_rtol |values|)`` (the adaptive step's error norm)."""
        d = float(np.linalg.norm(difference))
        scale = self.options.error_atol * math.sqrt(values.size) + self.options.error_rtol * float(
            np.linalg.norm(values))
        return d / scale if scale > 0 else (0.0 if d == 0 else math.inf)

    def reached(self, t_end: float) -> bool:
        """True when the simulated time is at ``t_end`` (to the rounding of summed steps)."""
        return self.t >= t_end - 1e-12 * max(1.0, abs(t_end))

    def _accept(self, h: float) -> None:
        self.t = self.t + h
        self.step_index += 1

    def _snapshot(self) -> tuple:
        return (dict(self._latest), dict(self._previous), self._h_previous, self.t, self.step_index,
                self.acceleration.snapshot())

    def _restore_snapshot(self, snap: tuple) -> None:
        latest, previous, h_prev, t, step, acc = snap
        # copies: explicit steps update the values in place, and a snapshot may be restored twice (step doubling)
        self._latest, self._previous = dict(latest), dict(previous)
        self._h_previous, self.t, self.step_index = h_prev, t, step
        self.acceleration.restore(acc)

    def _save_states(self) -> dict:
        t0 = _time.perf_counter()
        states = {n: c.save_state() for n, c in self.components.items()}
        self.timers.state += _time.perf_counter() - t0
        return states

    def _restore_states(self, states: dict) -> None:
        t0 = _time.perf_counter()
        for n, c in self.components.items():
            c.restore_state(states[n])
        self.timers.state += _time.perf_counter() - t0

    def _free_states(self, states: dict) -> None:
        t0 = _time.perf_counter()
        for n, c in self.components.items():
            try:
                c.free_state(states[n])
            except Exception:  # noqa: BLE001 - freeing after a failed component must not hide the failure
                pass
        self.timers.state += _time.perf_counter() - t0

    def _step_with_cuts(self, h: float, t_end: float) -> StepRecord:
        """Cover [t, t_end] (t_end the grid point t + h): one step h, or after a failure sub-steps h f_n
        (f = 1/2, 1/5, 1/10, ...), each retried with the next smaller factor when it fails, down to
        ``min_step``. The sub-steps of one size are points of their own uniform grid, each doStep spanning its
        grid interval (``grid_step``), but for the last one, which is trimmed to end at t_end when the sizes do
        not add up."""
        opts = self.options
        h_min = opts.min_step if opts.min_step is not None else h / 1000.0
        attempts: list[tuple[float, str]] = []
        records: list[StepRecord] = []
        segments: list[tuple[int, bool]] = []
        residuals: list[dict[str, float]] = []
        times: list[float] = []
        n_cut = -1  # -1: the full step
        sub: TimeGrid | None = None  # the grid of the sub-steps of the current size, and self.t's index on it
        j = 0
        while not self.reached(t_end):
            hk = h if n_cut < 0 else h / cut_divisor(n_cut)
            if sub is None or sub.h != hk or sub(j) != self.t:
                sub, j = TimeGrid(self.t, hk), 0
            t_sub = sub(j + 1)
            if t_sub >= t_end - 1e-9 * hk:  # the last sub-step: nominal if it fits to rounding, else trimmed
                if abs(t_sub - t_end) > 1e-9 * hk:
                    hk = t_end - self.t
                t_sub = t_end
            snap = self._snapshot()
            states = None if opts.iterative else self._save_states()  # the implicit step rolls back itself
            try:
                rec = self._attempt(self.t, grid_step(self.t, t_sub))
            except (CouplingError, StepRejected) as exc:
                if states is not None:
                    self._restore_states(states)
                    self._free_states(states)
                self._restore_snapshot(snap)
                attempts.append((hk, str(exc)))
                failed = list(getattr(exc, "residuals", []) or [])
                segments.append((len(failed), False))
                residuals.extend(failed)
                times.extend([math.nan] * len(failed))
                n_cut += 1
                if h / cut_divisor(n_cut) < h_min * (1 - 1e-12):
                    raise CouplingError(
                        f"step cut failed at t = {self.t:g} s (step {self.step_index + 1}): no step down to "
                        f"min_step = {h_min:g} s succeeded; attempts: "
                                + _attempt_list(attempts), self.t + hk, self.step_index + 1, 0, [],
                        getattr(exc, "component", None), getattr(exc, "variable", None)) from exc
                continue
            if states is not None:
                self._free_states(states)
            self.t = t_sub
            j += 1
            records.append(rec)
            segments.append((rec.iterations, rec.converged))
            residuals.extend(rec.residuals)
            times.extend(rec.pass_times_s or [math.nan] * rec.iterations)
        self.t = t_end  # the sub-steps' rounding must not shift the output grid
        self.step_index += 1
        last = records[-1]
        last.substep_sizes = [r.h for r in records]
        last.h = h
        last.step = self.step_index - 1
        last.attempts = attempts
        last.substeps = len(records)
        last.iterations = sum(n for n, _ in segments)  # every pass made, the failed attempts' included
        last.converged = all(r.converged for r in records)
        if len(segments) > 1:
            last.residuals, last.pass_times_s, last.segments = residuals, times, segments
        return last

    def _extrapolation_error(self) -> float:
        """Normalized local error (the predictor–corrector difference)
        ``max_g |x_g - x_g^pred| / (error_atol sqrt(n_g) + error_rtol |x_g|)`` of the
        predicted fields: the difference of the extrapolated prediction and the converged values."""
        return max((self._normalized_error(self._latest[f.name] - self._prediction[f.name], self._latest[f.name])
                    for f in self._iterated), default=0.0)

    def _doubling(self, h: float, states: dict, snap: tuple) -> tuple[StepRecord, float]:
        """Step doubling: one step h, then (rolled back) two steps h/2; the normalized Richardson estimate
        ``|y_h - y_(h/2,h/2)| / (2^p - 1)`` of the exchanged fields. The two half steps are kept."""
        opts = self.options
        step = self.step_index
        full = self._attempt(self.t, h)
        y_full = {f.name: self._latest[f.name] for f in self.fields}
        self._restore_states(states)
        self._restore_snapshot(snap)
        first = self._attempt(self.t, h / 2)
        self._accept(h / 2)
        second = self._attempt(self.t, h / 2)
        self._accept(h / 2)
        self.step_index -= 1  # the pair counts as one macro step
        err = max((self._normalized_error((y_full[f.name] - self._latest[f.name]) / (2 ** opts.integrator_order - 1),
                                          self._latest[f.name]) for f in self.fields), default=0.0)
        second.h = h
        second.step = step
        second.iterations = full.iterations + first.iterations + second.iterations
        second.residuals = full.residuals + first.residuals + second.residuals
        second.pass_times_s = full.pass_times_s + first.pass_times_s + second.pass_times_s
        second.segments = [(full.iterations, full.converged), (first.iterations, first.converged),
                           (second.iterations - full.iterations - first.iterations, second.converged)]
        second.substeps = 2
        second.substep_sizes = [h / 2, h / 2]
        return second, err

    # ----------------------------------------------------------------------------- algorithms
    def _attempt(self, t: float, h: float) -> StepRecord:
        """One macro step attempt from t (state and master memory at t); does not advance ``self.t``."""
        if self.options.iterative:
            return self._implicit_step(t, h)
        return self._explicit_step(t, h)

    def _do_step(self, name: str, t: float, h: float) -> None:
        t0 = _time.perf_counter()
        self.components[name].do_step(t, h)
        dt = _time.perf_counter() - t0
        self.timers.do_step[name] = self.timers.do_step.get(name, 0.0) + dt

    def _explicit_step(self, t: float, h: float) -> StepRecord:
        gs = self.options.scheme == "gauss-seidel"
        old = dict(self._latest)
        t0 = _time.perf_counter()
        for name in self.order:
            comp = self.components[name]
            for f in self._into[name]:
                comp.set(f.dst_refs, self._latest[f.name] if gs else old[f.name])
            self._do_step(name, t, h)
            if gs:
                for f in self._out_of[name]:
                    self._latest[f.name] = self._get_finite(f, t + h, 1)
        if not gs:
            for f in self.fields:
                self._latest[f.name] = self._get_finite(f, t + h, 1)
        self.timers.passes += 1
        return StepRecord(self.step_index, t + h, h, 1, True, pass_times_s=[_time.perf_counter() - t0])

    def _implicit_step(self, t: float, h: float) -> StepRecord:
        opts = self.options
        gs = opts.scheme == "gauss-seidel"
        timers = self.timers
        states = self._save_states()
        history: list[dict[str, float]] = []
        pass_times: list[float] = []
        acc = self.acceleration
        acc.start_step(h)
        converged = False
        accepted_before = self._latest
        next_input: np.ndarray | None = None
        k = 0
        try:
            for k in range(1, opts.max_iterations + 1):
                t_pass = _time.perf_counter()
                if k > 1:
                    self._restore_states(states)
                source = self._predict(h) if k == 1 else dict(self._latest)
                if k == 1:
                    self._prediction = {f.name: source[f.name] for f in self._iterated}
                elif next_input is not None:
                    for f in self._iterated:
                        source[f.name] = next_input[self._slices[f.name]]
                delivered: dict[str, np.ndarray] = {}
                for name in self.order:
                    comp = self.components[name]
                    t0 = _time.perf_counter()
                    for f in self._into[name]:
                        x = source[f.name]
                        comp.set(f.dst_refs, x)
                        delivered[f.name] = x
                    timers.exchange += _time.perf_counter() - t0
                    self._do_step(name, t, h)
                    if gs:
                        t0 = _time.perf_counter()
                        for f in self._out_of[name]:
                            source[f.name] = self._get_finite(f, t + h, k)
                        timers.exchange += _time.perf_counter() - t0
                if not gs:
                    t0 = _time.perf_counter()
                    for f in self.fields:
                        source[f.name] = self._get_finite(f, t + h, k)
                    timers.exchange += _time.perf_counter() - t0
                # fixed-point residual H(x) - x of this pass on every iterated field
                res: dict[str, float] = {}
                ok = True
                for f in self._iterated:
                    new = source[f.name]
                    diff = float(np.linalg.norm(new - delivered[f.name]))
                    norm = float(np.linalg.norm(new))
                    res[f.name] = diff / norm if norm > 0 else (0.0 if diff == 0 else math.inf)
                    if not (diff <= opts.atol or diff <= opts.rtol * norm):
                        ok = False
                history.append(res)
                self._latest = source
                pass_times.append(_time.perf_counter() - t_pass)
                timers.passes += 1
                if ok and k >= opts.min_iterations:
                    converged = True
                    break
                if k < opts.max_iterations and self._iterated:
                    t0 = _time.perf_counter()
                    x = np.concatenate([delivered[f.name] for f in self._iterated])
                    xt = np.concatenate([source[f.name] for f in self._iterated])
                    next_input = acc.next_input(k, x, xt)
                    timers.acceleration += _time.perf_counter() - t0
            if not converged:
                msg = (f"coupling did not converge at t = {t + h:g} s (step {self.step_index + 1}, "
                       f"h = {h:g} s) within {opts.max_iterations} iterations; residual history: "
                       + "; ".join(f"pass {i}: " + ", ".join(f"{n} {v:.3e}" for n, v in r.items())
                                   for i, r in list(enumerate(history, start=1))[-4:])
                       + f" (rtol {opts.rtol:g}, atol {opts.atol:g})")
                if opts.on_nonconvergence == "error" or opts.step_cut or opts.adaptive:
                    raise CouplingError(msg, t + h, self.step_index + 1, k, history)
                warnings.warn(msg + "; accepted (on_nonconvergence='warn')", RuntimeWarning, stacklevel=3)
        except BaseException:
            self._latest = accepted_before
            acc.end_step(False)
            if opts.step_cut or opts.adaptive:
                try:
                    self._restore_states(states)
                except Exception:  # noqa: BLE001 - the caller reports the original failure
                    pass
            self._free_states(states)
            raise
        self._free_states(states)
        acc.end_step(True)
        self._previous = accepted_before
        self._h_previous = h
        return StepRecord(self.step_index, t + h, h, k, converged, history, pass_times_s=pass_times,
                          qn=acc.stats)

    def _get_finite(self, f: _Field, t: float, k: int) -> np.ndarray:
        """The outputs of field f; non-finite values are an error naming the component and the variables."""
        values = self.components[f.src].get(f.src_refs)
        if not np.isfinite(values).all():
            bad = [f"{v} = {float(val)!r}" for v, val in zip(f.src_vars, values, strict=True) if not math.isfinite(val)]
            raise CouplingError(
                f"component {f.src!r} produced non-finite outputs at t = {t:g} s (step {self.step_index + 1}, "
                f"pass {k}): " + ", ".join(bad[:5]) + (f" (+{len(bad) - 5} more)" if len(bad) > 5 else ""),
                t, self.step_index + 1, k, component=f.src, variable=bad[0].split(" = ")[0])
        return values

    def _predict(self, h: float) -> dict[str, np.ndarray]:
        """First guess of the values delivered from a previous pass (preCICE ``extrapolation-order``):
        order 0 the values at t, order 1 linear extrapolation from the last two steps."""
        guess = dict(self._latest)
        if self.options.extrapolation == 1 and self._previous:
            r = h / self._h_previous
            for f in self._iterated:
                if f.name in self._previous:
                    guess[f.name] = self._latest[f.name] + r * (self._latest[f.name] - self._previous[f.name])
        return guess

    def _feeds_back(self, f: _Field) -> bool:
        """True for a field into a component that comes earlier in the Gauss–Seidel order than its
        source: it was delivered from the previous pass, so its residual is H(x) - x of this pass."""
        return self.order.index(f.dst) < self.order.index(f.src)
