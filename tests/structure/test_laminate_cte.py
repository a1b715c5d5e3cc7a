"""Composite thermal resultants against an independent classical-lamination-theory (CLT) computation.

The paper's graphite-epoxy (Ko & Kim; docs/sections.md): E1 = 294 GPa, E2 = 6.4 GPa, G12 = 4.9 GPa,
nu12 = 0.23, alpha1 = -0.1e-6 1/K, alpha2 = 26e-6 1/K; the HST wall, four plies of 58.75 um, R = 10.92 mm.

The CLT here is written independently of ``beam_fe.laminate``: the in-plane frame is (x, y) = (beam axis,
contour), ply angles are measured from the beam axis, Qbar = T^-1 Q R T R^-1 and the ply expansion vector
alpha_xy = R T^-1 R^-1 alpha_12 (T the stress transformation, R = diag(1, 1, 2) Reuter's matrix, engineering
shear), A = sum Qbar h_k, D = sum Qbar (z_k^3 - z_k+1^3)/3, N^T = sum Qbar alpha_xy h_k. The effective
membrane CTE of the free laminate (every in-plane strain free, N = 0) is alpha = A^-1 N^T per kelvin.

Which quantity the beam uses. The project's wall law condenses the hoop direction with N_ss = 0 (hoop strain
free) but keeps the membrane shear gamma_sx as a beam strain (tied to the twist phi' and the transverse
shears), so its axial thermal force is n_T = N^T_x - A12/A11 N^T_s against the axial stiffness
K11 = A22 - A12^2/A11 (``Laminate.reduced_thermal``, ``Laminate.K11`` in the (s, x) order). The thermal FE
model receives that n_T (``thermoflutter.io.composite``: ``ThermalParams.n_T``) and forms
M_T_V = oint n_T (T - T_ref) y ds; the beam bends with a22 = oint (K11 y^2 + K44 y'^2) ds
(``thinwall.section_properties``). So:

* the free axial thermal strain of the beam is n_T / K11 = (A_sx^-1 N^T_sx)_x, the CTE of the wall with the
  hoop strain free and gamma_sx = 0 (the (s, x) 2x2 block of A). For balanced symmetric +-theta laminates
  A16 = A26 = 0 and N^T_6 = 0, the shear decouples and this is exactly the free-laminate alpha_x = (A^-1 N^T)_x;
* the thermal curvature per kelvin of the first harmonic T_c (T = T_ref + T_c cos phi) is
  kappa = pi R^2 n_T / a22 = (alpha_x / R) K11 R^2 / (K11 R^2 + K44), with K44 = D_xx for a symmetric wall
  (the hoop curvature is dropped, not condensed): alpha_x / R up to the wall-bending share
  K44 / (K11 R^2) = 1.1e-4 (+-30, +-60) and 1.7e-4 (+-45);
* for an unbalanced wall the two CTEs differ at O(1) and the beam reaches the free value only through its
  extension-twist coupling, up to the wall twist stiffness 4 K53 in a77 (last test).

Tolerances: the quantities are O(100)-flop expressions. The worst conditioning is alpha_x at +-45 deg: in
alpha_x = c1 alpha1 + c2 alpha2 (c1 + c2 = 1) the weight c2 = 0.026 is a difference of O(1) stiffness-weighted
terms (an amplification of ~40), and the N_ss condensation removes 77 % of A22 (a factor 4.4), so rounding is
<~ 100 * 40 * 4.4 eps = 4e-12 relative; rtol = 1e-10 (measured <= 2e-14). The contour quadrature
of a22 and of the thermal weights is exact to ~1e-15 on the circle (thinwall docstring); the static beam solve
of a constant thermal moment is exact in the element space (quadratic V, linear psi_V), refined to ~1e-12:
rtol = 1e-9 there (measured <= 2e-12).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from beam_fe.coefficients import section_from_parameters
from beam_fe.laminate import Laminate, Material, parse_stacking
from beam_fe.thinwall import CircularSection, section_properties
from thermal_fe import ThermalModel, ThermalParams
from thermoflutter.io.composite import composite_parameter_sets

E1, E2, G12, NU12 = 294e9, 6.4e9, 4.9e9, 0.23
ALPHA1, ALPHA2 = -0.1e-6, 26e-6
PLY = 5.875e-5  # 4 plies = 0.235 mm
R = 1.092e-2
RTOL = 1e-10

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "sections"
#: theta from the beam axis -> (the example section file with [(90 - theta)/-(90 - theta)]s from s, the CTE quoted
#: to two digits)
CASES = {
    30.0: ("gr_ep_tube_60.toml", -3.5e-6),
    45.0: ("gr_ep_tube_45.toml", 5.8e-7),
    60.0: ("gr_ep_tube_30.toml", 1.2e-5),
}


@pytest.fixture(scope="module")
def gr_ep() -> Material:
    return Material("gr_ep", E1, E2, G12, NU12, 1590.0, E3=E2, G13=G12, nu23=0.23, alpha1=ALPHA1, alpha2=ALPHA2)


def clt(angles_from_axis: list[float], ply: float = PLY) -> dict[str, np.ndarray]:
    """Independent CLT in the (x = axis, y = contour, xy) frame; plies outermost first, symmetric z."""
    nu21 = NU12 * E2 / E1
    d = 1.0 - NU12 * nu21
    Q = np.array([[E1 / d, NU12 * E2 / d, 0.0], [NU12 * E2 / d, E2 / d, 0.0], [0.0, 0.0, G12]])
    reuter = np.diag([1.0, 1.0, 2.0])
    n = len(angles_from_axis)
    z = ply * (n / 2.0 - np.arange(n + 1))
    A, B, D = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))
    NT = np.zeros(3)
    for theta, zt, zb in zip(angles_from_axis, z[:-1], z[1:], strict=True):
        t = math.radians(theta)
        c, s = math.cos(t), math.sin(t)
        T = np.array([[c * c, s * s, 2 * s * c], [s * s, c * c, -2 * s * c], [-s * c, s * c, c * c - s * s]])
        Ti = np.linalg.inv(T)
        qbar = Ti @ Q @ reuter @ T @ np.linalg.inv(reuter)
        alpha = reuter @ Ti @ np.linalg.inv(reuter) @ np.array([ALPHA1, ALPHA2, 0.0])
        A += qbar * (zt - zb)
        B += qbar * (zt**2 - zb**2) / 2.0
        D += qbar * (zt**3 - zb**3) / 3.0
        NT += qbar @ alpha * (zt - zb)
    return {"A": A, "B": B, "D": D, "NT": NT, "alpha": np.linalg.solve(A, NT)}


# project order (s, x, sx) <-> CLT order (x, y = s, xy)
_TO_PROJECT = [1, 0, 2]


@pytest.mark.parametrize("theta", sorted(CASES))
def test_effective_axial_cte_of_balanced_laminates(gr_ep: Material, theta: float) -> None:
    """[theta/-theta]s from the axis: CLT alpha_x = -3.496e-6, 5.773e-7, 1.1994e-5 1/K (+-30, +-45, +-60);
    the project's n_T / K11 equals it (rtol 1e-10) for angle_from = "axis" and for the same stack written from
    s, [(90 - theta)/-(90 - theta)]s; A and the unreduced N^T equal the CLT ones (permuted to (s, x, sx))."""
    ref = clt([theta, -theta, -theta, theta])
    alpha_x = ref["alpha"][0]
    quoted = CASES[theta][1]
    # the quoted two-digit value: within half a unit of its last digit
    assert abs(alpha_x - quoted) <= 0.5 * 10 ** (math.floor(math.log10(abs(quoted))) - 1)
    assert abs(ref["alpha"][2]) <= 1e-12 * abs(ref["alpha"][:2]).max()  # balanced: no thermal shear strain
    assert abs(ref["A"][0, 2]) <= 1e-12 * ref["A"][0, 0] and abs(ref["A"][1, 2]) <= 1e-12 * ref["A"][0, 0]

    by_axis = Laminate(parse_stacking(f"[{theta:g}/-{theta:g}]s", gr_ep, PLY, angle_from="axis"))
    ts = 90.0 - theta
    by_s = Laminate(parse_stacking(f"[{ts:g}/-{ts:g}]s", gr_ep, PLY, angle_from="s"))
    for lam in (by_axis, by_s):
        n_T, m_T = lam.reduced_thermal()
        assert n_T / lam.K11 == pytest.approx(alpha_x, rel=RTOL)
        assert abs(m_T) <= 1e-12 * abs(n_T) * lam.thickness  # symmetric stack
        p = np.ix_(_TO_PROJECT, _TO_PROJECT)
        np.testing.assert_allclose(lam.A, ref["A"][p], rtol=RTOL, atol=RTOL * ref["A"][0, 0])
        np.testing.assert_allclose(lam.D, ref["D"][p], rtol=RTOL, atol=RTOL * abs(ref["D"]).max())
        n_t, _ = lam.thermal_resultants()
        np.testing.assert_allclose(n_t, ref["NT"][_TO_PROJECT], rtol=RTOL, atol=RTOL * abs(ref["NT"]).max())
    assert by_s.reduced_thermal()[0] == pytest.approx(by_axis.reduced_thermal()[0], rel=RTOL)
    assert by_s.K11 == pytest.approx(by_axis.K11, rel=RTOL)


@pytest.mark.parametrize("theta", sorted(CASES))
def test_thermal_bending_load_and_curvature_of_the_tube(gr_ep: Material, theta: float) -> None:
    """The path the FMUs use, from the example section file (composite_parameter_sets): the thermal FE's
    n_T gives M_T_V = pi R^2 n_T T_c for T = T_ref + T_c cos(phi) (load_operator), the beam section's thermal
    weights give the same moment (f_T bending_V = -M_T_V, THERMAL_MAP), and the beam FE under that moment bends
    with kappa = pi R^2 n_T / a22 = (alpha_x / R) K11 R^2 / (K11 R^2 + D_xx), everything from the CLT above."""
    toml, _quoted = CASES[theta]
    thermal, structure = composite_parameter_sets(EXAMPLES / toml, {"n_x": 2, "n_phi": 16}, {})
    ref = clt([theta, -theta, -theta, theta])
    alpha_x = ref["alpha"][0]
    k11 = 1.0 / np.linalg.inv(ref["A"])[0, 0]  # = A_xx - A_xy^2 / A_yy (A_x6 = A_y6 = 0)
    k44 = ref["D"][0, 0]  # hoop curvature dropped: D_xx (B = 0)
    n_T = alpha_x * k11
    assert thermal["n_T"] == pytest.approx(n_T, rel=RTOL)

    # thermal side: the first harmonic of the wall temperature -> M_T_V
    tm = ThermalModel(ThermalParams(**thermal))
    Lmat, offset = tm.load_operator()
    T = tm.params.T_reference + np.tile(np.cos(tm.phi_nodes), tm.n_stations)
    loads = Lmat @ T + offset
    ns = tm.n_stations
    m_tv = math.pi * R**2 * n_T
    np.testing.assert_allclose(loads[ns : 2 * ns], m_tv, rtol=RTOL)
    np.testing.assert_allclose(loads[:ns], 0.0, atol=RTOL * abs(n_T) * R)  # no mean -> no axial force

    # structural side: the section's own thermal weights for the same field
    lam = Laminate(parse_stacking(f"[{theta:g}/-{theta:g}]s", gr_ep, PLY, angle_from="axis"))
    props = section_properties(CircularSection(R, lam))
    f_T = props.thermal_loads(props.y / R)
    assert f_T[1] == pytest.approx(-m_tv, rel=RTOL)
    a22 = math.pi * (k11 * R**3 + k44 * R)
    assert structure["a[2,2]"] == pytest.approx(a22, rel=RTOL)

    # beam FE: uniform M_T_V along a clamped boom -> constant curvature kappa = M_T_V / a22 (V'' = -kappa)
    beam = BeamModel(BeamParams(n_el=4, R=R, h=4 * PLY), section=section_from_parameters(structure))
    zero = np.zeros(beam.n_stations)
    u = beam.static_solve(np.concatenate([zero, np.full(beam.n_stations, m_tv), zero]))
    slope_v = (beam.S @ u)[: beam.n_stations]
    x = beam.x_stations
    kappa = -slope_v[1:] / x[1:]
    kappa_clt = alpha_x / R * k11 * R**2 / (k11 * R**2 + k44)
    np.testing.assert_allclose(kappa, kappa_clt, rtol=1e-9)
    # the wall-bending share: alpha_x / R is approached to K44 / (K11 R^2) ~ 1e-4 (not below 1e-5)
    share = k44 / (k11 * R**2)
    assert 1e-4 < share < 2e-4
    assert kappa_clt * R / alpha_x == pytest.approx(1.0 / (1.0 + share), rel=1e-12)


def test_unbalanced_wall_separates_the_two_ctes(gr_ep: Material) -> None:
    """[30]4 from the axis (A16, N^T_6 != 0): the reduced n_T / K11 is the CTE with gamma_sx = 0 (the (s, x)
    block of A: -3.496e-6 1/K, the +-30 value), the free laminate's is alpha1 cos^2 + alpha2 sin^2 = 6.425e-6
    1/K. The CUS tube with free twist reaches the free value through a17 = 2 pi R^2 K12 and the thermal twist
    load 2 pi R^2 n_sT, up to the wall twist stiffness: u' = ((K22 R^2 + 4 K53) n_T - R^2 K12 n_sT) /
    (K11 (K22 R^2 + 4 K53) - R^2 K12^2) (rtol 1e-9), -2.34e-3 relative off the free value (the K53 -> 0 limit;
    first order in 4 K53 / (K22 R^2) = 5.0e-4 it predicts -2.339e-3; measured -2.335e-3, asserted to 1 %)."""
    ref = clt([30.0] * 4)
    c2, s2 = math.cos(math.radians(30.0)) ** 2, math.sin(math.radians(30.0)) ** 2
    free = ALPHA1 * c2 + ALPHA2 * s2
    assert ref["alpha"][0] == pytest.approx(free, rel=RTOL)
    restrained = np.linalg.solve(ref["A"][:2, :2], ref["NT"][:2])[0]

    lam = Laminate(parse_stacking("[30]4", gr_ep, PLY, angle_from="axis"))
    n_T, n_sT, m_T, m_sT = lam.reduced_thermal_all()
    assert n_T / lam.K11 == pytest.approx(restrained, rel=RTOL)
    assert restrained == pytest.approx(clt([30.0, -30.0, -30.0, 30.0])["alpha"][0], rel=RTOL)
    assert (free - restrained) / free > 1.5  # O(1) apart
    assert abs(n_sT) > 0.1 * abs(n_T)

    props = section_properties(CircularSection(R, lam))
    keep = [0, 1, 2, 3, 4, 6]  # no warping on the circle
    strains = np.linalg.solve(props.a[np.ix_(keep, keep)], props.thermal_loads(np.ones_like(props.y))[keep])
    k11, k12, k22, k53 = lam.K11, lam.K12, lam.K22, lam.K53
    a77 = k22 * R**2 + 4.0 * k53
    closed = (a77 * n_T - R**2 * k12 * n_sT) / (k11 * a77 - R**2 * k12**2)
    assert strains[0] == pytest.approx(closed, rel=1e-9)
    assert strains[0] / free - 1.0 == pytest.approx(-2.34e-3, rel=0.01)
