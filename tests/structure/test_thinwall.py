"""Librescu-Song closed thin-walled sections (beam_fe.thinwall): closed forms, couplings, VABS, docs/theory.md §S4.

References: docs/theory.md §S5 (VABS CUS box, box closed forms), §S2-§S3 (a_ij, b_i, thermal loads), §S4 (circle);
Librescu & Song 2006; Ko & Kim eqs. (3)-(6).
"""

import math

import numpy as np
import pytest
from abdbeam_oracle import abdbeam_4x4, in_abdbeam_order

from beam_fe.laminate import Laminate, LaminateError, Material, Ply, parse_stacking
from beam_fe.thinwall import STRAIN_NAMES_7, BoxSection, CircularSection, SectionError, section_properties

E, NU, RHO, ALPHA = 70e9, 0.3, 2700.0, 23e-6
G = E / (2 * (1 + NU))
H = 1.0e-3
MSI, IN, LB = 6.894757293168361e6 * 1e3, 0.0254, 4.4482216152605


def iso_lam(h=H):
    return Laminate([Ply(Material.isotropic("Al", E, NU, RHO, alpha=ALPHA), h, 0.0)])


@pytest.fixture
def gy70():
    return Material("GY70/339", 294e9, 6.4e9, 4.9e9, 0.23, 1590.0, alpha1=-0.9e-6, alpha2=30e-6)


def offdiag_ratio(a):
    """max |a_ij| / sqrt(a_ii a_jj) over i != j, skipping a vanishing warping rigidity (circle: a66 ~ 1e-33)."""
    d2 = np.abs(np.diag(a))
    keep = d2 > 1e-25 * d2[0]
    b = a[np.ix_(keep, keep)]
    d = np.sqrt(d2[keep])
    r = np.abs(b) / np.outer(d, d)
    np.fill_diagonal(r, 0.0)
    return r.max()


def test_isotropic_circle_closed_forms():
    """Thin-walled tube, Librescu form (docs/theory.md §S4), rel. 1e-10: EA = 2 pi R E h; EI = pi R^3 E h + pi R K44
    with K44 = E h^3/(12(1-nu^2)); GJ = 2 pi R (R^2 G h + 4 G h^3/12) (Bredt + wall twist 4 oint K53);
    GA = pi R (K22 + A44) = 2 pi R G h (pi R G h without A44); b1 = 2 pi R rho h; rotary = pi R^3 m0 + pi R m2;
    polar = twice that; F_w = a = 0 (1e-14 R^2)."""
    R = 0.0125
    sp = section_properties(CircularSection(R, iso_lam()))
    k44 = E * H**3 / (12 * (1 - NU**2))
    assert sp.strain_names == STRAIN_NAMES_7
    assert sp.EA == pytest.approx(2 * math.pi * R * E * H, rel=1e-10)
    for ei in (sp.EI_lateral, sp.EI_transverse):
        assert ei == pytest.approx(math.pi * R**3 * E * H + math.pi * R * k44, rel=1e-10)
    assert sp.GJ == pytest.approx(2 * math.pi * R * (R**2 * G * H + G * H**3 / 3), rel=1e-10)
    for ga in (sp.GA_lateral, sp.GA_transverse):
        assert ga == pytest.approx(2 * math.pi * R * G * H, rel=1e-10)
    no44 = section_properties(CircularSection(R, iso_lam()), include_A44=False)
    assert no44.GA_lateral == pytest.approx(math.pi * R * G * H, rel=1e-10)
    rot = math.pi * R**3 * RHO * H + math.pi * R * RHO * H**3 / 12
    assert sp.mass_per_length == pytest.approx(2 * math.pi * R * RHO * H, rel=1e-10)
    assert sp.rotary_inertia_V == pytest.approx(rot, rel=1e-10)
    assert sp.rotary_inertia_W == pytest.approx(rot, rel=1e-10)
    assert sp.polar_inertia == pytest.approx(2 * rot, rel=1e-10)
    assert sp.enclosed_area == pytest.approx(math.pi * R**2, rel=1e-12)
    assert sp.perimeter == pytest.approx(2 * math.pi * R, rel=1e-14)
    assert np.abs(sp.F_w).max() <= 1e-14 * R**2 and np.abs(sp.secondary_warping).max() <= 1e-14 * R**2
    assert sp.warping_inertia <= 1e-20 and sp.warping_rigidity <= 1e-12
    assert offdiag_ratio(sp.a) < 1e-12


def test_isotropic_box_closed_forms():
    """Box, mid-line width w (Y) x height d (Z), rel. 1e-10 (Librescu form, docs/theory.md §S5;
    K44 = E h^3/(12(1-nu^2))): EA = E h beta, beta = 2(w + d);
    EI_lateral = E h (w^2 d/2 + w^3/6) + 2 d K44; EI_transverse = E h (d^2 w/2 + d^3/6) + 2 w K44;
    GJ = 4 A_c^2 G h / beta + G h^3 beta / 3 (Bredt + Librescu's wall-twist term 4 oint K53);
    GA_lateral = G h (2 w + 2 d) with A44 (2 w G h without), GA_transverse likewise with w <-> d;
    b1 = rho h beta, rotary_V = rho h (w^2 d/2 + w^3/6) + 2 d m2, polar = rotary_V + rotary_W;
    primary warping at the corner F_w = w d (w - d) / (4 (w + d)) (Benscoter)."""
    w, d = 0.06, 0.025
    sp = section_properties(BoxSection(w, d, iso_lam()))
    k44, m2 = E * H**3 / (12 * (1 - NU**2)), RHO * H**3 / 12
    beta, ac = 2 * (w + d), w * d
    assert sp.EA == pytest.approx(E * H * beta, rel=1e-10)
    assert sp.EI_lateral == pytest.approx(E * H * (w**2 * d / 2 + w**3 / 6) + 2 * d * k44, rel=1e-10)
    assert sp.EI_transverse == pytest.approx(E * H * (d**2 * w / 2 + d**3 / 6) + 2 * w * k44, rel=1e-10)
    assert sp.GJ == pytest.approx(4 * ac**2 * G * H / beta + G * H**3 * beta / 3, rel=1e-10)
    assert sp.GA_lateral == pytest.approx(G * H * beta, rel=1e-10)
    assert sp.GA_transverse == pytest.approx(G * H * beta, rel=1e-10)
    no44 = section_properties(BoxSection(w, d, iso_lam()), include_A44=False)
    assert no44.GA_lateral == pytest.approx(2 * w * G * H, rel=1e-10)
    assert no44.GA_transverse == pytest.approx(2 * d * G * H, rel=1e-10)
    rv = RHO * H * (w**2 * d / 2 + w**3 / 6) + 2 * d * m2
    rw = RHO * H * (d**2 * w / 2 + d**3 / 6) + 2 * w * m2
    assert sp.mass_per_length == pytest.approx(RHO * H * beta, rel=1e-10)
    assert sp.rotary_inertia_V == pytest.approx(rv, rel=1e-10)
    assert sp.rotary_inertia_W == pytest.approx(rw, rel=1e-10)
    assert sp.polar_inertia == pytest.approx(rv + rw, rel=1e-10)
    assert sp.enclosed_area == pytest.approx(ac, rel=1e-12)
    psi = 2 * ac / beta
    assert w / 2 - psi == pytest.approx(w * (w - d) / (2 * (w + d)), rel=1e-12)
    first = sp.s < d / 2  # right wall, upper half: F_w = (r_n - psi) s, r_n = w/2, zero mean by symmetry
    np.testing.assert_allclose(sp.F_w[first], (w / 2 - psi) * sp.s[first], rtol=1e-10)
    assert abs(np.sum(sp.weights * sp.F_w)) <= 1e-14 * w**3
    assert sp.psi == pytest.approx(np.full_like(sp.psi, 2 * ac / beta), rel=1e-12)
    assert sp.centroid == pytest.approx((0.0, 0.0), abs=1e-15)
    assert offdiag_ratio(sp.a) < 1e-12
    # quadrature is exact for the box integrands: 2 and 7 Gauss points per wall agree to 1e-13
    np.testing.assert_allclose(
        section_properties(BoxSection(w, d, iso_lam()), n_gauss=2).a,
        section_properties(BoxSection(w, d, iso_lam()), n_gauss=7).a,
        rtol=1e-13,
        atol=1e-13 * sp.EA * w**4,
    )


@pytest.mark.parametrize("angle", [0.0, 90.0])
@pytest.mark.parametrize("layup", ["CUS", "CAS"])
def test_no_coupling_at_0_and_90_deg(gy70, angle, layup):
    """At theta = 0 and 90 deg CUS and CAS are uncoupled: every off-diagonal a_ij (a17, a25, a34, a14, a37, ...)
    is below 1e-12 of sqrt(a_ii a_jj), box and circle."""
    lam = Laminate(parse_stacking(f"[{angle:g}]4", gy70, 0.2e-3))
    for sec in (BoxSection(0.05, 0.02, lam, layup=layup), CircularSection(0.015, lam, layup=layup)):
        assert offdiag_ratio(section_properties(sec).a) < 1e-12


@pytest.mark.parametrize("text", ["[30]4", "[30/30/-20/70]"])
def test_circle_closed_forms_cus_cas(gy70, text):
    """docs/theory.md §S4 closed forms (Librescu signs) against contour integration, rel. 1e-10.
    CUS: a11 = 2 pi R K11, a22 = a33 = pi R^3 K11 + 2 pi R^2 K14 + pi R K44 (a B = 0 form drops the K14 term,
    but oint x y' ds = pi R^2 != 0; it matters only for B != 0), a44 = pi R (K22 + A44),
    a25 = -a34 = pi R (R K12 + K24), a17 = 2 pi R (R K12 + 2 K13), a77 = 2 pi R (R^2 K22 + 4 R K23 + 4 K53).
    CAS (upper half +theta, lower -theta): a14 = -4 R K12, a37 = 4 R^3 K12 + 4 R^2 K24 + 8 R^2 K13 + 8 R K43
    (4 R^3 K12 + 8 R K43 is the B = 0 case), a25 = a17 = a57 = 0.
    "[30/30/-20/70]" is unsymmetric and unbalanced (K13, K24, K23 != 0)."""
    R = 0.01
    L = Laminate(parse_stacking(text, gy70, 0.2e-3))
    cus = section_properties(CircularSection(R, L))
    a, pi = cus.a_librescu, math.pi
    scale = np.sqrt(np.outer(np.abs(np.diag(a)), np.abs(np.diag(a))))
    ei = pi * R**3 * L.K11 + 2 * pi * R**2 * L.K14 + pi * R * L.K44
    ref = {
        (0, 0): 2 * pi * R * L.K11,
        (1, 1): ei,
        (2, 2): ei,
        (3, 3): pi * R * (L.K22 + L.A44),
        (1, 4): pi * R * (R * L.K12 + L.K24),
        (2, 3): -pi * R * (R * L.K12 + L.K24),
        (0, 6): 2 * pi * R * (R * L.K12 + 2 * L.K13),
        (6, 6): 2 * pi * R * (R**2 * L.K22 + 4 * R * L.K23 + 4 * L.K53),
    }
    for (i, j), v in ref.items():
        assert a[i, j] == pytest.approx(v, rel=1e-10), (i, j)
    assert abs(a[1, 4]) > 1e-3 * scale[1, 4] and abs(a[0, 6]) > 1e-3 * scale[0, 6]
    # our convention: a = Dg a_L Dg, Dg = diag(1, -1, -1, 1, 1, 1, 1)
    dg = np.diag([1.0, -1, -1, 1, 1, 1, 1])
    np.testing.assert_allclose(cus.a, dg @ a @ dg, rtol=0, atol=0)
    assert cus.a[1, 4] == -a[1, 4] and cus.extension_twist == a[0, 6]

    cas = section_properties(CircularSection(R, L, layup="CAS")).a_librescu
    assert cas[0, 3] == pytest.approx(-4 * R * L.K12, rel=1e-10)
    assert cas[2, 6] == pytest.approx(4 * R**3 * L.K12 + 4 * R**2 * L.K24 + 8 * R**2 * L.K13 + 8 * R * L.K43, rel=1e-10)
    for i, j in ((1, 4), (0, 6), (4, 6), (2, 3)):
        assert abs(cas[i, j]) <= 1e-12 * scale[i, j], (i, j)
    # convergence of the circle quadrature: 32 vs 64 points per half
    np.testing.assert_allclose(
        section_properties(CircularSection(R, L), n_gauss=64).a, cus.a, rtol=1e-12, atol=1e-12 * scale.max()
    )


def test_box_cus_cas_coupling_pattern(gy70):
    """Box with a single-angle [30]4 wall (B = 0), docs/theory.md §S5 (Librescu signs), rel. 1e-10:
    CUS: a17 = 2 K12 A_c, a25 = -a34 = K12 A_c; CAS (top and upper web halves +theta, bottom and lower web halves
    -theta): a14 = -2 K12 w, a37 = oint sign (K12 y psi - 2 K43 x') = K12 psi (w d + d^2/2) + 4 K43 w
    (flanges K12 psi w d + 4 K43 w, the four web halves K12 psi d^2/2); CUS couplings absent (1e-12)."""
    w, d = 0.05, 0.02
    L = Laminate(parse_stacking("[30]4", gy70, 0.2e-3))
    ac, psi = w * d, 2 * w * d / (2 * (w + d))
    cus = section_properties(BoxSection(w, d, L)).a_librescu
    assert cus[0, 6] == pytest.approx(2 * L.K12 * ac, rel=1e-10)
    assert cus[1, 4] == pytest.approx(L.K12 * ac, rel=1e-10)
    assert cus[2, 3] == pytest.approx(-L.K12 * ac, rel=1e-10)
    cas = section_properties(BoxSection(w, d, L, layup="CAS")).a_librescu
    assert cas[0, 3] == pytest.approx(-2 * L.K12 * w, rel=1e-10)
    assert cas[2, 6] == pytest.approx(L.K12 * psi * (w * d + d**2 / 2) + 4 * L.K43 * w, rel=1e-10)
    scale = np.sqrt(np.outer(np.diag(cas), np.diag(cas)))
    for i, j in ((0, 6), (1, 4), (2, 3), (0, 4), (1, 6)):
        assert abs(cas[i, j]) <= 1e-12 * scale[i, j], (i, j)


def chandra_box(include_A44=True, layup="CUS"):
    mat = Material(
        "T300/5208 (Chandra & Chopra)",
        20.59 * MSI,
        1.42 * MSI,
        0.87 * MSI,
        0.30,
        1.353e-4 * LB / IN**4,
        E3=1.42 * MSI,
        G13=0.87 * MSI,
        G23=0.696 * MSI,
        nu23=0.34,
    )
    lam = Laminate(parse_stacking("[15]6", mat, 0.005 * IN, angle_from="axis"))
    sec = BoxSection(0.953 * IN, 0.530 * IN, lam, layup=layup, dimensions="outer")
    return section_properties(sec, include_A44=include_A44)


def test_chandra_chopra_cus_box_against_vabs():
    """Chandra & Chopra CUS [15]6 box (angles from the axis), outer 0.953 x 0.530 in, wall 0.030 in; VABS
    (docs/theory.md §S5): EA 1.437e6 lb, extension-twist 1.074e5 lb in, GJ 1.679e4 lb in^2, flap EI 6.621e4, lag EI
    1.725e5 lb in^2. Tolerances: EA and extension-twist 0.5 %, GJ and EI 5 %. Measured: EA 1.43736e6 (+0.03 %),
    a17 1.07323e5 (-0.07 %), GJ 1.6556e4 (-1.4 %), lag EI_lateral 1.7380e5 (+0.75 %), flap EI_transverse
    6.8868e4 (+4.0 %).

    Shear terms (not asserted, reported): GA_lateral (VABS S22 = 9.026e4 lb) = 1.2753e5 with A44 (+41 %),
    1.0178e5 without (+12.8 %); GA_transverse (S33 = 3.941e4 lb) = 1.0267e5 with A44 (+161 %), 5.514e4 without
    (+40 %). Bending-shear couplings (independent of A44): a(kappa_W, gamma_V) = +5.366e4 lb in against VABS
    S25 = -5.201e4 (+3.2 % in magnitude; VABS kappa_2 = -our kappa_W, so the signs agree), a(kappa_V, gamma_W) =
    -5.366e4 against S36 = -5.635e4 (-4.8 %)."""
    sp = chandra_box()
    a = sp.a
    assert sp.EA / LB == pytest.approx(1.437e6, rel=5e-3)
    assert sp.extension_twist / (LB * IN) == pytest.approx(1.074e5, rel=5e-3)
    assert sp.GJ / (LB * IN**2) == pytest.approx(1.679e4, rel=5e-2)
    assert sp.EI_transverse / (LB * IN**2) == pytest.approx(6.621e4, rel=5e-2)
    assert sp.EI_lateral / (LB * IN**2) == pytest.approx(1.725e5, rel=5e-2)
    # SI values of the brief
    assert sp.EA == pytest.approx(6.392e6, rel=5e-3)
    assert sp.extension_twist == pytest.approx(1.2135e4, rel=5e-3)
    assert sp.GJ == pytest.approx(48.18, rel=5e-2)
    assert sp.EI_transverse == pytest.approx(190.0, rel=5e-2)
    assert sp.EI_lateral == pytest.approx(495.0, rel=5e-2)
    # bending-shear couplings: signs as VABS after kappa_2 = -kappa_W, magnitudes within 5 %
    assert a[2, 3] / (LB * IN) == pytest.approx(5.201e4, rel=5e-2)
    assert a[1, 4] / (LB * IN) == pytest.approx(-5.635e4, rel=5e-2)
    # the reported shear numbers
    no44 = chandra_box(include_A44=False)
    assert sp.GA_lateral / LB == pytest.approx(1.2753e5, rel=1e-3)
    assert sp.GA_transverse / LB == pytest.approx(1.0267e5, rel=1e-3)
    assert no44.GA_lateral / LB == pytest.approx(1.0178e5, rel=1e-3)
    assert no44.GA_transverse / LB == pytest.approx(5.514e4, rel=1e-3)
    np.testing.assert_array_equal(
        np.delete(np.delete(no44.a, [3, 4], 0), [3, 4], 1), np.delete(np.delete(sp.a, [3, 4], 0), [3, 4], 1)
    )


def test_worked_box_example_of_the_theory(gy70):
    """docs/theory.md §S4 worked example: R = 0.01 m, h = 0.8 mm, [0/45/-45/90]s from the axis, rho = 1590:
    a11 = 5.2393e6 N, a22 = a33 = 262.24 N m^2, a44 = a55 = 1.0914e6 N, a77 = 199.78 N m^2, b1 = 0.079922 kg/m,
    b4 = b5 = 3.9961e-6, b14 = b15 = 2.13e-9 kg m (rel. 1e-4, the rounding there; b14 1e-2). Measured
    5.23926e6, 262.235, 1.09141e6, 199.783, 0.0799221, 3.99611e-6, 2.1313e-9: all agree."""
    lam = Laminate(parse_stacking("[0/45/-45/90]s", gy70, 0.1e-3, angle_from="axis"))
    sp = section_properties(CircularSection(0.01, lam))
    assert sp.EA == pytest.approx(5.2393e6, rel=1e-4)
    assert sp.EI_lateral == pytest.approx(262.24, rel=1e-4)
    assert sp.EI_transverse == pytest.approx(262.24, rel=1e-4)
    assert sp.GA_lateral == pytest.approx(1.0914e6, rel=1e-4)
    assert sp.GA_transverse == pytest.approx(1.0914e6, rel=1e-4)
    assert sp.GJ == pytest.approx(199.78, rel=1e-4)
    assert sp.mass_per_length == pytest.approx(0.079922, rel=1e-4)
    assert sp.mass_terms["b4"] == pytest.approx(3.9961e-6, rel=1e-4)
    assert sp.mass_terms["b15"] == pytest.approx(2.13e-9, rel=1e-2)
    assert offdiag_ratio(sp.a) < 1e-12


def test_thermal_loads_isotropic():
    """Isotropic wall, n_T = E alpha h (reduced), m_T = 0 (rel. 1e-10): uniform dT -> T_x = E alpha h beta dT;
    dT = Y -> M_V = -E alpha h oint Y^2 ds (= -E alpha h pi R^3 for the circle; the sign of beam_fe.section,
    M_V^T = -int E alpha dT Y dA), dT = Z -> M_W likewise; bimoment B_w = 0 for dT = Y."""
    R = 0.02
    sp = section_properties(CircularSection(R, iso_lam()))
    eah = E * ALPHA * H
    f = sp.thermal @ np.ones_like(sp.y)
    assert f[0] == pytest.approx(eah * 2 * math.pi * R, rel=1e-10)
    assert np.abs(f[1:]).max() <= 1e-12 * eah * R**2
    f = sp.thermal @ sp.y
    assert f[1] == pytest.approx(-eah * math.pi * R**3, rel=1e-10)
    assert abs(f[0]) <= 1e-12 * eah * R and abs(f[2]) <= 1e-12 * eah * R**3
    assert sp.thermal_loads(sp.z)[2] == pytest.approx(-eah * math.pi * R**3, rel=1e-10)
    w, d = 0.05, 0.02
    box = section_properties(BoxSection(w, d, iso_lam()))
    f = box.thermal_loads(box.y)
    assert f[1] == pytest.approx(-eah * (w**2 * d / 2 + w**3 / 6), rel=1e-10)
    assert abs(f[5]) <= 1e-12 * eah * w**3
    f = box.thermal_loads(box.y * box.z)  # excites the bimoment only
    assert abs(f[5]) > 0 and np.abs(f[:3]).max() <= 1e-12 * eah * w**3


def test_walls_dict_and_outer_dimensions(gy70):
    """walls = the same laminate everywhere equals CUS; dimensions='outer' subtracts the wall thickness; an
    unsymmetric walls dict shifts the K11-weighted centroid (top wall twice as thick)."""
    lam = Laminate(parse_stacking("[30/-30]s", gy70, 0.1e-3))
    a1 = section_properties(BoxSection(0.05, 0.02, lam)).a
    walls = dict.fromkeys(("top", "bottom", "left", "right"), lam)
    np.testing.assert_allclose(
        section_properties(BoxSection(0.05, 0.02, walls=walls)).a, a1, rtol=1e-14, atol=1e-14 * a1[0, 0]
    )
    outer = BoxSection(0.05 + lam.thickness, 0.02 + lam.thickness, lam, dimensions="outer")
    assert (outer.width, outer.height) == pytest.approx((0.05, 0.02), rel=1e-14)
    thick = Laminate(parse_stacking("[30/-30]2s", gy70, 0.1e-3))
    sp = section_properties(BoxSection(0.05, 0.02, walls={**walls, "top": thick}))
    k = np.array([lam.K11, thick.K11])
    zc = 0.01 * (0.05 * k[1] - 0.05 * k[0]) / (2 * 0.02 * k[0] + 0.05 * k.sum())
    assert sp.centroid[1] == pytest.approx(zc, rel=1e-12)
    assert sp.a[0, 2] == pytest.approx(0.0, abs=1e-9 * sp.a[0, 0] * 0.02)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"width": 0.0, "height": 0.02}, "width"),
        ({"width": 0.05, "height": float("nan")}, "height"),
        ({"width": -1.0, "height": 0.02}, "width"),
    ],
)
def test_box_errors(kwargs, name):
    with pytest.raises(SectionError, match=name):
        BoxSection(laminate=iso_lam(), **kwargs)


def test_other_errors():
    with pytest.raises(SectionError, match="R = -0.01"):
        CircularSection(-0.01, iso_lam())
    with pytest.raises(SectionError, match="R = nan"):
        CircularSection(float("nan"), iso_lam())
    with pytest.raises(SectionError, match="layup"):
        BoxSection(0.05, 0.02, iso_lam(), layup="XYZ")
    with pytest.raises(SectionError, match="missing"):
        BoxSection(0.05, 0.02, walls={"top": iso_lam()})
    with pytest.raises(SectionError, match="dimensions"):
        BoxSection(0.05, 0.02, iso_lam(), dimensions="inner")
    with pytest.raises(SectionError, match="outer dimensions"):
        BoxSection(0.5e-3, 0.02, iso_lam(), dimensions="outer")
    with pytest.raises(SectionError, match="laminate"):
        BoxSection(0.05, 0.02)
    assert issubclass(SectionError, LaminateError)


def _abdbeam_4x4(points, angle_lists, material, t_ply):
    """abdbeam 4x4 for one laminate of plies t_ply at the given angles (from s) per segment."""
    return abdbeam_4x4(points, [Laminate([Ply(material, t_ply, a) for a in angles]) for angles in angle_lists])


def _ours_4x4(sp):
    return in_abdbeam_order(sp.classical_stiffness())


def test_against_abdbeam():
    """Classical (shear-condensed, free-warping) 4x4 stiffness against abdbeam 0.2.1 (Kollar & Springer
    closed-section CLT), 3 %, magnitudes (the sign conventions differ).

    * [45/-45]s tube (R = 10 mm, 360-gon in abdbeam): EA, EI, EI, GJ agree to 0.1 %.
    * CUS [15]6 Chandra box: EA, extension-twist, GJ agree to 1e-4; the bending stiffnesses do NOT agree: ours
      (shear-condensed through the Librescu a25/a34 couplings) are 1.31x (flap) and 1.63x (lag) abdbeam's, whose
      values are close to VABS's shear-condensed ones (S55 - S25^2/S33 and S66 - S36^2/S22 ... 2-3 %): Librescu's
      rigid-contour shear field cannot relax the flange/web in-plane shear the way Kollar & Springer (and VABS) do.
    * CAS [15]6 box (top/upper web halves +theta): GJ and the flap bending-twist coupling agree to 0.1 %, EA is
      1.46x and the flap EI 1.06x abdbeam's (same cause: the lateral shear released by a14 is resisted in Librescu's
      model by the webs' K22/A44 terms). Only the agreeing entries are asserted.
    """
    MSI_ = 6.894757e9
    mat = Material("T300", 20.59 * MSI_, 1.42 * MSI_, 0.87 * MSI_, 0.30, 1500.0, G23=0.696 * MSI_)
    lam = Laminate(parse_stacking("[45/-45]s", mat, 0.25e-3))
    R, n = 0.01, 360
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    rp = R * (np.pi / n) / np.sin(np.pi / n)  # polygon with the circle's perimeter
    poly = list(zip(rp * np.cos(t), rp * np.sin(t), strict=True))
    p_ab = _abdbeam_4x4(poly, [[p.angle for p in lam.plies]] * n, mat, 0.25e-3)
    p_us = _ours_4x4(section_properties(CircularSection(R, lam)))
    np.testing.assert_allclose(np.diag(p_us), np.diag(p_ab), rtol=3e-2)

    w, d = 0.923 * IN, 0.5 * IN
    pts = [(w / 2, 0), (w / 2, d / 2), (-w / 2, d / 2), (-w / 2, 0), (-w / 2, -d / 2), (w / 2, -d / 2)]
    lam = Laminate(parse_stacking("[15]6", mat, 0.005 * IN, angle_from="axis"))
    ang = [p.angle for p in lam.plies]
    neg = [-a for a in ang]
    p_ab = _abdbeam_4x4(pts, [ang] * 6, mat, 0.005 * IN)
    p_us = _ours_4x4(section_properties(BoxSection(w, d, lam)))
    for ij in ((0, 0), (0, 3), (3, 3)):
        assert p_us[ij] == pytest.approx(p_ab[ij], rel=3e-2), ij
    p_ab = _abdbeam_4x4(pts, [ang, ang, ang, neg, neg, neg], mat, 0.005 * IN)
    p_us = _ours_4x4(section_properties(BoxSection(w, d, lam, layup="CAS")))
    for ij in ((3, 3), (1, 3)):
        assert p_us[ij] == pytest.approx(p_ab[ij], rel=3e-2), ij
