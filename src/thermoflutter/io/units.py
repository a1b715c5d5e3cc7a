"""Units, with pint: the FMI/SSP unit strings of the declared parameters and variables (``"W/(m.K)"``,
``"kg.m2"``), their base-unit exponents (FMI 2.0 ``BaseUnit`` / SSP ``ssc:BaseUnit``), and command-line
values with units such as ``80deg``, ``590cm`` or ``300rpm``, converted to the parameter's SI unit after a
dimension check (the radian counted as a base unit, as FMI does, so that ``80deg`` is no length and ``0.1Hz``
no spin rate in rad/s). This module is the one place for unit knowledge outside the declarations."""

from __future__ import annotations

import functools
import re
from typing import Any

__all__ = ["base_units", "describe_unit", "fmi_base_unit", "parse_value", "pint_unit", "split_unit"]

# pint's base units -> FMI 2.0 BaseUnit attribute names
_FMI_BASE = {
    "kilogram": "kg",
    "meter": "m",
    "second": "s",
    "ampere": "A",
    "kelvin": "K",
    "mole": "mol",
    "candela": "cd",
    "radian": "rad",
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf)\s*(.*?)\s*$", re.IGNORECASE)


@functools.lru_cache(maxsize=1)
def registry() -> Any:
    """pint's unit registry, loaded on first use (about 0.6 s; a cached copy of its definitions when the user
    cache folder is writable)."""
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:
        return pint.UnitRegistry()


def pint_unit(unit: str) -> str:
    """An FMI/SSP unit string in pint's syntax: ``'W/(m2.K4)'`` -> ``'W/(m**2*K**4)'``, ``'1'`` ->
    ``'dimensionless'``."""
    if unit in ("", "1"):
        return "dimensionless"
    return re.sub(r"([A-Za-z])(-?\d+)", r"\1**\2", unit.replace(".", "*"))


@functools.cache
def base_units(unit: str) -> tuple[dict[str, int], float]:
    """The FMI base-unit exponents of an FMI unit string and its factor to them: ``'N.m'`` ->
    ``({'kg': 1, 'm': 2, 's': -2}, 1.0)``; ``'1'`` -> ``({}, 1.0)``."""
    q = registry().Quantity(1.0, pint_unit(unit)).to_base_units()
    exponents = {}
    for name, power in q.units._units.items():
        if name not in _FMI_BASE:
            raise ValueError(f"unit {unit!r}: {name} is not an SI base unit")
        if power != int(power):
            raise ValueError(f"unit {unit!r}: fractional power {power} of {name}")
        exponents[_FMI_BASE[name]] = int(power)
    return exponents, float(q.magnitude)


def fmi_base_unit(unit: str) -> dict[str, str]:
    """The attributes of an FMI 2.0 ``BaseUnit`` (SSP ``ssc:BaseUnit``) element for a unit string: the
    exponents, and ``factor`` when the unit is not coherent SI (``{}`` for a pure number)."""
    exponents, factor = base_units(unit)
    attrs = {k: str(v) for k, v in exponents.items()}
    if factor != 1.0:
        attrs["factor"] = repr(factor)
    return attrs


def describe_unit(unit: str) -> str:
    """``'m'`` -> ``'m (metre)'``, ``'1'`` -> ``'1 (a pure number)'``, for messages."""
    if unit in ("", "1"):
        return "1 (a pure number)"
    try:
        name = str(registry().parse_units(pint_unit(unit)))
    except Exception:
        return unit
    return f"{unit} ({name.replace('_', ' ')})" if name != unit else unit


def split_unit(text: str, name: str = "value") -> tuple[float, str]:
    """``'80deg'`` -> ``(80.0, 'deg')``, ``'0.1'`` -> ``(0.1, '')``: the number and the unit as written."""
    m = _NUMBER.match(text)
    if not m:
        raise ValueError(f"{name} = {text!r} is not a number (a unit such as 80deg, 0.2mm or 300rpm is allowed)")
    return float(m.group(1)), m.group(2)


def parse_value(text: str, name: str = "value", unit: str | None = None) -> float | bool:
    """``'80deg'`` -> 1.396..., ``'0.235mm'`` -> 2.35e-4, ``'true'`` -> True, ``'1e-3'`` -> 0.001.

    ``unit`` is the SI unit of the quantity ``name`` (an FMI unit string such as ``'m'`` or ``'W/(m.K)'``;
    None: no check, the value in coherent SI base units). A value with a unit is converted to it when the
    dimensions agree (the radian counted as a dimension), and is
    an error naming ``name``, the unit given and the unit expected otherwise (``L = 3kg``, ``L = 80deg``). A
    plain number is taken as SI. A value that is not a number is an error naming ``name``; NaN and inf are
    returned as floats (the parameter's validation decides, and names the parameter).
    """
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    number, given = split_unit(text, name)
    if not given:
        return number
    ureg = registry()
    try:
        quantity = ureg.Quantity(number, given)
    except Exception as exc:
        raise ValueError(f"{name} = {text!r}: unknown unit {given!r} ({exc})") from None
    if unit is None:  # no declared unit to check against: the value in coherent SI base units
        return float(quantity.to_base_units().magnitude)
    target = unit
    try:
        wanted = ureg.Quantity(1.0, pint_unit(target))
    except Exception as exc:
        raise ValueError(f"{name}: the declared unit {target!r} is not understood ({exc})") from None
    if _angle_dimension(quantity) != _angle_dimension(wanted) or quantity.dimensionality != wanted.dimensionality:
        raise ValueError(
            f"{name} = {text!r}: the unit {given!r} is not of the dimension of {name}, which is in "
            f"{describe_unit(target)}; give a plain number in {target} or a unit of that dimension"
        )
    return float(quantity.to(wanted.units).magnitude)


def _angle_dimension(quantity: Any) -> int:
    """The power of the radian in a quantity's base units (pint counts angles as dimensionless)."""
    return int(quantity.to_base_units().units._units.get("radian", 0))
