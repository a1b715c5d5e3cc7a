"""Command-line values with unit suffixes (thermoflutter.units.parse_value): conversion to SI and the dimension
check against the parameter's SI unit."""

from __future__ import annotations

import math

import pytest

from thermoflutter.units import BASE_UNITS, parse_value


@pytest.mark.parametrize("text, unit, si", [
    ("80deg", "rad", math.radians(80.0)),
    ("0.235mm", "m", 0.235e-3),
    ("590cm", "m", 5.9),
    ("70GPa", "Pa", 70e9),
    ("30rpm", "rad/s", math.pi),
    ("2%", "1", 0.02),
    ("5.8", "m", 5.8),  # a plain number is SI
])
def test_a_suffix_of_the_parameter_s_dimension_is_converted(text: str, unit: str, si: float) -> None:
    assert parse_value(text, "x", unit) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize("text, unit, given", [
    ("3kg", "m", "kg (kilograms)"),
    ("80deg", "m", "rad (radians)"),
    ("1Hz", "rad/s", "Hz (hertz)"),  # cycles or radians per second: ambiguous, refused
    ("5mm", "1", "m (metres)"),
    ("3s", "Pa", "s (seconds)"),
])
def test_a_suffix_of_another_dimension_is_an_error_naming_both_units(text: str, unit: str, given: str) -> None:
    with pytest.raises(ValueError) as err:
        parse_value(text, "structure.q", unit)
    msg = str(err.value)
    assert "structure.q" in msg and given in msg and f"is in {unit}" in msg


def test_every_unit_the_fmus_declare_has_base_exponents(dist) -> None:  # noqa: ANN001
    """The dimension check needs the base-unit exponents of every unit in the FMUs' model descriptions."""
    import zipfile
    from xml.etree import ElementTree as ET

    for fmu in dist.glob("*.fmu"):
        md = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
        for u in md.iter("Unit"):
            assert u.get("name") in BASE_UNITS, (fmu.name, u.get("name"))
