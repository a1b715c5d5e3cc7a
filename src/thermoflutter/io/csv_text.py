"""Rows of doubles as CSV text, each value written as Python's ``repr`` writes it: the shortest decimal that reads
back to the same double, in repr's notation (``290.0``, ``1e-05``, ``-3.5e+16``, ``nan``, ``inf``).

A block of rows is formatted by one call of orjson (its float writer produces the same shortest digits as repr),
4-6 times faster than ``repr`` value by value on the rows of real runs, and orjson's notation is then made
repr's. The two differ only for magnitudes below 1e-4: orjson writes [1e-5, 1e-4) positionally (``0.000015``,
repr ``1.5e-05``) and one-digit exponents without the leading zero (``1e-6``, repr ``1e-06``). JSON has no NaN
or infinity, so a block that holds one is written value by value with ``repr``; so is every block if the
installed orjson writes the :data:`PROBES` otherwise. ``tests/app/test_csv_text.py`` checks the text against
``repr`` on random bit patterns, every power of two and the notation's edges.
"""

from __future__ import annotations

import re

import numpy as np
import orjson

__all__ = ["ORJSON_WRITES_REPR", "repr_rows_text", "rows_text"]

_DUMPS_OPTION = orjson.OPT_SERIALIZE_NUMPY
_END = rb"(?=[,\n])"  # a value ends at a separator (the text always ends with a newline)
# [1e-5, 1e-4) positionally, 0.0000d... (a sign stays in front), but not within a longer number (10.00001):
# repr's d.ddde-05. Each pattern begins with a literal, which the engine finds by a fast scan; the look-behind
# after it rejects a digit or a point before the "0."
_NOT_WITHIN = rb"(?<![0-9.]0\.0000)"
_SMALL_DIGITS = re.compile(rb"0\.0000" + _NOT_WITHIN + rb"([1-9])([0-9]+)" + _END)
_SMALL_ONE_DIGIT = re.compile(rb"0\.0000" + _NOT_WITHIN + rb"([1-9])" + _END)
_ONE_DIGIT_EXPONENT = re.compile(rb"e([-+])([0-9])" + _END)


def repr_rows_text(block: np.ndarray) -> bytes:
    """:func:`rows_text` value by value with ``repr`` (the reference, and the way for non-finite values)."""
    return "".join(",".join(map(repr, row)) + "\n" for row in block.tolist()).encode()


def rows_text(block: np.ndarray) -> bytes:
    """The lines of the 2-D float64 array ``block``: its values separated by commas, each line ended by a newline,
    each value as ``repr(float(value))`` writes it."""
    if block.shape[0] == 0:
        return b""
    if not (ORJSON_WRITES_REPR and np.isfinite(block).all()):
        return repr_rows_text(block)
    return _orjson_rows_text(block)


def _orjson_rows_text(block: np.ndarray) -> bytes:
    text = orjson.dumps(np.ascontiguousarray(block, dtype=np.float64), option=_DUMPS_OPTION)
    text = text[2:-2].replace(b"],[", b"\n") + b"\n"  # [[a,b],[c,d]] -> a,b\nc,d\n
    if b"0.0000" in text:
        text = _SMALL_DIGITS.sub(rb"\1.\2e-05", text)
        text = _SMALL_ONE_DIGIT.sub(rb"\1e-05", text)
    if b"e" in text:
        text = _ONE_DIGIT_EXPONENT.sub(rb"e\g<1>0\2", text)
    return text


#: values at the edges of repr's notation (positional from 1e-4 to 1e16, two-digit exponents, the extremes)
PROBES = (
    0.0,
    -0.0,
    0.1,
    290.0,
    1.0 / 3.0,
    -2.5,
    1e-4,
    9.999999999999999e-05,
    1e-05,
    -1.5e-05,
    1.0000000000000001e-05,
    9.99e-06,
    -1.2345e-07,
    1e-09,
    1e-10,
    5e-324,
    2.2250738585072014e-308,
    1e15,
    9999999999999998.0,
    1e16,
    -1.2345678901234568e17,
    1.7976931348623157e308,
    10.00001,
    100.000015,
)

#: whether this orjson writes the probes as repr does (checked once per process; if not, repr writes every row).
#: Releases before 3.11.7, which pyproject excludes, do not: they write positive exponents without a sign (1e16)
ORJSON_WRITES_REPR = _orjson_rows_text(np.array([PROBES])) == repr_rows_text(np.array([PROBES]))
