"""Composite booms end to end: one TOML section drives both FMUs through SSP parameter sets;
the paper's Fig. 9 ([30/-30]s vs [45/-45]s graphite-epoxy in the paper's convention, ply angles from the
contour s; beta = 0, zeta = 0) through the coupled co-simulation, the composite quasi-static deflection against
the section's closed form, and co-simulation = monolithic for a composite case."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from ssp_run import run_ssp

from beam_fe.coefficients import coefficient_names
from beam_fe.thinwall import CircularSection
from thermoflutter import SimulationResult
from thermoflutter.app.build import COMPOSITE_SYSTEMS, composite_sets, source_root
from thermoflutter.io.ssp import read_ssv

ROOT = source_root()


def _cols(result: SimulationResult, *names: str) -> list[np.ndarray]:
    return [result.time if n == "time" else result[n] for n in names]


_run = run_ssp


# Currency of the committed composite parameter sets: which differences are round-off.
#
# A section coefficient a_ij is a contour quadrature (beam_fe.thinwall.section_properties):
#   a_ij = sum_p w_p [ sum_kl P_pki Kw_kl P_plj + A44 g_pi g_pj ],
# 2 x CircularSection.default_gauss = 64 Gauss points p and 16 + 1 wall terms each: N = 1088 products of a
# few rounded factors. Floating-point summation in any order (einsum's order depends on the SIMD path) errs
# by at most ~N eps sum|terms| (Higham, Accuracy and Stability, sec. 4.2), and the inputs (cos/sin of the
# contour angle and of the ply angles, the 4-ply sums and the N_ss condensation of Kw, the centroid shift,
# psi, F_w) add a few tens of eps per term. Many a_ij vanish in exact arithmetic for a CUS tube of a balanced
# symmetric laminate (a12, a13, a23, a17, a24, a35, a47, ..., and a66 and the warping inertia, since F_w = 0
# and a(s) = 0 on a circle): their floating-point values are only that round-off, e.g. a23 ~ 2e-15 N m^2
# next to a22 = 58 N m^2, and differ between machines (committed 1.99972466861e-15, another machine
# 1.99972465537e-15), so no relative tolerance can compare them. The scale of the round-off is sum|terms|.
# In units where every entry is a force, a_ij / R^e_ij (e_ij the length power of its unit, N.m^e: the strain's
# lever arm is R for bending and twist, R^2 for warping), a thin wall (h << R) has sum|terms| <= R^e_ij
# max_kl |a_kl| / R^e_kl: membrane terms have |P_ki| <= R^L_i and the wall-bending terms are (h/R)^2 smaller
# (checked for both tubes: the ratio is 1.0, reached on the diagonal). So every stiffness entry is compared with
#   |got - want| <= C eps R^e_ij max_kl |a_kl / R^e_kl|,  C = 2 N,
# the factor 2 covering the input errors; the inertia terms (sums of m0 x^2, m0 F_w^2, ...) likewise with the
# scale m R^2 (rotary, polar) and m R^4 (warping). That is 5e-13 (2e-12 for [45/-45]s) of the largest entry
# and < 1e-11 of every non-zero diagonal one; the differences between machines are ~1e-8 of it (a worst-case
# bound), and a real change of the section fails by far (a ply angle turned by 1e-4 deg moves a11 by 1e-5,
# 2e7 tolerances; the test below). The committed files keep the round-off values as computed (zeroing them
# in write_ssp_sources would change the numbers the FMUs read; the comparison, not the data, was at fault).
# The other values (n_T, k_s, c, ...) are non-zero results of O(100) flops with at most a 16-fold
# cancellation (n_T = 20.6 - 18.1 N/(m K) for [45/-45]s): relative 1e-12 (4500 eps) is well above their
# round-off.
_EPS = float(np.finfo(float).eps)
_C_ROUNDOFF = 2 * 17 * 2 * CircularSection.default_gauss
_INERTIA_R_POWER = {"rotary_inertia_V": 2, "rotary_inertia_W": 2, "polar_inertia": 2, "warping_inertia": 4}


def _length_power(unit: str) -> int:
    """e of a stiffness unit N.m^e ("N", "N.m", "N.m2", ...)."""
    return 0 if unit == "N" else int(unit.removeprefix("N.m") or 1)


def _absolute_tolerances(structure: dict) -> dict[str, float]:
    """Round-off tolerance (absolute, SI) of every section coefficient of a structural parameter set."""
    R = structure["R"]
    power = {k: _length_power(unit) for k, (unit, _d) in coefficient_names().items() if k.startswith("a[")}
    force_scale = max(abs(structure[k]) / R**e for k, e in power.items())
    tol = {k: _C_ROUNDOFF * _EPS * force_scale * R**e for k, e in power.items()}
    tol.update({k: _C_ROUNDOFF * _EPS * structure["mass_per_length"] * R**e for k, e in _INERTIA_R_POWER.items()})
    return tol


def _stale_entries(want: dict, got: dict, tol: dict[str, float]) -> list[tuple[str, object, object]]:
    """(name, committed, recomputed) of every value of ``want`` that ``got`` does not reproduce."""
    bad = []
    for k, v in want.items():
        if k in tol:
            same = abs(got[k] - v) <= tol[k]
        else:
            same = got[k] == pytest.approx(v, rel=1e-12, abs=1e-300)
        if not same:
            bad.append((k, got[k], v))
    return bad


def _recomputed(toml: Path) -> tuple[dict, dict]:
    base_t = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    return composite_sets(toml, base_t, base_s)


def test_committed_composite_parameter_sets_are_current() -> None:
    for pset, toml in COMPOSITE_SYSTEMS.items():
        th, st = _recomputed(ROOT / toml)
        got_t = read_ssv((ROOT / "ssp" / f"{pset}_thermal.ssv").read_bytes())
        got_s = read_ssv((ROOT / "ssp" / f"{pset}_structure.ssv").read_bytes())
        assert got_s["section_given"] is True
        tol = _absolute_tolerances(st)
        assert max(tol[f"a[{i},{i}]"] / st[f"a[{i},{i}]"] for i in (1, 2, 3, 4, 5, 7)) < 1e-11
        assert _stale_entries(th, got_t, {}) == [], pset
        assert _stale_entries(st, got_s, tol) == [], pset


def test_the_currency_check_fails_for_a_changed_ply_angle(tmp_path: Path) -> None:
    """The round-off tolerances above still see a real change: [30/-30]s turned by 1e-4 deg."""
    text = (ROOT / COMPOSITE_SYSTEMS["gr_ep_30"]).read_text()
    assert '"[30/-30]s"' in text
    toml = tmp_path / "turned.toml"
    toml.write_text(text.replace('"[30/-30]s"', '"[30.0001/-30.0001]s"'))
    th, st = _recomputed(toml)
    got_t = read_ssv((ROOT / "ssp" / "gr_ep_30_thermal.ssv").read_bytes())
    got_s = read_ssv((ROOT / "ssp" / "gr_ep_30_structure.ssv").read_bytes())
    stale = {k for k, _got, _want in _stale_entries(st, got_s, _absolute_tolerances(st))}
    assert {"a[1,1]", "a[2,2]", "a[3,3]", "a[4,4]", "a[5,5]", "a[7,7]"} <= stale
    assert "n_T" in {k for k, _got, _want in _stale_entries(th, got_t, {})}


@pytest.fixture(scope="module")
def fig9(dist: Path) -> dict[str, SimulationResult]:
    return {
        lay: _run(
            dist,
            f"gr_ep_{lay}_coupled.ssp",
            None,
            ["thermal.beta=0", "structure.zeta=0"],
            stop=200.0,
            step=0.1,
            record="all",
        )
        for lay in ("30", "45")
    }


def test_fig9_45_deflects_less_than_30_quasi_statically_and_dynamically(fig9: dict[str, SimulationResult]) -> None:
    """Ko & Kim Fig. 9: the [45/-45]s boom deflects less than the [30/-30]s boom (fibres 60 deg from the axis), in
    the quasi-static path (mean over the last 100 s) and in the dynamic oscillation about it; both bend away from
    the sun (V < 0: their effective axial CTEs are positive, docs/paper.md)."""
    stats = {}
    for lay, path in fig9.items():
        t, v = _cols(path, "time", "structure.tip_V")
        late = t >= 100.0
        stats[lay] = (abs(v[late].mean()), 0.5 * np.ptp(v[late]))
    assert stats["45"][0] < stats["30"][0] and stats["45"][1] < stats["30"][1]
    assert stats["45"][0] < 0.5 * stats["30"][0]
    for path in fig9.values():
        t, v = _cols(path, "time", "structure.tip_V")
        assert v[t >= 100.0].mean() < 0.0


@pytest.mark.parametrize("lay", ["30", "45"])
def test_composite_quasi_static_path_matches_the_section_closed_form(
    fig9: dict[str, SimulationResult], lay: str
) -> None:
    """Uniform thermal curvature of the composite tube: kappa = M_T / a22 with M_T = n_T pi R^2 T_c
    (n_T the laminate's reduced axial thermal force, Librescu–Song eq. for M^T; docs/theory.md), tip
    deflection kappa L^2 / 2; the time mean over the last 100 s of the undamped co-simulation against the
    closed form with the mean first-harmonic temperature: within 3 %."""
    base_t = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    th, st = composite_sets(ROOT / COMPOSITE_SYSTEMS[f"gr_ep_{lay}"], base_t, base_s)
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
    a = _run(dist, "gr_ep_30_coupled.ssp", None, sets, stop=60.0, step=0.1, rtol=1e-10)
    b = _run(dist, "gr_ep_30_coupled.ssp", None, sets, stop=60.0, step=0.1, coupling="monolithic")
    (v1,), (v2,) = _cols(a, "structure.tip_V"), _cols(b, "structure.tip_V")
    peak = np.max(np.abs(v2))
    assert peak > 1e-3
    assert np.max(np.abs(v1 - v2)) / peak <= 1e-8
