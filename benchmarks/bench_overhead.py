"""Benchmark (issue 14): what a coupled co-simulation step costs beyond the FE work it does, and what a short run
pays for its setup, side by side in one run on this machine.

    python benchmarks/bench_overhead.py [--dist dist] [--repeats 3]

Prints, on the HST boom at beta = 80 deg (Gauss–Seidel, rtol 1e-8, 0.1 s macro steps):

* the co-simulation's cost per macro step through the FMUs, from whole ``thermoflutter run`` processes with the
  setup removed, (t_100s - t_10s) / 900;
* the in-process FE floor of the same passes: thermal step + beam step (thermal_fe, beam_fe), times the coupling
  passes per step, best of the repeats;
* their ratio (issue 14: <= 1.5, goal 1.3), and the same from the 100 s run's own clock (its wall time less its
  setup, per step), which no process start enters: a difference of two whole runs moves with the machine's load
  by more than either (a note says when it falls below the doStep calls alone, which no step can);
* the same two passes in process with nothing between the models (save both states, thermal step, its loads, beam
  step, its slopes, restore, again: fe_floor.coupled_in_process_per_step), the least a co-simulation must do,
  and its ratio to the floor;
* the same FE steps timed inside an in-process 30 s co-simulation (fe_floor.fe_steps_inside_cosim), per macro
  step, and their ratio to the floor: how much slower the floor's own calls run between the layers of a
  co-simulation;
* the two FMUs' ``doStep`` calls alone in the 100 s run (the run's timing table: the FMI call through ctypes and
  pythonfmu, the facade and its FE step), per macro step, and their ratio to the floor: what a master that cost
  nothing at all would take;
* a 100 s co-simulation, setup included, beside the 100 s monolithic Newton–Newmark run (issue 14: ratio <= 1.0),
  with the setup's parts from the run's own timing table.

Every timed quantity is the best of ``--repeats`` runs taken in turn (co-simulation, monolithic, floor), so that a
slow period of a shared machine weighs on all of them alike.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from built_systems import built_system
from fe_floor import coupled_in_process_per_step, fe_floor_per_pass, fe_steps_inside_cosim

TF = [str(Path(sys.executable).with_name("thermoflutter"))]  # the console script of this environment


def whole_run(ssp: Path, stop: float, coupling: str, out: Path) -> tuple[float, dict]:
    """Wall time of one ``thermoflutter run`` process and its JSON summary."""
    cmd = [*TF, "run", str(ssp), "--stop", str(stop), "--step", "0.1", "--coupling", coupling, "--rtol", "1e-8"]
    cmd += ["--set", "thermal.beta=80deg", "--out", str(out), "--json"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed: {proc.stderr.strip()[-400:]}")
    return wall, json.loads(proc.stdout[proc.stdout.index("{") :])


def _cores() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    ssp = built_system(args.dist)
    t10, t100, tmono, floor, coupled = math.inf, math.inf, math.inf, math.inf, math.inf
    inside = math.inf  # one thermal + one beam step inside an in-process co-simulation
    summary: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for _ in range(args.repeats):
            t10 = min(t10, whole_run(ssp, 10, "gauss-seidel", out / "c10.csv")[0])
            wall, s = whole_run(ssp, 100, "gauss-seidel", out / "c100.csv")
            if wall < t100:
                t100, summary = wall, s
            tmono = min(tmono, whole_run(ssp, 100, "monolithic", out / "m100.csv")[0])
            floor = min(floor, fe_floor_per_pass())
            coupled = min(coupled, coupled_in_process_per_step())
            inside = min(inside, fe_steps_inside_cosim(str(ssp))[0])
    passes = summary["iterations_total"] / summary["macro_steps"]
    per_step = (t100 - t10) / 900
    fe = passes * floor
    cpu = platform.processor() or platform.platform()
    print(f"machine: {platform.machine()}, {cpu}, {_cores()} cores, Python {platform.python_version()}")
    print("HST boom, beta = 80 deg, Gauss-Seidel, rtol 1e-8, h = 0.1 s; best of", args.repeats, "runs each\n")
    print(f"{'co-simulation per macro step (whole processes)':<52}{1e3 * per_step:>9.3f} ms")
    print(f"{'FE floor: thermal + beam step in process x passes':<52}{1e3 * fe:>9.3f} ms  ({passes:.2f} passes)")
    print(f"{'ratio (issue 14: <= 1.5, goal 1.3)':<52}{per_step / fe:>9.2f}")
    own = summary["time_per_step_without_setup_ms"] / 1e3  # the 100 s run's stepping by its own clock
    print(f"{'  the same by the 100 s run own clock (no setup)':<52}{1e3 * own:>9.3f} ms  ratio {own / fe:.2f}")
    print(f"{'two-pass Gauss-Seidel in process, nothing between':<52}{1e3 * coupled:>9.3f} ms  (fe_floor.py)")
    print(f"{'  its ratio to the FE floor (no layer can go below)':<52}{coupled / fe:>9.2f}")
    print(f"{'the same FE steps inside a co-simulation x passes':<52}{1e3 * passes * inside:>9.3f} ms  (in process)")
    print(f"{'  their ratio to the FE floor':<52}{inside / floor:>9.2f}")
    do_steps = sum(row["s"] for name, row in summary["timing"].items() if name.endswith(" doStep"))
    do_steps /= summary["macro_steps"]
    print(f"{'the FMUs doStep calls alone (100 s run)':<52}{1e3 * do_steps:>9.3f} ms  (the run's timing table)")
    print(f"{'  their ratio to the FE floor (a master costing 0)':<52}{do_steps / fe:>9.2f}")
    if per_step < do_steps:  # a step cannot cost less than its doStep calls: the difference of two runs erred
        print(
            f"  NOTE: the per-step cost from whole processes ({1e3 * per_step:.3f} ms) is below the doStep calls "
            "alone: the difference (t_100s - t_10s) / 900 was skewed by the machine's load; read the run's own clock"
        )
    print(f"{'100 s co-simulation, setup included':<52}{t100:>9.2f} s")
    print(f"{'100 s monolithic Newton-Newmark':<52}{tmono:>9.2f} s")
    print(f"{'ratio (issue 14: <= 1.0)':<52}{t100 / tmono:>9.2f}")
    print("\nsetup of the 100 s co-simulation (the run's timing table, both FMUs):")
    for name, row in summary["timing"].items():
        if name.startswith("setup"):
            print(f"  {name:<50}{1e3 * row['s']:>9.1f} ms")
    print(f"  {'process start, imports, SSP parsing (the rest)':<50}{1e3 * (t100 - summary['wall_time_s']):>9.1f} ms")


if __name__ == "__main__":
    main()
