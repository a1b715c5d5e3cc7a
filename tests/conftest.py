"""Shared fixtures: the FMUs and SSPs are built once per test session into a temporary dist/."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from thermoflutter.app.build import build_all

    out = tmp_path_factory.mktemp("dist")
    build_all(out, log=lambda m: None)
    return out
