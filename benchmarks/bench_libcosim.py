"""Benchmark (issue 14, "no regression elsewhere"): our explicit Jacobi beside libcosim's C++ fixed-step master on
the same ``.ssp``, 300 s of the coupled HST boom at h = 0.1 s, side by side in one run on this machine.

    python benchmarks/bench_libcosim.py [--dist dist] [--stop 300] [--repeats 3]

Both run as whole processes, in turn, best of ``--repeats``: ``thermoflutter run --coupling jacobi --explicit``
(which writes its CSV) and a Python process that loads the same archive with libcosimpy
(``CosimExecution.from_ssp_file``) and simulates to the same stop time with a last-value observer. Both load the same
pythonfmu FMUs, so the difference is the masters'. Also printed: the largest difference of ``structure.tip_V``
between the two at every 20 s, over its peak (libcosim passes the same time points and step sizes, so it is 0.0
when both are the same computation; docs/coupling.md).

Needs libcosimpy (the ``test`` extra).
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from built_systems import built_system

from thermoflutter.app.plotting import column, read_csv

TF = str(Path(sys.executable).with_name("thermoflutter"))  # the console script of this environment

LIBCOSIM = """
import json, sys, time
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
log_output_level(CosimLogLevel.ERROR)
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
t0 = time.perf_counter()
ex = CosimExecution.from_ssp_file(ssp_path=sys.argv[1], step_size=int(0.1e9))
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
dec = lambda b: b.decode() if isinstance(b, bytes) else b
idx = {dec(s.name): s.index for s in ex.slave_infos()}["structure"]
vr = next(v.reference for v in ex.slave_variables(idx) if dec(v.name) == "tip_V")
t_setup = time.perf_counter() - t0
tip = {}
stop = float(sys.argv[2])
for k in range(1, int(round(stop / 20)) + 1):
    ex.simulate_until(int(round(20 * k * 1e9)))
    tip[20 * k] = obs.last_real_values(idx, [vr])[0]
print(json.dumps({"setup_s": t_setup, "tip_V": tip}))
sys.stdout.flush()
"""


def timed(cmd: list[str]) -> tuple[float, str]:
    """Wall time of one process, and its standard output."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode and not proc.stdout.strip():
        raise SystemExit(f"{' '.join(cmd[:3])} ... failed (rc {proc.returncode}): {proc.stderr.strip()[-400:]}")
    return wall, proc.stdout


def tip_from_csv(path: Path) -> dict[float, float]:
    """structure.tip_V by time (rounded to 1e-9 s) from our CSV."""
    head, data = read_csv(path)
    tip, t = column(head, data, "structure.tip_V"), column(head, data, "time")
    assert tip is not None and t is not None, f"{path} has no time or structure.tip_V column"
    return {round(float(a), 9): float(b) for a, b in zip(t, tip, strict=True)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--stop", type=float, default=300.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    ssp = built_system(args.dist)
    ours, theirs = float("inf"), float("inf")
    lc: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "jacobi.csv"
        jac = [TF, "run", str(ssp), "--stop", str(args.stop), "--step", "0.1", "--coupling", "jacobi", "--explicit"]
        jac += ["--out", str(out)]
        for _ in range(args.repeats):
            wall, text = timed(jac)
            ours = min(ours, wall)
            wall, text = timed([sys.executable, "-c", LIBCOSIM, str(ssp), str(args.stop)])
            if wall < theirs:
                theirs, lc = wall, json.loads(text.strip().splitlines()[-1])
        ref = tip_from_csv(out)
    peak = max(abs(v) for v in ref.values())
    worst = max(abs(float(v) - ref[round(float(t), 9)]) for t, v in lc["tip_V"].items()) / peak
    print(f"machine: {platform.machine()}, {platform.platform()}, Python {platform.python_version()}")
    print(f"coupled HST boom, {args.stop:g} s at h = 0.1 s, explicit Jacobi; best of {args.repeats} processes each")
    print()
    print(f"{'our explicit Jacobi (thermoflutter run, with its CSV)':<62}{ours:8.2f} s")
    print(f"{'libcosim fixed-step master (libcosimpy, last-value observer)':<62}{theirs:8.2f} s")
    print(f"{'ratio ours / libcosim (no regression: < 1)':<62}{ours / theirs:8.2f}")
    print(f"{'libcosim setup (archive, instantiate, initialize)':<62}{lc['setup_s']:8.2f} s")
    print(f"{'max |tip_V difference| / peak, every 20 s':<62}{worst:8.1e}")


if __name__ == "__main__":
    main()
