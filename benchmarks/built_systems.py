"""The benchmarks' systems: a ``.ssp`` of ``dist``, built first (the FMUs and every system) when it is not there."""

from __future__ import annotations

from pathlib import Path

from thermoflutter.app.build import build_all


def built_system(dist: Path | str, name: str = "hst_coupled.ssp") -> Path:
    """``dist/name``, after building ``dist`` if that system is missing."""
    ssp = Path(dist) / name
    if not ssp.exists():
        build_all(Path(dist), log=lambda m: None)
    return ssp
