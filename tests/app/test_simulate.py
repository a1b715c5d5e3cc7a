"""thermoflutter.simulate: the in-memory API gives the numbers of `thermoflutter run`, bit for bit, and its
observers (CSV, logs) are the CLI's writers."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from thermoflutter import SimulationError, SimulationResult, simulate
from thermoflutter.app.observers import ArrayRecorder, CsvWriter, IterationLog, RunStart, StepLog
from thermoflutter.app.simulation import parameter_settings
from thermoflutter.io.system import InputError


def _csv(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


@pytest.mark.parametrize("extra", [[], ["--coupling", "monolithic"], ["--coupling", "jacobi", "--explicit"]])
def test_simulate_returns_the_cli_run_bit_for_bit(dist: Path, tmp_path: Path, extra: list[str]) -> None:
    """The issue's example: 10 s of HST at beta = 80 deg, through the CLI (CSV, then parsed) and in memory:
    every recorded column and the time are equal to the bit, and the summary has the keys of run --json."""
    out = tmp_path / "cli.csv"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "thermoflutter.app.cli",
            "run",
            str(dist / "hst_coupled.ssp"),
            "--stop",
            "10",
            "--step",
            "0.1",
            "--set",
            "thermal.beta=80deg",
            "--out",
            str(out),
            "--json",
            *extra,
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    kw = {}
    if extra:
        kw["coupling"] = extra[1]
        kw["explicit"] = "--explicit" in extra
    r = simulate(dist / "hst_coupled.ssp", stop=10, step=0.1, parameters={"thermal.beta": "80deg"}, **kw)
    head, data = _csv(out)
    assert head[1:] == [f"{v} [{r.units[v]}]" for v in r.keys()]
    assert np.array_equal(data[:, 0], r.time) and np.array_equal(data[:, 1:], r.values)
    assert r["structure.tip_V"].shape == (101,) and abs(r["structure.tip_V"][-1]) > 1e-4
    import json

    cli_summary = json.loads(p.stdout)
    assert set(r.summary) == set(cli_summary) - {"plots"}
    assert r.summary["macro_steps"] == cli_summary["macro_steps"] == 100
    assert r.summary["iterations_total"] == cli_summary["iterations_total"]
    assert r.summary["results_csv"] is None and r.summary["rows_written"] == 101


def test_observers_write_what_the_cli_writes(dist: Path, tmp_path: Path) -> None:
    """A CsvWriter and the logs attached to simulate() write the CLI's files: the CSV byte for byte."""
    cli = tmp_path / "cli"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "thermoflutter.app.cli",
            "run",
            str(dist / "hst_coupled.ssp"),
            "--stop",
            "3",
            "--step",
            "0.1",
            "--out",
            str(cli / "r.csv"),
            "--log-steps",
            str(cli / "s.csv"),
            "--json",
        ],
        check=True,
        capture_output=True,
    )
    api = tmp_path / "api"
    r = simulate(
        dist / "hst_coupled.ssp",
        3,
        0.1,
        observers=[CsvWriter(api / "r.csv"), StepLog(api / "s.csv"), IterationLog(api / "i.csv")],
    )
    assert (api / "r.csv").read_bytes() == (cli / "r.csv").read_bytes()
    head, rows = (api / "s.csv").read_text().splitlines()[0], (api / "s.csv").read_text().splitlines()[1:]
    assert head == (cli / "s.csv").read_text().splitlines()[0] and len(rows) == 30
    passes = len((api / "i.csv").read_text().splitlines()) - 1
    assert passes == r.summary["iterations_total"]


def test_parameters_take_numbers_and_unit_strings(dist: Path) -> None:
    """A unit string and the number it converts to give the same run, bit for bit. The numbers are pint's
    conversions (their rounding is pint's, within a few ulp of the exact values: tests/inputs/test_units.py),
    so the comparison does not depend on how a pint version rounds 591 cm."""
    from thermoflutter.io.units import parse_value

    beta, length = parse_value("80deg", "thermal.beta", "rad"), parse_value("591cm", "structure.L", "m")
    assert beta == pytest.approx(math.radians(80), rel=1e-15) and length == pytest.approx(5.91, rel=1e-15)
    a = simulate(dist / "hst_coupled.ssp", 1, 0.1, parameters={"thermal.beta": "80deg", "structure.L": "591cm"})
    b = simulate(dist / "hst_coupled.ssp", 1, 0.1, parameters={"thermal.beta": beta, "structure.L": length})
    assert np.array_equal(a.values, b.values)
    assert parameter_settings({"x.n": 3, "x.f": 0.1, "x.b": True, "Omega": "0.3"}) == [
        "x.n=3",
        "x.f=0.1",
        "x.b=true",
        "Omega=0.3",
    ]


@pytest.mark.parametrize(
    ("kw", "culprit"),
    [
        ({"parameters": {"structure.L": "3kg"}}, "structure.L"),
        ({"rtool": 1e-8}, "unknown option.*rtool"),
        ({"rtol": -1.0}, "rtol = -1.0"),
        ({"step": 0.0}, "step = 0.0"),
        ({"order": "foo,bar"}, "'foo' is not a component"),
        ({"order": ("structure", "structure")}, "names 'structure' twice"),
        ({"stop": float("inf")}, "must be finite"),
        ({"observers": "x.csv"}, "a sequence of run observers"),
        ({"step_cut": True, "min_step": 1.0}, "min_step = 1.0 s is out of range"),
        ({"stop": "10"}, "stop = '10' must be a number of seconds, not str"),
        ({"start": None}, "start = None must be a number of seconds, not NoneType"),
        ({"step": True}, "step = True must be a number of seconds, not bool"),
        ({"record": "everything"}, "record = 'everything' is not one of default, all"),
        ({"output_interval": 2.5}, r"output interval = 2.5 must be a whole number of steps \(>= 1\), not float"),
        ({"output_interval": 0}, "output interval = 0 is out of range"),
    ],
)
def test_bad_input_is_an_input_error_before_work(dist: Path, kw: dict, culprit: str) -> None:
    """(InputError is also ``thermoflutter.InputError``, as the README says.)"""
    import thermoflutter

    assert thermoflutter.InputError is InputError
    args = {"stop": 1.0, "step": 0.1, **kw}
    with pytest.raises(InputError, match=culprit):
        simulate(dist / "hst_coupled.ssp", **args)


def test_numpy_times_are_read_as_the_decimals_they_print_as(dist: Path) -> None:
    """A notebook's numpy scalars are times like any other: np.float32(0.3) and np.float32(0.1) are the 0.3 s and
    0.1 s they print as (three steps, ending at 0.3 exactly, as with Python floats), not 0.30000001192092896 s
    (which would add a fourth step of 1.2e-8 s), and an integer output interval may be a numpy integer. The
    result is the Python floats' bit for bit."""
    ref = simulate(dist / "hst_coupled.ssp", stop=0.3, step=0.1)
    r = simulate(dist / "hst_coupled.ssp", stop=np.float32(0.3), step=np.float32(0.1), start=np.int64(0))
    assert r.summary["macro_steps"] == 3 and r.time[-1] == 0.3
    assert np.array_equal(r.values, ref.values) and np.array_equal(r.time, ref.time)
    thinned = simulate(dist / "hst_coupled.ssp", stop=0.3, step=0.1, output_interval=np.int64(3))
    assert list(thinned.time) == [0.0, 0.3]
    assert list(simulate(dist / "hst_coupled.ssp", stop=0.3, step=0.1, output_interval=3.0).time) == [0.0, 0.3]


@pytest.mark.parametrize(
    ("parameters", "message"),
    [
        ({"thermal.bta": "80deg"}, "parameters['thermal.bta'] = '80deg': component 'thermal' has no parameter 'bta'"),
        ({"thermel.beta": 1.0}, "parameters['thermel.beta'] = '1.0': no component 'thermel'"),
        ({"Omeg": 1.0}, "parameters['Omeg'] = '1.0': no component has a parameter 'Omeg' (did you mean Omega?)"),
        ({"zzz": 1}, "parameters['zzz'] = '1': no component has a parameter 'zzz' (components: thermal, structure)"),
        ({"thermal.beta": "abc"}, "parameters: thermal.beta = 'abc' is not a number"),
    ],
)
def test_the_api_names_a_bad_parameter_as_it_was_given(dist: Path, parameters: dict, message: str) -> None:
    """simulate(parameters=...) errors name the mapping's key, not the command line's --set."""
    with pytest.raises(InputError) as err:
        simulate(dist / "hst_coupled.ssp", 1.0, 0.1, parameters=parameters)
    assert str(err.value).startswith(message) and "--set" not in str(err.value)


def test_an_output_that_cannot_be_created_is_refused_before_any_work(
    dist: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A results CSV or log that cannot be created (no such folder to make, a directory) is an InputError
    naming the file before any FMU is loaded (it used to fail after setup and the first step, saying that the
    0 rows so far were in a file that did not exist); a writable one that the check created is removed again,
    and one that existed is left as it was."""
    from thermoflutter.app import runner

    def no_fmu(*args: object, **kwargs: object) -> None:
        pytest.fail("an FMU was loaded before the outputs were checked")

    monkeypatch.setattr(runner, "FmpyComponent", no_fmu)
    for observer, message in (
        (CsvWriter("/proc/no/such.csv"), "cannot write the results CSV /proc/no/such.csv: "),
        (IterationLog(tmp_path), f"cannot write the iteration log {tmp_path}: it is a directory"),
        (StepLog("/proc/steps.csv"), "cannot write the step log /proc/steps.csv: "),
    ):
        with pytest.raises(InputError, match=message):
            simulate(dist / "hst_coupled.ssp", 1.0, 0.1, observers=[observer])
    fresh = tmp_path / "fresh" / "run.csv"
    CsvWriter(fresh).check_writable()
    assert not fresh.exists() and fresh.parent.is_dir()
    kept = tmp_path / "kept.csv"
    kept.write_bytes(b"a,b\r\n")
    CsvWriter(kept).check_writable()
    assert kept.read_bytes() == b"a,b\r\n"
    # a link to a file not yet there stays a link, and no target is left behind
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "target.csv")
    CsvWriter(link).check_writable()
    assert link.is_symlink() and not (tmp_path / "target.csv").exists()


def test_an_output_that_cannot_be_written_fails_the_run_and_every_observer_is_closed(dist: Path) -> None:
    """A full disk (/dev/full) or an observer failing in its rows or at close ends the run as failed with the
    error and the rows so far; every other observer is still closed (each keeps its rows)."""
    from thermoflutter.app.observers import ArrayRecorder, CsvWriter, RunObserver

    class Failing(RunObserver):
        def __init__(self, at_row: int | None) -> None:
            self.rows, self.at_row = 0, at_row

        def sample(self, t: float, values: np.ndarray) -> None:
            self.rows += 1
            if self.rows == self.at_row:
                raise OSError(28, "No space left on device (a test)")

        def close(self) -> None:
            raise OSError(5, "close failed (a test)")

    class Closed(ArrayRecorder):
        closed = False

        def close(self) -> None:
            self.closed = True

    if Path("/dev/full").exists():
        r = simulate(dist / "hst_coupled.ssp", 1.0, 0.1, observers=[CsvWriter("/dev/full")], raise_on_failure=False)
        assert not r.ok and "writing /dev/full failed: No space left on device" in r.summary["message"]
    for at_row, culprit in ((5, "No space left on device (a test)"), (None, "close failed (a test)")):
        first, last = Closed(), Closed()
        r = simulate(
            dist / "hst_coupled.ssp", 1.0, 0.1, observers=[first, Failing(at_row), last], raise_on_failure=False
        )
        assert not r.ok and culprit in r.summary["message"], r.summary["message"]
        assert first.closed and last.closed
        assert len(r.time) == (5 if at_row else 11)  # the rows up to the failure


def test_a_failed_run_raises_with_what_it_computed(dist: Path) -> None:
    """thermal.max_newton = 2 makes the thermal FMU reject 20 s steps: SimulationError, its result holding the
    initial row; with raise_on_failure=False the same result is returned with ok False."""
    kw = {"parameters": {"thermal.beta": "80deg", "thermal.max_newton": 2}}
    with pytest.raises(SimulationError, match="rejected the step") as err:
        simulate(dist / "hst_coupled.ssp", 60, 20, **kw)
    r = err.value.result
    assert isinstance(r, SimulationResult) and not r.ok and r.time.tolist() == [0.0]
    assert "rows computed so far are in the result" in r.summary["message"]
    again = simulate(dist / "hst_coupled.ssp", 60, 20, raise_on_failure=False, **kw)
    assert not again.ok and np.array_equal(again.values, r.values)


def test_the_step_that_fails_is_in_the_logs_with_its_passes(dist: Path, tmp_path: Path) -> None:
    """The passes of a step that does not converge are the ones a user needs: they go to the iteration log
    (converged 0) and the step to the step log, also when the first step fails (no log was written at all), and
    a step cut's every failed try is there as its own attempt."""
    it, st = tmp_path / "it.csv", tmp_path / "st.csv"
    with pytest.raises(SimulationError, match="coupling did not converge at t = 100 s") as err:
        simulate(
            dist / "strong_coupling.ssp", 100.0, 50.0, acceleration="aitken", max_iterations=22,
            observers=[IterationLog(it), StepLog(st)],
        )  # fmt: skip
    # and on the error, for a script: where (the end of the step tried), the passes and their residuals
    e = err.value
    assert (e.time, e.step, e.iterations, len(e.residuals)) == (100.0, 2, 22, 22)
    assert type(e.__cause__).__name__ == "CouplingError" and e.residuals[-1]["structure->thermal"] > 1e-8
    failure = e.result.summary["failure"]
    assert (failure["time_s"], failure["step"], failure["iterations"]) == (100.0, 2, 22)
    assert failure["last_residuals"] == e.residuals[-1]
    header, rows = _csv(it)
    assert header[:6] == ["step", "time [s]", "h [s]", "attempt", "iteration", "converged"]
    failed = rows[rows[:, 0] == 2]
    assert len(failed) == 22 and list(failed[:, 4]) == list(range(1, 23)) and not failed[:, 5].any()
    assert failed[0, 1] == 100.0 and failed[0, 2] == 50.0 and rows[rows[:, 0] == 1][-1, 5] == 1
    steps = st.read_text().splitlines()
    assert len(steps) == 3 and steps[2].startswith("2,100.0,50.0,22,0,")

    it2, st2 = tmp_path / "it2.csv", tmp_path / "st2.csv"
    with pytest.raises(SimulationError, match="step cut failed at t = 0 s"):
        simulate(
            dist / "strong_coupling.ssp", 100.0, 50.0, acceleration="aitken", max_iterations=3, step_cut=True,
            min_step=10.0, observers=[IterationLog(it2), StepLog(st2)],
        )  # fmt: skip
    _, rows = _csv(it2)
    assert list(rows[:, 3]) == [1, 1, 1, 2, 2, 2, 3, 3, 3] and not rows[:, 5].any()  # h, h/2, h/5: 3 passes each
    assert len(st2.read_text().splitlines()) == 2


def test_the_array_recorder_grows_past_its_capacity() -> None:
    rec = ArrayRecorder(capacity=2)
    rec.start(RunStart([("a", "x"), ("b", "y")], ["time [s]", "a.x [m]", "b.y [m]"], ["m", "m"], None))
    for k in range(37):
        rec.sample(0.1 * k, np.array([k, -k], dtype=float))
    assert rec.rows == 37 and rec.time[-1] == 0.1 * 36 and rec.values[:, 1].tolist() == [-k for k in range(37)]


def test_to_dataframe_and_unknown_names() -> None:
    r = SimulationResult(
        np.array([0.0, 0.1]), np.array([[1.0], [2.0]]), ["structure.tip_V"], {"structure.tip_V": "m"}, {}
    )
    with pytest.raises(KeyError, match="no recorded variable 'structure.tip_W'.*record='all'"):
        r["structure.tip_W"]
    pd = pytest.importorskip("pandas")
    df = r.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == ["structure.tip_V [m]"]
    assert df.index.name == "time [s]" and df.iloc[1, 0] == 2.0


def test_observers_may_come_from_a_generator(dist: Path, tmp_path: Path) -> None:
    """A generator of observers is taken once (checking it must not consume it)."""
    simulate(dist / "hst_coupled.ssp", 0.3, 0.1, observers=(CsvWriter(tmp_path / f"{k}.csv") for k in range(2)))
    assert all((tmp_path / f"{k}.csv").read_text().count("\n") == 5 for k in range(2))  # header, t = 0 to 0.3 s


def test_the_default_order_needs_no_thermal_component_and_a_named_one_must_exist() -> None:
    """A system without a thermal FMU runs with the default order; an order that names a component the system
    lacks is refused."""
    from types import SimpleNamespace

    from thermoflutter.app.runner import RunOptions, check_order

    structure_only = SimpleNamespace(system=SimpleNamespace(components={"structure": None}))
    check_order(structure_only, RunOptions(stop=1.0, step=0.1))  # the default: nothing to check
    with pytest.raises(InputError, match="'thermal' is not a component"):
        check_order(structure_only, RunOptions(stop=1.0, step=0.1, order=("thermal", "structure")))


def test_min_step_is_checked_after_its_type_and_only_for_step_cuts() -> None:
    from cosim_master import CouplingOptions
    from thermoflutter.app.runner import RunOptions

    with pytest.raises(InputError, match="min_step"):  # a string: the options' own message, not a TypeError
        RunOptions(stop=1.0, step=0.1, settings=CouplingOptions(step_cut=True, min_step="0.001")).validate()
    RunOptions(stop=1.0, step=0.1, settings=CouplingOptions(adaptive=True, min_step=0.2)).validate()  # allowed


def test_steps_accepted_without_convergence_are_reported_once(dist: Path) -> None:
    """on_nonconvergence='warn': one RuntimeWarning for the run with the count and the first step's time (the
    master's warning of each step used to reach the user, one per step), and the summary says both."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(dist / "strong_coupling.ssp", 500.0, 50.0, max_iterations=3, on_nonconvergence="warn")
    runtime = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert r.summary["nonconverged_steps"] == 10 and r.summary["first_nonconverged_time_s"] == 50.0
    assert len(runtime) == 1, [str(w.message) for w in runtime]
    assert "10 macro step(s) accepted without coupling convergence" in str(runtime[0].message)
    assert "the first ending at t = 50 s" in str(runtime[0].message)


def test_a_deflection_beyond_the_small_deflection_model_is_a_warning(dist: Path) -> None:
    """A run whose tip deflection exceeds 0.1 L completes but says that the linear beam does not describe it:
    the explicit Jacobi coupling of the strongly coupled case at 50 s steps reaches about 3 L (it diverges; the
    iterated coupling stays near 0.1 L), while the HST boom's 5 cm on 5.9 m says nothing."""
    with pytest.warns(RuntimeWarning, match=r"is \d+(\.\d+)? L \(L = 20 m.*explicit coupling that diverged"):
        r = simulate(dist / "strong_coupling.ssp", 2000.0, 50.0, explicit=True, coupling="jacobi")
    assert r.ok and r.summary["tip_deflection_peak_m"] > 1.0 * 20.0 and len(r.summary["warnings"]) == 1
    hst = simulate(dist / "hst_coupled.ssp", 10.0, 0.1, parameters={"thermal.beta": "80deg"})
    assert hst.summary["warnings"] == [] and 0 < hst.summary["tip_deflection_peak_m"] < 0.1 * 5.91


def test_a_results_csv_given_to_a_second_run_holds_and_counts_that_run(dist: Path, tmp_path: Path) -> None:
    """A CsvWriter reused for a second simulate() writes the second run's rows and counts them from 0 (it kept
    counting: 10 counted with 4 rows in the file)."""
    w = CsvWriter(tmp_path / "r.csv")
    simulate(dist / "hst_coupled.ssp", 0.5, 0.1, observers=[w])
    simulate(dist / "hst_coupled.ssp", 0.3, 0.1, observers=[w])
    _, rows = _csv(tmp_path / "r.csv")
    assert w.rows == len(rows) == 4 and list(rows[:, 0]) == [0.0, 0.1, 0.2, 0.3]


def test_an_out_of_range_override_is_named_as_it_was_given(dist: Path) -> None:
    """The range check runs on SI values; the error also quotes the override as typed (100deg, not only its
    1.745 rad)."""
    with pytest.raises(InputError, match=r"beta = 1\.745\d* rad is out of range.*\(given as '100deg'\)$"):
        simulate(dist / "hst_coupled.ssp", 1.0, 0.1, parameters={"thermal.beta": "100deg"})
