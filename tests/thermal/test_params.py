"""ThermalParams defaults, declarations and validation messages (brief: bad input)."""

import dataclasses
import math

import pytest

from thermal_fe import ParameterError, ThermalModel, ThermalParams


def test_defaults_are_hst_and_valid():
    p = ThermalParams()
    p.validate()
    # Ko & Kim Table 2 / docs/theory.md §T2: rho c h = 826.97 J/m2K, k h / R^2 = 32.73 W/m2K (to 0.01 %)
    assert p.rho * p.c * p.h == pytest.approx(826.97, rel=1e-4)
    assert p.k * p.h / p.R**2 == pytest.approx(32.73, rel=1e-3)
    assert p.k_axial == p.k and p.k_circ == p.k and p.T_reference == p.T0


def test_every_field_is_declared_with_unit_and_description():
    schema = ThermalParams.schema()
    assert schema.names == [f.name for f in dataclasses.fields(ThermalParams)]
    for p in schema:
        assert p.unit and p.description and p.default == getattr(ThermalParams(), p.name) or p.is_unset(p.default)
    # the optional ones and what "not given" means for the solver
    assert {p.name: p.unset for p in schema if p.optional and p.unset is None} == {
        "k_x": None,
        "k_s": None,
        "n_T": None,
    }
    assert sorted(p.name for p in schema if p.optional and p.unset is not None) == ["T_ref", "T_root"]
    assert [p.name for p in schema if p.build_time] == ["n_x", "n_phi"]
    assert [p.name for p in schema if not p.fmi] == ["coupled"]


def test_negative_h_message():
    with pytest.raises(ParameterError) as exc:
        ThermalParams(h=-0.001).validate()
    assert str(exc.value) == "h = -0.001 m is out of range: must be > 0"
    assert isinstance(exc.value, ValueError)


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("epsilon", 1.5, "[0, 1]"),
        ("alpha_s", -0.1, "[0, 1]"),
        ("n_x", 0, ">= 1"),
        ("n_phi", 10, "multiple of 4"),
        ("n_phi", 4, ">= 8"),
        ("beta", math.nan, "finite"),
        ("beta", 2.0, "[-pi/2, pi/2]"),
        ("theta", 0.3, "[0.5, 1]"),
        ("T0", 0.0, "> 0"),
        ("T_med", -1.0, ">= 0"),
        ("S0", -1.0, ">= 0"),
        ("E", 0.0, "> 0"),
        ("R", math.inf, "finite"),
        ("k_x", -1.0, "> 0"),
    ],
)
def test_bad_values_name_the_parameter(name, value, fragment):
    with pytest.raises(ParameterError) as exc:
        ThermalModel(ThermalParams(**{name: value}))
    msg = str(exc.value)
    assert msg.startswith(f"{name} = {value}"), msg
    assert "out of range" in msg and fragment in msg, msg


def test_nan_allowed_for_root_and_reference():
    ThermalParams(T_root=math.nan, T_ref=math.nan).validate()
    ThermalParams(T_root=250.0, T_ref=300.0, k_x=1.0, k_s=20.0).validate()
