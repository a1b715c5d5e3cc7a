"""The coupling iteration of one macro step [t, t + h]: explicit and implicit passes, Gauss–Seidel and Jacobi.

Semantics follow preCICE's coupling schemes (``serial-implicit`` = Gauss–Seidel, ``parallel-implicit`` =
Jacobi; ``serial-explicit``/``parallel-explicit`` without iterations). An implicit step
(:meth:`CouplingIteration.implicit_step`):

1. saves the state of every component and of the master (:class:`~cosim_master.checkpoint.Checkpoint`);
2. pass k = 1, 2, ...: (k > 1: restores every component's state) each component gets its inputs from the
   latest values of the connected outputs and steps; in Gauss–Seidel order the components later in the
   order see the outputs of this pass, in Jacobi they see the previous pass. Pass 1 delivers the prediction
   (preCICE ``extrapolation-order``: 0 the values at t, 1 the linear extrapolation of the last two steps),
   later passes the input the acceleration chose (:mod:`cosim_master.acceleration`: none, constant,
   Aitken, IQN-ILS after Degroote, Bathe & Vierendeels 2009);
3. after pass k >= ``min_iterations`` the convergence measure is evaluated on every field whose values this
   pass took from a previous pass or from the prediction (:attr:`Topology.iterated
   <cosim_master.topology.Topology.iterated>`): with x_g^k the values delivered in pass k and
   x~_g^k = H(x^k) the values the pass produced for the same connections,

       ||x~_g^k - x_g^k||_2 <= atol   or   ||x~_g^k - x_g^k||_2 <= rtol ||x~_g^k||_2   for all g

   (preCICE's absolute-or-relative measure on the fixed-point residual of the pass just made). The fields
   passed forward within a Gauss–Seidel pass are consistent with their sources by construction and carry
   no residual. A well-predicted step therefore costs one pass; a component whose outputs do not depend
   on its inputs converges in the second pass with a residual of exactly zero;
4. non-convergence after ``max_iterations`` passes raises :class:`~cosim_master.records.CouplingError`
   (time, step, iterations, residual history), or with ``on_nonconvergence = "warn"`` accepts the step
   with a warning; under a step control that retries (step cut, adaptive) it always raises, after rolling
   the components back.

An explicit step (:meth:`CouplingIteration.explicit_step`) makes one pass without rollback: Gauss–Seidel
(sequential, later components see this step's outputs) or Jacobi (every component steps with the others'
outputs at t, which is what libcosim's fixed-step master does).

Neither advances the time: that, and the choice of h, is the step control's
(:mod:`cosim_master.time_control`).
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections.abc import Mapping

import numpy as np

from .acceleration import Acceleration
from .checkpoint import Checkpoint, MasterMemory
from .component import Component, reader, writer
from .options import CouplingOptions
from .records import CouplingError, StepRecord, Timers
from .topology import Field, FloatArray, Topology

_SUM = np.add.reduce


class CouplingIteration:
    """One macro step attempt at a time, from the state at t (components and master memory); the attempt
    updates the master's exchanged values (``memory.latest``) but neither t nor the step index."""

    def __init__(
        self,
        components: Mapping[str, Component],
        topology: Topology,
        options: CouplingOptions,
        acceleration: Acceleration,
        memory: MasterMemory,
        timers: Timers,
    ) -> None:
        self.components = components
        self.topology = topology
        self.options = options
        self.acceleration = acceleration
        self.memory = memory
        self.timers = timers
        # the values pass 1 of the last implicit attempt delivered to the iterated fields (the predictor)
        self.prediction: dict[str, FloatArray] = {}
        # every field's prepared get (at its source) and set (at its destination)
        self.read = {f.name: reader(components[f.src], f.src_refs) for f in topology.fields}
        self.write = {f.name: writer(components[f.dst], f.dst_refs) for f in topology.fields}

    def attempt(self, t: float, h: float) -> StepRecord:
        """One macro step attempt from t (state and master memory at t); does not advance the time."""
        if self.options.iterative:
            return self.implicit_step(t, h)
        return self.explicit_step(t, h)

    def _do_step(self, name: str, t: float, h: float) -> None:
        t0 = _time.perf_counter()
        self.components[name].do_step(t, h)
        dt = _time.perf_counter() - t0
        self.timers.do_step[name] = self.timers.do_step.get(name, 0.0) + dt

    def explicit_step(self, t: float, h: float) -> StepRecord:
        """One pass, no rollback: Gauss–Seidel with this pass's outputs, Jacobi with the outputs at t."""
        gs = self.options.scheme == "gauss-seidel"
        topo = self.topology
        latest = self.memory.latest  # updated in place
        old = dict(latest)
        t0 = _time.perf_counter()
        for name in topo.order:
            for f in topo.into[name]:
                self.write[f.name](latest[f.name] if gs else old[f.name])
            self._do_step(name, t, h)
            if gs:
                for f in topo.out_of[name]:
                    latest[f.name] = self._get_finite(f, t + h, 1)
        if not gs:
            for f in topo.fields:
                latest[f.name] = self._get_finite(f, t + h, 1)
        self.timers.passes += 1
        return StepRecord(self.memory.step_index, t + h, h, 1, True, pass_times_s=[_time.perf_counter() - t0])

    def implicit_step(self, t: float, h: float) -> StepRecord:
        """Passes until the fixed-point residual of every iterated field meets the convergence measure."""
        opts = self.options
        gs = opts.scheme == "gauss-seidel"
        timers = self.timers
        topo = self.topology
        memory = self.memory
        checkpoint = Checkpoint(self.components, memory, self.acceleration, timers)
        history: list[dict[str, float]] = []
        pass_times: list[float] = []
        acc = self.acceleration
        acc.start_step(h)
        converged = False
        accepted_before = memory.latest
        next_input: FloatArray | None = None
        k = 0
        try:
            for k in range(1, opts.max_iterations + 1):
                t_pass = _time.perf_counter()
                if k > 1:
                    checkpoint.restore(master=False)  # the passes of a step share the master's memory
                source = self.predict(h) if k == 1 else dict(memory.latest)
                if k == 1:
                    self.prediction = {f.name: source[f.name] for f in topo.iterated}
                elif next_input is not None:
                    for f in topo.iterated:
                        source[f.name] = next_input[topo.slices[f.name]]
                delivered: dict[str, FloatArray] = {}
                for name in topo.order:
                    t0 = _time.perf_counter()
                    for f in topo.into[name]:
                        x = source[f.name]
                        self.write[f.name](x)
                        delivered[f.name] = x
                    timers.exchange += _time.perf_counter() - t0
                    self._do_step(name, t, h)
                    if gs:
                        t0 = _time.perf_counter()
                        for f in topo.out_of[name]:
                            source[f.name] = self._get_finite(f, t + h, k)
                        timers.exchange += _time.perf_counter() - t0
                if not gs:
                    t0 = _time.perf_counter()
                    for f in topo.fields:
                        source[f.name] = self._get_finite(f, t + h, k)
                    timers.exchange += _time.perf_counter() - t0
                # fixed-point residual H(x) - x of this pass on every iterated field
                res: dict[str, float] = {}
                ok = True
                for f in topo.iterated:
                    new = source[f.name]
                    d = new - delivered[f.name]
                    diff = math.sqrt(float(d @ d))  # = np.linalg.norm for a 1-D array, bit for bit, without its wrapper
                    norm = math.sqrt(float(new @ new))
                    res[f.name] = diff / norm if norm > 0 else (0.0 if diff == 0 else math.inf)
                    if not (diff <= opts.atol or diff <= opts.rtol * norm):
                        ok = False
                history.append(res)
                memory.latest = source
                pass_times.append(_time.perf_counter() - t_pass)
                timers.passes += 1
                if ok and k >= opts.min_iterations:
                    converged = True
                    break
                if k < opts.max_iterations and topo.iterated:
                    t0 = _time.perf_counter()
                    x = np.concatenate([delivered[f.name] for f in topo.iterated])
                    xt = np.concatenate([source[f.name] for f in topo.iterated])
                    next_input = acc.next_input(k, x, xt)
                    timers.acceleration += _time.perf_counter() - t0
            if not converged:
                msg = (
                    f"coupling did not converge at t = {t + h:g} s (step {memory.step_index + 1}, "
                    f"h = {h:g} s) within {opts.max_iterations} iterations; residual history: "
                    + "; ".join(
                        f"pass {i}: " + ", ".join(f"{n} {v:.3e}" for n, v in r.items())
                        for i, r in list(enumerate(history, start=1))[-4:]
                    )
                    + f" (rtol {opts.rtol:g}, atol {opts.atol:g})"
                )
                if opts.on_nonconvergence == "error" or opts.step_cut or opts.adaptive:
                    raise CouplingError(msg, t + h, memory.step_index + 1, k, history, h=h)
                # stacklevel: the step control's call of attempt()
                warnings.warn(msg + "; accepted (on_nonconvergence='warn')", RuntimeWarning, stacklevel=3)
        except BaseException:
            acc.end_step(False)
            try:
                # the master's memory always; the components only for a step control that retries the step
                checkpoint.restore(components=opts.step_cut or opts.adaptive)
            except Exception:  # the caller reports the original failure
                pass
            checkpoint.free()
            raise
        checkpoint.free()
        acc.end_step(True)
        memory.previous = accepted_before
        memory.h_previous = h
        return StepRecord(memory.step_index, t + h, h, k, converged, history, pass_times_s=pass_times, qn=acc.stats)

    def _get_finite(self, f: Field, t: float, k: int) -> FloatArray:
        """The outputs of field f; non-finite values are an error naming the component and the variables."""
        values: FloatArray = self.read[f.name]()
        # the sum is finite iff every value is, unless it overflowed: one reduction, no temporary and no
        # Python-level wrapper (ndarray.all is one); the full test only when the sum is not finite
        if not math.isfinite(_SUM(values)) and not np.isfinite(values).all():
            bad = [f"{v} = {float(val)!r}" for v, val in zip(f.src_vars, values, strict=True) if not math.isfinite(val)]
            step = self.memory.step_index + 1
            raise CouplingError(
                f"component {f.src!r} produced non-finite outputs at t = {t:g} s (step {step}, "
                f"pass {k}): " + ", ".join(bad[:5]) + (f" (+{len(bad) - 5} more)" if len(bad) > 5 else ""),
                t,
                step,
                k,
                component=f.src,
                variable=bad[0].split(" = ")[0],
            )
        return values

    def predict(self, h: float) -> dict[str, FloatArray]:
        """First guess of the values delivered from a previous pass (preCICE ``extrapolation-order``):
        order 0 the values at t, order 1 linear extrapolation from the last two steps."""
        memory = self.memory
        guess = dict(memory.latest)
        if self.options.extrapolation == 1 and memory.previous:
            r = h / memory.h_previous
            for f in self.topology.iterated:
                if f.name in memory.previous:
                    guess[f.name] = memory.latest[f.name] + r * (memory.latest[f.name] - memory.previous[f.name])
        return guess
