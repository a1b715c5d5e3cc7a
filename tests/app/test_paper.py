"""`thermoflutter paper`: the paper's tables and figures computed from the models, each checked against the
reference its verdict names (the paper's numbers, eq. (15) in closed form, the mislabelled-mode argument).

The co-simulated figures (5-9, 12) are checked in tests/integration/test_paper_runs.py."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from thermoflutter.analysis.stability import eta_critical
from thermoflutter.paper import ITEMS, Context, booms, table1, write_item
from thermoflutter.paper.stability_figures import BETA_DEG, CASES


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("paper")


def _item(name: str, out: Path) -> dict:
    """One item written with --quick (the stability figures on 6 incidences instead of 18: the same functions)."""
    summary = write_item(ITEMS[name], Context(out, Path("dist"), quick=True))
    payload = json.loads((out / f"{name}.json").read_text())
    assert payload["status"] == summary["status"] and payload["verdict"] == summary["verdict"]
    for f in summary["files"]:
        assert Path(f).is_file() and Path(f).stat().st_size > 0
    return payload


def test_items_are_the_papers_tables_and_figures_in_order() -> None:
    assert list(ITEMS) == ["table1", *(f"fig{n}" for n in range(4, 17))]


@pytest.fixture(scope="module")
def t1(out: Path) -> dict:
    return _item("table1", out)


def test_table1_normalized_columns_match_the_paper(t1: dict) -> None:
    """The issue's acceptance: each column / its 0 deg value within 5 % rms over all entries, 15 % for every one;
    the Markdown and the rows carry all five computed columns."""
    c = t1["data"]["comparison"]
    assert c["normalized_rms"] <= 0.05 and c["normalized_max"] <= 0.15
    # the worst entry is the named one (the 90 deg third transverse mode: docs/paper.md explains it)
    assert c["worst_entry"]["column"] == "transverse_3" and c["worst_entry"]["ply_angle_deg"] == 90
    rows = t1["data"]["rows"]
    assert [r["ply_angle_deg"] for r in rows] == list(table1.ANGLES)
    assert all(set(r) == {"ply_angle_deg", *(f"{k}_rad_s" for k in table1.COLUMNS), *table1.COLUMNS} for r in rows)
    assert all(r[k] == r[f"{k}_rad_s"] for r in rows for k in table1.COLUMNS)
    assert t1["data"]["mesh_change_to_2n_el"] < 1e-4  # 3-node elements: the table is converged
    assert "| 45 |" in (Path(t1["files"][0]).parent / "table1.md").read_text()


def test_table1_second_lateral_column_is_the_third_transverse_mode(t1: dict) -> None:
    """The paper's "second lateral" / transverse fundamental is 17.37 at 0 deg; a clamped-free Euler-Bernoulli beam
    has (7.8548 / 1.8751)^2 = 17.55 for its third mode, and our box's third transverse mode gives the same ratio
    within 1 % (shear and rotary inertia lower it), while its second lateral mode is 20x the transverse fundamental."""
    r0 = t1["data"]["rows"][0]
    paper = table1.PAPER_PRESENT["transverse_3"][0] / table1.PAPER_PRESENT["transverse_1"][0]
    assert paper == pytest.approx(17.37, abs=0.01)
    assert (7.854757 / 1.875104) ** 2 == pytest.approx(17.55, abs=0.01)
    ours = r0["transverse_3_rad_s"] / r0["transverse_1_rad_s"]
    assert ours == pytest.approx(paper, rel=0.01)
    assert r0["lateral_2_rad_s"] / r0["transverse_1_rad_s"] > 20


def test_table1_level_is_reported_not_hidden(t1: dict) -> None:
    lev = t1["data"]["comparison"]["level_paper_over_ours"]
    assert 5.5 < lev["min"] <= lev["mean"] <= lev["max"] < 7.5
    assert f"{lev['min']:.2f}" in t1["verdict"]


def test_fig10_boundaries_are_eq15_and_least_stable_at_kappa_1(out: Path) -> None:
    d = _item("fig10", out)["data"]
    k = np.array(d["kappa"])
    for z, curve in d["eta_critical"].items():
        np.testing.assert_allclose(curve, eta_critical(k, float(z)), rtol=1e-14)
    step = 10 ** (5 / 400) - 1  # one grid step of the log-spaced kappa
    assert all(abs(v - 1.0) <= step for v in d["kappa_least_stable"].values())
    hst = d["points"][0]
    assert hst["kappa"] == pytest.approx(booms.stability(beta_deg=BETA_DEG)["kappa"], rel=1e-12)


def _zeta_root_residual(kappa: float, eta: float, zeta: float) -> float:
    """eq. (15) as an equality at zeta: 4 kappa zeta^2 + 2 (kappa^2 + 1) zeta - eta kappa, relative to eta kappa."""
    return (4 * kappa * zeta**2 + 2 * (kappa**2 + 1) * zeta - eta * kappa) / (eta * kappa)


def test_fig11_critical_damping_is_the_eq15_root_and_grows_with_length(out: Path) -> None:
    d = _item("fig11", out)["data"]
    z80 = []
    for c in d["curves"].values():
        for kappa, eta, zeta in zip(c["kappa"], c["eta"], c["zeta_critical"], strict=True):
            assert eta > 0 and abs(_zeta_root_residual(kappa, eta, zeta)) < 1e-9
        z80.append(c["zeta_critical"][c["beta_deg"].index(BETA_DEG)])
    assert all(a < b for a, b in zip(z80, z80[1:], strict=False))
    assert d["cases"]["A"]["stable"] and not d["cases"]["B"]["stable"]
    assert d["cases"]["A"]["zeta_critical"] < CASES["A"]["zeta"] < d["cases"]["B"]["zeta_critical"]


def test_fig13_and_14_are_computed_from_the_section_files(out: Path) -> None:
    d13 = _item("fig13", out)["data"]
    assert {c["layup"] for c in d13["curves"].values()} == {"[45/-45]s"}
    d14 = _item("fig14", out)
    kappas = d14["data"]["kappa_at_80deg"]
    assert set(kappas) == set(booms.LAYUPS)
    for name, kappa in kappas.items():
        assert kappa == pytest.approx(booms.stability(name, beta_deg=BETA_DEG)["kappa"], rel=1e-12)
    # [60/-60]s bends toward the sun (eta < 0): zeta_cr = 0 at every beta
    assert all(z == 0.0 for z in d14["data"]["curves"]["[60/-60]s"]["zeta_critical"])
    assert all(e < 0 for e in d14["data"]["curves"]["[60/-60]s"]["eta"])


def test_kappa_ratio_of_the_fig16_layups_is_the_papers() -> None:
    """In the paper's convention (angles from the contour s) kappa([60/-60]s) / kappa([45/-45]s) = 0.0532 / 0.0964:
    tau is the same for both walls, so the ratio is omega_1([45]) / omega_1([60]), a ratio of bending stiffnesses
    that the common level factor cancels; within 2 % (the issue's tolerance; measured 0.05 %)."""
    k60 = booms.stability("[60/-60]s")["kappa"]
    k45 = booms.stability("[45/-45]s")["kappa"]
    assert k60 / k45 == pytest.approx(0.0532 / 0.0964, rel=0.02)


def test_fig16_kappas_are_computed_and_reproduce_the_papers(out: Path) -> None:
    """The composite booms (HST tube, composite wall, no tip mass) linearized at the beta = 0 steady state give the
    paper's kappa = 0.0532 and 0.0964. The tolerance is the paper's rounding, 0.5 units of its last digit (<= 1 %);
    our density, 1590 kg/m3, is assumed (the paper gives none) and kappa ~ rho^-1/2. With the HST tip mass
    (1.734 kg) kappa would be 6.9x larger: the level factor of the earlier composite systems."""
    d = _item("fig16", out)["data"]
    for name, kappa in d["kappa"].items():
        assert kappa == pytest.approx(booms.stability(name, beta_deg=0.0)["kappa"], rel=1e-12)
        assert abs(kappa - d["paper_kappa"][name]) <= 0.5e-4
        with_tip = booms.stability(name, beta_deg=0.0, tip_mass=1.734)["kappa"]
        assert with_tip / kappa == pytest.approx(6.94, rel=0.01)  # omega_1 without / with the tip mass
    # the flutter branches cross at 1 - sqrt(kappa1 kappa2) (docs/theory.md §T8): within the 5e-4 mu grid step
    k1, k2 = d["kappa"].values()
    assert d["mu_crossing"] == pytest.approx(1 - math.sqrt(k1 * k2), abs=1e-3)


def test_fig15_band_closes_at_the_pinch_speed(out: Path) -> None:
    """The stable band starts at eq. (15) at mu = 0 and closes at mu = omega_f = sqrt(1 + 2 zeta kappa): the
    paper's 'unconditionally unstable' at mu ~ 1; HST kappa at the beta = 0 steady state is the paper's 0.0353."""
    d = _item("fig15", out)["data"]
    assert d["hst"]["kappa"] == pytest.approx(0.0353, abs=0.5e-4)
    for f in d["facts"].values():
        assert f["eta_plus_mu0"] == pytest.approx(f["eq15"], rel=1e-8)
        assert f["narrows_on_0_1"]
        assert f["stable_width_at_pinch"] < 1e-6
        assert f["sliver_over_eq15"] < 5e-3


def test_cli_lists_the_items_on_bad_input() -> None:
    p = subprocess.run(
        [sys.executable, "-m", "thermoflutter.app.cli", "paper", "fig99"], capture_output=True, text=True, check=False
    )
    assert p.returncode == 2
    assert "fig99" in p.stderr and "table1" in p.stderr and "fig16" in p.stderr


def test_cli_table1_json_prints_the_rows(tmp_path: Path) -> None:
    p = subprocess.run(
        [sys.executable, "-m", "thermoflutter.app.cli", "paper", "table1", "--out", str(tmp_path), "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [r["ply_angle_deg"] for r in rows] == [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0]
    assert rows[6]["transverse_3_rad_s"] > rows[0]["transverse_3_rad_s"]
    assert {"table1.png", "table1.json", "table1.md"} <= {f.name for f in tmp_path.iterdir()}


def test_without_matplotlib_the_data_and_verdicts_are_still_written(tmp_path: Path, monkeypatch) -> None:
    """`paper table1 --json` must work in an install without the [plot] extra: no PNG, the rest as usual."""
    from thermoflutter.paper import registry

    monkeypatch.setattr(registry, "plots_available", lambda: False)
    summary = write_item(ITEMS["fig10"], Context(tmp_path, Path("dist"), quick=True))
    assert not (tmp_path / "fig10.png").exists()
    assert "fig10.png" in summary["figures_skipped"] and "thermoflutter[plot]" in summary["figures_skipped"]
    assert json.loads((tmp_path / "fig10.json").read_text())["status"] == "reproduced"
