"""Benchmark (issue 14): the results CSV's text, a block at once through orjson (thermoflutter.io.csv_text) against
``repr`` value by value, side by side in one run on the rows of real runs.

    python benchmarks/bench_csv_text.py [--dist dist] [--rows 2000] [--block 200]

Runs the HST system (beta = 80 deg) for ``--rows`` steps with the default outputs and with every output
(``--record all``), then formats the recorded rows in blocks of ``--block`` rows (about what the CSV writer keeps
between two writes at 1 ms per step) both ways, best of five, and checks that the text is the same, byte for byte.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from built_systems import built_system

from thermoflutter import simulate
from thermoflutter.io.csv_text import repr_rows_text, rows_text


def best_seconds(fmt: Callable[[np.ndarray], bytes], blocks: list[np.ndarray], repeats: int = 5) -> float:
    """The best of ``repeats`` times to format every block with ``fmt``."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for b in blocks:
            fmt(b)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--rows", type=int, default=2000)
    ap.add_argument("--block", type=int, default=200)
    args = ap.parse_args()
    ssp = str(built_system(args.dist))
    print(f"HST, beta = 80 deg, {args.rows} rows formatted in blocks of {args.block}")
    print(f"{'outputs':>10} {'columns':>8} {'repr [us/row]':>14} {'block [us/row]':>15} {'ratio':>6}  same text")
    for record in ("default", "all"):
        res = simulate(ssp, 0.1 * args.rows, 0.1, parameters={"thermal.beta": "80deg"}, record=record)
        rows = np.column_stack([res.time, res.values])
        blocks = [rows[i : i + args.block] for i in range(0, len(rows), args.block)]
        t_repr = best_seconds(repr_rows_text, blocks) / len(rows)
        t_block = best_seconds(rows_text, blocks) / len(rows)
        same = all(rows_text(b) == repr_rows_text(b) for b in blocks)
        print(
            f"{record:>10} {rows.shape[1]:>8} {t_repr * 1e6:>14.1f} {t_block * 1e6:>15.1f} "
            f"{t_repr / t_block:>6.1f}  {'yes' if same else 'NO'}"
        )


if __name__ == "__main__":
    main()
