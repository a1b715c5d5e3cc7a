"""The in-process FE floor of a coupled HST step (issue 14), shared by the benchmarks: one thermal step + one beam
step (thermal_fe, beam_fe) at beta = 80 deg, 0.1 s, after 20 steps of warm-up; the best of three blocks."""

from __future__ import annotations

import math
import time

import numpy as np


def fe_floor_per_pass(steps: int = 300) -> float:
    """Seconds of one thermal step + one beam step in process (best of three blocks of ``steps``)."""
    from beam_fe import BeamModel, BeamParams
    from thermal_fe import ThermalModel, ThermalParams

    th = ThermalModel(ThermalParams(beta=math.radians(80.0)))
    z = np.full(th.n_stations, 1e-3)
    th.initialize(0.0, z, z)
    beam = BeamModel(BeamParams())
    loads = np.ones(3 * beam.n_stations)
    beam.initialize(0.0, loads)
    for _ in range(20):
        th.step(0.1, z, z)
        beam.step(0.1, loads)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            th.step(0.1, z, z)
        t1 = time.perf_counter()
        for _ in range(steps):
            beam.step(0.1, loads)
        best = min(best, (t1 - t0 + time.perf_counter() - t1) / steps)
    return best
