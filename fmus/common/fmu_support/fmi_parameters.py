"""The FMI side of the declared parameters (:mod:`parameter_schema`): start values, descriptions and the
"not given" sentinel.

FMI 2.0 has no "not given" value for a Real parameter, so an optional parameter (the solver's NaN or None)
is written as **0** in model descriptions, SSP parameter sets and importers' calls. This module is the one
place that knows it: :func:`fmi_value` turns a solver value into its FMI value, :func:`solver_values` turns
the FMI values an FMU (or an SSP file) holds back into solver values. No pythonfmu import: the command line
reads SSP parameter sets with it too.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from parameter_schema import Parameter, ParameterSchema

__all__ = ["FMI_UNSET", "fmi_description", "fmi_value", "solver_values"]

FMI_UNSET = 0.0  # the FMI value of an optional parameter that is not given


def fmi_value(p: Parameter, value: Any) -> Any:
    """The FMI value of a solver value: the sentinel 0 for "not given", else the value as bool, int or float."""
    if p.is_unset(value):
        return FMI_UNSET
    return p.kind(value)


def solver_values(schema: ParameterSchema, values: Mapping[str, Any]) -> dict[str, Any]:
    """The solver values of FMI values: 0 of an optional parameter is its "not given" value (NaN or None)."""
    out = dict(values)
    for p in schema:
        if p.optional and p.name in out and out[p.name] == FMI_UNSET:
            out[p.name] = p.unset
    return out


def fmi_description(p: Parameter) -> str:
    """The model description's text: the description, the valid range, the sentinel, and the unit in brackets
    (``thermoflutter build`` turns the bracket into the FMI ``unit`` attribute)."""
    text = p.description
    if p.optional:
        text = text.split("; not given:", 1)[0]
        text += f"; valid: {p.range_text().split(' (or ', 1)[0]}; 0 means not given: {p.unset_meaning}"
    else:
        text += f"; valid: {p.range_text()}"
    return f"{text} [{p.unit}]"
