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
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from thermoflutter.app.extras import progress_bar, require_extra
from thermoflutter.io.system import InputError
from thermoflutter.io.units import parse_value, split_unit

MODES = ("criterion", "cosim")
RESULT_FIELDS = {
    "criterion": [
        "kappa",
        "eta",
        "eta_critical",
        "stable",
        "verdict",
        "growth_rate_one_mode_1_s",
        "growth_rate_1_s",
        "full_model_verdict",
        "full_model_plane",
        "full_model_lateral_growth_rate_1_s",
    ],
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
        except ValueError as exc:
            raise InputError(f"--grid {spec!r}: {exc}") from None
        try:
            n = int(parts[2])
        except ValueError:
            raise InputError(f"--grid {spec!r}: count = {parts[2]!r} must be an integer >= 1") from None
        if n < 1:
            raise InputError(f"--grid {spec!r}: count = {n} must be an integer >= 1")
        if not unit_a and a == 0.0:  # a bare 0 is 0 in the other end's unit (0:80deg)
            unit_a = unit_b
        if not unit_b and b == 0.0:
            unit_b = unit_a
        if bool(unit_a) != bool(unit_b):  # 10deg:80 would read 80 in the parameter's SI unit (rad)
            raise InputError(
                f"--grid {spec!r}: one end of the range has a unit ({unit_a or unit_b!r}) and the other none: give "
                "both ends a unit, or neither (the parameter's SI unit)"
            )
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


def grid_values_si_checked(ssp: str, base_sets: list[str], points: list[dict[str, str]]) -> dict[str, float]:
    """Every grid point's parameters checked before any work (names, units, ranges: an :class:`InputError`
    listing the points that are invalid, at most five of them shown), then the first point's values in SI
    (:func:`grid_values_si`)."""
    from thermoflutter.io.system import assemble, parameter_problems

    base = assemble(ssp, list(base_sets))  # the base alone need not be valid: a grid value may complete it
    try:
        bad, first = [], None
        for i, point in enumerate(points, start=1):
            sets = [f"{k}={v}" for k, v in point.items()]
            try:
                system = base.with_sets(sets)
                problems = parameter_problems(system, first_only=True)
            except InputError as exc:
                problems = [str(exc)]
            if problems:
                bad.append(f"point {i} ({', '.join(sets)}): {problems[0]}")
            elif i == 1:
                first = system
        if bad:
            shown = "; ".join(bad[:5]) + (f"; and {len(bad) - 5} more" if len(bad) > 5 else "")
            raise InputError(f"{len(bad)} of {len(points)} grid points are invalid: {shown}")
        return grid_values_si(first, points[0])
    finally:
        base.close()


def grid_values_si(prepared: Any, point: dict[str, str]) -> dict[str, float]:
    """The grid point's values as the FMUs take them, in SI units, one column per grid key named with its unit
    (``thermal.beta`` = "80deg" -> ``thermal.beta [rad]`` = 1.396...), beside the columns that echo the grid as
    given. A key without a component (``Omega``) is read from the first component that has it."""
    values: dict[str, float] = {}
    for key in point:
        if "." in key:
            comp, name = key.split(".", 1)
        else:
            comp = next(c for c, p in prepared.parameters.items() if key in p)
            name = key
        values[f"{key} [{prepared.unit(comp, name)}]"] = float(prepared.parameters[comp][name])
    return values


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
            row.update(grid_values_si(prepared, point))
            if mode == "criterion":
                from thermoflutter.analysis.linear_stability import linear_stability
                from thermoflutter.analysis.stability import growth_verdict, one_mode_stability

                one = one_mode_stability(prepared.thermal_params(), prepared.beam_params(), prepared.beam_section())
                full = linear_stability(prepared.thermal_params(), prepared.beam_params(), prepared.beam_section())
                row.update(
                    kappa=one.kappa,
                    eta=one.eta,
                    eta_critical=one.eta_critical,
                    stable=one.stable,
                    verdict=one.verdict,
                    growth_rate_one_mode_1_s=one.growth_rate_one_mode_1_s,
                    growth_rate_1_s=full.growth_rate_1_s,
                    full_model_verdict=growth_verdict(full.growth_rate_1_s, full.frequency_rad_s),
                    full_model_plane=full.plane,  # growth_rate_1_s is this plane's mode; the lateral one's:
                    full_model_lateral_growth_rate_1_s=full.lateral_eigenvalue.real
                    if full.lateral_eigenvalue is not None
                    else math.nan,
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
    from thermoflutter.app.runner import SETUP_ROW, RunOptions, run

    recorder = ArrayRecorder()
    res = run(prepared, RunOptions(stop=stop, step=step, progress=False), [recorder])
    if not res.ok:
        raise RuntimeError(res.summary.get("message", res.error))
    t, v = recorder.time, recorder.values[:, recorder.variables.index(("structure", "tip_V"))]
    growth, _period = measured_growth_rate(t, v)  # the run's own period (a sweep may change L or the section)
    setup = res.summary["timing"][SETUP_ROW]["s"]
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
    if not (isinstance(workers, int) and workers >= 0):
        raise InputError(f"workers = {workers!r} is out of range: an integer >= 0 (0: serially in this process)")
    if mode == "cosim":  # the points' run options, checked once here rather than failing every point
        from thermoflutter.app.runner import RunOptions

        RunOptions(stop=stop, step=step).validate()
    points = grid_points(grids)
    if not points:
        raise InputError("the grid is empty: give at least one --grid")
    si_fields = list(grid_values_si_checked(ssp, base_sets, points))
    require_extra("sweep", "dask", "threadpoolctl")

    out.parent.mkdir(parents=True, exist_ok=True)
    # "point": the grid order (1, 2, ...): rows are written as points complete, which on a cluster is any order
    fields = ["point", *points[0], *si_fields, *RESULT_FIELDS[mode], "status", "wall_time_s"]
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
        number = {fut.key: i for i, fut in enumerate(futures, start=1)}
        bar = progress_bar(total=len(futures), unit="point", enabled=progress)
        with open(out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
            writer.writeheader()
            for fut in as_completed(futures):
                row = {"point": number[fut.key], **fut.result()}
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
        for i, p in enumerate(progress_bar(points, total=len(points), unit="point", enabled=progress), start=1):
            row = {"point": i, **evaluate_point(ssp, base_sets, p, mode, stop, step)}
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


#: what a sweep's value column is, for the map's title
VALUE_TITLES = {
    "growth_rate_1_s": "growth rate of the full linear model",
    "growth_rate_measured_1_s": "growth rate measured in the co-simulation",
    "growth_rate_one_mode_1_s": "growth rate of the one-mode model",
}


def _axis(rows: list[dict], key: str, declared_unit: str) -> tuple[np.ndarray, str]:
    """A grid axis's values in the unit the grid was given in (``40deg`` -> 40 deg; a plain number: the
    parameter's declared SI unit), and that unit."""
    pairs = [split_unit(r[key], key) for r in rows]
    units = {u for _, u in pairs}
    if len(units) == 1:
        unit = units.pop()
        return np.array([v for v, _ in pairs]), unit or declared_unit
    return np.array([float(parse_value(r[key], key)) for r in rows]), declared_unit  # mixed units: SI


def geometric(values: np.ndarray) -> bool:
    """A grid that is geometric (constant ratio, all positive; or two values a decade or more apart): log axis."""
    v = np.unique(values)
    if v.size < 2 or np.any(v <= 0):
        return False
    if v.size == 2:
        return bool(v[1] / v[0] >= 10.0)
    ratios = v[1:] / v[:-1]
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and ratios[0] > 1.5)


def _edges(centres: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around the grid values: midpoints (geometric on a log axis), the end cells symmetric."""
    c = np.log(centres) if log else centres.astype(float)
    if c.size == 1:
        e = np.array([c[0] - 0.5, c[0] + 0.5])
    else:
        mid = 0.5 * (c[1:] + c[:-1])
        e = np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])
    return np.exp(e) if log else e


def plot_sweep(
    csv_path: Path,
    out: Path,
    x: str,
    y: str | None,
    value: str,
    units: dict[str, str] | None = None,
    boundary: tuple[np.ndarray, np.ndarray, str] | None = None,
) -> Path:
    """The stability map of a sweep: the growth rate ``value`` (1/s) over one grid axis (a line) or two (a heat map
    on the grid's cells, a diverging scale centred on 0: red grows, blue decays). The axes are in the units the grid
    was given in (``units``: the parameters' declared units for plain numbers), geometric grids on log axes; failed
    points are marked; ``boundary`` = (x, y, label) is a curve drawn over the map, e.g. the one-mode critical damping
    of eq. (15) against the solar incidence."""
    from matplotlib.colors import CenteredNorm, TwoSlopeNorm
    from matplotlib.lines import Line2D

    from thermoflutter.app.figure_style import LABELS, axis_label
    from thermoflutter.app.plotting import pyplot, save_figure

    units = units or {}
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    ok = np.array([r["status"] == "ok" for r in rows])
    vs = np.array([float(r[value]) if ok[i] and r[value] not in ("", "nan") else np.nan for i, r in enumerate(rows)])
    xs, x_unit = _axis(rows, x, units.get(x, ""))
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.8))
    if y is None:
        order = np.argsort(xs)
        ax.plot(xs[order], vs[order], "o-", label=value)
        ax.axhline(0.0, color="k", lw=0.8)
        if np.any(~ok):
            ax.plot(xs[~ok], np.zeros(int((~ok).sum())), "x", color="k", ms=7, mew=1.5, label="failed point")
        ax.set_ylabel(LABELS["growth"])
        ax.legend()
    else:
        ys, y_unit = _axis(rows, y, units.get(y, ""))
        gx, gy = np.unique(xs), np.unique(ys)
        grid = np.full((gy.size, gx.size), np.nan)
        grid[np.searchsorted(gy, ys), np.searchsorted(gx, xs)] = vs
        log_x, log_y = geometric(gx), geometric(gy)
        cmap = plt.get_cmap("RdBu_r").with_extremes(bad="0.85")  # failed or missing points: grey cells
        finite = grid[np.isfinite(grid)]
        both = bool(finite.size and finite.min() < 0.0 < finite.max())
        # centred on 0; with both signs each side spans its own range, so that the unstable side, often much
        # smaller in magnitude than the damped one, still shows in full colour
        norm = (
            TwoSlopeNorm(vmin=float(finite.min()), vcenter=0.0, vmax=float(finite.max()))
            if both
            else CenteredNorm(vcenter=0.0, halfrange=float(np.max(np.abs(finite))) if np.any(finite) else 1.0)
        )
        mesh = ax.pcolormesh(
            _edges(gx, log_x), _edges(gy, log_y), np.ma.masked_invalid(grid), cmap=cmap, norm=norm, shading="flat"
        )
        fig.colorbar(mesh, ax=ax, label=LABELS["growth"] + ": red grows, blue decays")
        handles = []
        if both and gx.size > 1 and gy.size > 1:
            ax.contour(gx, gy, grid, levels=[0.0], colors="k", linewidths=1.0)  # where the growth rate is 0
            handles.append(Line2D([], [], color="k", lw=1.0, label=r"$\sigma = 0$ between the points"))
        if np.any(~ok):
            handles += ax.plot(xs[~ok], ys[~ok], "x", color="k", ms=8, mew=1.8, label="failed point")
        if boundary is not None:
            handles += ax.plot(boundary[0], boundary[1], "--", color="k", lw=1.4, label=boundary[2])
        if handles:
            ax.legend(handles=handles, loc="best")
        ax.set_xscale("log" if log_x else "linear")
        ax.set_yscale("log" if log_y else "linear")
        ax.set_ylabel(axis_label(y, y_unit))
        ax.grid(False)
    ax.set_xlabel(axis_label(x, x_unit))
    n_failed = int((~ok).sum())
    what = VALUE_TITLES.get(value, value)
    ax.set_title(f"Stability map: {what} ({len(rows)} points" + (f", {n_failed} failed)" if n_failed else ")"))
    return save_figure(fig, out)


def map_annotations(
    ssp: str, base_sets: list[str], csv_path: Path, x: str, y: str | None, mode: str
) -> tuple[dict[str, str], tuple[np.ndarray, np.ndarray, str] | None]:
    """What the sweep map needs besides its CSV: the declared units of the axes' parameters (for values given as
    plain numbers), and on a (beta, zeta) grid of a non-spinning boom the one-mode stability boundary of eq. (15),
    zeta_cr(beta) = critical_damping(kappa, eta) at the grid's incidences (kappa and eta do not depend on zeta: in
    criterion mode they are the CSV's, in cosim mode they are computed here)."""
    from thermoflutter.analysis.stability import critical_damping, one_mode_stability
    from thermoflutter.io.system import prepare

    prepared = prepare(ssp, base_sets)
    try:
        units = {}
        for key in (x, y):
            if key is not None and "." in key:
                comp, name = key.split(".", 1)
                units[key] = prepared.unit(comp, name) if comp in prepared.variables else ""
        spinning = prepared.beam_params().Omega != 0.0
    finally:
        prepared.close()
    names = {key.rsplit(".", 1)[-1]: key for key in (x, y) if key is not None}
    if spinning or set(names) != {"beta", "zeta"}:
        return units, None
    beta_key = names["beta"]
    with open(csv_path) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    by_beta: dict[str, float] = {}
    for r in rows:
        if r[beta_key] in by_beta:
            continue
        if mode == "criterion":
            kappa, eta = float(r["kappa"]), float(r["eta"])
        else:
            point = prepare(ssp, list(base_sets) + [f"{beta_key}={r[beta_key]}"])
            try:
                one = one_mode_stability(point.thermal_params(), point.beam_params(), point.beam_section())
            finally:
                point.close()
            kappa, eta = one.kappa, one.eta
        by_beta[r[beta_key]] = critical_damping(kappa, eta)
    if not by_beta:
        return units, None
    beta_rows = [{beta_key: b} for b in by_beta]
    beta, _unit = _axis(beta_rows, beta_key, units.get(beta_key, ""))
    zeta_cr = np.array(list(by_beta.values()))
    order = np.argsort(beta)
    beta, zeta_cr = beta[order], zeta_cr[order]
    label = r"eq. (15): one-mode $\zeta_\mathrm{cr}(\beta)$"
    curve = (beta, zeta_cr, label) if x == beta_key else (zeta_cr, beta, label)
    return units, curve
