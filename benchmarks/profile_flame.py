"""A statistical profile of the HST co-simulation (beta = 80 deg) with py-spy: a flame graph of the whole run and the
time of its macro steps by function, in microseconds per step (issue 14).

    python benchmarks/profile_flame.py [--dist dist] [--stop 300] [--rate 1000] [--svg cosim_flamegraph.svg]

py-spy samples the running process from outside (no instrumentation: unlike cProfile it does not inflate the
Python-heavy layers), so the shares are the shares of the unprofiled run. Needs ``pip install py-spy`` (the
``bench`` extra). The table counts only the samples inside the run's stepping loop (``TimeControl.run``) and scales
them to the run's own measured time per step.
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
from pathlib import Path

from built_systems import built_system

RUN = """
import json, sys
from thermoflutter import simulate
from thermoflutter.app.runner import SETUP_ROW
r = simulate(sys.argv[1], float(sys.argv[2]), 0.1, parameters={"thermal.beta": "80deg"})
t = r.summary["timing"]
setup = t[SETUP_ROW]["s"]
print(json.dumps({"steps": r.summary["macro_steps"], "step_s": r.summary["wall_time_s"] - setup}))
"""
_FRAME = re.compile(r"(.*) \((.*?):\d+\)")


def frame_name(frame: str) -> str:
    m = _FRAME.match(frame)
    return f"{m.group(1)} ({'/'.join(m.group(2).split('/')[-2:])})" if m else frame


def step_table(
    raw: Path, root: str = "TimeControl.run"
) -> tuple[int, collections.Counter[str], collections.Counter[str]]:
    """Samples inside ``root``, and per function its inclusive and own samples (py-spy's raw, collapsed stacks)."""
    inclusive: collections.Counter[str] = collections.Counter()
    own: collections.Counter[str] = collections.Counter()
    total = 0
    for line in raw.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        names = [frame_name(f) for f in stack.split(";")]
        starts = [i for i, n in enumerate(names) if n.startswith(root)]
        if not starts:
            continue
        names = names[starts[-1] :]
        n = int(count)
        total += n
        own[names[-1]] += n
        for name in set(names):
            inclusive[name] += n
    return total, inclusive, own


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--stop", type=float, default=300.0)
    ap.add_argument("--rate", type=int, default=1000)
    ap.add_argument("--svg", default="cosim_flamegraph.svg")
    ap.add_argument("--rows", type=int, default=30)
    args = ap.parse_args()
    spy = shutil.which("py-spy") or str(Path(sys.executable).with_name("py-spy"))
    if not Path(spy).exists():
        raise SystemExit("py-spy is not installed: pip install py-spy (or the project's [bench] extra)")
    ssp, stop = str(built_system(args.dist)), str(args.stop)
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "run.py"
        script.write_text(RUN)
        base = [spy, "record", "-r", str(args.rate), "--nonblocking"]
        subprocess.run(
            [*base, "-f", "flamegraph", "-o", args.svg, "--", sys.executable, str(script), ssp, stop],
            check=True,
            capture_output=True,
        )
        raw = Path(tmp) / "raw.txt"
        out = subprocess.run(
            [*base, "-f", "raw", "-o", str(raw), "--", sys.executable, str(script), ssp, stop],
            check=True,
            capture_output=True,
            text=True,
        )
        run = json.loads(next(line for line in out.stdout.splitlines() if line.startswith("{")))
        total, inclusive, own = step_table(raw)
    us_per_sample = 1e6 * run["step_s"] / run["steps"] / total
    print(
        f"HST, beta = 80 deg, {args.stop:g} s: {run['steps']} steps, {1e3 * run['step_s'] / run['steps']:.3f} ms "
        f"per step (this run); {total} samples in the stepping loop; flame graph of the whole run: {args.svg}\n"
    )
    print(f"{'us/step':>8} {'share':>6}  function (inclusive: with what it calls)")
    for name, n in inclusive.most_common(args.rows):
        print(f"{n * us_per_sample:>8.1f} {n / total:>6.1%}  {name}")
    print(f"\n{'us/step':>8} {'share':>6}  function (own time)")
    for name, n in own.most_common(args.rows // 2):
        print(f"{n * us_per_sample:>8.1f} {n / total:>6.1%}  {name}")


if __name__ == "__main__":
    main()
