"""The command line as a user runs it: summaries, CSV headers with units, and bad input rejected before
any work starts with the culprit named, exit code 2 and no traceback."""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest

TF = [sys.executable, "-m", "thermoflutter.app.cli"]


def tf(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*TF, *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def test_run_json_summary_and_csv_header(dist: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.csv"
    p = tf(
        "run",
        str(dist / "hst_coupled.ssp"),
        "--stop",
        "2",
        "--step",
        "0.1",
        "--set",
        "thermal.beta=80deg",
        "--out",
        str(out),
        "--json",
        "--plot",
    )
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    for key in ("wall_time_s", "macro_steps", "iterations_total", "tip_deflection_peak_m"):
        assert key in s
    assert s["macro_steps"] == 20 and s["iterations_total"] >= 40
    head = out.read_text().splitlines()[0].split(",")
    assert head[0] == "time [s]" and "structure.tip_V [m]" in head and "thermal.T_mean[1] [K]" in head
    assert (tmp_path / "r_tip.png").stat().st_size > 1000


def test_modes_json_lists_frequencies_and_types(dist: Path) -> None:
    p = tf("modes", str(dist / "hst_coupled.ssp"), "--count", "8", "--json")
    assert p.returncode == 0, p.stderr
    modes = json.loads(p.stdout)["modes"]
    assert len(modes) == 8
    assert {m["type"] for m in modes[:6]} == {"lateral", "transverse"}
    # the lowest pair: 0.1900 Hz (Euler-Bernoulli tip-mass root, docs/theory.md §T5), within 0.5 %
    assert modes[0]["frequency_hz"] == pytest.approx(0.1900, rel=5e-3)
    assert modes[2]["frequency_hz"] == pytest.approx(2.910, rel=5e-3)
    assert modes[4]["frequency_hz"] == pytest.approx(9.294, rel=5e-3)


def test_validate_exit_code_is_the_number_of_problems(dist: Path, tmp_path: Path) -> None:
    p = tf("validate", "--dist", str(dist))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "0 problem(s) in 14 file(s)" in p.stdout  # 4 FMUs, 10 SSPs
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    empty = tmp_path / "empty.fmu"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("readme.txt", "no model description")
    p = tf("validate", str(bad), str(empty))
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stdout + p.stderr
    assert "not an FMU (not a ZIP archive)" in p.stdout and "modelDescription.xml" in p.stdout


def _edited_ssp(src: Path, dst: Path, edits: dict[str, Callable[[bytes], bytes]]) -> Path:
    """A copy of the archive ``src`` with members rewritten by ``edits`` (member name -> bytes -> bytes)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            zout.writestr(info, edits.get(info.filename, lambda b: b)(data))
    return dst


def test_validate_counts_each_problem_of_an_ssp_once(dist: Path, tmp_path: Path) -> None:
    """Every bad parameter value (not the first alone), an unreadable archive once (not twice), an invalid FMU
    inside by fmpy's count (not once more as the system's error); and a run of that system is refused with the
    component named, not a traceback."""
    ssp = dist / "hst_coupled.ssp"

    def two_bad_values(b: bytes) -> bytes:
        text = b.decode()
        text = text.replace('<ssv:Real value="1.734" unit="kg" />', '<ssv:Real value="-1.0" unit="kg" />')
        return text.replace(
            '"zeta">\n      <ssv:Real value="0.0" />', '"zeta">\n      <ssv:Real value="-3.0" />'
        ).encode()

    two = _edited_ssp(ssp, tmp_path / "two.ssp", {"resources/hst_structure.ssv": two_bad_values})
    assert b'value="-3.0"' in zipfile.ZipFile(two).read("resources/hst_structure.ssv")
    p = tf("validate", str(two))
    assert p.returncode == 2, p.stdout + p.stderr
    assert "tip_mass = -1.0 kg is out of range" in p.stdout and "zeta = -3.0 is out of range" in p.stdout

    junk = tmp_path / "junk.ssp"
    junk.write_bytes(b"not a zip")
    p = tf("validate", str(junk))
    assert p.returncode == 1 and "not a readable SSP archive" in p.stdout, p.stdout + p.stderr

    def duplicate_name(fmu: bytes) -> bytes:
        import io

        out = io.BytesIO()
        with zipfile.ZipFile(io.BytesIO(fmu)) as zin, zipfile.ZipFile(out, "w") as zout:
            for info in zin.infolist():
                data = zin.read(info.filename)
                if info.filename == "modelDescription.xml":
                    data = data.replace(b'name="n_phi"', b'name="n_x"', 1)
                zout.writestr(info, data)
        return out.getvalue()

    # a damaged parameter file or embedded FMU: one problem each, not a traceback
    damaged = _edited_ssp(
        ssp,
        tmp_path / "damaged.ssp",
        {"resources/hst_structure.ssv": lambda b: b"<?xml ", "resources/thermal.fmu": lambda b: b"not a zip"},
    )
    p = tf("validate", str(damaged))
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stdout + p.stderr
    assert "hst_structure.ssv: not an XML document" in p.stdout
    assert "thermal.fmu: not an FMU (not a ZIP archive): resources/thermal.fmu" in p.stdout

    bad_fmu = _edited_ssp(ssp, tmp_path / "bad_fmu.ssp", {"resources/thermal.fmu": duplicate_name})
    p = tf("validate", str(bad_fmu))
    assert p.returncode == 1 and p.stdout.count("is not unique") == 1, p.stdout + p.stderr  # one duplicate name
    p = tf("run", str(bad_fmu), "--stop", "0.2", "--step", "0.1", "--out", str(tmp_path / "never.csv"))
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert "component 'thermal' (resources/thermal.fmu) is not a valid FMU" in p.stderr and "not unique" in p.stderr


@pytest.mark.parametrize(
    "args, culprit",
    [
        (["--set", "thermal.h=-0.001"], "h = -0.001"),
        (["--set", "structure.h=-1mm"], "h = -0.001"),
        (["--set", "thermal.epsilon=1.3"], "epsilon"),
        (["--set", "thermal.beta=nan"], "beta"),
        (["--set", "thermal.no_such_parameter=1"], "no_such_parameter"),
        (["--set", "structure.rotary_inertia=2"], "structure.rotary_inertia = '2' must be true or false (or 1 or 0)"),
        (["--set", "structure.rotary_inertia=yes"], "rotary_inertia = 'yes' must be true or false (or 1 or 0)"),
        (["--log-steps", "/proc/steps.csv"], "cannot write the step log /proc/steps.csv"),
        (["--set", "thermal.beta=80furlongs"], "furlongs"),
        (
            ["--set", "structure.L=3kg"],
            "structure.L = '3kg': the unit 'kg' is not of the dimension of structure.L, which is in m (meter)",
        ),
        (
            ["--set", "structure.L=80deg"],
            "the unit 'deg' is not of the dimension of structure.L, which is in m (meter)",
        ),
        (["--set", "thermal.beta=0.3m"], "thermal.beta, which is in rad (radian)"),
        (["--set", "structure.E=70kg"], "structure.E, which is in Pa (pascal)"),
        (["--stop", "-5"], "stop"),
        (["--step", "0"], "step"),
        (["--rtol", "-1"], "rtol"),
        (["--rtol", "1e-13"], "newton_tol"),
        (["--stop", "inf"], "stop = inf s is out of range: the stop time must be finite"),
        (["--stop", "nan"], "stop = nan s is out of range: the stop time must be finite"),
        (["--order", "structur,thermal"], "'structur' is not a component of this system"),
        (["--order", "thermal,thermal"], "names 'thermal' twice"),
        (["--explicit", "--coupling", "monolithic"], "the monolithic reference has no coupling passes"),
        (["--step-cut", "--min-step", "1"], "min_step = 1.0 s is out of range"),
    ],
)
def test_bad_input_is_rejected_before_work_with_the_culprit_named(
    dist: Path, tmp_path: Path, args: list[str], culprit: str
) -> None:
    out = tmp_path / "never.csv"
    base = {"--stop": "1", "--step": "0.1"}
    for k in list(base):
        if k in args:
            base.pop(k)
    cmd = ["run", str(dist / "hst_coupled.ssp"), *[x for kv in base.items() for x in kv], *args, "--out", str(out)]
    p = tf(*cmd)
    assert p.returncode == 2, p.stdout + p.stderr
    assert culprit in p.stderr and "Traceback" not in p.stderr
    assert not out.exists()


def test_plot_without_a_results_csv_is_refused(dist: Path) -> None:
    """--plot draws from the results CSV: without --out it used to draw nothing and say nothing."""
    p = tf("run", str(dist / "hst_coupled.ssp"), "--stop", "1", "--step", "0.1", "--plot")
    assert p.returncode == 2 and "--plot draws the plots from the results CSV: give --out" in p.stderr, p.stderr


def test_a_unit_of_the_right_dimension_is_converted_to_si(dist: Path) -> None:
    """``--set structure.L=590cm`` is L = 5.9 m: the first bending frequency equals that of ``L=5.9`` to the
    bit (the same double reaches the FMU), and differs from the 5.8 m default."""

    def first_frequency(*sets: str) -> float:
        p = tf(
            "modes", str(dist / "hst_coupled.ssp"), *[x for s in sets for x in ("--set", s)], "--count", "1", "--json"
        )
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)["modes"][0]["frequency_hz"]

    assert first_frequency("structure.L=590cm") == first_frequency("structure.L=5.9") != first_frequency()


def test_an_fmu_or_a_non_zip_given_to_run_is_named_once(dist: Path, tmp_path: Path) -> None:
    p = tf("run", str(dist / "thermal_uncoupled.fmu"), "--stop", "1", "--step", "0.1")
    assert p.returncode == 2 and p.stderr.count("thermal_uncoupled.fmu") == 1, p.stderr
    assert "give the .ssp system" in p.stderr
    bad = tmp_path / "bad.ssp"
    bad.write_bytes(b"garbage")
    p = tf("run", str(bad), "--stop", "1", "--step", "0.1")
    assert p.returncode == 2 and p.stderr.count("bad.ssp") == 1 and "not a ZIP file" in p.stderr, p.stderr


def test_missing_file_and_zero_elements(tmp_path: Path) -> None:
    p = tf("run", str(tmp_path / "nope.ssp"), "--stop", "1", "--step", "0.1")
    assert p.returncode == 2 and "nope.ssp" in p.stderr
    p = tf("build", "--dist", str(tmp_path / "d"), "--elements", "0")
    assert p.returncode != 0 and "elements = 0" in p.stderr and "Traceback" not in p.stderr


def _with_edited_ssd(src: Path, dst: Path, old: bytes, new: bytes) -> Path:
    """A copy of the SSP archive src with the first ``old`` in SystemStructure.ssd replaced by ``new``."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = data.replace(old, new, 1)
            zout.writestr(item, data)
    return dst


def test_connection_to_a_missing_variable_is_named(dist: Path, tmp_path: Path) -> None:
    bad = _with_edited_ssd(
        dist / "hst_coupled.ssp", tmp_path / "bad.ssp", b'endConnector="slope_V[1]"', b'endConnector="slope_X[1]"'
    )
    p = tf("run", str(bad), "--stop", "1", "--step", "0.1")
    assert p.returncode == 2 and "slope_X[1]" in p.stderr and "Traceback" not in p.stderr


def test_path_traversal_and_entity_bomb_are_refused(dist: Path, tmp_path: Path) -> None:
    evil = tmp_path / "evil.ssp"
    shutil.copy(dist / "hst_coupled.ssp", evil)
    with zipfile.ZipFile(evil, "a") as z:
        z.writestr("../../escaped.txt", "x")
    p = tf("run", str(evil), "--stop", "1", "--step", "0.1", cwd=tmp_path)
    assert p.returncode == 2 and "path traversal" in p.stderr
    assert not (tmp_path.parent / "escaped.txt").exists()
    bomb = _with_edited_ssd(
        dist / "hst_coupled.ssp",
        tmp_path / "bomb.ssp",
        b"?>",
        b'?>\n<!DOCTYPE x [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;">]>',
    )
    p = tf("run", str(bomb), "--stop", "1", "--step", "0.1")
    assert p.returncode == 2 and "DOCTYPE" in p.stderr


def test_failed_run_keeps_results_and_says_where_it_stopped(dist: Path, tmp_path: Path) -> None:
    """Two passes at rtol 1e-11 cannot converge (the first pass starts from the extrapolated guess): the
    first step fails loudly, with the time, the iteration count and the residual history, and the CSV keeps
    the initial row."""
    out = tmp_path / "f.csv"
    p = tf(
        "run",
        str(dist / "hst_coupled.ssp"),
        "--stop",
        "5",
        "--step",
        "0.1",
        "--max-iterations",
        "2",
        "--rtol",
        "1e-11",
        "--atol",
        "0",
        "--set",
        "thermal.beta=80deg",
        "--out",
        str(out),
        "--json",
    )
    assert p.returncode == 1
    s = json.loads(p.stdout)
    assert s["status"] == "failed" and "did not converge" in s["error"] and "2 iterations" in s["error"]
    assert "t = 0.1" in s["error"] and s["rows_written"] == 1 and math.isclose(s["reached_time_s"], 0.0)
    assert out.read_text().count("\n") == 2


def test_modes_of_a_spinning_boom_list_whirl_and_stability(dist: Path) -> None:
    """`modes SSP --set structure.Omega=...` in the rotating frame: 0.09500 / 0.28501 Hz for the HST
    tube at Omega = omega_1 / 2 (|omega_1 -+ Omega|), forward / backward whirl, stable."""
    p = tf("modes", str(dist / "hst_coupled.ssp"), "--set", "structure.Omega=0.59694", "--count", "4", "--json")
    assert p.returncode == 0, p.stderr
    modes = json.loads(p.stdout)["modes"]
    assert modes[0]["frequency_hz"] == pytest.approx(0.09500, rel=5e-3) and modes[0]["whirl"] == "forward"
    assert modes[1]["frequency_hz"] == pytest.approx(0.28501, rel=5e-3) and modes[1]["whirl"] == "backward"
    assert all(m["stable"] for m in modes) and {"type", "whirl", "stable"} <= set(modes[0])


def test_spin_sweep_gives_the_dimensionless_frequency_chart(dist: Path, tmp_path: Path) -> None:
    """Ko & Kim Fig. 4 analogue: omega/omega_1 = |1 - mu| and 1 + mu for the axisymmetric tube (0.1 %)."""
    png = tmp_path / "fig4.png"
    p = tf(
        "modes",
        str(dist / "hst_coupled.ssp"),
        "--spin-sweep",
        "2",
        "--points",
        "5",
        "--count",
        "2",
        "--plot",
        str(png),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for mu, (lo, hi) in zip(d["mu"], d["frequency_ratio"], strict=True):
        assert lo == pytest.approx(abs(1 - mu), abs=1e-3) and hi == pytest.approx(1 + mu, rel=1e-3)
    assert png.stat().st_size > 1000


def test_spinning_systems_are_built_with_one_spin_rate_in_both_components(dist: Path) -> None:
    from thermoflutter.io.system import prepare

    for name in ("hst_spinning.ssp", "gr_ep_45_spinning.ssp"):
        prep = prepare(dist / name)
        try:
            assert prep.parameters["thermal"]["Omega"] == prep.parameters["structure"]["Omega"] > 0
        finally:
            prep.close()


def test_ctrl_c_stops_after_the_step_and_keeps_every_row(dist: Path, tmp_path: Path) -> None:
    """SIGINT in the middle of a long run: the run stops after the current step (never inside an FMU call),
    exits 1, says where it stopped, and its CSV and step log hold every step computed so far, complete."""
    import signal
    import time

    out, steps = tmp_path / "long.csv", tmp_path / "steps.csv"
    proc = subprocess.Popen(
        [
            *TF,
            "run",
            str(dist / "hst_coupled.ssp"),
            "--stop",
            "5000",
            "--step",
            "0.1",
            "--out",
            str(out),
            "--log-steps",
            str(steps),
            "--json",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 120
    while time.time() < deadline and (not out.exists() or out.read_text().count("\n") < 300):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1, stderr[-2000:]
    s = json.loads(stdout)
    assert s["status"] == "failed" and s["error"] == "interrupted (Ctrl-C)"
    assert "run stopped at t = " in s["message"] and "Ctrl-C" in stderr and "Traceback" not in stderr
    with open(out) as f:
        rows = list(csv.reader(f))
    assert len({len(r) for r in rows}) == 1  # no partial line
    assert len(rows) - 1 == s["rows_written"] and 300 <= s["macro_steps"] < 50000
    assert math.isclose(float(rows[-1][0]), s["reached_time_s"], rel_tol=1e-12)
    with open(steps) as f:
        assert sum(1 for _ in f) - 1 == s["macro_steps"]


def test_a_killed_run_leaves_complete_rows(dist: Path, tmp_path: Path) -> None:
    """SIGKILL cannot be handled: the CSV goes to the file in blocks of whole rows (at least every
    observers.FLUSH_INTERVAL_S), so what is on disk is every row up to a recent step, each one complete."""
    import signal
    import time

    out = tmp_path / "killed.csv"
    proc = subprocess.Popen(
        [*TF, "run", str(dist / "hst_coupled.ssp"), "--stop", "5000", "--step", "0.1", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline and (not out.exists() or out.read_text().count("\n") < 300):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    text = out.read_text()
    assert text.endswith("\n")
    rows = list(csv.reader(text.splitlines()))
    assert len(rows) >= 300 and len({len(r) for r in rows}) == 1  # at least the lines seen before the kill


def test_modes_table_prints_no_negative_zero(dist: Path) -> None:
    """An undamped boom (zeta = 0) has growth rates of exactly zero: the table shows 0, never -0."""
    p = tf("modes", str(dist / "hst_coupled.ssp"), "--set", "structure.zeta=0", "--count", "4")
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()[1:] if line.strip()]
    assert len(rows) == 4 and all(r[3] == "0" for r in rows), p.stdout


@pytest.mark.parametrize(
    ("args", "culprit"), [(["--spin-sweep", "-1"], "spin-sweep = -1.0"), (["--count", "0"], "count = 0")]
)
def test_modes_refuses_bad_counts_and_spin_sweeps(dist: Path, args: list[str], culprit: str) -> None:
    p = tf("modes", str(dist / "hst_coupled.ssp"), *args)
    assert p.returncode == 2 and culprit in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_a_span_that_is_not_whole_steps_says_its_last_step(dist: Path, tmp_path: Path) -> None:
    """10 s in 3 s steps: 3, 6, 9 and a last step of 1 s, said on stderr and in the summary; the summary also gives
    the time per step without the setup."""
    p = tf("run", str(dist / "hst_coupled.ssp"), "--stop", "10", "--step", "3", "--out", str(tmp_path / "r.csv"))
    assert p.returncode == 0, p.stderr
    assert "the last step was 1 s" in p.stderr and "without the setup" in p.stdout
    p = tf("run", str(dist / "hst_coupled.ssp"), "--stop", "10", "--step", "3", "--json")
    s = json.loads(p.stdout[p.stdout.index("{") :])
    assert s["last_step_s"] == pytest.approx(1.0, abs=1e-12) and s["macro_steps"] == 4
    assert 0 < s["time_per_step_without_setup_ms"] < s["time_per_step_ms"]
