"""Base motion of the clamp (issue 13 part 2, the structural model): the attachment point's acceleration and the
bus's angular acceleration load the boom with the inertia of its rigid motion, and the root loads then carry
that inertia to the bus. Checked against rigid-body statics and against the momentum balance of the boom in
absolute coordinates, exact to rounding."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from beam_fe import BASE_MOTION, BeamModel, BeamParams
from beam_fe.element import N_FIELDS, PSI_V, PSI_W, V, W

A = 0.3  # m/s^2 or rad/s^2


def _rigid_full(model: BeamModel, column: int) -> np.ndarray:
    """The rigid motion of BASE_MOTION[column] on the whole mesh (the model's own construction is not used)."""
    r = np.zeros(model.n_dof)
    node = np.arange(model.n_nodes)
    if column < 3:
        r[N_FIELDS * node + column] = 1.0
    else:
        f, rot = ((V, PSI_V), (W, PSI_W))[column - 3]
        r[N_FIELDS * node + f] = model.x_nodes
        r[N_FIELDS * node + rot] = 1.0
    return r


def _solve(model: BeamModel, f: np.ndarray) -> np.ndarray:
    u = np.linalg.solve(model.K, f)
    return u + np.linalg.solve(model.K, f - model.K @ u)


@pytest.mark.parametrize("column", [1, 2])
def test_a_steady_base_acceleration_is_carried_by_the_boom_as_a_rigid_body(column: int) -> None:
    """Constant attachment acceleration a along V (or W), the boom at rest relative to the clamp (static
    equilibrium under its own inertia): the boom pulls the bus with -(m L + m_tip) a and the moment
    -(m L^2/2 + m_tip L) a (its first moment of mass), the consistent mass matrix summing to the exact totals."""
    m = BeamModel(BeamParams(zeta=0.0))
    b = np.zeros(len(BASE_MOTION))
    b[column] = A
    m.u, m.a, m.base = _solve(m, m.base_load @ b), np.zeros(m.n_free), b
    mass = m.section.mass_per_length * m.params.L + m.params.tip_mass
    first_moment = m.section.mass_per_length * m.params.L**2 / 2 + m.params.tip_mass * m.params.L
    plane = "V" if column == 1 else "W"
    loads = m.root_loads()
    # rounding of the relative displacement's stiff terms K_root u (as in test_root_loads.py)
    tol = 16 * np.finfo(float).eps * np.abs(m.K_root).max() * np.abs(m.u).max()
    assert abs(loads[f"root_force_{plane}"] + mass * A) <= tol + 1e-12 * mass * A
    # psi_W turns +X toward +Z, i.e. about -Y: the first moment enters both planes with the same sign
    assert abs(loads[f"root_moment_{plane}"] + first_moment * A) <= (tol + 1e-12 * mass * A) * m.params.L
    assert abs(m.u[m.tip_index[f"tip_{plane}"]]) > 0.0  # the boom bends under its inertia


@pytest.mark.parametrize("column", range(len(BASE_MOTION)))
def test_momentum_in_absolute_coordinates_balances_the_root_load(column: int) -> None:
    """A base motion b(t) = A sin(2 t) (each of BASE_MOTION): the boom's absolute momentum along the rigid motion
    of that base component, r^T M_full (v_rel + R v_base), changes by exactly the (trapezoidal) root load on it,
    with the base velocity integrated by the trapezoidal rule like Newmark's velocities; to rounding."""
    m = BeamModel(BeamParams(zeta=0.0))
    r = _rigid_full(m, column)
    rf, rr = r[m.free_dofs], r[m.fixed_dofs]
    zeros = np.zeros(3 * m.n_stations)
    key = ["root_force_U", "root_force_V", "root_force_W", "root_moment_V", "root_moment_W"][column]

    def base(t: float) -> np.ndarray:
        b = np.zeros(len(BASE_MOTION))
        b[column] = A * np.sin(2.0 * t)
        return b

    m.initialize(0.0, zeros, base0=base(0.0))
    # r^T M_full r from the blocks: free-free, the clamp rows against the free columns, and the clamp's share
    rigid_mass = float(rf @ (m.M @ rf) + rr @ (m.M_root @ rf) + rr @ m.base_root[:, column])
    if column < 3:  # a translation: the boom's and the tip's mass
        mass = m.section.mass_per_length * m.params.L + m.params.tip_mass
        assert rigid_mass == pytest.approx(mass, rel=1e-12)
    dt, vb = 0.05, 0.0
    eps = np.finfo(float).eps

    def momentum(vb: float) -> float:
        return float(rf @ (m.M @ m.v) + rr @ (m.M_root @ m.v)) + rigid_mass * vb

    p0, l0, a0 = momentum(vb), m.root_loads()[key], base(0.0)[column]
    worst = 0.0
    for k in range(300):
        t1 = (k + 1) * dt
        m.step(dt, zeros, base(t1))
        a1 = base(t1)[column]
        vb += 0.5 * dt * (a0 + a1)
        p1, l1 = momentum(vb), m.root_loads()[key]
        scale = 16 * eps * (np.abs(m.K_root).max() * np.abs(m.u).max() + rigid_mass * A) * max(1.0, m.params.L)
        worst = max(worst, abs((p1 - p0) / dt + 0.5 * (l0 + l1)) / scale)
        p0, l0, a0 = p1, l1, a1
    assert worst < 1.0
    assert abs(l0) > 1e-3 * rigid_mass * A  # the root load is not trivially zero


def test_spinning_boom_turns_the_base_motion_into_the_body() -> None:
    """Spinning: the translation pair (V, W) and the rotation pair (psi_V, psi_W) of the base motion are each turned
    by -Omega t into the body frame: at t = pi / (2 Omega) an inertial Y is the body's -W, and a rotation about +Z
    (psi_V) the body's -psi_W."""
    m = BeamModel(dataclasses.replace(BeamParams(zeta=0.0), Omega=0.5))
    t = np.pi / (2 * m.Omega)
    b = m._base_in_body(np.array([0.0, 1.0, 0.0, 2.0, 0.0]), t)
    assert b[1] == pytest.approx(0.0, abs=1e-15) and b[2] == pytest.approx(-1.0)
    assert b[3] == pytest.approx(0.0, abs=1e-15) and b[4] == pytest.approx(-2.0)


@pytest.mark.parametrize("omega", [20.0, 0.0])
def test_spinning_boom_on_a_turning_base_follows_euler_s_equations(omega: float) -> None:
    """A stiff short tube (E x 100, R = 0.1 m, h = 2 mm, L = 2 m, no tip mass) spinning at Omega = 20 rad/s while
    the base turns it by theta_V = A sin(w t) (A = 0.01, w = 2 rad/s): it moves as a rigid body, so the root loads
    are Euler's, minus the rate of change of H = I_boom theta_V' e_Z + I_p Omega e_x(t) about the clamp:
    root_moment_V = -I_boom theta_V'', root_force_V = -S theta_V'' (S the first moment), and the gyroscopic
    root_moment_W = +I_p Omega theta_V' (the spin's tilt; I_p = the boom's polar inertia, 0.176 kg m^2), 0.070 N m
    here. Bounds from the neglected elastic response, (w/omega_1)^2 and (Omega/omega_1)^2 with omega_1 ~ 1e3 rad/s,
    and the modal damping (zeta = 0.05, which damps the start's transient): 1e-3 of the V loads, 2 % of the couple
    (measured 1.2e-4 and 0.8 %). The boom's momentum outputs are the same H: h_V = I_boom theta_V',
    h_W = -I_p Omega theta_V. Without spin there is no couple."""
    p = BeamParams(E=1.93e13, R=0.1, h=0.002, L=2.0, tip_mass=0.0, zeta=0.05, Omega=omega, n_el=10)
    m = BeamModel(p)
    A, w, dt = 0.01, 2.0, 0.001
    zeros = np.zeros(3 * m.n_stations)

    def base(t: float) -> tuple[list[float], list[float], list[float]]:
        return (
            [0.0, 0.0, 0.0, -A * w * w * np.sin(w * t), 0.0],
            [0.0, 0.0, 0.0, A * w * np.cos(w * t), 0.0],
            [A * np.sin(w * t), 0.0],
        )

    b0, c0, _ = base(0.0)
    m.initialize(0.0, zeros, base0=b0)
    inertia, first_moment = m.rigid_mass[3, 3], m.rigid_mass[1, 3]
    couple = m.polar_inertia_total * omega
    errors: dict[str, float] = {}
    for k in range(1, 3001):
        t = k * dt
        b, c, angle = base(t)
        m.step(dt, zeros, b, c)
        if t <= 1.0:
            continue
        loads = m.root_loads()
        h = m.momentum(c, angle)
        expected = {
            "root_moment_V": -inertia * b[3],
            "root_force_V": -first_moment * b[3],
            "root_moment_W": couple * c[3],
            "angular_momentum_V": inertia * c[3],
            "angular_momentum_W": -couple * angle[0],
        }
        got = {**loads, **h}
        for key, value in expected.items():
            errors[key] = max(errors.get(key, 0.0), abs(got[key] - value))
    assert errors["root_moment_V"] < 1e-3 * inertia * A * w * w
    assert errors["root_force_V"] < 1e-3 * abs(first_moment) * A * w * w
    assert errors["angular_momentum_V"] < 1e-3 * inertia * A * w
    if omega:
        assert errors["root_moment_W"] < 0.02 * couple * A * w
        assert errors["angular_momentum_W"] < 0.02 * couple * A
    else:
        assert errors["root_moment_W"] < 1e-3 * inertia * A * w * w  # no spin, no couple
