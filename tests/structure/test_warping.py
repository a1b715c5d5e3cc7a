"""Restrained (Vlasov) warping: tip-torque cantilever, torsion frequencies, mesh convergence, operators.

Section: the HST tube's stiffness with a synthetic warping rigidity ``a66 = E Gamma = GJ / k^2`` chosen for a
given ``kL``; warping is restrained at the clamped root (theta_w = phi' = 0) and free at the tip (B_w = 0).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from beam_fe import DOF_NAMES, BeamModel, BeamParams, CrossSection

TORQUE = 1e-3  # N m


def warping_section(kl: float, length: float, warping_inertia: float = 0.0) -> CrossSection:
    tube = BeamParams().section()
    a = tube.stiffness.copy()
    gj = a[6, 6]
    a[5, 5] = gj * (length / kl) ** 2 if kl > 0 else 0.0
    return CrossSection(
        a,
        tube.mass_per_length,
        tube.rotary_inertia_V,
        tube.rotary_inertia_W,
        tube.polar_inertia,
        warping_inertia=warping_inertia,
    )


def tip_twist(model: BeamModel, torque: float = TORQUE) -> float:
    u = np.linalg.solve(model.K, torque * model.tip["tip_twist"])
    return float(model.tip["tip_twist"] @ u)


def restrained_tip_twist(torque, gj, kl, length):
    """phi(L) = T / GJ [L - tanh(kL) / k] (Vlasov cantilever, warping restrained at the root)."""
    k = kl / length
    return torque / gj * (length - math.tanh(kl) / k)


@pytest.mark.parametrize("kl", [0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
def test_restrained_torsion_tip_torque(kl):
    """Within 0.5 % for kL = 0.5 ... 20 (measured with 30 elements: |err| < 1e-9 for every kL)."""
    p = BeamParams(tip_mass=0.0)
    sec = warping_section(kl, p.L)
    model = BeamModel(p, sec)
    assert model.warping_restrained and model.n_free == 14 * p.n_el
    exact = restrained_tip_twist(TORQUE, sec.stiffness[6, 6], kl, p.L)
    assert tip_twist(model) == pytest.approx(exact, rel=5e-3)
    assert tip_twist(model) == pytest.approx(exact, rel=1e-8)
    # warping amplitude at the tip: phi'(L) = T / GJ (1 - 1 / cosh kL)
    u = np.linalg.solve(model.K, TORQUE * model.tip["tip_twist"])
    rate = TORQUE / sec.stiffness[6, 6] * (1.0 - 1.0 / math.cosh(kl))
    assert float(model.tip["tip_twist_rate"] @ u) == pytest.approx(rate, rel=1e-6)
    # the restraint matters: the free-warping value is larger by tanh(kL) / (kL)
    free = TORQUE * p.L / sec.stiffness[6, 6]
    assert exact < free * (1.0 - 0.9 * math.tanh(kl) / kl)


def test_free_warping_limit():
    """a66 = 0 (root theta_w left free): phi(L) = T L / GJ to round-off; tiny a66 tends to it as 1/(kL)."""
    p = BeamParams(tip_mass=0.0)
    sec = warping_section(0.0, p.L)
    model = BeamModel(p, sec)
    assert not model.warping_restrained and model.n_free == 14 * p.n_el + 1
    gj = sec.stiffness[6, 6]
    assert tip_twist(model) == pytest.approx(TORQUE * p.L / gj, rel=1e-10)
    # a66 -> 0 with the root restrained: kL = 200, 400 -> T L / GJ (1 - 1/kL) within 1e-4
    for kl in (200.0, 400.0):
        m = BeamModel(BeamParams(tip_mass=0.0, n_el=60), warping_section(kl, p.L))
        assert tip_twist(m) == pytest.approx(restrained_tip_twist(TORQUE, gj, kl, p.L), rel=1e-4)
    # forcing the restraint on the a66 = 0 section leaves only a one-element boundary layer
    forced = BeamModel(p, sec, warping_restrained=True)
    assert tip_twist(forced) == pytest.approx(TORQUE * p.L / gj, rel=2e-2)


def vlasov_omegas(gj, eg, ip, iw, length, count):
    """Exact clamped(restrained)-free Vlasov torsion: E Gamma phi'''' - (GJ - I_w w^2) phi'' - I_p w^2 phi = 0.

    phi = c1 e^{a(x-L)} + c2 e^{-a x} + c3 cos(b x) + c4 sin(b x),
    a^2, -b^2 = [g +- sqrt(g^2 + 4 E Gamma I_p w^2)] / (2 E Gamma),  g = GJ - I_w w^2;
    BCs phi(0) = phi'(0) = 0, B_w(L) ~ phi''(L) = 0, g phi'(L) - E Gamma phi'''(L) = 0.
    The roots of det(w) are bracketed on a fine grid and polished with brentq.
    """

    def det(w):
        g = gj - iw * w * w
        disc = math.sqrt(g * g + 4.0 * eg * ip * w * w)
        a = math.sqrt((g + disc) / (2.0 * eg))
        b = math.sqrt((-g + disc) / (2.0 * eg))
        e0 = math.exp(-a * length)
        cl, sl = math.cos(b * length), math.sin(b * length)
        # columns: e^{a(x-L)}, e^{-a x}, cos(b x), sin(b x); derivatives d^n at x = 0 / x = L
        rows = [
            [e0, 1.0, 1.0, 0.0],  # phi(0)
            [a * e0, -a, 0.0, b],  # phi'(0)
            [a**2, a**2 * e0, -(b**2) * cl, -(b**2) * sl],  # phi''(L)
            [
                g * a - eg * a**3,
                -(g * a - eg * a**3) * e0,
                -g * b * sl - eg * b**3 * sl,
                g * b * cl + eg * b**3 * cl,
            ],  # g phi' - EG phi''' at L
        ]
        scale = np.array([1.0, max(a, b), max(a, b) ** 2, abs(g) * max(a, b) + eg * max(a, b) ** 3])
        return float(np.linalg.det(np.array(rows) / scale[:, None]))

    w_rod = math.pi / (2.0 * length) * math.sqrt(gj / ip)
    grid = np.linspace(
        1e-3 * w_rod, (2 * count + 2) * w_rod * (1.0 + eg / gj * (count * math.pi / length) ** 2) ** 0.5, 40000
    )
    vals = [det(w) for w in grid]
    roots = []
    for lo, hi, flo, fhi in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if flo * fhi < 0.0:
            roots.append(brentq(det, lo, hi, xtol=1e-13 * hi))
            if len(roots) == count:
                break
    return np.array(roots)


def torsion_block_omegas(model, count):
    """FE torsion frequencies: eigenvalues of the (decoupled) phi / theta_w block."""
    from scipy.linalg import eigh

    idx = np.flatnonzero(model.dof_field >= 5)
    lam = eigh(model.K[np.ix_(idx, idx)], model.M[np.ix_(idx, idx)], eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(lam)


def test_vlasov_reference_limits():
    """The exact solver reproduces the St-Venant rod (a66 -> 0) and the rod value rises with a66."""
    p = BeamParams(tip_mass=0.0)
    sec = p.section()
    gj, ip = sec.stiffness[6, 6], sec.polar_inertia
    rod = (2 * np.arange(1, 4) - 1) * math.pi / (2 * p.L) * math.sqrt(gj / ip)
    np.testing.assert_allclose(vlasov_omegas(gj, gj * (p.L / 1e4) ** 2, ip, 0.0, p.L, 3), rod, rtol=1e-3)
    assert vlasov_omegas(gj, gj * (p.L / 2.0) ** 2, ip, 0.0, p.L, 1)[0] > 1.1 * rod[0]


@pytest.mark.parametrize("kl", [0.5, 2.0, 5.0, 20.0])
@pytest.mark.parametrize("with_warping_inertia", [False, True])
def test_vlasov_torsion_frequencies(kl, with_warping_inertia):
    """First 4 torsion frequencies vs the exact Vlasov cantilever within 0.5 % (measured: < 1e-7)."""
    p = BeamParams(tip_mass=0.0)
    tube = p.section()
    iw = 0.3 * tube.polar_inertia * (p.L / kl) ** 2 if with_warping_inertia else 0.0
    sec = warping_section(kl, p.L, warping_inertia=iw)
    model = BeamModel(p, sec)
    exact = vlasov_omegas(sec.stiffness[6, 6], sec.stiffness[5, 5], sec.polar_inertia, iw, p.L, 4)
    fe = torsion_block_omegas(model, 4)
    np.testing.assert_allclose(fe, exact, rtol=5e-3)
    np.testing.assert_allclose(fe, exact, rtol=1e-6)
    # the torsion modes are found (and classified) in the full model, too
    full = [m["omega_rad_s"] for m in model.modes(120) if m["type"] == "torsion"][:2]
    np.testing.assert_allclose(full, exact[:2], rtol=1e-6)


def test_mesh_convergence_rate():
    """kL = 20: tip-twist and first torsion-frequency errors fall with order ~6-8 (C1 quintic twist)."""
    length = BeamParams().L
    kl = 20.0
    sec = warping_section(kl, length)
    gj = sec.stiffness[6, 6]
    exact = restrained_tip_twist(TORQUE, gj, kl, length)
    errors = [abs(tip_twist(BeamModel(BeamParams(tip_mass=0.0, n_el=n), sec)) / exact - 1.0) for n in (4, 8, 16)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    # measured: errors 5.8e-5, 7.9e-7, 5.1e-9 -> orders 6.2, 7.3 (asymptotically 8 = 2 (p - 1), p = 5)
    assert errors[0] > errors[1] > errors[2]
    assert orders[0] > 5.5 and 6.5 < orders[1] < 8.5
    # first torsion frequency, n_el = 3, 6, 12: measured errors 2.5e-4, 5.4e-6, 4.5e-8 -> orders 5.5, 6.9
    w_exact = vlasov_omegas(gj, sec.stiffness[5, 5], sec.polar_inertia, 0.0, length, 1)[0]
    werr = [
        torsion_block_omegas(BeamModel(BeamParams(tip_mass=0.0, n_el=n), sec), 1)[0] / w_exact - 1.0 for n in (3, 6, 12)
    ]
    assert all(e > 0.0 for e in werr)  # conforming, consistent mass: from above
    worders = [math.log2(werr[i] / werr[i + 1]) for i in range(2)]
    assert worders[0] > 5.0 and worders[1] > 6.3


def test_dof_layout_operators_and_bimoment_load():
    """7 DOFs per node, root clamped incl. warping, G keeps 3 loads, G_B is the bimoment virtual work."""
    assert DOF_NAMES == ("u", "V", "W", "psi_V", "psi_W", "phi", "theta_w")
    p = BeamParams(tip_mass=0.0, n_el=5, L=2.0)
    sec = warping_section(3.0, p.L)
    model = BeamModel(p, sec)
    ns = model.n_stations
    assert model.G.shape == (model.n_free, 3 * ns) and model.G_B.shape == (model.n_free, ns)
    assert model.S.shape == (2 * ns, model.n_free)
    assert np.array_equal(model.dof_field[:7], np.arange(7))  # node 1 first: the whole root node is clamped
    x = np.linspace(0.0, p.L, 2 * p.n_el + 1)[1:]
    # phi = x^3 (phi' = 3x^2, -phi'' = -6x) is represented exactly by the quintic Hermite field
    u = np.zeros(model.n_free)
    u[model.dof_field == 5] = x**3
    u[model.dof_field == 6] = 3 * x**2
    xs = model.x_stations
    work = model.bimoment_load_vector(1.0 + xs) @ u  # int (-phi'') B_w^T dx, B_w^T = 1 + x
    assert work == pytest.approx(-(3 * p.L**2 + 2 * p.L**3), rel=1e-12)
    assert not (model.G.T @ u).any()  # twist/warping do no work on [N_T, M_T_V, M_T_W]
    # strain energy of that field: 1/2 int (a66 36 x^2 + a77 9 x^4) dx
    a66, a77 = sec.stiffness[5, 5], sec.stiffness[6, 6]
    assert 0.5 * u @ model.K @ u == pytest.approx(0.5 * (12 * a66 * p.L**3 + 9 * a77 * p.L**5 / 5), rel=1e-11)
    model.u = u
    out = model.outputs()
    assert out["tip_twist"] == pytest.approx(p.L**3) and out["tip_twist_rate"] == pytest.approx(3 * p.L**2)
    with pytest.raises(ValueError, match="n_stations"):
        model.bimoment_load_vector(np.ones(ns + 1))


def test_section_validation():
    tube = BeamParams().section()
    bad = tube.stiffness.copy()
    bad[5, 6] = bad[6, 5] = 1.0  # coupling to warping without warping rigidity
    with pytest.raises(ValueError, match="a66"):
        CrossSection(bad, 1.0, 0.0, 0.0, 1.0)
    bad = tube.stiffness.copy()
    bad[1, 4] = bad[4, 1] = 2.0 * math.sqrt(bad[1, 1] * bad[4, 4])
    with pytest.raises(ValueError, match="positive definite"):
        CrossSection(bad, 1.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="7x7"):
        CrossSection(np.eye(5), 1.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="warping_inertia"):
        CrossSection(tube.stiffness, 1.0, 0.0, 0.0, 1.0, warping_inertia=-1.0)
