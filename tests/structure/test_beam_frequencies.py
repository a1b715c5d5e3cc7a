"""Natural frequencies of the clamped-free tube against closed-form Euler-Bernoulli / rod results."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from beam_fe import BeamModel, BeamParams, CrossSection


def tip_mass_roots(mass_ratio: float, count: int) -> list[float]:
    """Roots of 1 + cos l cosh l + mu l (cos l sinh l - sin l cosh l) = 0 (docs/theory.md §T5).

    Divided by cosh l to keep the function O(1) for large l.
    """

    def fun(lam):
        return (
            1.0 / math.cosh(lam) + math.cos(lam) + mass_ratio * lam * (math.cos(lam) * math.tanh(lam) - math.sin(lam))
        )

    grid = np.linspace(1e-3, 4.0 * count + 4.0, 20000)
    vals = [fun(x) for x in grid]
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa * fb < 0.0:
            roots.append(brentq(fun, a, b, xtol=1e-14))
            if len(roots) == count:
                break
    return roots


def eb_frequencies_hz(p: BeamParams, count: int) -> np.ndarray:
    sec = p.section()
    m = sec.mass_per_length
    ei = sec.stiffness[1, 1]  # bending_V in STRAIN_NAMES_7
    lam = np.array(tip_mass_roots(p.tip_mass / (m * p.L), count))
    return lam**2 / p.L**2 * math.sqrt(ei / m) / (2.0 * math.pi)


def test_reference_roots_match_the_theory_values():
    # docs/theory.md §T5: lambda_1 = 1.01450 for M_tip/(m L) = 2.596; f = 0.1900, 2.910, 9.294 Hz
    p = BeamParams()
    np.testing.assert_allclose(eb_frequencies_hz(p, 3), [0.1900, 2.910, 9.294], rtol=5e-4)
    # classical clamped-free roots (Blevins): 1.8751, 4.6941, 7.8548
    np.testing.assert_allclose(tip_mass_roots(0.0, 3), [1.8751, 4.6941, 7.8548], atol=1e-4)


def test_hst_boom_with_tip_mass_bending_pairs():
    """HST defaults: f1..f3 = 0.1900, 2.910, 9.294 Hz within 0.5 %, each a lateral + transverse pair."""
    p = BeamParams()
    model = BeamModel(p)
    modes = model.modes(6)
    exact = eb_frequencies_hz(p, 3)
    for k in range(3):
        pair = modes[2 * k : 2 * k + 2]
        assert {pair[0]["type"], pair[1]["type"]} == {"lateral", "transverse"}
        for mode in pair:
            assert mode["frequency_hz"] == pytest.approx(exact[k], rel=5e-3)
            assert max(mode["energy_share"].values()) > 0.999  # pure V or pure W after the cluster rotation
            assert mode["omega_rad_s"] == pytest.approx(2 * math.pi * mode["frequency_hz"], rel=1e-14)
    # measured: -0.002 %, -0.013 %, -0.035 % (Timoshenko shear + rotary inertia lower f3 slightly below EB)
    np.testing.assert_allclose(model.frequencies_hz(6)[::2], exact, rtol=5e-4)


def test_mesh_convergence_of_f3_is_fourth_order():
    """Self-convergence of f3 against a 64-element reference: observed order ~4 (quadratic elements)."""
    f_ref = BeamModel(BeamParams(n_el=64)).frequencies_hz(6)[4]
    errors = [BeamModel(BeamParams(n_el=n)).frequencies_hz(6)[4] - f_ref for n in (4, 8, 16)]
    assert all(e > 0.0 for e in errors)  # consistent mass + reduced integration: convergence from above
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert errors[0] > errors[1] > errors[2]
    for order in orders:
        assert 3.5 < order < 4.5


@pytest.mark.parametrize("rotary_inertia", [True, False])
def test_cantilever_without_tip_mass_eb_roots(rotary_inertia):
    """Slender cantilever (L/R = 541): Euler-Bernoulli roots 1.8751, 4.6941, 7.8548 within 0.1 %."""
    p = BeamParams(tip_mass=0.0, rotary_inertia=rotary_inertia)
    sec = p.section()
    m, ei = sec.mass_per_length, sec.stiffness[1, 1]
    roots = np.array([1.8751040687, 4.6940911330, 7.8547574382])
    exact = roots**2 / p.L**2 * math.sqrt(ei / m) / (2 * math.pi)
    model = BeamModel(p)
    modes = model.modes(6)
    f = model.frequencies_hz(6)
    np.testing.assert_allclose(f[0::2], exact, rtol=1e-3)
    np.testing.assert_allclose(f[1::2], exact, rtol=1e-3)
    assert [mo["type"] for mo in modes].count("lateral") == 3


def test_axial_and_torsion_frequencies_closed_form():
    """Clamped-free rod: f_n = (2n-1)/(4L) sqrt(EA/m) and (2n-1)/(4L) sqrt(GJ/I_p), no tip mass, 1e-4."""
    p = BeamParams(tip_mass=0.0)
    sec = p.section()
    model = BeamModel(p)
    modes = model.modes(120)
    axial = [mo["frequency_hz"] for mo in modes if mo["type"] == "extension"][:2]
    torsion = [mo["frequency_hz"] for mo in modes if mo["type"] == "torsion"][:2]
    n = np.array([1, 2])
    f_axial = (2 * n - 1) / (4 * p.L) * math.sqrt(sec.stiffness[0, 0] / sec.mass_per_length)
    f_torsion = (2 * n - 1) / (4 * p.L) * math.sqrt(sec.stiffness[6, 6] / sec.polar_inertia)
    np.testing.assert_allclose(axial, f_axial, rtol=1e-4)
    np.testing.assert_allclose(torsion, f_torsion, rtol=1e-4)


def _coupled_tube() -> tuple[BeamParams, CrossSection]:
    """The HST tube with extension-twist (a17) and bending-shear (a25) couplings and a warping rigidity."""
    import dataclasses

    p = BeamParams(tip_mass=0.5)
    sec = p.section()
    a = np.array(sec.stiffness)
    a[0, 6] = a[6, 0] = 0.3 * math.sqrt(a[0, 0] * a[6, 6])
    a[1, 4] = a[4, 1] = 0.3 * math.sqrt(a[1, 1] * a[4, 4])
    a[5, 5] = 1e-4 * a[1, 1] * p.R**2
    return p, dataclasses.replace(sec, stiffness=a, warping_inertia=1e-4 * sec.rotary_inertia_V * p.R**2)


@pytest.mark.parametrize("case", ["hst", "no_rotary_inertia", "no_tip_mass", "coupled"])
@pytest.mark.parametrize("count", [6, 20])
def test_lowest_modes_agree_with_the_dense_inverse_problem(case, count):
    """The lowest modes of BeamModel.eigensolution (subspace iteration on the inverse problem) against a
    dense solve of M phi = mu K phi for the largest mu. Both work with a Cholesky factor of K, whose round-off
    (backward error |dK| <= (kd + 1) eps |L||L^T| for the bandwidth kd) moves lambda_j = omega_j^2 by up to
    (kd + 1) eps kappa_j relative, kappa_j = |phi_j|^T |L||L^T| |phi_j| / lambda_j (1.8e8 for the HST omega_1:
    its ~1e-9 difference is that round-off, the solvers' common accuracy), and both solve a reduced symmetric
    problem with an absolute error ~ eps mu_1 per unit of its order p, eps p omega_j^2 / omega_1^2 relative.
    omega moves by half of the sum in each solver. Measured: below 1 % of the bound. The vectors are
    M-orthonormal and the isotropic tube's pairs stay pairs."""
    import scipy.linalg as sla

    params, section = {
        "hst": (BeamParams(), None),
        "no_rotary_inertia": (BeamParams(rotary_inertia=False), None),
        "no_tip_mass": (BeamParams(tip_mass=0.0), None),
        "coupled": _coupled_tube(),
    }[case]
    model = BeamModel(params, section=section)
    omega, phi = model.eigensolution(count)
    K, M = model.K_E, model.M
    massive = np.any(M != 0.0, axis=1)
    m, s = massive, ~massive  # massless DOFs (no rotary inertia) statically condensed
    k_c = K[np.ix_(m, m)] - K[np.ix_(m, s)] @ np.linalg.solve(K[np.ix_(s, s)], K[np.ix_(s, m)])
    nm = int(m.sum())
    mu = sla.eigh(M[np.ix_(m, m)], k_c, eigvals_only=True, subset_by_index=[nm - count, nm - 1])
    dense = np.sqrt(1.0 / mu[::-1])
    lower = np.linalg.cholesky(K)
    abs_llt = np.abs(lower) @ np.abs(lower).T
    kappa = np.einsum("ij,ik,kj->j", np.abs(phi), abs_llt, np.abs(phi)) / omega**2
    rows, cols = np.nonzero(K)
    kd = int(np.max(np.abs(rows - cols)))
    eps = np.finfo(float).eps
    p = max(2 * count, count + 8)  # the order of the reduced problem
    tol = (kd + 1) * eps * kappa + p * eps * (omega / omega[0]) ** 2
    assert np.all(np.abs(omega / dense - 1.0) <= tol)
    assert np.max(np.abs(phi.T @ M @ phi - np.eye(count))) < 1e-13
    if case != "coupled":
        # the lateral/transverse pairs of the isotropic tube stay pairs: their two members (equal in exact
        # arithmetic) differ by at most the sum of their error bounds above, which the Cholesky round-off of the
        # interleaved V and W DOFs dominates for the first pairs (measured: up to 20 eps for the first pair of the
        # boom without tip mass, on numpy 2.4 / OpenBLAS). The bound is 1.4e-6 for the first pair (there the pair
        # test itself, 1e-6, is the tighter one), 3.6e-8 and 4.8e-9 for the next two.
        close = np.abs(omega[1:] / omega[:-1] - 1.0)
        pairs = close < 1e-6
        assert pairs[:5:2].all()
        assert np.all(close[pairs] <= (tol[1:] + tol[:-1])[pairs])


def test_initialization_solves_no_full_size_dense_problem(monkeypatch):
    """BeamModel(...).initialize and frequencies_hz(6), what the structure FMU runs at initialization, call
    no dense LAPACK factorization or eigensolver of the n x n matrices (banded Cholesky and a subspace of
    max(2 k, k + 8) = 14 vectors instead): a dense n x n reduction is thousands of small BLAS calls, each
    threaded, whose OpenBLAS workers spin for minutes when a host runs one thread at a time (valgrind)."""
    import scipy.linalg as sla

    orders: list[int] = []

    def recording(name):
        original = getattr(sla, name)

        def wrapper(a, *args, **kwargs):
            orders.append(np.shape(a)[0])
            return original(a, *args, **kwargs)

        return wrapper

    for name in ("eigh", "eig", "cho_factor", "lu_factor", "cholesky"):
        monkeypatch.setattr(sla, name, recording(name))
    model = BeamModel(BeamParams())
    model.initialize(0.0, np.ones(3 * model.n_stations))
    freqs = model.frequencies_hz(6)
    assert model.n_free == 421 and orders and max(orders) <= 14
    np.testing.assert_allclose(freqs[::2], eb_frequencies_hz(BeamParams(), 3), rtol=5e-4)
