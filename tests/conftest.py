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


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--all",
        action="store_true",
        default=False,
        help="run the tests marked slow at full length (without it, CI's default, in a reduced form)",
    )


@pytest.fixture
def full_length(request: pytest.FixtureRequest) -> bool:
    """True with ``--all`` (``scripts/test.sh --all``): a slow test runs its full-length simulation; otherwise
    its reduced form, with the tolerance its shorter span allows."""
    return bool(request.config.getoption("--all"))
