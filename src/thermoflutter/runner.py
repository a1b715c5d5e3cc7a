"""``thermoflutter run``: one coupled run of an SSP system, through the FMUs (co-simulation master) or
in-process (monolithic Newton–Newmark reference), with a progressive CSV, a per-step iteration log and a
summary. A run that fails keeps everything computed so far in its CSV and says where it stopped."""

from __future__ import annotations

import csv
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cosim_master import CoSimulation, CouplingError, CouplingOptions, StepRejected
from cosim_master.fmpy_component import FmpyComponent, FmuError

from .system import InputError, PreparedSystem

COUPLINGS = ("gauss-seidel", "jacobi", "monolithic")


@dataclass
class RunOptions:
    stop: float
    step: float
    start: float = 0.0
    coupling: str = "gauss-seidel"
    explicit: bool = False
    rtol: float = 1e-8
    atol: float = 1e-14
    max_iterations: int = 50
    on_nonconvergence: str = "error"
    order: tuple[str, ...] = ("thermal", "structure")
    record: str = "default"
    output_interval: int = 1
    progress: bool | None = None
    iteration_log: Path | None = None
    acceleration: str = "none"
    relaxation: float = 0.5

    def validate(self) -> None:
        if not (isinstance(self.step, (int, float)) and math.isfinite(self.step) and self.step > 0):
            raise InputError(f"step = {self.step!r} s is out of range: the macro step must be > 0")
        if not math.isfinite(self.start):
            raise InputError(f"start = {self.start!r} s must be finite")
        if not (math.isfinite(self.stop) and self.stop > self.start):
            raise InputError(f"stop = {self.stop!r} s is out of range: the stop time must be greater than the "
                             f"start time {self.start!r} s")
        if self.coupling not in COUPLINGS:
            raise InputError(f"coupling = {self.coupling!r} is not one of {', '.join(COUPLINGS)}")
        if self.output_interval < 1:
            raise InputError(f"output interval = {self.output_interval} is out of range: must be >= 1 step")
        try:
            self.coupling_options().validate()
        except ValueError as exc:
            raise InputError(str(exc)) from None

    def coupling_options(self) -> CouplingOptions:
        scheme = self.coupling if self.coupling != "monolithic" else "gauss-seidel"
        return CouplingOptions(scheme=scheme, iterative=not self.explicit, order=self.order, rtol=self.rtol,
                               atol=self.atol, max_iterations=self.max_iterations,
                               on_nonconvergence=self.on_nonconvergence, acceleration=self.acceleration,
                               relaxation=self.relaxation)


@dataclass
class RunResult:
    summary: dict[str, Any]
    ok: bool
    error: str = ""
    columns: list[str] = field(default_factory=list)


def recorded_variables(prepared: PreparedSystem, mode: str) -> list[tuple[str, str]]:
    """(component, variable) pairs written to the CSV."""
    out: list[tuple[str, str]] = []
    names = {c: [n for n, v in prepared.variables[c].items() if v.causality == "output"]
             for c in prepared.variables}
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
    for comp, vars_ in picks.items():
        for v in vars_:
            if comp in names and v in names[comp]:
                out.append((comp, v))
    return out


class _CsvRecorder:
    def __init__(self, path: Path | None, columns: list[str]) -> None:
        self.path = path
        self._f = None
        self.rows = 0
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._f = open(path, "w", newline="")  # noqa: SIM115 - closed in close()
            self._w = csv.writer(self._f)
            self._w.writerow(columns)

    def write(self, t: float, values: np.ndarray) -> None:
        if self._f is not None:
            self._w.writerow([repr(float(t))] + [repr(float(v)) for v in values])
            self.rows += 1
            if self.rows % 200 == 0:
                self._f.flush()

    def close(self) -> None:
        if self._f is not None:
            self._f.flush()
            self._f.close()
            self._f = None


def _progress(total: int, enabled: bool | None):  # noqa: ANN202
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    disable = (not sys.stderr.isatty()) if enabled is None else (not enabled)
    if total < 200 and enabled is None:
        disable = True
    return tqdm(total=total, unit="step", disable=disable, file=sys.stderr, dynamic_ncols=True)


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
            if opts.rtol > 0 and opts.rtol < 100 * inner:
                raise InputError(
                    f"rtol = {opts.rtol:g} is too tight for the thermal inner tolerance: {comp}.newton_tol = "
                    f"{p.newton_tol:g} K is {inner:.2g} relative to T0 = {p.T0:g} K, and the coupling tolerance "
                    f"must be >= 100x that ({100 * inner:.2g}); lower {comp}.newton_tol or raise --rtol")


def check_common_spin(prepared: PreparedSystem, step: float) -> None:
    """A spinning boom has one spin rate: every component with a parameter ``Omega`` must have the same (the
    set value, else the FMU's start value), and the macro step must resolve a revolution of the heated side."""
    from thermal_fe import ThermalModel

    values = {comp: float(prepared.parameters.get(comp, {}).get("Omega", v["Omega"].start or 0.0))
              for comp, v in prepared.variables.items() if "Omega" in v and v["Omega"].causality == "parameter"}
    for comp, model in prepared.model_names.items():
        if model.startswith("ThermoflutterThermal") and values.get(comp):
            dt_max = 2 * math.pi / abs(values[comp]) / ThermalModel.MIN_STEPS_PER_REVOLUTION
            if step > dt_max * (1 + 1e-12):
                raise InputError(f"step = {step:g} s is too coarse for the spin rate {comp}.Omega = {values[comp]:g} "
                                 f"rad/s: at most {dt_max:g} s ({ThermalModel.MIN_STEPS_PER_REVOLUTION} steps per "
                                 "revolution of the heated side)")
    if len(set(values.values())) > 1:
        raise InputError("the spin rate must be the same in every component: "
                         + ", ".join(f"{c}.Omega = {v:g} rad/s" for c, v in values.items())
                         + " (set both, e.g. --set thermal.Omega=0.3 --set structure.Omega=0.3)")


def run(prepared: PreparedSystem, opts: RunOptions, out: Path | None) -> RunResult:
    """Run the prepared system; always returns a summary (``ok`` False with ``error`` on failure)."""
    opts.validate()
    check_inner_tolerance(prepared, opts)
    check_common_spin(prepared, opts.step)
    rec_vars = recorded_variables(prepared, opts.record)
    columns = ["time [s]"] + [f"{c}.{v} [{prepared.unit(c, v)}]" for c, v in rec_vars]
    recorder = _CsvRecorder(out, columns)
    n_steps = max(1, int(math.ceil((opts.stop - opts.start) / opts.step - 1e-9)))
    tip_col = next((i for i, (c, v) in enumerate(rec_vars) if (c, v) == ("structure", "tip_V")), None)
    tipw_col = next((i for i, (c, v) in enumerate(rec_vars) if (c, v) == ("structure", "tip_W")), None)
    stats = {"iterations_total": 0, "iterations_max": 0, "peak": 0.0, "peak_W": 0.0, "t": opts.start,
             "steps": 0, "nonconverged": 0}
    log_rows: list[list[Any]] = []
    bar = _progress(n_steps, opts.progress)
    t_wall = time.perf_counter()
    error = ""

    def record(t: float, values: np.ndarray, step_index: int, iterations: int) -> None:
        if tip_col is not None:
            stats["peak"] = max(stats["peak"], abs(float(values[tip_col])))
        if tipw_col is not None:
            stats["peak_W"] = max(stats["peak_W"], abs(float(values[tipw_col])))
        if step_index % opts.output_interval == 0 or step_index == n_steps:
            recorder.write(t, values)
        stats["t"] = t
        stats["steps"] = step_index
        stats["iterations_total"] += iterations
        stats["iterations_max"] = max(stats["iterations_max"], iterations)
        if bar is not None:
            bar.update(1)

    try:
        if opts.coupling == "monolithic":
            _run_monolithic(prepared, opts, n_steps, rec_vars, record)
        else:
            _run_cosim(prepared, opts, n_steps, rec_vars, record, log_rows, stats)
    except (CouplingError, StepRejected, FmuError, RuntimeError, ValueError) as exc:
        error = str(exc)
    except KeyboardInterrupt:
        error = "interrupted (Ctrl-C)"
    finally:
        if bar is not None:
            bar.close()
        recorder.close()
        if opts.iteration_log is not None and log_rows:
            _write_iteration_log(opts.iteration_log, log_rows)
    wall = time.perf_counter() - t_wall
    steps = stats["steps"]
    summary: dict[str, Any] = {
        "status": "completed" if not error else "failed",
        "coupling": opts.coupling + (" (explicit)" if opts.explicit and opts.coupling != "monolithic" else ""),
        "start_s": opts.start,
        "stop_s": opts.stop,
        "step_s": opts.step,
        "reached_time_s": stats["t"],
        "wall_time_s": wall,
        "macro_steps": steps,
        "time_per_step_ms": 1e3 * wall / steps if steps else math.nan,
        "iterations_total": stats["iterations_total"],
        "iterations_per_step": stats["iterations_total"] / steps if steps else math.nan,
        "iterations_max": stats["iterations_max"],
        "tip_deflection_peak_m": stats["peak"],
        "tip_W_peak_m": stats["peak_W"],
        "results_csv": str(out) if out else None,
        "rows_written": recorder.rows,
    }
    if error:
        summary["error"] = error
        summary["message"] = (f"run stopped at t = {stats['t']:g} s after {steps} of {n_steps} macro steps: {error}; "
                              f"the {recorder.rows} rows computed so far are in {out}")
    return RunResult(summary, not error, error, columns)


def _write_iteration_log(path: Path, rows: list[list[Any]]) -> None:
    fields = sorted({k for r in rows for k in r[4].keys()})
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "time [s]", "iteration", "converged"] + [f"residual {k} [1]" for k in fields])
        for step, t, it, conv, res in rows:
            w.writerow([step, repr(t), it, int(conv)] + [repr(res.get(k, math.nan)) for k in fields])


def _run_cosim(prepared: PreparedSystem, opts: RunOptions, n_steps: int, rec_vars, record, log_rows,  # noqa: ANN001
               stats) -> None:  # noqa: ANN001
    comps: dict[str, FmpyComponent] = {}
    try:
        for name in prepared.system.components:
            comps[name] = FmpyComponent(name, prepared.ssp.fmu_path(name))
        order = tuple(n for n in opts.order if n in comps) + tuple(n for n in comps if n not in opts.order)
        co = CoSimulation(comps, prepared.system.connections,
                          CouplingOptions(**{**opts.coupling_options().__dict__, "order": order}))
        co.setup(opts.start, prepared.parameters)
        refs = {c: np.array([comps[c].reference(v) for cc, v in rec_vars if cc == c], dtype=np.int64)
                for c in comps}
        slots = {c: [i for i, (cc, _v) in enumerate(rec_vars) if cc == c] for c in comps}
        values = np.zeros(len(rec_vars))

        def sample() -> np.ndarray:
            for c in comps:
                if len(refs[c]):
                    values[slots[c]] = comps[c].get(refs[c])
            return values

        record_start = sample()
        _write_first(record, opts.start, record_start)
        t0 = opts.start
        for k in range(n_steps):
            h = min(opts.step, opts.stop - (t0 + k * opts.step))
            rec = co.step(h)
            if opts.iteration_log is not None:
                for i, res in enumerate(rec.residuals or [{}], start=1):
                    log_rows.append([rec.step + 1, rec.time, i, rec.converged and i == rec.iterations, res])
            if not rec.converged and co.options.iterative:
                stats["nonconverged"] += 1
            record(co.t, sample(), k + 1, rec.iterations)
    finally:
        for c in comps.values():
            try:
                c.terminate()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass


def _write_first(record, t0: float, values: np.ndarray) -> None:  # noqa: ANN001
    """Row 0 (the initial state) is written but counts no step."""
    record(t0, values, 0, 0)


def _run_monolithic(prepared: PreparedSystem, opts: RunOptions, n_steps: int, rec_vars, record) -> None:  # noqa: ANN001
    from beam_fe import BeamModel
    from thermal_fe import ThermalModel

    from .monolithic import MonolithicSolver

    solver = MonolithicSolver(ThermalModel(prepared.thermal_params()),
                              BeamModel(prepared.beam_params(), section=prepared.beam_section()))
    solver.initialize(opts.start)
    def sample() -> np.ndarray:
        return solver.sample(rec_vars)

    _write_first(record, opts.start, sample())
    t0 = opts.start
    for k in range(n_steps):
        h = min(opts.step, opts.stop - (t0 + k * opts.step))
        it = solver.step(h)
        record(solver.t, sample(), k + 1, it)
