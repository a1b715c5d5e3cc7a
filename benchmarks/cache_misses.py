"""Simulated cache misses per macro step of the HST co-simulation (beta = 80 deg) beside the FE floor's (issue 14):
why the same FE steps run slower inside the co-simulation than in the floor's loop.

    python benchmarks/cache_misses.py [--dist dist] [--steps 50 150] [--floor-steps 100 300]

valgrind's cachegrind runs each program on a model of this machine's per-core caches (the L1 instruction and data
caches and the L2, read from /sys, simulated as cachegrind's first and last level) and counts the misses, a
function of the program alone, like the instruction counts of ``count_instructions.py``. Per macro step (setup
cancelled by differencing two run lengths): the co-simulation through the FMUs (``thermoflutter run``), and the
floor, 2 x (thermal step + beam step) in process (``fe_floor.floor_models``, as the other benchmarks). Then the L2
data misses of the FE kernels themselves (OpenBLAS's matrix-vector kernels, scipy's CSR product) in both: equal
counts mean the FE data is no colder in the co-simulation, and its slowdown comes from elsewhere. A run takes a few
minutes; the processes run two at a time. Branch prediction, which cachegrind does not model, is not in it.
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from built_systems import built_system
from counted_runs import cosim_command, counting_environments

FLOOR = """
import sys
from fe_floor import floor_models
th, z, beam, loads = floor_models()
for _ in range(int(sys.argv[1])):
    th.step(0.1, z, z)
    beam.step(0.1, loads)
"""
EVENTS = ("Ir", "I1mr", "D1mr", "DLmr", "ILmr", "DLmw")
#: the FE kernels whose L2 data misses are compared (function names in cachegrind's output)
FE_KERNELS = ("dgemv_kernel", "csr_matvec", "ddot_kernel")
# a row of cg_annotate: one count per event (a zero has no percentage), then file:function
_COUNT = r"(-?[\d,]+)(?:\s+\(\s*-?[\d.]+%\))?\s+"
_ROW = re.compile(r"^\s*" + _COUNT * len(EVENTS) + r"(.*)$")


def cache_config(level: int, default: int) -> str:
    """cachegrind's ``size,associativity,line`` of this CPU's cache index ``level`` (sysfs), else a default."""
    base = Path(f"/sys/devices/system/cpu/cpu0/cache/index{level}")
    try:
        size = int((base / "size").read_text().strip().rstrip("K")) * 1024
        ways = int((base / "ways_of_associativity").read_text())
        line = int((base / "coherency_line_size").read_text())
        return f"{size},{ways},{line}"
    except (OSError, ValueError):
        return f"{default},8,64"


def cachegrind(cmd: list[str], out: Path, env: dict[str, str]) -> Path:
    """Run ``cmd`` under cachegrind with the cache model of this machine; the profile goes to ``out``."""
    caches = [f"--D1={cache_config(0, 32768)}", f"--I1={cache_config(1, 32768)}", f"--LL={cache_config(2, 524288)}"]
    full = ["valgrind", "--tool=cachegrind", "--cache-sim=yes", *caches, f"--cachegrind-out-file={out}", *cmd]
    proc = subprocess.run(full, capture_output=True, text=True, env=env, check=False)
    if proc.returncode:
        raise SystemExit(f"{' '.join(cmd[:3])} ... failed under cachegrind: {proc.stderr.strip()[-600:]}")
    return out


def events(a: Path, b: Path) -> tuple[dict[str, int], collections.Counter[str]]:
    """The totals of b - a, and each FE kernel's L2 data read misses (cg_diff, cg_annotate)."""
    diff = a.with_suffix(".diff")
    with open(diff, "w") as f:
        subprocess.run(["cg_diff", str(a), str(b)], stdout=f, check=True, stderr=subprocess.DEVNULL)
    text = subprocess.run(
        ["cg_annotate", f"--show={','.join(EVENTS)}", "--sort=DLmr", "--threshold=0.01", str(diff)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    totals: dict[str, int] = {}
    kernels: collections.Counter[str] = collections.Counter()
    for line in text.splitlines():
        m = _ROW.match(line)
        if not m:
            continue
        values = [int(x.replace(",", "")) for x in m.groups()[:-1]]
        name = m.group(len(EVENTS) + 1)
        if "PROGRAM TOTALS" in name:
            totals = dict(zip(EVENTS, values, strict=True))
        for kernel in FE_KERNELS:
            if kernel in name.rsplit(":", 1)[-1]:
                kernels[kernel] += values[EVENTS.index("DLmr")]
    if not totals:
        raise SystemExit("cg_annotate printed no PROGRAM TOTALS (its format?)")
    return totals, kernels


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--steps", type=int, nargs=2, default=(50, 150), help="macro steps of the two co-simulations")
    ap.add_argument("--floor-steps", type=int, nargs=2, default=(100, 300), help="passes of the two floor runs")
    args = ap.parse_args()
    if not all(shutil.which(t) for t in ("valgrind", "cg_diff", "cg_annotate")):
        raise SystemExit("needs valgrind with cg_diff and cg_annotate (Debian: apt install valgrind)")
    ssp = built_system(args.dist)
    env, floor_env = counting_environments()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)

        def cosim(n: int) -> Path:
            return cachegrind(cosim_command(ssp, n, work / f"c{n}.csv"), work / f"cosim{n}.out", env)

        script = work / "floor.py"  # a file: a -c program's newlines would break the profile's "cmd:" line
        script.write_text(FLOOR)

        def floor(n: int) -> Path:
            return cachegrind([sys.executable, str(script), str(n)], work / f"floor{n}.out", floor_env)

        with ThreadPoolExecutor(max_workers=2) as pool:
            c1, c2 = (pool.submit(cosim, n) for n in args.steps)
            f1, f2 = (pool.submit(floor, n) for n in args.floor_steps)
            co, co_kernels = events(c1.result(), c2.result())
            fl, fl_kernels = events(f1.result(), f2.result())
    n_co = args.steps[1] - args.steps[0]
    n_fl = (args.floor_steps[1] - args.floor_steps[0]) / 2.0  # two passes per macro step
    print("HST, beta = 80 deg, Gauss-Seidel + IQN-ILS (2.00 passes per step); floor: 2 x (thermal + beam step)")
    print(f"cache model: L1d {cache_config(0, 32768)}, L1i {cache_config(1, 32768)}, L2 {cache_config(2, 524288)}")
    print("(size in bytes, ways, line); per macro step, cachegrind\n")
    rows = (
        ("instructions", "Ir"),
        ("L1 instruction misses", "I1mr"),
        ("L1 data read misses", "D1mr"),
        ("L2 instruction misses", "ILmr"),
        ("L2 data read misses", "DLmr"),
        ("L2 data write misses", "DLmw"),
    )
    print(f"{'':40}{'co-sim':>12}{'floor':>12}{'ratio':>8}")
    for label, key in rows:
        a, b = co[key] / n_co, fl[key] / n_fl
        print(f"{label:40}{a:>12,.0f}{b:>12,.0f}{a / b:>8.2f}")
    print("\nL2 data read misses of the FE kernels, per macro step:")
    for kernel in FE_KERNELS:
        a, b = co_kernels[kernel] / n_co, fl_kernels[kernel] / n_fl
        print(f"  {kernel:38}{a:>12,.0f}{b:>12,.0f}{a / b if b else float('nan'):>8.2f}")


if __name__ == "__main__":
    main()
