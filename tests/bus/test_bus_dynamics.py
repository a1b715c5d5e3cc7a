"""The rigid bus (bus_dynamics, issue 13 part 3) against closed forms: free rotation under a constant torque
(exact for Newmark), the PD-controlled bus's step response (second-order convergence to the damped oscillator),
the lever arm of the clamp, the angular-momentum balance, validation and state round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bus_dynamics import BusModel, BusParams, ParameterError

M = 0.8  # N m
F = 0.5  # N


def _loads(force_V: float = 0.0, force_W: float = 0.0, moment_V: float = 0.0, moment_W: float = 0.0) -> np.ndarray:
    return np.array([force_V, force_W, moment_V, moment_W])


def test_free_bus_under_a_constant_torque_turns_as_m_t2_over_2j() -> None:
    """Newmark's average acceleration is exact for a constant acceleration: theta = M t^2 / (2 J) to rounding."""
    bus = BusModel(BusParams(J_V=120.0, J_W=80.0))
    loads = _loads(moment_V=M, moment_W=-M)
    bus.initialize(0.0, loads)
    for _ in range(200):
        bus.step(0.1, loads)
    t = bus.t
    out = bus.outputs()
    assert out["attitude_V"] == pytest.approx(M * t**2 / (2 * 120.0), rel=1e-12)
    assert out["attitude_W"] == pytest.approx(-M * t**2 / (2 * 80.0), rel=1e-12)
    assert out["attitude_rate_V"] == pytest.approx(M * t / 120.0, rel=1e-12)
    assert out["attitude_acc_V"] == pytest.approx(M / 120.0, rel=1e-14)


def test_the_clamp_lever_arm_adds_r_f_and_moves_the_clamp() -> None:
    bus = BusModel(BusParams(J_V=50.0, J_W=50.0, r_attach=1.5))
    bus.initialize(0.0, _loads(force_V=F, moment_V=M))
    out = bus.outputs()
    assert out["attitude_acc_V"] == pytest.approx((M + 1.5 * F) / 50.0, rel=1e-15)
    assert out["attach_acc_V"] == pytest.approx(1.5 * out["attitude_acc_V"], rel=1e-15)
    assert out["attach_acc_W"] == 0.0


def _pd_exact(J: float, Kp: float, Kd: float, T: float, t: np.ndarray) -> np.ndarray:
    """Step response of J theta'' + Kd theta' + Kp theta = T from rest (underdamped)."""
    wn = math.sqrt(Kp / J)
    z = Kd / (2 * math.sqrt(Kp * J))
    wd = wn * math.sqrt(1 - z * z)
    return T / Kp * (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t)))


def test_pd_controlled_bus_converges_to_the_damped_oscillator_at_second_order() -> None:
    """Kp = 40 N m/rad, Kd = 20 N m s/rad, J = 100 kg m^2 (omega_n = 0.63 rad/s, zeta = 0.16), a torque step: the
    attitude error at t = 20 s halves twice per halving of dt (order in [1.9, 2.1])."""
    J, Kp, Kd = 100.0, 40.0, 20.0
    errs = []
    for dt in (0.1, 0.05, 0.025):  # omega_n dt <= 0.063: the asymptotic range
        bus = BusModel(BusParams(J_V=J, J_W=J, Kp=Kp, Kd=Kd))
        bus.initialize(0.0, _loads(moment_V=M))
        n = round(20.0 / dt)
        for _ in range(n):
            bus.step(dt, _loads(moment_V=M))
        errs.append(abs(bus.outputs()["attitude_V"] - float(_pd_exact(J, Kp, Kd, M, np.array([20.0]))[0])))
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:], strict=False)]
    assert all(1.9 <= o <= 2.1 for o in orders), orders
    assert errs[-1] < 1e-4 * M / Kp


def test_angular_momentum_changes_by_the_trapezoidal_impulse() -> None:
    """Free bus, a time-varying load: J (rate1 - rate0) = dt (T0 + T1) / 2 with T = M + r F, to rounding."""
    bus = BusModel(BusParams(J_V=30.0, J_W=30.0, r_attach=0.7))
    load = lambda t: _loads(force_V=F * math.sin(t), moment_V=M * math.cos(0.3 * t))  # noqa: E731
    bus.initialize(0.0, load(0.0))
    for k in range(100):
        h0, t0 = bus.angular_momentum()[0], bus.t
        bus.step(0.05, load(t0 + 0.05))
        impulse = 0.025 * (bus.torque(load(t0))[0] + bus.torque(load(t0 + 0.05))[0])
        assert bus.angular_momentum()[0] - h0 == pytest.approx(impulse, rel=1e-12, abs=1e-15), k


@pytest.mark.parametrize(
    "changes, culprit", [({"J_V": 0.0}, "J_V"), ({"Kp": -1.0}, "Kp"), ({"r_attach": -0.1}, "r_attach")]
)
def test_bad_parameters_are_refused_naming_them(changes: dict, culprit: str) -> None:
    with pytest.raises(ParameterError, match=culprit):
        BusModel(BusParams(**changes))


def test_state_round_trip_is_bit_exact() -> None:
    bus = BusModel(BusParams(Kp=5.0, Kd=1.0))
    bus.initialize(0.0, _loads(moment_V=M, moment_W=M))
    for _ in range(7):
        bus.step(0.1, _loads(moment_V=M, moment_W=-M))
    state = bus.get_state()
    ahead = BusModel(BusParams(Kp=5.0, Kd=1.0))
    ahead.set_state(state)
    for b in (bus, ahead):
        b.step(0.1, _loads(moment_V=0.1))
    assert bus.outputs() == ahead.outputs()
