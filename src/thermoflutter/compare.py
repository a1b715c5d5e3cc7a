"""``python -m thermoflutter.compare COUPLED.csv UNCOUPLED.csv --out FIG.png``: the Fig. 7 comparison
of a coupled and an uncoupled run, with the oscillation amplitude about the quasi-static path."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .plotting import column, dominant_period, oscillation_about_mean, plot_comparison, read_csv


def oscillation_amplitude(t: np.ndarray, v: np.ndarray, t0: float, t1: float, period: float) -> float:
    """Half the peak-to-peak deviation of v from its moving average (one structural period wide) in
    [t0, t1]; points closer than half a window to either end of the record are left out."""
    t_osc, dev = oscillation_about_mean(t, v, period)
    dev = dev[(t_osc >= t0) & (t_osc <= t1)]
    return 0.5 * float(dev.max() - dev.min())


def measured_growth_rate(t: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """``(growth rate [1/s], period [s])`` of the oscillation about the quasi-static path of v(t): the
    record's own dominant period (:func:`~thermoflutter.plotting.dominant_period`, not one boom's), and the
    logarithmic growth of the oscillation amplitude between a window ending at 40 % of the record and the
    last two periods. A record shorter than 6 periods cannot give a rate: ValueError."""
    span = float(t[-1] - t[0])
    period = dominant_period(t, v)
    if not (np.isfinite(period) and 6 * period <= span):
        raise ValueError(f"the record of {span:g} s holds fewer than 6 periods of its oscillation "
                         f"({period:g} s): too short to measure a growth rate")
    stop = float(t[-1])
    t1 = min(t[0] + 0.4 * span, stop - 3 * period)
    a1 = oscillation_amplitude(t, v, t1 - 2 * period, t1, period)
    a2 = oscillation_amplitude(t, v, stop - 3 * period, stop - period, period)
    if not (a1 > 0 and a2 > 0):
        return float("nan"), period
    return float(np.log(a2 / a1) / ((stop - 2 * period) - (t1 - period))), period


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("coupled")
    p.add_argument("uncoupled")
    p.add_argument("--out", required=True)
    p.add_argument("--labels", default="coupled,uncoupled", help="legend labels of the two runs")
    p.add_argument("--period", type=float, default=None,
                   help="first bending period [s], the moving-mean window (default: each run's dominant period, "
                        "from its spectrum)")
    p.add_argument("--title", default="HST boom, beta = 80 deg, zeta = 0: coupled vs uncoupled (cf. Ko & Kim Fig. 7)")
    args = p.parse_args(argv)
    labels = args.labels.split(",")
    runs = {labels[0]: Path(args.coupled), labels[1]: Path(args.uncoupled)}
    records = {label: read_csv(path) for label, path in runs.items()}
    periods = {}
    for label, (head, data) in records.items():
        t, v = data[:, 0], column(head, data, "structure.tip_V")
        periods[label] = args.period or dominant_period(t, v)
    plot_comparison(runs, Path(args.out), args.title, periods=periods)
    for label, (head, data) in records.items():
        t, v = data[:, 0], column(head, data, "structure.tip_V")
        if t[-1] > 150:
            a1 = oscillation_amplitude(t, v, 120, 150, periods[label])
            a2 = oscillation_amplitude(t, v, t[-1] - 40, t[-1], periods[label])
            print(f"{label}: oscillation amplitude about the quasi-static path {a1 * 100:.4f} cm (120-150 s), "
                  f"{a2 * 100:.4f} cm (the last 40 s); period {periods[label]:.3f} s")
    print(f"figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
