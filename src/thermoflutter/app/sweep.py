"""``thermoflutter sweep``: grids of parameters evaluated in parallel on Dask.

Each point of the grid is a set of ``--set``-style overrides of an SSP system. ``criterion`` evaluates the
one-mode criterion (eq. (15)) and the full-model linear stability (``linear_stability``); ``cosim`` runs the
coupled co-simulation through the FMUs and measures the growth rate of the oscillation about the
quasi-static path. Points run in separate worker *processes* (a pythonfmu FMU has one interpreter per
process), on a local cluster by default or on a Dask scheduler given by address. A failing point is
recorded with its error and does not stop the others; results go to a CSV written as points complete.
"""

from __future__ import annotations

import csv
import itertools
import time
from pathlib import Path
from typing import Any

import numpy as np

from thermoflutter.app.extras import progress_bar, require_extra
from thermoflutter.io.system import InputError
from thermoflutter.io.units import parse_value, split_unit

MODES = ("criterion", "cosim")
RESULT_FIELDS = {
    "criterion": ["kappa", "eta", "eta_critical", "stable", "growth_rate_one_mode_1_s", "growth_rate_1_s"],
    "cosim": ["growth_rate_measured_1_s", "tip_deflection_peak_m", "iterations_per_step", "setup_s", "steps_s"],
}


def parse_grid(spec: str) -> tuple[str, list[str]]:
    """``thermal.beta=10deg:80deg:8`` (start:stop:count, linear) or ``structure.zeta=1e-4,1e-3`` (a list)."""
    if "=" not in spec:
        raise InputError(f"--grid {spec!r}: expected component.parameter=values (a,b,c or start:stop:count)")
    key, values = spec.split("=", 1)
    if ":" in values:
        parts = values.split(":")
        if len(parts) != 3:
            raise InputError(f"--grid {spec!r}: a range is start:stop:count")
        try:
            (a, unit_a), (b, unit_b) = split_unit(parts[0], key), split_unit(parts[1], key)
            n = int(parts[2])
        except ValueError as exc:
            raise InputError(f"--grid {spec!r}: {exc}") from None
        if n < 1:
            raise InputError(f"--grid {spec!r}: count = {n} must be >= 1")
        if unit_a == unit_b:  # the points keep the unit, checked against the parameter's like any --set value
            return key, [repr(float(x)) + unit_a for x in np.linspace(a, b, n)]
        try:  # two different units: both endpoints in SI base units
            a, b = float(parse_value(parts[0], key)), float(parse_value(parts[1], key))
        except ValueError as exc:
            raise InputError(f"--grid {spec!r}: {exc}") from None
        return key, [repr(float(x)) for x in np.linspace(a, b, n)]
    return key, [v.strip() for v in values.split(",") if v.strip()]


def grid_points(grids: list[str]) -> list[dict[str, str]]:
    axes = [parse_grid(g) for g in grids]
    return [dict(zip([k for k, _ in axes], combo, strict=True)) for combo in itertools.product(*[v for _, v in axes])]


def evaluate_point(
    ssp: str, base_sets: list[str], point: dict[str, str], mode: str, stop: float, step: float
) -> dict[str, Any]:
    """One grid point; never raises: failures come back as ``status = failed`` with the message."""
    from thermoflutter.io.system import prepare

    row: dict[str, Any] = dict(point)
    t0 = time.perf_counter()
    try:
        sets = list(base_sets) + [f"{k}={v}" for k, v in point.items()]
        prepared = prepare(ssp, sets)
        try:
            if mode == "criterion":
                from thermoflutter.analysis.linear_stability import linear_stability
                from thermoflutter.analysis.stability import one_mode_stability

                one = one_mode_stability(prepared.thermal_params(), prepared.beam_params(), prepared.beam_section())
                full = linear_stability(prepared.thermal_params(), prepared.beam_params(), prepared.beam_section())
                row.update(
                    kappa=one.kappa,
                    eta=one.eta,
                    eta_critical=one.eta_critical,
                    stable=one.stable,
                    growth_rate_one_mode_1_s=one.growth_rate_one_mode_1_s,
                    growth_rate_1_s=full.growth_rate_1_s,
                )
            else:
                row.update(_cosim_growth(prepared, stop, step))
        finally:
            prepared.close()
        row["status"] = "ok"
    except Exception as exc:
        row["status"] = f"failed: {exc}"
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _cosim_growth(prepared, stop: float, step: float) -> dict[str, Any]:
    from thermoflutter.analysis.signals import measured_growth_rate
    from thermoflutter.app.observers import ArrayRecorder
    from thermoflutter.app.runner import RunOptions, run

    recorder = ArrayRecorder()
    res = run(prepared, RunOptions(stop=stop, step=step, progress=False), [recorder])
    if not res.ok:
        raise RuntimeError(res.summary.get("message", res.error))
    t, v = recorder.time, recorder.values[:, recorder.variables.index(("structure", "tip_V"))]
    growth, _period = measured_growth_rate(t, v)  # the run's own period (a sweep may change L or the section)
    setup = res.summary["timing"]["setup (load, instantiate, initialize)"]["s"]
    return {
        "growth_rate_measured_1_s": growth,
        "tip_deflection_peak_m": res.summary["tip_deflection_peak_m"],
        "iterations_per_step": res.summary["iterations_per_step"],
        "setup_s": setup,  # loading, instantiating and initializing the FMUs (warm worker: cached parts)
        "steps_s": res.summary["wall_time_s"] - setup,  # the point's step work: its macro steps and output
    }


def run_sweep(
    ssp: str,
    grids: list[str],
    base_sets: list[str],
    mode: str,
    out: Path,
    scheduler: str | None = None,
    workers: int = 2,
    stop: float = 300.0,
    step: float = 0.1,
    progress: bool | None = None,
    on_result=None,
) -> dict[str, Any]:
    """Evaluate the grid on Dask (``workers = 0``: serially in this process); returns a summary. The CSV is
    written and flushed as points complete, so a sweep that dies keeps its finished points. ``on_result(row,
    client)`` is called after each point (tests use it to kill a worker mid-sweep)."""
    if mode not in MODES:
        raise InputError(f"mode = {mode!r} is not one of {', '.join(MODES)}")
    points = grid_points(grids)
    if not points:
        raise InputError("the grid is empty: give at least one --grid")
    from thermoflutter.io.system import prepare  # validate the first point before starting workers

    prepare(ssp, list(base_sets) + [f"{k}={v}" for k, v in points[0].items()]).close()
    require_extra("sweep", "dask", "threadpoolctl")

    out.parent.mkdir(parents=True, exist_ok=True)
    fields = list(points[0]) + RESULT_FIELDS[mode] + ["status", "wall_time_s"]
    if workers == 0 and not scheduler:
        # one BLAS thread, like the Dask workers (distributed sets OMP/OPENBLAS/MKL_NUM_THREADS = 1), so that
        # the dense LAPACK calls sum in the same order and the serial run equals the parallel one to the bit
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1):
            return _serial(ssp, base_sets, points, mode, stop, step, progress, out, fields)
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    t0 = time.perf_counter()
    results = []
    try:
        futures = [client.submit(evaluate_point, ssp, base_sets, p, mode, stop, step, pure=False) for p in points]
        bar = progress_bar(total=len(futures), unit="point", enabled=progress)
        with open(out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
            writer.writeheader()
            for fut in as_completed(futures):
                row = fut.result()
                results.append(row)
                writer.writerow(row)
                f.flush()
                bar.update(1)
                if on_result is not None:
                    on_result(row, client)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return _summary(points, results, t0, out)


def _serial(ssp, base_sets, points, mode, stop, step, progress, out, fields) -> dict[str, Any]:
    t0 = time.perf_counter()
    results = []
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        for p in progress_bar(points, total=len(points), unit="point", enabled=progress):
            row = evaluate_point(ssp, base_sets, p, mode, stop, step)
            results.append(row)
            writer.writerow(row)
            f.flush()
    return _summary(points, results, t0, out)


def _summary(points: list[dict], results: list[dict], t0: float, out: Path) -> dict[str, Any]:
    """The sweep's outcome; in cosim mode also its points' step work summed (``step_work_s``), their setups
    (``setup_s``) and the sweep's wall time per unit of step work (``wall_per_step_work``: below 1 with parallel
    workers when the setups are small)."""
    failed = [r for r in results if r["status"] != "ok"]
    wall = time.perf_counter() - t0
    summary: dict[str, Any] = {
        "points": len(points),
        "failed": len(failed),
        "wall_time_s": wall,
        "results_csv": str(out),
        "failures": [{k: r[k] for k in (*points[0], "status")} for r in failed],
    }
    timed = [r for r in results if isinstance(r.get("steps_s"), float)]
    if timed:
        work = sum(r["steps_s"] for r in timed)
        summary.update(
            step_work_s=work, setup_s=sum(r["setup_s"] for r in timed), wall_per_step_work=wall / work if work else None
        )
    return summary


def plot_sweep(csv_path: Path, out: Path, x: str, y: str | None, value: str) -> Path:
    """A stability map of a sweep: colour = ``value`` (e.g. growth_rate_1_s) over one or two grid axes."""
    from thermoflutter.app.plotting import pyplot, save_figure

    with open(csv_path) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    xs = np.array([parse_value(r[x], x) for r in rows], dtype=float)
    vs = np.array([float(r[value]) for r in rows])
    if y is None:
        order = np.argsort(xs)
        ax.plot(xs[order], vs[order], "o-")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(value)
    else:
        ys = np.array([parse_value(r[y], y) for r in rows], dtype=float)
        sc = ax.scatter(xs, ys, c=np.sign(vs), cmap="coolwarm", vmin=-1, vmax=1, s=60)
        fig.colorbar(sc, ax=ax, label=f"sign of {value} (red: unstable)")
        ax.set_ylabel(y)
        if np.all(ys > 0) and ys.max() / ys.min() > 20:
            ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.grid(alpha=0.3)
    ax.set_title(f"Sweep: {value}")
    return save_figure(fig, out)
