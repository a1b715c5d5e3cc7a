"""Signal analysis of recorded runs: the oscillation about the quasi-static path, its dominant period, its
amplitude and its growth rate (the measured thermal-flutter growth of Ko & Kim Figs. 7 and 9). numpy only; the
one place for these measures (the comparison plots, the sweeps, the tests and the examples use them)."""

from __future__ import annotations

import math

import numpy as np


def oscillation_about_mean(t: np.ndarray, v: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(times, v minus its moving average over one ``period``): the oscillation about the quasi-static path,
    without the points closer than half a window to either end of the record."""
    dt = t[1] - t[0]
    w = max(1, int(round(period / dt)))
    mean = np.convolve(v, np.ones(w) / w, mode="same")
    sel = (t >= t[0] + 0.5 * w * dt) & (t <= t[-1] - 0.5 * w * dt)
    return t[sel], (v - mean)[sel]


def dominant_period(t: np.ndarray, v: np.ndarray) -> float:
    """Period (s) of the strongest oscillation in the second half of the record: the peak of its spectrum
    after removing a linear trend (zero-padded 16x, so the peak is located to well under a percent)."""
    half = t >= t[0] + 0.5 * (t[-1] - t[0])
    tt, vv = t[half], v[half]
    vv = vv - np.polyval(np.polyfit(tt, vv, 1), tt)
    dt = tt[1] - tt[0]
    n = 16 * len(vv)
    spectrum = np.abs(np.fft.rfft(vv, n))
    freq = np.fft.rfftfreq(n, dt)
    lowest = 2.0 / (tt[-1] - tt[0])  # at least two cycles in the half record
    k = np.flatnonzero(freq >= lowest)
    return float(1.0 / freq[k[np.argmax(spectrum[k])]])


def oscillation_amplitude(t: np.ndarray, v: np.ndarray, t0: float, t1: float, period: float) -> float:
    """Half the peak-to-peak deviation of v from its moving average (one structural period wide) in
    [t0, t1]; points closer than half a window to either end of the record are left out."""
    t_osc, dev = oscillation_about_mean(t, v, period)
    dev = dev[(t_osc >= t0) & (t_osc <= t1)]
    if dev.size == 0:
        raise ValueError(
            f"no samples of the oscillation in [{t0:g}, {t1:g}] s: the record {t[0]:g}-{t[-1]:g} s with a "
            f"{period:g} s window keeps only {t_osc[0] if t_osc.size else math.nan:g}-"
            f"{t_osc[-1] if t_osc.size else math.nan:g} s"
        )
    return 0.5 * float(dev.max() - dev.min())


def measured_growth_rate(t: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """``(growth rate [1/s], period [s])`` of the oscillation about the quasi-static path of v(t): the
    record's own dominant period (:func:`dominant_period`, not one boom's), and the
    logarithmic growth of the oscillation amplitude between a window ending at 40 % of the record and the
    last two periods. A record shorter than 6 periods cannot give a rate: ValueError."""
    span = float(t[-1] - t[0])
    period = dominant_period(t, v)
    if not (np.isfinite(period) and 6 * period <= span):
        raise ValueError(
            f"the record of {span:g} s holds fewer than 6 periods of its oscillation "
            f"({period:g} s): too short to measure a growth rate"
        )
    stop = float(t[-1])
    t1 = min(t[0] + 0.4 * span, stop - 3 * period)
    a1 = oscillation_amplitude(t, v, t1 - 2 * period, t1, period)
    a2 = oscillation_amplitude(t, v, stop - 3 * period, stop - period, period)
    if not (a1 > 0 and a2 > 0):
        return float("nan"), period
    return float(np.log(a2 / a1) / ((stop - 2 * period) - (t1 - period))), period


#: arcseconds per radian (pointing jitter is quoted in arcsec)
ARCSEC_PER_RAD = 180.0 / np.pi * 3600.0


def amplitude_spectrum(t: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(frequency [Hz], amplitude [units of v]) of a uniformly sampled record: the one-sided FFT of v minus its
    mean under a Hann window, scaled so that a sinusoid of amplitude A on a bin shows as A (the window's coherent
    gain, 1/2, divided out). The frequency resolution is 1 / (record length)."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    if t.size < 8:
        raise ValueError(f"a spectrum needs at least 8 samples, got {t.size}")
    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("the record is not uniformly sampled (the output interval changed?)")
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(v.size) / v.size)  # periodic Hann: exact on a bin
    spectrum = np.fft.rfft((v - v.mean()) * window)
    amplitude = 2.0 * np.abs(spectrum) / window.sum()
    return np.fft.rfftfreq(v.size, dt), amplitude


def jitter(t: np.ndarray, attitude: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(times, attitude minus its moving average over ``period`` s): the pointing jitter above 1/period, the part
    of the attitude an attitude controller of that bandwidth does not follow (:func:`oscillation_about_mean`)."""
    return oscillation_about_mean(t, attitude, period)
