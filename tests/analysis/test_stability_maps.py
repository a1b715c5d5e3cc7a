"""Stability maps (Ko & Kim Figs. 10, 11, 13-16): consistent with the criterion they plot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from thermoflutter.analysis.stability import eta_critical
from thermoflutter.analysis.stability_maps import figure_data, spinning_boundary


def test_fig10_and_11_points_and_the_length_trend() -> None:
    d10 = figure_data(10)
    assert d10["points"][0]["kappa"] == pytest.approx(0.0337, rel=0.02)
    for z, ec in d10["eta_critical"].items():
        k = np.array(d10["kappa"])
        assert np.allclose(ec, eta_critical(k, float(z)), rtol=1e-12)
    pts = figure_data(11)["points"]
    # longer booms: slower structure (larger kappa for the same tau) and larger eta (B grows with L)
    assert all(a["kappa"] < b["kappa"] and a["eta"] < b["eta"] for a, b in zip(pts, pts[1:], strict=False))


def test_fig14_layups_are_all_computed() -> None:
    pts = {p["label"]: p for p in figure_data(14)["points"]}
    assert set(pts) == {"[30/-30]s", "[45/-45]s", "[60/-60]s", "[0/45/-45/90]s"}
    assert all(math.isfinite(p["kappa"]) and p["kappa"] > 0 for p in pts.values())


def test_spinning_boundary_tends_to_the_nonspinning_one_and_collapses_at_mu_1() -> None:
    kappa, zeta = 0.0353, 1e-3
    # KK at small mu: the heating perturbation is the in-plane one, so the boundary tends to eq. (15)
    assert spinning_boundary(kappa, zeta, 0.01, +1) == pytest.approx(eta_critical(kappa, zeta), rel=0.02)
    assert spinning_boundary(kappa, zeta, 1.0, +1) < eta_critical(kappa, zeta) / 100
    assert spinning_boundary(kappa, zeta, 1.0, -1) == 0.0
