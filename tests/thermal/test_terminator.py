"""Exact lit-half load vector g_j(t) = int N_j max(cos(phi + Omega t), 0) R dphi (brief: terminator)."""

import numpy as np
import pytest
from scipy.integrate import quad

from thermal_fe.fem1d import first_harmonic_weights, lit_load_vector


def _hat(j, n, phi):
    d = 2 * np.pi / n
    u = np.mod(phi - j * d + np.pi, 2 * np.pi) - np.pi
    return np.maximum(1.0 - np.abs(u) / d, 0.0)


def _g_quad(n, R, shift):
    """Reference: adaptive quadrature per element with the kink points as breakpoints."""
    d = 2 * np.pi / n
    g = np.zeros(n)
    kinks = [np.mod(0.5 * np.pi - shift, 2 * np.pi), np.mod(-0.5 * np.pi - shift, 2 * np.pi)]
    for j in range(n):
        for e in (j - 1, j):
            a, b = e * d, (e + 1) * d
            pts = [a] + sorted(k + m * 2 * np.pi for k in kinks for m in (-1, 0, 1) if a < k + m * 2 * np.pi < b) + [b]
            for lo, hi in zip(pts[:-1], pts[1:], strict=True):
                val, _ = quad(
                    lambda p, j=j: _hat(j, n, p) * max(np.cos(p + shift), 0.0) * R,
                    lo,
                    hi,
                    epsabs=1e-15,
                    epsrel=1e-14,
                    limit=200,
                )
                g[j] += val
    return g


@pytest.mark.parametrize("n", [8, 12, 24])
@pytest.mark.parametrize("shift", [0.0, 0.1234, np.pi / 4, -2.0, 1e3 * 0.0421 + 0.37])
def test_g_exact_vs_quadrature(n, shift):
    R = 1.092e-2
    g = lit_load_vector(n, R, shift)
    gq = _g_quad(n, R, shift)
    # reference: scipy.integrate.quad with breakpoints at the terminator; brief tolerance 1e-12 (relative
    # to R)
    assert np.max(np.abs(g - gq)) <= 1e-12 * R


@pytest.mark.parametrize("shift", [0.0, 0.3, 2.9, -1.1])
def test_g_total_is_projected_width(shift):
    # sum_j N_j = 1 => sum g = int max(cos, 0) R dphi = 2 R exactly (lit-half mean 1/pi, docs/theory.md §T1)
    R = 0.5
    assert np.sum(lit_load_vector(24, R, shift)) == pytest.approx(2 * R, rel=1e-14)


def test_first_harmonic_of_lit_half_factor():
    # docs/theory.md §T1: max(cos phi, 0) = 1/pi + 1/2 cos phi + 2/(3 pi) cos 2 phi + ...
    # sum_j g_j cos(phi_j) / (pi R) = (1/pi) int I_h[cos] max(cos, 0) dphi -> 1/2 with O(d^2) error
    errs = []
    for n in (8, 16, 32, 64):
        phi = 2 * np.pi * np.arange(n) / n
        a1 = lit_load_vector(n, 1.0, 0.0) @ np.cos(phi) / np.pi
        errs.append(abs(a1 - 0.5))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), orders
    assert errs[-1] <= (2 * np.pi / 64) ** 2 / 20  # leading error ~ d^2/24 (observed)
    # the trapezoidal harmonic weights reproduce the amplitude of a sampled cosine exactly
    _, wc, _ = first_harmonic_weights(64)
    phi = 2 * np.pi * np.arange(64) / 64
    assert wc @ np.cos(phi) / np.pi == pytest.approx(1.0, abs=1e-13)
