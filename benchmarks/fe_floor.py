"""The in-process FE floor of a coupled HST step (issue 14), shared by the benchmarks: one thermal step + one beam
step (thermal_fe, beam_fe) at beta = 80 deg, 0.1 s, after 20 steps of warm-up; the best of three blocks."""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from beam_fe import BeamModel
    from thermal_fe import ThermalModel


def floor_models() -> tuple[ThermalModel, np.ndarray, BeamModel, np.ndarray]:
    """The floor's models after 20 steps of warm-up: (thermal model, its slope input, beam model, its loads)."""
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
    return th, z, beam, loads


def fe_floor_per_pass(steps: int = 300) -> float:
    """Seconds of one thermal step + one beam step in process (best of three blocks of ``steps``)."""
    th, z, beam, loads = floor_models()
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


def coupled_in_process_per_step(steps: int = 300) -> float:
    """Seconds per macro step of two-pass Gauss–Seidel done in process with nothing between the models: the least
    any co-simulation of the same passes must do. Per step: save both states; pass 1: thermal step at the slopes
    of the last step, its station loads, beam step under them, its slopes; restore both; pass 2 the same at the
    slopes of pass 1 (no acceleration, no convergence test, no FMI, no CSV). Best of three blocks of ``steps``."""
    from beam_fe import BeamModel, BeamParams
    from thermal_fe import ThermalModel, ThermalParams
    from thermal_fe.model import STATION_OUTPUTS

    th = ThermalModel(ThermalParams(beta=math.radians(80.0)))
    ns = th.n_stations
    out = {name: np.empty(th.n_phi if name == "T_ring" else ns) for name in STATION_OUTPUTS}
    slope_v = slope_w = np.zeros(ns)
    th.initialize(0.0, slope_v, slope_w)
    beam = BeamModel(BeamParams())
    loads = np.zeros(3 * ns)
    beam.initialize(0.0, loads)

    def one_step(h: float = 0.1) -> None:
        nonlocal slope_v, slope_w
        saved_th, saved_beam = th.get_state(), beam.get_state()
        sv, sw = slope_v, slope_w
        for k in (1, 2):
            if k == 2:  # as the FMUs put back a state they took (set_own_state)
                th.set_own_state(saved_th)
                beam.set_own_state(saved_beam)
            th.step(h, sv, sw)
            th.station_outputs(out)
            beam.step(h, np.concatenate([out["N_T"], out["M_T_V"], out["M_T_W"]]))
            slopes = beam.outputs()
            sv, sw = slopes["slope_V"], slopes["slope_W"]
        slope_v, slope_w = sv, sw

    for _ in range(20):
        one_step()
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            one_step()
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def fe_steps_inside_cosim(ssp: str, stop: float = 30.0, warm_up: int = 20) -> tuple[float, float]:
    """Seconds of one thermal step + one beam step inside an in-process HST co-simulation (beta = 80 deg, 0.1 s,
    results CSV to a temporary file), after ``warm_up`` macro steps as the floor's, and the run's passes per
    step. ``ThermalModel.step`` and ``BeamModel.step`` are timed by a wrapper around the class methods, which the
    FMUs' facades call in this process (the call count is checked: one of each per pass). This is what the
    floor's same calls (:func:`fe_floor_per_pass`) cost between the layers of a co-simulation; the wrapper adds
    two clock reads per call (< 0.1 %)."""
    import tempfile
    from pathlib import Path

    from beam_fe import BeamModel
    from thermal_fe import ThermalModel
    from thermoflutter import simulate
    from thermoflutter.app.observers import CsvWriter

    spent = [0.0]
    calls = [0]
    skip = 2 * 2 * warm_up  # two passes per step, two models per pass
    originals = {cls: cls.step for cls in (ThermalModel, BeamModel)}

    def timed(step):  # noqa: ANN001, ANN202 - a method wrapper
        def wrapper(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
            t0 = time.perf_counter()
            try:
                return step(self, *args, **kwargs)
            finally:
                calls[0] += 1
                if calls[0] > skip:
                    spent[0] += time.perf_counter() - t0

        return wrapper

    try:
        for cls, step in originals.items():
            cls.step = timed(step)
        with tempfile.TemporaryDirectory() as tmp:
            csv = CsvWriter(Path(tmp) / "run.csv")
            r = simulate(ssp, stop, 0.1, parameters={"thermal.beta": "80deg"}, observers=[csv])
    finally:
        for cls, step in originals.items():
            cls.step = step
    passes = r.summary["iterations_total"]
    if calls[0] != 2 * passes or calls[0] <= skip:
        raise RuntimeError(f"{calls[0]} FE steps timed for {passes} passes: the FMUs do not call these classes")
    return spent[0] / ((calls[0] - skip) / 2), passes / r.summary["macro_steps"]
