"""Composite booms end to end (issue 3): one TOML section drives both FMUs through SSP parameter sets;
the paper's Fig. 9 ([30/-30]s vs [45/-45]s graphite-epoxy, beta = 0, zeta = 0) through the coupled
co-simulation, the composite quasi-static deflection against the section's closed form, and
co-simulation = monolithic for a composite case."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from ssp_run import run_ssp

from thermoflutter.build import COMPOSITE_SYSTEMS, source_root
from thermoflutter.composite import composite_parameter_sets
from thermoflutter.ssp import read_ssv

ROOT = source_root()


def _cols(path: Path, *names: str) -> list[np.ndarray]:
    with open(path) as f:
        rows = list(csv.reader(f))
    head = [h.split(" [")[0] for h in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return [data[:, head.index(n)] for n in names]


_run = run_ssp


def test_committed_composite_parameter_sets_are_current() -> None:
    base_t = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    for pset, toml in COMPOSITE_SYSTEMS.items():
        th, st = composite_parameter_sets(ROOT / toml, base_t, base_s)
        got_t = read_ssv((ROOT / "ssp" / f"{pset}_thermal.ssv").read_bytes())
        got_s = read_ssv((ROOT / "ssp" / f"{pset}_structure.ssv").read_bytes())
        assert got_s["section_given"] is True
        for want, got in ((th, got_t), (st, got_s)):
            for k, v in want.items():
                assert got[k] == pytest.approx(v, rel=1e-12, abs=1e-300), (pset, k)


@pytest.fixture(scope="module")
def fig9(dist: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = {}
    for lay in ("30", "45"):
        path = tmp_path_factory.mktemp(f"fig9_{lay}") / "run.csv"
        _run(dist, f"gr_ep_{lay}_coupled.ssp", path, ["thermal.beta=0", "structure.zeta=0"], stop=200.0, step=0.1,
             record="all")
        out[lay] = path
    return out


def test_fig9_45_deflects_less_than_30_quasi_statically_and_dynamically(fig9: dict[str, Path]) -> None:
    """Ko & Kim Fig. 9: the [45/-45]s boom deflects less than the [30/-30]s boom, in the quasi-static path
    (mean over the last 100 s) and in the dynamic oscillation about it."""
    stats = {}
    for lay, path in fig9.items():
        t, v = _cols(path, "time", "structure.tip_V")
        late = t >= 100.0
        stats[lay] = (abs(v[late].mean()), 0.5 * np.ptp(v[late]))
    assert stats["45"][0] < stats["30"][0] and stats["45"][1] < stats["30"][1]
    assert stats["45"][0] < 0.5 * stats["30"][0]


@pytest.mark.parametrize("lay", ["30", "45"])
def test_composite_quasi_static_path_matches_the_section_closed_form(fig9: dict[str, Path], lay: str) -> None:
    """Uniform thermal curvature of the composite tube: kappa = M_T / a22 with M_T = n_T pi R^2 T_c
    (n_T the laminate's reduced axial thermal force, Librescu–Song eq. for M^T; structure-notes §2.6), tip
    deflection kappa L^2 / 2; the time mean over the last 100 s of the undamped co-simulation against the
    closed form with the mean first-harmonic temperature: within 3 %."""
    base_t = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    th, st = composite_parameter_sets(ROOT / COMPOSITE_SYSTEMS[f"gr_ep_{lay}"], base_t, base_s)
    n_st = 31
    cols = _cols(fig9[lay], "time", "structure.tip_V", *[f"thermal.T_pert[{i}]" for i in range(1, n_st + 1)])
    t, v, tp = cols[0], cols[1], np.array(cols[2:])
    late = t >= 100.0
    T_c = tp[:, late].mean()
    kappa = th["n_T"] * math.pi * th["R"] ** 2 * T_c / st["a[2,2]"]
    expected = -kappa * st["L"] ** 2 / 2
    assert v[late].mean() == pytest.approx(expected, rel=0.03)


def test_composite_cosimulation_equals_monolithic(dist: Path, tmp_path: Path) -> None:
    """The issue-2 equality for a composite boom ([30/-30]s, beta = 80 deg, 60 s): 1e-8 of the peak."""
    sets = ["thermal.beta=80deg"]
    a, b = tmp_path / "gs.csv", tmp_path / "mono.csv"
    _run(dist, "gr_ep_30_coupled.ssp", a, sets, stop=60.0, step=0.1, rtol=1e-10)
    _run(dist, "gr_ep_30_coupled.ssp", b, sets, stop=60.0, step=0.1, coupling="monolithic")
    (v1,), (v2,) = _cols(a, "structure.tip_V"), _cols(b, "structure.tip_V")
    peak = np.max(np.abs(v2))
    assert peak > 1e-3
    assert np.max(np.abs(v1 - v2)) / peak <= 1e-8
