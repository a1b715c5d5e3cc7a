"""Static responses: thermal moment (exact), thick Timoshenko beam, shear locking, load/slope operators."""

import math

import numpy as np
import pytest

from beam_fe import STRAIN_NAMES, STRAIN_NAMES_7, BeamModel, BeamParams, CrossSection, circular_tube
from beam_fe.element import element_stiffness

ALPHA_T = 1.692e-5  # 1/K, Ko & Kim Table 2
THETA = 9.69  # K, steady perturbation temperature (docs/theory.md §T2)


def loads(model, n_t=0.0, m_v=0.0, m_w=0.0):
    ns = model.n_stations
    parts = [np.broadcast_to(np.asarray(v, dtype=float), (ns,)) for v in (n_t, m_v, m_w)]
    return np.concatenate(parts)


def test_section_of_the_isotropic_tube():
    sec = circular_tube(E=1.93e11, nu=0.3, rho=7010.0, R=1.092e-2, h=2.35e-4)
    area, inertia = 2 * math.pi * 1.092e-2 * 2.35e-4, math.pi * 1.092e-2**3 * 2.35e-4
    g = 1.93e11 / 2.6
    legacy = [1.93e11 * area, 0.5 * g * area, 0.5 * g * area, 2 * g * inertia, 1.93e11 * inertia, 1.93e11 * inertia]
    np.testing.assert_allclose(np.diag(sec.stiffness6), legacy, rtol=1e-14)
    # canonical 7x7 order [extension, bending_V, bending_W, shear_V, shear_W, warping, twist]; F_w = 0
    np.testing.assert_allclose(
        np.diag(sec.stiffness),
        [1.93e11 * area, 1.93e11 * inertia, 1.93e11 * inertia, 0.5 * g * area, 0.5 * g * area, 0.0, 2 * g * inertia],
        rtol=1e-14,
    )
    assert np.count_nonzero(sec.stiffness - np.diag(np.diag(sec.stiffness))) == 0
    assert sec.warping_rigidity == 0.0 and sec.warping_inertia == 0.0
    # docs/theory.md §T5: EI = 185.5 N m^2, m = 0.1130 kg/m
    assert sec.stiffness[1, 1] == pytest.approx(185.5, rel=1e-3)
    assert sec.mass_per_length == pytest.approx(0.1130, rel=1e-3)
    assert len(STRAIN_NAMES) == 6 and STRAIN_NAMES[4] == "kappa_V"
    assert STRAIN_NAMES_7 == ("extension", "bending_V", "bending_W", "shear_V", "shear_W", "warping", "twist")
    # a legacy 6x6 (old order) is converted to the same 7x7
    old = CrossSection(
        np.diag(legacy), sec.mass_per_length, sec.rotary_inertia_V, sec.rotary_inertia_W, sec.polar_inertia
    )
    np.testing.assert_array_equal(old.stiffness, sec.stiffness)
    assert old.info["legacy_6x6"]


def test_uniform_thermal_moment_tip_deflection_is_exact():
    """M_T_V = pi E alpha R^2 h Theta: tip_V = -alpha Theta L^2 / (2R) (~ -0.262 m) to 1e-10 (docs/theory.md §T4)."""
    p = BeamParams()
    model = BeamModel(p)
    m_t = math.pi * p.E * ALPHA_T * p.R**2 * p.h * THETA
    model.u = model.static_solve(loads(model, m_v=m_t))
    out = model.outputs()
    tip_exact = -ALPHA_T * THETA * p.L**2 / (2 * p.R)
    assert tip_exact == pytest.approx(-0.262, abs=1e-3)
    assert out["tip_V"] == pytest.approx(tip_exact, rel=1e-10)
    assert out["slope_V"][-1] == pytest.approx(-ALPHA_T * THETA * p.L / p.R, rel=1e-10)
    # the slope is linear in x at every station: kappa_V = -M_T_V / EI
    np.testing.assert_allclose(out["slope_V"], -ALPHA_T * THETA / p.R * model.x_stations, rtol=0, atol=1e-12)
    assert abs(out["tip_W"]) < 1e-14 and abs(out["tip_U"]) < 1e-14 and abs(out["tip_twist"]) < 1e-14
    # same moment about the other axis bends W identically
    model.u = model.static_solve(loads(model, m_w=m_t))
    assert model.outputs()["tip_W"] == pytest.approx(tip_exact, rel=1e-10)


def test_uniform_thermal_force_extension():
    """Uniform N_T: u' = N_T / EA, tip_U = N_T L / EA (exact)."""
    p = BeamParams()
    model = BeamModel(p)
    n_t = 12.5
    model.u = model.static_solve(loads(model, n_t=n_t))
    assert model.outputs()["tip_U"] == pytest.approx(n_t * p.L / p.section().stiffness[0, 0], rel=1e-10)


def test_short_thick_beam_tip_load_timoshenko():
    """L/R = 3, tip force P: delta = P L^3/(3 EI) + P L/(k G A) within 0.5 %, shear part > 5 %."""
    p = BeamParams(L=3 * 1.092e-2, tip_mass=0.0, n_el=8)
    model = BeamModel(p)
    a = p.section().stiffness
    force = 2.0
    u = np.linalg.solve(model.K, force * model.tip["tip_V"])
    delta = float(model.tip["tip_V"] @ u)
    bending, shear = force * p.L**3 / (3 * a[1, 1]), force * p.L / a[3, 3]
    assert delta == pytest.approx(bending + shear, rel=5e-3)
    assert shear / (bending + shear) > 0.05  # here 46 %
    assert delta > 1.05 * bending


def _tip_deflection_plane(n_el, length, a, assumed_shear):
    """Tip V under a unit tip load, assumed (B-bar) or displacement-compatible shear (test-side assembly)."""
    ke = element_stiffness(a, np.full(n_el, length / n_el), assumed_shear=assumed_shear)
    nd = 7 * (2 * n_el + 1)
    k = np.zeros((nd, nd))
    for e in range(n_el):
        d = np.arange(14 * e, 14 * e + 21)
        k[np.ix_(d, d)] += ke[e]
    f = np.zeros(nd)
    f[nd - 7 + 1] = 1.0
    u = np.linalg.solve(k[7:, 7:], f[7:])  # root warping DOF clamped too: torsion is not loaded here
    return u[nd - 7 + 1 - 7]


@pytest.mark.parametrize("slenderness", [10.0, 100.0, 1000.0])
def test_no_shear_locking_slenderness_sweep(slenderness):
    """4 elements, L/R up to 1000: tip deflection = EB + shear value within 0.5 % (assumed shear strain,
    identical to the uniform 2-point reduced rule for the uncoupled Timoshenko terms).

    Contrast: the displacement-compatible (fully integrated) quadratic element locks (mildly, being
    quadratic): with 4 elements at L/R = 1000 it is ~1.6 % too stiff, against < 1e-6 for the assumed strain.
    """
    r = 1.092e-2
    p = BeamParams(L=slenderness * r, tip_mass=0.0, n_el=4)
    model = BeamModel(p)
    a = p.section().stiffness
    delta = float(model.tip["tip_V"] @ np.linalg.solve(model.K, model.tip["tip_V"]))
    eb = p.L**3 / (3 * a[1, 1])
    assert delta == pytest.approx(eb + p.L / a[3, 3], rel=5e-3)
    assert delta == pytest.approx(eb + p.L / a[3, 3], rel=1e-6)  # measured: < 2e-12 (nodally exact)
    assert _tip_deflection_plane(4, p.L, a, assumed_shear=True) == pytest.approx(delta, rel=1e-9)
    if slenderness >= 1000.0:
        assert delta == pytest.approx(eb, rel=5e-3)
        locked = _tip_deflection_plane(4, p.L, a, assumed_shear=False)
        assert locked < 0.99 * eb


def test_load_and_slope_operators_virtual_work():
    """S and G shapes; S differentiates a quadratic V exactly; G gives int eps^T sigma_T dx (virtual work)."""
    p = BeamParams(n_el=7, L=2.0)
    model = BeamModel(p)
    ns = model.n_stations
    assert model.G.shape == (model.n_free, 3 * ns)
    assert model.S.shape == (2 * ns, model.n_free)
    assert model.n_free == 14 * p.n_el + 1  # 7 DOFs per node; tube: no warping rigidity, root theta_w free
    assert model.G_B.shape == (model.n_free, ns) and not model.warping_restrained
    np.testing.assert_allclose(model.x_stations, np.arange(ns) * p.L / p.n_el, rtol=0, atol=1e-15)
    x = np.linspace(0.0, p.L, 2 * p.n_el + 1)[1:]
    f = model.dof_field
    # field: u = x, V = x^2/2, psi_V = x (kappa_V = 1), W = 3 x^2/2, psi_W = 3x, phi = 0
    u = np.zeros(model.n_free)
    u[f == 0] = x
    u[f == 1], u[f == 3] = x**2 / 2, x
    u[f == 2], u[f == 4] = 1.5 * x**2, 3 * x
    slopes = model.S @ u
    np.testing.assert_allclose(slopes[:ns], model.x_stations, rtol=0, atol=1e-13)
    np.testing.assert_allclose(slopes[ns:], 3 * model.x_stations, rtol=0, atol=1e-13)
    # virtual work  loads^T G^T u = int (N_T u' - M_T_V kappa_V - M_T_W kappa_W) dx, loads linear in x
    xs = model.x_stations
    work = (model.G @ loads(model, n_t=xs, m_v=1.0 + xs, m_w=2.0)) @ u
    assert work == pytest.approx(p.L**2 / 2 - (p.L + p.L**2 / 2) - 2.0 * 3 * p.L, rel=1e-13)
    # tip selectors
    model.u = u
    out = model.outputs()
    assert out["tip_U"] == pytest.approx(p.L) and out["tip_V"] == pytest.approx(p.L**2 / 2)
    assert out["tip_W"] == pytest.approx(1.5 * p.L**2) and out["tip_twist"] == 0.0
