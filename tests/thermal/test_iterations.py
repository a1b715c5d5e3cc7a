"""Iteration-count regression of the reused-factorization (chord) Newton: the radiation tangent is ~6 % of
the conductance and C/dt dominates at dt = 0.1 s, so a factorization reused across steps converges in at
most 3 iterations with the contraction-based stop (timing lives in benchmarks/, not in tests)."""

from __future__ import annotations

import math

import numpy as np

from thermal_fe import ThermalModel, ThermalParams


def test_chord_newton_iterations_per_step_default_mesh() -> None:
    m = ThermalModel(ThermalParams(beta=math.radians(80)))
    z = np.zeros(m.n_stations)
    m.initialize(0.0, z, z)
    iters = [m.step(0.1, z + 1e-3 * k, z) for k in range(400)]
    assert max(iters[1:]) <= 3
    assert np.mean(iters) <= 2.5
