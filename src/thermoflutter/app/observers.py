"""Observers of a run: what a run produces besides its summary goes to observers, which the run calls at its
start, for every recorded row, for every macro step of the co-simulation and at its end.

* :class:`ArrayRecorder`: the recorded rows in memory (numpy arrays; :func:`thermoflutter.simulate`);
* :class:`CsvWriter`: the results CSV (``time [s]``, then ``component.variable [unit]``), written in blocks of
  whole rows, so that a run that is killed leaves every row handed over more than :data:`FLUSH_INTERVAL_S` of
  wall time before the kill, also when the run stalled after it (a long step), complete;
* :class:`IterationLog`: one row per coupling pass (residual of every fed-back field, pass wall time);
* :class:`StepLog`: one row per macro step (step size, passes, sub-steps, rejected attempts, error estimate,
  IQN-ILS columns, wall time and each component's doStep time).

The logs are written progressively, like preCICE's convergence and iteration logs.
"""

from __future__ import annotations

import csv
import io
import math
import os
import threading
import time
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from cosim_master import StepRecord
from thermoflutter.io.csv_text import rows_text

__all__ = [
    "BLOCK_VALUES",
    "FLUSH_INTERVAL_S",
    "OBSERVER_HOOKS",
    "ArrayRecorder",
    "CouplingHistory",
    "CsvWriter",
    "IterationLog",
    "RunObserver",
    "RunStart",
    "StepLog",
]

#: the longest wall time a written row waits in memory before it reaches its CSV file: a run killed even by SIGKILL
#: leaves every row written up to this long before the kill (whole rows, unless the kill lands inside a write:
#: see _CsvLog)
FLUSH_INTERVAL_S = 0.25
#: the age of its oldest waiting row at which a log is written by the run's thread (at the next row), and by the
#: flush thread when no row comes, as fractions of FLUSH_INTERVAL_S; the rest of the interval (0.1 s) is the
#: flush thread's time to wake and to get the GIL
_RUN_FLUSH_AGE = 0.5
_THREAD_FLUSH_AGE = 0.6
#: the most values the results CSV keeps in memory before they go to the file (512 kB of doubles)
BLOCK_VALUES = 65536


@dataclass(frozen=True)
class RunStart:
    """What an observer learns when a run starts: the recorded variables, their column names in the CSV
    (``component.variable [unit]``) and the number of macro steps (None for adaptive steps)."""

    variables: list[tuple[str, str]]
    columns: list[str]
    units: list[str]
    steps: int | None


class RunObserver:
    """Base of the observers: every hook does nothing."""

    def start(self, run: RunStart) -> None:
        """The run starts (before the first row)."""

    def sample(self, t: float, values: np.ndarray) -> None:
        """A recorded row: the time and the recorded variables' values (the array is reused: copy it)."""

    def step(self, record: StepRecord, do_step_times: dict[str, float]) -> None:
        """A macro step of the co-simulation is accepted (its record and each component's doStep time)."""

    def close(self) -> None:
        """The run ends, completed or not (also after an error)."""


#: the hooks a run calls on its observers (any object with these methods is one)
OBSERVER_HOOKS = tuple(name for name, hook in vars(RunObserver).items() if callable(hook) and name[0] != "_")


class ArrayRecorder(RunObserver):
    """The recorded rows in memory, in arrays that grow by doubling (no per-row allocation)."""

    def __init__(self, capacity: int = 1024) -> None:
        self._time = np.empty(capacity)
        self._values = np.empty((capacity, 0))
        self.rows = 0
        self.variables: list[tuple[str, str]] = []
        self.units: list[str] = []

    def start(self, run: RunStart) -> None:
        capacity = max(len(self._time), (run.steps or 0) + 2)
        self._time = np.empty(capacity)
        self._values = np.empty((capacity, len(run.variables)))
        self.variables, self.units, self.rows = list(run.variables), list(run.units), 0

    def sample(self, t: float, values: np.ndarray) -> None:
        if self.rows == len(self._time):
            self._time = np.concatenate([self._time, np.empty_like(self._time)])
            self._values = np.concatenate([self._values, np.empty_like(self._values)])
        self._time[self.rows] = t
        self._values[self.rows] = values
        self.rows += 1

    @property
    def time(self) -> np.ndarray:
        """The times of the recorded rows [s]."""
        return self._time[: self.rows]

    @property
    def values(self) -> np.ndarray:
        """The recorded values, one row per time, one column per variable."""
        return self._values[: self.rows]


class CouplingHistory(RunObserver):
    """The co-simulation's macro steps in memory, for the coupling-history plot: the time at the end of each step,
    its size, its coupling passes (of every attempt), its final residual (the largest relative fixed-point residual
    of the fed-back fields in its last pass; 0 when nothing is fed back) and whether it converged."""

    def __init__(self) -> None:
        self._rows: list[tuple[float, float, int, float, bool]] = []

    def step(self, record: StepRecord, do_step_times: dict[str, float]) -> None:
        final = max(record.residuals[-1].values(), default=0.0) if record.residuals else 0.0
        self._rows.append((record.time, record.h, record.iterations, final, bool(record.converged)))

    def _column(self, k: int, dtype: Any = float) -> np.ndarray:
        return np.array([r[k] for r in self._rows], dtype=dtype)

    @property
    def time(self) -> np.ndarray:
        """The end of each step [s]."""
        return self._column(0)

    @property
    def h(self) -> np.ndarray:
        """The step sizes [s]."""
        return self._column(1)

    @property
    def passes(self) -> np.ndarray:
        """The coupling passes of each step."""
        return self._column(2, int)

    @property
    def residual(self) -> np.ndarray:
        """The final relative residual of each step [1]."""
        return self._column(3)

    @property
    def converged(self) -> np.ndarray:
        return self._column(4, bool)


class _FlushThread:
    """The one daemon thread of a process that sends an open log's waiting rows to its file when the run hands
    over no more rows (a long step, a stalled component). It sleeps until the oldest waiting row of any log
    reaches ``_THREAD_FLUSH_AGE`` of :data:`FLUSH_INTERVAL_S` and writes that log if its rows still wait; with
    nothing waiting it sleeps until a log's first waiting row wakes it. In a steady run the run's thread writes
    first (at ``_RUN_FLUSH_AGE``), so this thread wakes about once per block. It ends when no log is open and
    starts again with the next; a forked child starts its own."""

    IDLE_S = 1.0  # the longest sleep with nothing waiting (a log dropped without close is noticed then)
    RETRY_S = 0.01  # a log that the run's thread held at the deadline is looked at again this soon

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._logs: weakref.WeakSet[_CsvLog] = weakref.WeakSet()
        self._thread: threading.Thread | None = None
        self._wake = threading.Event()
        self._deadline = math.inf  # when the thread wakes next (inf: when it is woken); a row due earlier wakes it

    def watch(self, log: _CsvLog) -> None:
        with self._lock:
            self._logs.add(log)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="thermoflutter-csv-flush", daemon=True)
                self._thread.start()

    def forget(self, log: _CsvLog) -> None:
        with self._lock:
            self._logs.discard(log)
        self._wake.set()

    def rows_waiting(self, since: float) -> None:
        """A log's first row since its last write, handed over at ``since``: wake the thread if it would sleep past
        the row's due time. (Called after the log has noted ``since``, while the thread sets its deadline before
        it scans the logs: one of the two sees the other's change, so the row is never missed.)"""
        if since + _THREAD_FLUSH_AGE * FLUSH_INTERVAL_S < self._deadline:
            self._wake.set()

    def _run(self) -> None:
        try:
            while True:
                deadline = self._scan()
                if deadline is None:
                    return
                self._wake.wait(max(0.0, deadline - time.monotonic()) if deadline < math.inf else self.IDLE_S)
        finally:  # also if the scan failed: the next log starts a new thread
            with self._lock:
                if self._thread is threading.current_thread():
                    self._thread = None

    def _scan(self) -> float | None:
        """Write every log whose oldest row is due; the time of the next due row (inf: none waits), or None when
        no log is open. (A function of its own so that its references to the logs end before the thread sleeps:
        a log dropped without close leaves the set.)"""
        self._wake.clear()
        self._deadline = math.inf  # before the scan (see rows_waiting)
        with self._lock:
            logs = list(self._logs)
            if not logs:
                self._thread = None
                return None
        deadline = math.inf
        for log in logs:
            since = log._waiting_since
            if since is None:
                continue
            due = since + _THREAD_FLUSH_AGE * FLUSH_INTERVAL_S
            now = time.monotonic()
            if now < due:
                deadline = min(deadline, due)
            elif not log._flush_if_waiting():
                deadline = min(deadline, now + self.RETRY_S)
        self._deadline = deadline
        return deadline

    def after_fork_in_child(self) -> None:
        """A forked child has no flush thread: it starts its own with its first log. The logs it inherited are
        not watched (their waiting rows are the parent's to write, as with any buffered file), and their locks
        are new ones (the parent's thread may have held one at the fork)."""
        for log in list(self._logs):
            log._lock = threading.Lock()
        self.__init__()


_FLUSH_THREAD = _FlushThread()
if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_FLUSH_THREAD.after_fork_in_child)


class _CsvLog(RunObserver):
    """A CSV file written in blocks of whole rows: the rows gather in memory and go to the file in one ``write``
    of an unbuffered file once the oldest of them has waited half of :data:`FLUSH_INTERVAL_S` (checked at every
    row, and by a background thread when no row comes after it), and when the log is closed (the end of a run,
    an error, Ctrl-C). A run that is killed, even by SIGKILL, leaves every row handed over more than
    :data:`FLUSH_INTERVAL_S` before the kill, also when it stalled after the row. Two exceptions: while the
    run's thread holds Python's GIL (C calls that do not release it) for more than about 0.1 s in all during
    the background write, the write waits for it; and a SIGKILL that lands during the ``write`` of a block
    larger than a page can cut the file at a page boundary (Linux stops a write between pages for a fatal
    signal), leaving the last row partial. (One ``write`` per row, as a line-buffered file makes, cost more
    than the row's formatting.) Opened at the first row (a log's columns depend on the first record)."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._f: IO[str] | None = None  # the rows not yet in the file
        self._file: IO[bytes] | None = None
        self._w: Any = None
        self._waiting_since: float | None = None  # when the oldest row not yet in the file was handed over
        # the rows in memory are touched by the run's thread and the flush thread: one at a time
        self._lock = threading.Lock()
        self._failure: Exception | None = None  # a background write that failed, raised in the run's thread

    #: what the file is, in the error of :meth:`check_writable`
    WHAT = "the log"

    def check_writable(self) -> None:
        """The preflight before a run does any work: ``ValueError`` naming the file and why
        when it cannot be created or written (its folder made as the first row would make it; a file this check
        created is removed again)."""
        existed = os.path.lexists(self.path)  # a link counts, also one whose target is not there yet
        target = self.path.resolve() if self.path.is_symlink() else None
        target_existed = target is not None and target.exists()
        try:
            if self.path.is_dir():
                raise IsADirectoryError(21, "it is a directory")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "ab"):
                pass
        except OSError as exc:
            raise ValueError(f"cannot write {self.WHAT} {self.path}: {exc.strerror or exc}") from None
        finally:  # leave the files as they were: remove what this check created
            if not existed and self.path.is_file():
                self.path.unlink()
            elif target is not None and not target_existed and target.is_file():
                target.unlink()

    def _open(self, header: list[str], lineterminator: str = "\r\n") -> Any:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb", buffering=0)
        self._f = io.StringIO(newline="")
        self._w = csv.writer(self._f, lineterminator=lineterminator)
        self._w.writerow(header)
        self._flush()
        _FLUSH_THREAD.watch(self)
        return self._w

    def _row_written(self) -> None:
        """After every row (under the lock): the rows go to the file once the oldest has waited
        ``_RUN_FLUSH_AGE`` of :data:`FLUSH_INTERVAL_S`; a failed background write is raised here."""
        if self._failure is not None:
            failure, self._failure = self._failure, None
            raise failure
        now = time.monotonic()
        since = self._waiting_since
        if since is None:
            self._waiting_since = now
            _FLUSH_THREAD.rows_waiting(now)
        elif now - since >= _RUN_FLUSH_AGE * FLUSH_INTERVAL_S:
            self._flush()

    def _flush_if_waiting(self) -> bool:
        """The flush thread's write of the waiting rows; False if the run's thread holds the log just now (it
        is writing a row, and checks the age itself). A failed write (any exception) is kept for the run's
        thread, which raises it at its next row or at close."""
        if not self._lock.acquire(blocking=False):
            return False
        try:
            if self._file is not None and self._waiting_since is not None:
                self._flush()
        except Exception as exc:  # (a full disk, a file closed under the log, no memory for the text)
            self._failure = exc
            self._waiting_since = None
        finally:
            self._lock.release()
        return True

    def _pending_rows(self) -> bytes:
        """The text of rows a subclass keeps in memory other than in the text buffer (none here)."""
        return b""

    def _flush(self) -> None:
        if self._f is None or self._file is None:
            return
        block = self._f.getvalue().encode() + self._pending_rows()
        self._f.seek(0)
        self._f.truncate()
        view = memoryview(block)
        while view:  # a regular file takes the whole block at once; a short write is continued
            try:
                written = self._file.write(view)
            except OSError as exc:  # (a full disk): the error names the file
                raise OSError(exc.errno, f"writing {self.path} failed: {exc.strerror or exc}") from exc
            if not written:  # a blocking file never writes nothing: do not spin on it
                raise OSError(f"{self.path}: the CSV block could not be written")
            view = view[written:]
        self._waiting_since = None

    def close(self) -> None:
        _FLUSH_THREAD.forget(self)
        with self._lock:
            if self._file is not None:
                try:
                    self._flush()
                finally:
                    self._file.close()
                    self._file = None
                    self._f = None
            failure, self._failure = self._failure, None
        if failure is not None:  # a background write failed after the last row
            raise failure


class CsvWriter(_CsvLog):
    """The results CSV: ``time [s]``, then ``component.variable [unit]``; floats as ``repr`` writes them, the
    shortest form that reads back to the same double. The rows wait as doubles in a block of
    :data:`BLOCK_VALUES` values and are turned into text together when the block goes to the file
    (:func:`thermoflutter.io.csv_text.rows_text`, 4–6 times faster than ``repr`` row by row): at least every
    :data:`FLUSH_INTERVAL_S`, and whenever the block is full."""

    WHAT = "the results CSV"

    def __init__(self, path: Path | str) -> None:
        super().__init__(path)
        self.rows = 0
        self._block = np.empty((0, 0))
        self._pending = 0  # rows of the block not yet in the file

    def start(self, run: RunStart) -> None:
        """A new file for a run (a writer given to a second run writes that run's rows, counted from 0)."""
        with self._lock:
            self._block = np.empty((max(16, BLOCK_VALUES // len(run.columns)), len(run.columns)))
            self._pending = 0
            self.rows = 0
        self._open(run.columns, lineterminator="\n")

    def sample(self, t: float, values: np.ndarray) -> None:
        if self._f is not None:
            with self._lock:
                row = self._block[self._pending]
                if len(values) != len(row) - 1:  # (one value would broadcast into every column)
                    raise ValueError(f"a row of {len(values)} values for {len(row) - 1} recorded variables")
                row[0] = t
                row[1:] = values
                self._pending += 1
                self.rows += 1
                if self._pending == len(self._block):
                    self._flush()
                else:
                    self._row_written()

    def _pending_rows(self) -> bytes:
        text = rows_text(self._block[: self._pending])
        self._pending = 0
        return text


class IterationLog(_CsvLog):
    """One row per coupling pass: step, time, h, attempt (the rejected tries, sub-steps and step-doubling parts
    of a step, each numbered from pass 1), pass, converged (the last pass of an attempt that converged), pass
    wall time and the relative fixed-point residual of every fed-back field."""

    WHAT = "the iteration log"

    def __init__(self, path: Path | str) -> None:
        super().__init__(path)
        self._fields: list[str] = []

    def step(self, record: StepRecord, do_step_times: dict[str, float]) -> None:
        rec = record
        if self._w is None:
            self._fields = list(rec.residuals[0]) if rec.residuals else []
            self._open(
                [
                    "step",
                    "time [s]",
                    "h [s]",
                    "attempt",
                    "iteration",
                    "converged",
                    "pass wall time [s]",
                    *[f"residual {k} [1]" for k in self._fields],
                ]
            )
        times = rec.pass_times_s or [math.nan] * len(rec.residuals)
        segments = rec.segments or [(len(rec.residuals), rec.converged)]
        passes = iter(zip(rec.residuals, times, strict=False))
        rows = []
        for attempt, (n, converged) in enumerate(segments, start=1):
            for i in range(1, n + 1):
                res, pt = next(passes, ({}, math.nan))
                rows.append(
                    [
                        rec.step + 1,
                        repr(rec.time),
                        repr(rec.h),
                        attempt,
                        i,
                        int(converged and i == n),
                        f"{pt:.6e}",
                        *[repr(res.get(k, math.nan)) for k in self._fields],
                    ]
                )
        with self._lock:
            self._w.writerows(rows)
            self._row_written()


class StepLog(_CsvLog):
    """One row per macro step: step, time, h, passes, converged, sub-steps, rejected attempts, error estimate,
    IQN-ILS columns (used, deleted), final residual, wall time, each component's doStep time and the sizes of
    the sub-steps."""

    WHAT = "the step log"

    def __init__(self, path: Path | str) -> None:
        super().__init__(path)
        self._components: list[str] = []

    def step(self, record: StepRecord, do_step_times: dict[str, float]) -> None:
        rec = record
        if self._w is None:
            self._components = list(do_step_times)
            self._open(
                [
                    "step",
                    "time [s]",
                    "h [s]",
                    "iterations",
                    "converged",
                    "substeps",
                    "rejected attempts",
                    "error estimate [1]",
                    "qn columns",
                    "qn deleted columns",
                    "final residual [1]",
                    "wall time [s]",
                    *[f"{c} doStep time [s]" for c in self._components],
                    "substep sizes [s]",
                ]
            )
        final = max(rec.residuals[-1].values(), default=0.0) if rec.residuals else math.nan
        row = [
            rec.step + 1,
            repr(rec.time),
            repr(rec.h),
            rec.iterations,
            int(rec.converged),
            rec.substeps,
            len(rec.attempts),
            repr(rec.error),
            rec.qn.columns,
            rec.qn.deleted_columns,
            repr(final),
            f"{rec.wall_time_s:.6e}",
            *[f"{do_step_times.get(c, 0.0):.6e}" for c in self._components],
            " ".join(repr(x) for x in rec.substep_sizes) if rec.substeps > 1 else "",
        ]
        with self._lock:
            self._w.writerow(row)
            self._row_written()
