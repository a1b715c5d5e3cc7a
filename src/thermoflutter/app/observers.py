"""Observers of a run: what a run produces besides its summary goes to observers, which the run calls at its
start, for every recorded row, for every macro step of the co-simulation and at its end.

* :class:`ArrayRecorder`: the recorded rows in memory (numpy arrays; :func:`thermoflutter.simulate`);
* :class:`CsvWriter`: the results CSV (``time [s]``, then ``component.variable [unit]``), written in blocks of
  whole rows at least every :data:`FLUSH_INTERVAL_S` of wall time, so that a run that is killed leaves complete
  rows up to a step at most that long before the kill;
* :class:`IterationLog`: one row per coupling pass (residual of every fed-back field, pass wall time);
* :class:`StepLog`: one row per macro step (step size, passes, sub-steps, rejected attempts, error estimate,
  IQN-ILS columns, wall time and each component's doStep time).

The logs are written progressively, like preCICE's convergence and iteration logs.
"""

from __future__ import annotations

import csv
import io
import math
import time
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
#: leaves every row written up to this long before the kill, and only whole rows
FLUSH_INTERVAL_S = 0.25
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


class _CsvLog(RunObserver):
    """A CSV file written in blocks of whole rows: the rows gather in memory and go to the file in one ``write``
    of an unbuffered file at least every :data:`FLUSH_INTERVAL_S` seconds of wall time (checked at every row),
    and when the log is closed (the end of a run, an error, Ctrl-C). A run that is killed, even by SIGKILL,
    leaves complete rows up to at most :data:`FLUSH_INTERVAL_S` before the kill, never a partial row. (One
    ``write`` per row, as a line-buffered file makes, cost more than the row's formatting.) Opened at the first
    row (a log's columns depend on the first record)."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._f: IO[str] | None = None  # the rows not yet in the file
        self._file: IO[bytes] | None = None
        self._w: Any = None
        self._flushed = 0.0

    def _open(self, header: list[str], lineterminator: str = "\r\n") -> Any:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb", buffering=0)
        self._f = io.StringIO(newline="")
        self._w = csv.writer(self._f, lineterminator=lineterminator)
        self._w.writerow(header)
        self._flush()
        return self._w

    def _row_written(self) -> None:
        """After every row: the block goes to the file once it is :data:`FLUSH_INTERVAL_S` old."""
        if time.monotonic() - self._flushed >= FLUSH_INTERVAL_S:
            self._flush()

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
            written = self._file.write(view)
            if not written:  # a blocking file never writes nothing: do not spin on it
                raise OSError(f"{self.path}: the CSV block could not be written")
            view = view[written:]
        self._flushed = time.monotonic()

    def close(self) -> None:
        if self._file is not None:
            try:
                self._flush()
            finally:
                self._file.close()
                self._file = None
                self._f = None


class CsvWriter(_CsvLog):
    """The results CSV: ``time [s]``, then ``component.variable [unit]``; floats as ``repr`` writes them, the
    shortest form that reads back to the same double. The rows wait as doubles in a block of
    :data:`BLOCK_VALUES` values and are turned into text together when the block goes to the file
    (:func:`thermoflutter.io.csv_text.rows_text`, 4–6 times faster than ``repr`` row by row): at least every
    :data:`FLUSH_INTERVAL_S`, and whenever the block is full."""

    def __init__(self, path: Path | str) -> None:
        super().__init__(path)
        self.rows = 0
        self._block = np.empty((0, 0))
        self._pending = 0  # rows of the block not yet in the file

    def start(self, run: RunStart) -> None:
        self._block = np.empty((max(16, BLOCK_VALUES // len(run.columns)), len(run.columns)))
        self._pending = 0
        self._open(run.columns, lineterminator="\n")

    def sample(self, t: float, values: np.ndarray) -> None:
        if self._f is not None:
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
        for attempt, (n, converged) in enumerate(segments, start=1):
            for i in range(1, n + 1):
                res, pt = next(passes, ({}, math.nan))
                self._w.writerow(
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
        self._row_written()


class StepLog(_CsvLog):
    """One row per macro step: step, time, h, passes, converged, sub-steps, rejected attempts, error estimate,
    IQN-ILS columns (used, deleted), final residual, wall time, each component's doStep time and the sizes of
    the sub-steps."""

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
        self._w.writerow(
            [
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
        )
        self._row_written()
