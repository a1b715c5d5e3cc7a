"""The optional extras of the command line: ``[plot]`` (matplotlib), ``[sweep]`` (dask, threadpoolctl) and
``[progress]`` (tqdm). A command that needs a missing one says so before it starts; progress bars are
simply left out without tqdm."""

from __future__ import annotations

import importlib.util
import sys
from typing import Any

from thermoflutter.io.system import InputError

__all__ = ["EXTRAS", "progress_bar", "require_extra"]

EXTRAS = {"plot": ("matplotlib",), "sweep": ("dask", "distributed", "threadpoolctl"), "progress": ("tqdm",)}


def require_extra(extra: str, *modules: str) -> None:
    """:class:`InputError` naming the extra to install when one of its modules (default: all of them) is
    missing."""
    missing = [m for m in (modules or EXTRAS[extra]) if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(
            f"this needs {', '.join(missing)}, which is not installed: pip install 'thermoflutter[{extra}]' (or [all])"
        )


class _NoBar:
    """What :func:`progress_bar` returns without tqdm: it counts and shows nothing."""

    def __init__(self, iterable: Any = None) -> None:
        self._iterable = iterable

    def __iter__(self) -> Any:
        return iter(self._iterable or ())

    def update(self, n: int = 1) -> None:
        """Nothing to show."""

    def close(self) -> None:
        """Nothing to close."""


def progress_bar(
    iterable: Any = None, *, total: int | None = None, unit: str = "it", enabled: bool | None = None, min_total: int = 0
) -> Any:
    """A tqdm bar on stderr when tqdm is installed and the bar is wanted: ``enabled`` True/False, or None for
    "in a terminal, and for at least ``min_total`` items"; otherwise one that shows nothing."""
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar(iterable)
    disable = (not sys.stderr.isatty()) if enabled is None else not enabled
    if enabled is None and total is not None and total < min_total:
        disable = True
    return tqdm(iterable, total=total, unit=unit, disable=disable, file=sys.stderr, dynamic_ncols=True)
