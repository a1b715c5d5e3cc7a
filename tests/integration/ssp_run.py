"""Run an SSP system from dist/ through thermoflutter.app.runner and insist that it completes."""

from __future__ import annotations

from pathlib import Path

from thermoflutter.app.runner import RunOptions, run
from thermoflutter.io.system import prepare


def run_ssp(dist: Path, ssp: str, out: Path, sets: list[str], **kw) -> dict:  # noqa: ANN003
    prepared = prepare(dist / ssp, sets)
    try:
        res = run(prepared, RunOptions(progress=False, **kw), out)
    finally:
        prepared.close()
    assert res.ok, res.summary.get("message")
    return res.summary
