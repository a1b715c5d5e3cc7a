"""Command-line values with unit suffixes (thermoflutter.io.units.parse_value): conversion to SI and the dimension
check against the parameter's SI unit."""

from __future__ import annotations

import math

import pytest

from thermoflutter.io.units import base_units, fmi_base_unit, parse_value, pint_unit


@pytest.mark.parametrize(
    "text, unit, si",
    [
        ("80deg", "rad", math.radians(80.0)),
        ("0.235mm", "m", 0.235e-3),
        ("590cm", "m", 5.9),
        ("70GPa", "Pa", 70e9),
        ("30rpm", "rad/s", math.pi),
        ("2%", "1", 0.02),
        ("5.8", "m", 5.8),  # a plain number is SI
    ],
)
def test_a_suffix_of_the_parameter_s_dimension_is_converted(text: str, unit: str, si: float) -> None:
    assert parse_value(text, "x", unit) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    "text, unit",
    [
        ("3kg", "m"),
        ("80deg", "m"),
        ("1Hz", "rad/s"),  # cycles or radians per second: ambiguous, refused
        ("5mm", "1"),
        ("3s", "Pa"),
        ("2%", "rad"),  # a pure number is no angle
    ],
)
def test_a_unit_of_another_dimension_is_an_error_naming_both_units(text: str, unit: str) -> None:
    with pytest.raises(ValueError) as err:
        parse_value(text, "structure.q", unit)
    msg = str(err.value)
    given = text.lstrip("0123456789.")
    assert "structure.q" in msg and repr(given) in msg and f"is in {unit}" in msg, msg


@pytest.mark.parametrize(
    "text, unit, si",
    [
        ("20degC", "K", 293.15),  # an offset unit, converted as a temperature
        ("2.5 GPa", "Pa", 2.5e9),
        ("1350 W/m**2", "W/m2", 1350.0),
        ("16.61 W/(m*K)", "W/(m.K)", 16.61),
    ],
)
def test_compound_and_offset_units_convert(text: str, unit: str, si: float) -> None:
    assert parse_value(text, "x", unit) == pytest.approx(si, rel=1e-14)


def test_an_unknown_unit_is_an_error_naming_the_parameter() -> None:
    with pytest.raises(ValueError, match=r"thermal\.L = '3furlongz': unknown unit 'furlongz'"):
        parse_value("3furlongz", "thermal.L", "m")


# base-unit exponents (kg, m, s, K, rad) worked out by hand, the oracle of the pint-derived ones
_BY_HAND = {
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "W/(m2.K4)": {"kg": 1, "s": -3, "K": -4},
    "J/(kg.K)": {"m": 2, "s": -2, "K": -1},
    "N/(m.K)": {"kg": 1, "s": -2, "K": -1},
    "kg.m3": {"kg": 1, "m": 3},
    "N.m4": {"kg": 1, "m": 5, "s": -2},
    "rad/s": {"rad": 1, "s": -1},
    "1/K": {"K": -1},
    "1": {},
}


@pytest.mark.parametrize("unit", sorted(_BY_HAND))
def test_base_unit_exponents_match_the_hand_derivation(unit: str) -> None:
    assert base_units(unit) == (_BY_HAND[unit], 1.0)
    assert pint_unit("W/(m2.K4)") == "W/(m**2*K**4)"


def test_every_unit_the_fmus_declare_has_its_base_unit_definition(dist) -> None:
    """The model descriptions' UnitDefinitions carry the BaseUnit exponents of every unit they use, as
    derived from pint, and only coherent SI units (factor 1)."""
    import zipfile
    from xml.etree import ElementTree as ET

    seen = 0
    for fmu in dist.glob("*.fmu"):
        md = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
        for u in md.iter("Unit"):
            base = u.find("BaseUnit")
            assert base is not None and dict(base.attrib) == fmi_base_unit(u.get("name")), (fmu.name, u.get("name"))
            assert "factor" not in base.attrib
            seen += 1
    assert seen >= 20


def test_every_fmu_states_the_package_version_as_its_model_version(dist) -> None:
    """An importer tells builds apart by the model description's ``version``: the package's, which is also the
    one pyproject.toml declares (one version, stated twice only here)."""
    import tomllib
    import zipfile
    from pathlib import Path
    from xml.etree import ElementTree as ET

    from thermoflutter import __version__

    pyproject = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    assert pyproject["project"]["version"] == __version__
    fmus = sorted(dist.glob("*.fmu"))
    assert len(fmus) >= 4
    for fmu in fmus:
        md = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
        assert md.get("version") == __version__, fmu.name
