"""Benchmark: microseconds per time step of the in-process FE models at three mesh sizes.

    python benchmarks/bench_fe_steps.py [--steps 400] [--repeat 3]

Thermal (``ThermalModel.step``, HST case beta = 80 deg, 0.1 s steps, slopes varying from step to step as in
the coupled run) on n_x x n_phi = 15 x 12, 30 x 24, 60 x 48; structural (``BeamModel.step``, 0.1 s steps under
thermal loads) on n_el = 15, 30, 60, undamped (the HST case), damped (zeta = 0.01) and spinning
(Omega = 0.5 rad/s). Besides the plain step it times one co-simulation *pass* as the FMU doStep path runs
it: restore the saved state, step, read the outputs. Reports the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from beam_fe import BeamModel, BeamParams
from thermal_fe import ThermalModel, ThermalParams

MESHES = ((15, 12), (30, 24), (60, 48))


def _best(fn: Callable[[], None], n: int, repeat: int) -> float:
    """Best mean wall time of ``fn`` over ``repeat`` runs of ``n`` calls (microseconds per call)."""
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t) / n)
    return best * 1e6


def thermal_times(n_x: int, n_phi: int, steps: int, repeat: int) -> tuple[float, float]:
    """(plain step, rollback pass) in microseconds for the thermal model."""
    th = ThermalModel(ThermalParams(beta=np.radians(80.0), n_x=n_x, n_phi=n_phi))
    ns = th.n_stations
    x = np.linspace(0.0, 1.0, ns)
    th.initialize(0.0, np.zeros(ns), np.zeros(ns))
    k = [0]

    def slopes() -> np.ndarray:
        k[0] += 1
        return -1e-3 * x * (1.0 + 1e-3 * np.sin(0.1 * k[0]))

    for _ in range(20):  # warm-up: factorization, caches
        th.step(0.1, slopes(), 0.0 * x)

    def plain() -> None:
        th.step(0.1, slopes(), 0.0 * x)

    t_step = _best(plain, steps, repeat)
    state = th.get_state()

    def rollback_pass() -> None:
        th.set_state(state)
        th.step(0.1, slopes(), 0.0 * x)
        th.outputs()

    t_pass = _best(rollback_pass, steps, repeat)
    return t_step, t_pass


def beam_times(n_el: int, steps: int, repeat: int, **kw: float) -> tuple[float, float]:
    """(plain step, rollback pass) in microseconds for the beam model."""
    bm = BeamModel(BeamParams(n_el=n_el, **kw))
    ns = bm.n_stations
    rng = np.random.default_rng(1)
    loads = np.concatenate([np.zeros(ns), rng.normal(2.0, 0.1, ns), rng.normal(0.0, 0.1, ns)])
    bm.initialize(0.0, loads)
    for _ in range(5):
        bm.step(0.1, loads)

    def plain() -> None:
        bm.step(0.1, loads)

    t_step = _best(plain, steps, repeat)
    state = bm.get_state()

    def rollback_pass() -> None:
        bm.set_state(state)
        bm.step(0.1, loads)
        bm.outputs()

    t_pass = _best(rollback_pass, steps, repeat)
    return t_step, t_pass


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"{'model':<34}{'mesh':>10}{'step [us]':>12}{'pass [us]':>12}")
    for n_x, n_phi in MESHES:
        s, p = thermal_times(n_x, n_phi, args.steps, args.repeat)
        print(f"{'thermal (beta = 80 deg)':<34}{f'{n_x}x{n_phi}':>10}{s:>12.1f}{p:>12.1f}")
    cases = (
        ("structure (undamped)", {}),
        ("structure (zeta = 0.01)", {"zeta": 0.01}),
        ("structure (Omega = 0.5, zeta 0.01)", {"Omega": 0.5, "zeta": 0.01}),
    )
    for name, kw in cases:
        for n_el, _ in MESHES:
            s, p = beam_times(n_el, args.steps, args.repeat, **kw)
            print(f"{name:<34}{n_el:>10}{s:>12.1f}{p:>12.1f}")


if __name__ == "__main__":
    main()
