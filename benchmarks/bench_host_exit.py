"""Exit-time aborts of the FMUs in third-party hosts: the thermoflutter loader against pythonfmu's stock binary,
side by side in one run.

For every host setup, N processes are run with each binary and every process that does not exit 0 (or does
not finish its work) is counted:

* fmpy, one ``simulate_fmu("thermal.fmu")`` per process;
* fmpy, the three FMUs in one process with state get/set/free (``tests/integration/test_host_exit.py``);
* the FMI Compliance Checker on each FMU (``$FMUCHECK`` or ../shared/tools/fmuCheck.linux64);
* the project's C host (tests/host/fmi2_host.c), 5 s of the coupled boom with state round trips.

The loader runs with no ``LD_PRELOAD`` and ``PATH=/usr/bin:/bin``; the stock binary in non-Python hosts needs
(and gets) ``LD_PRELOAD`` of libpython and the environment's ``bin`` first on ``PATH`` (its only way to load).
Two processes run at a time.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_host_exit.py --dist dist [--simulate 200 --load3 100 --fmucheck 10 \
        --c-host 30 --c-host-stop 30]

(one BLAS thread: the C host output is compared bit for bit with the Python master run in this process)
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from test_c_host import HOST_DIR, NATIVE_DIR, python_reference, read_csv, write_config  # noqa: E402
from test_host_exit import LOAD_THREE, SIMULATE_ONE, fmucheck  # noqa: E402

from thermoflutter.app import native_loader  # noqa: E402
from thermoflutter.io.system import prepare  # noqa: E402

FMUS = ("thermal", "thermal_uncoupled", "structure")
ABORT_RX = re.compile(r"corrupted[a-z -]*|free\(\)[a-z :-]*|double free[a-z ]*|Segmentation fault|undefined symbol")


def environments() -> dict[str, dict[str, str]]:
    base = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONHOME", "PYTHONPATH")}
    bare = {**base, "PATH": "/usr/bin:/bin"}
    bare.pop("VIRTUAL_ENV", None)
    lib = native_loader.build_python_environment().libpython
    preload = {**base, "LD_PRELOAD": lib, "PATH": os.path.dirname(sys.executable) + os.pathsep + base["PATH"]}
    return {"python": base, "loader": bare, "stock": preload}


def run_many(cmds: list[tuple[list[str], dict[str, str], Path]], markers: tuple[str, ...]) -> tuple[int, str]:
    """Run the commands two at a time; the number that failed (exit code not 0, or a marker missing from the
    output) and the first failure's message."""

    def one(item: tuple[list[str], dict[str, str], Path]) -> tuple[bool, str]:
        cmd, env, cwd = item
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd, timeout=600)
        ok = p.returncode == 0 and all(m in p.stdout + p.stderr for m in markers)
        m = ABORT_RX.search(p.stderr + p.stdout)
        return ok, f"rc={p.returncode} {m.group(0) if m else ''}".strip()

    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(one, cmds))
    bad = [msg for ok, msg in results if not ok]
    return len(bad), bad[0] if bad else ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--simulate", type=int, default=200, help="fmpy simulate_fmu processes per binary")
    ap.add_argument("--load3", type=int, default=100, help="fmpy three-FMU processes per binary")
    ap.add_argument("--fmucheck", type=int, default=10, help="Compliance Checker runs per FMU and binary")
    ap.add_argument("--c-host", type=int, default=30, help="C host runs per binary")
    ap.add_argument("--c-host-stop", type=float, default=30.0, help="simulated time of each C host run [s]")
    args = ap.parse_args()
    dist = Path(args.dist).resolve()
    env = environments()
    rows: list[tuple[str, str, str, float]] = []
    with tempfile.TemporaryDirectory(prefix="tf_exit_") as tmp:
        work = Path(tmp)
        variants = {"loader": dist, "stock": work / "stock"}
        variants["stock"].mkdir()
        for name in FMUS:
            native_loader.stock_copy(dist / f"{name}.fmu", variants["stock"] / f"{name}.fmu")
        (work / "simulate_one.py").write_text(SIMULATE_ONE)
        (work / "load_three.py").write_text(LOAD_THREE)

        def row(label: str, make: callable, n: int, markers: tuple[str, ...]) -> None:
            if n <= 0:
                return
            out = []
            t0 = time.perf_counter()
            for variant, folder in variants.items():
                bad, msg = run_many([make(variant, folder, i) for i in range(n)], markers)
                out.append(f"{bad}/{n}" + (f" ({msg})" if msg else ""))
            rows.append((label, out[0], out[1], time.perf_counter() - t0))
            print(f"{label:<44} loader {out[0]:<28} stock {out[1]}", flush=True)

        py = sys.executable
        row(
            "fmpy: simulate_fmu(thermal.fmu)",
            lambda v, f, i: ([py, str(work / "simulate_one.py"), str(f / "thermal.fmu")], env["python"], work),
            args.simulate,
            ("done",),
        )
        row(
            "fmpy: three FMUs, state get/set/free",
            lambda v, f, i: ([py, str(work / "load_three.py"), str(f), "5"], env["python"], work),
            args.load3,
            ("done",),
        )
        checker = fmucheck()
        if checker is None:
            print("FMI Compliance Checker not found (FMUCHECK): skipped")
        else:
            for name in FMUS:
                row(
                    f"fmuCheck -h 0.1 -s 10 {name}.fmu",
                    lambda v, f, i, name=name: (
                        [str(checker), "-h", "0.1", "-s", "10", "-o", os.devnull, str(f / f"{name}.fmu")],
                        env[v],
                        work,
                    ),
                    args.fmucheck,
                    ("0 Warning(s)", "0 Error(s)"),
                )
        if args.c_host > 0:
            exe = work / "fmi2_host"
            subprocess.run(
                [
                    native_loader.c_compiler(),
                    "-std=c99",
                    "-O2",
                    "-I",
                    str(NATIVE_DIR),
                    "-o",
                    str(exe),
                    str(HOST_DIR / "fmi2_host.c"),
                    "-ldl",
                    "-lm",
                ],
                check=True,
            )
            system = prepare(dist / "hst_coupled.ssp", ["thermal.beta=80deg"])
            cfgs: dict[tuple[str, int], Path] = {}
            for variant in variants:
                for i in range(args.c_host):  # a folder per run: two runs at a time must not share files
                    vdir = work / f"c_{variant}_{i}"
                    vdir.mkdir()
                    cfgs[variant, i] = write_config(
                        system, vdir, "gauss-seidel", vdir / "out.csv", stop=args.c_host_stop
                    )
                    if variant == "stock":  # the stock library back in the binary's place, after extraction
                        for comp in ("thermal", "structure"):
                            lib = vdir / comp / native_loader.PLATFORM_DIR
                            ident = next(p for p in lib.glob("*.so") if p.name != native_loader.STOCK_NAME)
                            ident.write_bytes((lib / native_loader.STOCK_NAME).read_bytes())
            row(
                f"C host (tests/host), {args.c_host_stop:g} s, state round trips",
                lambda v, f, i: ([str(exe), str(cfgs[v, i])], env[v], cfgs[v, i].parent),
                args.c_host,
                ("FREED",),
            )
            outputs = {
                hashlib.sha256((cfg.parent / "out.csv").read_bytes()).hexdigest()
                for cfg in cfgs.values()
                if (cfg.parent / "out.csv").is_file()
            }
            print(f"C host CSVs: {len(outputs)} distinct output(s) over all {len(cfgs)} runs of both binaries")
            ours = read_csv(cfgs["loader", 0].parent / "out.csv")
            ref = python_reference(system, "gauss-seidel", work / "python.csv", stop=args.c_host_stop)
            differ = [k for k in ours if not (k in ref and np.array_equal(ours[k], ref[k]))]
            print(
                f"C host vs the Python master's explicit run: {len(ours) - len(differ)} of {len(ours)} columns "
                f"bit-identical" + (f"; differing: {differ[:5]}" if differ else "")
            )
            system.close()
    print()
    print(
        "| host | thermoflutter loader (no LD_PRELOAD, PATH=/usr/bin:/bin) | stock pythonfmu binary (LD_PRELOAD) "
        "| time [s] |"
    )
    print("|---|---|---|---|")
    for label, a, b, t in rows:
        print(f"| {label} | {a} | {b} | {t:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
