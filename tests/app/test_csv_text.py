"""The results CSV's text (thermoflutter.io.csv_text): a block of doubles written at once through orjson must be,
byte for byte, what ``repr`` writes value by value; the doubles read back bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from thermoflutter.app import observers
from thermoflutter.app.observers import CsvWriter, RunStart
from thermoflutter.io import csv_text
from thermoflutter.io.csv_text import ORJSON_WRITES_REPR, repr_rows_text, rows_text


def _powers_of_two() -> np.ndarray:
    p = np.ldexp(1.0, np.arange(-1074, 1024))
    near = np.concatenate([np.nextafter(p, np.inf), np.nextafter(p, -np.inf)])
    return np.concatenate([p, -p, near[np.isfinite(near)]])


def _notation_edges() -> np.ndarray:
    """Each power of ten from 1e-30 to 1e30 with mantissas at its edges, and their neighbouring doubles."""
    m = np.array([1.0, 1.5, 2.0, 9.999999999999999, 1.0000000000000002, 1.2345678901234567, 99999.0, 10001.0])
    v = (m[:, None] * 10.0 ** np.arange(-30, 31)).ravel()
    v = np.concatenate([v, np.nextafter(v, np.inf), np.nextafter(v, 0.0), 10.0 + v[v < 1e-3], 100.0 + v[v < 1e-3]])
    return np.concatenate([v, -v])


def test_the_installed_orjson_writes_repr_text() -> None:
    """Otherwise every row is written with repr (correct, slower): a new orjson whose notation differs shows
    here."""
    assert ORJSON_WRITES_REPR


@pytest.mark.parametrize("columns", [1, 3, 39, 268])
def test_random_doubles_of_every_magnitude_are_written_as_repr_writes_them(columns: int) -> None:
    """300,000 random bit patterns (every exponent, subnormals, both signs), the powers of two and their neighbours,
    and the edges of repr's notation (positional from 1e-4 to 1e16, two-digit exponents), in rows of 1 to 268
    values."""
    bits = np.random.default_rng(columns).integers(0, 2**64, size=300_000, dtype=np.uint64).view(np.float64)
    values = np.concatenate([bits[np.isfinite(bits)], _powers_of_two(), _notation_edges(), [0.0, -0.0]])
    block = values[: values.size // columns * columns].reshape(-1, columns)
    text = rows_text(block)
    assert text == repr_rows_text(block)
    back = np.array([float(x) for x in text.decode().replace("\n", ",").split(",")[:-1]]).reshape(block.shape)
    assert back.tobytes() == block.tobytes()  # the same doubles, -0.0 included


def test_a_row_of_values_in_the_positional_to_exponent_range() -> None:
    """The values orjson and repr write differently, spelled out."""
    row = np.array([[1e-05, -1.5e-05, 9.99e-06, 1e-4, 10.00001, -100.000015, 1e-07, 2.5e-09, 1e16, 0.1]])
    assert rows_text(row) == b"1e-05,-1.5e-05,9.99e-06,0.0001,10.00001,-100.000015,1e-07,2.5e-09,1e+16,0.1\n"


@settings(max_examples=300, deadline=None)
@given(hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=2, max_side=12), elements=st.floats(width=64)))
def test_any_block_including_nan_and_inf(block: np.ndarray) -> None:
    assert rows_text(block) == repr_rows_text(block)


def test_finite_blocks_take_the_block_path_and_non_finite_ones_repr(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []
    monkeypatch.setattr(csv_text, "repr_rows_text", lambda b: calls.append(len(b)) or b"")
    rows_text(np.ones((5, 3)))
    assert calls == []
    rows_text(np.array([[1.0, np.nan], [2.0, 3.0]]))
    assert calls == [2]


def test_the_csv_writer_writes_a_full_block_at_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A block of BLOCK_VALUES values goes to the file when it is full, before the flush interval; the file's rows
    are repr's, and close writes the rest."""
    monkeypatch.setattr(observers, "BLOCK_VALUES", 48)  # 16 rows of 3 values
    monkeypatch.setattr(observers, "FLUSH_INTERVAL_S", 3600.0)
    path = tmp_path / "r.csv"
    writer = CsvWriter(path)
    writer.start(RunStart([("c", "x"), ("c", "y")], ["time [s]", "c.x [m]", "c.y [m]"], ["m", "m"], None))
    rows = np.array([[0.1 * k, np.pi * k * 1e-5, -1.0 / (k + 1)] for k in range(20)])
    for k, row in enumerate(rows):
        writer.sample(float(row[0]), row[1:])
        on_disk = path.read_text().count("\n") - 1
        assert on_disk == (16 if k >= 15 else 0)
    writer.close()
    assert path.read_bytes() == b"time [s],c.x [m],c.y [m]\n" + repr_rows_text(rows)


def test_an_orjson_that_writes_otherwise_leaves_every_block_to_repr(monkeypatch: pytest.MonkeyPatch) -> None:
    """(orjson before 3.11.7 writes positive exponents without a sign, 1e16: the probe then sends every block to
    repr; pyproject excludes those releases.)"""
    monkeypatch.setattr(csv_text, "ORJSON_WRITES_REPR", False)
    monkeypatch.setattr(csv_text, "_orjson_rows_text", lambda b: pytest.fail("orjson used"))
    block = np.array([[1e16, 1.5e-05, 0.1]])
    assert rows_text(block) == b"1e+16,1.5e-05,0.1\n"
