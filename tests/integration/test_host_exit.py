"""The FMUs as shipped, in hosts that are not ours: clean exits, the Compliance Checker, valgrind.

pythonfmu 0.7's native library corrupts the heap at process exit (a static ``shared_ptr`` destroyed before the
library destructor assigns to it); the FMUs' loader (fmus/native/fmu_loader.c) releases the interpreter state
from an ``atexit`` handler first (docs/hosts.md, "Why a loader"). These tests run the FMUs the way users do and
judge every process by its exit code, and by valgrind where it is installed, since a clean exit code alone can
hide the invalid access (whether it aborts depends on the heap layout).

* ``FMUCHECK``: path of the FMI Compliance Checker; by default ``../shared/tools/fmuCheck.linux64`` beside the
  project, if present. Without it the checker test is skipped with a message.
* ``THERMOFLUTTER_EXIT_RUNS``: processes per fmpy loop (default 10; ``benchmarks/bench_host_exit.py`` runs the
  long loops and compares with the stock binary).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
from valgrind_check import invalid_accesses, run_under_valgrind

from thermoflutter.app import build as build_module
from thermoflutter.app import native_loader

ROOT = Path(__file__).resolve().parents[2]
FMUS = ("thermal", "thermal_uncoupled", "structure", "bus")
EXIT_RUNS = int(os.environ.get("THERMOFLUTTER_EXIT_RUNS", "10"))

# a plain fmpy process: the three FMUs together, steps, state get/set/free, terminate, free
LOAD_THREE = textwrap.dedent("""
    import shutil, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    dist, steps = sys.argv[1], int(sys.argv[2])
    slaves = []
    for name in ("thermal", "thermal_uncoupled", "structure"):
        path = f"{dist}/{name}.fmu"
        md = read_model_description(path)
        folder = extract(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        s.instantiate(); s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
        slaves.append((s, folder))
    for k in range(steps):
        for s, _ in slaves:
            s.doStep(currentCommunicationPoint=k * 0.1, communicationStepSize=0.1)
    for s, _ in slaves:
        state = s.getFMUstate(); s.setFMUstate(state); s.freeFMUstate(state)
    for s, folder in slaves:
        s.terminate(); s.freeInstance(); shutil.rmtree(folder, ignore_errors=True)
    print("done", flush=True)
""")

SIMULATE_ONE = "import sys\nfrom fmpy import simulate_fmu\nr = simulate_fmu(sys.argv[1])\nprint('done', len(r))\n"


def _python_env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONHOME", "PYTHONPATH")}


def _run(
    args: list[str], cwd: Path, env: dict[str, str] | None = None, timeout: float = 300
) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, cwd=cwd, env=env or _python_env(), timeout=timeout)


def _failures(procs: list[subprocess.CompletedProcess]) -> list[str]:
    return [
        f"run {i + 1}: rc={p.returncode} {p.stderr.strip().splitlines()[-1:] if p.stderr.strip() else ''}"
        for i, p in enumerate(procs)
        if p.returncode != 0 or "done" not in p.stdout
    ]


def test_every_fmu_carries_the_loader(dist: Path) -> None:
    """The build installed the loader: ``<modelIdentifier>.so`` is ours (only FMI functions exported), the stock
    library is beside it unchanged, and the recorded Python is this test session's environment."""
    import pythonfmu

    stock = Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64"
    stock_sha = hashlib.sha256((stock / "libpythonfmu-export.so").read_bytes()).hexdigest()
    for name in FMUS:
        info = native_loader.describe_binary(dist / f"{name}.fmu")
        assert info["binary"] == "loader", info
        assert info["stock_sha256"] == stock_sha
        assert info["python"] == os.path.abspath(sys.executable)
        assert Path(info["libpython"]).is_file()


def test_loader_exports_only_the_fmi_functions(dist: Path, tmp_path: Path) -> None:
    """The loader's dynamic symbol table holds the FMI 2.0 functions and, besides them, only the entry through
    which a facade shares its value table (``nm -D``)."""
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("no nm (binutils) on this machine")
    with zipfile.ZipFile(dist / "structure.fmu") as zf:
        (tmp_path / "loader.so").write_bytes(zf.read("binaries/linux64/ThermoflutterStructure.so"))
    out = subprocess.run(
        [nm, "-D", "--defined-only", str(tmp_path / "loader.so")], capture_output=True, text=True, check=True
    ).stdout
    names = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert "thermoflutter_share_values" in names
    names.discard("thermoflutter_share_values")
    assert names and all(n.startswith("fmi2") for n in names), sorted(names)
    assert {"fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2SerializeFMUstate"} <= names
    assert len(names) == 34  # the common and co-simulation functions of FMI 2.0


def test_build_without_a_c_compiler_keeps_the_stock_binary_with_a_warning(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setattr(native_loader, "c_compiler", lambda: None)
    messages: list[str] = []
    assert build_module.compile_loader_or_warn(ROOT, tmp_path, messages.append) is None
    assert len(messages) == 1 and "no C compiler" in messages[0] and "LD_PRELOAD" in messages[0]


def test_validate_reports_a_stock_binary(dist: Path, tmp_path: Path) -> None:
    """An FMU rebuilt with the stock library as its binary is reported as such by ``describe_binary`` (what
    ``thermoflutter validate`` prints), and the stock library inside it is the one the loader forwarded to."""
    stock_fmu = native_loader.stock_copy(dist / "structure.fmu", tmp_path / "structure_stock.fmu")
    info = native_loader.describe_binary(stock_fmu)
    assert info["binary"] == "stock" and "LD_PRELOAD" in info["detail"]
    with zipfile.ZipFile(stock_fmu) as zf, zipfile.ZipFile(dist / "structure.fmu") as orig:
        assert zf.read("binaries/linux64/ThermoflutterStructure.so") == orig.read(
            f"binaries/linux64/{native_loader.STOCK_NAME}"
        )
        assert not any(n.endswith((native_loader.STOCK_NAME, native_loader.CONFIG_NAME)) for n in zf.namelist())


def test_fmpy_processes_loading_three_fmus_exit_cleanly(dist: Path, tmp_path: Path) -> None:
    """``EXIT_RUNS`` plain fmpy processes (the three FMUs in one process, 5 steps, state get/set/free,
    terminate, free): every one exits 0."""
    script = tmp_path / "load_three.py"
    script.write_text(LOAD_THREE)
    procs = [_run([sys.executable, str(script), str(dist), "5"], tmp_path) for _ in range(EXIT_RUNS)]
    assert not _failures(procs), _failures(procs)


def test_fmpy_simulate_fmu_processes_exit_cleanly(dist: Path, tmp_path: Path) -> None:
    """``EXIT_RUNS`` processes that each run ``fmpy.simulate_fmu("thermal.fmu")`` with its defaults: every one
    exits 0, and the run follows the DefaultExperiment (0 to 100 s at the 0.1 s step, 1001 rows)."""
    script = tmp_path / "simulate_one.py"
    script.write_text(SIMULATE_ONE)
    procs = [_run([sys.executable, str(script), str(dist / "thermal.fmu")], tmp_path) for _ in range(EXIT_RUNS)]
    assert not _failures(procs), _failures(procs)
    assert procs[0].stdout.split() == ["done", "1001"], procs[0].stdout


# ------------------------------------------------------------------------------ FMI Compliance Checker
def fmucheck() -> Path | None:
    """``$FMUCHECK``, else ``../shared/tools/fmuCheck.linux64`` beside the project; None when absent."""
    cand = os.environ.get("FMUCHECK") or str(ROOT.parent / "shared" / "tools" / "fmuCheck.linux64")
    path = Path(cand)
    return path if path.is_file() and os.access(path, os.X_OK) else None


@pytest.mark.parametrize("name", FMUS)
def test_fmu_compliance_checker_passes_without_preload(dist: Path, tmp_path: Path, name: str) -> None:
    """fmuCheck with its defaults (the FMU's DefaultExperiment), no LD_PRELOAD and PATH=/usr/bin:/bin, twice
    per FMU (the second time to a stop time of 10 s, ``-s 10``: a second load and exit, in a tenth of the
    time): exit code 0, ``0 Warning(s)`` and ``0 Error(s)``, and a result up to the stop time (the
    DefaultExperiment's 100 s the first time)."""
    checker = fmucheck()
    if checker is None:
        pytest.skip(
            "FMI Compliance Checker not found: set FMUCHECK=/path/to/fmuCheck.linux64 "
            "(../shared/tools/ has a build for linux64)"
        )
    env = {**_python_env(), "PATH": "/usr/bin:/bin"}
    env.pop("VIRTUAL_ENV", None)
    for run in range(2):
        out = tmp_path / f"{name}_{run}.csv"
        stop = ["-s", "10"] if run else []
        proc = _run([str(checker), *stop, "-o", str(out), str(dist / f"{name}.fmu")], tmp_path, env=env)
        text = proc.stdout + proc.stderr
        assert proc.returncode == 0, f"run {run + 1}: rc={proc.returncode}\n{text[-3000:]}"
        assert "0 Warning(s)" in text and "0 Error(s)" in text, text[-3000:]
        last = out.read_text().strip().splitlines()[-1]
        assert float(last.split(",")[0]) == pytest.approx(10.0 if run else 100.0)


# ------------------------------------------------------------------------------ valgrind
def test_valgrind_finds_no_invalid_access_in_an_fmpy_process(dist: Path, tmp_path: Path) -> None:
    """An fmpy process with the three FMUs under valgrind: no invalid read or write anywhere (after the one
    documented loader false positive of tests/valgrind.supp), in particular none at exit (the stock library's
    was in ``finalizePythonInterpreter`` from ``_dl_fini``)."""
    script = tmp_path / "load_three.py"
    script.write_text(LOAD_THREE)
    log = tmp_path / "vg.log"
    proc = run_under_valgrind([sys.executable, str(script), str(dist), "2"], log, cwd=tmp_path, env=_python_env())
    assert proc.returncode == 0 and "done" in proc.stdout, proc.stderr[-3000:]
    bad = invalid_accesses(log)
    assert not bad, "\n\n".join(bad[:5])
