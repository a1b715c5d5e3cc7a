"""Instructions per macro step (issue 14), counted by valgrind's callgrind: the co-simulation through the FMUs beside
the in-process FE floor of the same passes, and what the difference is made of, in one run.

    python benchmarks/count_instructions.py [--dist dist] [--steps 50 150] [--floor-steps 50 250]

Wall-clock ratios on a shared machine move with its load (bench_overhead.py has measured 2.2x to 4x for the same
code within a day). An instruction count does not: callgrind counts what the CPU is asked to execute, the same for
the same binary, inputs and environment whatever else the machine does. It separates the two parts of the
co-simulation's excess over the floor:

* the extra instructions (master, facades, pythonfmu, ctypes, the CSV), counted here;
* the lower instructions-per-cycle of interleaved code (the two models, the Python layers between them and the
  CSV share the caches and the branch predictors, where the floor's hot loop has them to itself), which is the
  rest of the wall-clock ratio.

Method (setup cancels in differences):

* co-simulation: ``thermoflutter run`` of the HST boom at beta = 80 deg (Gauss–Seidel with IQN-ILS, rtol 1e-8,
  h = 0.1 s) to two stop times; instructions per step = (I_2 - I_1) / (n_2 - n_1), passes per step likewise from
  the runs' JSON summaries;
* the same two passes in process with nothing between the models (fe_floor.coupled_in_process_per_step: states
  saved and restored, the loads and slopes exchanged, no FMI, master or CSV), the least a co-simulation must do;
* floor: ``thermal_fe.ThermalModel.step`` and ``beam_fe.BeamModel.step`` in process, as in fe_floor.py (the same
  models and inputs), each for two numbers of steps; the floor per macro step is the passes times the sum;
* the excess by kind, from each function's own count (``callgrind_annotate``), per macro step.

All four run with one BLAS thread (see main). A run takes a few minutes (callgrind runs programs some 50 times
slower); the processes run two at a time.
"""

from __future__ import annotations

import argparse
import collections
import json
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
from fe_floor import coupled_in_process_per_step, floor_models
n, which = int(sys.argv[1]), sys.argv[2]
if which == "coupled":
    coupled_in_process_per_step(n)  # 20 + 3 n macro steps
else:
    th, z, beam, loads = floor_models()
    for _ in range(n):
        if which == "thermal":
            th.step(0.1, z, z)
        else:
            beam.step(0.1, loads)
"""

#: kinds of work by a function's own count: (kind, library substrings, function-name pattern); first match wins
KINDS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    (
        "float -> text (CSV rows: repr of each value)",
        ("libpython",),
        r"dtoa|quorem|^diff$|multadd|Balloc|Bfree|"
        r"lshift|pow5mult|mult$|i2b|cmp$|double_to_string|format_float_short|float_repr",
    ),
    ("Python interpreter and objects", ("libpython",), r""),
    ("numpy (ufuncs, array creation, indexing)", ("_multiarray_umath", "_umath_linalg"), r""),
    ("BLAS / LAPACK (OpenBLAS, its threads)", ("openblas", "_flapack", "_fblas"), r""),
    ("scipy.sparse kernels", ("_sparsetools",), r""),
    ("libm (pow of T^4)", ("libm", "?"), r"pow|exp|log|sin|cos|hypot|sqrt"),
    ("libc (memcpy, memset, malloc)", ("libc.so",), r""),
    ("ctypes / libffi (FMI calls)", ("libffi", "_ctypes"), r""),
    ("pythonfmu and our loader", ("pythonfmu", "Thermoflutter"), r""),
)
_LINE = re.compile(r"\s*([\d,]+) \([ \d.]+%\)\s+(.*?)(?: \[(.*)\])?$")


def callgrind(cmd: list[str], out: Path, env: dict[str, str] | None = None) -> Path:
    """Run ``cmd`` under callgrind, writing its profile to ``out``."""
    full = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *cmd]
    proc = subprocess.run(full, capture_output=True, text=True, env=env, check=False)
    if proc.returncode:
        raise SystemExit(f"{' '.join(cmd[:3])} ... failed under callgrind: {proc.stderr.strip()[-600:]}")
    (out.parent / f"{out.name}.stdout").write_text(proc.stdout)
    return out


def own_counts(profile: Path) -> tuple[int, collections.Counter[tuple[str, str]]]:
    """The total and each (function, library)'s own instruction count of a callgrind profile."""
    text = subprocess.run(
        ["callgrind_annotate", "--threshold=100", str(profile)], capture_output=True, text=True, check=True
    ).stdout
    counts: collections.Counter[tuple[str, str]] = collections.Counter()
    total = 0
    for line in text.splitlines():
        m = _LINE.match(line)
        if not m:
            continue
        n = int(m.group(1).replace(",", ""))
        if "PROGRAM TOTALS" in line:
            total = n
            continue
        function = m.group(2).rsplit(":", 1)[-1].split("'")[0]
        counts[(function, Path(m.group(3) or "?").name)] += n
    return total, counts


def kind_of(function: str, library: str) -> str:
    for kind, libraries, pattern in KINDS:
        if any(lib in library for lib in libraries) and (not pattern or re.search(pattern, function)):
            return kind
    return "other"


def per_unit(a: Path, b: Path, units: float) -> tuple[float, collections.Counter[str]]:
    """(instructions, and by kind) per unit between two profiles that differ by ``units`` steps."""
    ta, ca = own_counts(a)
    tb, cb = own_counts(b)
    kinds: collections.Counter[str] = collections.Counter()
    for key in set(ca) | set(cb):
        kinds[kind_of(*key)] += (cb[key] - ca[key]) / units
    return (tb - ta) / units, kinds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--steps", type=int, nargs=2, default=(50, 150), help="macro steps of the two co-simulations")
    ap.add_argument("--floor-steps", type=int, nargs=2, default=(50, 250), help="steps of the two floor runs")
    ap.add_argument("--coupled-steps", type=int, nargs=2, default=(20, 80), help="blocks of the in-process runs")
    args = ap.parse_args()
    if not (shutil.which("valgrind") and shutil.which("callgrind_annotate")):
        raise SystemExit("needs valgrind and callgrind_annotate (Debian: apt install valgrind)")
    ssp = built_system(args.dist)
    env, floor_env = counting_environments()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)

        def cosim(n: int) -> tuple[Path, dict]:
            cmd = [*cosim_command(ssp, n, work / f"c{n}.csv"), "--json"]
            prof = callgrind(cmd, work / f"cosim{n}.cg", env)
            text = (work / f"cosim{n}.cg.stdout").read_text()
            return prof, json.loads(text[text.index("{") :])

        def floor(n: int, which: str) -> Path:
            return callgrind([sys.executable, "-c", FLOOR, str(n), which], work / f"{which}{n}.cg", floor_env)

        with ThreadPoolExecutor(max_workers=2) as pool:
            jobs = [pool.submit(cosim, n) for n in args.steps]
            fjobs = {(w, n): pool.submit(floor, n, w) for w in ("thermal", "beam") for n in args.floor_steps}
            cjobs = [pool.submit(floor, n, "coupled") for n in args.coupled_steps]
            (p1, s1), (p2, s2) = (j.result() for j in jobs)
            fl = {k: j.result() for k, j in fjobs.items()}
            c1, c2 = (j.result() for j in cjobs)
        steps = s2["macro_steps"] - s1["macro_steps"]
        passes = (s2["iterations_total"] - s1["iterations_total"]) / steps
        cs_total, cs_kinds = per_unit(p1, p2, steps)
        dn = args.floor_steps[1] - args.floor_steps[0]
        th_total, th_kinds = per_unit(fl[("thermal", args.floor_steps[0])], fl[("thermal", args.floor_steps[1])], dn)
        bm_total, bm_kinds = per_unit(fl[("beam", args.floor_steps[0])], fl[("beam", args.floor_steps[1])], dn)
        cp_total, _ = per_unit(c1, c2, 3 * (args.coupled_steps[1] - args.coupled_steps[0]))
    floor_total = passes * (th_total + bm_total)
    for name, total, kinds in (("co-simulation", cs_total, cs_kinds), ("thermal", th_total, th_kinds)):
        if abs(sum(kinds.values()) - total) > 0.01 * abs(total):  # the own counts must add up to the total
            raise SystemExit(f"{name}: the own counts do not add up to the total (callgrind_annotate's format?)")
    print(f"HST boom, beta = 80 deg, Gauss-Seidel + IQN-ILS, rtol 1e-8, h = 0.1 s ({passes:.2f} passes per step)")
    print("instructions counted by callgrind (independent of the machine's load)\n")
    print(f"{'thermal step (ThermalModel.step)':<52}{th_total / 1e6:9.3f} M")
    print(f"{'beam step (BeamModel.step)':<52}{bm_total / 1e6:9.3f} M")
    print(f"{'FE floor per macro step (passes x both)':<52}{floor_total / 1e6:9.3f} M")
    cp_ratio = cp_total / floor_total
    print(f"{'two-pass Gauss-Seidel in process, nothing between':<52}{cp_total / 1e6:9.3f} M  (ratio {cp_ratio:.2f})")
    print(f"{'co-simulation per macro step, through the FMUs':<52}{cs_total / 1e6:9.3f} M")
    print(f"{'ratio (instructions)':<52}{cs_total / floor_total:9.2f}")
    print("\nwhere the co-simulation's instructions go, beside the floor's (M per macro step):")
    print(f"  {'kind':<50}{'co-sim':>9}{'floor':>9}{'excess':>9}")
    for kind in [k for k, _l, _p in KINDS] + ["other"]:
        fk = passes * (th_kinds[kind] + bm_kinds[kind])
        row = (cs_kinds[kind], fk, cs_kinds[kind] - fk)
        print(f"  {kind:<50}" + "".join(f"{round(x / 1e6, 3) + 0.0:9.3f}" for x in row))


if __name__ == "__main__":
    main()
