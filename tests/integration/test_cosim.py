"""Co-simulation through the FMUs against the monolithic Newton–Newmark reference, the uncoupled FMU's
iteration behaviour, explicit schemes, and libcosim (a third-party fixed-step master)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from ssp_run import run_ssp

from cosim_master import CouplingOptions
from thermoflutter import SimulationResult
from thermoflutter.app.observers import CsvWriter, IterationLog
from thermoflutter.app.runner import RunOptions, run
from thermoflutter.io.system import prepare

BETA80 = ["thermal.beta=80deg"]


def _tip(result: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    return result.time, result["structure.tip_V"]


def _run(dist: Path, ssp: str, out: Path | None = None, sets=BETA80, **kw) -> SimulationResult:
    return run_ssp(dist, ssp, out, sets, **kw)


@pytest.fixture(scope="module")
def monolithic_200(dist: Path) -> SimulationResult:
    return _run(dist, "hst_coupled.ssp", stop=200.0, step=0.1, coupling="monolithic")


def test_gauss_seidel_cosimulation_equals_monolithic(dist: Path, monolithic_200: SimulationResult) -> None:
    """The central promise (co-simulation = monolithic): 200 s of the coupled HST case at beta = 80 deg; the converged
    co-simulated tip deflection equals the monolithic one to 1e-8 of its peak (measured: ~5e-12)."""
    s = _run(dist, "hst_coupled.ssp", stop=200.0, step=0.1, rtol=1e-10)
    t1, v1 = _tip(s)
    t2, v2 = _tip(monolithic_200)
    assert np.array_equal(t1, t2)
    peak = np.max(np.abs(v2))
    assert peak > 0.02  # beta = 80 deg: ~4.8 cm
    assert np.max(np.abs(v1 - v2)) / peak <= 1e-8
    assert s.summary["iterations_per_step"] <= 4.0


def test_explicit_schemes_are_first_order_lagged_not_equal(dist: Path, monolithic_200: SimulationResult) -> None:
    """Explicit (one-pass) coupling is a different, lagged scheme: close to but not equal to the monolithic
    solution at h = 0.1 s (the lag is 0.1 s against tau ~ 24 s)."""
    t2, v2 = _tip(monolithic_200)
    peak = np.max(np.abs(v2))
    for coupling in ("gauss-seidel", "jacobi"):
        s = _run(dist, "hst_coupled.ssp", stop=50.0, step=0.1, coupling=coupling, explicit=True)
        assert s.summary["iterations_total"] == 500
        t1, v1 = _tip(s)
        rel = np.max(np.abs(v1 - v2[: len(v1)])) / peak
        assert 1e-7 < rel < 0.05, (coupling, rel)


def test_uncoupled_fmu_converges_at_the_first_check_every_step(dist: Path, tmp_path: Path) -> None:
    log = tmp_path / "it.csv"
    s = _run(dist, "hst_uncoupled.ssp", stop=20.0, step=0.1, rtol=1e-11, observers=[IterationLog(log)]).summary
    assert s["iterations_total"] == 2 * s["macro_steps"] and s["iterations_max"] == 2
    with open(log) as f:
        rows = [r for r in csv.DictReader(f) if r["iteration"] == "2"]
    assert len(rows) == 200
    res_cols = [c for c in rows[0] if c.startswith("residual")]
    assert all(float(r[c]) == 0.0 for r in rows for c in res_cols)


LIBCOSIM_SCRIPT = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
dec = lambda b: b.decode() if isinstance(b, bytes) else b
ex = CosimExecution.from_ssp_file(ssp_path=sys.argv[1], step_size=int(0.1e9))
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
idx = {dec(s.name): s.index for s in ex.slave_infos()}["structure"]
vr = next(v.reference for v in ex.slave_variables(idx) if dec(v.name) == "tip_V")
for T in (20, 40, 60):
    ex.simulate_until(int(T * 1e9))
    print("TIP", T, repr(obs.last_real_values(idx, [vr])[0]))
"""


def _libcosim_beside_our_jacobi(dist: Path, tmp_path: Path, ssp: str, script: str) -> tuple[SimulationResult, str]:
    """Our explicit Jacobi run of ``ssp`` over 60 s and the stdout of libcosim running ``script`` on it, both with
    one BLAS thread; libcosim in its own process (it cannot share one with FMUs that fmpy has already loaded),
    which must exit 0."""
    import os
    import subprocess
    import sys

    from threadpoolctl import threadpool_limits

    pytest.importorskip("libcosimpy")
    with threadpool_limits(limits=1):
        jacobi = _run(dist, ssp, sets=[], stop=60.0, step=0.1, coupling="jacobi", explicit=True)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    proc = subprocess.run(
        [sys.executable, "-c", script, str(dist / ssp)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return jacobi, proc.stdout


def test_libcosim_fixed_step_matches_our_explicit_jacobi(dist: Path, tmp_path: Path) -> None:
    """libcosim (OSP) runs the same .ssp with its fixed-step (Jacobi) master; our explicit Jacobi run with the
    same step gives the same tip deflection **bit for bit** at 20, 40 and 60 s, and the libcosim process exits 0.

    Why equality: both masters make the same FMI calls with the same doubles. The grid points are libcosim's
    (nanosecond count / 1e9 = the correctly rounded t0 + k h) and the step sizes are the differences of the
    grid points in both (cosim_master.timegrid.grid_step; libcosim's to_double_duration); the FMUs are the same
    deterministic code on the same numpy/scipy, both sides with one BLAS thread. Any difference means a
    different call sequence. (With the nominal h on every step instead, the flutter growth amplified the
    ulp-level step-size differences to 7e-11 of the peak over 300 s.)"""
    jacobi, stdout = _libcosim_beside_our_jacobi(dist, tmp_path, "hst_coupled.ssp", LIBCOSIM_SCRIPT)
    theirs = {int(x.split()[1]): float(x.split()[2]) for x in stdout.splitlines() if x.startswith("TIP")}
    assert sorted(theirs) == [20, 40, 60], stdout[-2000:]
    t, v = _tip(jacobi)
    assert abs(v[-1]) > 1e-3
    ours = {T: v[int(np.flatnonzero(t == T)[0])] for T in theirs}
    assert ours == theirs


SPACECRAFT_LIBCOSIM_SCRIPT = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
dec = lambda b: b.decode() if isinstance(b, bytes) else b
ex = CosimExecution.from_ssp_file(ssp_path=sys.argv[1], step_size=int(0.1e9))
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
index = {dec(s.name): s.index for s in ex.slave_infos()}
refs = {}
for comp, var in (("structure", "tip_V"), ("structure", "root_moment_V"), ("bus", "attitude_V")):
    refs[(comp, var)] = next(v.reference for v in ex.slave_variables(index[comp]) if dec(v.name) == var)
for T in (20, 40, 60):
    ex.simulate_until(int(T * 1e9))
    for (comp, var), vr in refs.items():
        print("VAL", T, comp, var, repr(obs.last_real_values(index[comp], [vr])[0]))
"""


def test_libcosim_runs_the_spacecraft_system_like_our_explicit_jacobi(dist: Path, tmp_path: Path) -> None:
    """The three-FMU spacecraft (dist/hst_spacecraft.ssp: thermal, structure, bus) in libcosim's fixed-step master:
    explicit Jacobi, stable for the HST bus (J / I_boom = 1170 against the threshold of ~12; docs/spacecraft.md),
    and bit for bit our explicit Jacobi's tip deflection, root moment and bus attitude at 20, 40 and 60 s (the
    same FMI calls with the same doubles, as for the boom system above)."""
    jacobi, stdout = _libcosim_beside_our_jacobi(dist, tmp_path, "hst_spacecraft.ssp", SPACECRAFT_LIBCOSIM_SCRIPT)
    theirs = {
        (int(x.split()[1]), x.split()[2], x.split()[3]): float(x.split()[4])
        for x in stdout.splitlines()
        if x.startswith("VAL")
    }
    assert len(theirs) == 9, stdout[-2000:]
    t = jacobi.time
    ours = {(T, c, v): jacobi[f"{c}.{v}"][int(np.flatnonzero(t == T)[0])] for (T, c, v) in theirs}
    assert abs(ours[(60, "bus", "attitude_V")]) > 1e-9  # the bus does turn
    assert ours == theirs


@pytest.mark.parametrize(
    "kw",
    [
        {"order": ("structure", "thermal")},
        {"coupling": "jacobi"},
        {"acceleration": "aitken"},
        {"acceleration": "constant", "relaxation": 0.7},
        {"acceleration": "iqn-ils"},
    ],
)
def test_reversed_order_and_iterative_jacobi_also_reproduce_monolithic(
    dist: Path, monolithic_200: SimulationResult, kw: dict
) -> None:
    _, v1 = _tip(_run(dist, "hst_coupled.ssp", stop=30.0, step=0.1, rtol=1e-10, **kw))
    _, v2 = _tip(monolithic_200)
    assert np.max(np.abs(v1 - v2[: len(v1)])) / np.max(np.abs(v2)) <= 1e-8


def test_spinning_cosimulation_equals_monolithic(dist: Path, tmp_path: Path) -> None:
    """A spinning HST boom (Omega = 0.3 rad/s in both FMUs through --set Omega=..., beta = 80 deg,
    60 s): the structure works in the body frame and outputs inertial slopes (beam_fe.spin.body_to_inertial),
    the thermal loads act in the body frame; co-simulation = monolithic to 1e-8 of the peak."""
    sets = ["Omega=0.3", "thermal.beta=80deg"]
    _, v1 = _tip(_run(dist, "hst_coupled.ssp", sets=sets, stop=60.0, step=0.1, rtol=1e-10))
    _, v2 = _tip(_run(dist, "hst_coupled.ssp", sets=sets, stop=60.0, step=0.1, coupling="monolithic"))
    peak = np.max(np.abs(v2))
    assert peak > 1e-3
    assert np.max(np.abs(v1 - v2)) / peak <= 1e-8


@pytest.mark.parametrize(
    "sets, culprit",
    [
        (["structure.Omega=0.5"], "same in every component"),
        (["Omega=100"], "too coarse"),
        (["Omega=nan"], "Omega"),
    ],
)
def test_bad_spin_input_is_refused_before_work(dist: Path, tmp_path: Path, sets: list[str], culprit: str) -> None:
    from thermoflutter.io.system import InputError

    with pytest.raises(InputError, match=culprit):
        p = prepare(dist / "hst_coupled.ssp", sets)
        try:
            run(p, RunOptions(stop=1.0, step=0.1, progress=False), [CsvWriter(tmp_path / "x.csv")])
        finally:
            p.close()
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("kw", [{"coupling": "jacobi", "explicit": True}, {"coupling": "monolithic"}])
def test_the_output_times_are_the_grid_points_from_the_step_count(dist: Path, tmp_path: Path, kw: dict) -> None:
    """The time column is t_k = start + k step from the count, correctly rounded (0.3, not the accumulated
    0.30000000000000004; 30.0 at the end, not 30.000000000000156), and a stop time off the grid ends there."""
    from fractions import Fraction

    out = tmp_path / "grid.csv"
    s = _run(dist, "hst_coupled.ssp", out, sets=[], stop=30.0, step=0.1, **kw)
    t, _ = _tip(s)
    assert t.tolist() == [float(Fraction(k, 10)) for k in range(301)]
    assert s.summary["reached_time_s"] == 30.0 and s.summary["macro_steps"] == 300
    # the CSV's time column is the same grid (repr: read back exactly)
    assert [float(line.split(",")[0]) for line in out.read_text().splitlines()[1:]] == t.tolist()
    s = _run(dist, "hst_coupled.ssp", sets=[], start=1.0, stop=1.35, step=0.1, **kw)
    t, _ = _tip(s)
    assert t.tolist() == [1.0, 1.1, 1.2, 1.3, 1.35] and s.summary["macro_steps"] == 4


def test_run_leaves_the_caller_s_options_unchanged(dist: Path, tmp_path: Path) -> None:
    """An adaptive run on a spinning boom derives its step limit (the spin resolution) and the integrators'
    order; both go into the run's own copy. The caller's RunOptions are the same object, equal to what they were,
    and a second run with them gives the same result."""
    import copy

    prepared = prepare(dist / "hst_coupled.ssp", ["Omega=0.3", "thermal.beta=80deg"])
    try:
        opts = RunOptions(stop=20.0, step=0.1, progress=False, settings=CouplingOptions(adaptive=True))
        before = copy.deepcopy(opts)
        first = run(prepared, opts, [CsvWriter(tmp_path / "a.csv")])
        assert first.ok, first.summary.get("message")
        assert opts == before and opts.settings.max_step is None and opts.integrator_order is None
        second = run(prepared, opts, [CsvWriter(tmp_path / "b.csv")])
        assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
        assert second.summary["macro_steps"] == first.summary["macro_steps"]
    finally:
        prepared.close()
