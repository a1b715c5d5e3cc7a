"""Coupling passes per macro step for none / constant / Aitken / IQN-ILS on the HST case and the strong-coupling
case, through the FMUs, with the deviation from the monolithic solution (the table of docs/coupling.md).

    python benchmarks/bench_coupling_table.py [--dist dist] [--hst-stop 100] [--strong-stop 400]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from built_systems import built_system

from thermoflutter import simulate

CASES = {  # name -> (ssp, --set, macro step [s])
    "HST, beta = 80 deg, h = 0.1 s": ("hst_coupled.ssp", ["thermal.beta=80deg"], 0.1),
    "strong coupling, h = 50 s": ("strong_coupling.ssp", [], 50.0),
}
SCHEMES = {
    "none": {"acceleration": "none"},
    "none, max 150": {"acceleration": "none", "max_iterations": 150},
    "constant 0.5": {"acceleration": "constant", "relaxation": 0.5},
    "aitken": {"acceleration": "aitken"},
    "iqn-ils": {"acceleration": "iqn-ils"},
}


def _run(dist: Path, ssp: str, sets: list[str], **kw) -> tuple[dict, np.ndarray]:
    """The run's summary with its total wall time, and its tip deflection history."""
    t0 = time.perf_counter()
    r = simulate(dist / ssp, parameters=dict(s.split("=", 1) for s in sets), raise_on_failure=False, **kw)
    return {**r.summary, "total_s": time.perf_counter() - t0, "ok": r.ok, "error": r.error}, r["structure.tip_V"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--hst-stop", type=float, default=100.0)
    ap.add_argument("--strong-stop", type=float, default=400.0)
    args = ap.parse_args()
    dist = built_system(args.dist, "strong_coupling.ssp").parent
    print(f"{'case':<32}{'acceleration':<14}{'passes/step':>12}{'max':>6}{'wall [s]':>10}{'max|dV|/peak vs mono':>22}")
    for case, (ssp, sets, h) in CASES.items():
        stop = args.hst_stop if ssp.startswith("hst") else args.strong_stop
        _, ref = _run(dist, ssp, sets, stop=stop, step=h, coupling="monolithic")
        for name, kw in SCHEMES.items():
            s, tip = _run(dist, ssp, sets, stop=stop, step=h, **kw)
            if not s["ok"]:
                print(f"{case:<32}{name:<14}{'failed: ' + s['error'][:60]}")
                continue
            dev = float(np.max(np.abs(tip - ref)) / np.max(np.abs(ref)))
            print(
                f"{case:<32}{name:<14}{s['iterations_per_step']:>12.2f}{s['iterations_max']:>6}"
                f"{s['total_s']:>10.2f}{dev:>22.2e}"
            )


if __name__ == "__main__":
    main()
