"""Declared parameters: one declaration per parameter (name, SI unit, valid range, default, the solver's "not
given" value and a description), read by the solver's validation, the FMU's model description, the command
line's ``--set`` parsing and the generated parameter tables of the docs.

A solver declares its parameters as the fields of a dataclass, each made with :func:`parameter`::

    @dataclass
    class ThermalParams(DeclaredParameters):
        L: float = parameter(5.91, "m", "boom length", gt=0.0)

The mechanism is shared (``thermal_fe`` and ``beam_fe`` both use it); the declarations are not. Pure Python:
no FMI, no units library (units are FMI/SSP unit strings such as ``"W/(m.K)"``; the command line converts
them with pint).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Final, TypeVar

__all__ = ["DeclaredParameters", "Parameter", "ParameterError", "ParameterSchema", "REQUIRED", "parameter", "schema_of"]


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter, its value and unit, and the valid range."""


class _Required:
    """Marker: the parameter has no "not given" value (it must always have a valid value)."""

    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Final = _Required()

_KINDS = (float, int, bool)


def _format_value(value: object) -> str:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return repr(value)
    if isinstance(value, numbers.Integral):
        return repr(int(value))
    return repr(float(value))


def _format_bound(value: float) -> str:
    for name, const in (("pi/2", math.pi / 2), ("-pi/2", -math.pi / 2), ("pi", math.pi)):
        if value == const:
            return name
    return f"{value:g}"


@dataclass(frozen=True)
class Parameter:
    """One declared parameter.

    ``kind`` is float, int or bool. The valid range is ``minimum``/``maximum`` (inclusive unless
    ``min_exclusive``/``max_exclusive``), with ``multiple_of`` for integers; every real value must be finite.
    ``unset`` is the solver's "not given" value (NaN or None), or :data:`REQUIRED` when the parameter must
    always be given; a "not given" value is always valid. ``build_time`` parameters are fixed when an FMU is
    built (mesh sizes) and are not FMI parameters; ``fmi`` False keeps a solver field out of the FMU entirely
    (the FMU sets it itself, e.g. the coupled/uncoupled choice).
    """

    name: str
    kind: type
    default: Any
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    min_exclusive: bool = False
    max_exclusive: bool = False
    multiple_of: int | None = None
    unset: Any = REQUIRED
    build_time: bool = False
    fmi: bool = True

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise TypeError(f"parameter {self.name}: kind must be one of float, int, bool, not {self.kind!r}")
        if self.unit == "":
            raise ValueError(f"parameter {self.name}: give the unit ('1' for a pure number)")

    @property
    def optional(self) -> bool:
        """True when the parameter has a "not given" value (NaN or None)."""
        return self.unset is not REQUIRED

    def is_unset(self, value: object) -> bool:
        """True for the "not given" value of an optional parameter."""
        if not self.optional:
            return False
        if self.unset is None:
            return value is None
        return isinstance(value, float) and math.isnan(value)

    def range_text(self) -> str:
        """The valid range in words, e.g. ``'> 0'``, ``'in [0, 1]'``, ``'an integer >= 8, a multiple of 4'``."""
        if self.kind is bool:
            return "true or false"
        lo, hi = self.minimum, self.maximum
        if lo is not None and hi is not None:
            text = (
                f"in {'(' if self.min_exclusive else '['}{_format_bound(lo)}, {_format_bound(hi)}"
                f"{')' if self.max_exclusive else ']'}"
            )
        elif lo is not None:
            text = f"{'>' if self.min_exclusive else '>='} {_format_bound(lo)}"
        elif hi is not None:
            text = f"{'<' if self.max_exclusive else '<='} {_format_bound(hi)}"
        else:
            text = "finite"
        if self.kind is int:
            text = "an integer" if text == "finite" else f"an integer {text}"
            if self.multiple_of:
                text += f", a multiple of {self.multiple_of}"
        if self.optional:
            text += f" (or {'NaN' if self.unset is not None else 'None'}: {self.unset_meaning})"
        return text

    @property
    def unset_meaning(self) -> str:
        """What "not given" means, taken from the description after ``'not given: '`` (or ``'not given'``)."""
        marker = "not given: "
        return self.description.split(marker, 1)[1] if marker in self.description else "not given"

    def check(self, value: object) -> Any:
        """The value normalized to ``kind`` (an int for 3.0 when ``kind`` is int); :class:`ParameterError`
        naming the parameter, the value with its unit and the valid range when it is not valid."""
        if self.is_unset(value):
            return value
        if self.kind is bool:
            if isinstance(value, bool) or (isinstance(value, numbers.Integral) and int(value) in (0, 1)):
                return bool(value)
            raise self.error(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise self.error(value, "must be a real number")
        number = float(value)
        if not math.isfinite(number):
            raise self.error(value, "must be finite")
        if self.kind is int:
            if number != int(number):
                raise self.error(value, "must be an integer")
            if self.multiple_of and int(number) % self.multiple_of:
                raise self.error(value)
        lo, hi = self.minimum, self.maximum
        if lo is not None and (number < lo or (self.min_exclusive and number == lo)):
            raise self.error(value)
        if hi is not None and (number > hi or (self.max_exclusive and number == hi)):
            raise self.error(value)
        return int(number) if self.kind is int else number

    def error(self, value: object, why: str = "") -> ParameterError:
        """The error for a bad value: ``'L = -1.0 m is out of range: must be > 0'``."""
        unit = "" if self.unit == "1" else f" {self.unit}"
        rule = f"must be {self.range_text()}"
        reason = f"{why}; {rule}" if why and why != rule else rule
        return ParameterError(f"{self.name} = {_format_value(value)}{unit} is out of range: {reason}")


def parameter(
    default: Any,
    unit: str,
    description: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    multiple_of: int | None = None,
    unset: Any = REQUIRED,
    build_time: bool = False,
    fmi: bool = True,
    kind: type | None = None,
) -> Any:
    """A dataclass field that declares a parameter (the field's name is the parameter's name).

    ``gt``/``ge``/``lt``/``le``: the bounds of the valid range; ``unset``: the "not given" value (NaN or
    None), if the parameter may be left out; ``kind``: float, int or bool (default: the type of ``default``;
    give it when the default is NaN or None)."""
    if gt is not None and ge is not None or lt is not None and le is not None:
        raise ValueError("give one lower bound (gt or ge) and one upper bound (lt or le)")
    inferred = kind or (bool if isinstance(default, bool) else int if isinstance(default, int) else float)
    spec = {
        "kind": inferred,
        "unit": unit,
        "description": description,
        "minimum": gt if gt is not None else ge,
        "min_exclusive": gt is not None,
        "maximum": lt if lt is not None else le,
        "max_exclusive": lt is not None,
        "multiple_of": multiple_of,
        "unset": unset,
        "build_time": build_time,
        "fmi": fmi,
    }
    return dataclasses.field(default=default, metadata={"parameter": spec})


class ParameterSchema(Sequence[Parameter]):
    """The declared parameters of one solver or FMU, in declaration order."""

    def __init__(self, owner: str, parameters: Sequence[Parameter]) -> None:
        self.owner = owner
        self._items = tuple(parameters)
        self._by_name = {p.name: p for p in self._items}
        if len(self._by_name) != len(self._items):
            raise ValueError(f"{owner}: a parameter is declared twice")

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, index: int) -> Parameter:  # type: ignore[override]  # by position; by name: get()
        return self._items[index]

    def __iter__(self) -> Iterator[Parameter]:
        return iter(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def get(self, name: str) -> Parameter:
        """The parameter called ``name``; KeyError naming the known ones otherwise."""
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"{self.owner} has no parameter {name!r} (parameters: {', '.join(self._by_name)})") from None

    @property
    def names(self) -> list[str]:
        return list(self._by_name)

    def fmi_parameters(self) -> list[Parameter]:
        """The parameters an FMU exposes (not the build-time ones, not those the FMU sets itself)."""
        return [p for p in self._items if p.fmi and not p.build_time]

    def extended(self, owner: str, more: Sequence[Parameter]) -> ParameterSchema:
        """This schema followed by ``more`` (e.g. a solver's parameters and an FMU's extra inputs)."""
        return ParameterSchema(owner, [*self._items, *more])

    def validate(self, values: Mapping[str, object]) -> dict[str, Any]:
        """Check every declared value present in ``values``, in declaration order; returns the normalized
        values. The first invalid one raises :class:`ParameterError`."""
        return {p.name: p.check(values[p.name]) for p in self._items if p.name in values}

    def markdown_table(self) -> str:
        """A Markdown table: name, unit, default, valid range, description (the docs' parameter pages)."""
        rows = ["| parameter | unit | default | valid range | description |", "|---|---|---|---|---|"]
        for p in self._items:
            where = " (build time)" if p.build_time else "" if p.fmi else " (set by the FMU)"
            default = "not given" if p.is_unset(p.default) else _format_value(p.default)
            rows.append(f"| `{p.name}`{where} | {p.unit} | {default} | {p.range_text()} | {p.description} |")
        return "\n".join(rows) + "\n"


_T = TypeVar("_T", bound="DeclaredParameters")


def schema_of(cls: type[DeclaredParameters]) -> ParameterSchema:
    """The schema of a dataclass whose fields are made with :func:`parameter`."""
    cached = cls.__dict__.get("_schema_cache")
    if isinstance(cached, ParameterSchema):
        return cached
    items = []
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]  # cls is a dataclass (checked by fields)
        spec = f.metadata.get("parameter")
        if spec is None:
            raise TypeError(f"{cls.__name__}.{f.name} is not declared with parameter()")
        items.append(Parameter(name=f.name, default=f.default, **spec))
    schema = ParameterSchema(cls.__name__, items)
    cls._schema_cache = schema
    return schema


class DeclaredParameters:
    """Base of a solver's parameter dataclass: :meth:`validate` checks every field against its declaration."""

    _schema_cache: ClassVar[ParameterSchema | None] = None

    @classmethod
    def schema(cls) -> ParameterSchema:
        """The declarations of the fields (:func:`schema_of`)."""
        return schema_of(cls)

    def validate(self: _T) -> _T:
        """Check every field in declaration order and normalize integers; raise :class:`ParameterError` naming
        the first bad one. Returns ``self``."""
        for p in self.schema():
            setattr(self, p.name, p.check(getattr(self, p.name)))
        return self
