"""A non-Python FMI 2.0 host: the C master of ``tests/host/fmi2_host.c`` couples thermal.fmu and structure.fmu
of ``hst_coupled.ssp`` with explicit (one-pass) coupling and must reproduce the Python master's explicit run
(``thermoflutter.runner.run`` with ``RunOptions(explicit=True)``) bit for bit, and its FMU state round trips
(get/set/free and serialize/deserialize) must be bit-identical.

Why bit-identical and not "close": both masters make the same FMI calls in the same order with the same
doubles (same initialization sequence, same time grid t_k = t_(k-1) + h, values passed by value, no
arithmetic on them in the master), and the FMUs run the same Python code on the same numpy/scipy/BLAS in both
processes. Any difference would mean a different call sequence, a lost bit in the value exchange or a
non-deterministic solver, all of which the test is there to catch. Both sides run with one BLAS thread so
that a threaded reduction order cannot differ between the two processes.

The C host is compiled with the machine's C compiler (skipped only if there is none) and run as a subprocess
with ``LD_PRELOAD`` = the libpython of the running interpreter (pythonfmu's library has no ``NEEDED
libpython``; its ``Py*`` symbols must come from the host process) and the running interpreter's ``bin``
folder first on ``PATH`` (the embedded Python finds its prefix, or a venv's ``pyvenv.cfg``, from ``python3``
on ``PATH``), so that it imports the same numpy and scipy as this process. See docs/hosts.md.

Known pythonfmu 0.7 defect, observed here: after the host has written its CSV, printed ``DONE``, terminated and
freed both FMUs and printed ``FREED``, the process intermittently (about 4 runs in 10) aborts at exit with
``free(): corrupted unsorted chunks`` (SIGABRT). gdb puts the abort in ``close_unit_1`` of scipy's bundled
libgfortran during ``_dl_fini``; valgrind shows pythonfmu's ``finalizePythonInterpreter`` destructor (which
also runs ``Py_FinalizeEx`` on a worker thread) reading a pythonfmu object that an earlier exit handler had
already deleted. The tests accept exactly that abort, and only after ``FREED``, with a warning.

The FMUs also embed ``resources/requirements.txt`` (numpy and scipy, the ranges of pyproject.toml) for
``pythonfmu deploy -f X.fmu``; the last tests check it, and run the deploy offline as a pip dry run.
"""

from __future__ import annotations

import csv
import os
import re
import shutil
import signal
import subprocess
import sys
import sysconfig
import tomllib
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim_master.archive import safe_extract
from thermoflutter.runner import RunOptions, run
from thermoflutter.system import PreparedSystem, prepare

HOST_DIR = Path(__file__).resolve().parents[1] / "host"
SETS = ["thermal.beta=80deg"]
STOP_S = 30.0
STEP_S = 0.1
ROLLBACK_EVERY = 10
SINGLE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
EXIT_ABORT = "free(): corrupted unsorted chunks"  # pythonfmu 0.7 teardown at process exit, see the docstring
FMUS = ("thermal.fmu", "thermal_uncoupled.fmu", "structure.fmu")


def c_compiler() -> str | None:
    """The machine's C compiler (``$CC``, ``cc`` or ``gcc``), or None."""
    for cand in (os.environ.get("CC"), "cc", "gcc"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def libpython() -> Path:
    """The shared libpython of the running interpreter (``LIBDIR`` / ``INSTSONAME``, else ``LDLIBRARY``).

    In a venv, sysconfig reports the base installation's library, which is the right one to preload.
    """
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    names = [sysconfig.get_config_var("INSTSONAME"), sysconfig.get_config_var("LDLIBRARY")]
    for name in names:
        if name and (Path(libdir) / name).is_file() and ".so" in name:
            return Path(libdir) / name
    raise AssertionError(
        f"no shared libpython for {sys.executable}: LIBDIR={libdir!r}, INSTSONAME={names[0]!r}, "
        f"LDLIBRARY={names[1]!r}, Py_ENABLE_SHARED={sysconfig.get_config_var('Py_ENABLE_SHARED')!r}. "
        "pythonfmu FMUs in a non-Python host need a Python built with --enable-shared")


def host_env(preload: bool = True) -> dict[str, str]:
    """Environment of the C host: libpython preloaded, this interpreter's environment first on PATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONHOME", "PYTHONPATH", "LD_PRELOAD")}
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env.update(SINGLE_THREAD)
    if preload:
        env["LD_PRELOAD"] = str(libpython())
    return env


@pytest.fixture(scope="module")
def host(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """tests/host/fmi2_host.c compiled into a temporary folder."""
    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc, gcc or $CC) on this machine: cannot build the C FMI host")
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    cmd = [cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", "-o", str(exe),
           str(HOST_DIR / "fmi2_host.c"), "-ldl", "-lm"]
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


def write_config(prepared: PreparedSystem, work: Path, scheme: str, out_csv: Path) -> Path:
    """Extract the FMUs of the SSP into ``work`` and write the host's config: FMUs in coupling order
    (thermal, structure), the SSP parameters with the --set overrides, the connections and the recorded
    variables, all by value reference from the model descriptions (the C host parses no XML)."""
    lines = [f"start 0.0\nstop {STOP_S!r}\nstep {STEP_S!r}\nscheme {scheme}",
             f"rollback_every {ROLLBACK_EVERY}\nserialize 1\nquiet 1\noutput {out_csv}"]
    order = ("thermal", "structure")
    for comp in order:
        fmu = prepared.ssp.fmu_path(comp)
        folder = safe_extract(fmu, work / comp)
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


def run_host(exe: Path, cfg: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([str(exe), str(cfg)], capture_output=True, text=True, env=env, cwd=cfg.parent,
                          timeout=300)


def assert_host_succeeded(proc: subprocess.CompletedProcess) -> None:
    """Exit code 0, or the known pythonfmu exit-time abort, and then only after the host printed FREED."""
    log = f"rc={proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    if proc.returncode == 0:
        return
    after_teardown = proc.stdout.rstrip().endswith("FREED") and "DONE " in proc.stdout
    known = proc.returncode == -signal.SIGABRT and proc.stderr.rstrip().endswith(EXIT_ABORT)
    assert after_teardown and known, log
    warnings.warn(f"C host aborted at process exit after FREED ({EXIT_ABORT!r}): known pythonfmu 0.7 teardown "
                  "defect, results were complete", stacklevel=2)


def python_reference(prepared: PreparedSystem, scheme: str, out: Path) -> dict[str, np.ndarray]:
    """The Python master's explicit run of the same system, single BLAS thread like the C host."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        res = run(prepared, RunOptions(stop=STOP_S, step=STEP_S, coupling=scheme, explicit=True, record="all",
                                       progress=False), out)
    assert res.ok, res.summary.get("message")
    return read_csv(out)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_c_host_reproduces_python_explicit_master_bit_for_bit(host: Path, system: PreparedSystem, tmp_path: Path,
                                                              scheme: str) -> None:
    """30 s of the coupled HST boom at beta = 80 deg, h = 0.1 s (300 macro steps), explicit coupling: every
    recorded column of the C host (tip motion, all 62 slopes, thermal loads) equals the Python master's to the
    bit; 60 state round trips (30 get/set, 30 from a serialized copy) are bit-identical; every FMI call returned
    fmi2OK (exit code 0, or the known abort after FREED)."""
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


def test_c_host_without_libpython_preloaded_fails_cleanly(host: Path, system: PreparedSystem,
                                                          tmp_path: Path) -> None:
    """Without LD_PRELOAD the FMU's library cannot be loaded (its Py* symbols are undefined): the host says so
    and exits with 1 before instantiating anything."""
    cfg = write_config(system, tmp_path, "gauss-seidel", tmp_path / "x.csv")
    proc = run_host(host, cfg, host_env(preload=False))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "dlopen failed" in proc.stderr and "undefined symbol" in proc.stderr, proc.stderr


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
    proc = subprocess.run([sys.executable, "-m", "pythonfmu", "deploy", "-f", str(dist / "structure.fmu")],
                          capture_output=True, text=True, env=env, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    for pkg in ("numpy", "scipy"):
        assert re.search(rf"Requirement already satisfied: {pkg}\b", out), out
    assert "Would install" not in out, out
