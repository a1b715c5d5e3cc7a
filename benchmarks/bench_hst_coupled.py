"""Benchmark: the coupled HST case (beta = 80 deg) for 1000 s at 0.1 s macro steps, co-simulation through
the FMUs (iterative Gauss–Seidel with rollback) and the monolithic Newton–Newmark reference, side by side.

    python benchmarks/bench_hst_coupled.py [--stop 1000] [--step 0.1] [--rtol 1e-8] [--dist dist]

Prints wall times, time per macro step, coupling passes per step, the co-simulation/monolithic ratio and the
agreement of the two tip-deflection histories, plus a breakdown of one macro step (FE solves, FMI calls,
master overhead). Builds dist/ first if it is missing.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

from thermoflutter.runner import RunOptions, run
from thermoflutter.system import prepare


def _tip(path: Path) -> np.ndarray:
    with open(path) as f:
        rows = list(csv.reader(f))
    i = rows[0].index("structure.tip_V [m]")
    return np.array([float(r[i]) for r in rows[1:]])


def breakdown(dist: Path, n: int = 300) -> dict[str, float]:
    """Time the pieces of a pass with the FMUs of dist/ (microseconds per call)."""
    from beam_fe import BeamModel, BeamParams
    from cosim_master.fmpy_component import FmpyComponent
    from thermal_fe import ThermalModel, ThermalParams

    out: dict[str, float] = {}
    th = ThermalModel(ThermalParams(beta=np.radians(80)))
    z = np.zeros(th.n_stations)
    th.initialize(0.0, z, z)
    t = time.perf_counter()
    for _ in range(n):
        th.step(0.1, z, z)
    out["thermal FE step (in-process)"] = (time.perf_counter() - t) / n * 1e6
    bm = BeamModel(BeamParams())
    loads = np.zeros(3 * bm.n_stations)
    bm.initialize(0.0, loads)
    t = time.perf_counter()
    for _ in range(n):
        bm.step(0.1, loads)
    out["structural FE step (in-process)"] = (time.perf_counter() - t) / n * 1e6
    comp = FmpyComponent("thermal", dist / "thermal.fmu")
    comp.setup(0.0, {"beta": np.radians(80)})
    refs = np.array([comp.reference(f"{v}[{i}]") for v in ("N_T", "M_T_V", "M_T_W")
                     for i in range(1, th.n_stations + 1)])
    ins = np.array([comp.reference(f"{v}[{i}]") for v in ("slope_V", "slope_W") for i in range(1, th.n_stations + 1)])
    t = time.perf_counter()
    for k in range(n):
        comp.do_step(0.1 * k, 0.1)
    out["thermal FMU doStep"] = (time.perf_counter() - t) / n * 1e6
    t = time.perf_counter()
    for _ in range(n):
        comp.get(refs)
    out[f"getReal of {len(refs)} loads"] = (time.perf_counter() - t) / n * 1e6
    vals = np.zeros(len(ins))
    t = time.perf_counter()
    for _ in range(n):
        comp.set(ins, vals)
    out[f"setReal of {len(ins)} slopes"] = (time.perf_counter() - t) / n * 1e6
    t = time.perf_counter()
    for _ in range(n):
        s = comp.save_state()
        comp.restore_state(s)
        comp.free_state(s)
    out["thermal get+set+free state"] = (time.perf_counter() - t) / n * 1e6
    comp.terminate()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stop", type=float, default=1000.0)
    ap.add_argument("--step", type=float, default=0.1)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--out", default="results/bench")
    args = ap.parse_args()
    dist = Path(args.dist)
    if not (dist / "hst_coupled.ssp").exists():
        from thermoflutter.build import build_all

        build_all(dist)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sets = ["thermal.beta=80deg"]
    res = {}
    for coupling in ("gauss-seidel", "monolithic"):
        prepared = prepare(dist / "hst_coupled.ssp", sets)
        t0 = time.perf_counter()
        r = run(prepared, RunOptions(stop=args.stop, step=args.step, coupling=coupling, rtol=args.rtol,
                                     progress=False), out / f"{coupling}.csv")
        total = time.perf_counter() - t0
        prepared.close()
        if not r.ok:
            raise SystemExit(f"{coupling} run failed: {r.error}")
        res[coupling] = (r.summary, total)
    gs = res["gauss-seidel"][0]
    v1, v2 = _tip(out / "gauss-seidel.csv"), _tip(out / "monolithic.csv")
    rel = float(np.max(np.abs(v1 - v2)) / np.max(np.abs(v2)))
    print(f"HST coupled, beta = 80 deg, {args.stop:g} s at {args.step:g} s macro steps ({gs['macro_steps']} steps), "
          f"coupling rtol {args.rtol:g}")
    print(f"{'':<28}{'wall [s]':>10}{'per step [ms]':>15}{'iterations/step':>17}")
    for name, (s, total) in res.items():
        print(f"{name:<28}{total:>10.2f}{s['time_per_step_ms']:>15.3f}{s['iterations_per_step']:>17.3f}")
    print(f"co-simulation / monolithic: {res['gauss-seidel'][1] / res['monolithic'][1]:.2f}")
    print(f"max |GS - monolithic| / peak tip deflection: {rel:.2e} (peak {np.max(np.abs(v2)):.4f} m)")
    print("one macro step, pieces (microseconds per call):")
    for k, v in breakdown(dist).items():
        print(f"  {k:<40}{v:>10.1f}")


if __name__ == "__main__":
    main()
