"""The CSV files of a run are written in blocks of whole rows (thermoflutter.app.observers): a row reaches the
file at most FLUSH_INTERVAL_S of wall time after it was written, also when no row follows (the flush thread),
every row on disk is complete, and closing the log (the end of a run, an error, Ctrl-C) writes the rest."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from cosim_master import StepRecord
from thermoflutter.app.observers import FLUSH_INTERVAL_S, CsvWriter, IterationLog, RunStart, StepLog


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


def _start_writer(path: Path) -> CsvWriter:
    writer = CsvWriter(path)
    writer.start(RunStart([("c", "x")], ["time [s]", "c.x [m]"], ["m"], None))
    return writer


def test_a_row_reaches_the_file_when_no_more_rows_come(tmp_path: Path) -> None:
    """A run that stalls after a row (a long step) still has it on disk FLUSH_INTERVAL_S later: the flush thread
    writes rows that wait, not only the next row's arrival. Also the per-step and per-pass logs."""
    path = tmp_path / "r.csv"
    writer = _start_writer(path)
    writer.sample(0.1, np.array([2.5]))
    handed_over = time.monotonic()
    assert _rows_on_disk(path) == 0  # in memory: written together with later rows, if they come in time
    step_log, iteration_log = StepLog(tmp_path / "steps.csv"), IterationLog(tmp_path / "iterations.csv")
    record = StepRecord(0, 0.1, 0.1, 2, True, residuals=[{"f": 1e-3}, {"f": 1e-9}], pass_times_s=[1e-3, 1e-3])
    for log in (step_log, iteration_log):
        log.step(record, {"thermal": 1e-3})
    time.sleep(max(0.0, handed_over + FLUSH_INTERVAL_S - time.monotonic()))
    assert path.read_text() == "time [s],c.x [m]\n0.1,2.5\n"
    assert _rows_on_disk(tmp_path / "steps.csv") == 1
    assert (tmp_path / "iterations.csv").read_text().count("\n") == 3  # the header and the two passes
    for log in (writer, step_log, iteration_log):
        log.close()


def test_the_flush_thread_ends_when_no_log_is_open(tmp_path: Path) -> None:
    """No thread is left behind in a notebook's process once its runs' logs are closed."""
    writer = _start_writer(tmp_path / "r.csv")
    assert any(t.name == "thermoflutter-csv-flush" for t in threading.enumerate())
    writer.close()
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline and any(t.name == "thermoflutter-csv-flush" for t in threading.enumerate()):
        time.sleep(0.01)
    assert not any(t.name == "thermoflutter-csv-flush" for t in threading.enumerate())
    _start_writer(tmp_path / "s.csv").close()  # and a new log starts it again


def test_a_failed_background_write_is_raised_in_the_run(tmp_path: Path) -> None:
    """A disk that refuses the flush thread's write stops the run at its next row, with the OS's error."""

    class FullDisk:
        def write(self, data: object) -> int:
            raise OSError(28, "No space left on device")

        def close(self) -> None:
            pass

    writer = _start_writer(tmp_path / "r.csv")
    disk, writer._file = writer._file, FullDisk()  # type: ignore[assignment]
    writer.sample(0.1, np.array([1.0]))
    time.sleep(FLUSH_INTERVAL_S)  # the flush thread tries, and keeps the error
    with pytest.raises(OSError, match="No space left"):
        writer.sample(0.2, np.array([2.0]))
    with pytest.raises(OSError, match="No space left"):  # the last row cannot be written either
        writer.close()
    assert disk is not None
    disk.close()


def test_a_run_killed_while_it_stalls_leaves_its_rows(tmp_path: Path) -> None:
    """SIGKILL FLUSH_INTERVAL_S after the last rows of a process that then hands over nothing (a long step): the
    rows are in the file, complete."""
    path = tmp_path / "r.csv"
    script = (
        "import sys, time, numpy as np\n"
        "from thermoflutter.app.observers import CsvWriter, RunStart\n"
        "w = CsvWriter(sys.argv[1])\n"
        "w.start(RunStart([('c', 'x')], ['time [s]', 'c.x [m]'], ['m'], None))\n"
        "for k in range(3):\n"
        "    w.sample(0.1 * k, np.array([float(k)]))\n"
        "print('ready', flush=True)\n"
        "time.sleep(60)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script, str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(FLUSH_INTERVAL_S)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert path.read_text() == "time [s],c.x [m]\n0.0,0.0\n0.1,1.0\n0.2,2.0\n"


class _RefusingFile:
    """A file whose writes raise ``error`` (a full disk, a file closed under the log)."""

    def __init__(self, error: Exception) -> None:
        self.error = error

    def write(self, data: object) -> int:
        raise self.error

    def close(self) -> None:
        pass


@pytest.mark.parametrize("error", [OSError(28, "No space left on device"), ValueError("write to closed file")])
def test_a_background_failure_after_the_last_row_is_raised_at_close(
    tmp_path: Path, error: Exception, capfd: pytest.CaptureFixture[str]
) -> None:
    """Also when the disk has recovered by then, and for any exception: the thread never dies of it (nothing on
    stderr) and still serves the next log."""
    path = tmp_path / "r.csv"
    writer = _start_writer(path)
    disk, writer._file = writer._file, _RefusingFile(error)  # type: ignore[assignment]
    writer.sample(0.1, np.array([1.0]))
    time.sleep(FLUSH_INTERVAL_S)  # the thread's write fails and is kept
    writer._file = disk  # the disk recovers: close writes nothing new, and says what was lost
    with pytest.raises(type(error), match=str(error.args[-1])):
        writer.close()
    assert "Exception in thread" not in capfd.readouterr().err
    nxt = _start_writer(tmp_path / "s.csv")
    nxt.sample(0.1, np.array([2.0]))
    time.sleep(FLUSH_INTERVAL_S)
    assert _rows_on_disk(tmp_path / "s.csv") == 1
    nxt.close()


def test_a_log_dropped_without_close_leaves_the_flush_thread(tmp_path: Path) -> None:
    """The thread holds no reference to a log while it sleeps: a log that is dropped is collected (its file
    closed) and the thread ends."""
    import gc
    import weakref

    writer = _start_writer(tmp_path / "r.csv")
    writer.sample(0.1, np.array([1.0]))
    time.sleep(FLUSH_INTERVAL_S)  # the thread has written it and sleeps
    ref = weakref.ref(writer)
    del writer
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline and (ref() is not None or _flush_thread_running()):
        gc.collect()
        time.sleep(0.05)
    assert ref() is None and not _flush_thread_running()


def _flush_thread_running() -> bool:
    return any(t.name == "thermoflutter-csv-flush" for t in threading.enumerate())
