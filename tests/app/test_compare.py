"""The Fig. 7/9 comparison's oscillation measures on signals with a known answer."""

from __future__ import annotations

import numpy as np
import pytest

from thermoflutter.analysis.signals import dominant_period, measured_growth_rate, oscillation_amplitude


@pytest.mark.parametrize("period", [5.263, 9.091, 16.48])
def test_period_and_amplitude_of_an_oscillation_about_a_drifting_path(period: float) -> None:
    """A 0.4 cm oscillation on a quasi-static path that drifts and saturates (like the heating transient):
    the spectral peak gives the period to 0.5 %, and the moving mean over that period leaves the amplitude
    to 1 %. A window of another boom's period would not (it is what the demo did for the graphite-epoxy
    booms with the HST period)."""
    t = np.arange(0.0, 600.0, 0.1)
    path = -4.5e-2 * (1.0 - np.exp(-t / 40.0))
    v = path + 4e-3 * np.sin(2 * np.pi * t / period)
    found = dominant_period(t, v)
    assert abs(found - period) <= 5e-3 * period
    assert oscillation_amplitude(t, v, 300.0, 400.0, found) == pytest.approx(4e-3, rel=1e-2)
    if period > 9:
        assert abs(oscillation_amplitude(t, v, 300.0, 400.0, 5.263) - 4e-3) > 0.2 * 4e-3


@pytest.mark.parametrize("period, growth", [(5.263, 6.8e-4), (2.0, 5e-3), (16.48, -2e-3)])
def test_measured_growth_rate_uses_the_record_s_own_period(period: float, growth: float) -> None:
    """An oscillation e^(g t) sin(2 pi t / P) on a saturating quasi-static path, 300 s at 0.1 s (what a
    ``sweep --mode cosim`` point records): the growth rate comes back for the HST period and for others (a
    sweep over L or over sections changes it; the sweep used to assume 1/0.19 s). Each amplitude is the
    maximum of a window whose end is known only to within half a period, so the rate, a log ratio over the
    windows' distance D = stop - P - t1, is good to P / (2 D): 0.6 % at P = 2 s, 5 % at 16.5 s."""
    t = np.arange(0.0, 300.0 + 1e-9, 0.1)
    v = -4.5e-2 * (1.0 - np.exp(-t / 40.0)) + 4e-3 * np.exp(growth * t) * np.sin(2 * np.pi * t / period)
    g, found = measured_growth_rate(t, v)
    assert abs(found - period) <= 5e-3 * period
    distance = t[-1] - found - min(0.4 * t[-1], t[-1] - 3 * found)
    assert g == pytest.approx(growth, rel=found / (2 * distance))


def test_measured_growth_rate_refuses_a_record_too_short_for_its_period() -> None:
    t = np.arange(0.0, 50.0, 0.1)
    with pytest.raises(ValueError, match="fewer than 6 periods"):
        measured_growth_rate(t, np.sin(2 * np.pi * t / 16.0) + 1e-3 * t)


def test_the_compare_command_refuses_what_it_cannot_compare(tmp_path) -> None:  # noqa: ANN001
    """Missing files, a CSV without structure.tip_V, one label: a usage error naming the file or option (they
    were tracebacks); the default title names the two runs, not the HST case of the demo."""
    import subprocess
    import sys

    import numpy as np

    def cli(*args: str) -> subprocess.CompletedProcess:
        cmd = [sys.executable, "-m", "thermoflutter.app.compare", *args, "--out", str(tmp_path / "c.png")]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120)

    good = tmp_path / "good.csv"
    t = np.arange(0.0, 200.0, 0.1)
    rows = "\n".join(f"{float(x)!r},{float(1e-3 * np.sin(2 * np.pi * x / 5.27))!r}" for x in t)
    good.write_text("time [s],structure.tip_V [m]\n" + rows + "\n")
    other = tmp_path / "other.csv"
    other.write_text("time [s],thermal.T_max [K]\n0.0,290.0\n0.1,290.1\n")
    for args, message in (
        ((str(tmp_path / "missing.csv"), str(good)), "missing.csv: no such file"),
        ((str(good), str(other)), "other.csv: not a results CSV with a structure.tip_V column"),
        ((str(good), str(good), "--labels", "a"), "--labels 'a': two different labels"),
    ):
        p = cli(*args)
        assert p.returncode == 2 and message in p.stderr and "Traceback" not in p.stderr, p.stderr
    p = cli(str(good), str(good), "--labels", "one,two")
    assert p.returncode == 0, p.stderr
    import re

    # 1 mm of amplitude, to the 1 % of a moving mean whose window is a whole number of samples (as above)
    amplitude = re.search(r"one: oscillation amplitude about the quasi-static path ([\d.]+) cm", p.stdout)
    assert amplitude and float(amplitude.group(1)) == pytest.approx(0.1, rel=1e-2)
    assert (tmp_path / "c.png").stat().st_size > 1000
