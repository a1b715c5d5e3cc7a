"""Exact natural frequencies of an Euler–Bernoulli cantilever with a tip mass, clamped to a rigid hub that turns
freely: the analytic reference of the boom on a free bus (docs/spacecraft.md, docs/theory.md §S7).

The beam w(x), 0 <= x <= L (bending stiffness EI, mass per length m, tip point mass M_t), clamped at the radius r
of a hub of inertia J that turns by theta. Its absolute displacement has w(0) = r theta, w'(0) = theta, and the
boundary terms of the virtual work give

    J theta'' = EI w''(0) - r EI w'''(0)        (the moment and the shear's lever arm on the hub),
    EI w''(L) = 0,  EI w'''(L) = M_t w''(L)_tt  (a point mass at the free end),

the root condition J theta'' = EI w''(0), theta = w'(0) of a hub of zero radius. With w = A cos(b x) + B sin(b x)
+ C cosh(b x) + D sinh(b x), b^4 = m omega^2 / EI, the four conditions are a homogeneous system whose determinant
vanishes at the natural frequencies. J -> infinity gives the clamped-free beam with a tip mass; J -> 0 (r = 0)
the pinned-free one.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


def hub_beam_determinant(b: float, L: float, EI: float, m: float, J: float, tip_mass: float, r: float) -> float:
    """The determinant of the four boundary conditions at the wavenumber ``b`` [1/m] (scaled to order one)."""
    w2 = b**4 * EI / m
    c, s, ch, sh = math.cos(b * L), math.sin(b * L), math.cosh(b * L), math.sinh(b * L)
    e2, e3 = EI * b**2, EI * b**3
    rows = np.array(
        [
            # w(0) - r w'(0) = 0
            [1.0, -r * b, 1.0, -r * b],
            # J omega^2 w'(0) + EI w''(0) - r EI w'''(0) = 0
            [-e2, J * w2 * b + r * e3, e2, J * w2 * b - r * e3],
            # w''(L) = 0
            [-c, -s, ch, sh],
            # EI w'''(L) + M_t omega^2 w(L) = 0
            [
                e3 * s + tip_mass * w2 * c,
                -e3 * c + tip_mass * w2 * s,
                e3 * sh + tip_mass * w2 * ch,
                e3 * ch + tip_mass * w2 * sh,
            ],
        ]
    )
    scale = np.abs(rows).max(axis=1)  # row scaling: the determinant's sign changes are what count
    return float(np.linalg.det(rows / scale[:, None]) / math.cosh(b * L))


def hub_beam_frequencies(
    count: int, L: float, EI: float, m: float, J: float, tip_mass: float = 0.0, r: float = 0.0
) -> list[float]:
    """The lowest ``count`` elastic natural frequencies omega [rad/s] (the rigid rotation, omega = 0, left out),
    bracketed on a fine grid of b L and refined with Brent's method to the double-precision root."""
    for name, value in (("L", L), ("EI", EI), ("m", m), ("J", J)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r} is out of range: must be finite and > 0")
    if not (tip_mass >= 0.0 and r >= 0.0):
        raise ValueError(f"tip_mass = {tip_mass!r} kg and r = {r!r} m must be >= 0")
    grid = np.linspace(1e-3, (count + 2) * math.pi, 400 * (count + 2)) / L
    values = [hub_beam_determinant(b, L, EI, m, J, tip_mass, r) for b in grid]
    roots: list[float] = []
    for k in range(len(grid) - 1):
        if np.sign(values[k]) != np.sign(values[k + 1]):
            b = brentq(hub_beam_determinant, grid[k], grid[k + 1], args=(L, EI, m, J, tip_mass, r), xtol=1e-15)
            roots.append(b**2 * math.sqrt(EI / m))
        if len(roots) == count:
            break
    return roots
