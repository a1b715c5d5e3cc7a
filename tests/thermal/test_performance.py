"""Warm per-step cost of the default mesh (n_x = 30, n_phi = 24, 744 unknowns) at dt = 0.1 s.

Brief target: about <= 0.3 ms per step.  Asserted loosely (5 ms) so that a loaded CI machine does not fail;
the measured value is printed (pytest -s) for the report.
"""

import time

import numpy as np
import pytest

from thermal_fe import ThermalModel, ThermalParams


@pytest.mark.slow
def test_step_time_default_mesh():
    m = ThermalModel(ThermalParams())
    z = np.zeros(m.n_stations)
    for _ in range(50):
        m.step(0.1, z, z)
    best = np.inf
    iters = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(200):
            iters.append(m.step(0.1, z, z))
        best = min(best, (time.perf_counter() - t0) / 200)
    print(f"\nthermal step (744 dof, dt = 0.1 s): {best * 1e3:.3f} ms, iterations {np.bincount(iters)}")
    assert best < 5e-3
    assert max(iters) <= 4
