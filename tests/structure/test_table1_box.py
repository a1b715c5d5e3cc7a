"""The FE of Ko & Kim's Table 1 (thermoflutter.paper.table1, docs/paper.md) against exact Timoshenko beams.

Independent checks of the FE frequencies of the Librescu-Song "standard" box (docs/theory.md §S5), the box the
table module keeps beside the paper's:

* 0 and 90 deg (no K12, no coupling): the first two lateral and transverse frequencies equal the exact
  Timoshenko clamped-free values from the section's EI, GA (Librescu a44/a55, shear factor 1 because A44 is in),
  rho A and rho I, computed here from the closed-form solution of the Timoshenko equations (no FE).
* 45 deg CUS: the bending-transverse shear couplings a25 = -a34 = K12 A_c lower the fundamentals below those
  of the same beam with the couplings removed (same diagonal). The coupled fundamental cannot exceed the
  uncoupled one (Rayleigh quotient of the uncoupled mode). With no transverse load on the "passive" direction
  its shear and moment stay ~0, so each fundamental is a Timoshenko beam with the condensed stiffnesses
  EI_V = a22 - a25^2/a55, GA_V = a44 - a34^2/a33 (lateral) and EI_W = a33 - a34^2/a44, GA_W = a55 - a25^2/a22
  (transverse). The FE must match that within 0.5 %.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from thermoflutter.paper import table1 as t1

BOX = t1.LIBRESCU_SONG_BOX

N_EL = 10
LAT, TRA = (1, 3, "rotary_inertia_V"), (2, 4, "rotary_inertia_W")  # (bending index, shear index, inertia)


def timoshenko_cantilever(EI, GA, m, rho_i, L, n=2):
    """First ``n`` circular frequencies of a clamped-free Timoshenko beam, from the exact solution.

    ``m W'' = GA (W'' - Psi')``, ``rho_i Psi'' = EI Psi'' + GA (W' - Psi)`` (time derivatives on the left).
    For harmonic motion the solutions are ``W = f(x)`` with ``f'' = p f``, ``Psi = (1 + m w^2/(GA p)) f'``, p the
    two roots of ``EI GA p^2 + (EI m w^2 + GA rho_i w^2) p + m w^2 (rho_i w^2 - GA) = 0``; clamped
    ``W = Psi = 0`` at 0, free ``Psi' = W' - Psi = 0`` at L. Valid below ``w_c = sqrt(GA/rho_i)``.
    """

    def det(w):
        w2 = w * w
        ps = np.roots([EI * GA, (EI * m + GA * rho_i) * w2, m * w2 * (rho_i * w2 - GA)]).real
        cols = []
        for p in ps:
            r = math.sqrt(abs(p))
            k = 1.0 + m * w2 / (GA * p)
            if p > 0.0:
                funcs = [
                    (1.0, 0.0, math.cosh(r * L), r * math.sinh(r * L), p * math.cosh(r * L)),
                    (0.0, r, math.sinh(r * L), r * math.cosh(r * L), p * math.sinh(r * L)),
                ]
            else:
                funcs = [
                    (1.0, 0.0, math.cos(r * L), -r * math.sin(r * L), p * math.cos(r * L)),
                    (0.0, r, math.sin(r * L), r * math.cos(r * L), p * math.sin(r * L)),
                ]
            for f0, fp0, _fl, fpl, fppl in funcs:
                col = np.array([f0, k * fp0, k * fppl, fpl - k * fpl])
                cols.append(col / np.linalg.norm(col))
        return np.linalg.det(np.array(cols).T)

    assert n <= 2
    w_eb = math.sqrt(EI / (m * L**4))
    hi = 1.05 * 4.6941**2 * w_eb  # Timoshenko frequencies lie below the Euler-Bernoulli ones
    assert hi * hi * rho_i < GA, "scan range reaches the cut-off sqrt(GA/rho_i)"
    grid = np.linspace(0.05 * 1.8751**2 * w_eb, hi, 3000)
    vals = np.array([det(w) for w in grid])
    roots = [
        brentq(det, a, b, xtol=1e-12 * b)
        for a, b, da, db in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True)
        if da * db < 0.0
    ]
    assert len(roots) >= n, roots
    return roots[:n]


def fe_pair(props, stiffness=None):
    fe = t1.bending_frequencies(t1.cross_section(props, stiffness), BOX.length, N_EL)
    return {
        "lat1": fe["lateral_1"],
        "lat2": fe["lateral_2"],
        "tra1": fe["transverse_1"],
        "tra2": fe["transverse_2"],
    }


def test_documented_box_and_material():
    assert (BOX.width, BOX.height, BOX.wall, BOX.length, BOX.n_plies) == (0.254, 0.0681, 0.0102, 2.032, 6)
    assert t1.PAPER_BOX.width / t1.PAPER_BOX.height == pytest.approx(5.0) and t1.PAPER_BOX.length == pytest.approx(
        2.032
    )
    mat = t1.MATERIAL
    assert mat.E1 == pytest.approx(206.84e9, rel=1e-4) and mat.E2 == pytest.approx(5.171e9, rel=1e-3)
    assert mat.G12 == pytest.approx(2.551e9, rel=1e-3) and mat.G23 == pytest.approx(3.103e9, rel=1e-3)
    assert mat.rho == pytest.approx(1528.2, rel=1e-4)


def test_timoshenko_helper_shear_rigid_limit():
    # Euler-Bernoulli limit: (beta L)^2 = 1.87510^2, 4.69409^2
    w = timoshenko_cantilever(1.0, 1e9, 1.0, 1e-12, 1.0)
    assert w == pytest.approx([1.875104**2, 4.694091**2], rel=1e-6)


@pytest.mark.parametrize("theta", [0, 90])
@pytest.mark.parametrize("direction", ["lateral", "transverse"])
def test_uncoupled_box_matches_exact_timoshenko(theta, direction):
    props = t1.box_properties(theta, BOX)
    a = props.a
    ib, js, inertia = LAT if direction == "lateral" else TRA
    d = np.sqrt(np.abs(np.diag(a)))
    d[d == 0.0] = 1.0
    coupling = np.abs(a[[ib, js]] / np.outer(d[[ib, js]], d))
    coupling[0, ib] = coupling[1, js] = 0.0
    assert coupling.max() < 1e-12  # bending and shear of this direction couple to nothing at 0/90 deg
    exact = timoshenko_cantilever(a[ib, ib], a[js, js], props.mass_per_length, getattr(props, inertia), BOX.length)
    fe = fe_pair(props)
    key = "lat" if direction == "lateral" else "tra"
    got = [fe[f"{key}1"][0], fe[f"{key}2"][0]]
    assert got == pytest.approx(exact, rel=5e-3)
    assert got[0] == pytest.approx(exact[0], rel=1e-5)  # in fact: the quadratic element is converged


def test_cus45_bending_shear_coupling_lowers_fundamentals():
    props = t1.box_properties(45, BOX)
    a = props.a
    L, m = BOX.length, props.mass_per_length
    assert abs(a[1, 4]) > 0.05 * math.sqrt(a[1, 1] * a[4, 4])  # a25 (lateral bending - transverse shear)
    assert a[2, 3] == pytest.approx(-a[1, 4], rel=1e-9)  # a34 = -a25 in our signs (CUS box)
    uncoupled = a.copy()
    uncoupled[1, 4] = uncoupled[4, 1] = uncoupled[2, 3] = uncoupled[3, 2] = 0.0
    fe_c, fe_u = fe_pair(props), fe_pair(props, uncoupled)
    lat_c, tra_c = fe_c["lat1"][0], fe_c["tra1"][0]
    lat_u, tra_u = fe_u["lat1"][0], fe_u["tra1"][0]
    # coupling lowers both fundamentals: ~ -2.8 % lateral, ~ -12.8 % transverse for this box
    assert lat_c < 0.98 * lat_u and tra_c < 0.90 * tra_u
    # the uncoupled beam is the plain Timoshenko beam of the diagonal
    assert lat_u == pytest.approx(timoshenko_cantilever(a[1, 1], a[3, 3], m, props.rotary_inertia_V, L, 1)[0], rel=1e-5)
    # condensed-stiffness Timoshenko beams reproduce the coupled fundamentals
    lat_cond = timoshenko_cantilever(
        a[1, 1] - a[1, 4] ** 2 / a[4, 4], a[3, 3] - a[2, 3] ** 2 / a[2, 2], m, props.rotary_inertia_V, L, 1
    )[0]
    tra_cond = timoshenko_cantilever(
        a[2, 2] - a[2, 3] ** 2 / a[3, 3], a[4, 4] - a[1, 4] ** 2 / a[1, 1], m, props.rotary_inertia_W, L, 1
    )[0]
    assert lat_c == pytest.approx(lat_cond, rel=5e-3)
    assert tra_c == pytest.approx(tra_cond, rel=5e-3)


@pytest.mark.parametrize(
    "theta, lateral, transverse",
    [
        (0, (135.3, 792.2), (49.5, 307.6)),
        (45, (180.9, 1101.5), (60.2, 373.5)),
        (90, (659.8, 2315.1), (300.1, 1531.6)),
    ],
)
def test_librescu_song_box_reference_values(theta, lateral, transverse):
    """Regression against the reference values of docs/theory.md §S5 (an earlier Librescu-type computation)."""
    fe = fe_pair(t1.box_properties(theta, BOX))
    got = [fe["lat1"][0], fe["lat2"][0], fe["tra1"][0], fe["tra2"][0]]
    assert got == pytest.approx([*lateral, *transverse], rel=1e-3)
