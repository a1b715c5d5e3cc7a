"""What the valgrind benchmarks (count_instructions.py, cache_misses.py) run, in one place: the co-simulation's
command for n macro steps, and the environment that makes a count a function of the program alone."""

from __future__ import annotations

import os
import sys
from pathlib import Path

TF = str(Path(sys.executable).with_name("thermoflutter"))
ROOT = Path(__file__).resolve().parents[1]


def cosim_command(ssp: Path, steps: int, csv: Path) -> list[str]:
    """``thermoflutter run`` of the HST boom at beta = 80 deg (Gauss-Seidel with IQN-ILS, rtol 1e-8) for ``steps``
    macro steps of 0.1 s."""
    return [TF, "run", str(ssp), "--stop", f"{steps * 0.1:g}", "--step", "0.1", "--rtol", "1e-8"] + [
        "--set",
        "thermal.beta=80deg",
        "--out",
        str(csv),
    ]


def counting_environments() -> tuple[dict[str, str], dict[str, str]]:
    """(the co-simulation's, the in-process floor's) environments: one BLAS thread (OpenBLAS's worker threads spin
    while they wait, and valgrind counts their spinning, which depends on timing) and a fixed string hash seed, so
    that a count is a function of the program alone; the floor's also finds the FE packages and fe_floor.py."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONHASHSEED": "0"}
    floor = dict(env)
    floor["PYTHONPATH"] = os.pathsep.join(str(ROOT / p) for p in ("fmus/thermal", "fmus/structure", "benchmarks"))
    return env, floor
