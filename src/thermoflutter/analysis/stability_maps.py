"""Stability boundaries of the spinning boom in the (mu, eta) plane (Ko & Kim eq. (16), Figs. 15 and 16): the
two-mode model with the thermal lag in its inertial-frame LTI form (KK flux-magnitude feedback, material
damping in the rotating frame unless asked otherwise;
:func:`thermoflutter.analysis.stability.spinning_growth_rate`), robust to a growth rate that is not monotonic
in eta. The branches and their closed forms are derived in docs/theory.md (spinning two-mode model).

Why bisecting from eta = 0 is not enough
----------------------------------------
For a fixed mu the set of stable eta is a union of intervals, not always (eta_minus, eta_plus) around 0:

* mu > 1 (rotating damping): eta = 0 is unstable (supercritical whirl), but a band
  eta_f(mu) < eta < eta_s(mu) is stable; bisection from eta = 1e-9 reports 0 ("unstable for every eta");
* mu near 1 and kappa large enough against zeta (e.g. kappa = 0.0964, zeta = 1e-3): a stable island at eta < 0
  although small negative eta is unstable;
* near mu = kappa the negative boundary is about -2 (1 + 2 zeta kappa), just beyond a bracket of 2.

Method (candidate crossings from two matrix pencils, no eta grid)
------------------------------------------------------------------
eta enters the inertial-frame matrix linearly, A(eta) = A0 + eta A1 (A1 = the feedback block kappa E). The
number of unstable eigenvalues can change only at an eta where an eigenvalue lies on the imaginary axis:
either A(eta) is singular (real eigenvalue 0, divergence) or two eigenvalues sum to zero (a pair
+-i omega, flutter). Both are generalized eigenvalue problems linear in eta: det(A0 + eta A1) = 0, and
det(M0 + eta M1) = 0 with M = 2 A (.) I the bialternate product (the map X -> A X + X A^T on skew-symmetric
X, eigenvalues lambda_i + lambda_j, i < j; the classical Hopf test of Guckenheimer, Myers & Sturmfels).
Their real eigenvalues (QZ, backward stable) are a finite superset of the boundaries. Between consecutive
candidates the stability is constant, so one eigenvalue evaluation per gap classifies it; each change is
then refined by Brent's method on the growth rate, bracketed by the two gap mid-points, which enclose
exactly that crossing. Spurious candidates (e.g. pairs lambda, -lambda of real eigenvalues) only split a
gap (merged again); no boundary can be missed for want of a grid point.

``stable_eta_intervals_scan`` does the same by a log-spaced eta scan with sign-change and local-extremum
refinement; it is kept as the independent check used by the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from thermoflutter.analysis.stability import eta_critical, inertial_frame_matrix, spinning_growth_rate

__all__ = [
    "BoundarySegment",
    "boundary_points",
    "boundary_segments",
    "crossing_candidates",
    "eta_divergence_branch",
    "eta_flutter_branch",
    "eta_slow_whirl_branch",
    "mu_grid",
    "nonspinning_limits",
    "stable_eta_intervals",
    "stable_eta_intervals_scan",
]


# ------------------------------------------------------------------------------------------ closed forms
def eta_flutter_branch(kappa, zeta, mu):
    """Exact eta of the flutter crossing of the KK / rotating-damping model at s = i omega_f,
    omega_f = sqrt(1 + 2 zeta kappa) (independent of mu):

        eta_f = 4 zeta A B / (kappa (A + B)),   A = kappa^2 + (omega_f - mu)^2,  B = kappa^2 + (omega_f + mu)^2,

    i.e. 1/eta_f = (1/2) (1/eta_-(mu) + 1/eta_+(mu)) with eta_-+ = 2 zeta (kappa^2 + (omega_f -+ mu)^2)/kappa
    the one-mode criterion of each whirl (detuning omega_f -+ mu between the bending whirl and the thermal
    mode carried round by the body). mu = 0 gives eq. (15) exactly; mu = 1 gives ~ 4 zeta kappa. For mu < 1
    the upper end of the stable eta > 0 interval, for mu > 1 the lower end of the stable band."""
    wf = np.sqrt(1.0 + 2.0 * zeta * kappa)
    a = kappa**2 + (wf - mu) ** 2
    b = kappa**2 + (wf + mu) ** 2
    return 4.0 * zeta * a * b / (kappa * (a + b))


def eta_divergence_branch(kappa, zeta, mu):
    """Exact eta of the real-root crossing s = 0 (static divergence in the inertial frame):
    -(kappa^2 + mu^2)(1 + 4 zeta^2 mu^2) / (kappa (kappa - 2 zeta mu^2)); -1 at mu = 0. It is the negative
    boundary for mu below about kappa (Omega tau < 1)."""
    return -(kappa**2 + mu**2) * (1 + 4 * zeta**2 * mu**2) / (kappa * (kappa - 2 * zeta * mu**2))


def eta_slow_whirl_branch(kappa, zeta, mu):
    """Approximate eta of the slow crossing at omega ~ sqrt(mu^2 - kappa^2) (a deflection frozen in the body,
    whirling at Omega): -2 (1 + 2 zeta kappa + kappa^2 - mu^2), residual of p(s, eta) O(kappa^2 mu^2 zeta^2).
    The factor 2: with the KK feedback only the inertial in-plane component of a body-fixed deflection
    drives the heating, half of it on average over a turn. The negative boundary for kappa < mu < ~0.95;
    positive (upper end of the stable band) beyond mu ~ 1."""
    return -2.0 * (1.0 + 2.0 * zeta * kappa + kappa**2 - mu**2)


# --------------------------------------------------------------------------------- crossing candidates
def _sum_map(a: np.ndarray) -> np.ndarray:
    """Matrix of X -> a X + X a^T on the skew-symmetric n x n matrices (basis e_p e_q^T - e_q e_p^T,
    p < q): the bialternate product 2 a (.) I, whose eigenvalues are the sums lambda_i + lambda_j, i < j."""
    n = a.shape[0]
    pairs = [(p, q) for p in range(n) for q in range(p + 1, n)]
    m = np.empty((len(pairs), len(pairs)))
    for col, (p, q) in enumerate(pairs):
        x = np.zeros((n, n))
        x[p, q], x[q, p] = 1.0, -1.0
        y = a @ x + x @ a.T
        m[:, col] = [y[r, s] for r, s in pairs]
    return m


def _real_pencil_eigenvalues(m0: np.ndarray, m1: np.ndarray, imag_tol: float) -> list[float]:
    """Finite, (nearly) real eta with det(m0 + eta m1) = 0 (QZ of the pencil (m0, -m1))."""
    from scipy.linalg import eig

    w = eig(m0, -m1, right=False, homogeneous_eigvals=True)
    alpha, beta = w[0], w[1]
    scale = np.abs(alpha) + np.abs(beta)
    finite = np.abs(beta) > 1e-13 * scale
    eta = alpha[finite] / beta[finite]
    return [float(e.real) for e in eta if abs(e.imag) <= imag_tol * (abs(e.real) + 1e-12)]


def crossing_candidates(kappa, zeta, mu, feedback="KK", damping="rotating", imag_tol=1e-4):
    """All real eta (sorted) at which the inertial-frame system may have an eigenvalue on the imaginary axis:
    A(eta) = A0 + eta A1 is singular (a real eigenvalue 0: divergence) or has two eigenvalues summing to zero
    (a pair +-i omega: flutter), the generalized eigenvalues of the pencils (A0, -A1) and (2 A0 (.) I,
    -2 A1 (.) I) (bialternate product; Guckenheimer, Myers & Sturmfels' test for Hopf points). Backward
    stable (QZ), no polynomial coefficients; a superset of the crossings (pairs lambda, -lambda of real
    eigenvalues too), which costs one eigenvalue evaluation per extra candidate and nothing else."""
    a0 = inertial_frame_matrix(kappa, 0.0, zeta, mu, feedback, damping)
    a1 = inertial_frame_matrix(kappa, 1.0, zeta, mu, feedback, damping) - a0  # exact: eta enters linearly
    cand = _real_pencil_eigenvalues(a0, a1, imag_tol) + _real_pencil_eigenvalues(_sum_map(a0), _sum_map(a1), imag_tol)
    return sorted(cand)


# --------------------------------------------------------------------------------------------- intervals
def _growth(kappa, zeta, mu, feedback, damping):
    return lambda e: spinning_growth_rate(kappa, e, zeta, mu, feedback, damping)


def _mid(a, b):
    """Mid-point of a gap: geometric for gaps of one sign (resolves the decades near 0), else arithmetic."""
    if a > 0 and b > 0:
        return math.sqrt(a * b)
    if a < 0 and b < 0:
        return -math.sqrt(a * b)
    return 0.5 * (a + b)


def _intervals_from_breakpoints(f, breaks, neutral_tol):
    """Classify the gaps between sorted breakpoints (0 and +-eta_max included) by the sign of the growth rate
    at their mid-points, merge equal neighbours, refine each change by brentq between mid-points."""
    mids = [_mid(a, b) for a, b in pairwise(breaks)]
    stable = [f(m) < 0 for m in mids]
    g0 = f(0.0)
    out = []
    i = 0
    n = len(mids)
    while i < n:
        if not stable[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and stable[j + 1] and (breaks[j + 1] != 0.0 or g0 < -neutral_tol):
            j += 1
        lo = breaks[0] if i == 0 else _refine(f, mids[i - 1], mids[i], breaks[i])
        hi = breaks[-1] if j == n - 1 else _refine(f, mids[j], mids[j + 1], breaks[j + 1])
        out.append((lo, hi))
        i = j + 1
    return out


def _refine(f, a, b, guess):
    """The crossing between mid-points a < b of two differently classified gaps (exactly one sign change of
    f in [a, b] when the candidate set is complete); the candidate itself where 0 is the breakpoint."""
    if guess == 0.0:
        return 0.0
    fa, fb = f(a), f(b)
    if fa == 0.0 or fb == 0.0 or (fa > 0) == (fb > 0):
        return guess
    return brentq(f, a, b, xtol=1e-14 * max(abs(a), abs(b), 1e-300), rtol=4 * np.finfo(float).eps, maxiter=200)


def stable_eta_intervals(
    kappa: float,
    zeta: float,
    mu: float,
    eta_max: float = 10.0,
    feedback: str = "KK",
    damping: str = "rotating",
    neutral_tol: float = 1e-12,
    eta_floor: float = 1e-10,
) -> list[tuple[float, float]]:
    """The open eta intervals in (-eta_max, eta_max) on which the spinning two-mode system is asymptotically
    stable (largest Re lambda < 0), sorted. An end equal to +-eta_max means "beyond the searched range"; an
    end 0 means that eta = 0 itself is not asymptotically stable (mu >= 1 with rotating damping), so the
    intervals on both sides are reported separately. Every other end is a stability boundary. Candidates with
    |eta| < eta_floor are taken as 0 (at mu = 1 the whirl is neutral at eta = 0 and rounding puts crossings at
    |eta| ~ 1e-13): structure finer than eta_floor next to eta = 0 is not resolved."""
    f = _growth(kappa, zeta, mu, feedback, damping)
    cand = crossing_candidates(kappa, zeta, mu, feedback, damping)
    breaks = sorted({-eta_max, 0.0, eta_max, *[e for e in cand if eta_floor <= abs(e) < eta_max]})
    return _intervals_from_breakpoints(f, breaks, neutral_tol)


def stable_eta_intervals_scan(
    kappa: float,
    zeta: float,
    mu: float,
    eta_max: float = 10.0,
    eta_min: float = 1e-9,
    per_decade: int = 40,
    feedback: str = "KK",
    damping: str = "rotating",
) -> list[tuple[float, float]]:
    """Independent check of ``stable_eta_intervals``: eta = +-logspace(eta_min, eta_max), sign changes of the
    growth rate refined by brentq; at interior local extrema of a run of one sign a bounded minimization
    looks for a dip of the other sign (narrow windows between two grid points). |eta| < eta_min is not
    resolved (reported as 0)."""
    f = _growth(kappa, zeta, mu, feedback, damping)
    n = round(per_decade * math.log10(eta_max / eta_min)) + 1
    breaks = {-eta_max, 0.0, eta_max}
    for sign in (-1.0, 1.0):
        e = sign * np.logspace(math.log10(eta_min), math.log10(eta_max), n)
        g = np.array([f(x) for x in e])
        for k in range(n - 1):
            if (g[k] < 0) != (g[k + 1] < 0):
                breaks.add(brentq(f, min(e[k], e[k + 1]), max(e[k], e[k + 1]), xtol=1e-15, rtol=1e-13))
        for k in range(1, n - 1):
            s = -1.0 if g[k] > 0 else 1.0  # look for the opposite sign: min of g (unstable run), max (stable)
            if s * g[k] >= s * g[k - 1] and s * g[k] >= s * g[k + 1]:
                lo, hi = sorted((math.log(abs(e[k - 1])), math.log(abs(e[k + 1]))))
                r = minimize_scalar(
                    lambda u, s=s, sign=sign: -s * f(sign * math.exp(u)),
                    bounds=(lo, hi),
                    method="bounded",
                    options={"xatol": 1e-10},
                )
                if (f(sign * math.exp(r.x)) < 0) != (g[k] < 0):
                    x = sign * math.exp(r.x)
                    for a, b in ((e[k - 1], x), (x, e[k + 1])):
                        breaks.add(brentq(f, min(a, b), max(a, b), xtol=1e-15, rtol=1e-13))
    return _intervals_from_breakpoints(f, sorted(breaks), 1e-12)


def boundary_points(intervals, eta_max: float = 10.0) -> list[tuple[float, str]]:
    """The stability boundaries among the ends of ``intervals``, each with its kind: "upper" (stable below,
    unstable above) or "lower"; 0 and +-eta_max are not boundaries."""
    out = []
    for lo, hi in intervals:
        if lo != 0.0 and abs(lo) < eta_max:
            out.append((lo, "lower"))
        if hi != 0.0 and abs(hi) < eta_max:
            out.append((hi, "upper"))
    return out


# ------------------------------------------------------------------------------------------- segments
@dataclass
class BoundarySegment:
    """One continuous piece of a stability boundary: eta(mu) on consecutive grid points, of one kind
    ("upper": stable below it; "lower": stable above it)."""

    kind: str
    mu: list = field(default_factory=list)
    eta: list = field(default_factory=list)


def mu_grid(kappa: float, mu_max: float = 1.5, n: int = 301) -> np.ndarray:
    """mu values for the maps: uniform on [0, mu_max] plus refinement where the boundaries bend sharply:
    around mu = kappa (divergence -> slow-whirl corner of the negative boundary) and around mu = 1."""
    base = np.linspace(0.0, mu_max, n)
    near_kappa = kappa * np.linspace(0.5, 1.5, 41)
    near_one = 1.0 + np.concatenate([-np.logspace(-4, -1, 31), [0.0], np.logspace(-4, -1, 31)])
    g = np.concatenate([base, near_kappa, near_one])
    return np.unique(np.round(g[(g >= 0) & (g <= mu_max)], 12))


def boundary_segments(
    kappa: float,
    zeta: float,
    mu_values,
    eta_max: float = 10.0,
    feedback: str = "KK",
    damping: str = "rotating",
    max_jump: float = 0.5,
) -> tuple[list[BoundarySegment], list[list[tuple[float, float]]]]:
    """All boundary segments over ``mu_values`` (sorted) and the stable intervals at each mu. Points of one
    kind and sign at neighbouring mu are joined when their relative change is below ``max_jump`` (nearest
    first); a point with no partner starts a new segment (islands, branch ends)."""
    mus = np.sort(np.asarray(mu_values, dtype=float))
    intervals = [stable_eta_intervals(kappa, zeta, m, eta_max, feedback, damping) for m in mus]
    segments: list[BoundarySegment] = []
    open_: list[BoundarySegment] = []
    for m, iv in zip(mus, intervals, strict=True):
        pts = boundary_points(iv, eta_max)
        new_open = []
        free = list(range(len(pts)))
        pairs = []
        for s_idx, seg in enumerate(open_):
            for p_idx in free:
                e, kind = pts[p_idx]
                e0 = seg.eta[-1]
                if kind == seg.kind and (e > 0) == (e0 > 0):
                    pairs.append((abs(e - e0) / max(abs(e), abs(e0)), s_idx, p_idx))
        used_s, used_p = set(), set()
        for d, s_idx, p_idx in sorted(pairs):
            if d < max_jump and s_idx not in used_s and p_idx not in used_p:
                seg = open_[s_idx]
                seg.mu.append(float(m))
                seg.eta.append(pts[p_idx][0])
                used_s.add(s_idx)
                used_p.add(p_idx)
                new_open.append(seg)
        for p_idx in free:
            if p_idx not in used_p:
                seg = BoundarySegment(pts[p_idx][1], [float(m)], [pts[p_idx][0]])
                segments.append(seg)
                new_open.append(seg)
        open_ = new_open
    return segments, intervals


def nonspinning_limits(kappa: float, zeta: float) -> tuple[float, float]:
    """mu -> 0 limits of the boundaries: eq. (15) above, static divergence eta = -1 below."""
    return eta_critical(kappa, zeta), -1.0
