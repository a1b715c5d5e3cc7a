"""Classical lamination theory of the wall (beam_fe.laminate): ABD, reduced K_ij, thermal, parsing, validation.

References: Jones, *Mechanics of Composite Materials* (CLT); Librescu & Song 2006 / docs/theory.md §S2 (K_ij, A44).
"""

import math

import numpy as np
import pytest

from beam_fe.laminate import Laminate, LaminateError, Material, Ply, parse_stacking

E, NU, RHO, ALPHA = 70e9, 0.3, 2700.0, 23e-6
G = E / (2 * (1 + NU))


@pytest.fixture
def alu():
    return Material.isotropic("Al", E, NU, RHO, alpha=ALPHA, k=160.0, c=900.0)


@pytest.fixture
def gy70():
    # docs/theory.md §S4 (Ko & Kim boom material); G23 = E2 / (2 (1 + 0.23)) by default
    return Material("GY70/339", 294e9, 6.4e9, 4.9e9, 0.23, 1590.0, alpha1=-0.9e-6, alpha2=30e-6, k1=100.0, k2=1.0)


def test_isotropic_single_ply_abd_and_reduced_stiffness(alu):
    """A = E h/(1-nu^2) [[1,nu,0],[nu,1,0],[0,0,(1-nu)/2]], D = A h^2/12, B = 0 (rel. 1e-13);
    reduced (N_ss = 0): K11 = E h, K22 = A44 = G h, K44 = E h^3/(12(1-nu^2)), K53 = G h^3/12 (docs/theory.md §S2)."""
    h = 1.3e-3
    lam = Laminate([Ply(alu, h, 37.0)])  # angle irrelevant for an isotropic ply
    ref = E * h / (1 - NU**2) * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]])
    np.testing.assert_allclose(lam.A, ref, rtol=1e-13, atol=1e-13 * ref.max())
    np.testing.assert_allclose(lam.D, ref * h**2 / 12, rtol=1e-13, atol=1e-13 * ref.max() * h**2)
    assert np.abs(lam.B).max() <= 1e-13 * ref.max() * h
    assert lam.thickness == pytest.approx(h, rel=1e-15)
    assert lam.K11 == pytest.approx(E * h, rel=1e-13)
    assert lam.K22 == pytest.approx(G * h, rel=1e-13)
    assert lam.A44 == pytest.approx(G * h, rel=1e-13)
    assert lam.K44 == pytest.approx(E * h**3 / (12 * (1 - NU**2)), rel=1e-13)
    assert lam.K53 == pytest.approx(G * h**3 / 12, rel=1e-13)
    for k in ("K12", "K13", "K14", "K23", "K24", "K43"):
        assert abs(getattr(lam, k)) <= 1e-13 * E * h
    assert lam.m0 == pytest.approx(RHO * h, rel=1e-14)
    assert lam.m2 == pytest.approx(RHO * h**3 / 12, rel=1e-13)
    assert lam.c_rho() == pytest.approx(RHO * 900.0 * h, rel=1e-14)
    assert lam.conductivity() == pytest.approx((160.0, 160.0), rel=1e-14)


def test_thermal_resultants_isotropic(alu):
    """Unreduced N_T = E alpha h/(1-nu) [1, 1, 0], M_T = 0; reduced n_T = E alpha h exactly (rel. 1e-13)."""
    h = 0.8e-3
    lam = Laminate(parse_stacking("[0/90]s", alu, h / 4))
    n_t, m_t = lam.thermal_resultants()
    np.testing.assert_allclose(
        n_t, E * ALPHA * h / (1 - NU) * np.array([1, 1, 0]), rtol=1e-13, atol=1e-13 * E * ALPHA * h
    )
    assert np.abs(m_t).max() <= 1e-13 * E * ALPHA * h * h
    n_red, m_red = lam.reduced_thermal()
    assert n_red == pytest.approx(E * ALPHA * h, rel=1e-13)
    assert abs(m_red) <= 1e-13 * E * ALPHA * h * h


def test_symmetric_balanced_and_antisymmetric_stacks(gy70):
    """B = 0 for symmetric stacks and A16 = A26 = 0 for balanced ones (1e-12 of A11); [45/-45] (antisymmetric
    angle-ply) has B16, B26 != 0 and hence K13, K24 != 0."""
    for text in ("[45/-45]s", "[30/-30]s", "[0/45/-45/90]s", "[0/90]2s"):
        lam = Laminate(parse_stacking(text, gy70, 0.1e-3))
        scale = lam.A[0, 0]
        assert np.abs(lam.B).max() <= 1e-12 * scale * lam.thickness, text
        assert abs(lam.A[0, 2]) <= 1e-12 * scale and abs(lam.A[1, 2]) <= 1e-12 * scale, text
        assert abs(lam.K12) <= 1e-12 * scale
    anti = Laminate(parse_stacking("[45/-45]", gy70, 0.1e-3))
    assert abs(anti.B[0, 2]) > 1e-3 * anti.A[0, 0] * anti.thickness
    assert abs(anti.K13) > 0 and abs(anti.K24) > 0
    assert np.abs(anti.B[:2, :2]).max() <= 1e-12 * anti.A[0, 0] * anti.thickness


def test_qbar_rotation_and_reference_table(gy70):
    """Qbar(90 deg) swaps 1 and 2; docs/theory.md §S4 table (angles from the axis): [0/45/-45/90]s K11/h = 104.23,
    K22/h = 39.675, A44/h = 3.751, 12 K44/h^3 = 203.10, 12 K53/h^3 = 33.155 GPa (rel. 5e-4, table rounding);
    [30/-30]s K11/h = 60.51, K22/h = 57.062 GPa."""
    q = gy70.Q()
    lam90 = Laminate([Ply(gy70, 1e-3, 90.0)])
    np.testing.assert_allclose(lam90.A / 1e-3, q[[1, 0, 2]][:, [1, 0, 2]], rtol=1e-13, atol=1e-6 * q[0, 0])
    lam = Laminate(parse_stacking("[0/45/-45/90]s", gy70, 0.1e-3, angle_from="axis"))
    h = lam.thickness
    got = [lam.K11 / h, lam.K22 / h, lam.A44 / h, 12 * lam.K44 / h**3, 12 * lam.K53 / h**3]
    np.testing.assert_allclose(np.array(got) / 1e9, [104.23, 39.675, 3.751, 203.10, 33.155], rtol=5e-4)
    lam30 = Laminate(parse_stacking("[30/-30]s", gy70, 0.1e-3, angle_from="axis"))
    assert lam30.K11 / lam30.thickness / 1e9 == pytest.approx(60.51, rel=5e-4)
    assert lam30.K22 / lam30.thickness / 1e9 == pytest.approx(57.062, rel=5e-4)


def test_conductivity_with_angle(gy70):
    """k_s = mean(k1 cos^2 + k2 sin^2), k_x = mean(k1 sin^2 + k2 cos^2) with theta from s (rel. 1e-14)."""
    lam = Laminate(parse_stacking("[30/-30]s", gy70, 0.1e-3))
    c2, s2 = math.cos(math.radians(30)) ** 2, math.sin(math.radians(30)) ** 2
    assert lam.conductivity() == pytest.approx((100 * c2 + s2, 100 * s2 + c2), rel=1e-14)
    axial = Laminate(parse_stacking("[0]4", gy70, 0.1e-3, angle_from="axis"))
    assert axial.conductivity() == pytest.approx((1.0, 100.0), rel=1e-14)


@pytest.mark.parametrize(
    "text, angles",
    [
        ("[45/-45]s", [45, -45, -45, 45]),
        ("[30/-30]s", [30, -30, -30, 30]),
        ("[0/45/-45/90]s", [0, 45, -45, 90, 90, -45, 45, 0]),
        ("[15]6", [15] * 6),
        ("[0/90]2s", [0, 90, 0, 90, 90, 0, 90, 0]),
        ("[45/-45]", [45, -45]),
        ("[±45]s", [45, -45, -45, 45]),
        (" [ 0 / 90 ] S ", [0, 90, 90, 0]),
        ("[22.5/-67.5]", [22.5, -67.5]),
    ],
)
def test_parse_stacking(gy70, text, angles):
    plies = parse_stacking(text, gy70, 0.125e-3)
    assert [p.angle for p in plies] == angles
    assert all(p.thickness == 0.125e-3 and p.material is gy70 for p in plies)
    axis = parse_stacking(text, gy70, 0.125e-3, angle_from="axis")
    assert [p.angle for p in axis] == [90.0 - a for a in angles]


@pytest.mark.parametrize("text", ["45/-45", "[45/-45", "[]s", "[45/x]s", "[45//0]", "[45]0", "[45]s2", ""])
def test_parse_stacking_errors(gy70, text):
    with pytest.raises(LaminateError) as err:
        parse_stacking(text, gy70, 0.1e-3)
    assert repr(text) in str(err.value) or repr(text.strip()) in str(err.value) or "[45" in str(err.value)
    assert "expected" in str(err.value)


def test_parse_stacking_bad_arguments(gy70):
    with pytest.raises(LaminateError, match="angle_from"):
        parse_stacking("[0]", gy70, 1e-4, angle_from="x")
    with pytest.raises(LaminateError, match="ply_thickness"):
        parse_stacking("[0]", gy70, -1e-4)


def test_material_defaults_and_errors():
    m = Material("m", 100e9, 10e9, 5e9, 0.3, 1500.0)
    assert (m.E3, m.G13, m.nu23) == (10e9, 5e9, 0.3)
    assert m.G23 == pytest.approx(10e9 / 2.6, rel=1e-15)
    # plane-stress positive definiteness: nu12^2 E2/E1 < 1 -> nu12 < sqrt(10) here
    with pytest.raises(LaminateError, match=r"nu12 = 3\.5.*1 - nu12\^2 E2/E1 > 0"):
        Material("bad", 100e9, 10e9, 5e9, 3.5, 1500.0)
    with pytest.raises(LaminateError, match=r"E1 = -1.*E1 > 0"):
        Material("bad", -1.0, 10e9, 5e9, 0.3, 1500.0)
    with pytest.raises(LaminateError, match=r"rho = 0\.0.*rho > 0"):
        Material("bad", 100e9, 10e9, 5e9, 0.3, 0.0)
    with pytest.raises(LaminateError, match=r"G23.*not finite"):
        Material("bad", 100e9, 10e9, 5e9, 0.3, 1.0, G23=float("nan"))
    with pytest.raises(LaminateError, match=r"nu23 = 1\.2.*\|nu23\| < 1"):
        Material("bad", 100e9, 10e9, 5e9, 0.3, 1.0, nu23=1.2, G23=1e9)
    assert issubclass(LaminateError, ValueError)


def test_laminate_errors(gy70):
    with pytest.raises(LaminateError, match="at least one ply"):
        Laminate([])
    with pytest.raises(LaminateError, match=r"thickness = 0\.0.*> 0"):
        Laminate([Ply(gy70, 0.0, 0.0)])
    with pytest.raises(LaminateError, match="angle.*not finite"):
        Laminate([Ply(gy70, 1e-4, float("inf"))])


def test_mirrored_flips_the_odd_terms(gy70):
    """theta -> -theta flips A16, A26, B16, B26, D16, D26 and K12, K13, K24, K43; K11, K22, K44, K53, A44 unchanged."""
    lam = Laminate(parse_stacking("[30/75/-10]", gy70, 0.1e-3))
    mir = lam.mirrored()
    for k in ("K11", "K22", "K44", "K53", "K14", "K23", "A44"):
        assert getattr(mir, k) == pytest.approx(getattr(lam, k), rel=1e-12)
    for k in ("K12", "K13", "K24", "K43"):
        assert getattr(mir, k) == pytest.approx(-getattr(lam, k), rel=1e-12)
        assert abs(getattr(lam, k)) > 0
