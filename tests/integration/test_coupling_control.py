"""The coupling controls through the FMUs: IQN-ILS on HST, the step cut when the thermal FMU's Newton fails, and
the adaptive macro step, each against an independent run (monolithic, or the same step sequence without failures)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from ssp_run import run_ssp

from cosim_master import CoSimulation, CouplingOptions
from cosim_master.fmpy_component import FmpyComponent
from thermoflutter.app.observers import StepLog
from thermoflutter.app.runner import RunOptions, run
from thermoflutter.io.system import prepare

BETA80 = ["thermal.beta=80deg"]


def _steps(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def _tip_after_steps(dist: Path, sets: list[str], sizes: list[float]) -> float:
    """Co-simulate HST through the FMUs with exactly this sequence of macro steps; the final tip_V (m)."""
    prepared = prepare(dist / "hst_coupled.ssp", sets)
    comps = {n: FmpyComponent(n, prepared.ssp.fmu_path(n)) for n in prepared.system.components}
    try:
        co = CoSimulation(comps, prepared.system.connections, CouplingOptions(order=("thermal", "structure")))
        co.setup(0.0, prepared.parameters)
        for h in sizes:
            co.step(h)
        return float(comps["structure"].get(np.array([comps["structure"].reference("tip_V")]))[0])
    finally:
        for c in comps.values():
            c.terminate()
        prepared.close()


def test_iqn_ils_costs_two_passes_per_step_on_hst(dist: Path, tmp_path: Path) -> None:
    """With the reuse of past steps the quasi-Newton update after the first pass already meets rtol 1e-8:
    2.0 passes per step (plain Gauss–Seidel: ~2.5), and the same solution as plain Gauss–Seidel."""
    log = tmp_path / "steps.csv"
    plain = run_ssp(dist, "hst_coupled.ssp", None, BETA80, stop=30.0, step=0.1, acceleration="none")
    iqn = run_ssp(
        dist, "hst_coupled.ssp", None, BETA80, stop=30.0, step=0.1, acceleration="iqn-ils", observers=[StepLog(log)]
    )
    assert iqn.summary["iterations_per_step"] <= 2.05 < plain.summary["iterations_per_step"]
    v1, v2 = plain["structure.tip_V"], iqn["structure.tip_V"]
    assert np.max(np.abs(v1 - v2)) <= 1e-8 * np.max(np.abs(v1))
    rows = _steps(log)
    assert len(rows) == 300 and max(int(r["qn columns"]) for r in rows) >= 2
    assert all(float(r["final residual [1]"]) <= 1e-8 for r in rows)


def test_step_cut_recovers_from_thermal_newton_failures_and_equals_the_same_steps_without_failures(
    dist: Path, tmp_path: Path
) -> None:
    """thermal.max_newton = 2 makes the thermal FMU reject 20 s steps (Newton does not converge in two
    iterations; fmi2Discard). Without --step-cut the run stops with the FMU's message; with it every macro step
    is covered by sub-steps h/2, h/5, ... and the result equals a run that takes the same sub-steps with the
    default Newton limit (to the coupling tolerance)."""
    sets = BETA80 + ["thermal.max_newton=2"]
    prepared = prepare(dist / "hst_coupled.ssp", sets)
    try:
        failed = run(prepared, RunOptions(stop=60.0, step=20.0, progress=False))
    finally:
        prepared.close()
    assert not failed.ok and "'thermal' rejected the step" in failed.error and "Newton" in failed.error
    log = tmp_path / "cut_steps.csv"
    s = run_ssp(dist, "hst_coupled.ssp", None, sets, stop=60.0, step=20.0, step_cut=True, observers=[StepLog(log)])
    rows = _steps(log)
    assert s.summary["rejected_attempts"] >= 3 and len(rows) == 3
    sizes = [float(x) for r in rows for x in (r["substep sizes [s]"].split() or [r["h [s]"]])]
    assert abs(sum(sizes) - 60.0) < 1e-9 and len(sizes) > 3
    tip = s["structure.tip_V"][-1]
    ref = _tip_after_steps(dist, BETA80, sizes)
    assert abs(tip - ref) <= 1e-8 * abs(ref)


def test_adaptive_doubling_grows_the_step_and_tracks_the_fixed_step_solution(dist: Path, tmp_path: Path) -> None:
    """Step doubling at error_rtol 1e-2 from h = 0.1 s over 150 s (damped, zeta = 2 %): the step grows past
    10 s as the thermal transient slows, every accepted step meets the tolerance, far fewer steps than the
    fixed 0.1 s run, and the tip history stays within 6 % of that run's peak (measured 4.1 %; the local
    tolerance bounds the error per step, not globally)."""
    sets = BETA80 + ["structure.zeta=0.02"]
    fixed = run_ssp(dist, "hst_coupled.ssp", None, sets, stop=150.0, step=0.1)
    log = tmp_path / "ad_steps.csv"
    s = run_ssp(
        dist,
        "hst_coupled.ssp",
        None,
        sets,
        stop=150.0,
        step=0.1,
        adaptive=True,
        error_rtol=1e-2,
        observers=[StepLog(log)],
    )
    rows = _steps(log)
    hs = np.array([float(r["h [s]"]) for r in rows])
    assert abs(float(rows[-1]["time [s]"]) - 150.0) < 1e-9
    assert hs.max() > 10.0 and s.summary["macro_steps"] < 100
    assert all(float(r["error estimate [1]"]) <= 1.0 for r in rows)
    t_a, v_a = s.time, s["structure.tip_V"]
    t_f, v_f = fixed.time, fixed["structure.tip_V"]
    assert np.max(np.abs(v_a - np.interp(t_a, t_f, v_f))) <= 0.06 * np.max(np.abs(v_f))


def test_strong_coupling_case_plain_gauss_seidel_stalls_aitken_and_iqn_ils_converge(dist: Path, tmp_path: Path) -> None:
    """dist/strong_coupling.ssp (k = 0.5 W/(m K), alpha_T = 3e-4 1/K, L = 20 m, beta = 89 deg, zeta = 5 %) at
    50 s macro steps: plain Gauss–Seidel stalls - no convergence within the default 50 passes (it needs ~73:
    the slope feedback is causal along the boom, so it converges superlinearly in the end, like Picard
    iteration) - while Aitken (~23) and IQN-ILS (~7) converge. All three reproduce the monolithic solution to
    1e-7 of the peak tip deflection (measured 2.5e-8 to 4.5e-8: the rtol 1e-8 test is on the fixed-point
    residual r, and the error |x - x*| <= |(I - J)^-1| |r| is amplified where the interface map J is
    strong)."""
    v_ref = run_ssp(dist, "strong_coupling.ssp", None, [], stop=150.0, step=50.0, coupling="monolithic")[
        "structure.tip_V"
    ]
    assert np.max(np.abs(v_ref)) > 0.3
    prepared = prepare(dist / "strong_coupling.ssp", [])
    try:
        stalled = run(
            prepared, RunOptions(stop=50.0, step=50.0, progress=False, settings=CouplingOptions(acceleration="none"))
        )
    finally:
        prepared.close()
    assert not stalled.ok and "did not converge" in stalled.error and "50 iterations" in stalled.error
    passes = {}
    for acc, max_iterations in (("none", 150), ("aitken", 50), ("iqn-ils", 50)):
        s = run_ssp(
            dist,
            "strong_coupling.ssp",
            None,
            [],
            stop=150.0,
            step=50.0,
            acceleration=acc,
            max_iterations=max_iterations,
        )
        passes[acc] = s.summary["iterations_per_step"]
        v = s["structure.tip_V"]
        assert np.max(np.abs(v - v_ref)) <= 1e-7 * np.max(np.abs(v_ref)), acc
    assert passes["none"] > 50 and passes["aitken"] <= 30 and passes["iqn-ils"] <= 10


def test_step_doubling_takes_the_integrator_order_from_the_fmus(dist: Path) -> None:
    """Crank–Nicolson + Newmark: second order; backward Euler in the thermal FMU (theta = 1): first order, so
    the Richardson estimate |y_h - y_h/2| / (2^p - 1) is not a third of the error it should be."""
    from thermoflutter.app.runner import integrator_order

    for sets, order in (([], 2), (["thermal.theta=1"], 1)):
        prepared = prepare(dist / "hst_coupled.ssp", sets)
        try:
            assert integrator_order(prepared) == order
            assert RunOptions(stop=1.0, step=0.1, integrator_order=order).coupling_options().integrator_order == order
        finally:
            prepared.close()
