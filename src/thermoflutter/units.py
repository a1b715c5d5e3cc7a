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
}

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


def parse_value(text: str, name: str = "value") -> float | bool:
    """Parse ``'80deg'`` -> 1.396..., ``'0.235mm'`` -> 2.35e-4, ``'true'`` -> True, ``'1e-3'`` -> 0.001.

    A value that is not a number is an error naming ``name``; NaN and inf are returned as floats (the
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
        value *= _SUFFIXES[suffix][0]
    return value
