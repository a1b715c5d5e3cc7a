"""The rigid bus's attitude dynamics (bus_dynamics.params), integrated with Newmark's average acceleration like
the boom (beam_fe), so that both take their inputs at the end of the step and a coupled step is one discrete
system."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from .params import BusParams

FloatArray = npt.NDArray[np.float64]

#: the boom's root loads the bus takes, in this order (the structural FMU's outputs of the same names)
LOADS = ("root_force_V", "root_force_W", "root_moment_V", "root_moment_W")


class BusSolverError(RuntimeError):
    """A step that cannot be taken (a non-finite load or state); the message gives the time."""


class BusModel:
    """theta = (theta_V, theta_W) [rad], its rate and acceleration, at time ``t``."""

    def __init__(self, params: BusParams) -> None:
        params.validate()
        self.params = params
        self.J = np.array([params.J_V, params.J_W])
        self.t = 0.0
        self.theta: FloatArray = np.zeros(2)
        self.rate: FloatArray = np.zeros(2)
        self.acc: FloatArray = np.zeros(2)

    def torque(self, loads: npt.ArrayLike) -> FloatArray:
        """The boom's moment about the bus's centre of mass, per axis: M + r_attach F (``loads`` in LOADS order)."""
        f = np.asarray(loads, dtype=float).ravel()
        if f.shape != (len(LOADS),):
            raise ValueError(f"loads must have {len(LOADS)} entries {LOADS}, got {f.size}")
        moment: FloatArray = f[2:] + self.params.r_attach * f[:2]
        return moment

    def _control(self, theta: FloatArray, rate: FloatArray) -> FloatArray:
        return -self.params.Kp * theta - self.params.Kd * rate

    def initialize(self, t0: float, loads0: npt.ArrayLike, theta0: npt.ArrayLike | None = None) -> None:
        """Start at ``t0`` at rest (or at the attitude ``theta0``), the acceleration from the loads then."""
        self.t = float(t0)
        self.theta = np.zeros(2) if theta0 is None else np.array(theta0, dtype=float).reshape(2)
        self.rate = np.zeros(2)
        self.acc = (self.torque(loads0) + self._control(self.theta, self.rate)) / self.J

    def step(self, dt: float, loads1: npt.ArrayLike) -> None:
        """One Newmark (average acceleration) step to ``t + dt`` under the boom's loads at ``t + dt``:
        theta1 = theta + dt rate + dt^2/4 (acc + acc1), rate1 = rate + dt/2 (acc + acc1), and
        J acc1 = T1 - Kp theta1 - Kd rate1, solved for acc1 (a scalar per axis)."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt!r} s is out of range: must be finite and > 0")
        p = self.params
        t1 = self.torque(loads1)
        if not np.all(np.isfinite(t1)):
            raise BusSolverError(f"non-finite load on the bus at t = {self.t + dt!r} s: {t1.tolist()}")
        theta_p = self.theta + dt * self.rate + 0.25 * dt**2 * self.acc
        rate_p = self.rate + 0.5 * dt * self.acc
        acc1 = (t1 - p.Kp * theta_p - p.Kd * rate_p) / (self.J + 0.25 * dt**2 * p.Kp + 0.5 * dt * p.Kd)
        self.theta = theta_p + 0.25 * dt**2 * acc1
        self.rate = rate_p + 0.5 * dt * acc1
        self.acc = acc1
        self.t += dt

    def outputs(self) -> dict[str, float]:
        """The attitude, its rate and acceleration per axis, and the clamp's velocity r_attach theta' and
        acceleration r_attach theta''."""
        r = self.params.r_attach
        return {
            "attitude_V": float(self.theta[0]),
            "attitude_W": float(self.theta[1]),
            "attitude_rate_V": float(self.rate[0]),
            "attitude_rate_W": float(self.rate[1]),
            "attitude_acc_V": float(self.acc[0]),
            "attitude_acc_W": float(self.acc[1]),
            "attach_vel_V": float(r * self.rate[0]),
            "attach_vel_W": float(r * self.rate[1]),
            "attach_acc_V": float(r * self.acc[0]),
            "attach_acc_W": float(r * self.acc[1]),
        }

    def angular_momentum(self) -> FloatArray:
        """J theta' per axis [N m s]."""
        momentum: FloatArray = self.J * self.rate
        return momentum

    def get_state(self) -> dict[str, float | FloatArray]:
        return {"t": float(self.t), "theta": self.theta.copy(), "rate": self.rate.copy(), "acc": self.acc.copy()}

    def set_state(self, state: Mapping[str, npt.ArrayLike]) -> None:
        arrays = {}
        for key in ("theta", "rate", "acc"):
            a = np.array(state[key], dtype=float)
            if a.shape != (2,):
                raise ValueError(f"state[{key!r}] has shape {a.shape}, expected (2,)")
            arrays[key] = a
        self.t = float(np.asarray(state["t"], dtype=float))
        self.theta, self.rate, self.acc = arrays["theta"], arrays["rate"], arrays["acc"]

    def set_own_state(self, state: Mapping[str, npt.ArrayLike]) -> None:
        """:meth:`set_state` of a state this model's :meth:`get_state` returned (the FMU's rollback path; the
        checks of three 2-vectors cost nothing worth skipping)."""
        self.set_state(state)
