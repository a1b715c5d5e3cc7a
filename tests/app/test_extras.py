"""The optional extras: a command that needs a missing one stops before any work with the extra named; progress
bars are left out without tqdm. (The FMUs and `thermoflutter run/build/validate/paper --json` were run
by hand in a venv with the core dependencies only.)"""

from __future__ import annotations

import sys

import pytest

from thermoflutter.app.cli import main
from thermoflutter.app.extras import progress_bar, require_extra
from thermoflutter.io.system import InputError


def test_a_missing_module_names_the_extra_to_install() -> None:
    with pytest.raises(
        InputError,
        match=r"no_such_module_xyz, which is not installed: pip install "
        r"'thermoflutter\[plot\]'",
    ):
        require_extra("plot", "no_such_module_xyz")
    require_extra("plot")  # installed in the test environment: no error


def test_without_tqdm_the_progress_bar_shows_nothing_and_iterates(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm now raises ImportError
    bar = progress_bar([1, 2, 3], total=3, enabled=True)
    assert list(bar) == [1, 2, 3]
    bar.update(1)
    bar.close()


def test_a_plot_without_matplotlib_is_bad_input_before_any_work(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))
    rc = main(["run", "does-not-exist.ssp", "--stop", "1", "--step", "0.1", "--plot"])
    assert rc == 2 and "pip install 'thermoflutter[plot]'" in capsys.readouterr().err
