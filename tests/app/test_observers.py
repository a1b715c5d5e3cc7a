"""The CSV files of a run are written in blocks of whole rows (thermoflutter.app.observers): a row reaches the
file at most FLUSH_INTERVAL_S of wall time after it was written, every row on disk is complete, and closing the log
(the end of a run, an error, Ctrl-C) writes the rest."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from thermoflutter.app.observers import FLUSH_INTERVAL_S, CsvWriter, RunStart


def _rows_on_disk(path: Path) -> int:
    text = path.read_bytes().decode()
    assert text == "" or text.endswith("\n"), "a partial row reached the file"
    return max(0, text.count("\n") - 1)  # without the header


def test_rows_reach_the_file_within_the_flush_interval_and_whole(tmp_path: Path) -> None:
    path = tmp_path / "r.csv"
    writer = CsvWriter(path)
    writer.start(RunStart([("c", "x"), ("c", "y")], ["time [s]", "c.x [m]", "c.y [m]"], ["m", "m"], None))
    assert path.read_text() == "time [s],c.x [m],c.y [m]\n"  # the header at once
    written: list[float] = []  # the monotonic time at which each row was handed over
    end = time.monotonic() + 4 * FLUSH_INTERVAL_S
    k = 0
    waited = 0  # rows that were still in memory right after their sample() call
    while time.monotonic() < end:
        writer.sample(0.1 * k, np.array([np.pi * k, -1.0 / (k + 1)]))
        written.append(time.monotonic())
        k += 1
        # the flush is decided in sample() on the same clock: every row older than the interval is on disk
        due = sum(1 for w in written if w <= written[-1] - FLUSH_INTERVAL_S)
        on_disk = _rows_on_disk(path)
        assert on_disk >= due
        waited += on_disk < k
        time.sleep(0.002)
    assert waited > k // 2  # most rows wait for their block (one write per block, not per row)
    writer.close()
    assert _rows_on_disk(path) == k == writer.rows
    last = path.read_text().splitlines()[-1].split(",")
    assert float(last[1]) == np.pi * (k - 1) and float(last[2]) == -1.0 / k  # repr: the same doubles back


def test_a_row_of_the_wrong_length_is_refused(tmp_path: Path) -> None:
    """(One value would otherwise broadcast into every column.)"""
    writer = CsvWriter(tmp_path / "r.csv")
    writer.start(RunStart([("c", "x"), ("c", "y")], ["time [s]", "c.x [m]", "c.y [m]"], ["m", "m"], None))
    for values in ([7.0], [1.0, 2.0, 3.0]):
        with pytest.raises(ValueError, match="recorded variables"):
            writer.sample(0.0, np.array(values))
    writer.sample(0.0, np.array([1.0, 2.0]))
    writer.close()
    assert (tmp_path / "r.csv").read_text().splitlines()[1:] == ["0.0,1.0,2.0"]
