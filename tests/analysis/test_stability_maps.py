"""The spinning stability boundaries of eq. (16) (thermoflutter.analysis.stability_maps; Ko & Kim Figs. 15, 16),
KK feedback with rotating (material) damping unless stated: against an independent eta scan, rotating-frame
Floquet multipliers, the closed-form branches (docs/theory.md, spinning two-mode model) and eq. (15) at mu = 0."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from thermoflutter.analysis.stability import (
    eta_critical,
    floquet_multipliers,
    inertial_frame_matrix,
    spinning_growth_rate,
)
from thermoflutter.analysis.stability_maps import (
    boundary_segments,
    crossing_candidates,
    eta_divergence_branch,
    eta_flutter_branch,
    eta_slow_whirl_branch,
    mu_grid,
    stable_eta_intervals,
    stable_eta_intervals_scan,
)

FIG15 = [(0.0353, 2e-3), (0.0353, 1e-3), (0.0353, 5e-4)]
FIG16 = [(0.0532, 1e-3), (0.0964, 1e-3)]


def _around_zero(intervals):
    """The stable interval that contains small |eta| (ends 0 included), or None."""
    for lo, hi in intervals:
        if lo <= 0.0 <= hi and lo < hi:
            return lo, hi
    return None


def _floquet_growth(kappa, eta, zeta, mu):
    m = floquet_multipliers(kappa, eta, zeta, mu)
    return math.log(np.max(np.abs(m))) * mu / (2 * math.pi)


# ------------------------------------------------------------------------ method against independent checks
@pytest.mark.parametrize("kappa, zeta", [(0.0353, 2e-3), (0.0964, 1e-3)])
@pytest.mark.parametrize("mu", [0.0, 0.03, 0.5, 0.99, 0.9998, 1.0, 1.0002, 1.1])
def test_intervals_agree_with_an_eta_scan(kappa, zeta, mu):
    """Candidate-pencil method vs a log-grid scan with sign-change and local-extremum refinement."""
    a = stable_eta_intervals(kappa, zeta, mu)
    b = stable_eta_intervals_scan(kappa, zeta, mu)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x == pytest.approx(y, rel=1e-7, abs=2e-9)  # the scan does not resolve |eta| < 1e-9


@pytest.mark.parametrize("feedback", ["KK", "ISO"])
@pytest.mark.parametrize("damping", ["rotating", "inertial"])
def test_mu_1_intervals_of_the_theory_table(feedback, damping):
    """The mu = 1 stable intervals of docs/theory.md (spinning two-mode model; kappa 0.0353, zeta 0.005), all four
    model variants."""
    ref = {
        ("KK", "rotating"): (0.0, 7.06e-4),
        ("ISO", "rotating"): (0.0, 3.53e-4),
        ("KK", "inertial"): (-0.0621, 0.0593),
        ("ISO", "inertial"): (-0.0300, 0.0307),
    }[feedback, damping]
    iv = stable_eta_intervals(0.0353, 0.005, 1.0, feedback=feedback, damping=damping)
    assert len(iv) == 1
    assert iv[0] == pytest.approx(ref, rel=0.01, abs=1e-12)


def test_flutter_branch_is_an_imaginary_axis_crossing_at_omega_f():
    """Closed form eta_f: A(eta_f) has the eigenvalue i sqrt(1 + 2 zeta kappa), for any mu."""
    for kappa, zeta in FIG15 + FIG16:
        wf = math.sqrt(1 + 2 * zeta * kappa)
        for mu in (0.0, 0.3, 0.97, 1.0, 1.3):
            lam = np.linalg.eigvals(inertial_frame_matrix(kappa, eta_flutter_branch(kappa, zeta, mu), zeta, mu))
            assert np.min(np.abs(lam - 1j * wf)) < 1e-9


def test_candidates_include_divergence_and_flutter():
    kappa, zeta, mu = 0.0964, 1e-3, 0.05
    cand = crossing_candidates(kappa, zeta, mu)
    assert min(abs(c - eta_divergence_branch(kappa, zeta, mu)) for c in cand) < 1e-9
    assert min(abs(c - eta_flutter_branch(kappa, zeta, mu)) for c in cand) < 1e-12


# ------------------------------------------------------------------------------------ (a) the mu -> 0 limit
@pytest.mark.parametrize("kappa, zeta", FIG15 + FIG16)
def test_mu_to_0_limit_is_eq_15_within_the_mu_step(kappa, zeta):
    """At mu = 0 the boundaries are eq. (15) and -1 exactly. With a step dmu, eta_plus(dmu) differs from
    eq. (15) by c2 dmu^2 (c2 = (4 w^2/C - 1)/C ~ 3, C = kappa^2 + w^2, w^2 = 1 + 2 zeta kappa, from the closed
    form), and the Richardson value (4 eta(dmu) - eta(2 dmu))/3 by < 16 dmu^4 (relative)."""
    crit = eta_critical(kappa, zeta)
    assert stable_eta_intervals(kappa, zeta, 0.0) == [pytest.approx((-1.0, crit), rel=1e-10)]
    w2 = 1 + 2 * zeta * kappa
    c = kappa**2 + w2
    c2 = (4 * w2 / c - 1) / c
    for dmu in (0.005, 0.025):  # the proposed grid step, the current one
        e1 = _around_zero(stable_eta_intervals(kappa, zeta, dmu))[1]
        e2 = _around_zero(stable_eta_intervals(kappa, zeta, 2 * dmu))[1]
        assert abs(e1 / crit - 1) <= 1.01 * c2 * dmu**2
        assert abs(e1 / crit - 1) >= 0.95 * c2 * dmu**2
        assert abs((4 * e1 - e2) / 3 / crit - 1) <= 16 * dmu**4


@pytest.mark.parametrize("kappa, zeta", FIG15 + FIG16)
def test_negative_boundary_needs_mu_steps_below_kappa(kappa, zeta):
    """eta_minus = divergence branch -(kappa^2 + mu^2)(1 + 4 zeta^2 mu^2)/(kappa (kappa - 2 zeta mu^2))
    ~ -(1 + (mu/kappa)^2) for mu < kappa: it tends to -1 only when the step is << kappa; the current first
    grid point mu = 0.05 is already at -1.27 (kappa 0.0964), -1.88 (0.0532), -2.00 (0.0353)."""
    for mu in kappa * np.array([0.05, 0.3, 0.6, 0.9]):
        lo = _around_zero(stable_eta_intervals(kappa, zeta, mu))[0]
        assert lo == pytest.approx(eta_divergence_branch(kappa, zeta, mu), rel=1e-9)
    dmu = kappa / 10
    assert abs(_around_zero(stable_eta_intervals(kappa, zeta, dmu))[0] + 1) <= 1.02 * (dmu / kappa) ** 2


@pytest.mark.parametrize("kappa, zeta", FIG15 + FIG16)
def test_negative_boundary_corner_at_mu_kappa_is_beyond_minus_2(kappa, zeta):
    """Beyond mu = kappa the slow-whirl branch -2 (1 + 2 zeta kappa + kappa^2 - mu^2) takes over; the corner
    at mu = kappa is at -2 (1 + 2 zeta kappa) < -2: a bisection bracket |eta| <= 2 misses it."""
    lo = _around_zero(stable_eta_intervals(kappa, zeta, kappa))[0]
    assert lo == pytest.approx(-2 * (1 + 2 * zeta * kappa), rel=1e-6)
    assert lo < -2
    for mu in (1.5 * kappa, 0.3, 0.6, 0.9):
        lo = _around_zero(stable_eta_intervals(kappa, zeta, mu))[0]
        assert lo == pytest.approx(eta_slow_whirl_branch(kappa, zeta, mu), rel=2e-3)


# --------------------------------------------------------------------------- (b) "unconditionally unstable"
@pytest.mark.parametrize("kappa, zeta", FIG15 + [FIG16[0]])
def test_mu_1_leaves_only_the_sliver_0_to_eta_f(kappa, zeta):
    """The paper's claim at mu = 1 fails exactly on 0 < eta < eta_f(1) = 4 zeta A B/(kappa (A + B)) ~ 4 zeta
    kappa (1/400 of eq. (15) for kappa 0.0353): every eta < 0 and every eta > eta_f(1) is unstable."""
    ef1 = eta_flutter_branch(kappa, zeta, 1.0)
    assert ef1 == pytest.approx(4 * zeta * kappa, rel=2e-3)
    iv = stable_eta_intervals(kappa, zeta, 1.0)
    assert iv == [pytest.approx((0.0, ef1), rel=1e-6, abs=1e-12)]  # growth rates ~1e-12 here: brentq to ~1e-8
    assert _floquet_growth(kappa, 0.5 * ef1, zeta, 1.0) < 0  # rotating-frame Floquet, independent of A
    for eta in (-1.0, -1e-2, -1e-4, 2 * ef1, 0.1):
        assert _floquet_growth(kappa, eta, zeta, 1.0) > 0


def test_mu_1_island_at_negative_eta_for_kappa_0_0964():
    """kappa^2 > ~8.7 zeta (kappa 0.0964, zeta 1e-3): a second stable interval at eta < 0 survives at
    mu = 1 (and at the pinch speed), so no spin speed is unconditionally unstable for [45/-45]s."""
    kappa, zeta = 0.0964, 1e-3
    iv = stable_eta_intervals(kappa, zeta, 1.0)
    assert len(iv) == 2
    assert iv[0] == pytest.approx((-0.0143085, -0.0046712), rel=1e-5)
    assert iv[1] == pytest.approx((0.0, eta_flutter_branch(kappa, zeta, 1.0)), rel=1e-9, abs=1e-12)
    assert _floquet_growth(kappa, -0.01, zeta, 1.0) < 0
    assert _floquet_growth(kappa, -0.002, zeta, 1.0) > 0
    assert not [x for x in stable_eta_intervals(0.0532, zeta, 1.0) if x[1] < 0]  # kappa^2/zeta = 2.8: none


@pytest.mark.parametrize("kappa, zeta", FIG15 + [FIG16[0]])
def test_unconditional_instability_at_the_pinch_speed(kappa, zeta):
    """Where the sliver closes, mu* = 1 + (1.00..1.02) zeta kappa ~ omega_f = sqrt(1 + 2 zeta kappa), no eta
    in (-10, 10) is stable: there the claim holds exactly (for kappa^2 < ~8 zeta)."""

    def width(x):
        return sum(b - a for a, b in stable_eta_intervals(kappa, zeta, 1 + x * zeta * kappa))

    r = minimize_scalar(width, bounds=(0.8, 1.3), method="bounded", options={"xatol": 1e-9})
    assert 0.99 < r.x < 1.05
    assert r.fun < 1e-3 * eta_flutter_branch(kappa, zeta, 1.0)


def test_supercritical_band_is_stable():
    """mu > 1: the whirl is unstable at eta = 0 but eta_f(mu) < eta < ~eta_slow(mu) (> 0 beyond mu ~ 1) is stable
    (a bisection from eta = 0 reports "unstable for every eta" there)."""
    kappa, zeta, mu = 0.0353, 2e-3, 1.1
    iv = stable_eta_intervals(kappa, zeta, mu)
    assert len(iv) == 1
    lo, hi = iv[0]
    assert lo == pytest.approx(eta_flutter_branch(kappa, zeta, mu), rel=1e-9)
    assert hi == pytest.approx(eta_slow_whirl_branch(kappa, zeta, mu), rel=1e-4)
    assert spinning_growth_rate(kappa, 0.0, zeta, mu) > 0
    assert _floquet_growth(kappa, math.sqrt(lo * hi), zeta, mu) < 0


# ------------------------------------------------------------------------------------------ (c) continuity
@pytest.mark.parametrize("kappa, zeta", FIG15)
def test_boundaries_are_continuous_on_0_1(kappa, zeta):
    """On the proposed grid (0 .. 1.5, refined near mu = kappa and mu = 1): for every mu < 1 one stable
    interval around 0; its upper end is the analytic eta_f(mu) (continuous; smooth minimum near mu = 1,
    knee at 1 - mu ~ kappa); its lower end moves by at most (2/kappa + 5) dmu between grid points (slopes
    2 mu/kappa^2 of the divergence branch up to mu = kappa, ~4 after) and tends to 0 as mu -> 1."""
    mus = mu_grid(kappa)
    segs, ivs = boundary_segments(kappa, zeta, mus)
    below = mus < 1
    around = [_around_zero(iv) for iv in ivs]
    assert all(a is not None and len(iv) == 1 for a, iv, b in zip(around, ivs, below, strict=True) if b)
    up = np.array([a[1] for a, b in zip(around, below, strict=True) if b])
    lo = np.array([a[0] for a, b in zip(around, below, strict=True) if b])
    np.testing.assert_allclose(up, eta_flutter_branch(kappa, zeta, mus[below]), rtol=1e-8)
    assert np.all(np.abs(np.diff(lo)) <= (2 / kappa + 5) * np.diff(mus[below]))
    assert -5 * (1 - mus[below][-1]) < lo[-1] < 0
    # one segment each for the lower (eta < 0) boundary and for the upper boundary from mu = 0
    neg = [s for s in segs if s.eta[0] < 0]
    assert len(neg) == 1 and neg[0].mu[0] == 0.0 and neg[0].mu[-1] == mus[below][-1]
    first_up = [s for s in segs if s.mu[0] == 0.0 and s.kind == "upper"]
    assert len(first_up) == 1 and first_up[0].mu[-1] >= mus[below][-1]
    # eta_f is continuous through mu = 1: the lower end of the band just above 1 continues it
    for d in (1e-3, 1e-2):
        lo_band = next(a for a, b in stable_eta_intervals(kappa, zeta, 1 + d) if a > 0)
        assert lo_band == pytest.approx(eta_flutter_branch(kappa, zeta, 1 + d), rel=1e-9)


def test_fig16_order_reverses_at_1_minus_sqrt_kappa_product():
    """Near resonance eta_f ~ 4 zeta (kappa^2 + (1 - mu)^2)/kappa: the two layups' boundaries cross at
    |1 - mu| ~ sqrt(kappa1 kappa2); below, [60/-60]s (kappa 0.0532) is more stable (1.8x at small mu)."""
    (k1, z), (k2, _) = FIG16
    mus = np.linspace(0, 1, 2001)
    d = eta_flutter_branch(k1, z, mus) - eta_flutter_branch(k2, z, mus)
    mu_x = mus[np.argmax(d < 0)]
    assert np.all(d[mus < mu_x] > 0) and np.all(d[mus > mu_x] < 0)
    assert mu_x == pytest.approx(1 - math.sqrt(k1 * k2), abs=1e-3)
    assert eta_flutter_branch(k1, z, 0.0) / eta_flutter_branch(k2, z, 0.0) == pytest.approx(1.80, abs=0.01)
