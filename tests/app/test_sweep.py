"""``thermoflutter sweep`` on a local Dask cluster: every grid point evaluated in a worker process, a failing
point reported without losing the others, results in a CSV, a map PNG."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest


def test_criterion_sweep_with_a_failing_point(dist: Path, tmp_path: Path) -> None:
    out, png = tmp_path / "s.csv", tmp_path / "s.png"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "thermoflutter.app.cli",
            "sweep",
            str(dist / "hst_coupled.ssp"),
            "--grid",
            "thermal.beta=50deg:90deg:3",
            "--grid",
            "structure.zeta=1e-4,1e-3",
            "--out",
            str(out),
            "--plot",
            str(png),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads(p.stdout)
    assert s["points"] == 6 and s["failed"] == 2
    # beta = 90 deg is a valid parameter value, but the sun grazes the boom: no steady state to linearize about
    assert all("the sun grazes the boom" in f["status"] for f in s["failures"])
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 6 and sorted(int(r["point"]) for r in rows) == [1, 2, 3, 4, 5, 6]  # the grid order
    first = next(r for r in rows if r["point"] == "1")
    assert (first["thermal.beta"], first["structure.zeta"]) == ("50.0deg", "1e-4")
    ok = [r for r in rows if r["status"] == "ok"]
    # zeta = 1e-4 flutters at both angles, 1e-3 is stable (eq. (15); the full model agrees in sign)
    for r in ok:
        # the grid as given ("40.0deg") beside its SI value with its unit (the conversion: a few roundings)
        beta_deg = float(r["thermal.beta"].removesuffix("deg"))
        assert float(r["thermal.beta [rad]"]) == pytest.approx(math.radians(beta_deg), rel=1e-14)
        assert float(r["structure.zeta [1]"]) == float(r["structure.zeta"])
        unstable = float(r["structure.zeta"]) < 5e-4
        assert (r["stable"] == "False") == unstable
        assert (float(r["growth_rate_1_s"]) > 0) == unstable
        assert r["verdict"] == r["full_model_verdict"] == ("unstable" if unstable else "stable")
    assert png.stat().st_size > 1000


def test_grid_values_given_with_units_are_also_written_in_si(dist: Path, tmp_path: Path) -> None:
    """--grid thermal.beta=80deg,40deg echoes "80deg" and writes thermal.beta [rad] = 1.396...; a key without a
    component (Omega, in both FMUs) is read from the first that has it, in its unit."""
    from thermoflutter.app.sweep import run_sweep

    out = tmp_path / "s.csv"
    s = run_sweep(
        str(dist / "hst_coupled.ssp"), ["thermal.beta=80deg,40deg", "Omega=0"], [], "criterion", out, workers=0
    )
    assert s["failed"] == 0
    rows = list(csv.DictReader(open(out)))
    assert [r["thermal.beta"] for r in rows] == ["80deg", "40deg"]
    beta_rad = [float(r["thermal.beta [rad]"]) for r in rows]
    assert beta_rad == pytest.approx([math.radians(80.0), math.radians(40.0)], rel=1e-14)  # a few roundings
    assert [float(r["Omega [rad/s]"]) for r in rows] == [0.0, 0.0]


def test_cosim_sweep_point_measures_a_growth_rate(dist: Path, tmp_path: Path) -> None:
    from thermoflutter.app.sweep import run_sweep

    s = run_sweep(
        str(dist / "hst_coupled.ssp"),
        ["structure.zeta=0"],
        ["thermal.beta=80deg"],
        "cosim",
        tmp_path / "c.csv",
        workers=1,
        stop=120.0,
        step=0.1,
        progress=False,
    )
    assert s["failed"] == 0
    row = next(csv.DictReader(open(tmp_path / "c.csv")))
    assert float(row["growth_rate_measured_1_s"]) == pytest.approx(6.8e-4, rel=0.5)  # transient window: rough


GRID = ["thermal.beta=30deg:80deg:3", "structure.zeta=1e-4,1e-3"]


def _rows(path: Path) -> dict[tuple, dict]:
    return {(r["thermal.beta"], r["structure.zeta"]): r for r in csv.DictReader(open(path))}


def test_two_worker_sweep_equals_the_serial_sweep(dist: Path, tmp_path: Path) -> None:
    from thermoflutter.app.sweep import RESULT_FIELDS, run_sweep

    run_sweep(str(dist / "hst_coupled.ssp"), GRID, [], "criterion", tmp_path / "par.csv", workers=2, progress=False)
    run_sweep(str(dist / "hst_coupled.ssp"), GRID, [], "criterion", tmp_path / "ser.csv", workers=0, progress=False)
    par, ser = _rows(tmp_path / "par.csv"), _rows(tmp_path / "ser.csv")
    assert set(par) == set(ser) and len(par) == 6
    for k in par:
        for field in RESULT_FIELDS["criterion"]:
            assert par[k][field] == ser[k][field], (k, field)  # identical to the last digit


def test_killing_a_worker_mid_sweep_loses_no_finished_point(dist: Path, tmp_path: Path) -> None:
    import os

    from thermoflutter.app.sweep import run_sweep

    killed = []

    import signal

    def kill_one(row, client):
        if not killed:
            pids = client.run(os.getpid)  # worker address -> process id
            addr = sorted(pids)[0]
            killed.append(addr)
            os.kill(pids[addr], signal.SIGKILL)  # the nanny restarts it; its task is rescheduled

    s = run_sweep(
        str(dist / "hst_coupled.ssp"),
        GRID,
        [],
        "criterion",
        tmp_path / "k.csv",
        workers=2,
        progress=False,
        on_result=kill_one,
    )
    assert killed and s["points"] == 6 and s["failed"] == 0
    rows = _rows(tmp_path / "k.csv")
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows.values())


@pytest.mark.parametrize(
    ("args", "culprit"),
    [
        (["--workers", "-1"], "workers = -1 is out of range: an integer >= 0"),
        (["--mode", "cosim", "--step", "-1", "--workers", "0"], "step = -1.0 s is out of range"),
        (["--mode", "cosim", "--stop", "inf", "--workers", "0"], "stop time must be finite"),
        # every point's values are checked before any point runs (only the first was, before)
        (
            ["--grid", "structure.zeta=1e-4,-1,2"],
            "2 of 3 grid points are invalid: point 2 (thermal.beta=80deg, structure.zeta=-1): component "
            "'structure': zeta = -1.0 is out of range",
        ),
        (["--grid", "structure.zeta=0:1e-3:2.5"], "count = '2.5' must be an integer >= 1"),
        (["--grid", "structure.L=5:6m:2"], "one end of the range has a unit ('m') and the other none"),
    ],
)
def test_bad_sweep_options_are_refused_before_any_point(
    dist: Path, tmp_path: Path, args: list[str], culprit: str
) -> None:
    """(--workers -1 hung a local cluster without a word; a bad step failed every point and exited 0.)"""
    out = tmp_path / "s.csv"
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "sweep", str(dist / "hst_coupled.ssp")]
    cmd += ["--grid", "thermal.beta=80deg", "--out", str(out), *args]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and culprit in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not out.exists()


def test_the_grid_is_checked_point_by_point_with_the_base_settings(dist: Path, tmp_path: Path) -> None:
    """Each point is checked with the base --set values and its own grid values together: a base value that only
    the grid makes valid (an eclipse start before the grid's eclipse ends) is not refused on its own; a bare 0
    at one end of a range takes the other end's unit."""
    from thermoflutter.app.sweep import grid_values_si_checked, parse_grid

    points = [{"thermal.eclipse_end": "200", "thermal.orbit_period": "6000"}]
    si = grid_values_si_checked(str(dist / "hst_coupled.ssp"), ["thermal.eclipse_start=100"], points)
    assert si["thermal.eclipse_end [s]"] == 200.0
    assert parse_grid("thermal.beta=0:80deg:3") == ("thermal.beta", ["0.0deg", "40.0deg", "80.0deg"])


def test_a_sweep_whose_every_point_failed_exits_1(dist: Path, tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "sweep", str(dist / "hst_coupled.ssp")]
    cmd += ["--grid", "thermal.beta=70deg,80deg", "--mode", "cosim", "--stop", "20", "--workers", "0"]
    p = subprocess.run([*cmd, "--out", str(tmp_path / "s.csv")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and "2 points, 2 failed" in p.stdout, p.stdout + p.stderr
    assert "fewer than 6 periods" in p.stdout  # 20 s is too short to measure a growth rate at either point
