"""Coupling algorithms: iterative (implicit) and explicit Gauss–Seidel and Jacobi, with rollback.

Semantics follow preCICE's implicit coupling (``serial-implicit`` = Gauss–Seidel, ``parallel-implicit``
= Jacobi). Per macro step [t, t + h]:

1. save the state of every component;
2. pass k = 1, 2, ...: (k > 1: restore every state) each component gets its inputs from the latest
   values of the connected outputs and steps — in Gauss–Seidel order the components later in the order
   see the outputs of this pass, in Jacobi they see the previous pass (pass 1: the values at t);
3. after pass k >= ``min_iterations`` the convergence measure is evaluated on every exchanged field
   g (one field per pair of connected components): with x_g^k the values delivered in pass k,

       ||x_g^k - x_g^(k-1)||_2 <= atol   or   ||x_g^k - x_g^(k-1)||_2 <= rtol ||x_g^k||_2   for all g

   (preCICE's absolute-or-relative measure; for the field fed back to the first component this is the
   fixed-point residual H(x) - x). Pass 1 is fed from the previous step's values, so by default the
   first check comes after pass 2: a component whose outputs do not depend on its inputs (the
   uncoupled thermal FMU) makes the first check succeed with a residual of exactly zero.
4. non-convergence after ``max_iterations`` passes raises :class:`CouplingError` (time, step,
   iterations, residual history) unless ``on_nonconvergence="warn"``, which accepts with a warning.

Explicit coupling (``iterative=False``) makes one pass per step without rollback: Gauss–Seidel
(sequential, later components see this step's outputs) or Jacobi (every component steps with the others'
outputs at t, which is what libcosim's fixed-step master does).
"""

from __future__ import annotations

import math
import time as _time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .component import Component

SCHEMES = ("gauss-seidel", "jacobi")
NONCONVERGENCE = ("error", "warn")
ACCELERATIONS = ("none", "constant", "aitken")


@dataclass(frozen=True)
class Connection:
    """One scalar connection ``src.src_var -> dst.dst_var`` (SSP ``ssd:Connection``)."""

    src: str
    src_var: str
    dst: str
    dst_var: str


@dataclass
class CouplingOptions:
    """Coupling configuration (preCICE-style convergence measures)."""

    scheme: str = "gauss-seidel"
    iterative: bool = True
    order: tuple[str, ...] | None = None
    rtol: float = 1e-8
    atol: float = 1e-14
    max_iterations: int = 50
    min_iterations: int = 2
    on_nonconvergence: str = "error"
    extrapolation: int = 1
    acceleration: str = "none"
    relaxation: float = 0.5

    def validate(self) -> None:
        if self.scheme not in SCHEMES:
            raise ValueError(f"coupling scheme {self.scheme!r} is not one of {', '.join(SCHEMES)}")
        for name in ("rtol", "atol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} = {v!r} is out of range: must be a finite number >= 0")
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
        if not (isinstance(self.relaxation, (int, float)) and 0.0 < self.relaxation <= 1.0):
            raise ValueError(f"relaxation = {self.relaxation!r} is out of range: must be in (0, 1]")
        if self.on_nonconvergence not in NONCONVERGENCE:
            raise ValueError(f"on_nonconvergence = {self.on_nonconvergence!r} is not one of "
                             f"{', '.join(NONCONVERGENCE)}")


@dataclass
class StepRecord:
    """What happened in one macro step (for the per-step iteration log)."""

    step: int
    time: float
    h: float
    iterations: int
    converged: bool
    residuals: list[dict[str, float]] = field(default_factory=list)  # per pass: field -> relative residual
    wall_time_s: float = 0.0


class CouplingError(RuntimeError):
    """The coupling iterations did not converge (or a component failed) in a macro step."""

    def __init__(self, message: str, time: float, step: int, iterations: int,
                 residuals: list[dict[str, float]] | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.iterations = iterations
        self.residuals = residuals or []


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
        self._latest: dict[str, np.ndarray] = {}
        self._previous: dict[str, np.ndarray] = {}  # accepted values one step before _latest
        self.step_index = 0
        self.t: float | None = None
        self._h_previous = 1.0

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
            for f in self._fields_into(name):
                if f.src in done:
                    comp.set(f.dst_refs, self.components[f.src].get(f.src_refs))
            comp.exit_initialization()
            done.add(name)
        self.initialize(t0)

    def initialize(self, t0: float) -> None:
        """Read the initial outputs (after the components' initialization) as the values at t0."""
        self.t = float(t0)
        for f in self.fields:
            self._latest[f.name] = self.components[f.src].get(f.src_refs)

    def step(self, h: float) -> StepRecord:
        """Advance every component by one macro step h; returns the step record."""
        if self.t is None:
            raise RuntimeError("CoSimulation.initialize(t0) must be called before step()")
        t = self.t
        start = _time.perf_counter()
        if self.options.iterative:
            record = self._implicit_step(t, h)
        else:
            record = self._explicit_step(t, h)
        record.wall_time_s = _time.perf_counter() - start
        self.t = t + h
        self.step_index += 1
        return record

    def run(self, t0: float, t_end: float, h: float,
            on_step: Callable[[float, StepRecord], None] | None = None) -> list[StepRecord]:
        """Initialize and advance from t0 to t_end with macro steps h (the last one may be shorter)."""
        self.initialize(t0)
        records = []
        n = max(1, int(math.ceil((t_end - t0) / h - 1e-9)))
        for k in range(n):
            hk = min(h, t_end - (t0 + k * h))
            rec = self.step(hk)
            records.append(rec)
            if on_step is not None:
                on_step(self.t, rec)
        return records

    # ----------------------------------------------------------------------------- algorithms
    def _fields_into(self, name: str) -> list[_Field]:
        return [f for f in self.fields if f.dst == name]

    def _explicit_step(self, t: float, h: float) -> StepRecord:
        gs = self.options.scheme == "gauss-seidel"
        old = dict(self._latest)
        for name in self.order:
            comp = self.components[name]
            for f in self._fields_into(name):
                comp.set(f.dst_refs, self._latest[f.name] if gs else old[f.name])
            comp.do_step(t, h)
            if gs:
                for f in self.fields:
                    if f.src == name:
                        self._latest[f.name] = comp.get(f.src_refs)
        if not gs:
            for f in self.fields:
                self._latest[f.name] = self.components[f.src].get(f.src_refs)
        return StepRecord(self.step_index, t + h, h, 1, True)

    def _implicit_step(self, t: float, h: float) -> StepRecord:
        opts = self.options
        gs = opts.scheme == "gauss-seidel"
        states = {n: c.save_state() for n, c in self.components.items()}
        history: list[dict[str, float]] = []
        delivered_prev: dict[str, np.ndarray] = {}
        relaxed: dict[str, np.ndarray] = {}  # accelerated inputs of the next pass (fed-back fields)
        r_prev: dict[str, np.ndarray] = {}
        omega: dict[str, float] = {}
        converged = False
        k = 0
        try:
            for k in range(1, opts.max_iterations + 1):
                if k > 1:
                    for n, c in self.components.items():
                        c.restore_state(states[n])
                source = dict(self._latest)  # values the pass starts from
                if k == 1:
                    source = self._predict(h)
                else:
                    source.update(relaxed)
                delivered: dict[str, np.ndarray] = {}
                for name in self.order:
                    comp = self.components[name]
                    for f in self._fields_into(name):
                        x = source[f.name]
                        comp.set(f.dst_refs, x)
                        delivered[f.name] = x
                    comp.do_step(t, h)
                    if gs:
                        for f in self.fields:
                            if f.src == name:
                                source[f.name] = comp.get(f.src_refs)
                if not gs:
                    for f in self.fields:
                        source[f.name] = self.components[f.src].get(f.src_refs)
                # residual of this pass: change of the delivered values against the previous pass
                # (for k = 1: against the values at t); the next pass would deliver `source`
                res: dict[str, float] = {}
                ok = True
                for f in self.fields:
                    new = source[f.name]
                    if (gs and self._feeds_back(f)) or not gs:
                        ref = delivered[f.name]  # fixed-point residual H(x) - x of this pass
                    else:
                        ref = delivered_prev.get(f.name, self._latest[f.name])
                    diff = float(np.linalg.norm(new - ref))
                    norm = float(np.linalg.norm(new))
                    res[f.name] = diff / norm if norm > 0 else (0.0 if diff == 0 else math.inf)
                    if not (diff <= opts.atol or diff <= opts.rtol * norm):
                        ok = False
                history.append(res)
                if opts.acceleration != "none":
                    self._accelerate(source, delivered, relaxed, r_prev, omega)
                delivered_prev = {f.name: source[f.name] for f in self.fields}
                if k == 1:
                    accepted_before = self._latest
                self._latest = source
                if ok and k >= opts.min_iterations:
                    converged = True
                    break
            if not converged:
                msg = (f"coupling did not converge at t = {t + h:g} s (step {self.step_index + 1}, "
                       f"h = {h:g} s) within {opts.max_iterations} iterations; last residuals: "
                       + ", ".join(f"{n} {v:.3e}" for n, v in history[-1].items())
                       + f" (rtol {opts.rtol:g}, atol {opts.atol:g})")
                if opts.on_nonconvergence == "error":
                    raise CouplingError(msg, t + h, self.step_index + 1, k, history)
                warnings.warn(msg + "; accepted (on_nonconvergence='warn')", RuntimeWarning, stacklevel=2)
        finally:
            for n, c in self.components.items():
                c.free_state(states[n])
        self._previous = accepted_before
        self._h_previous = h
        return StepRecord(self.step_index, t + h, h, k, converged, history)

    def _accelerate(self, source: dict, delivered: dict, relaxed: dict, r_prev: dict, omega: dict) -> None:
        """Under-relaxation of the fed-back fields (preCICE ``constant`` and ``aitken``): the next pass gets
        x + w (H(x) - x) instead of H(x); Aitken's dynamic w_k = -w_(k-1) r_(k-1).(r_k - r_(k-1)) /
        |r_k - r_(k-1)|^2 (Irons & Tuck), starting from ``relaxation``."""
        opts = self.options
        for f in self.fields:
            if not (opts.scheme == "jacobi" or self._feeds_back(f)):
                continue
            x = delivered[f.name]
            r = source[f.name] - x
            w = opts.relaxation
            if opts.acceleration == "aitken" and f.name in r_prev:
                dr = r - r_prev[f.name]
                denom = float(dr @ dr)
                if denom > 0:
                    w = -omega[f.name] * float(r_prev[f.name] @ dr) / denom
            omega[f.name] = w
            r_prev[f.name] = r
            relaxed[f.name] = x + w * r

    def _predict(self, h: float) -> dict[str, np.ndarray]:
        """First guess of the values delivered from a previous pass (preCICE ``extrapolation-order``):
        order 0 the values at t, order 1 linear extrapolation from the last two steps."""
        guess = dict(self._latest)
        if self.options.extrapolation == 1 and self._previous:
            r = h / self._h_previous
            for f in self.fields:
                if f.name in self._previous and (self.options.scheme == "jacobi" or self._feeds_back(f)):
                    guess[f.name] = self._latest[f.name] + r * (self._latest[f.name] - self._previous[f.name])
        return guess

    def _feeds_back(self, f: _Field) -> bool:
        """True for a field into a component that comes earlier in the Gauss–Seidel order than its
        source: it was delivered from the previous pass, so its residual is H(x) - x of this pass."""
        return self.order.index(f.dst) < self.order.index(f.src)
