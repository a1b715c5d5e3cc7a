"""Units: the SI unit strings used in FMU descriptions, SSP connectors and CSV headers, their base-unit
exponents (FMI 2.0 ``BaseUnit`` / SSP ``ssc:BaseUnit``), and parsing of command-line values with unit
suffixes such as ``80deg`` or ``0.2mm``. This module is the one place for unit knowledge."""

from __future__ import annotations

import math
import re

# unit -> base-unit exponents (kg, m, s, A, K, mol, cd, rad) and factor to SI where not 1
BASE_UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "K": {"K": 1},
    "1/K": {"K": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "m": {"m": 1},
    "s": {"s": 1},
    "Hz": {"s": -1},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "J": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "W/m2": {"kg": 1, "s": -3},
    "W/(m.K)": {"kg": 1, "m": 1, "s": -3, "K": -1},
    "W/(m2.K4)": {"kg": 1, "s": -3, "K": -4},
    "J/(kg.K)": {"m": 2, "s": -2, "K": -1},
    "kg/m3": {"kg": 1, "m": -3},
    "kg/m": {"kg": 1, "m": -1},
    "kg.m": {"kg": 1, "m": 1},
    "kg.m3": {"kg": 1, "m": 3},
    "N.m2": {"kg": 1, "m": 3, "s": -2},
    "N.m3": {"kg": 1, "m": 4, "s": -2},
    "N.m4": {"kg": 1, "m": 5, "s": -2},
    "N/(m.K)": {"kg": 1, "s": -2, "K": -1},
}

# what the SI units are called in messages
_UNIT_NAMES = {"m": "metres", "rad": "radians", "s": "seconds", "K": "kelvin", "Pa": "pascals", "kg": "kilograms",
               "N": "newtons", "N.m": "newton metres", "Hz": "hertz", "rad/s": "radians per second",
               "1": "a pure number"}

# suffixes accepted on the command line: suffix -> (factor to SI, SI unit)
_SUFFIXES: dict[str, tuple[float, str]] = {
    "deg": (math.pi / 180.0, "rad"),
    "rad": (1.0, "rad"),
    "mm": (1e-3, "m"),
    "cm": (1e-2, "m"),
    "m": (1.0, "m"),
    "s": (1.0, "s"),
    "ms": (1e-3, "s"),
    "K": (1.0, "K"),
    "GPa": (1e9, "Pa"),
    "MPa": (1e6, "Pa"),
    "Pa": (1.0, "Pa"),
    "kg": (1.0, "kg"),
    "g": (1e-3, "kg"),
    "Hz": (1.0, "Hz"),
    "rpm": (2 * math.pi / 60.0, "rad/s"),
    "%": (1e-2, "1"),
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf)\s*([A-Za-z%/.]*)\s*$")


def describe_unit(unit: str) -> str:
    """``'m'`` -> ``'m (metres)'``, for messages."""
    name = _UNIT_NAMES.get(unit)
    return f"{unit} ({name})" if name else unit


def parse_value(text: str, name: str = "value", unit: str | None = None) -> float | bool:
    """Parse ``'80deg'`` -> 1.396..., ``'0.235mm'`` -> 2.35e-4, ``'true'`` -> True, ``'1e-3'`` -> 0.001.

    With ``unit`` (the SI unit of the quantity ``name``, e.g. ``'m'``) a unit suffix must be of the same
    dimension (base-unit exponents of :data:`BASE_UNITS`, the radian counted as a base unit): ``L = 3kg`` and
    ``L = 80deg`` are errors naming ``name``, the unit given and the unit expected. A plain number is taken as
    SI. A value that is not a number is an error naming ``name``; NaN and inf are returned as floats (the
    parameter validation decides whether they are allowed, and names the parameter).
    """
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    m = _NUMBER.match(text)
    if not m:
        raise ValueError(f"{name} = {text!r} is not a number (a unit suffix such as 80deg or 0.2mm is allowed)")
    number, suffix = m.group(1), m.group(2)
    value = float(number)
    if suffix:
        if suffix not in _SUFFIXES:
            raise ValueError(f"{name} = {text!r}: unknown unit suffix {suffix!r}; known: {', '.join(_SUFFIXES)}")
        factor, si = _SUFFIXES[suffix]
        if unit is not None and unit in BASE_UNITS and BASE_UNITS[si] != BASE_UNITS[unit]:
            raise ValueError(f"{name} = {text!r}: the unit {suffix!r} is one of {describe_unit(si)}, but {name} is "
                             f"in {describe_unit(unit)}; give a plain number in {unit} or a unit of the same "
                             "dimension")
        value *= factor
    return value
