"""One coupled run of an SSP system, through the FMUs (co-simulation master) or in-process (monolithic
Newton–Newmark reference): its options, the checks before it starts, the loops, and its summary. What it
produces goes to observers (:mod:`thermoflutter.app.observers`: CSV, logs, arrays). A run that fails keeps
everything computed so far and says where it stopped."""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from cosim_master import CoSimulation, CouplingError, CouplingOptions, StepRecord, StepRejected, TimeGrid
from cosim_master.component import reader
from cosim_master.fmpy_component import SETUP_PARTS, FmpyComponent, FmuError
from cosim_master.timegrid import grid_step
from thermoflutter.app.extras import progress_bar
from thermoflutter.app.observers import CsvWriter, RunObserver, RunStart
from thermoflutter.io.system import STRUCTURE_MODELS, InputError, PreparedSystem

COUPLINGS = ("gauss-seidel", "jacobi", "monolithic")
#: what a run records: the default outputs, or every output of every component
RECORDS = ("default", "all")
#: the timing table's row of the setup (loading, instantiating and initializing the FMUs), its parts as "setup: ..."
SETUP_ROW = "setup (load, instantiate, initialize)"
# the CouplingOptions fields that RunOptions sets from its own fields (coupling_options): a caller gives them there
#: the Gauss–Seidel order when a run names none: the thermal FMU first (of the components a system has)
DEFAULT_ORDER = ("thermal", "structure")
SET_BY_RUN = ("scheme", "iterative", "order", "integrator_order")


def seconds(name: str, value: Any) -> float:
    """``value`` as a time in seconds: any real number (Python's, numpy's; not bool). A numpy scalar narrower
    than a double is read as the decimal it prints as (``np.float32(0.3)`` is 0.3 s, not 0.30000001192092896
    s: the value the user meant, as the time grid reads every time, :mod:`cosim_master.timegrid`). Anything
    else is an :class:`InputError` naming the option and the type."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} = {value!r} must be a number of seconds, not {type(value).__name__}")
    if isinstance(value, np.floating) and value.dtype.itemsize < 8:
        return float(str(value))
    return float(value)


@dataclass
class RunOptions:
    """One run: the time span, the coupling (``coupling`` gauss-seidel | jacobi | monolithic, ``explicit``
    one pass per step, ``order`` of the Gauss–Seidel passes), the master's settings (``settings``, a
    :class:`cosim_master.CouplingOptions`, which declares them and their defaults once; its scheme,
    iteration and order are set from the fields here), what is recorded (``record``, every
    ``output_interval``-th step) and the progress bar. ``integrator_order`` (step doubling): None takes it
    from the FMUs (2 for Crank–Nicolson + Newmark, 1 otherwise)."""

    stop: float
    step: float
    start: float = 0.0
    coupling: str = "gauss-seidel"
    explicit: bool = False
    order: tuple[str, ...] | None = None  # None: DEFAULT_ORDER, the components it does not name after it
    record: str = "default"
    output_interval: int = 1
    progress: bool | None = None
    integrator_order: int | None = None
    settings: CouplingOptions = field(default_factory=CouplingOptions)

    def validate(self) -> None:
        """Refuse options that cannot make a run, naming the option, its value and the valid range; the times
        are read as numbers of seconds first (:func:`seconds`)."""
        self.start, self.stop, self.step = (seconds(n, getattr(self, n)) for n in ("start", "stop", "step"))
        if not (math.isfinite(self.step) and self.step > 0):
            raise InputError(f"step = {self.step!r} s is out of range: the macro step must be > 0")
        if not math.isfinite(self.start):
            raise InputError(f"start = {self.start!r} s must be finite")
        if not math.isfinite(self.stop):
            raise InputError(f"stop = {self.stop!r} s is out of range: the stop time must be finite")
        if not (self.stop > self.start):
            raise InputError(
                f"stop = {self.stop!r} s is out of range: the stop time must be greater than the "
                f"start time {self.start!r} s"
            )
        if self.coupling not in COUPLINGS:
            raise InputError(f"coupling = {self.coupling!r} is not one of {', '.join(COUPLINGS)}")
        if self.coupling == "monolithic" and self.explicit:
            raise InputError(
                "explicit (one pass per step) is an option of the co-simulation; the monolithic reference has no "
                "coupling passes (drop --explicit or use --coupling gauss-seidel or jacobi)"
            )
        if self.coupling == "monolithic" and (self.settings.adaptive or self.settings.step_cut):
            raise InputError(
                "adaptive steps and step cuts are options of the co-simulation master; the monolithic "
                "reference runs fixed steps (drop --adaptive/--step-cut or use --coupling gauss-seidel)"
            )
        if self.record not in RECORDS:
            raise InputError(f"record = {self.record!r} is not one of {', '.join(RECORDS)}")
        whole = isinstance(self.output_interval, (int, np.integer)) or (
            isinstance(self.output_interval, (float, np.floating)) and float(self.output_interval).is_integer()
        )
        if isinstance(self.output_interval, bool) or not whole:
            raise InputError(
                f"output interval = {self.output_interval!r} must be a whole number of steps (>= 1), "
                f"not {type(self.output_interval).__name__}"
            )
        self.output_interval = int(self.output_interval)
        if self.output_interval < 1:
            raise InputError(f"output interval = {self.output_interval} is out of range: must be >= 1 step")
        try:
            self.coupling_options().validate()
        except ValueError as exc:
            raise InputError(str(exc)) from None
        min_step = self.settings.min_step
        if self.settings.step_cut and not self.settings.adaptive and min_step is not None and min_step > self.step:
            raise InputError(
                f"min_step = {min_step!r} s is out of range: step cuts go down from the macro step {self.step!r} s, "
                "so the smallest step must not exceed it"
            )

    @property
    def named_order(self) -> tuple[str, ...]:
        """The Gauss–Seidel order the run names, or :data:`DEFAULT_ORDER` (a system's components it leaves out
        step after them)."""
        return self.order if self.order is not None else DEFAULT_ORDER

    def coupling_options(self) -> CouplingOptions:
        """The master's options of this run: ``settings`` with the scheme, iteration, order and integrator
        order of the run."""
        scheme = self.coupling if self.coupling != "monolithic" else "gauss-seidel"
        return replace(
            self.settings,
            scheme=scheme,
            iterative=not self.explicit,
            order=self.named_order,
            integrator_order=self.integrator_order or self.settings.integrator_order,
        )


@dataclass
class RunResult:
    """What a run returns: its summary (the dict ``run --json`` prints), whether it completed, the error
    otherwise, and the CSV columns."""

    summary: dict[str, Any]
    ok: bool
    error: str = ""
    columns: list[str] = field(default_factory=list)
    cause: BaseException | None = None  # the exception that ended a failed run (a CouplingError: where, how)


#: the tip deflection, as a fraction of the boom's length, beyond which the linear (small-deflection) beam
#: model of the structural FMU is no longer a description of the boom: at V = 0.1 L a cantilever's tip slope is
#: about 0.15 rad, where the neglected rotation terms reach a per cent
SMALL_DEFLECTION_LIMIT = 0.1


def model_validity_warnings(
    prepared: PreparedSystem, peak_V: float, peak_W: float, explicit: bool, nonconverged: int, first_t: float | None
) -> list[str]:
    """What the run's results say about their own validity, once for the run: steps accepted without coupling
    convergence (``nonconverged``, the first ending at ``first_t``), and a peak tip deflection of the
    ``structure`` component (whose tip_V and tip_W the peaks are) beyond :data:`SMALL_DEFLECTION_LIMIT` of its
    length, where the linear beam no longer describes the boom (loads outside its range, or a coupling that
    diverged: ``explicit`` adds that hint)."""
    out = []
    if nonconverged:
        out.append(
            f"{nonconverged} macro step(s) accepted without coupling convergence (on_nonconvergence='warn', "
            f"--accept-nonconverged), the first ending at t = {first_t:g} s"
        )
    if prepared.model_names.get("structure") in STRUCTURE_MODELS:
        length = float(prepared.beam_params("structure").L)
        peak = max(peak_V, peak_W)
        if math.isfinite(peak) and peak > SMALL_DEFLECTION_LIMIT * length:
            hint = (
                "; an explicit coupling that diverged does this: compare with --coupling gauss-seidel or a shorter "
                "--step"
                if explicit
                else ""
            )
            out.append(
                f"the peak tip deflection {peak:.4g} m is {peak / length:.3g} L (L = {length:g} m, the boom's "
                f"length): beyond {SMALL_DEFLECTION_LIMIT:g} L the small-deflection beam model does not describe "
                f"the boom{hint}"
            )
    return out


def recorded_variables(prepared: PreparedSystem, mode: str) -> list[tuple[str, str]]:
    """(component, variable) pairs written to the CSV."""
    out: list[tuple[str, str]] = []
    names = {c: [n for n, v in prepared.variables[c].items() if v.causality == "output"] for c in prepared.variables}
    if mode == "all":
        return [(c, n) for c in names for n in names[c]]
    n_st = int(prepared.build_config.get("thermal", {}).get("n_x", 0)) + 1
    picks = {
        "structure": ["tip_V", "tip_W", "tip_U", f"slope_V[{n_st}]", f"slope_W[{n_st}]"],
        "thermal": [f"T_mean[{i}]" for i in sorted({1, (n_st + 1) // 2, n_st})]
        + [f"T_pert[{i}]" for i in sorted({1, (n_st + 1) // 2, n_st})]
        + ["M_T_V[1]", "T_max", "T_min"]
        + [f"T_ring[{j}]" for j in range(1, int(prepared.build_config.get("thermal", {}).get("n_phi", 0)) + 1)],
    }
    bus = prepared.bus_component
    if bus is not None:  # on a spacecraft: the root loads that drive the bus, and its attitude (the pointing jitter)
        picks["structure"] += ["root_force_V", "root_force_W", "root_moment_V", "root_moment_W"]
        picks["structure"] += ["momentum_V", "momentum_W", "angular_momentum_V", "angular_momentum_W"]
        picks[bus] = ["attitude_V", "attitude_W", "attitude_rate_V", "attitude_rate_W"]
    for comp, vars_ in picks.items():
        for v in vars_:
            if comp in names and v in names[comp]:
                out.append((comp, v))
    return out


def check_order(prepared: PreparedSystem, opts: RunOptions) -> None:
    """A Gauss–Seidel order the run names (None: :data:`DEFAULT_ORDER`) names components of the system, each at
    most once (those it leaves out step after them, in the system's order)."""
    if opts.order is None:
        return
    components = list(prepared.system.components)
    for k, name in enumerate(opts.order):
        if name not in components:
            raise InputError(
                f"order = {','.join(opts.order)!r}: {name!r} is not a component of this system (its components: "
                f"{', '.join(components)})"
            )
        if name in opts.order[:k]:
            raise InputError(f"order = {','.join(opts.order)!r} names {name!r} twice: name each component once")


def check_inner_tolerance(prepared: PreparedSystem, opts: RunOptions) -> None:
    """The FMUs' inner (Newton) tolerance must be at least 100x tighter than the coupling tolerance
    (preCICE's rule): the thermal solver stops at max|dT| <= newton_tol (K), i.e. a relative
    newton_tol / T0 of the wall temperature."""
    if opts.coupling == "monolithic" or opts.explicit:
        return
    for comp, model in prepared.model_names.items():
        if model.startswith("ThermoflutterThermal"):
            p = prepared.thermal_params(comp)
            inner = p.newton_tol / p.T0
            rtol = opts.settings.rtol
            if rtol > 0 and rtol < 100 * inner:
                raise InputError(
                    f"rtol = {rtol:g} is too tight for the thermal inner tolerance: {comp}.newton_tol = "
                    f"{p.newton_tol:g} K is {inner:.2g} relative to T0 = {p.T0:g} K, and the coupling tolerance "
                    f"must be >= 100x that ({100 * inner:.2g}); lower {comp}.newton_tol or raise --rtol"
                )


def check_common_spin(prepared: PreparedSystem, step: float) -> float:
    """A spinning boom has one spin rate: every component with a parameter ``Omega`` must have the same (the
    set value, else the FMU's start value), and the macro step must resolve a revolution of the heated side.
    Returns the largest allowed macro step (inf without spin)."""
    dt_allowed = math.inf
    from thermal_fe import ThermalModel

    values = {
        comp: float(prepared.parameters.get(comp, {}).get("Omega", v["Omega"].start or 0.0))
        for comp, v in prepared.variables.items()
        if "Omega" in v and v["Omega"].causality == "parameter"
    }
    for comp, model in prepared.model_names.items():
        if model.startswith("ThermoflutterThermal") and values.get(comp):
            dt_max = 2 * math.pi / abs(values[comp]) / ThermalModel.MIN_STEPS_PER_REVOLUTION
            dt_allowed = min(dt_allowed, dt_max)
            if step > dt_max * (1 + 1e-12):
                raise InputError(
                    f"step = {step:g} s is too coarse for the spin rate {comp}.Omega = {values[comp]:g} "
                    f"rad/s: at most {dt_max:g} s ({ThermalModel.MIN_STEPS_PER_REVOLUTION} steps per "
                    "revolution of the heated side)"
                )
    if len(set(values.values())) > 1:
        raise InputError(
            "the spin rate must be the same in every component: "
            + ", ".join(f"{c}.Omega = {v:g} rad/s" for c, v in values.items())
            + " (set both, e.g. --set thermal.Omega=0.3 --set structure.Omega=0.3)"
        )
    return dt_allowed


def integrator_order(prepared: PreparedSystem) -> int:
    """Order of the FMUs' time integration, for step doubling: Newmark's average acceleration is second
    order, the thermal theta-method second order for theta = 1/2 (Crank-Nicolson) and first order else."""
    order = 2
    for comp, model in prepared.model_names.items():
        if model.startswith("ThermoflutterThermal") and abs(prepared.thermal_params(comp).theta - 0.5) > 1e-12:
            order = 1
    return order


def run(prepared: PreparedSystem, opts: RunOptions, observers: Sequence[RunObserver] = ()) -> RunResult:
    """Run the prepared system; always returns a summary (``ok`` False with ``error`` on failure).

    What the run produces goes to the ``observers`` (:mod:`thermoflutter.app.observers`: the recorded rows to
    :meth:`~RunObserver.sample`, the co-simulation's step records to :meth:`~RunObserver.step`); the results
    CSV, the iteration and step logs and the in-memory arrays of :func:`thermoflutter.simulate` are observers.
    The summary has a ``timing`` table (where the time went); ``results_csv`` names the first
    :class:`CsvWriter`."""
    opts.validate()
    for observer in observers:  # an output that cannot be written is found before the FMUs are loaded
        check = getattr(observer, "check_writable", None)
        if check is not None:
            try:
                check()
            except ValueError as exc:
                raise InputError(str(exc)) from None
    check_order(prepared, opts)
    check_inner_tolerance(prepared, opts)
    settings = opts.settings
    dt_allowed = check_common_spin(
        prepared, opts.step if settings.max_step is None else max(opts.step, settings.max_step)
    )
    # the defaults this run derives go into a copy: the caller's options stay as given (and reusable)
    if settings.adaptive and settings.max_step is None and math.isfinite(dt_allowed):
        # the adaptive step may not outgrow the spin resolution
        opts = replace(opts, settings=replace(settings, max_step=dt_allowed))
    if settings.adaptive and opts.integrator_order is None:
        opts = replace(opts, integrator_order=integrator_order(prepared))
    rec_vars = recorded_variables(prepared, opts.record)
    units = [prepared.unit(c, v) for c, v in rec_vars]
    columns = ["time [s]"] + [f"{c}.{v} [{u}]" for (c, v), u in zip(rec_vars, units, strict=True)]
    csv_out = next((o for o in observers if isinstance(o, CsvWriter)), None)
    n_steps, whole_span = TimeGrid(opts.start, opts.step).steps(opts.stop)
    tip_col = next((i for i, (c, v) in enumerate(rec_vars) if (c, v) == ("structure", "tip_V")), None)
    tipw_col = next((i for i, (c, v) in enumerate(rec_vars) if (c, v) == ("structure", "tip_W")), None)
    stats: dict[str, Any] = {
        "iterations_total": 0,
        "iterations_max": 0,
        "peak": 0.0,
        "peak_W": 0.0,
        "t": opts.start,
        "steps": 0,
        "nonconverged": 0,
        "nonconverged_first_t": None,  # the end of the first step accepted without convergence
        "rejected": 0,
        "timing": {},
        "marks": {},  # wall clock at the quarter marks
        "rows": 0,  # rows handed to the observers
    }
    # a bar on long runs in a terminal (tqdm, the [progress] extra)
    bar = progress_bar(total=None if settings.adaptive else n_steps, unit="step", enabled=opts.progress, min_total=200)
    t_wall = time.perf_counter()
    error = ""
    cause: BaseException | None = None
    interrupt = {"requested": False}
    quarter = max(1, n_steps // 4)
    marks = {1, 1 + quarter, n_steps - quarter, n_steps} if not settings.adaptive and n_steps >= 8 else set()
    started: list[RunObserver] = []

    def record(t: float, values: np.ndarray, step_index: int, iterations: int, last: bool = False) -> None:
        if tip_col is not None:
            stats["peak"] = max(stats["peak"], abs(float(values[tip_col])))
        if tipw_col is not None:
            stats["peak_W"] = max(stats["peak_W"], abs(float(values[tipw_col])))
        if step_index % opts.output_interval == 0 or last or step_index == n_steps:
            for o in observers:
                o.sample(t, values)
            stats["rows"] += 1
        stats["t"] = t
        stats["steps"] = step_index
        if step_index in marks:  # wall clock at the quarter marks: cost per step early vs late in the run
            stats["marks"][step_index] = time.perf_counter()
        stats["iterations_total"] += iterations
        stats["iterations_max"] = max(stats["iterations_max"], iterations)
        if step_index > 0:
            bar.update(1)
        if interrupt["requested"]:  # Ctrl-C: stop here, after this step's row, outside any FMU call
            raise KeyboardInterrupt

    try:
        for o in observers:
            o.start(RunStart(rec_vars, columns, units, None if settings.adaptive else n_steps))
            started.append(o)
        with _deferred_interrupt() as interrupt:
            if opts.coupling == "monolithic":
                _run_monolithic(prepared, opts, n_steps, rec_vars, record)
            else:
                _run_cosim(prepared, opts, whole_span, rec_vars, record, observers, stats)
    except InputError:
        raise  # bad input found while setting up: exit code 2, nothing was computed
    except (CouplingError, StepRejected, FmuError, RuntimeError, ValueError) as exc:
        error, cause = str(exc), exc
    except KeyboardInterrupt as exc:
        error, cause = "interrupted (Ctrl-C)", exc
    except OSError as exc:  # an output file that cannot be written (a full disk): the run stops, says so
        error, cause = str(exc), exc
    finally:
        bar.close()
        for o in started:  # every one, also after one fails: each keeps its rows
            try:
                o.close()
            except Exception as exc:  # (a CSV whose last block cannot be written)
                if str(exc) not in error:
                    error = f"{error}; {exc}" if error else str(exc)
    wall = time.perf_counter() - t_wall
    steps = stats["steps"]
    summary: dict[str, Any] = {
        "status": "completed" if not error else "failed",
        "coupling": opts.coupling + (" (explicit)" if opts.explicit and opts.coupling != "monolithic" else ""),
        "acceleration": settings.acceleration if opts.coupling != "monolithic" else None,
        "adaptive": settings.adaptive,
        "start_s": opts.start,
        "stop_s": opts.stop,
        "step_s": opts.step,
        "reached_time_s": stats["t"],
        "wall_time_s": wall,
        "macro_steps": steps,
        "time_per_step_ms": 1e3 * wall / steps if steps else math.nan,
        "time_per_step_without_setup_ms": 1e3 * (wall - stats["timing"].get(SETUP_ROW, {}).get("s", 0.0)) / steps
        if steps
        else math.nan,
        # a span that is not a whole number of steps ends with the shorter remainder
        "last_step_s": None  # the planned last step of a fixed-step run (adaptive: None)
        if settings.adaptive
        else opts.step
        if whole_span
        else opts.stop - TimeGrid(opts.start, opts.step)(n_steps - 1),
        "iterations_total": stats["iterations_total"],
        "iterations_per_step": stats["iterations_total"] / steps if steps else math.nan,
        "iterations_max": stats["iterations_max"],
        "rejected_attempts": stats["rejected"],
        "nonconverged_steps": stats["nonconverged"],
        "first_nonconverged_time_s": stats["nonconverged_first_t"],
        "ms_per_step_first_last_quarter": _quarters(stats["marks"], marks, quarter),
        "tip_deflection_peak_m": stats["peak"],
        "tip_W_peak_m": stats["peak_W"],
        "results_csv": str(csv_out.path) if csv_out else None,
        "rows_written": stats["rows"],
        "timing": stats["timing"],
    }
    summary["warnings"] = model_validity_warnings(
        prepared,
        stats["peak"],
        stats["peak_W"],
        opts.explicit and opts.coupling != "monolithic",
        stats["nonconverged"],
        stats["nonconverged_first_t"],
    )
    if error:
        summary["error"] = error
        summary["message"] = (
            f"run stopped at t = {stats['t']:g} s after {steps} of {n_steps} macro steps: {error}; "
            f"the {stats['rows']} rows computed so far are in " + (str(csv_out.path) if csv_out else "the result")
        )
        if isinstance(cause, CouplingError):  # where and how, for a script (the message says it for a reader)
            summary["failure"] = {
                "time_s": cause.time,
                "step": cause.step,
                "iterations": cause.iterations,
                "last_residuals": dict(cause.residuals[-1]) if cause.residuals else {},
                "component": cause.component,
                "variable": cause.variable,
            }
    return RunResult(summary, not error, error, columns, cause)


@contextmanager
def _deferred_interrupt() -> Iterator[dict[str, bool]]:
    """Ctrl-C during a run sets a flag that the run checks after each step, instead of raising
    KeyboardInterrupt wherever the main thread happens to be: inside an FMU callback (pythonfmu runs them on
    the caller's thread) an exception would become fmi2Fatal and release the instance. A second Ctrl-C
    raises at once. Only the main thread can take signals; elsewhere (Dask workers) nothing changes."""
    state = {"requested": False}
    if threading.current_thread() is not threading.main_thread():
        yield state
        return
    previous = signal.getsignal(signal.SIGINT)

    def handler(signum: int, frame: Any) -> None:
        if state["requested"]:
            raise KeyboardInterrupt
        state["requested"] = True
        print("thermoflutter: Ctrl-C: stopping after this step (again to stop at once)", file=sys.stderr)

    signal.signal(signal.SIGINT, handler)
    try:
        yield state
    finally:
        signal.signal(signal.SIGINT, previous)


def _quarters(stamps: dict[int, float], marks: set[int], quarter: int) -> list[float] | None:
    """Mean wall time per step (ms) over the first and the last quarter of the steps (after step 1, which
    includes first-step work such as factorizations): equal when the cost is linear in the number of steps."""
    if not marks or len(stamps) < 4:
        return None
    first, q1, q3, last = sorted(marks)
    return [1e3 * (stamps[q1] - stamps[first]) / quarter, 1e3 * (stamps[last] - stamps[q3]) / quarter]


def timing_table(
    timers, wall: float, steps: int, setup: float, setup_parts: dict[str, float] | None = None
) -> dict[str, Any]:
    """Where the time went: per component doStep, exchange (get/set), FMU state, acceleration, the rest of the
    master (Python bookkeeping), sampling and CSV output, and the setup (loading, instantiating and initializing
    the FMUs), in seconds, milliseconds per step and share of the wall time; ``setup_parts`` (summed over the
    components) add rows ``setup: <part>`` inside the setup row."""
    rows = {f"{c} doStep": t for c, t in timers.do_step.items()}
    rows["get/set coupled variables"] = timers.exchange
    rows["FMU state get/set/free"] = timers.state
    rows["acceleration"] = timers.acceleration
    rows["master bookkeeping"] = max(0.0, timers.total - sum(rows.values()))
    rows["sampling the outputs, CSV"] = max(0.0, wall - timers.total - setup)
    rows[SETUP_ROW] = setup
    for part, t in (setup_parts or {}).items():
        rows[f"setup: {part}"] = t
    return {
        name: {
            "s": t,
            "ms_per_step": 1e3 * t / steps if steps else math.nan,
            "share": t / wall if wall > 0 else math.nan,
        }
        for name, t in rows.items()
    } | {"_passes": timers.passes}


def _run_cosim(
    prepared: PreparedSystem,
    opts: RunOptions,
    whole_span: bool,
    rec_vars: list[tuple[str, str]],
    record: Callable[..., None],
    observers: Sequence[RunObserver],
    stats: dict[str, Any],
) -> None:
    """``whole_span``: stop - start is a whole number of steps (``TimeGrid.steps``)."""
    comps: dict[str, FmpyComponent] = {}
    t_start = time.perf_counter()
    co = None
    t_setup = 0.0
    try:
        for name in prepared.system.components:
            comps[name] = FmpyComponent(name, prepared.ssp.fmu_path(name))
        given = opts.named_order
        order = tuple(n for n in given if n in comps) + tuple(n for n in comps if n not in given)
        co = CoSimulation(comps, prepared.system.connections, replace(opts.coupling_options(), order=order))
        if co.fixed_step_components and not opts.settings.adaptive and not whole_span:
            raise InputError(
                f"stop - start = {opts.stop - opts.start:g} s is not a whole number of steps of "
                f"{opts.step:g} s, and {co.fixed_step_components[0]!r} cannot take a shorter last "
                "step (canHandleVariableCommunicationStepSize = false)"
            )
        co.setup(opts.start, prepared.parameters)
        t_setup = time.perf_counter() - t_start
        refs = {c: np.array([comps[c].reference(v) for cc, v in rec_vars if cc == c], dtype=np.int64) for c in comps}
        # one prepared get per component of its recorded outputs, into their columns
        reads = [
            (np.array([i for i, (cc, _v) in enumerate(rec_vars) if cc == c], dtype=np.intp), reader(comps[c], refs[c]))
            for c in comps
            if len(refs[c])
        ]
        values = np.zeros(len(rec_vars))

        def sample() -> np.ndarray:
            for slots, read in reads:
                values[slots] = read()
            return values

        _write_first(record, opts.start, sample())
        # the observers of the step records (the logs); the per-step doStep times are computed only for them
        steppers = [o for o in observers if type(o).step is not RunObserver.step]
        last_times = dict(co.timers.do_step)  # doStep times so far, for the per-step times of the step log
        done = 0
        t_accepted = opts.start

        def to_steppers(rec: StepRecord) -> None:
            nonlocal last_times
            now = co.timers.do_step
            times = {c: now.get(c, 0.0) - last_times.get(c, 0.0) for c in comps}
            for o in steppers:
                o.step(rec, times)
            last_times = dict(now)

        def on_step(t: float, rec: StepRecord) -> None:
            nonlocal done, t_accepted
            if steppers:
                to_steppers(rec)
            t_accepted = t
            if not rec.converged and co.options.iterative:
                stats["nonconverged"] += 1
                if stats["nonconverged_first_t"] is None:
                    stats["nonconverged_first_t"] = t
            stats["rejected"] += len(rec.attempts)
            done += 1
            record(t, sample(), done, rec.iterations, last=co.reached(opts.stop))

        try:
            with warnings.catch_warnings():
                # the master warns of each step accepted without convergence (on_nonconvergence="warn"); the
                # run counts them and says so once, with the first (thousands of lines in a long run, before)
                warnings.filterwarnings("ignore", message="coupling did not converge", category=RuntimeWarning)
                co.run(opts.start, opts.stop, opts.step, on_step=on_step)
        except CouplingError as exc:
            if steppers:  # the step that failed goes to the logs too (converged 0), with the passes it made
                failed = StepRecord(
                    exc.step - 1,
                    exc.time,
                    exc.h if exc.h is not None else exc.time - t_accepted,
                    len(exc.residuals),
                    False,
                    list(exc.residuals),
                    attempts=list(exc.attempts),
                    segments=list(exc.segments),
                )
                try:
                    to_steppers(failed)
                except Exception:  # a log that cannot take it: the coupling's failure is what the run reports
                    pass
            raise
    finally:
        if co is not None:
            parts = {label: sum(c.setup_times[part] for c in comps.values()) for part, label in SETUP_PARTS.items()}
            stats["timing"] = timing_table(co.timers, time.perf_counter() - t_start, stats["steps"], t_setup, parts)
        for c in comps.values():
            try:
                c.terminate()
            except Exception:
                pass


def _write_first(record, t0: float, values: np.ndarray) -> None:
    """Row 0 (the initial state) is written but counts no step."""
    record(t0, values, 0, 0)


def _run_monolithic(prepared: PreparedSystem, opts: RunOptions, n_steps: int, rec_vars, record) -> None:
    from beam_fe import BeamModel
    from bus_dynamics import BusModel
    from thermal_fe import ThermalModel
    from thermoflutter.analysis.monolithic import MonolithicSolver
    from thermoflutter.analysis.spacecraft import BeamOnBus

    if prepared.bus_component is not None and prepared.beam_params().Omega != 0.0:
        raise InputError(
            "the monolithic reference has no spinning boom on a turning bus (its base coupling would turn with the "
            "spin); run it through the FMUs (--coupling gauss-seidel), or set Omega = 0"
        )
    beam = BeamModel(prepared.beam_params(), section=prepared.beam_section())
    structure = beam if prepared.bus_component is None else BeamOnBus(beam, BusModel(prepared.bus_params()))
    solver = MonolithicSolver(ThermalModel(prepared.thermal_params()), structure)
    solver.initialize(opts.start)

    def sample() -> np.ndarray:
        return solver.sample(rec_vars)

    _write_first(record, opts.start, sample())
    # the master's grid: t_k = start + k step from the count, the last point at stop, and each step the
    # difference of its grid points (cosim_master.timegrid.grid_step), exactly what the co-simulation's FMUs
    # get. The solver's own clock (solver.t += dt, kept by its thermal and beam models) then stays on the grid
    grid = TimeGrid(opts.start, opts.step)
    for k in range(n_steps):
        t_next = opts.stop if k == n_steps - 1 else grid(k + 1)
        it = solver.step(grid_step(grid(k), t_next))
        record(t_next, sample(), k + 1, it)
