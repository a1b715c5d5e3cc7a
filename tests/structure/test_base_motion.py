"""Base motion of the clamp (issue 13 part 2, the structural model): the attachment point's acceleration and the
bus's angular acceleration load the boom with the inertia of its rigid motion, and the root loads then carry
that inertia to the bus. Checked against rigid-body statics and against the momentum balance of the boom in
absolute coordinates, exact to rounding."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from beam_fe import BASE_MOTION, BeamModel, BeamParams, BeamSolverError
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


def test_spinning_boom_refuses_base_rotation_and_turns_translation_into_the_body() -> None:
    m = BeamModel(dataclasses.replace(BeamParams(zeta=0.0), Omega=0.5))
    zeros = np.zeros(3 * m.n_stations)
    with pytest.raises(BeamSolverError, match="base rotation of a spinning boom"):
        m.step(0.05, zeros, [0.0, 0.0, 0.0, 0.1, 0.0])
    # a translation along inertial Y at t = pi / (2 Omega) is along -W... of the body turned by 90 deg
    m.initialize(0.0, zeros)
    t = np.pi / (2 * m.Omega)
    b = m._base_in_body(np.array([0.0, 1.0, 0.0, 0.0, 0.0]), t)
    assert b[1] == pytest.approx(0.0, abs=1e-15) and b[2] == pytest.approx(-1.0)
