"""The pointing-jitter measures (thermoflutter.analysis.signals) and the jitter figure of a spacecraft run
(thermoflutter.app.plotting.plot_jitter): a known attitude history must come out with its amplitude, frequency
and units."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from thermoflutter.analysis.signals import ARCSEC_PER_RAD, amplitude_spectrum, jitter


def test_amplitude_spectrum_gives_a_sinusoid_its_amplitude() -> None:
    """A 0.19 Hz sinusoid of 0.3 arcsec on a bin (whole number of periods) plus an offset: the peak is at 0.19 Hz
    with amplitude 0.3 arcsec to the Hann window's exactness on a bin (1e-12); the offset is removed."""
    t = np.arange(0.0, 1000.0, 0.2)  # 190 periods
    theta = 5.0 / ARCSEC_PER_RAD + 0.3 / ARCSEC_PER_RAD * np.sin(2 * np.pi * 0.19 * t)
    f, amp = amplitude_spectrum(t, theta)
    k = int(np.argmax(amp))
    assert f[k] == pytest.approx(0.19, abs=1e-12)
    assert amp[k] * ARCSEC_PER_RAD == pytest.approx(0.3, rel=1e-12)
    assert amp[0] * ARCSEC_PER_RAD < 1e-9


def test_amplitude_spectrum_refuses_an_uneven_record() -> None:
    t = np.concatenate([np.arange(0.0, 10.0, 0.1), np.arange(10.0, 20.0, 0.2)])
    with pytest.raises(ValueError, match="not uniformly sampled"):
        amplitude_spectrum(t, np.sin(t))


def test_jitter_removes_the_slow_attitude() -> None:
    """A slow attitude swing (period 1000 s) plus a 0.19 Hz jitter: about a 20 s moving mean, the jitter is the fast
    part times 1 - sinc, the moving mean's response at 0.19 Hz (sinc = sin(pi f W) / (pi f W) = -0.049 for
    W = 20 s: 3.8 periods), within 1 % (the slow swing's curvature over 20 s leaves 0.3 % of the jitter)."""
    t = np.arange(0.0, 2000.0, 0.1)
    slow = 2.0 * np.sin(2 * np.pi * t / 1000.0)
    fast = 0.25 * np.sin(2 * np.pi * 0.19 * t)
    tj, jv = jitter(t, slow + fast, 20.0)
    x = math.pi * 0.19 * 20.0
    assert 0.5 * (jv.max() - jv.min()) == pytest.approx(0.25 * (1.0 - math.sin(x) / x), rel=0.01)


def _write_run(path: Path, t: np.ndarray, theta: np.ndarray) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time [s]", "structure.tip_V [m]", "bus.attitude_V [rad]", "bus.attitude_W [rad]"])
        for row in zip(t, 0.1 * np.sin(t), theta, np.zeros_like(t), strict=True):
            w.writerow([repr(float(x)) for x in row])


def test_jitter_figure_draws_the_attitude_in_arcsec_and_its_spectrum(tmp_path: Path, monkeypatch) -> None:
    """The figure of a synthetic run (a 0.19 Hz attitude oscillation of 0.4 arcsec): three panels with labelled
    axes and units; the attitude panel's line is the attitude in arcsec; the spectrum's peak is at 0.19 Hz with
    0.4 arcsec; the boom and control frequencies are marked where given."""
    pytest.importorskip("matplotlib")
    from thermoflutter.app import plotting

    t = np.arange(0.0, 600.0, 0.2)
    theta = 0.4 / ARCSEC_PER_RAD * np.sin(2 * np.pi * 0.19 * t)
    run_csv = tmp_path / "run.csv"
    _write_run(run_csv, t, theta)
    figures = []
    real_save = plotting.save_figure
    monkeypatch.setattr(plotting, "save_figure", lambda fig, out: figures.append(fig) or real_save(fig, out))
    out = plotting.plot_jitter(run_csv, tmp_path / "jitter.png", boom_hz=0.19, control_hz=0.032)
    assert out is not None and out.stat().st_size > 10_000
    (fig,) = figures
    time_ax, jitter_ax, spec_ax = fig.axes
    for ax in (time_ax, jitter_ax, spec_ax):
        assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel()  # a unit on every axis
    assert "arcsec" in time_ax.get_ylabel() and "arcsec" in spec_ax.get_ylabel() and "Hz" in spec_ax.get_xlabel()
    attitude = time_ax.lines[0].get_ydata()
    assert np.max(np.abs(attitude)) == pytest.approx(0.4, rel=1e-3)
    assert "(s)" in time_ax.get_xlabel() and time_ax.lines[0].get_xdata()[-1] == pytest.approx(599.8)  # 10 min: s
    f, amp = spec_ax.lines[0].get_xdata(), spec_ax.lines[0].get_ydata()
    k = int(np.argmax(amp))
    assert f[k] == pytest.approx(0.19, abs=1.0 / 600.0)
    assert amp[k] == pytest.approx(0.4, rel=0.2)  # 0.19 Hz is not on a bin of 600 s: the window's scalloping
    marks = [line.get_xdata()[0] for line in spec_ax.lines[1:]]
    assert sorted(marks) == pytest.approx([0.032, 0.19])
    assert spec_ax.get_xscale() == "log" and spec_ax.get_yscale() == "log"
    assert not math.isnan(float(np.max(amp)))


def test_no_jitter_figure_without_a_bus(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from thermoflutter.app.plotting import plot_jitter

    path = tmp_path / "boom.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time [s]", "structure.tip_V [m]"])
        for k in range(50):
            w.writerow([0.1 * k, 0.0])
    assert plot_jitter(path, tmp_path / "jitter.png") is None
