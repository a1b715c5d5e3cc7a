"""Coupled thin-walled cantilevers (CUS-, CAS-like and fully coupled 7x7) against independent solutions.

Independent solution: a Ritz method on the same energy functional
``1/2 int eps^T A eps dx`` / ``1/2 int fdot^T M_s fdot dx`` (+ tip mass), eps over STRAIN_NAMES_7, with global
clamped-admissible Legendre polynomials (u, V, W, psi_V, psi_W: x P_k; phi: x^2 P_k so that phi = phi' = 0 at
the root, warping restrained), written here without any beam_fe element code. At zero couplings the FE is
compared with the exact uncoupled solutions: St-Venant rod (extension), Timoshenko transfer matrix
(bending + shear + rotary inertia, both planes) and the Vlasov characteristic equation (torsion).

CUS section: Chandra-Stemple-Chopra box (docs/theory.md §S5), VABS values converted to SI
(lb -> 4.44822 N, in -> 0.0254 m): a11 = 6.392e6 N, a17 = 1.2135e4 N m, a77 = 48.18 N m^2,
a22 = 495 N m^2 (lateral), a33 = 190 N m^2 (transverse), a44 = 4.0e5 N, a55 = 1.75e5 N, and bending-shear
a34 = 5.876e3 N m (S25 = 5.201e4 lb in, transverse bending with shear_V) and a25 = 6.367e3 N m
(S36 = 5.635e4 lb in, lateral bending with shear_W). (A bending-shear term of 2.3e4 N m would make the
section indefinite: 495 * 1.75e5 < 2.3e4^2.) Warping a66 = 0.25 N m^4 is synthetic (kL ~ 11), the box length
L = 0.762 m (30 in), inertia from the thin-walled box (rho = 1446 kg/m^3, midline 23.4 x 12.7 mm, t = 0.76 mm).
CAS section: the same diagonal with a37 = 0.5 sqrt(a33 a77) (flap bending-twist) and
a14 = 0.5 sqrt(a11 a44) (extension-shear).
"""

import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from numpy.polynomial.legendre import Legendre, leggauss
from scipy.linalg import eigh, expm
from scipy.optimize import brentq
from test_warping import vlasov_omegas

from beam_fe import BeamModel, BeamParams, CrossSection

LENGTH = 0.762
DIAG = np.array([6.392e6, 495.0, 190.0, 4.0e5, 1.75e5, 0.25, 48.18])
MASS = {"mass_per_length": 0.0797, "rotary_inertia_V": 6.2e-6, "rotary_inertia_W": 2.46e-6, "polar_inertia": 8.66e-6}
WARPING_INERTIA = 2.0e-8  # kg m^3 (synthetic)


def cus_matrix():
    a = np.diag(DIAG)
    a[0, 6] = a[6, 0] = 1.2135e4  # extension-twist a17
    a[1, 4] = a[4, 1] = 6.367e3  # a25: bending_V - shear_W
    a[2, 3] = a[3, 2] = 5.876e3  # a34: bending_W - shear_V
    return a


def cas_matrix():
    a = np.diag(DIAG)
    a[2, 6] = a[6, 2] = 0.5 * math.sqrt(DIAG[2] * DIAG[6])  # a37 flap bending-twist
    a[0, 3] = a[3, 0] = 0.5 * math.sqrt(DIAG[0] * DIAG[3])  # a14 extension-shear
    return a


def dense_matrix(seed=7):
    """Every coupling non-zero: D^1/2 C D^1/2 with a random correlation matrix C (|c_ij| <= ~0.45)."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(7, 7)) + 2.5 * np.eye(7)
    c = x @ x.T
    d = np.sqrt(np.diag(c))
    c = c / np.outer(d, d)
    s = np.sqrt(DIAG)
    return c * np.outer(s, s)


def make_section(a, couplings=None):
    return CrossSection(a, **MASS, warping_inertia=WARPING_INERTIA, mass_couplings=couplings)


# ------------------------------------------------------------------------------------- Ritz reference
def ritz_omegas(a, ms, length, tip_mass, n_terms=24, count=10):
    """Ritz eigen-solution of the 7-field energy functional with global Legendre polynomials."""
    xq, wq = leggauss(3 * n_terms + 12)
    jac = length / 2.0
    t = Polynomial([0.5, 0.5])  # x / L in terms of xi
    basis = {
        "c0": [Legendre.basis(k).convert(kind=Polynomial) * t for k in range(n_terms)],
        "c1": [Legendre.basis(k).convert(kind=Polynomial) * t * t for k in range(n_terms)],
    }

    def evaluate(kind, order):
        return np.array([[p.deriv(order)(x) / jac**order if order else p(x) for x in xq] for p in basis[kind]]).T

    val0, d10 = evaluate("c0", 0), evaluate("c0", 1)
    val1, d11, d21 = evaluate("c1", 0), evaluate("c1", 1), evaluate("c1", 2)
    nq, n = xq.size, n_terms
    ndof = 6 * n
    sl = {f: slice(f * n, (f + 1) * n) for f in range(6)}  # fields u, V, W, psi_V, psi_W, phi
    b = np.zeros((nq, 7, ndof))
    b[:, 0, sl[0]] = d10  # u'
    b[:, 1, sl[3]] = d10  # psi_V'
    b[:, 2, sl[4]] = d10  # psi_W'
    b[:, 3, sl[1]], b[:, 3, sl[3]] = d10, -val0  # V' - psi_V
    b[:, 4, sl[2]], b[:, 4, sl[4]] = d10, -val0  # W' - psi_W
    b[:, 5, sl[5]] = -d21  # -phi''
    b[:, 6, sl[5]] = d11  # phi'
    nm = np.zeros((nq, 7, ndof))
    for f in range(5):
        nm[:, f, sl[f]] = val0
    nm[:, 5, sl[5]] = val1
    nm[:, 6, sl[5]] = d11
    k = np.einsum("q,qki,kl,qlj->ij", wq * jac, b, a, b)
    m = np.einsum("q,qki,kl,qlj->ij", wq * jac, nm, ms, nm)
    tip = np.array([p(1.0) for p in basis["c0"]])
    for f in range(3):
        m[sl[f], sl[f]] += tip_mass * np.outer(tip, tip)
    lam = eigh(k, m, eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(lam)


def fe_omegas(section, count, n_el=30, tip_mass=0.0):
    model = BeamModel(BeamParams(L=LENGTH, tip_mass=tip_mass, n_el=n_el), section)
    assert model.warping_restrained
    return 2 * math.pi * model.frequencies_hz(count)


# ------------------------------------------------------------------------- exact uncoupled references
def timoshenko_omegas(ei, kga, m, rho_i, length, count, w_max):
    """Clamped-free Timoshenko beam: z = [V, psi, Q, M], z' = A z; roots of det expm(A L)[Q, M; Q0, M0]."""

    def det(w):
        a = np.array(
            [
                [0.0, 1.0, 1.0 / kga, 0.0],
                [0.0, 0.0, 0.0, 1.0 / ei],
                [-m * w * w, 0.0, 0.0, 0.0],
                [0.0, -rho_i * w * w, -1.0, 0.0],
            ]
        )
        e = expm(a * length)
        return e[2, 2] * e[3, 3] - e[2, 3] * e[3, 2]

    grid = np.linspace(1.0, w_max, 6000)
    vals = [det(w) for w in grid]
    roots = [
        brentq(det, lo, hi, xtol=1e-12 * hi)
        for lo, hi, fl, fh in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True)
        if fl * fh < 0.0
    ]
    return roots[:count]


def test_uncoupled_section_matches_timoshenko_vlasov_and_rod():
    """Zero couplings: FE = exact Timoshenko (both planes) / Vlasov / rod frequencies (30 elements)."""
    sec = make_section(np.diag(DIAG))
    fe = fe_omegas(sec, 10)
    w_max = 1.05 * fe[-1]
    m = MASS["mass_per_length"]
    exact = []
    exact += timoshenko_omegas(DIAG[1], DIAG[3], m, MASS["rotary_inertia_V"], LENGTH, 10, w_max)  # lateral V
    exact += timoshenko_omegas(DIAG[2], DIAG[4], m, MASS["rotary_inertia_W"], LENGTH, 10, w_max)  # transverse W
    exact += list(vlasov_omegas(DIAG[6], DIAG[5], MASS["polar_inertia"], WARPING_INERTIA, LENGTH, 4))
    exact += [(2 * n - 1) * math.pi / (2 * LENGTH) * math.sqrt(DIAG[0] / m) for n in (1, 2)]
    exact = np.sort(exact)[:10]
    np.testing.assert_allclose(fe, exact, rtol=5e-3)
    np.testing.assert_allclose(fe[:2], exact[:2], rtol=1e-6)  # measured: 3e-8, 3e-8
    np.testing.assert_allclose(fe, exact, rtol=2e-4)  # measured max 8.1e-5 (mode 8, shear-stiff short beam)
    # and the Ritz reference agrees with the exact values too (validates the reference itself)
    np.testing.assert_allclose(ritz_omegas(np.diag(DIAG), sec.mass_matrix(), LENGTH, 0.0), exact, rtol=1e-6)


@pytest.mark.parametrize("kind", ["CUS", "CAS", "dense"])
def test_coupled_cantilever_against_ritz(kind):
    """First 6 (and 10) FE frequencies (30 elements) vs the 24-term Ritz solution within 0.5 %."""
    a = {"CUS": cus_matrix, "CAS": cas_matrix, "dense": dense_matrix}[kind]()
    couplings = None
    if kind == "dense":  # plus an inertia coupling V - phi (mass centre offset, synthetic)
        couplings = np.zeros((7, 7))
        couplings[1, 5] = couplings[5, 1] = 0.3 * math.sqrt(MASS["mass_per_length"] * MASS["polar_inertia"])
    sec = make_section(a, couplings)
    tip_mass = 0.05 if kind == "CAS" else 0.0
    fe = fe_omegas(sec, 10, tip_mass=tip_mass)
    ref = ritz_omegas(a, sec.mass_matrix(), LENGTH, tip_mass)
    np.testing.assert_allclose(fe[:6], ref[:6], rtol=5e-3)
    np.testing.assert_allclose(fe, ref, rtol=1e-3)  # measured max: CUS 5.8e-5, CAS 6.4e-5, dense 6.3e-4
    # the couplings matter: the uncoupled frequencies differ by more than the tolerance
    unc = fe_omegas(make_section(np.diag(DIAG)), 10, tip_mass=tip_mass)
    assert np.max(np.abs(fe / unc - 1.0)) > 0.02


def test_coupled_mesh_convergence():
    """CUS section: error of the first 6 frequencies vs Ritz drops by >= 2^3.5 per mesh halving."""
    a = cus_matrix()
    sec = make_section(a)
    ref = ritz_omegas(a, sec.mass_matrix(), LENGTH, 0.0, count=6)
    errs = [np.max(np.abs(fe_omegas(sec, 6, n_el=n) / ref - 1.0)) for n in (4, 8, 16)]
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(o > 3.5 for o in orders)


def test_static_coupled_tip_load_against_ritz():
    """CUS section, tip torque: extension-twist coupling a17 gives tip_U; FE matches the exact solution."""
    a = cus_matrix()
    model = BeamModel(BeamParams(L=LENGTH, tip_mass=0.0), make_section(a))
    u = np.linalg.solve(model.K, model.tip["tip_twist"])
    # exact: bending is not loaded; with N = a11 u' + a17 phi' = 0 (free tip, no axial load) the twist is a
    # Vlasov cantilever with GJ* = a77 - a17^2 / a11, and u' = -a17 / a11 phi'
    gj = a[6, 6] - a[0, 6] ** 2 / a[0, 0]
    k = math.sqrt(gj / a[5, 5])
    phi_l = (LENGTH - math.tanh(k * LENGTH) / k) / gj
    # (not nodally exact: u' is linear per element while phi' is hyperbolic; measured 4e-7)
    assert float(model.tip["tip_twist"] @ u) == pytest.approx(phi_l, rel=1e-5)
    assert float(model.tip["tip_U"] @ u) == pytest.approx(-a[0, 6] / a[0, 0] * phi_l, rel=1e-5)
