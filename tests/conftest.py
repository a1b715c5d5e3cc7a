"""Shared fixtures: the FMUs and SSPs are built once per test session into a temporary dist/.

The test process ends with ``os._exit`` after pytest has reported (and after the Python ``atexit`` handlers,
which remove the FMU extraction folders): the C-level teardown of the many pythonfmu instances a test
session loads into one process (pythonfmu's static destructors, scipy's bundled libgfortran closing its
units) aborts with heap corruption in a few percent of sessions *after* every test has passed
(docs/hosts.md, README "Known pythonfmu 0.7 defects"). Skipping that teardown keeps the exit status the
tests earned (including pytest's 5 for "no tests collected"). Set THERMOFLUTTER_NORMAL_EXIT=1 to see it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

_EXIT_STATUS: dict[str, int] = {}


@pytest.fixture(scope="session")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from thermoflutter.build import build_all

    out = tmp_path_factory.mktemp("dist")
    build_all(out, log=lambda m: None)
    return out


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    _EXIT_STATUS["status"] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config: pytest.Config) -> None:
    if "status" not in _EXIT_STATUS or os.environ.get("THERMOFLUTTER_NORMAL_EXIT") == "1":
        return
    module = sys.modules.get("cosim_master.fmpy_component")
    if module is not None:
        module.end_process(_EXIT_STATUS["status"])  # no return when an FMU was loaded
