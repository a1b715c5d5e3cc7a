"""``thermoflutter section``: TOML cross sections as a user writes them, against published stiffnesses, and
bad section files rejected with the culprit named."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "sections"


def tf(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "thermoflutter.app.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_chandra_cus_box_against_vabs() -> None:
    """Chandra & Chopra CUS [15]6 box; VABS stiffnesses (docs/theory.md §S5) in SI: EA 6.392e6 N,
    extension-twist 1.2135e4 N m (0.5 %), GJ 48.18, flap 190.0, lag 495.0 N m^2 (5 %)."""
    p = tf("section", str(EXAMPLES / "chandra_cus_box.toml"), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["dofs"] == ["extension", "bending_V", "bending_W", "shear_V", "shear_W", "warping", "twist"]
    assert len(d["a"]) == 7 and all(len(r) == 7 for r in d["a"])
    assert d["EA"] == pytest.approx(6.392e6, rel=5e-3)
    assert abs(d["extension_twist"]) == pytest.approx(1.2135e4, rel=5e-3)
    assert d["GJ"] == pytest.approx(48.18, rel=0.05)
    assert d["EI_transverse"] == pytest.approx(190.0, rel=0.05)
    assert d["EI_lateral"] == pytest.approx(495.0, rel=0.05)
    a = d["a"]
    assert a[0][6] == a[6][0] and a[1][4] == a[4][1]  # symmetric, CUS couplings present
    assert a[0][3] == 0.0 and a[2][6] == 0.0  # CAS couplings absent


@pytest.mark.parametrize("name", ["gr_ep_tube_60.toml", "gr_ep_tube_45.toml", "cas_box.toml"])
def test_examples_compute_and_print(name: str) -> None:
    p = tf("section", str(EXAMPLES / name))
    assert p.returncode == 0, p.stderr
    assert "EA" in p.stdout and "stiffness matrix a" in p.stdout


def test_symmetric_balanced_tube_is_uncoupled_and_45_is_softer_in_bending_than_60() -> None:
    """[60/-60]s in the paper's convention (angles from the contour s) has its fibres 30 deg from the axis:
    stiffer in bending and softer in torsion than [45/-45]s."""
    d30 = json.loads(tf("section", str(EXAMPLES / "gr_ep_tube_60.toml"), "--json").stdout)
    assert d30["stacking"].startswith("[60/-60]s, ply angles from the contour s")
    d45 = json.loads(tf("section", str(EXAMPLES / "gr_ep_tube_45.toml"), "--json").stdout)
    for d in (d30, d45):
        assert abs(d["extension_twist"]) < 1e-9 * (d["EA"] * d["GJ"]) ** 0.5
        assert d["EI_lateral"] == pytest.approx(d["EI_transverse"], rel=1e-12)
    assert d45["EI_lateral"] < d30["EI_lateral"] and d45["GJ"] > d30["GJ"]


BAD = {
    "stacking": ("[laminate]\nmaterial = 'm'\nstacking = '[45/-45'\nply_thickness = 1e-4\n", "45/-45"),
    "thickness": ("[laminate]\nmaterial = 'm'\nstacking = '[45/-45]s'\nply_thickness = -1e-4\n", "thickness"),
    "width": ("[laminate]\nmaterial = 'm'\nstacking = '[45/-45]s'\nply_thickness = 1e-4\n", "width"),
    "nu12": ("[laminate]\nmaterial = 'm'\nstacking = '[45/-45]s'\nply_thickness = 1e-4\n", "nu12"),
    "material": ("[laminate]\nmaterial = 'nope'\nstacking = '[45]'\nply_thickness = 1e-4\n", "nope"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_section_files_name_the_culprit(tmp_path: Path, case: str) -> None:
    body, culprit = BAD[case]
    width = 0.0 if case == "width" else 0.05
    nu = 4.0 if case == "nu12" else 0.3  # 1 - nu12^2 E2/E1 < 0 for nu12 > sqrt(14)
    text = (
        f"[section]\nshape = 'box'\nwidth = {width}\nheight = 0.02\n\n"
        f"[materials.m]\nE1 = 1.4e11\nE2 = 1e10\nG12 = 5e9\nnu12 = {nu}\nrho = 1600.0\n\n" + body
    )
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = tf("section", str(f))
    assert p.returncode == 2, p.stdout
    assert culprit in p.stderr and "Traceback" not in p.stderr


def test_shear_flow_model_brings_the_shear_terms_to_vabs() -> None:
    """shear_model = "shear-flow" (beam_fe.shearflow): the Chandra box's transverse shear stiffnesses against
    VABS S22 = 9.026e4 lb = 4.0149e5 N and S33 = 3.941e4 lb = 1.7531e5 N within 10 % (Librescu's form is 41 % and
    161 % too stiff), bending within 5 %."""
    d = json.loads(tf("section", str(EXAMPLES / "chandra_cus_box_shearflow.toml"), "--json").stdout)
    lb = 4.4482216152605
    assert d["shear_model"] == "shear-flow"
    assert d["GA_lateral"] == pytest.approx(9.026e4 * lb, rel=0.10)
    assert d["GA_transverse"] == pytest.approx(3.941e4 * lb, rel=0.10)
    assert d["EI_lateral"] == pytest.approx(495.0, rel=0.05) and d["EI_transverse"] == pytest.approx(190.0, rel=0.05)
    assert d["EA"] == pytest.approx(6.392e6, rel=5e-3)
