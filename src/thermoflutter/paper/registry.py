"""The paper's tables and figures as items that ``thermoflutter paper`` regenerates.

Each item computes its data from the models (FE solvers, the one-mode and two-mode stability analyses, or
co-simulations of the ``dist/`` systems through the FMUs), draws its PNG, and returns an
:class:`ItemResult`: the plotted data, a status (how it compares with the paper: ``reproduced``,
``trend only``, ``reconstructed``, ``not reproducible``) and a one-line verdict with the numbers behind it.
:func:`write_item` writes ``<name>.json`` (data, status, verdict, files) and, for tables, ``<name>.md``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

STATUSES = ("reproduced", "trend only", "reconstructed", "not reproducible")


class PaperError(RuntimeError):
    """An item cannot be generated (a missing system, a failed run); the message says what to do."""


@dataclass
class Context:
    """Where an item reads its systems (``dist``) and writes its files (``out``); ``quick`` shortens the
    co-simulations (a smoke run: the verdicts are computed the same way, on shorter records)."""

    out: Path
    dist: Path
    quick: bool = False
    progress: bool | None = False  # None: a bar in a terminal
    skipped: list[str] = field(default_factory=list)

    def ssp(self, name: str) -> Path:
        path = self.dist / name
        if not path.is_file():
            raise PaperError(f"{path} does not exist: run `thermoflutter build` first (or give --dist)")
        return path

    def duration(self, full: float, quick: float) -> float:
        return quick if self.quick else full

    def file(self, name: str) -> Path:
        self.out.mkdir(parents=True, exist_ok=True)
        return self.out / name

    def png(self, name: str) -> Path | None:
        """Where to draw a figure, or None without matplotlib (the ``[plot]`` extra): the item then computes
        and writes its data and verdict, and notes the skipped figure."""
        if not plots_available():
            self.skipped.append(name)
            return None
        return self.file(name)


def plots_available() -> bool:
    """True when matplotlib (the ``[plot]`` extra) is importable."""
    import importlib.util

    return importlib.util.find_spec("matplotlib") is not None


@dataclass
class ItemResult:
    data: dict[str, Any]
    status: str
    verdict: str
    files: list[Path | None] = field(default_factory=list)  # None: a figure skipped (no matplotlib)
    markdown: str | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status = {self.status!r}: one of {', '.join(STATUSES)}")
        self.files = [f for f in self.files if f is not None]


@dataclass(frozen=True)
class Item:
    name: str
    caption: str  # the paper's caption
    make: Callable[[Context], ItemResult]
    long: bool = False  # runs co-simulations (tens of seconds)


def _jsonable(x: Any) -> Any:
    """numpy arrays and scalars to lists and floats; non-finite floats to strings (JSON has no inf/nan)."""
    import numpy as np

    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.generic):
        return _jsonable(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, Path):
        return str(x)
    return x


def write_item(item: Item, ctx: Context) -> dict[str, Any]:
    """Generate one item and write its files; returns the summary (name, status, verdict, files, seconds)."""
    t0 = time.perf_counter()
    result = item.make(ctx)
    files = list(result.files)
    if result.markdown is not None:
        md = ctx.file(f"{item.name}.md")
        md.write_text(result.markdown, encoding="utf-8")
        files.append(md)
    summary = {
        "name": item.name,
        "caption": item.caption,
        "status": result.status,
        "verdict": result.verdict,
        "files": [str(f) for f in files] + [str(ctx.out / f"{item.name}.json")],
        "seconds": round(time.perf_counter() - t0, 2),
    }
    if ctx.skipped:
        summary["figures_skipped"] = f"{', '.join(ctx.skipped)}: install matplotlib (pip install 'thermoflutter[plot]')"
    payload = {**summary, "data": _jsonable(result.data)}
    ctx.file(f"{item.name}.json").write_text(json.dumps(payload, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return summary
