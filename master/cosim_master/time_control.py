"""Time control: which macro steps the coupling iteration is asked to make, and what happens when one fails.

Three modes, each rolling back with a :class:`~cosim_master.checkpoint.Checkpoint`:

* **fixed grid** (:meth:`TimeControl.step`): repeated steps of one size h are points t_k = t0 + k h of a
  uniform grid (:mod:`cosim_master.timegrid`), computed from the step count (correctly rounded, no
  ``t += h`` drift); every component gets the difference of consecutive grid points as its communication
  step size (``grid_step``: t_k + h_k == t_(k+1) in doubles). A stop time that is not a whole number of
  steps ends with one shorter step to the stop time.
* **step cut** (``step_cut``, MasterSim's approach): a step that fails (no convergence, or a component
  rejects it) is rolled back and the interval is covered by sub-steps h/2, h/5, h/10, ... (the 1-2-5
  sequence, :func:`cut_divisor`), each retried smaller when it fails, down to ``min_step``; then a
  :class:`~cosim_master.records.CouplingError` lists every attempt. The sub-steps end on the grid point.
* **adaptive** (``adaptive``, :meth:`TimeControl.adaptive_step`): the local error is estimated by the
  difference between the extrapolated prediction and the converged values of the exchanged fields
  (``error_estimate = "extrapolation"``, the predictor–corrector estimate, cheap) or by step doubling
  (``"doubling"``: one step h, rolled back, two steps h/2; the Richardson estimate
  |y_h - y_(h/2,h/2)| / (2^p - 1) of the components' time integration error, p = ``integrator_order``).
  With the error normalized by ``error_atol sqrt(n) + error_rtol |x|`` per field (accepted at <= 1),
  rejected steps are rolled back and retried, and the next step is
  ``h * clip(safety * err^(-1/q), shrink, growth)`` with q = p + 1 (doubling) or the extrapolation order
  + 1, bounded by ``min_step`` and ``max_step`` (the standard controller, Hairer, Nørsett & Wanner,
  Solving ODEs I, II.4). Adaptive runs end exactly at the stop time.

Variable steps are refused unless every component declares ``canHandleVariableCommunicationStepSize``.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable

import numpy as np

from .checkpoint import Checkpoint
from .component import StepRejected
from .iteration import CouplingIteration
from .records import CouplingError, StepRecord
from .timegrid import TimeGrid, grid_step
from .topology import FloatArray


def cut_divisor(n: int) -> int:
    """The n-th step-cut divisor 2, 5, 10, 20, 50, 100, ... (the 1-2-5 sequence): the n-th cut tries h / divisor,
    the correctly rounded fraction of the macro step (h * 0.2 would give 0.020000000000000004 for h = 0.1)."""
    decade, pos = divmod(n, 3)
    power: int = 10**decade  # decade >= 0: an int (the type of int ** int does not say so)
    return (2, 5, 10)[pos] * power


def _attempt_list(attempts: list[tuple[float, str]], width: int = 160) -> str:
    """'h = ... s: reason' for every failed attempt; all but the last reason shortened to about ``width``
    characters by cutting out their middle (the start says what failed, the end its last residual)."""
    parts = []
    for i, (h, why) in enumerate(attempts):
        if i < len(attempts) - 1 and len(why) > width:
            why = why[: width // 2 - 3] + " ... " + why[-(width // 2 - 2) :]
        parts.append(f"h = {h:g} s: {why}")
    return "; ".join(parts)


class TimeControl:
    """The macro steps of a run: fixed grid, step cut or adaptive, over one :class:`CouplingIteration`."""

    def __init__(self, iteration: CouplingIteration) -> None:
        """Over the iteration's components, topology, options, acceleration, memory and timers (the same
        objects: the two work on one state)."""
        self.iteration = iteration
        self.components = iteration.components
        self.topology = iteration.topology
        self.options = iteration.options
        self.acceleration = iteration.acceleration
        self.memory = iteration.memory
        self.timers = iteration.timers
        if (self.options.adaptive or self.options.step_cut) and self.topology.fixed_step_components:
            raise ValueError(
                f"component {self.topology.fixed_step_components[0]!r} declares "
                "canHandleVariableCommunicationStepSize = false: adaptive steps and step cuts need "
                "variable communication steps"
            )
        # the uniform grid of the current run of equal steps and the index of t on it
        self._grid: TimeGrid | None = None
        self._grid_k = 0
        self._h_first: float | None = None  # the first step of the run (fixed-step components, adaptive floor)

    def checkpoint(self, states: bool = True) -> Checkpoint:
        """A checkpoint of the co-simulation now (with the components' states unless ``states`` is False)."""
        return Checkpoint(self.components, self.memory, self.acceleration, self.timers, states=states)

    def restart(self) -> None:
        """A new run starts (after initialization): the next step starts a new grid."""
        self._grid = None

    def reached(self, t_end: float) -> bool:
        """True when the simulated time is at ``t_end`` (to the rounding of summed steps)."""
        return self.memory.now() >= t_end - 1e-12 * max(1.0, abs(t_end))

    def _accept(self, h: float) -> None:
        self.memory.t = self.memory.now() + h
        self.memory.step_index += 1

    # ----------------------------------------------------------------------------- fixed grid, step cut
    def step(self, h: float, end: float | None = None) -> StepRecord:
        """One macro step h on the grid of the steps of this size, or to ``end`` (see CoSimulation.step)."""
        memory = self.memory
        t = memory.now()
        if self._grid is None or self._grid.h != h or self._grid(self._grid_k) != t:
            self._grid, self._grid_k = TimeGrid(t, h), 0  # a new run of equal steps starts here
        t_next = self._grid(self._grid_k + 1) if end is None else float(end)
        fixed = self.topology.fixed_step_components
        if fixed:
            if self._h_first is None:
                self._h_first = h
            elif abs(h - self._h_first) > 1e-12 * self._h_first:
                raise ValueError(
                    f"macro step {h!r} s differs from the first one ({self._h_first!r} s), but component "
                    f"{fixed[0]!r} declares canHandleVariableCommunicationStepSize = "
                    "false (choose a stop time that is a whole number of steps)"
                )
        start = _time.perf_counter()
        if not self.options.step_cut:
            record = self.iteration.attempt(t, grid_step(t, t_next))
            memory.t = t_next
            memory.step_index += 1
        else:
            record = self._step_with_cuts(h, t_next)
        record.time = memory.now()
        if end is None:
            self._grid_k += 1
        else:
            self._grid = None  # off the grid: the next step starts a new one
        record.wall_time_s = _time.perf_counter() - start
        self.timers.total += record.wall_time_s
        return record

    def _step_with_cuts(self, h: float, t_end: float) -> StepRecord:
        """Cover [t, t_end] (t_end the grid point t + h): one step h, or after a failure sub-steps h f_n
        (f = 1/2, 1/5, 1/10, ...), each retried with the next smaller factor when it fails, down to
        ``min_step``. The sub-steps of one size are points of their own uniform grid, each doStep spanning its
        grid interval (``grid_step``), but for the last one, which is trimmed to end at t_end when the sizes do
        not add up."""
        opts = self.options
        memory = self.memory
        h_min = opts.min_step if opts.min_step is not None else h / 1000.0
        attempts: list[tuple[float, str]] = []
        records: list[StepRecord] = []
        segments: list[tuple[int, bool]] = []
        residuals: list[dict[str, float]] = []
        times: list[float] = []
        n_cut = -1  # -1: the full step
        sub: TimeGrid | None = None  # the grid of the sub-steps of the current size, and t's index on it
        j = 0
        while not self.reached(t_end):
            t = memory.now()
            hk = h if n_cut < 0 else h / cut_divisor(n_cut)
            if sub is None or sub.h != hk or sub(j) != t:
                sub, j = TimeGrid(t, hk), 0
            t_sub = sub(j + 1)
            if t_sub >= t_end - 1e-9 * hk:  # the last sub-step: nominal if it fits to rounding, else trimmed
                if abs(t_sub - t_end) > 1e-9 * hk:
                    hk = t_end - t
                t_sub = t_end
            # an implicit attempt rolls its components back itself: the checkpoint holds the master's part only
            checkpoint = self.checkpoint(states=not opts.iterative)
            try:
                rec = self.iteration.attempt(t, grid_step(t, t_sub))
            except (CouplingError, StepRejected) as exc:
                checkpoint.restore()
                checkpoint.free()
                attempts.append((hk, str(exc)))
                failed = list(getattr(exc, "residuals", []) or [])
                segments.append((len(failed), False))
                residuals.extend(failed)
                times.extend([math.nan] * len(failed))
                n_cut += 1
                if h / cut_divisor(n_cut) < h_min * (1 - 1e-12):
                    raise CouplingError(
                        f"step cut failed at t = {t:g} s (step {memory.step_index + 1}): no step down to "
                        f"min_step = {h_min:g} s succeeded; attempts: " + _attempt_list(attempts),
                        t + h,
                        memory.step_index + 1,
                        segments[-1][0],
                        residuals,
                        getattr(exc, "component", None),
                        getattr(exc, "variable", None),
                        segments,
                        h,
                        list(attempts),
                    ) from exc
                continue
            checkpoint.free()
            memory.t = t_sub
            j += 1
            records.append(rec)
            segments.append((rec.iterations, rec.converged))
            residuals.extend(rec.residuals)
            times.extend(rec.pass_times_s or [math.nan] * rec.iterations)
        memory.t = t_end  # the sub-steps' rounding must not shift the output grid
        memory.step_index += 1
        last = records[-1]
        last.substep_sizes = [r.h for r in records]
        last.h = h
        last.step = memory.step_index - 1
        last.attempts = attempts
        last.substeps = len(records)
        last.iterations = sum(n for n, _ in segments)  # every pass made, the failed attempts' included
        last.converged = all(r.converged for r in records)
        if len(segments) > 1:
            last.residuals, last.pass_times_s, last.segments = residuals, times, segments
        return last

    # ----------------------------------------------------------------------------- adaptive
    def adaptive_step(self, h_try: float, h_limit: float) -> StepRecord:
        """One error-controlled macro step (see CoSimulation.adaptive_step)."""
        opts = self.options
        memory = self.memory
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
            checkpoint = self.checkpoint()
            culprit: tuple[str | None, str | None] = (None, None)
            try:
                if opts.error_estimate == "doubling":
                    record, err = self._doubling(h, checkpoint)
                else:
                    had_history = bool(memory.previous) and opts.extrapolation == 1
                    record = self.iteration.attempt(memory.now(), h)
                    # the first step has no extrapolated prediction to compare with: it is taken as given
                    err = self._extrapolation_error() if had_history else math.nan
                failure = ""
            except (CouplingError, StepRejected) as exc:
                failure = str(exc)
                culprit = (getattr(exc, "component", None), getattr(exc, "variable", None))
                err = math.inf
            if failure or err > 1.0:
                checkpoint.restore()
                checkpoint.free()
                reason = failure or f"error estimate {err:.3g} > 1"
                attempts.append((h, reason))
                h_new = h * min(opts.shrink if failure else self._step_ratio(err, q), 0.9)
                if h_new < h_min * (1 - 1e-12):
                    t = memory.now()
                    raise CouplingError(
                        f"adaptive step failed at t = {t:g} s (step {memory.step_index + 1}): the step would "
                        f"go below min_step = {h_min:g} s; attempts: " + _attempt_list(attempts),
                        t + h,
                        memory.step_index + 1,
                        0,
                        [],
                        *culprit,
                    )
                h = h_new
                continue
            checkpoint.free()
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

    def _extrapolation_error(self) -> float:
        """Normalized local error (the predictor–corrector difference)
        ``max_g |x_g - x_g^pred| / (error_atol sqrt(n_g) + error_rtol |x_g|)`` of the
        predicted fields: the difference of the extrapolated prediction and the converged values."""
        latest, prediction = self.memory.latest, self.iteration.prediction
        return max(
            (
                self._normalized_error(latest[f.name] - prediction[f.name], latest[f.name])
                for f in self.topology.iterated
            ),
            default=0.0,
        )

    def _doubling(self, h: float, checkpoint: Checkpoint) -> tuple[StepRecord, float]:
        """Step doubling: one step h, then (rolled back to ``checkpoint``) two steps h/2; the normalized
        Richardson estimate ``|y_h - y_(h/2,h/2)| / (2^p - 1)`` of the exchanged fields. The two half steps
        are kept."""
        opts = self.options
        memory = self.memory
        step = memory.step_index
        full = self.iteration.attempt(memory.now(), h)
        y_full = {f.name: memory.latest[f.name] for f in self.topology.fields}
        checkpoint.restore()
        first = self.iteration.attempt(memory.now(), h / 2)
        self._accept(h / 2)
        second = self.iteration.attempt(memory.now(), h / 2)
        self._accept(h / 2)
        memory.step_index -= 1  # the pair counts as one macro step
        latest = memory.latest
        err = max(
            (
                self._normalized_error(
                    (y_full[f.name] - latest[f.name]) / (2**opts.integrator_order - 1), latest[f.name]
                )
                for f in self.topology.fields
            ),
            default=0.0,
        )
        second.h = h
        second.step = step
        second.iterations = full.iterations + first.iterations + second.iterations
        second.residuals = full.residuals + first.residuals + second.residuals
        second.pass_times_s = full.pass_times_s + first.pass_times_s + second.pass_times_s
        second.segments = [
            (full.iterations, full.converged),
            (first.iterations, first.converged),
            (second.iterations - full.iterations - first.iterations, second.converged),
        ]
        second.substeps = 2
        second.substep_sizes = [h / 2, h / 2]
        return second, err

    def _step_ratio(self, err: float, q: float) -> float:
        """Next step over this one for the normalized error ``err`` of a method whose local error goes as
        h^q: ``clip(safety err^(-1/q), shrink, growth)`` (growth for err = 0)."""
        opts = self.options
        if err == 0.0:
            return opts.growth
        scale: float = err ** (-1.0 / q)  # err > 0: a float (the type of float ** float does not say so)
        return min(opts.growth, max(opts.shrink, opts.safety * scale))

    def _normalized_error(self, difference: FloatArray, values: FloatArray) -> float:
        """``|difference| / (error_atol sqrt(n) + error_rtol |values|)`` (the adaptive step's error norm)."""
        d = float(np.linalg.norm(difference))
        scale = self.options.error_atol * math.sqrt(values.size) + self.options.error_rtol * float(
            np.linalg.norm(values)
        )
        return d / scale if scale > 0 else (0.0 if d == 0 else math.inf)

    # ----------------------------------------------------------------------------- a run
    def run(self, t0: float, t_end: float, h: float, deliver: Callable[[StepRecord], None]) -> None:
        """Advance from t0 (the current time, initialized) to t_end, handing every step record to ``deliver``:
        fixed steps h (the last one may be shorter), or with ``adaptive`` error-controlled steps from h."""
        if self.options.adaptive:
            h_try = h
            while not self.reached(t_end):
                rec = self.adaptive_step(h_try, t_end - self.memory.now())
                if self.reached(t_end):
                    self.memory.t = rec.time = float(t_end)  # the sum of the steps' rounding must not miss the end
                h_try = rec.h_next
                deliver(rec)
            return
        grid = TimeGrid(t0, h)
        n, whole = grid.steps(t_end)
        for _ in range(n - 1):
            deliver(self.step(h))  # ends at t0 + (k + 1) h, from the step count (step's grid from t0)
        # the last step: h when the span is a whole number of steps, else the shorter remainder; it ends at
        # t_end exactly (a fixed-step component refuses the shorter one, see step())
        deliver(self.step(h if whole else t_end - grid(n - 1), end=t_end))
