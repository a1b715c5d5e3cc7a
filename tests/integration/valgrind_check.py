"""Running a host process under valgrind's memcheck and collecting its invalid memory accesses.

The suppressions in ``tests/valgrind.supp`` remove one documented false positive of glibc's dynamic loader;
every other ``Invalid read``/``Invalid write`` counts.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

SUPPRESSIONS = Path(__file__).resolve().parents[1] / "valgrind.supp"


def valgrind_or_skip() -> str:
    vg = shutil.which("valgrind")
    if vg is None:
        pytest.skip(
            "valgrind is not installed (apt-get install valgrind): cannot check the process for invalid memory accesses"
        )
    return vg


# valgrind runs one thread at a time: OpenBLAS's worker threads, which spin while they wait for each other,
# slow any threaded BLAS call by orders of magnitude (the beam's initialization no longer makes large ones since
# its modes come from a subspace iteration with banded solves; one thread keeps the check independent of that)
SINGLE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def run_under_valgrind(cmd: list[str], log: Path, env: dict[str, str], **kwargs) -> subprocess.CompletedProcess:
    """``cmd`` under memcheck with one BLAS thread, the log in ``log``."""
    vg = valgrind_or_skip()
    return subprocess.run(
        [vg, "--error-exitcode=0", f"--suppressions={SUPPRESSIONS}", f"--log-file={log}", *cmd],
        capture_output=True,
        text=True,
        timeout=900,
        env={**env, **SINGLE_THREAD},
        **kwargs,
    )


def invalid_accesses(log: Path) -> list[str]:
    """valgrind's ``Invalid read``/``Invalid write`` reports, each with its first 12 lines (the stack)."""
    lines = log.read_text().splitlines()
    return [
        "\n".join(lines[i : i + 12])
        for i, line in enumerate(lines)
        if "Invalid read" in line or "Invalid write" in line
    ]
