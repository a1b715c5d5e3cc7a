"""Spinning beam, structural part: gyroscopic and spin-stiffness matrices, the rotating-frame
eigen-analysis and energy conservation (docs/theory.md §S6, §T8)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams

N_EL = 12


@pytest.fixture(scope="module")
def omega1() -> float:
    return BeamModel(BeamParams(n_el=N_EL)).modes(2)[0]["omega_rad_s"]


def test_gyroscopic_matrix_is_skew_and_spin_stiffness_symmetric(omega1: float) -> None:
    b = BeamModel(BeamParams(n_el=N_EL, Omega=0.7 * omega1))
    assert np.max(np.abs(b.C_G + b.C_G.T)) == 0.0 and np.max(np.abs(b.C_G)) > 0
    assert np.max(np.abs(b.K_Omega - b.K_Omega.T)) == 0.0
    # spin softening: u^T K_Omega u < 0 for a lateral translation field
    u = (b.dof_field == 1).astype(float)
    assert u @ b.K_Omega @ u < 0


@pytest.mark.parametrize("ratio", [0.25, 0.5, 1.5, 2.0])
def test_axisymmetric_tube_splits_into_omega_minus_and_plus_spin(omega1: float, ratio: float) -> None:
    """Rotating frame, axisymmetric section: |omega_1 - Omega| (forward whirl) and omega_1 + Omega (backward
    whirl) within 0.1 % (docs/theory.md §S6)."""
    Om = ratio * omega1
    modes = BeamModel(BeamParams(n_el=N_EL, Omega=Om)).modes(4)
    low, high = modes[0], modes[1]
    assert low["omega_rad_s"] == pytest.approx(abs(omega1 - Om), rel=1e-3)
    assert high["omega_rad_s"] == pytest.approx(omega1 + Om, rel=1e-3)
    assert low["whirl"] == "forward" and high["whirl"] == "backward"
    assert all(m["stable"] for m in modes)


def test_critical_speed_forward_whirl_reaches_zero(omega1: float) -> None:
    modes = BeamModel(BeamParams(n_el=N_EL, Omega=omega1)).modes(3)
    assert modes[0]["omega_rad_s"] < 1e-4 * omega1


def test_negative_spin_is_the_mirror_image(omega1: float) -> None:
    a = BeamModel(BeamParams(n_el=N_EL, Omega=0.5 * omega1)).modes(4)
    b = BeamModel(BeamParams(n_el=N_EL, Omega=-0.5 * omega1)).modes(4)
    for x, y in zip(a, b, strict=True):
        assert x["omega_rad_s"] == pytest.approx(y["omega_rad_s"], rel=1e-9)
        assert x["whirl"] == y["whirl"]


def _unequal_section():
    sec = BeamParams(n_el=N_EL, tip_mass=0.0).section()
    a = np.array(sec.stiffness, dtype=float)
    a[2, 2] *= 0.5  # EI_W = EI_V / 2 (bending_W), shear made stiff to keep the mode shapes alike
    a[3, 3] *= 100.0
    a[4, 4] *= 100.0
    return dataclasses.replace(sec, stiffness=a)


def test_unequal_bending_stiffness_is_unstable_exactly_between_the_two_frequencies() -> None:
    """(m s^2 - m Omega^2 + k_W)(m s^2 - m Omega^2 + k_V) + 4 m^2 Omega^2 s^2 = 0 has a real positive root
    for omega_W < Omega < omega_V (docs/theory.md §S6): band edges within 0.5 %."""
    sec = _unequal_section()
    base = BeamModel(BeamParams(n_el=N_EL, tip_mass=0.0), section=sec).modes(2)
    w_lo, w_hi = sorted(m["omega_rad_s"] for m in base)
    assert w_hi / w_lo == pytest.approx(np.sqrt(2.0), rel=1e-3)

    def stable(Om: float) -> bool:
        return all(m["stable"] for m in BeamModel(BeamParams(n_el=N_EL, tip_mass=0.0, Omega=Om), section=sec).modes(3))

    assert stable(0.995 * w_lo) and stable(1.005 * w_hi)
    assert not stable(1.005 * w_lo) and not stable(0.995 * w_hi) and not stable(0.5 * (w_lo + w_hi))


def test_undamped_spinning_beam_conserves_the_jacobi_integral(omega1: float) -> None:
    """Rotating frame: the gyroscopic forces do no work, so 1/2 v^T M v + 1/2 u^T (K_E + K_Omega) u is
    conserved; Newmark average acceleration conserves it to round-off."""
    b = BeamModel(BeamParams(n_el=N_EL, Omega=0.6 * omega1))
    loads = np.zeros(3 * b.n_stations)
    loads[b.n_stations : 2 * b.n_stations] = 2.0  # a uniform thermal moment as initial deflection
    u0 = b.static_solve(loads)
    b.initialize(0.0, np.zeros(3 * b.n_stations), u0=u0)
    e0 = b.energy()
    es = []
    for _ in range(400):
        b.step(0.1, np.zeros(3 * b.n_stations))
        es.append(b.energy())
    assert abs(b.outputs()["tip_W"]) > 1e-3 * abs(b.outputs()["tip_V"])  # the Coriolis coupling is active
    assert np.max(np.abs(np.array(es) - e0)) <= 1e-9 * e0


def test_damping_frame_decides_supercritical_whirl_stability(omega1: float) -> None:
    """Above the critical speed (Omega = 1.5 omega_1) material (rotating-frame) damping destabilizes the
    forward whirl (the classical internal-damping whirl instability), damping on the inertial velocity
    (inertial_damping = True) does not (docs/theory.md §S6, §T8)."""
    common = dict(n_el=N_EL, zeta=0.01, Omega=1.5 * omega1)
    rot = BeamModel(BeamParams(**common)).modes(4)
    ine = BeamModel(BeamParams(**common, inertial_damping=True)).modes(4)
    assert not all(m["stable"] for m in rot)
    assert all(m["stable"] for m in ine)
    below = BeamModel(BeamParams(n_el=N_EL, zeta=0.01, Omega=0.5 * omega1)).modes(4)
    assert all(m["stable"] for m in below)
