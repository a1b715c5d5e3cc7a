"""CouplingOptions' field declarations: every field documented (help, unit, flag), the documented ranges the
ones validate() enforces, and a command line generated from option_fields() reproduces the defaults."""

from __future__ import annotations

import argparse
import dataclasses
import re
from typing import Any

import pytest

from cosim_master import CouplingOptions
from cosim_master.options import option_fields

# cli=False: the command line's own flags
SET_OTHERWISE = {"scheme", "iterative", "order", "on_nonconvergence", "integrator_order"}


def test_option_fields_are_the_dataclass_fields_in_order() -> None:
    fields = option_fields()
    assert [f.name for f in fields] == [f.name for f in dataclasses.fields(CouplingOptions)]
    defaults = CouplingOptions()
    assert all(f.default == getattr(defaults, f.name) for f in fields)


def test_every_field_has_help_and_a_unique_flag_and_numbers_have_a_unit() -> None:
    flags = []
    for f in option_fields():
        meta = f.metadata
        assert isinstance(meta.get("help"), str) and len(meta["help"]) > 20, f.name
        assert "default" not in meta["help"].split("(")[0], f.name  # the default is the field's, not the text's
        flags.append(meta["flag"])
        assert meta["flag"].startswith("--"), f.name
        numeric = meta.get("type") is float or (isinstance(f.default, (int, float)) and not isinstance(f.default, bool))
        assert ("unit" in meta) == numeric, f.name
        if "choices" in meta:
            assert f.default in meta["choices"], f.name
        assert (meta.get("cli") is False) == (f.name in SET_OTHERWISE), f.name
        if f.name not in SET_OTHERWISE:
            assert meta["flag"] == "--" + f.name.replace("_", "-")
    assert len(set(flags)) == len(flags)


def test_order_and_integrator_order_say_what_they_order() -> None:
    meta = {f.name: f.metadata for f in option_fields()}
    assert "Gauss-Seidel order of the components" in meta["order"]["help"]
    assert "order of the components' time integrators" in meta["integrator_order"]["help"]


def _ranges() -> list[tuple[str, str, float, float, str]]:
    """(field, left bracket, low, high, right bracket) of every ``in [a, b]``-style range in the help texts."""
    out = []
    for f in option_fields():
        m = re.search(r"in ([\[(])([0-9.e-]+), ([0-9.e-]+)([\])])", f.metadata["help"])
        if m:
            out.append((f.name, m.group(1), float(m.group(2)), float(m.group(3)), m.group(4)))
    return out


def _bounds() -> list[tuple[str, str, float, bool]]:
    """(field, '>=' or '>', bound, integer) of every one-sided bound in the help texts."""
    out = []
    for f in option_fields():
        m = re.search(r"(an integer )?(>=|>) ([0-9.]+)", f.metadata["help"])
        if m:
            out.append((f.name, m.group(2), float(m.group(3)), m.group(1) is not None))
    return out


def _valid(**kw: Any) -> bool:
    try:
        CouplingOptions(**kw).validate()
    except ValueError:
        return False
    return True


@pytest.mark.parametrize("name, left, low, high, right", _ranges())
def test_documented_intervals_are_the_validated_ones(name: str, left: str, low: float, high: float, right: str) -> None:
    eps = 1e-9
    assert _valid(**{name: low}) == (left == "[")
    assert _valid(**{name: high}) == (right == "]")
    assert _valid(**{name: (low + high) / 2})
    assert not _valid(**{name: low - eps}) and not _valid(**{name: high + eps})


@pytest.mark.parametrize("name, op, bound, integer", _bounds())
def test_documented_bounds_are_the_validated_ones(name: str, op: str, bound: float, integer: bool) -> None:
    b: float = int(bound) if integer else bound
    assert _valid(**{name: b}) == (op == ">=")
    assert _valid(**{name: b + 1})
    assert not _valid(**{name: b - 1 if integer else b - 1e-9})
    if integer:
        assert not _valid(**{name: b + 0.5})


def test_a_command_line_generated_from_the_fields_gives_the_defaults_and_parses_its_flags() -> None:
    parser = argparse.ArgumentParser()
    generated = [f for f in option_fields() if f.metadata.get("cli") is not False]
    for f in generated:
        meta = f.metadata
        if isinstance(f.default, bool):
            parser.add_argument(meta["flag"], dest=f.name, action="store_true", help=meta["help"])
        else:
            parser.add_argument(
                meta["flag"],
                dest=f.name,
                default=f.default,
                choices=meta.get("choices"),
                type=meta.get("type") or type(f.default),
                help=meta["help"],
            )
    args = vars(parser.parse_args([]))
    assert CouplingOptions(**args) == CouplingOptions()
    args = vars(
        parser.parse_args(
            ["--rtol", "1e-6", "--acceleration", "aitken", "--min-step", "0.01", "--step-cut", "--extrapolation", "0"]
        )
    )
    opts = CouplingOptions(**args)
    opts.validate()
    assert (opts.rtol, opts.acceleration, opts.min_step, opts.step_cut, opts.extrapolation) == (
        1e-6,
        "aitken",
        0.01,
        True,
        0,
    )
