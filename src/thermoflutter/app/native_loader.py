"""The FMUs' native loader (``fmus/native/fmu_loader.c``): compiled by ``thermoflutter build`` with the
machine's C compiler and installed in every FMU in front of pythonfmu's stock library.

Layout of ``binaries/linux64/`` in an FMU that carries the loader:

* ``<modelIdentifier>.so``: the loader (what every FMI host loads);
* ``libpythonfmu-export.so``: pythonfmu's stock library, unchanged (the loader forwards to it);
* ``python-environment.cfg``: the libpython and the interpreter of the Python environment the FMU was built
  in, for hosts without Python (overridable by ``THERMOFLUTTER_LIBPYTHON`` and ``THERMOFLUTTER_PYTHON``).

Why: docs/hosts.md, "Why a loader". Without a C compiler the build keeps the stock binary and warns.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

LOADER_ID = b"thermoflutter-fmu-loader 1"  # the marker string compiled into the loader (fmu_loader.c)
STOCK_NAME = "libpythonfmu-export.so"
CONFIG_NAME = "python-environment.cfg"
PLATFORM_DIR = "binaries/linux64"
ENV_LIBPYTHON = "THERMOFLUTTER_LIBPYTHON"
ENV_PYTHON = "THERMOFLUTTER_PYTHON"
CFLAGS = (
    "-std=gnu11",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-fPIC",
    "-shared",
    "-fvisibility=hidden",
    "-Wl,-z,nodelete",
)
LIBS = ("-ldl", "-lpthread")


class LoaderBuildError(RuntimeError):
    pass


def loader_source(root: Path) -> Path:
    return root / "fmus" / "native" / "fmu_loader.c"


def c_compiler() -> str | None:
    """The machine's C compiler: ``$CC``, else ``cc``, else ``gcc``; None when there is none."""
    for cand in (os.environ.get("CC"), "cc", "gcc"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def compile_loader(root: Path, out: Path, compiler: str | None = None) -> Path:
    """Compile the loader into ``out`` (a shared library). Raises :class:`LoaderBuildError` with the
    compiler's message on failure."""
    cc = compiler or c_compiler()
    if cc is None:
        raise LoaderBuildError("no C compiler ($CC, cc or gcc)")
    src = loader_source(root)
    cmd = [cc, *CFLAGS, "-I", str(src.parent), "-o", str(out), str(src), *LIBS]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 or not out.is_file():
        raise LoaderBuildError(f"{' '.join(cmd)} failed:\n{proc.stdout}{proc.stderr}")
    return out


@dataclass(frozen=True)
class PythonEnvironment:
    """The Python a host without Python must load to run the FMU: the shared libpython and the
    interpreter (a venv's ``bin/python``: Python derives the standard library and the venv's site-packages
    from it)."""

    libpython: str
    python: str

    def config_text(self) -> str:
        return (
            f"# The Python environment this FMU was built in (thermoflutter build), used by hosts without Python.\n"
            f"# Override with {ENV_LIBPYTHON}=<libpython3.x.so> and {ENV_PYTHON}=<env>/bin/python;\n"
            "# the environment needs numpy and scipy (resources/requirements.txt).\n"
            f"libpython = {self.libpython}\npython = {self.python}\n"
        )


def build_python_environment() -> PythonEnvironment:
    """The running interpreter's environment: ``sysconfig``'s ``LIBDIR``/``INSTSONAME`` (in a venv, the base
    installation's library) and ``sys.executable`` as invoked (not resolved: a venv's ``bin/python`` is a
    symlink to the base interpreter, and resolving it would lose the venv)."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    lib = ""
    for name in (sysconfig.get_config_var("INSTSONAME"), sysconfig.get_config_var("LDLIBRARY")):
        if name and ".so" in name and (Path(libdir) / name).is_file():
            lib = str(Path(libdir) / name)
            break
    return PythonEnvironment(libpython=lib, python=os.path.abspath(sys.executable))


def model_identifier(model_description: bytes) -> str | None:
    """The co-simulation ``modelIdentifier`` of a ``modelDescription.xml`` (None without ``CoSimulation``)."""
    cs = ET.fromstring(model_description).find("CoSimulation")
    return cs.get("modelIdentifier") if cs is not None else None


def install_loader(fmu: Path, loader: Path, env: PythonEnvironment) -> None:
    """Put the loader in front of the stock library of ``fmu`` (rewritten in place)."""
    with zipfile.ZipFile(fmu) as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    model_id = model_identifier(members["modelDescription.xml"])
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", model_id or ""):
        raise LoaderBuildError(f"{fmu.name}: unexpected modelIdentifier {model_id!r}")
    entry = f"{PLATFORM_DIR}/{model_id}.so"
    if entry not in members:
        raise LoaderBuildError(f"{fmu.name}: no {entry} to put the loader in front of")
    if LOADER_ID in members[entry]:
        raise LoaderBuildError(f"{fmu.name}: {entry} already is the loader")
    members[f"{PLATFORM_DIR}/{STOCK_NAME}"] = members[entry]
    members[entry] = loader.read_bytes()
    members[f"{PLATFORM_DIR}/{CONFIG_NAME}"] = env.config_text().encode()
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            if name.endswith(".so"):
                info.external_attr = 0o755 << 16
            zf.writestr(info, data)
    tmp.replace(fmu)


def stock_copy(fmu: Path, out: Path) -> Path:
    """A copy of ``fmu`` with pythonfmu's stock library back as its ``<modelIdentifier>.so`` and no loader
    files: the FMU as pythonfmu alone builds it (for comparisons with the loader, benchmarks/bench_host_exit.py)."""
    stock_entry = f"{PLATFORM_DIR}/{STOCK_NAME}"
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        model_id = model_identifier(src.read("modelDescription.xml"))
        stock = src.read(stock_entry)
        for item in src.infolist():
            if item.filename in (stock_entry, f"{PLATFORM_DIR}/{CONFIG_NAME}"):
                continue
            data = stock if item.filename == f"{PLATFORM_DIR}/{model_id}.so" else src.read(item.filename)
            dst.writestr(item, data)
    return out


def inspect_binary(fmu: Path) -> tuple[dict[str, str], list[str]]:
    """Which linux64 binary an FMU carries, and the problems ``thermoflutter validate`` counts, from one read of
    the archive: ``({"binary": "loader"|"stock"|"none", "detail": ..., ...}, problems)``. A loader build
    reports the stock library's sha256 and the recorded Python environment; its problems are a missing stock
    library or configuration."""
    with zipfile.ZipFile(fmu) as zf:
        names = set(zf.namelist())
        model_id = model_identifier(zf.read("modelDescription.xml"))
        entry = f"{PLATFORM_DIR}/{model_id}.so"
        if model_id is None or entry not in names:
            return {"binary": "none", "detail": f"no {entry}"}, []
        if LOADER_ID not in zf.read(entry):
            return {
                "binary": "stock",
                "detail": "pythonfmu's stock library: needs LD_PRELOAD of libpython in hosts without Python "
                "and can abort at exit (docs/hosts.md); rebuild with a C compiler",
            }, []
        out = {"binary": "loader", "detail": f"thermoflutter loader in front of {STOCK_NAME}"}
        problems = [
            f"the loader's {PLATFORM_DIR}/{name} is missing"
            for name in (STOCK_NAME, CONFIG_NAME)
            if f"{PLATFORM_DIR}/{name}" not in names
        ]
        stock = f"{PLATFORM_DIR}/{STOCK_NAME}"
        if stock in names:
            out["stock_sha256"] = hashlib.sha256(zf.read(stock)).hexdigest()
        cfg = f"{PLATFORM_DIR}/{CONFIG_NAME}"
        if cfg in names:
            for line in zf.read(cfg).decode().splitlines():
                key, sep, value = line.partition("=")
                if sep and not key.strip().startswith("#"):
                    out[key.strip()] = value.strip()
        return out, problems


def describe_binary(fmu: Path) -> dict[str, str]:
    """The description part of :func:`inspect_binary`."""
    return inspect_binary(fmu)[0]
