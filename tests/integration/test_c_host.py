"""A non-Python FMI 2.0 host: the C master of ``tests/host/fmi2_host.c`` couples thermal.fmu and structure.fmu
of ``hst_coupled.ssp`` with explicit (one-pass) coupling and must reproduce the Python master's explicit run
(``thermoflutter.app.runner.run`` with ``RunOptions(explicit=True)``) bit for bit, and its FMU state round trips
(get/set/free and serialize/deserialize) must be bit-identical.

Why bit-identical and not "close": both masters make the same FMI calls in the same order with the same
doubles (same initialization sequence, same time grid t_k = t0 + k h from the step count, values passed by value, no
arithmetic on them in the master), and the FMUs run the same Python code on the same numpy/scipy/BLAS in both
processes. Any difference would mean a different call sequence, a lost bit in the value exchange or a
non-deterministic solver, all of which the test is there to catch. Both sides run with one BLAS thread so
that a threaded reduction order cannot differ between the two processes.

The C host is compiled with the machine's C compiler (skipped only if there is none) and run as a subprocess
the way a user's C host runs: **no** ``LD_PRELOAD``, no ``PYTHONHOME``/``PYTHONPATH``, and ``PATH=/usr/bin:/bin``
(no Python environment on it). The FMUs' own loader (fmus/native/fmu_loader.c) loads libpython and the
build's environment (binaries/linux64/python-environment.cfg), so the host imports the same numpy and scipy as
this process. Every run must exit 0: no abort at exit is accepted (docs/hosts.md, "Why a loader").

The FMUs also embed ``resources/requirements.txt`` (numpy and scipy, the ranges of pyproject.toml) for
``pythonfmu deploy -f X.fmu``; the last tests check it, and run the deploy offline as a pip dry run.
"""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
from valgrind_check import invalid_accesses, run_under_valgrind

from cosim_master.archive import safe_extract
from thermoflutter.app.native_loader import ENV_PYTHON, c_compiler
from thermoflutter.app.observers import CsvWriter
from thermoflutter.app.runner import RunOptions, run
from thermoflutter.io.system import PreparedSystem, prepare

HOST_DIR = Path(__file__).resolve().parents[1] / "host"
SETS = ["thermal.beta=80deg"]
STOP_S = 30.0
STEP_S = 0.1
ROLLBACK_EVERY = 10
SINGLE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
NATIVE_DIR = Path(__file__).resolve().parents[2] / "fmus" / "native"
EXIT_RUNS = 10  # runs of the host that must all exit 0
FMUS = ("thermal.fmu", "thermal_uncoupled.fmu", "structure.fmu")


def host_env(**extra: str) -> dict[str, str]:
    """The environment of a user's C host: no LD_PRELOAD, no PYTHONHOME/PYTHONPATH, a PATH without any Python
    environment; one BLAS thread (as the Python reference run)."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONHOME", "PYTHONPATH", "LD_PRELOAD", "VIRTUAL_ENV") and not k.startswith("THERMOFLUTTER_")
    }
    env["PATH"] = "/usr/bin:/bin"
    env.update(SINGLE_THREAD)
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def host(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/host/fmi2_host.c compiled into a temporary folder."""
    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc, gcc or $CC) on this machine: cannot build the C FMI host")
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    cmd = [
        cc,
        "-std=c99",
        "-O2",
        "-Wall",
        "-Wextra",
        "-pedantic",
        "-Werror",
        "-I",
        str(NATIVE_DIR),
        "-o",
        str(exe),
        str(HOST_DIR / "fmi2_host.c"),
        "-ldl",
        "-lm",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stdout}{proc.stderr}"
    return exe


@pytest.fixture(scope="module")
def system(dist: Path) -> PreparedSystem:
    prepared = prepare(dist / "hst_coupled.ssp", SETS)
    yield prepared
    prepared.close()


def _column(prepared: PreparedSystem, comp: str, var: str) -> str:
    return f"{comp}.{var} [{prepared.unit(comp, var)}]"


def recorded(prepared: PreparedSystem) -> list[tuple[str, str]]:
    """What the C host writes: tip motion and every slope of the structure, a few thermal outputs."""
    st = prepared.variables["structure"]
    n = sum(1 for v in st if v.startswith("slope_V["))
    out = [("structure", v) for v in ("tip_V", "tip_W", "tip_U", "tip_twist")]
    out += [("structure", f"slope_{d}[{i}]") for d in "VW" for i in range(1, n + 1)]
    out += [("thermal", v) for v in ("T_max", "T_min", "M_T_V[1]", "M_T_W[1]", "N_T[1]")]
    return out


def write_config(
    prepared: PreparedSystem,
    work: Path,
    scheme: str,
    out_csv: Path,
    stop: float = STOP_S,
    rollback_every: int = ROLLBACK_EVERY,
) -> Path:
    """Extract the FMUs of the SSP into ``work`` and write the host's config: FMUs in coupling order
    (thermal, structure), the SSP parameters with the --set overrides, the connections and the recorded
    variables, all by value reference from the model descriptions (the C host parses no XML)."""
    lines = [
        f"start 0.0\nstop {stop!r}\nstep {STEP_S!r}\nscheme {scheme}",
        f"rollback_every {rollback_every}\nserialize 1\nquiet 1\noutput {out_csv}",
    ]
    order = ("thermal", "structure")
    for comp in order:
        fmu = prepared.ssp.fmu_path(comp)
        folder = work / comp
        if not folder.exists():
            folder = safe_extract(fmu, folder)
        from fmpy import read_model_description

        md = read_model_description(str(fmu))
        uri = (Path(folder) / "resources").resolve().as_uri()
        lines.append(f"fmu {comp} {md.coSimulation.modelIdentifier} {md.guid} {uri} {Path(folder).resolve()}")
    for comp in order:
        for name, value in prepared.parameters.get(comp, {}).items():
            var = prepared.variables[comp][name]
            kind = {"Real": "real", "Integer": "integer", "Boolean": "boolean"}[var.type]
            text = repr(float(value)) if kind == "real" else str(int(value))
            lines.append(f"param {comp} {kind} {var.valueReference} {text}")
    for c in prepared.system.connections:
        src = prepared.variables[c.src][c.src_var].valueReference
        dst = prepared.variables[c.dst][c.dst_var].valueReference
        lines.append(f"connect {c.src} {src} {c.dst} {dst}")
    for comp, var in recorded(prepared):
        label = _column(prepared, comp, var).replace(" ", "")  # one token; mapped back in read_csv
        lines.append(f"record {comp} {prepared.variables[comp][var].valueReference} {label}")
    cfg = work / "host.cfg"
    cfg.write_text("\n".join(lines) + "\n")
    return cfg


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns by name, with blanks removed from the names (the host's labels are single tokens)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name.replace(" ", ""): data[:, i] for i, name in enumerate(rows[0])}


def run_host(exe: Path, cfg: Path, env: dict[str, str], timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(exe), str(cfg)], capture_output=True, text=True, env=env, cwd=cfg.parent, timeout=timeout
    )


def assert_host_succeeded(proc: subprocess.CompletedProcess) -> None:
    """Exit code 0 after the host terminated and freed every FMU: nothing else is accepted."""
    log = f"rc={proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    assert proc.returncode == 0, log
    assert proc.stdout.rstrip().endswith("FREED"), log


def python_reference(prepared: PreparedSystem, scheme: str, out: Path, stop: float = STOP_S) -> dict[str, np.ndarray]:
    """The Python master's explicit run of the same system, single BLAS thread like the C host."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        res = run(
            prepared,
            RunOptions(stop=stop, step=STEP_S, coupling=scheme, explicit=True, record="all", progress=False),
            [CsvWriter(out)],
        )
    assert res.ok, res.summary.get("message")
    return read_csv(out)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_c_host_reproduces_python_explicit_master_bit_for_bit(
    host: Path, system: PreparedSystem, tmp_path: Path, scheme: str
) -> None:
    """30 s of the coupled HST boom at beta = 80 deg, h = 0.1 s (300 macro steps), explicit coupling: every
    recorded column of the C host (tip motion, all 62 slopes, thermal loads) equals the Python master's to the
    bit; 60 state round trips (30 get/set, 30 from a serialized copy) are bit-identical; every FMI call returned
    fmi2OK and the host exited 0."""
    out = tmp_path / "c_host.csv"
    cfg = write_config(system, tmp_path, scheme, out)
    proc = run_host(host, cfg, host_env())
    log = f"rc={proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    assert_host_succeeded(proc)
    assert "DONE steps=300" in proc.stdout and "FREED" in proc.stdout, log
    n_checks = 2 * int(STOP_S / STEP_S) // ROLLBACK_EVERY
    assert f"ROLLBACK checks={n_checks} mismatches=0" in proc.stdout, log

    ours = read_csv(out)
    ref = python_reference(system, scheme, tmp_path / "python.csv")
    assert len(ours["time[s]"]) == int(STOP_S / STEP_S) + 1
    assert np.array_equal(ours["time[s]"], ref["time[s]"])
    tip = _column(system, "structure", "tip_V").replace(" ", "")
    assert np.max(np.abs(ref[tip])) > 1e-3  # a real deflection (~ cm after 30 s at beta = 80 deg)
    differ = [name for name in ours if not np.array_equal(ours[name], ref[name])]
    worst = {name: float(np.max(np.abs(ours[name] - ref[name]))) for name in differ}
    assert not differ, f"columns that are not bit-identical (max abs difference): {worst}"


def test_c_host_runs_exit_cleanly_every_time(host: Path, system: PreparedSystem, tmp_path: Path) -> None:
    """10 runs of the C host (5 s of the coupled boom, state round trips every 10th step), with no LD_PRELOAD
    and PATH=/usr/bin:/bin: every run exits 0 (no abort at exit) and writes the same CSV, byte for byte."""
    out = tmp_path / "run.csv"
    cfg = write_config(system, tmp_path, "gauss-seidel", out, stop=5.0)
    first = None
    for i in range(EXIT_RUNS):
        proc = run_host(host, cfg, host_env())
        assert proc.returncode == 0, f"run {i + 1} of {EXIT_RUNS}: rc={proc.returncode}\n{proc.stderr[-2000:]}"
        assert_host_succeeded(proc)
        assert "DONE steps=50" in proc.stdout
        data = out.read_bytes()
        first = first or data
        assert data == first, f"run {i + 1} wrote a different CSV"


def test_c_host_with_a_wrong_python_environment_fails_cleanly(
    host: Path, system: PreparedSystem, tmp_path: Path
) -> None:
    """A configured interpreter that does not exist (``THERMOFLUTTER_PYTHON``) is reported by the FMU's loader
    through the host's logger, naming the path and the variables to set; fmi2Instantiate returns NULL and the
    host exits 1 before any step."""
    cfg = write_config(system, tmp_path, "gauss-seidel", tmp_path / "x.csv", stop=1.0)
    bogus = str(tmp_path / "no-such-env" / "bin" / "python")
    proc = run_host(host, cfg, host_env(**{ENV_PYTHON: bogus}))
    out = proc.stdout + proc.stderr
    assert proc.returncode == 1, out
    assert bogus in out and ENV_PYTHON in out and "THERMOFLUTTER_LIBPYTHON" in out, out
    assert "DONE" not in proc.stdout, out


def test_c_host_stays_interruptible(host: Path, system: PreparedSystem, tmp_path: Path) -> None:
    """The interpreter's initialization inside the FMU does not take the host's Ctrl-C: SIGINT during a run
    stops the C host at once with the default action (the loader keeps the host's SIGINT disposition)."""
    cfg = write_config(system, tmp_path, "gauss-seidel", tmp_path / "x.csv", stop=3000.0, rollback_every=0)
    proc = subprocess.Popen(
        [str(host), str(cfg)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=host_env(), cwd=tmp_path
    )
    try:
        time.sleep(4.0)  # well inside the 3000 s run: the FMUs are instantiated and stepping
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == -signal.SIGINT, (proc.returncode, err[-2000:])


def _requirements(fmu: Path) -> dict[str, str]:
    with zipfile.ZipFile(fmu) as zf:
        text = zf.read("resources/requirements.txt").decode()
    reqs = [line.strip() for line in text.splitlines() if line.strip() and not line.startswith("#")]
    return {re.match(r"[A-Za-z0-9_.\-]+", r).group(0).lower(): r for r in reqs}


@pytest.mark.parametrize("name", FMUS)
def test_fmu_embeds_numpy_and_scipy_requirements_of_pyproject(dist: Path, name: str) -> None:
    """resources/requirements.txt (where ``pythonfmu deploy`` looks first) names numpy and scipy with the
    version ranges of pyproject.toml, and the running environment satisfies them."""
    from packaging.requirements import Requirement

    reqs = _requirements(dist / name)
    assert set(reqs) == {"numpy", "scipy"}
    pyproject = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())
    declared = {Requirement(d).name.lower(): Requirement(d) for d in pyproject["project"]["dependencies"]}
    for pkg, line in reqs.items():
        req = Requirement(line)
        assert req.specifier == declared[pkg].specifier, (line, str(declared[pkg]))
        installed = __import__(pkg).__version__
        assert req.specifier.contains(installed, prereleases=True), (line, installed)


def test_pythonfmu_deploy_reads_the_embedded_requirements_offline(dist: Path) -> None:
    """``pythonfmu deploy -f structure.fmu`` finds resources/requirements.txt and runs ``pip install -r`` on it
    with this interpreter; with PIP_NO_INDEX and PIP_DRY_RUN it stays offline and installs nothing: numpy and
    scipy are reported as already satisfied."""
    env = {**os.environ, "PIP_NO_INDEX": "1", "PIP_DRY_RUN": "1", "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "pythonfmu", "deploy", "-f", str(dist / "structure.fmu")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    for pkg in ("numpy", "scipy"):
        assert re.search(rf"Requirement already satisfied: {pkg}\b", out), out
    assert "Would install" not in out, out


def test_valgrind_finds_no_invalid_access_in_the_c_host(host: Path, system: PreparedSystem, tmp_path: Path) -> None:
    """The C host under valgrind (2 s of the coupled boom, one state round trip, no LD_PRELOAD): exit 0 and no
    invalid read or write, at exit or anywhere else (after the one documented loader false positive of
    tests/valgrind.supp). The stock library's exit path read freed memory in ``finalizePythonInterpreter``
    from ``_dl_fini`` in every C-host run checked."""
    cfg = write_config(system, tmp_path, "gauss-seidel", tmp_path / "x.csv", stop=2.0)
    log = tmp_path / "vg.log"
    proc = run_under_valgrind([str(host), str(cfg)], log, env=host_env(), cwd=tmp_path)
    assert_host_succeeded(proc)
    bad = invalid_accesses(log)
    assert not bad, "\n\n".join(bad[:5])
