"""The parameter declaration mechanism (parameter_schema) and its FMI side (fmu_support.fmi_parameters):
range checks against the declared bounds, messages, the "not given" sentinel, and the declarations of both
solvers read by their validation, the FMUs and the docs."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fmu_support.fmi_parameters import FMI_UNSET, fmi_description, fmi_value, solver_values
from parameter_schema import DeclaredParameters, Parameter, ParameterError, parameter, schema_of


@dataclass
class _Example(DeclaredParameters):
    length: float = parameter(2.0, "m", "a length", gt=0.0)
    ratio: float = parameter(0.5, "1", "a ratio", ge=0.0, lt=1.0)
    count: int = parameter(8, "1", "a count", ge=8, multiple_of=4)
    flag: bool = parameter(True, "1", "a flag")
    root: float = parameter(math.nan, "K", "a temperature; not given: adiabatic", gt=0.0, unset=math.nan)
    extra: float | None = parameter(None, "W/(m.K)", "a conductivity; not given: k", gt=0.0, unset=None, kind=float)


def test_the_schema_is_read_from_the_fields_in_order() -> None:
    schema = _Example.schema()
    assert schema.names == ["length", "ratio", "count", "flag", "root", "extra"]
    assert schema.get("count").kind is int and schema.get("flag").kind is bool and schema.get("extra").kind is float
    assert schema_of(_Example) is schema  # built once per class
    with pytest.raises(KeyError, match="has no parameter 'width'.*length, ratio"):
        schema.get("width")


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-10, max_value=10))
def test_a_value_is_valid_exactly_when_it_is_in_the_declared_range(x: float) -> None:
    p = _Example.schema().get("ratio")
    ok = 0.0 <= x < 1.0
    if ok:
        assert p.check(x) == x
    else:
        with pytest.raises(ParameterError, match=r"^ratio = .* is out of range: must be in \[0, 1\)$"):
            p.check(x)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("length", -1.0, "length = -1.0 m is out of range: must be > 0"),
        ("length", 0.0, "length = 0.0 m is out of range: must be > 0"),
        ("length", math.inf, "length = inf m is out of range: must be finite; must be > 0"),
        ("length", "3", "length = '3' m is out of range: must be a real number; must be > 0"),
        ("count", 10, "count = 10 is out of range: must be an integer >= 8, a multiple of 4"),
        ("count", 8.5, "count = 8.5 is out of range: must be an integer; must be an integer >= 8, a multiple of 4"),
        ("flag", 2, "flag = 2 is out of range: must be true or false"),
        ("root", -5.0, "root = -5.0 K is out of range: must be > 0 (or NaN: adiabatic)"),
        ("extra", 0.0, "extra = 0.0 W/(m.K) is out of range: must be > 0 (or None: k)"),
    ],
)
def test_a_bad_value_is_named_with_its_unit_and_the_valid_range(name: str, value: object, message: str) -> None:
    with pytest.raises(ParameterError) as err:
        _Example.schema().get(name).check(value)
    assert str(err.value) == message


def test_validate_checks_in_declaration_order_and_normalizes() -> None:
    ex = _Example(count=12.0, ratio=2.0, length=-1.0)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="^length"):  # the first declared bad one
        ex.validate()
    ok = _Example(count=12.0).validate()  # type: ignore[arg-type]
    assert ok.count == 12 and isinstance(ok.count, int)
    assert _Example().validate().root != _Example().root  # NaN: not given, valid


def test_not_given_is_valid_and_is_zero_in_fmi_once() -> None:
    schema = _Example.schema()
    assert fmi_value(schema.get("root"), math.nan) == FMI_UNSET == fmi_value(schema.get("extra"), None)
    assert fmi_value(schema.get("root"), 300.0) == 300.0
    solver = {"root": math.nan, "extra": None, "length": 3.0}
    fmi = {k: fmi_value(schema.get(k), v) for k, v in solver.items()}
    assert fmi == {"root": 0.0, "extra": 0.0, "length": 3.0}
    back = solver_values(schema, {**fmi, "other": 1})  # undeclared names pass through
    assert math.isnan(back["root"]) and back["extra"] is None and back["length"] == 3.0 and back["other"] == 1
    # a required parameter's 0 stays 0 (and is then refused by the range, not taken as "not given")
    assert solver_values(schema, {"length": 0.0}) == {"length": 0.0}
    # applied twice it changes nothing more
    assert math.isnan(solver_values(schema, back)["root"])


def test_the_fmi_description_carries_range_sentinel_and_unit() -> None:
    schema = _Example.schema()
    assert fmi_description(schema.get("length")) == "a length; valid: > 0 [m]"
    assert fmi_description(schema.get("root")) == "a temperature; valid: > 0; 0 means not given: adiabatic [K]"


def test_every_field_must_be_declared() -> None:
    @dataclass
    class Undeclared(DeclaredParameters):
        x: float = 1.0

    with pytest.raises(TypeError, match="Undeclared.x is not declared with parameter"):
        Undeclared.schema()


def test_declarations_are_checked() -> None:
    with pytest.raises(ValueError, match="give the unit"):
        Parameter("x", float, 1.0, "", "no unit")
    with pytest.raises(ValueError, match="one lower bound"):
        parameter(1.0, "m", "two lower bounds", gt=0.0, ge=0.0)


def test_the_docs_parameter_tables_are_generated_from_the_declarations() -> None:
    """docs/parameters.md is what thermoflutter.app.parameter_docs writes (regenerate it after a change)."""
    from thermoflutter.app.parameter_docs import render

    committed = (Path(__file__).parents[2] / "docs" / "parameters.md").read_text()
    assert committed == render(), "docs/parameters.md is stale: python -m thermoflutter.app.parameter_docs"


def test_both_solvers_share_the_mechanism_and_not_the_declarations() -> None:
    from beam_fe import BeamParams
    from beam_fe import ParameterError as BeamError
    from beam_fe.coefficients import structure_schema
    from thermal_fe import ParameterError as ThermalError
    from thermal_fe import ThermalParams

    assert BeamError is ThermalError is ParameterError
    assert ThermalParams.schema() is not BeamParams.schema()
    assert ThermalParams.schema().get("L").description != BeamParams.schema().get("L").description
    structure = structure_schema()
    assert structure.names[: len(BeamParams.schema())] == BeamParams.schema().names
    assert "section_given" in structure and "a[6,6]" in structure and len(structure) == len(BeamParams.schema()) + 34
