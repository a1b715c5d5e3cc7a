"""Text tables of the command line's summaries (``run``, ``stability``, ``modes``): a few significant digits, aligned
columns and a unit for every row; the ``--json`` output keeps every digit. The one place of the number format."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

#: significant digits of a number in a summary table
DIGITS = 5


def number(value: Any, digits: int = DIGITS) -> str:
    """``value`` for a table: floats with ``digits`` significant digits (never ``-0``), booleans as yes/no, integers
    and strings as they are."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value) or math.isinf(value):
            return str(value)
        text = f"{value:.{digits}g}"
        return "0" if float(text) == 0.0 else text  # no -0, and 0.0 as 0
    return str(value)


#: the unit a summary key's suffix names (the --json keys carry their unit: tau_s, omega1_rad_s, growth_rate_1_s)
KEY_UNITS = (("_rad_s", "rad/s"), ("_1_s", "1/s"), ("_hz", "Hz"), ("_ms", "ms"), ("_s", "s"), ("_K", "K"), ("_m", "m"))


def unit_of(key: str, value: Any) -> str:
    """The unit of a summary entry from its key's suffix; "-" for yes/no and counts, "1" for other numbers."""
    if isinstance(value, (bool, int, str)):
        return "-"
    return next((unit for suffix, unit in KEY_UNITS if key.endswith(suffix)), "1")


def table(rows: Sequence[tuple[str, Any, str]], indent: str = "  ", digits: int = DIGITS) -> str:
    """Rows of (name, value, unit) as three aligned columns: names left, values right-aligned on a common width,
    units left; "1" for a dimensionless quantity, "-" for a yes/no or a count."""
    if not rows:
        return ""
    cells = [(name, number(value, digits), unit or "-") for name, value, unit in rows]
    w_name = max(len(c[0]) for c in cells)
    w_value = max(len(c[1]) for c in cells)
    return "\n".join(f"{indent}{n:<{w_name}}  {v:>{w_value}}  {u}" for n, v, u in cells)


def columns(header: Sequence[str], rows: Sequence[Sequence[Any]], digits: int = DIGITS) -> str:
    """A table with a header row: every column as wide as its widest cell, numbers right-aligned, text left."""
    text = [[number(v, digits) for v in row] for row in rows]
    widths = [max([len(h)] + [len(r[i]) for r in text]) for i, h in enumerate(header)]
    numeric = [
        all(isinstance(row[i], (int, float)) and not isinstance(row[i], bool) for row in rows)
        for i in range(len(header))
    ]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w) if num else c.ljust(w) for c, w, num in zip(cells, widths, numeric, strict=True))

    return "\n".join([line(header).rstrip(), *(line(r).rstrip() for r in text)])
