"""FMU state handling under stress (reduced version of ``benchmarks/bench_state_cycles.py``): thousands of
get/set/free and serialize/deserialize cycles keep the memory bounded, and a serialized state restored into
a *fresh instance* continues bit-identically (the same-instance case is in ``test_fmus.py``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim_master.fmpy_component import FmpyComponent

FMUS = ["thermal", "thermal_uncoupled", "structure"]
BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_state_cycles.py"
CYCLES = 2000
# A leaked state holds ~13-16 kB of arrays (the serialized size), so a leak of one state per cycle would show as
# >10 kB/cycle. After warm-up (10 % of the cycles) the RSS may move by a few pages (allocator noise): 64 B/cycle
# over 1800 cycles is 115 kB, well below one leaked state every 100 cycles.
MAX_GROWTH_BYTES_PER_CYCLE = 64.0


def test_state_cycles_keep_memory_bounded(dist: Path) -> None:
    """Run in a fresh process so that RSS reflects only the FMUs (the benchmark also checks that the instance
    still steps to the reference result after the cycles)."""
    import json

    p = subprocess.run(
        [sys.executable, str(BENCH), "--cycles", str(CYCLES), "--dist", str(dist), "--json", "--samples", "10"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    reports = json.loads(p.stdout)
    assert {(r["fmu"], r["loop"]) for r in reports} == {
        (f, loop) for f in FMUS for loop in ("get/set/free", "serialize/deserialize")
    }
    for r in reports:
        assert r["growth_per_cycle_after_warmup"] < MAX_GROWTH_BYTES_PER_CYCLE, r
        assert r["rss_end"] - r["rss_start"] < 4 * 2**20, r  # < 4 MiB over all cycles, warm-up included


def _component(dist: Path, fmu: str, name: str) -> tuple[FmpyComponent, np.ndarray, np.ndarray]:
    comp = FmpyComponent(name, dist / f"{fmu}.fmu")
    comp.setup(0.0, {"beta": np.radians(80.0)} if fmu.startswith("thermal") else {})
    ins = np.array([comp.reference(n) for n in comp.variable_names("input")])
    outs = np.array([comp.reference(n) for n in comp.variable_names("output")])
    return comp, ins, outs


@pytest.mark.parametrize("fmu", FMUS)
def test_serialized_state_continues_bit_identically_in_a_fresh_instance(dist: Path, fmu: str) -> None:
    a, ins, outs = _component(dist, fmu, "original")
    rng = np.random.default_rng(7)
    scale = 0.01 if fmu.startswith("thermal") else 0.5
    t = 0.0
    for _ in range(4):
        a.set(ins, scale * rng.standard_normal(len(ins)))
        a.do_step(t, 0.1)
        t += 0.1
    state = a.save_state()
    blob = a.serialize_state(state)
    a.free_state(state)
    b, *_ = _component(dist, fmu, "fresh")  # a second, independently initialized instance
    b.do_step(0.0, 0.1)  # it is somewhere else entirely before the restore
    s2 = b.deserialize_state(blob)
    b.restore_state(s2)
    b.free_state(s2)
    assert np.array_equal(b.get(outs), a.get(outs))
    for k in range(3):
        u = scale * rng.standard_normal(len(ins))
        for c in (a, b):
            c.set(ins, u)
            c.do_step(t + 0.1 * k, 0.1)
        ya, yb = a.get(outs), b.get(outs)
        assert np.any(ya != 0.0)
        assert np.array_equal(ya, yb), f"{fmu}: step {k} after the restore differs"
    a.terminate()
    b.terminate()
