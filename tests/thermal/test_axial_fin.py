"""Axial conduction against the 1-D radiating fin: prescribed root temperature, insulated tip, sun off.

Set-up (everything through the public ThermalModel): S0 = 0 (no solar load, so every ring stays uniform and
the circumferential conduction k_s T_phiphi / R^2 drops out: Kp applied to a constant ring is zero),
T_med = T0 = 300 K, the Dirichlet root T_root = T_med + dT (``ThermalParams.T_root``), the adiabatic tip of
the model. The steady state of eq. (1) is then the nonlinear fin

    k h theta'' = sigma eps ((T_med + theta)^4 - T_med^4),   theta(0) = dT,   theta'(L) = 0.

Linearised about T_med, (T_med + theta)^4 - T_med^4 = 4 T_med^3 theta + 6 T_med^2 theta^2 + 4 T_med theta^3 + ...,
it is the classical fin theta'' = m^2 theta with m^2 = g / (k h), g = 4 sigma eps T_med^3 the linearised
radiation conductance (W/(m^2 K)), and

    theta(x) / dT = cosh(m (L - x)) / cosh(m L).

Removing the nonlinearity: the quadratic term is even in dT. Solving for +dT and -dT and taking
(T(+dT) - T(-dT)) / (2 dT) leaves the linear solution plus the cubic term, relative size (dT / T_med)^2 ~ 1e-9
for dT = 0.01 K, far below the discretization errors tested (>= 2e-5) and above the round-off of
300 K / (2 dT) * eps ~ 3e-12.

The discrete problem (linear elements, consistent mass Mx for the radiation term by the group approximation,
Dirichlet root row, natural tip) is, per node, the three-point recurrence
(k h / l)(-theta_{i-1} + 2 theta_i - theta_{i+1}) + (g l / 6)(theta_{i-1} + 4 theta_i + theta_{i+1}) = 0; the tip
row is half of it with the ghost theta_{n+1} = theta_{n-1}, so the discrete solution is exactly
cosh(mu (L - x_i)) / cosh(mu L) with cosh(mu l) = (1 + a/3)/(1 - a/6), a = (m l)^2. Expanding,
mu = m (1 + (m l)^2 / 24 + O((m l)^4)): the nodal error is of order 2 with the leading term
e(x) = (d theta / d m) m^3 l^2 / 24.

The steady state is reached as in conftest.run_steady: backward Euler with dt = 1e6 s (each step reduces the
transient by rho c h / dt / g ~ 1e-3), six steps. L = 2 / m (m L = 2, a 14 cm fin with the HST wall data): the
decay length 1/m = 7 cm of the HST wall would not be resolved by a 5.91 m mesh.
"""

import math

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams

T_MED = 300.0
DT = 0.01
_BASE = ThermalParams()
G_RAD = 4.0 * _BASE.sigma * _BASE.epsilon * T_MED**3  # linearised radiation conductance, W/(m^2 K)
M_FIN = math.sqrt(G_RAD / (_BASE.k * _BASE.h))  # 1/m (14.28 1/m)
L_FIN = 2.0 / M_FIN  # m L = 2


def _steady(n_x: int, dT: float) -> ThermalModel:
    p = ThermalParams(
        S0=0.0,
        T_med=T_MED,
        T0=T_MED,
        T_root=T_MED + dT,
        L=L_FIN,
        n_x=n_x,
        n_phi=8,
        theta=1.0,
        newton_tol=1e-12,
    )
    model = ThermalModel(p)
    z = np.zeros(model.n_stations)
    for _ in range(6):
        model.step(1.0e6, z, z)
    return model


def _linear_part(n_x: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(x_stations, theta / dT along the boom, largest spread of T around a ring in K)."""
    plus, minus = _steady(n_x, DT), _steady(n_x, -DT)
    tp = plus.T.reshape(plus.n_stations, plus.n_phi)
    tm = minus.T.reshape(minus.n_stations, minus.n_phi)
    spread = float(max(np.ptp(tp, axis=1).max(), np.ptp(tm, axis=1).max()))
    return plus.x_stations, (tp.mean(axis=1) - tm.mean(axis=1)) / (2.0 * DT), spread


def _fin(x: np.ndarray, m: float) -> np.ndarray:
    return np.cosh(m * (L_FIN - x)) / np.cosh(m * L_FIN)


def _leading_error(x: np.ndarray, l_e: float) -> np.ndarray:
    """(d theta / d m) m^3 l^2 / 24: the O(l^2) term of theta_h - theta (module docstring)."""
    m, L = M_FIN, L_FIN
    dtheta_dm = ((L - x) * np.sinh(m * (L - x)) * np.cosh(m * L) - np.cosh(m * (L - x)) * L * np.sinh(m * L)) / np.cosh(
        m * L
    ) ** 2
    return dtheta_dm * m**3 * l_e**2 / 24.0


@pytest.fixture(scope="module")
def solutions() -> dict[int, tuple[np.ndarray, np.ndarray, float]]:
    return {n: _linear_part(n) for n in (4, 8, 16, 32, 64)}


def test_rings_stay_uniform_and_root_is_prescribed(solutions) -> None:
    """Without sun the rings are uniform to round-off (1e-10 K ~ 2000 ulp of 300 K; measured <= 7e-13 K), so
    the 2-D model is the 1-D fin; theta(0) = 1 (Dirichlet row), theta decreases monotonically, and the tip
    value approaches 1/cosh(m L) = 0.2658 within 0.03 (m L / n_x)^2 (the leading error there, the largest
    along the fin, is 0.0218 (m L / n_x)^2)."""
    for n, (_x, theta, spread) in solutions.items():
        assert spread <= 1e-10
        assert theta[0] == pytest.approx(1.0, abs=1e-10)
        assert np.all(np.diff(theta) < 0)
        assert theta[-1] == pytest.approx(1.0 / math.cosh(2.0), abs=0.03 * (M_FIN * L_FIN / n) ** 2)


@pytest.mark.parametrize("n_x", [4, 16, 64])
def test_fe_equals_the_exact_discrete_fin_solution(solutions, n_x: int) -> None:
    """theta_i = cosh(mu (L - x_i)) / cosh(mu L) with cosh(mu l) = (1 + a/3) / (1 - a/6): the FE assembly
    (k_x h Kx, sigma eps Mx with the group approximation, Dirichlet root, natural tip) is exactly this
    recurrence. Tolerance 1e-8: the cubic nonlinearity left by the +-dT combination, (dT/T_med)^2 ~ 1e-9,
    plus round-off (measured <= 1.4e-10)."""
    x, theta, _ = solutions[n_x]
    l_e = L_FIN / n_x
    a = (M_FIN * l_e) ** 2
    mu = math.acosh((1.0 + a / 3.0) / (1.0 - a / 6.0)) / l_e
    np.testing.assert_allclose(theta, _fin(x, mu), rtol=0.0, atol=1e-8)


def test_mesh_convergence_to_the_continuous_fin(solutions) -> None:
    """Max nodal error against cosh(m (L - x)) / cosh(m L), n_x = 8 ... 64 (m L = 2):

    * observed order log2(e_n / e_2n) in [1.95, 2.05] (linear elements, order 2; the pre-asymptotic drift of
      the order is O((m l)^2), 0.007 at n_x = 8; measured 2.0051, 2.0013, 2.0003);
    * error constant: e_n / max|e_lead| - 1 <= 0.2 (m L / n_x)^2, the next term of the expansion of mu
      (measured 4.7e-3, 1.2e-3, 2.9e-4, 7.5e-5 at n_x = 8, 16, 32, 64, i.e. 0.075 (m L / n_x)^2);
    * pointwise, the error is the leading term up to the same relative O((m l)^2): e(x) - e_lead(x)
      <= 0.2 (m L / n_x)^2 max|e| (measured 0.08 (m L / n_x)^2). Absolute errors: 1.34e-3 (n_x = 8) to
      2.09e-5 (n_x = 64) of dT.
    """
    ns = (8, 16, 32, 64)
    errors = []
    for n in ns:
        x, theta, _ = solutions[n]
        err = theta - _fin(x, M_FIN)
        lead = _leading_error(x, L_FIN / n)
        e = float(np.max(np.abs(err)))
        errors.append(e)
        bound = 0.2 * (M_FIN * L_FIN / n) ** 2
        assert abs(e / float(np.max(np.abs(lead))) - 1.0) <= bound, n
        assert float(np.max(np.abs(err - lead))) <= bound * e, n
    errors_arr = np.array(errors)
    orders = np.log2(errors_arr[:-1] / errors_arr[1:])
    assert np.all((orders > 1.95) & (orders < 2.05)), orders
    # the coarsest mesh is already in the asymptotic range as well
    x4, theta4, _ = solutions[4]
    assert math.log2(float(np.max(np.abs(theta4 - _fin(x4, M_FIN)))) / errors[0]) == pytest.approx(2.0, abs=0.05)
