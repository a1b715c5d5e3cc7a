"""What Python's cyclic garbage collector costs a co-simulation: its collections and their time during an in-process
100 s HST run (beta = 80 deg, Gauss–Seidel, 0.1 s, results CSV), beside the run's wall time, with the collector
as it is, with the objects of the setup frozen (``gc.freeze``) and switched off, in alternating rounds.

    python benchmarks/gc_cost.py [--dist dist] [--rounds 3] [--stop 100]

The FMUs run in this interpreter (pythonfmu embeds the importing process's Python), so the facades, the master
and the runner share one collector. If the collections' time is a small share of the run and switching the
collector off does not shorten the run beyond its scatter, the collector is not where the per-step overhead is.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import tempfile
import time
from pathlib import Path

from built_systems import built_system

from thermoflutter import simulate
from thermoflutter.app.observers import CsvWriter

MODES = ("as is", "setup frozen", "off")


def one_run(ssp: Path, stop: float, mode: str, out: Path) -> tuple[float, dict[int, list[float]]]:
    """Wall time of one in-process run and, per generation, [collections, seconds in them]."""
    spent: dict[int, list[float]] = {g: [0, 0.0] for g in range(3)}
    started = [0.0]

    def watch(phase: str, info: dict) -> None:
        if phase == "start":
            started[0] = time.perf_counter()
        else:
            entry = spent[info["generation"]]
            entry[0] += 1
            entry[1] += time.perf_counter() - started[0]

    gc.collect()
    if mode == "setup frozen":
        gc.freeze()
    elif mode == "off":
        gc.disable()
    gc.callbacks.append(watch)
    try:
        t0 = time.perf_counter()
        simulate(ssp, stop, 0.1, parameters={"thermal.beta": "80deg"}, observers=[CsvWriter(out)])
        wall = time.perf_counter() - t0
    finally:
        gc.callbacks.remove(watch)
        gc.enable()
        gc.unfreeze()
    return wall, spent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--stop", type=float, default=100.0)
    args = ap.parse_args()
    ssp = built_system(args.dist)
    walls: dict[str, list[float]] = {m: [] for m in MODES}
    collected: dict[str, list[float]] = {m: [] for m in MODES}
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        simulate(ssp, 2.0, 0.1, parameters={"thermal.beta": "80deg"}, observers=[CsvWriter(Path(tmp) / "w.csv")])
        for _ in range(args.rounds):
            for mode in MODES:
                wall, spent = one_run(ssp, args.stop, mode, Path(tmp) / "run.csv")
                walls[mode].append(wall)
                collected[mode].append(sum(s for _, s in spent.values()))
                counts[mode] = int(sum(n for n, _ in spent.values()))
    print(f"in-process {args.stop:g} s HST runs, {args.rounds} rounds (median, lowest)")
    print(f"{'collector':<14}{'wall s':>16}{'collections':>13}{'in them ms':>12}{'share':>8}")
    for mode in MODES:
        w, c = statistics.median(walls[mode]), statistics.median(collected[mode])
        print(f"{mode:<14}{w:>9.3f} ({min(walls[mode]):.3f}){counts[mode]:>13d}{c * 1e3:>12.2f}{c / w:>8.2%}")
    ratio = statistics.median(walls["off"]) / statistics.median(walls["as is"])
    print(f"wall time with the collector off / as is: {ratio:.3f}")


if __name__ == "__main__":
    main()
