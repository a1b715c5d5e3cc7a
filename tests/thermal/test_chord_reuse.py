"""The thermal Newton chord is kept across the ulp-level step-size differences of a uniform grid.

A master on the grid t_k = t0 + k h passes t_(k+1) - t_k (cosim_master.timegrid.grid_step), which is h to an
ulp of t. The chord factorization depends on dt only through the rho c h / dt term, so reusing it for a dt
within ``CHORD_DT_RTOL`` changes the Newton contraction rate, never the converged temperatures (the residual
uses the exact dt). Both claims are tested: the factorization count, and the result against a model that
refactorizes for every step.
"""

from __future__ import annotations

import numpy as np

from cosim_master.timegrid import TimeGrid, grid_step
from thermal_fe import ThermalModel, ThermalParams, chord_serves
from thermal_fe import model as thermal_model


def _march(model: ThermalModel, steps: list[float]) -> int:
    """Step the model through ``steps`` (slopes zero); the number of chord factorizations made."""
    count = [0]
    original = model._factorize

    def counting(*args, **kwargs):
        count[0] += 1
        return original(*args, **kwargs)

    model._factorize = counting
    z = np.zeros(model.n_stations)
    for dt in steps:
        model.step(dt, z, z)
    return count[0]


def test_chord_serves_within_the_relative_tolerance_only() -> None:
    assert chord_serves(0.1, 0.1)
    assert chord_serves(0.09999999999999998, 0.1) and chord_serves(0.10000000000000003, 0.1)
    assert chord_serves(0.1, 0.1 + 2.2e-16 * 1e6)  # the grid's deviation after 1e7 steps of 0.1 s
    assert not chord_serves(0.1, 0.1 * (1 + 1e-5))
    assert not chord_serves(0.1, float("nan"))


def test_grid_steps_reuse_the_chord_and_give_the_same_temperatures() -> None:
    """300 steps on the 0.1 s grid from t = 100 s and from t = 1e5 s (where t_(k+1) - t_k takes two or three
    values): the chord is factorized a handful of times, as for 300 steps of exactly 0.1 s, and every step's
    temperatures equal, to the Newton tolerance, those of a model that starts the same step from the same state
    and refactorizes for its exact dt. Why 2 newton_tol: both iterations stop when the last update is below
    newton_tol, which leaves each within c / (1 - c) newton_tol <= newton_tol of the step's solution while the
    contraction c <= 1/2 (the chord is refreshed above 0.2); a trajectory comparison would add these per-step
    differences up instead."""
    for t0 in (100.0, 1e5):
        _check_grid_from(t0)


def _check_grid_from(t0: float) -> None:
    grid = TimeGrid(t0, 0.1)
    steps = [grid_step(grid(k), grid(k + 1)) for k in range(300)]
    assert len(set(steps)) >= 2  # the grid's step sizes do differ by ulps here
    params = ThermalParams(n_x=10, n_phi=16)
    reused = ThermalModel(params)
    reused.initialize(t0, np.zeros(reused.n_stations), np.zeros(reused.n_stations))
    nominal = ThermalModel(params)
    nominal.initialize(t0, np.zeros(nominal.n_stations), np.zeros(nominal.n_stations))
    n_grid = _march(reused, steps)
    n_nominal = _march(nominal, [0.1] * 300)
    assert n_grid == n_nominal, (n_grid, n_nominal)

    exact = ThermalModel(params)
    exact.initialize(t0, np.zeros(exact.n_stations), np.zeros(exact.n_stations))
    saved = thermal_model.CHORD_DT_RTOL
    try:  # a chord for every distinct dt: the behaviour before the tolerance
        thermal_model.CHORD_DT_RTOL = 0.0
        n_exact = _march(exact, steps)
    finally:
        thermal_model.CHORD_DT_RTOL = saved
    assert n_exact > n_grid

    reused = ThermalModel(params)
    reused.initialize(t0, np.zeros(reused.n_stations), np.zeros(reused.n_stations))
    z = np.zeros(reused.n_stations)
    worst = 0.0
    for dt in steps:
        exact.set_state(reused.get_state())
        reused.step(dt, z, z)
        try:
            thermal_model.CHORD_DT_RTOL = 0.0
            exact.step(dt, z, z)
        finally:
            thermal_model.CHORD_DT_RTOL = saved
        worst = max(worst, float(np.max(np.abs(reused.T - exact.T))))
    assert worst <= 2 * params.newton_tol
