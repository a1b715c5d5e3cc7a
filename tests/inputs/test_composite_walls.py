"""Composite parameter sets refuse the walls whose thermal loads the thermal interface cannot carry (it carries
n_T only): an unsymmetric stack (thermal moment m_T) and an unbalanced one (thermal shear n_sT)."""

from __future__ import annotations

from pathlib import Path

import pytest

from thermoflutter.app.build import source_root
from thermoflutter.io.composite import composite_parameter_sets, layup_description
from thermoflutter.io.sections import SectionFileError
from thermoflutter.io.ssp import read_ssv

ROOT = source_root()
TUBE = ROOT / "examples" / "sections" / "gr_ep_tube_45.toml"


def _sets(tmp_path: Path, stacking: str, ply: str = "5.875e-5"):
    text = TUBE.read_text().replace('stacking = "[45/-45]s"', f'stacking = "{stacking}"')
    toml = tmp_path / "tube.toml"
    toml.write_text(text)
    base_t = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    return composite_parameter_sets(toml, base_t, base_s)


def test_balanced_symmetric_wall_is_accepted(tmp_path: Path) -> None:
    th, st = _sets(tmp_path, "[30/-30]s")
    assert th["n_T"] > 0 and st["section_given"] is True


def test_unbalanced_wall_is_refused_naming_the_shear_resultant(tmp_path: Path) -> None:
    with pytest.raises(SectionFileError, match=r"n_sT = -?\d.*unbalanced"):
        _sets(tmp_path, "[30]4")


def test_unsymmetric_wall_is_refused_naming_the_moment_resultant(tmp_path: Path) -> None:
    with pytest.raises(SectionFileError, match=r"m_T = .*unsymmetric"):
        _sets(tmp_path, "[0/90]2")


def test_layup_description_spells_out_the_convention() -> None:
    assert layup_description(TUBE).startswith("[45/-45]s, ply angles from the contour s toward the beam axis")
    box = ROOT / "examples" / "sections" / "chandra_cus_box.toml"
    assert "from the beam axis" in layup_description(box)
