"""An FMU facade class instantiated and initialized in the test's own process (no FMU, no loader): the tests of
fmu_support.FacadeBase's paths through the thermal, structural and bus FMUs' classes."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


def initialized(folder: str, module: str, cls: str, resources: Path, **parameters: Any) -> Any:
    """The class ``cls`` of fmus/<folder>/<module>.py, set up at t = 0 with ``parameters`` set in initialization
    mode, initialized."""
    sys.path[:0] = [str(ROOT / "fmus" / folder), str(ROOT / "fmus" / "common")]
    try:
        slave = getattr(importlib.import_module(module), cls)(instance_name=folder, resources=str(resources))
    finally:
        del sys.path[:2]
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    for name, value in parameters.items():
        setattr(slave, name, value)
    slave.exit_initialization_mode()
    return slave
