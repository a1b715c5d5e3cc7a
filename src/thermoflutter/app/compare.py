"""``python -m thermoflutter.app.compare COUPLED.csv UNCOUPLED.csv --out FIG.png``: the Fig. 7 comparison
of a coupled and an uncoupled run, with the oscillation amplitude about the quasi-static path."""

from __future__ import annotations

import argparse
from pathlib import Path

from thermoflutter.analysis.signals import dominant_period, oscillation_amplitude
from thermoflutter.app.plotting import column, plot_comparison, read_csv


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("coupled")
    p.add_argument("uncoupled")
    p.add_argument("--out", required=True)
    p.add_argument("--labels", default="coupled,uncoupled", help="legend labels of the two runs")
    p.add_argument(
        "--period",
        type=float,
        default=None,
        help="first bending period [s], the moving-mean window (default: each run's dominant period, "
        "from its spectrum)",
    )
    p.add_argument(
        "--title",
        default=r"HST boom, $\beta = 80^\circ$, $\zeta = 0$: coupled vs uncoupled (cf. Ko & Kim Fig. 7)",
        help="figure title (matplotlib mathtext allowed)",
    )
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
            name = label.replace("$", "")  # a legend label's mathtext, as text
            print(
                f"{name}: oscillation amplitude about the quasi-static path {a1 * 100:.4f} cm (120-150 s), "
                f"{a2 * 100:.4f} cm (the last 40 s); period {periods[label]:.3f} s"
            )
    print(f"figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
