"""What the FMUs' native loader costs per FMI call: the same FMU with the loader and with pythonfmu's stock binary,
side by side in one process (fmpy), in alternating rounds so that machine drift cancels.

Per call: ``fmi2GetReal`` of every output, ``fmi2SetReal`` of every input, ``fmi2DoStep`` (0.1 s), and a state
``fmi2GetFMUstate``/``fmi2SetFMUstate``/``fmi2FreeFMUstate`` cycle. The loader adds one indirect call per FMI
function; the table shows whether that is measurable next to pythonfmu's own cost.

    python benchmarks/bench_loader_overhead.py --dist dist [--fmu structure] [--rounds 7] [--calls 2000]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from thermoflutter.app import native_loader


def instantiate(fmu: Path, name: str) -> tuple[FMU2Slave, list[int], list[int]]:
    md = read_model_description(str(fmu))
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    ins = [v.valueReference for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    return slave, outs, ins


def time_calls(slave: FMU2Slave, outs: list[int], ins: list[int], calls: int, t: list[float]) -> dict[str, float]:
    """Microseconds per call of each operation."""
    res = {}
    start = time.perf_counter()
    for _ in range(calls):
        slave.getReal(outs)
    res["getReal (all outputs)"] = (time.perf_counter() - start) / calls * 1e6
    values = [0.0] * len(ins)
    start = time.perf_counter()
    for _ in range(calls):
        slave.setReal(ins, values)
    res["setReal (all inputs)"] = (time.perf_counter() - start) / calls * 1e6
    steps = max(1, calls // 10)
    start = time.perf_counter()
    for _ in range(steps):
        slave.doStep(currentCommunicationPoint=t[0], communicationStepSize=0.1)
        t[0] += 0.1
    res["doStep 0.1 s"] = (time.perf_counter() - start) / steps * 1e6
    start = time.perf_counter()
    for _ in range(steps):
        state = slave.getFMUstate()
        slave.setFMUstate(state)
        slave.freeFMUstate(state)
    res["state get/set/free"] = (time.perf_counter() - start) / steps * 1e6
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--fmu", default="structure", choices=("thermal", "thermal_uncoupled", "structure"))
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--calls", type=int, default=2000)
    args = ap.parse_args()
    fmu = Path(args.dist) / f"{args.fmu}.fmu"
    if native_loader.describe_binary(fmu)["binary"] != "loader":
        print(f"{fmu} does not carry the loader: rebuild with a C compiler", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        stock = native_loader.stock_copy(fmu, Path(tmp) / fmu.name)
        variants = {"loader": instantiate(fmu, "with_loader"), "stock": instantiate(stock, "stock")}
        clocks = {k: [0.0] for k in variants}
        samples: dict[str, dict[str, list[float]]] = {k: {} for k in variants}
        for _ in range(args.rounds):
            for name, (slave, outs, ins) in variants.items():
                for op, us in time_calls(slave, outs, ins, args.calls, clocks[name]).items():
                    samples[name].setdefault(op, []).append(us)
        for slave, _, _ in variants.values():
            slave.terminate()
            slave.freeInstance()
    print(f"{fmu.name}: microseconds per call, median of {args.rounds} alternating rounds")
    print(f"{'operation':<26}{'loader':>10}{'stock':>10}{'loader / stock':>16}")
    for op in samples["loader"]:
        a, b = statistics.median(samples["loader"][op]), statistics.median(samples["stock"][op])
        print(f"{op:<26}{a:>10.2f}{b:>10.2f}{a / b:>16.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
