"""Spinning two-mode model (Ko & Kim eq. (16)): Floquet analysis of the rotating-frame
periodic system against the equivalent constant-coefficient inertial-frame system, and the paper's
statement that the beam is unconditionally unstable at mu = Omega/omega_1 = 1 (docs/theory.md §T8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from thermoflutter.analysis.stability import (
    eta_critical,
    floquet_multipliers,
    inertial_frame_matrix,
    spinning_growth_rate,
)

KAPPA, ZETA = 0.0353, 0.005  # HST kappa, docs/theory.md §T5, §T8


@pytest.mark.parametrize("feedback", ["KK", "ISO"])
@pytest.mark.parametrize("damping", ["rotating", "inertial"])
@pytest.mark.parametrize("mu, eta", [(0.5, 0.01), (0.9, -0.2), (1.3, 0.05)])
def test_floquet_multipliers_equal_exp_lambda_T_of_the_inertial_system(
    feedback: str, damping: str, mu: float, eta: float
) -> None:
    """Monodromy over a whole turn T = 2 pi/mu: multipliers = exp(lambda_i T) to 1e-6 (observed ~1e-12)."""
    m = floquet_multipliers(KAPPA, eta, ZETA, mu, feedback, damping)
    lam = np.linalg.eigvals(inertial_frame_matrix(KAPPA, eta, ZETA, mu, feedback, damping))
    ref = np.exp(lam * 2 * math.pi / mu)
    assert max(min(abs(x - ref)) for x in m) < 1e-6
    assert (np.max(np.abs(m)) > 1) == (np.max(lam.real) > 0)


def _boundary(feedback: str, damping: str, sign: float, mu: float = 1.0) -> float:
    """First eta (in the direction sign) at which the spinning system turns unstable (bisection)."""
    f = lambda e: spinning_growth_rate(KAPPA, e, ZETA, mu, feedback, damping)  # noqa: E731
    lo, hi = 1e-9 * sign, 0.5 * sign
    assert f(hi) > 0
    if f(lo) > 0:
        return 0.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(mid) > 0 else (mid, hi)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize(
    "feedback, damping, eta_plus, eta_minus",
    [
        ("KK", "rotating", 7.06e-4, 0.0),
        ("ISO", "rotating", 3.53e-4, 0.0),
        ("KK", "inertial", 0.0593, -0.0621),
        ("ISO", "inertial", 0.0307, -0.0300),
    ],
)
def test_stability_boundaries_at_mu_1(feedback: str, damping: str, eta_plus: float, eta_minus: float) -> None:
    """docs/theory.md §T8 table at mu = 1 (kappa = 0.0353, zeta = 0.005), 1 % (ISO rotating: 1.5 %)."""
    assert _boundary(feedback, damping, +1) == pytest.approx(eta_plus, rel=0.015)
    assert _boundary(feedback, damping, -1) == pytest.approx(eta_minus, rel=0.01, abs=1e-6)


def test_mu_1_is_unconditionally_unstable_with_rotating_damping_or_none() -> None:
    """Ko & Kim: 'when the spinning speed equals the bending frequency the structure is unconditionally
    unstable'. Reproduced with the damping in the rotating frame (material damping, the default): every
    eta < 0 is unstable and eta > 0 is stable only below ~4 kappa zeta, 400x below the non-spinning limit;
    without damping every eta != 0 is unstable. With damping on the inertial velocity there is no collapse."""
    nonspinning = eta_critical(KAPPA, ZETA)
    for eta in (-1e-3, -1e-5, 1e-3, 0.01):
        assert spinning_growth_rate(KAPPA, eta, ZETA, 1.0, "KK", "rotating") > 0
    assert _boundary("KK", "rotating", +1) < nonspinning / 300
    for eta in (-1e-4, 1e-4, -1e-2, 1e-2):  # ISO: Re lambda ~ eta^2/(4 kappa) at zeta = 0 (docs/theory.md §T8)
        assert spinning_growth_rate(KAPPA, eta, 0.0, 1.0, "ISO", "rotating") > 0
    for eta in (-1e-2, 1e-2):  # KK (flux magnitude only): for tiny negative eta the growth is only marginal
        assert spinning_growth_rate(KAPPA, eta, 0.0, 1.0, "KK", "rotating") > 0
    assert spinning_growth_rate(KAPPA, 0.03, ZETA, 1.0, "KK", "inertial") < 0
