"""Python bytecodes per macro step of the HST co-simulation (beta = 80 deg) against the FE floor's, by function
(issue 14).

    python benchmarks/count_bytecodes.py [--dist dist] [--steps 100] [--rows 40]

A deterministic, function-level companion of ``count_instructions.py``: ``sys.settrace`` with opcode events counts
every bytecode the interpreter executes, and the calls, in each Python function, from the 51st macro step of an
in-process run (``thermoflutter.simulate``: the master, the runner with its CSV, and the FMUs' Python through
pythonfmu and the native loader) for ``--steps`` steps; the floor is the same count for two thermal + beam steps in
process (``fe_floor.floor_models``). Python's work scales with these counts (some 60–120 instructions of the CPU per
bytecode); what a bytecode calls in C (numpy, BLAS) is not in them. The table lists each function's bytecodes per
step in the co-simulation and in the floor, largest excess first.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path
from types import FrameType
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from built_systems import built_system  # noqa: E402
from fe_floor import floor_models  # noqa: E402

Key = tuple[str, str]
WARM_STEPS = 50


class BytecodeCounter:
    """Bytecodes and calls per (file, function) while it is installed with :meth:`start`."""

    def __init__(self) -> None:
        self.ops: collections.Counter[Key] = collections.Counter()
        self.calls: collections.Counter[Key] = collections.Counter()

    @staticmethod
    def key(frame: FrameType) -> Key:
        code = frame.f_code
        return "/".join(Path(code.co_filename).parts[-2:]), code.co_qualname

    def _trace(self, frame: FrameType, event: str, arg: Any) -> Any:
        if event == "opcode":
            self.ops[self.key(frame)] += 1
        elif event == "call":
            frame.f_trace_opcodes = True
            self.calls[self.key(frame)] += 1
        return self._trace

    def start(self) -> None:
        sys.settrace(self._trace)

    @staticmethod
    def stop() -> None:
        sys.settrace(None)


def count_cosim(ssp: str, steps: int) -> BytecodeCounter:
    """Counts over ``steps`` macro steps of the co-simulation, after ``WARM_STEPS``."""
    import cosim_master.time_control as time_control
    from thermoflutter import simulate

    counter = BytecodeCounter()
    original = time_control.TimeControl.step
    index = 0

    def step(self: Any, *args: Any, **kwargs: Any) -> Any:
        nonlocal index
        index += 1
        if index == WARM_STEPS + 1:
            counter.start()
        elif index == WARM_STEPS + steps + 1:
            counter.stop()
        return original(self, *args, **kwargs)

    time_control.TimeControl.step = step  # type: ignore[method-assign]
    try:
        simulate(ssp, 0.1 * (WARM_STEPS + steps + 1), 0.1, parameters={"thermal.beta": "80deg"})
    finally:
        counter.stop()
        time_control.TimeControl.step = original  # type: ignore[method-assign]
    return counter


def count_floor(steps: int, passes: float = 2.0) -> BytecodeCounter:
    """Counts over ``steps`` x ``passes`` thermal + beam steps in process (``passes`` a whole number)."""
    th, z, beam, loads = floor_models()
    counter = BytecodeCounter()
    counter.start()
    for _ in range(int(steps * passes)):
        th.step(0.1, z, z)
        beam.step(0.1, loads)
    counter.stop()
    return counter


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--rows", type=int, default=40)
    args = ap.parse_args()
    n = args.steps
    cosim = count_cosim(str(built_system(args.dist)), n)
    floor = count_floor(n)
    total_c, total_f = sum(cosim.ops.values()) / n, sum(floor.ops.values()) / n
    calls_c, calls_f = sum(cosim.calls.values()) / n, sum(floor.calls.values()) / n
    print(f"HST, beta = 80 deg, {n} macro steps after {WARM_STEPS}; floor: 2 thermal + beam steps per macro step\n")
    print(f"{'':44} {'bytecodes':>10} {'calls':>7}")
    print(f"{'co-simulation per macro step':44} {total_c:>10.0f} {calls_c:>7.1f}")
    print(f"{'FE floor per macro step':44} {total_f:>10.0f} {calls_f:>7.1f}")
    print(f"{'ratio':44} {total_c / total_f:>10.2f} {calls_c / calls_f:>7.2f}\n")
    by_file: collections.Counter[str] = collections.Counter()
    for (file, _), ops in cosim.ops.items():
        by_file[file] += ops - floor.ops.get((file, _), 0)
    print(f"{'excess bytecodes per step':>26}  file")
    for file, ops in by_file.most_common(12):
        print(f"{ops / n:>26.0f}  {file}")
    excess = {k: cosim.ops[k] - floor.ops.get(k, 0) for k in cosim.ops}
    print(f"\n{'co-sim':>8} {'floor':>8} {'calls':>6}  function (largest excess first)")
    for k in sorted(excess, key=lambda k: -excess[k])[: args.rows]:
        print(f"{cosim.ops[k] / n:>8.0f} {floor.ops.get(k, 0) / n:>8.0f} {cosim.calls[k] / n:>6.1f}  {k[0]}:{k[1]}")


if __name__ == "__main__":
    main()
