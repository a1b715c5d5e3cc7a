"""Why the boom <-> bus loop needs an iterative, accelerated coupling: the apparent inertia of the boom at a macro
step, the contraction of plain Gauss–Seidel passes, and the amplification of the explicit (staggered) scheme,
computed from the discrete equations the two FMUs solve (docs/spacecraft.md, "Coupling"; docs/theory.md §S7).

The loop is the added-mass problem of fluid–structure interaction: the bus takes the root loads, which contain the
boom's inertia against the bus's own acceleration. Within a Newmark step of size h the boom answers a base
acceleration b (beam_fe.BASE_MOTION) with reactions Z b, Z the boom's apparent inertia at that step:

    Z = R^T M_full R - (M_full R)_f^T (4/h^2 + 2/h C) K_eff^-1 (M_full R)_f,

the rigid body's inertia less what its flexibility lets lag behind (positive, below R^T M R). In the bus
coordinates (q = attitude, b = E q'') the bus equation reads D q''_new = ... - E^T Z E q''_guess with
D = J + h^2/4 Kp + h/2 Kd: plain Gauss–Seidel passes contract by the spectral radius of D^-1 E^T Z E, and diverge
once it exceeds 1 (a bus lighter than the boom's apparent inertia). The explicit scheme (one pass, the bus's
acceleration of the step's start held) is the linear recurrence x_(n+1) = A x_n on the state of both models; its
spectral radius decides its stability.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from beam_fe import BeamModel
from bus_dynamics import BusModel
from thermoflutter.analysis.spacecraft import base_map

FloatArray = npt.NDArray[np.float64]


def _effective_inverse(beam: BeamModel, h: float) -> FloatArray:
    """K_eff^-1 of the boom's Newmark step (dense; the boom is not spinning)."""
    return np.asarray(sla.inv(beam.K + (2.0 / h) * beam.C + (4.0 / h**2) * beam.M))


def apparent_inertia(beam: BeamModel, h: float) -> FloatArray:
    """Z (5 x 5, beam_fe.BASE_MOTION coordinates): the change of the boom's root reactions (momentum form) per unit
    base acceleration, within one Newmark step of size ``h`` from a given state."""
    inv = _effective_inverse(beam, h)
    mr = -beam.base_load  # (M_full R)_f; the boom's load from the base motion is -(M_full R)_f b
    response = -(inv @ mr)  # du1/db
    # r = (M_full R)_f^T a1 + R^T M R b + R_f^T C v1, with da1/db = 4/h^2 du1/db and dv1/db = 2/h du1/db
    dr = beam.rigid_mass + mr.T @ ((4.0 / h**2) * response) + beam.rigid_free.T @ (beam.C @ ((2.0 / h) * response))
    return np.asarray(dr, dtype=float)


def gauss_seidel_contraction(beam: BeamModel, bus: BusModel, h: float) -> float:
    """The contraction factor of plain Gauss–Seidel passes on the bus loop: the spectral radius of
    D^-1 E^T Z E (above 1: the passes diverge without acceleration)."""
    p = bus.params
    e = base_map(p.r_attach)
    d = bus.J + 0.25 * h**2 * p.Kp + 0.5 * h * p.Kd
    t = (e.T @ apparent_inertia(beam, h) @ e) / d[:, None]
    return float(np.max(np.abs(np.linalg.eigvals(t))))


def explicit_amplification(beam: BeamModel, bus: BusModel, h: float) -> float:
    """The spectral radius of one explicit Gauss–Seidel step of boom then bus (the master's explicit scheme: the
    structural FMU steps with the bus's accelerations of the step's start, the bus with the root loads it then
    gives), on the homogeneous problem (thermal loads held): the largest |z| of x_(n+1) = A x_n with
    x = (u, v, a, q, q', q''), the free bus's rigid-body eigenvalues z = 1 left out. Above 1 the explicit
    co-simulation grows like |z|^n."""
    p = bus.params
    n = beam.n_free
    e = base_map(p.r_attach)
    inv = _effective_inverse(beam, h)
    mr = -beam.base_load
    c0, c1 = 4.0 / h**2, 2.0 / h
    # boom: u1 = K_eff^-1 (M (c0 u + 4/h v + a) + C (c1 u + v) - (M R)_f E q''_n)
    pu = inv @ (c0 * beam.M + c1 * beam.C)
    pv = inv @ ((4.0 / h) * beam.M + beam.C)
    pa = inv @ beam.M
    pq = -(inv @ (mr @ e))
    zero = np.zeros((n, n))
    eye = np.eye(n)
    # rows of (u1, v1, a1) in terms of (u, v, a, q, q', q'') (only q'' enters the boom)
    u1 = np.hstack([pu, pv, pa, np.zeros((n, 2)), np.zeros((n, 2)), pq])
    du = u1 - np.hstack([eye, zero, zero, np.zeros((n, 6))])
    v1 = c1 * du - np.hstack([zero, eye, zero, np.zeros((n, 6))])
    a1 = c0 * du - np.hstack([zero, (4.0 / h) * eye, eye, np.zeros((n, 6))])
    # root reactions, momentum form on the base coordinates, with the base acceleration held at q''_n
    base_part = np.hstack([np.zeros((5, 3 * n + 4)), beam.rigid_mass @ e])
    r = mr.T @ a1 + beam.rigid_free.T @ (beam.C @ v1) + base_part
    torque = -(e.T @ r)  # the bus's torque from the boom's loads
    # bus Newmark: acc1 = (torque - Kp theta_p - Kd rate_p) / D, theta_p = q + h q' + h^2/4 q'', rate_p = q' + h/2 q''
    d = bus.J + 0.25 * h**2 * p.Kp + 0.5 * h * p.Kd
    i2 = np.eye(2)
    theta_p = np.hstack([np.zeros((2, 3 * n)), i2, h * i2, 0.25 * h**2 * i2])
    rate_p = np.hstack([np.zeros((2, 3 * n)), np.zeros((2, 2)), i2, 0.5 * h * i2])
    acc1 = (torque - p.Kp * theta_p - p.Kd * rate_p) / d[:, None]
    q1 = theta_p + 0.25 * h**2 * acc1
    qd1 = rate_p + 0.5 * h * acc1
    amplification = np.vstack([u1, v1, a1, q1, qd1, acc1])
    z = np.linalg.eigvals(amplification)
    # a free bus's rigid rotation (q = const, q' = const) is z = 1 in every scheme: not an instability
    elastic = z[np.abs(z - 1.0) > 1e-7]
    return float(np.max(np.abs(elastic)))
