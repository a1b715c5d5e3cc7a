"""Run an SSP system from dist/ with thermoflutter.simulate and insist that it completes."""

from __future__ import annotations

from pathlib import Path

from thermoflutter import SimulationResult, simulate
from thermoflutter.app.observers import CsvWriter


def run_ssp(dist: Path, ssp: str, out: Path | None, sets: list[str], **kw) -> SimulationResult:
    """``sets``: ``--set`` items (``thermal.beta=80deg``); ``out``: also write the results CSV there."""
    parameters = dict(item.split("=", 1) for item in sets)
    observers = [*([CsvWriter(out)] if out is not None else []), *kw.pop("observers", [])]
    result = simulate(
        dist / ssp,
        kw.pop("stop"),
        kw.pop("step"),
        parameters=parameters,
        observers=observers,
        raise_on_failure=False,
        **kw,
    )
    assert result.ok, result.summary.get("message")
    return result
