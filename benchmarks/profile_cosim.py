"""Where a co-simulation step's time goes (issue 14's first step): the HST boom at beta = 80 deg through the FMUs,
profiled with cProfile over the steps only (the setup of loading, instantiating and initializing is timed apart),
and each function's own time summed into the layers of a step, in microseconds per macro step, beside the FE floor
(thermal step + beam step in process, times the passes per step).

    python benchmarks/profile_cosim.py [--dist dist] [--stop 300] [--out cosim.prof]

The .prof file opens in snakeviz or gprof2dot for the call graph. cProfile's own cost per call inflates the
Python-heavy layers (the profiled step is about twice the unprofiled one): read the shares as a ranking, and the
run's own timing table (``thermoflutter run --json``, "timing") for unprofiled times.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

from built_systems import built_system
from fe_floor import fe_floor_per_pass

from thermoflutter.app.runner import SETUP_ROW

#: layers of a step, by where a function's own time is spent (its file, or for a built-in its name; first match)
LAYERS = (
    ("acceleration (IQN-ILS)", ("acceleration.py",)),
    ("thermal FE (thermal_fe)", ("thermal_fe/",)),
    ("beam FE (beam_fe)", ("beam_fe/",)),
    ("FMU facade (fmu_support)", ("fmu_support/",)),
    ("pythonfmu / ctypes / fmpy", ("pythonfmu/", "fmpy/", "ctypes")),
    ("master (cosim_master)", ("cosim_master/",)),
    ("run loop, observers, CSV", ("thermoflutter/app/", "csv", "_io.")),
    ("numpy / scipy (kernels and wrappers)", ("numpy", "scipy")),
)


def layer_of(where: str) -> str:
    for name, needles in LAYERS:
        if any(n in where for n in needles):
            return name
    return "other (Python built-ins)"


def fe_floor(passes: float) -> float:
    """Seconds per macro step of the FE work in process: thermal step + beam step, times the passes."""
    return passes * fe_floor_per_pass()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--stop", type=float, default=300.0)
    ap.add_argument("--out", default="cosim.prof")
    args = ap.parse_args()
    dist = built_system(args.dist).parent
    from thermoflutter import simulate

    simulate(dist / "hst_coupled.ssp", 2.0, 0.1, parameters={"thermal.beta": "80deg"})  # imports, caches
    profiler = cProfile.Profile()
    t0 = time.perf_counter()
    profiler.enable()
    result = simulate(dist / "hst_coupled.ssp", args.stop, 0.1, parameters={"thermal.beta": "80deg"})
    profiler.disable()
    wall = time.perf_counter() - t0
    profiler.dump_stats(args.out)
    summary = result.summary
    steps = summary["macro_steps"]
    passes = summary["iterations_total"] / steps
    setup = summary["timing"][SETUP_ROW]["s"]
    stats = pstats.Stats(profiler)
    per_layer: dict[str, float] = {}
    total = 0.0
    for (filename, _line, function), (_cc, _nc, tottime, _ct, _callers) in stats.stats.items():  # type: ignore[attr-defined]
        where = f"{filename}:{function}"
        per_layer[layer_of(where)] = per_layer.get(layer_of(where), 0.0) + tottime
        total += tottime
    floor = fe_floor(passes)
    step_time = (wall - setup) / steps
    print(f"HST, beta = 80 deg, {args.stop:g} s, {steps} steps, {passes:.2f} passes per step (under cProfile)")
    print(f"wall {wall:.2f} s, setup {setup:.2f} s; per step {1e6 * step_time:.0f} us profiled")
    print(f"FE floor (thermal + beam step in process, x passes, unprofiled): {1e6 * floor:.0f} us per step\n")
    print(f"{'layer (own time of its functions)':<36} {'us/step':>9} {'share':>7}")
    for name, seconds in sorted(per_layer.items(), key=lambda kv: -kv[1]):
        print(f"{name:<36} {1e6 * seconds / steps:>9.0f} {seconds / total:>7.1%}")
    print(f"\nprofile written to {args.out}")


if __name__ == "__main__":
    main()
