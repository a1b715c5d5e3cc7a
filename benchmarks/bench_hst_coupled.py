"""Benchmark: the coupled HST case (beta = 80 deg) for 1000 s at 0.1 s macro steps, co-simulation through the
FMUs (iterative Gauss–Seidel with rollback, plain and IQN-ILS) and the monolithic Newton–Newmark reference,
side by side in one run.

    python benchmarks/bench_hst_coupled.py [--stop 1000] [--step 0.1] [--rtol 1e-8] [--dist dist]
                                           [--meshes 15x12,30x24,60x48] [--mesh-stop 100] [--quick]

Prints, for each run: wall time, time per macro step, coupling passes per step, the co-simulation/monolithic
ratio and the agreement of the tip-deflection histories; the cost per step in the first and the last quarter
of the run (linear in the number of steps means equal; the runs write no logs, as a user's run would); where
the time of a co-simulation step goes (each FMU's doStep, of which the in-process FE solve, FMI get/set, FMU
state, acceleration, master); and the cost per step for three mesh sizes (near-linear in the number of
unknowns). ``--quick`` runs 100 s and skips the mesh table.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np
from built_systems import built_system

from cosim_master import CouplingOptions
from thermoflutter.app.build import build_all
from thermoflutter.app.observers import CsvWriter
from thermoflutter.app.runner import RunOptions, run
from thermoflutter.io.system import prepare


def _column(path: Path, name: str) -> np.ndarray:
    with open(path) as f:
        rows = list(csv.reader(f))
    i = rows[0].index(name)
    return np.array([float(r[i]) for r in rows[1:]])


def run_case(
    dist: Path, out: Path, label: str, coupling: str, stop: float, step: float, rtol: float, acceleration: str = "none"
) -> dict:
    """One run of dist/hst_coupled.ssp at beta = 80 deg; returns the summary with the total wall time."""
    prepared = prepare(dist / "hst_coupled.ssp", ["thermal.beta=80deg"])
    t0 = time.perf_counter()
    r = run(
        prepared,
        RunOptions(
            stop=stop,
            step=step,
            coupling=coupling,
            progress=False,
            settings=CouplingOptions(rtol=rtol, acceleration=acceleration),
        ),
        [CsvWriter(out / f"{label}.csv")],
    )
    total = time.perf_counter() - t0
    prepared.close()
    if not r.ok:
        raise SystemExit(f"{label} run failed: {r.error}")
    return {**r.summary, "total_s": total, "csv": out / f"{label}.csv"}


def fe_step_times(n_el: int, n_phi: int, n: int = 300) -> dict[str, float]:
    """In-process FE step cost (microseconds) of the two models at one mesh, for the breakdown."""
    from beam_fe import BeamModel, BeamParams
    from thermal_fe import ThermalModel, ThermalParams

    th = ThermalModel(ThermalParams(beta=np.radians(80), n_x=n_el, n_phi=n_phi))
    z = np.full(th.n_stations, 1e-3)
    th.initialize(0.0, z, z)
    th.step(0.1, z, z)
    t = time.perf_counter()
    for _ in range(n):
        th.step(0.1, z, z)
    thermal = (time.perf_counter() - t) / n * 1e6
    bm = BeamModel(BeamParams(n_el=n_el))
    loads = np.ones(3 * bm.n_stations)
    bm.initialize(0.0, loads)
    bm.step(0.1, loads)
    t = time.perf_counter()
    for _ in range(n):
        bm.step(0.1, loads)
    return {"thermal": thermal, "structure": (time.perf_counter() - t) / n * 1e6}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stop", type=float, default=1000.0)
    ap.add_argument("--step", type=float, default=0.1)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--out", default="results/bench")
    ap.add_argument("--meshes", default="15x12,30x24,60x48", help="axial x circumferential elements")
    ap.add_argument("--mesh-stop", type=float, default=100.0, help="simulated time of each mesh run [s]")
    ap.add_argument("--quick", action="store_true", help="100 s, no mesh table")
    args = ap.parse_args()
    stop = 100.0 if args.quick else args.stop
    dist = built_system(args.dist).parent
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    runs = {
        "gauss-seidel": run_case(dist, out, "gauss-seidel", "gauss-seidel", stop, args.step, args.rtol),
        "gauss-seidel + iqn-ils": run_case(dist, out, "iqn-ils", "gauss-seidel", stop, args.step, args.rtol, "iqn-ils"),
        "monolithic": run_case(dist, out, "monolithic", "monolithic", stop, args.step, args.rtol),
    }
    mono = runs["monolithic"]
    ref = _column(mono["csv"], "structure.tip_V [m]")
    print(
        f"HST coupled, beta = 80 deg, {stop:g} s at {args.step:g} s macro steps ({mono['macro_steps']} steps), "
        f"coupling rtol {args.rtol:g}, 2 FMUs through fmpy"
    )
    print(
        f"{'run':<26}{'wall [s]':>10}{'ms/step':>10}{'passes/step':>13}{'vs mono':>9}{'max |dV|/peak':>15}"
        f"{'ms/step 1st/last 1/4':>22}"
    )
    for name, s in runs.items():
        dev = float(np.max(np.abs(_column(s["csv"], "structure.tip_V [m]") - ref)) / np.max(np.abs(ref)))
        quarters = s["ms_per_step_first_last_quarter"]
        qtxt = f"{quarters[0]:.3f} / {quarters[1]:.3f}" if quarters else "-"
        print(
            f"{name:<26}{s['total_s']:>10.2f}{1e3 * s['total_s'] / s['macro_steps']:>10.3f}"
            f"{s['iterations_per_step']:>13.3f}{s['total_s'] / mono['total_s']:>9.2f}{dev:>15.2e}{qtxt:>22}"
        )
    print("(monolithic: Newton iterations per step in the passes column)")

    fe = fe_step_times(30, 24)
    for name in ("gauss-seidel", "gauss-seidel + iqn-ils"):
        timing = runs[name]["timing"]
        steps = runs[name]["macro_steps"]
        passes = timing["_passes"]
        print(f"\nwhere a co-simulation step goes ({name}, {passes / steps:.2f} passes/step):")
        print(f"  {'':<48}{'ms/step':>9}{'share':>8}")
        for key, row in timing.items():
            if key.startswith("_"):
                continue
            print(f"  {key:<48}{row['ms_per_step']:>9.3f}{100 * row['share']:>7.1f}%")
            comp = key.split(" ")[0]
            if key.endswith("doStep") and comp in fe:
                solve = fe[comp] * 1e-3 * passes / steps
                print(
                    f"    {'of which the FE solve (in-process step x passes)':<46}{solve:>9.3f}"
                    f"{100 * solve / row['ms_per_step']:>7.1f}% of the doStep"
                )

    if args.quick:
        return
    print(f"\ncost per step vs mesh size ({args.mesh_stop:g} s runs, IQN-ILS co-simulation and monolithic):")
    print(
        f"{'mesh (axial x circ.)':<22}{'thermal DOF':>12}{'beam DOF':>10}{'FE thermal us':>15}"
        f"{'FE beam us':>12}{'cosim ms/step':>15}{'passes':>8}{'mono ms/step':>14}"
    )
    for spec in args.meshes.split(","):
        n_el, n_phi = (int(v) for v in spec.lower().split("x"))
        mdist = out / f"dist_{n_el}x{n_phi}"
        if not (mdist / "hst_coupled.ssp").exists():
            build_all(mdist, n_el=n_el, n_phi=n_phi, log=lambda m: None)
        co = run_case(mdist, out, f"mesh_{spec}_cosim", "gauss-seidel", args.mesh_stop, args.step, args.rtol, "iqn-ils")
        mo = run_case(mdist, out, f"mesh_{spec}_mono", "monolithic", args.mesh_stop, args.step, args.rtol)
        fe = fe_step_times(n_el, n_phi)
        print(
            f"{spec:<22}{(n_el + 1) * n_phi:>12}{7 * (2 * n_el + 1) - 7:>10}{fe['thermal']:>15.1f}"
            f"{fe['structure']:>12.1f}{1e3 * co['total_s'] / co['macro_steps']:>15.3f}"
            f"{co['iterations_per_step']:>8.2f}{1e3 * mo['total_s'] / mo['macro_steps']:>14.3f}"
        )


if __name__ == "__main__":
    main()
