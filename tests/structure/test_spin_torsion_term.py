"""The -Omega^2 I_p torsion term of Ko & Kim eq. (10) with the linear field of eq. (3), left out by beam_fe.spin.

Derivation (per unit length, body frame spinning at Omega about X; eqs. (7)-(10)): the inertial velocity of a
wall point is v = u' + Omega e_X x (r0 + u), so

    T = 1/2 int rho [ u1'^2 + (u2' - Omega (z + u3))^2 + (u3' + Omega (y + u2))^2 ] dA.

With the twist part of eq. (3), u2 = -z phi, u3 = y phi (bending and warping do not couple to it on the
doubly symmetric tube):

* the Omega^2 part is 1/2 Omega^2 int rho [(y - z phi)^2 + (z + y phi)^2] dA
  = 1/2 Omega^2 int rho r^2 dA (1 + phi^2): a term +1/2 Omega^2 I_p phi^2 in T, i.e. -Omega^2 I_p phi in the
  torsion equation, a softening: I_p phi'' - (GJ phi')' - Omega^2 I_p phi = 0, omega_t^2 -> omega_t^2 - Omega^2;
* the Coriolis part is Omega int rho r^2 dA phi' = Omega I_p phi': no phi phi' term, and a term linear in phi'
  alone is a constant shift of the momentum, without effect on the equations.

The +phi^2 comes from the linearised rotation, which moves a wall point off its circle (radius r -> r sqrt(1 +
phi^2)). A rigid rotation of the section about the spin axis keeps every radius: with the second-order field
u2 = -z phi - y phi^2 / 2, u3 = y phi - z phi^2 / 2 (the exact rotation to O(phi^2), the same order the
project keeps for the +Omega^2 I tilt stiffening of the rotary inertia) the cross terms 2 (y u2 + z u3) =
-r^2 phi^2 cancel it, and the Omega^2 part is 1/2 Omega^2 int rho r^2 (1 + phi^4 / 4) dA: no quadratic term.
So the consistent linearisation has no torsional spin term, which is what beam_fe.spin implements
(docs/theory.md §S6, "Pitfall"). The term of the linear field is spurious: it would make the free-free
rigid twist unstable (omega^2 = -Omega^2) and predicts a torsional divergence at Omega = omega_t.

What it would change on the HST boom (BeamParams defaults; n_el = 8 here for speed, the default 30 in the
measurement quoted in the docs, same numbers): the isotropic tube's torsion is decoupled from everything else
in K_E, M, G_1 and K_1, and the discrete term is exactly -Omega^2 times the torsional mass block
(I_p N_phi^T N_phi, the circle having no warping inertia), so every torsion eigenvalue drops by exactly
Omega^2 and nothing else moves. First torsion omega_t = (pi / 2L) sqrt(GJ / I_p) = 864.899 rad/s: relative
shift -Omega^2 / (2 omega_t^2) = -(2 / pi^2) L^2 Omega^2 I_p / GJ = -9.5e-7 at Omega = omega_1 = 1.194 rad/s
and -3.81e-6 at 2 omega_1 (-0.82 and -3.30 mrad/s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from beam_fe import BeamModel, BeamParams
from beam_fe.element import N_FIELDS, PHI, THETA, gauss, interpolation_matrices
from beam_fe.spin_modes import spinning_modes

N_EL = 8
TORSION_FIELDS = (PHI, THETA)


@pytest.fixture(scope="module")
def hst() -> BeamModel:
    return BeamModel(BeamParams(n_el=N_EL))


@pytest.fixture(scope="module")
def omega1(hst: BeamModel) -> float:
    return float(hst.modes(1)[0]["omega_rad_s"])


def _ring(n: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wall points (y, z) of the HST tube's mid-line and their mass weights rho h ds (kg/m per point)."""
    p = BeamParams()
    ang = 2.0 * np.pi * np.arange(n) / n
    return p.R * np.cos(ang), p.R * np.sin(ang), np.full(n, p.rho * p.h * 2.0 * np.pi * p.R / n)


def _centrifugal_and_coriolis(u2: Polynomial, u3: Polynomial, y: float, z: float) -> tuple[Polynomial, Polynomial]:
    """Polynomials in phi of (y + u2)^2 + (z + u3)^2 (the Omega^2 part, / Omega^2) and of
    -u2_dot (z + u3) + u3_dot (y + u2) divided by phi_dot (the Coriolis part, / (2 Omega phi_dot))."""
    cen = (y + u2) ** 2 + (z + u3) ** 2
    cor = -u2.deriv() * (z + u3) + u3.deriv() * (y + u2)
    return cen, cor


def test_kinetic_energy_of_the_twist_linear_versus_second_order_field() -> None:
    """Eq. (10) on the tube wall, the coefficients of the polynomials in phi summed over the ring:
    linear field: Omega^2 part 1/2 Omega^2 I_p (1 + phi^2) (phi^2 coefficient I_p, rel 1e-14), Coriolis part
    Omega I_p phi_dot with no phi phi_dot term; second-order field: no phi^2 term (|coefficient| <= 1e-14 I_p,
    round-off of the sum), Coriolis part unchanged at first order."""
    ys, zs, w = _ring()
    ip = float(np.sum(w * (ys**2 + zs**2)))
    p = BeamParams()
    assert ip == pytest.approx(p.rho * 2.0 * math.pi * p.R**3 * p.h, rel=1e-14)
    assert ip == pytest.approx(BeamModel(BeamParams(n_el=1)).section.polar_inertia, rel=1e-14)
    phi = Polynomial([0.0, 1.0])
    fields = {
        "linear": lambda y, z: (-z * phi, y * phi),
        "second order": lambda y, z: (-z * phi - 0.5 * y * phi**2, y * phi - 0.5 * z * phi**2),
    }
    coef = {}
    for name, field in fields.items():
        cen = np.zeros(5)
        cor = np.zeros(5)
        for y, z, wi in zip(ys, zs, w, strict=True):
            c, k = _centrifugal_and_coriolis(*field(y, z), y, z)
            cen[: c.coef.size] += wi * c.coef
            cor[: k.coef.size] += wi * k.coef
        coef[name] = (cen, cor)
    cen, cor = coef["linear"]
    assert cen[0] == pytest.approx(ip, rel=1e-14) and cen[2] == pytest.approx(ip, rel=1e-14)
    assert abs(cen[1]) <= 1e-14 * ip
    assert cor[0] == pytest.approx(ip, rel=1e-14) and abs(cor[1]) <= 1e-14 * ip
    cen, cor = coef["second order"]
    assert cen[0] == pytest.approx(ip, rel=1e-14)
    assert abs(cen[1]) <= 1e-14 * ip and abs(cen[2]) <= 1e-14 * ip  # the -Omega^2 I_p phi term cancels
    assert cen[4] == pytest.approx(ip / 4.0, rel=1e-14)  # the radius is kept to O(phi^4) only
    assert cor[0] == pytest.approx(ip, rel=1e-14) and abs(cor[1]) <= 1e-14 * ip


def _torsion_softening(model: BeamModel) -> np.ndarray:
    """The linear-field term per unit Omega^2 on the free DOFs: K_p = -int I_p N_phi^T N_phi dx (6-point
    Gauss, exact for the quintic Hermite twist), assembled like beam_fe.spin's K_1."""
    le = np.diff(model.x_stations)
    xi, wg = gauss(6)
    n_phi = interpolation_matrices(xi, le)[:, :, 5, :]
    jw = np.einsum("g,e->eg", wg, 0.5 * le)
    ke = -model.section.polar_inertia * np.einsum("eg,egi,egj->eij", jw, n_phi, n_phi)
    nodes = 2 * np.arange(model.n_el)[:, None] + np.arange(3)[None, :]
    edofs = (N_FIELDS * nodes[:, :, None] + np.arange(N_FIELDS)[None, None, :]).reshape(model.n_el, -1)
    full = np.zeros((model.n_dof, model.n_dof))
    for e in range(model.n_el):
        full[np.ix_(edofs[e], edofs[e])] += ke[e]
    kp = full[np.ix_(model.free_dofs, model.free_dofs)]
    return 0.5 * (kp + kp.T)


def _torsion_mask(model: BeamModel) -> tuple[np.ndarray, np.ndarray]:
    t = np.isin(model.dof_field, TORSION_FIELDS)
    return np.outer(t, t), np.outer(t, ~t) | np.outer(~t, t)


def test_torsion_is_decoupled_and_left_out_of_the_spin_matrices(omega1: float) -> None:
    """Isotropic tube: no entry of K_E, M, G_1 (G_spin) or K_1 (K_spin) couples the twist DOFs (phi, theta_w)
    to the others (exactly 0.0), and G_1, K_1 have no twist block: beam_fe.spin leaves the term out."""
    b = BeamModel(BeamParams(n_el=N_EL, Omega=omega1))
    block, coupling = _torsion_mask(b)
    for name in ("K_E", "M", "G_spin", "K_spin"):
        assert np.max(np.abs(getattr(b, name)[coupling])) == 0.0, name
    assert np.max(np.abs(b.G_spin[block])) == 0.0 and np.max(np.abs(b.K_spin[block])) == 0.0


def test_discrete_term_is_minus_the_torsional_mass(hst: BeamModel) -> None:
    """K_p = -M_tt (the twist block of M; the circle has no warping inertia) to 1e-14 of max|M_tt|, so in the
    discrete model the term lowers every torsion eigenvalue omega^2 by exactly Omega^2."""
    assert hst.section.warping_inertia == 0.0
    kp = _torsion_softening(hst)
    block, _ = _torsion_mask(hst)
    m_tt = np.where(block, hst.M, 0.0)
    assert np.max(np.abs(kp + m_tt)) <= 1e-14 * np.max(np.abs(m_tt))


@pytest.mark.parametrize("ratio", [1.0, 2.0])
def test_measured_effect_on_the_hst_boom(hst: BeamModel, omega1: float, ratio: float) -> None:
    """Rotating-frame quadratic eigenproblem (spin_modes.spinning_modes, the 30 lowest modes, two of them
    torsion) at Omega = ratio omega_1, without (the project) and with Omega^2 K_p added to K:

    * project: the first torsion frequency is the non-spinning (pi / 2L) sqrt(GJ / I_p) = 864.899 rad/s to 1e-9
      (FE error and eigen-solver round-off; measured 7e-15), whatever the spin;
    * with the term: (omega_t0^2 - omega_t^2) / Omega^2 = 1 within 1e-5 (the eigenvalue's round-off, measured
      ~5e-14 of omega_t^2, is 3e-8 of Omega^2 = 1.9e-6 omega_t^2 at Omega = omega_1; the second torsion mode,
      at 3 omega_t, within 9 times that), and the relative shift
      equals -(2 / pi^2) L^2 Omega^2 I_p / GJ within 1e-3 (truncation of the first-order estimate
      Omega^2 / (4 omega_t^2) = 2e-6): -9.5e-7 at omega_1, -3.81e-6 at 2 omega_1;
    * every other (bending, extension) frequency is unchanged to 1e-9 (decoupled: measured <= 7e-16).
    """
    sec = hst.section
    gj, ip, length = float(sec.stiffness[6, 6]), sec.polar_inertia, hst.params.L
    wt0 = math.pi / (2.0 * length) * math.sqrt(gj / ip)
    Om = ratio * omega1
    b = BeamModel(dataclasses.replace(hst.params, Omega=Om))
    without = spinning_modes(b, 30)
    b.K = b.K + Om**2 * _torsion_softening(b)
    with_term = spinning_modes(b, 30)

    def split(modes: list) -> tuple[np.ndarray, np.ndarray]:
        tors = np.array([m["omega_rad_s"] for m in modes if m["type"] == "torsion"])
        return tors, np.array([m["omega_rad_s"] for m in modes if m["type"] != "torsion"])

    tors_a, others_a = split(without)
    tors_b, others_b = split(with_term)
    assert tors_a.size == tors_b.size >= 1
    wt_a, wt_b = tors_a[0], tors_b[0]
    assert wt_a == pytest.approx(wt0, rel=1e-9)
    # every torsion eigenvalue drops by Omega^2 (the second one, 3 omega_t, within 1e-5 (3 omega_t / omega_t)^2)
    drop = (tors_a**2 - tors_b**2) / Om**2
    assert np.all(np.abs(drop - 1.0) <= 1e-5 * (tors_a / wt_a) ** 2), drop
    estimate = -(2.0 / math.pi**2) * length**2 * Om**2 * ip / gj
    assert (wt_b - wt_a) / wt_a == pytest.approx(estimate, rel=1e-3)
    assert estimate == pytest.approx({1.0: -9.53e-7, 2.0: -3.81e-6}[ratio], rel=2e-3)
    np.testing.assert_allclose(others_b, others_a, rtol=1e-9, atol=1e-9 * omega1)
