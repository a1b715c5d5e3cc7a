"""Benchmark: FMU state handling under stress, memory and time per cycle, through fmpy.

    python benchmarks/bench_state_cycles.py [--cycles 100000] [--dist dist] [--fmus thermal,structure]
                                           [--samples 20] [--json]

For each FMU (``thermal``, ``thermal_uncoupled``, ``structure``) two loops of N cycles run on one initialized
instance (stepped a few times so that the state is not trivial):

* ``get/set/free``: ``fmi2GetFMUstate`` -> ``fmi2SetFMUstate`` -> ``fmi2FreeFMUstate``;
* ``serialize/deserialize``: ``fmi2GetFMUstate`` -> ``fmi2SerializeFMUstate`` -> ``fmi2FreeFMUstate`` ->
  ``fmi2DeSerializeFMUstate`` -> ``fmi2SetFMUstate`` -> ``fmi2FreeFMUstate``.

With ``--reuse-handle N`` a third loop passes the *same* non-NULL handle to ``fmi2GetFMUstate`` N times, as
FMI 2.0 allows and OMSimulator does: pythonfmu 0.7 overwrites the handle without releasing the state it held
(docs/theory.md §F1), so this loop shows the leak of one state per call, which no FMU code can prevent
(the FMU never sees the old handle). fmpy always passes a fresh handle, so the two loops above do not leak.

The resident set size (``VmRSS`` of ``/proc/self/status``) is sampled at ``--samples`` points; the report gives
the RSS at the start, after 10 % of the cycles and at the end, the growth per cycle after the first 10 %
(the warm-up: allocator pools, first-touch pages) and the time per cycle. After both loops the instance
must still step to the same result as before (a restored state is the same state).

Builds the FMUs into a temporary folder if ``--dist`` does not hold them.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

FMUS = ("thermal", "thermal_uncoupled", "structure")


def rss_bytes() -> int:
    """Resident set size of this process (``VmRSS`` in ``/proc/self/status``), in bytes."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS in /proc/self/status (Linux only)")


@dataclass
class CycleReport:
    """Memory and time figures of one loop of state cycles."""

    fmu: str
    loop: str
    cycles: int
    state_bytes: int
    rss_start: int
    rss_10pct: int
    rss_end: int
    growth_per_cycle_after_warmup: float  # bytes per cycle between 10 % and the end
    growth_per_cycle_total: float  # bytes per cycle between the start and the end
    time_per_cycle_us: float
    samples: list[tuple[int, int]] = field(default_factory=list)  # (cycle, rss)


def run_cycles(cycle: Callable[[], None], n: int, samples: int = 20) -> tuple[list[tuple[int, int]], float]:
    """Call ``cycle`` ``n`` times; return the (cycle, RSS) samples (always including 0, n // 10 and n) and the
    wall time in seconds."""
    marks = sorted({0, max(n // 10, 1), n} | {int(round(n * k / samples)) for k in range(1, samples)})
    marks = [m for m in marks if 0 <= m <= n]
    out = [(0, rss_bytes())]
    done = 0
    t0 = time.perf_counter()
    for m in marks[1:]:
        for _ in range(m - done):
            cycle()
        done = m
        out.append((m, rss_bytes()))
    return out, time.perf_counter() - t0


def _summary(
    fmu: str, loop: str, n: int, state_bytes: int, samples: list[tuple[int, int]], seconds: float
) -> CycleReport:
    rss = dict(samples)
    k10 = max(n // 10, 1)
    return CycleReport(
        fmu=fmu,
        loop=loop,
        cycles=n,
        state_bytes=state_bytes,
        rss_start=rss[0],
        rss_10pct=rss[k10],
        rss_end=rss[n],
        growth_per_cycle_after_warmup=(rss[n] - rss[k10]) / max(n - k10, 1),
        growth_per_cycle_total=(rss[n] - rss[0]) / n,
        time_per_cycle_us=seconds / n * 1e6,
        samples=samples,
    )


def stepped_component(dist: Path, fmu: str, steps: int = 5):
    """An initialized instance of ``fmu`` with non-zero inputs, stepped ``steps`` times; returns it, the time
    reached and the output references."""
    from cosim_master.fmpy_component import FmpyComponent

    comp = FmpyComponent(fmu, dist / f"{fmu}.fmu")
    comp.setup(0.0, {"beta": np.radians(80.0)} if fmu.startswith("thermal") else {})
    ins = np.array([comp.reference(n) for n in comp.variable_names("input")])
    outs = np.array([comp.reference(n) for n in comp.variable_names("output")])
    comp.set(ins, np.array([0.01 if "slope" in n else 0.5 for n in comp.variable_names("input")]))
    t = 0.0
    for _ in range(steps):
        comp.do_step(t, 0.1)
        t += 0.1
    return comp, t, outs


def bench_fmu(dist: Path, fmu: str, n: int, samples: int = 20, reuse_handle: int = 0) -> list[CycleReport]:
    """Both loops on one instance of ``fmu`` (and the handle-reuse loop if ``reuse_handle``); checks that the
    instance still steps bit-identically after each."""
    comp, t, outs = stepped_component(dist, fmu)
    ref_state = comp.save_state()
    comp.do_step(t, 0.1)
    y_ref = comp.get(outs)
    comp.restore_state(ref_state)
    blob = comp.serialize_state(ref_state)

    def get_set_free() -> None:
        s = comp.save_state()
        comp.restore_state(s)
        comp.free_state(s)

    def serialize_deserialize() -> None:
        s = comp.save_state()
        b = comp.serialize_state(s)
        comp.free_state(s)
        s2 = comp.deserialize_state(b)
        comp.restore_state(s2)
        comp.free_state(s2)

    import ctypes

    reused = comp.save_state()

    def get_into_reused_handle() -> None:
        comp.slave.fmi2GetFMUstate(comp.slave.component, ctypes.byref(reused))

    reports = []
    loops = [("get/set/free", get_set_free, n), ("serialize/deserialize", serialize_deserialize, n)]
    if reuse_handle:
        loops.append(("get into a reused handle", get_into_reused_handle, reuse_handle))
    for loop, fn, cycles in loops:
        for _ in range(min(200, cycles)):  # warm the code paths before the first RSS sample
            fn()
        smp, sec = run_cycles(fn, cycles, samples)
        reports.append(_summary(fmu, loop, cycles, len(blob), smp, sec))
        comp.do_step(t, 0.1)
        y = comp.get(outs)
        if not np.array_equal(y, y_ref):
            raise AssertionError(f"{fmu}: after {n} {loop} cycles the next step differs from the reference")
        comp.restore_state(ref_state)
    comp.free_state(reused)
    comp.free_state(ref_state)
    comp.terminate()
    return reports


def _mib(b: float) -> str:
    return f"{b / 2**20:8.1f} MiB"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cycles", type=int, default=100_000)
    ap.add_argument("--dist", type=Path, default=Path("dist"))
    ap.add_argument("--fmus", default=",".join(FMUS), help="comma-separated subset of " + ",".join(FMUS))
    ap.add_argument("--samples", type=int, default=20, help="RSS samples per loop")
    ap.add_argument(
        "--reuse-handle",
        type=int,
        default=0,
        metavar="N",
        help="also N calls of fmi2GetFMUstate into one reused handle (shows pythonfmu's leak)",
    )
    ap.add_argument("--json", action="store_true", help="print the reports as JSON")
    args = ap.parse_args(argv)
    fmus = [f.strip() for f in args.fmus.split(",") if f.strip()]
    dist = args.dist
    if not all((dist / f"{f}.fmu").exists() for f in fmus):
        from thermoflutter.app.build import build_all

        dist = Path(tempfile.mkdtemp(prefix="bench_state_dist_"))
        print(f"building the FMUs into {dist}", file=sys.stderr)
        build_all(dist, log=lambda m: None)
    reports: list[CycleReport] = []
    for fmu in fmus:
        for r in bench_fmu(dist, fmu, args.cycles, args.samples, args.reuse_handle):
            reports.append(r)
            if not args.json:
                print(
                    f"{r.fmu:18s} {r.loop:24s} N={r.cycles}  state {r.state_bytes} B  "
                    f"RSS start {_mib(r.rss_start)}  10% {_mib(r.rss_10pct)}  end {_mib(r.rss_end)}  "
                    f"growth {r.growth_per_cycle_after_warmup:8.2f} B/cycle after 10% "
                    f"({r.growth_per_cycle_total:8.2f} total)  {r.time_per_cycle_us:7.1f} us/cycle",
                    flush=True,
                )
    if args.json:
        print(json.dumps([asdict(r) for r in reports], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
