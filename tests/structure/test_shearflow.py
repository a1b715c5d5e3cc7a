"""Shear-flow (flexibility) Timoshenko stiffness of closed thin-walled sections (beam_fe.shearflow).

References: docs/theory.md §S5 (VABS CUS box), §S2 (Librescu a_ij); Megson / Kollar & Springer shear-flow method;
abdbeam 0.2.1 (Kollar & Springer closed-section CLT) as an independent oracle for the shear-condensed 4x4.
"""

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from abdbeam_oracle import abdbeam_4x4, in_abdbeam_order

from beam_fe.laminate import Laminate, Material, Ply, parse_stacking
from beam_fe.shearflow import (
    STRAIN_NAMES_6,
    ShearFlowError,
    classical_from_6x6,
    shear_flow_compliance,
    shear_flow_fields,
    shear_flow_stiffness,
    timoshenko_7x7,
)
from beam_fe.thinwall import STRAIN_NAMES_7, BoxSection, CircularSection, SectionError, section_properties
from thermoflutter.io.sections import load_section

E, NU, RHO = 70e9, 0.3, 2700.0
G = E / (2 * (1 + NU))
H = 1.0e-3
LB, IN = 4.4482216152605, 0.0254
SECTIONS = Path(__file__).resolve().parents[2] / "examples" / "sections"
IDX6 = [0, 1, 2, 3, 4, 6]  # STRAIN_NAMES_6 inside STRAIN_NAMES_7


def iso_lam(h=H):
    return Laminate([Ply(Material.isotropic("Al", E, NU, RHO), h, 0.0)])


@pytest.fixture
def gy70():
    return Material("GY70/339", 294e9, 6.4e9, 4.9e9, 0.23, 1590.0)


def section(name):
    """An examples/sections TOML, or "chandra_cas_box": the Chandra box geometry and [15]6 wall with layup="CAS"."""
    if name == "chandra_cas_box":
        cus = section("chandra_cus_box")
        return BoxSection(cus.width, cus.height, cus.walls["top"], layup="CAS")
    sec, _ = load_section(SECTIONS / f"{name}.toml")
    return sec


def librescu6(sec):
    return section_properties(sec).a[np.ix_(IDX6, IDX6)]


def significant(a, rel=1e-6):
    d = np.sqrt(np.abs(np.diag(a)))
    return np.abs(a) > rel * np.outer(d, d)


def box_shear_closed_form(w, d, g, h):
    """Thin isotropic box, shear force along the height d (walls w along the force's normal), from the shear flow
    q = Q h / I * g(s) of the cut-at-the-flange-midpoint solution (zero torque about the centroid):
    flanges g = d y / 2 (0 <= y <= w/2), webs g = d w / 4 + (d^2/4 - z^2) / 2, I = h (w d^2/2 + d^3/6);
    oint g^2 ds = d^2 w^3/24 + d^3 w^2/8 + d^4 w/12 + d^5/60, GA = G I^2 / (h oint g^2 ds).
    Square box (w = d): GA = 5/3 G h d = (5/12) G A, Cowper's thin square tube at nu = 0."""
    i_h = w * d**2 / 2 + d**3 / 6
    s = d**2 * w**3 / 24 + d**3 * w**2 / 8 + d**4 * w / 12 + d**5 / 60
    return g * h * i_h**2 / s


def test_isotropic_tube_closed_forms():
    """Thin isotropic tube: GA = G A / 2 (A = 2 pi R h, shear factor 1/2) for both shear directions (1e-10);
    EA, EI, GJ equal section_properties (1e-10: the plate terms pi R K44, 4 oint K53 are Librescu's); membrane
    only (wall_bending="none"): EI = pi R^3 E h, GJ = Bredt 4 A_c^2 G h / (2 pi R); no couplings."""
    R = 0.0125
    sec = CircularSection(R, iso_lam())
    k = shear_flow_stiffness(sec)
    sp = section_properties(sec)
    assert k.shape == (6, 6) and len(STRAIN_NAMES_6) == 6
    area = 2 * math.pi * R * H
    assert k[3, 3] == pytest.approx(G * area / 2, rel=1e-10)
    assert k[4, 4] == pytest.approx(G * area / 2, rel=1e-10)
    for i, j in ((0, 0), (1, 1), (2, 2), (5, 5)):
        assert k[i, j] == pytest.approx(sp.a[IDX6[i], IDX6[j]], rel=1e-10), (i, j)
    km = shear_flow_stiffness(sec, wall_bending="none")
    assert km[1, 1] == pytest.approx(math.pi * R**3 * E * H, rel=1e-10)
    assert km[5, 5] == pytest.approx(4 * (math.pi * R**2) ** 2 * G * H / (2 * math.pi * R), rel=1e-10)
    off = np.abs(k - np.diag(np.diag(k))) / np.sqrt(np.outer(np.diag(k), np.diag(k)))
    assert off.max() < 1e-12
    scale = np.sqrt(np.outer(np.diag(k), np.diag(k)))
    np.testing.assert_allclose(shear_flow_stiffness(sec, n_gauss=64) / scale, k / scale, rtol=0, atol=1e-12)


def test_isotropic_box_closed_forms():
    """Thin isotropic box w (Y) x d (Z): GA_W = box_shear_closed_form(w, d), GA_V = the same with w <-> d (1e-10);
    EA = E h beta, EI, GJ (Bredt 4 A_c^2 G h / beta + Librescu's G h^3 beta / 3) equal section_properties (1e-10);
    the shear flow of a unit Q_W in the right web is q = h/I (d w/4 + (d^2/4 - Z^2)/2); n_gauss = 3 is exact."""
    w, d = 0.06, 0.025
    sec = BoxSection(w, d, iso_lam())
    k = shear_flow_stiffness(sec)
    sp = section_properties(sec)
    assert k[4, 4] == pytest.approx(box_shear_closed_form(w, d, G, H), rel=1e-10)
    assert k[3, 3] == pytest.approx(box_shear_closed_form(d, w, G, H), rel=1e-10)
    for i, j in ((0, 0), (1, 1), (2, 2), (5, 5)):
        assert k[i, j] == pytest.approx(sp.a[IDX6[i], IDX6[j]], rel=1e-10), (i, j)
    beta = 2 * (w + d)
    assert k[0, 0] == pytest.approx(E * H * beta, rel=1e-10)
    assert k[5, 5] == pytest.approx(4 * (w * d) ** 2 * G * H / beta + G * H**3 * beta / 3, rel=1e-10)
    off = np.abs(k - np.diag(np.diag(k))) / np.sqrt(np.outer(np.diag(k), np.diag(k)))
    assert off.max() < 1e-12
    f = shear_flow_fields(sec)
    web = (f.y > w / 2 * (1 - 1e-12)) & (f.z > 0)  # right web, upper half (first wall)
    i_w = H * (w * d**2 / 2 + d**3 / 6)
    np.testing.assert_allclose(f.q[web, 4], H / i_w * (d * w / 4 + (d**2 / 4 - f.z[web] ** 2) / 2), rtol=1e-10)
    np.testing.assert_allclose(
        shear_flow_stiffness(sec, n_gauss=3),
        shear_flow_stiffness(sec, n_gauss=7),
        rtol=1e-12,
        atol=1e-12 * k[0, 0] * w**2,
    )
    sq = shear_flow_stiffness(BoxSection(0.03, 0.03, iso_lam()))
    assert sq[3, 3] == pytest.approx(5 / 12 * G * 4 * 0.03 * H, rel=1e-10)


@pytest.mark.parametrize("name", ["chandra_cus_box", "cas_box"])
def test_unit_load_fields_equilibrium_and_compatibility(name):
    """For every unit section force the wall stresses reproduce it (oint N_xx [1, -Y, -Z], oint q [Y', Z', r_n]
    = identity, 1e-10), the axial strain is plane (in span{1, Y, Z}, 1e-10), and the twist rate dU*/dT = C[T, j]
    equals the single-cell compatibility oint gamma_j ds / (2 A_c) (1e-10)."""
    f = shear_flow_fields(section(name))
    w = f.weights
    res = np.vstack(
        [w @ f.N_xx, -(w * f.y) @ f.N_xx, -(w * f.z) @ f.N_xx, (w * f.dy) @ f.q, (w * f.dz) @ f.q, (w * f.r_n) @ f.q]
    )
    scale = np.sqrt(np.outer(np.abs(np.diag(res)), np.abs(np.diag(res))))
    np.testing.assert_allclose(res / scale, np.eye(6), atol=1e-10)
    basis = np.column_stack([np.ones_like(f.y), f.y, f.z])
    coef, *_ = np.linalg.lstsq(basis, f.eps, rcond=None)
    np.testing.assert_allclose(basis @ coef, f.eps, atol=1e-10 * np.abs(f.eps).max())
    c = shear_flow_compliance(section(name))
    np.testing.assert_allclose(
        c[5],
        (w @ f.gamma) / (2 * f.enclosed_area),
        rtol=1e-10,
        atol=1e-10 * np.sqrt(c[5, 5] * np.abs(np.diag(c)).max()),
    )


@pytest.mark.parametrize("text", ["[30]4", "[15]6", "[45/-45]s"])
def test_tubes_against_librescu(gy70, text):
    """CUS tubes: every entry except the two shear stiffnesses equals Librescu's section_properties (rel 1e-6 of
    sqrt(a_ii a_jj); measured ~1e-15), including extension-twist and the bending-shear couplings (same signs);
    the shear stiffness is softer (Librescu's pi R (K22 + A44) against the shear-flow value)."""
    sec = CircularSection(0.01, Laminate(parse_stacking(text, gy70, 0.2e-3)))
    k, a = shear_flow_stiffness(sec), librescu6(sec)
    scale = np.sqrt(np.outer(np.diag(a), np.diag(a)))
    diff = np.abs(k - a) / scale
    diff[3, 3] = diff[4, 4] = 0.0
    assert diff.max() < 1e-6
    assert np.all(np.sign(k[significant(a)]) == np.sign(a[significant(a)]))
    assert k[3, 3] < a[3, 3] and k[4, 4] < a[4, 4]


@pytest.mark.parametrize("name", ["gr_ep_tube_45", "gr_ep_tube_60"])
def test_example_tubes_against_librescu(name):
    """The Ko & Kim boom tubes: EA, EI_V, EI_W, GJ (and the vanishing extension-twist) equal Librescu's within
    1e-6 (measured 1e-15)."""
    sec = section(name)
    k, a = shear_flow_stiffness(sec), librescu6(sec)
    for i in (0, 1, 2, 5):
        assert k[i, i] == pytest.approx(a[i, i], rel=1e-6)
    assert abs(k[0, 5] - a[0, 5]) <= 1e-6 * math.sqrt(a[0, 0] * a[5, 5])


def test_chandra_cus_box_against_vabs():
    """Chandra & Chopra CUS [15]6 box (docs/theory.md §S5), VABS Timoshenko stiffness (lb, in). Measured (ours / VABS):
    S11 EA 1.43736e6 / 1.437e6 (+0.03 %), S14 extension-twist 1.07323e5 / 1.074e5 (-0.07 %),
    S44 GJ 1.6556e4 / 1.679e4 (-1.4 %), S55 flap EI 6.7310e4 / 6.621e4 (+1.7 %; Librescu +4.0 %),
    S66 lag EI 1.7300e5 / 1.725e5 (+0.3 %), S22 GA_V 9.2680e4 / 9.026e4 (+2.7 %; Librescu +41 %),
    S33 GA_W 3.8126e4 / 3.941e4 (-3.3 %; Librescu +161 %), S25 a(kappa_W, gamma_V) 5.4324e4 / -5.201e4
    (+4.4 % in magnitude; VABS kappa_2 = -our kappa_W, so the signs agree), S36 a(kappa_V, gamma_W)
    -5.6446e4 / -5.635e4 (+0.2 %). Against Librescu: EA, GJ, extension-twist identical (1e-10), lag EI -0.46 %,
    flap EI -2.26 % (the stiffness at zero *energetic* shear strain with the softer bending-shear coupling)."""
    sec = section("chandra_cus_box")
    k = shear_flow_stiffness(sec)
    a = librescu6(sec)
    f1, f2 = LB, LB * IN  # lb, lb in
    f3 = LB * IN**2
    assert k[0, 0] / f1 == pytest.approx(1.437e6, rel=5e-3)
    assert k[0, 5] / f2 == pytest.approx(1.074e5, rel=5e-3)
    assert k[5, 5] / f3 == pytest.approx(1.679e4, rel=5e-2)
    assert k[2, 2] / f3 == pytest.approx(6.621e4, rel=5e-2)
    assert k[1, 1] / f3 == pytest.approx(1.725e5, rel=5e-2)
    assert k[3, 3] / f1 == pytest.approx(9.026e4, rel=0.10)
    assert k[4, 4] / f1 == pytest.approx(3.941e4, rel=0.10)
    assert -k[2, 3] / f2 == pytest.approx(-5.201e4, rel=0.10)
    assert k[1, 4] / f2 == pytest.approx(-5.635e4, rel=0.10)
    # the measured values (regression, 1e-3)
    measured = {
        (0, 0): 1.43736e6 * f1,
        (0, 5): 1.07323e5 * f2,
        (5, 5): 1.6556e4 * f3,
        (2, 2): 6.7310e4 * f3,
        (1, 1): 1.7300e5 * f3,
        (3, 3): 9.2680e4 * f1,
        (4, 4): 3.8126e4 * f1,
        (2, 3): 5.4324e4 * f2,
        (1, 4): -5.6446e4 * f2,
    }
    for ij, v in measured.items():
        assert k[ij] == pytest.approx(v, rel=1e-3), ij
    # against Librescu: EA, GJ, extension-twist identical; EI within 2.5 %; the same coupling pattern and signs
    for ij in ((0, 0), (5, 5), (0, 5)):
        assert k[ij] == pytest.approx(a[ij], rel=1e-10), ij
    for ij in ((1, 1), (2, 2)):
        assert k[ij] == pytest.approx(a[ij], rel=2.5e-2), ij
    sig = significant(a)
    np.testing.assert_array_equal(significant(k), sig)
    assert np.all(np.sign(k[sig]) == np.sign(a[sig]))


def test_cas_box_coupling_signs():
    """CAS box (examples/sections/cas_box.toml): the same coupling pattern and signs as Librescu's
    (extension-lateral shear a14 < 0, flap bending-twist a37 < 0 here), coupling values within 5 %; the
    extension and lateral-bending stiffnesses are softer (Librescu's rigid-contour shear strain constrains the
    c16-induced wall shear: 6x6 EA -5.3 %, EI_V -30 %)."""
    sec = section("cas_box")
    k, a = shear_flow_stiffness(sec), librescu6(sec)
    sig = significant(a)
    np.testing.assert_array_equal(significant(k), sig)
    assert np.all(np.sign(k[sig]) == np.sign(a[sig]))
    assert k[0, 3] < 0 and k[2, 5] < 0
    assert k[0, 3] == pytest.approx(a[0, 3], rel=5e-2)
    assert k[2, 5] == pytest.approx(a[2, 5], rel=5e-2)
    assert k[0, 0] < a[0, 0] and k[1, 1] < 0.75 * a[1, 1]


def _abdbeam_4x4(sec, n_poly=120):
    """abdbeam 0.2.1 [Px, My, Mz, Tx] stiffness about the centroid for a thinwall section: the box walls, or a
    perimeter-preserving n_poly-gon for the circle; abdbeam laminate x = beam axis, theta_axis = 90 - theta_s
    (B = 0 laminates: the normal sense is moot)."""
    pytest.importorskip("abdbeam")
    pts, lams = [], []
    for seg in sec.segments():
        if seg.kind == "line":
            pts.append(seg.p0)
            lams.append(seg.laminate)
        else:
            m = n_poly // 2
            t = seg.t0 + (seg.t1 - seg.t0) * np.arange(m) / m
            rp = seg.radius * (np.pi / n_poly) / np.sin(np.pi / n_poly)
            pts += list(zip(rp * np.cos(t), rp * np.sin(t), strict=True))
            lams += [seg.laminate] * m
    return abdbeam_4x4(pts, lams)


def _ours_4x4(k6):
    return in_abdbeam_order(classical_from_6x6(k6))


ABD_CASES = ["chandra_cus_box", "chandra_cas_box", "cas_box", "gr_ep_tube_45", "gr_ep_tube_60"]


@pytest.fixture(scope="module")
def abd_results():
    pytest.importorskip("abdbeam")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The inplace keyword")  # abdbeam's pandas usage
        return {name: _abdbeam_4x4(section(name)) for name in ABD_CASES}


@pytest.mark.parametrize("name", ABD_CASES)
def test_classical_4x4_against_abdbeam(name, abd_results):
    """Shear-condensed 4x4 [EA, EI, EI, GJ + couplings] against abdbeam (magnitudes; the sign conventions differ),
    every entry above 1e-6 sqrt(p_ii p_jj). Measured, ours / abdbeam - 1 (Librescu's condensed 4x4 in brackets):

    * Chandra CUS box: EA 0, flap EI +0.017 %, lag EI +0.004 %, GJ 0, extension-twist 0 (Librescu: flap +31 %,
      lag +63 %).
    * Chandra box with layup="CAS": EA 0, flap EI +0.009 %, lag EI +0.004 %, GJ +0.022 %, flap bending-twist
      +0.017 % (Librescu: EA +46 %, flap +5.8 %, lag +94 %).
    * gr_ep_tube_45 / _30 (120-gon in abdbeam): EI +0.03 %, GJ +0.05 % (Librescu the same).
    * examples/sections/cas_box.toml (10 x 2 in, 0.4 in thick [45]6 wall, h/height = 0.2): EA 0, lag EI +0.14 %,
      but flap EI +6.0 %, flap bending-twist +14.4 %, GJ +12.0 % (Librescu: EA +9.8 %, lag +43 %, and the same
      +7.7/+14.4/+12.0 %). The excess is Librescu's plate law of the wall (K44 = D22, K43 = D26, K53 = D66 with the
      hoop curvature kappa_ss = 0), much stiffer than abdbeam's M_ss = 0 plate law for this thick unbalanced wall;
      those three entries are therefore not asserted for the default in that case. With wall_bending="free"
      (abdbeam's plate law) every entry of every case agrees within 3e-4; membrane only ("none") within 2 %.
    """
    p_ab = abd_results[name]
    sec = section(name)
    sig = significant(p_ab)
    for mode, tol in (("free", 3e-3), ("none", 3e-2), ("librescu", 3e-2)):
        p_us = _ours_4x4(shear_flow_stiffness(sec, wall_bending=mode))
        check = sig.copy()
        if mode == "librescu" and name == "cas_box":
            check[1, 1] = check[1, 3] = check[3, 1] = check[3, 3] = False
        np.testing.assert_allclose(p_us[check], p_ab[check], rtol=tol, err_msg=f"{name}, {mode}")
        assert np.all(p_us[~sig] <= 1e-6 * np.sqrt(np.outer(np.diag(p_us), np.diag(p_us)))[~sig])


def test_timoshenko_7x7(gy70):
    """7x7 over STRAIN_NAMES_7: the shear-flow 6x6 in the non-warping rows/columns, Librescu's warping row/column
    (a66 and its couplings) verbatim; symmetric, positive definite; include_warping_from=None computes it."""
    for sec in (
        section("chandra_cus_box"),
        section("cas_box"),
        section("gr_ep_tube_60"),
        BoxSection(0.05, 0.02, Laminate(parse_stacking("[30]4", gy70, 0.2e-3)), layup="CAS"),
    ):
        sp = section_properties(sec)
        a7 = timoshenko_7x7(sec, include_warping_from=sp)
        assert a7.shape == (7, 7) and STRAIN_NAMES_7[5] == "warping"
        np.testing.assert_array_equal(a7, a7.T)
        np.testing.assert_allclose(a7[np.ix_(IDX6, IDX6)], shear_flow_stiffness(sec), rtol=1e-14, atol=0)
        np.testing.assert_array_equal(a7[5], sp.a[5])
        np.testing.assert_array_equal(timoshenko_7x7(sec), a7)
        d = np.sqrt(np.diag(a7))
        keep = d > 1e-12 * d.max()
        assert np.linalg.eigvalsh(a7[np.ix_(keep, keep)] / np.outer(d[keep], d[keep])).min() > 0.0


def test_errors(gy70):
    """B != 0 walls are refused with a clear message; bad wall_bending / n_gauss / warping source."""
    unsym = Laminate(parse_stacking("[0/90]", gy70, 0.2e-3))
    with pytest.raises(ShearFlowError, match=r"B = 0"):
        shear_flow_stiffness(CircularSection(0.01, unsym))
    with pytest.raises(ShearFlowError, match="membrane-bending coupling"):
        shear_flow_stiffness(BoxSection(0.05, 0.02, Laminate(parse_stacking("[30/30/-20/70]", gy70, 0.2e-3))))
    sec = BoxSection(0.05, 0.02, iso_lam())
    with pytest.raises(ShearFlowError, match="wall_bending"):
        shear_flow_stiffness(sec, wall_bending="yes")
    with pytest.raises(ShearFlowError, match="n_gauss"):
        shear_flow_stiffness(sec, n_gauss=1)
    with pytest.raises(ShearFlowError, match="include_warping_from"):
        timoshenko_7x7(sec, include_warping_from=dataclasses.replace(section_properties(sec), a=np.eye(6)))
    assert issubclass(ShearFlowError, SectionError)
