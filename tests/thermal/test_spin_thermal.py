"""The heated side moving with the spin (thermal part): HST data, no axial conduction effect
(one axial element, adiabatic ends). Linearized analysis (docs/theory.md §T7, Johnston & Thornton 1996): the
mean temperature does not depend on Omega, the first harmonic falls as Theta*/sqrt(1 + (Omega tau)^2) and
the hot spot shifts by arctan(Omega tau) in the spin direction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams, ThermalSolverError, geometry


def _settled(Omega: float, dt: float, n: int) -> tuple[float, float, float]:
    m = ThermalModel(ThermalParams(n_x=1, Omega=Omega, T0=413.0))
    z = np.zeros(m.n_stations)
    amps, lags, means = [], [], []
    for k in range(1, n + 1):
        m.step(dt, z, z)
        if k > n - 100 and k % 10 == 0:
            o = m.outputs()
            amps.append(o["T_pert"][0])
            means.append(o["T_mean"][0])
            hot = math.atan2(o["T_s"][0], o["T_c"][0])
            lags.append(math.degrees(float(geometry.wrap_angle(hot - geometry.subsolar_angle(Omega, m.t)))))
    return float(np.mean(amps)), float(np.mean(lags)), float(np.mean(means))


@pytest.mark.parametrize(
    "Omega, dt, n, amp, lag",
    [
        (0.0421, 0.5, 800, 6.86, 45.0),  # Omega tau = 1 (docs/theory.md §T7)
        (1.1939, 0.05, 3000, 0.342, 88.0),  # Omega = omega_1 of the HST boom: Omega tau = 28.4
    ],
)
def test_first_harmonic_falls_and_hot_spot_shifts_with_spin(
    Omega: float, dt: float, n: int, amp: float, lag: float
) -> None:
    a, l_deg, mean = _settled(Omega, dt, n)
    assert a == pytest.approx(amp, rel=0.01)
    assert l_deg == pytest.approx(lag, abs=1.0)
    # the hot spot is carried forward: positive lag = displaced in +phi, the spin direction
    assert l_deg > 0


def test_mean_temperature_does_not_depend_on_the_spin_rate() -> None:
    means = [_settled(Om, dt, n)[2] for Om, dt, n in ((0.0, 0.5, 800), (0.0421, 0.5, 800), (1.1939, 0.05, 3000))]
    # exactly independent in the linearized analysis; the T^4 term couples the harmonic back into the mean
    # (3 sigma eps Tbar^2 T_m^2, docs/theory.md §T2): below 0.1 K
    assert max(means) - min(means) < 0.1


def test_a_step_too_coarse_for_the_spin_is_refused_with_the_largest_allowed_step() -> None:
    m = ThermalModel(ThermalParams(n_x=1, Omega=1.0))
    z = np.zeros(m.n_stations)
    m.initialize(0.0, z, z)
    with pytest.raises(ThermalSolverError, match=r"too coarse.*at most 0\.314159 s"):
        m.step(0.5, z, z)
    m.step(0.3, z, z)  # 21 steps per revolution: accepted


def test_negative_spin_mirrors_the_hot_spot() -> None:
    """Omega < 0 spins the other way: the same amplitude, the hot spot shifted to the other side."""
    a_pos, l_pos, _ = _settled(0.0421, 0.5, 800)
    a_neg, l_neg, _ = _settled(-0.0421, 0.5, 800)
    assert a_neg == pytest.approx(a_pos, rel=1e-9)
    assert l_neg == pytest.approx(-l_pos, abs=1e-6)
