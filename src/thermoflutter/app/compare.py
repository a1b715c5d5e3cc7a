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
        default=None,
        help="figure title (matplotlib mathtext allowed; default: the two labels and the files' names)",
    )
    args = p.parse_args(argv)
    labels = [x.strip() for x in args.labels.split(",")]
    if len(labels) != 2 or not all(labels) or labels[0] == labels[1]:
        p.error(f"--labels {args.labels!r}: two different labels, separated by a comma")
    runs = {labels[0]: Path(args.coupled), labels[1]: Path(args.uncoupled)}
    records = {}
    for label, path in runs.items():
        try:
            records[label] = read_csv(path)
        except FileNotFoundError:
            p.error(f"{path}: no such file")
        except (ValueError, IndexError) as exc:
            p.error(f"{path}: not a results CSV ({exc})")
        head, data = records[label]
        if column(head, data, "structure.tip_V") is None or len(data) < 2:
            p.error(f"{path}: not a results CSV with a structure.tip_V column and two rows or more")
    title = args.title or (
        f"{labels[0]} ({runs[labels[0]].name}) vs {labels[1]} ({runs[labels[1]].name}): tip deflection"
    )
    periods = {}
    for label, (head, data) in records.items():
        t, v = data[:, 0], column(head, data, "structure.tip_V")
        periods[label] = args.period or dominant_period(t, v)
    plot_comparison(runs, Path(args.out), title, periods=periods)
    for label, (head, data) in records.items():
        t, v = data[:, 0], column(head, data, "structure.tip_V")
        if t[-1] > 150:
            name = label.replace("$", "")  # a legend label's mathtext, as text
            try:
                a1 = oscillation_amplitude(t, v, 120, 150, periods[label])
                a2 = oscillation_amplitude(t, v, t[-1] - 40, t[-1], periods[label])
            except ValueError as exc:
                print(f"{name}: no oscillation amplitude: {exc}")
                continue
            print(
                f"{name}: oscillation amplitude about the quasi-static path {a1 * 100:.4f} cm (120-150 s), "
                f"{a2 * 100:.4f} cm (the last 40 s); period {periods[label]:.3f} s"
            )
    print(f"figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
