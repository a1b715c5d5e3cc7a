"""What each layer of an FMU's ``doStep`` costs: the same steps from the same state through fmpy (ctypes, the
native loader, pythonfmu's C++ call, the facade), through the facade's ``do_step`` called from Python, and the
facade's model step alone (``_step_model``: the FE step with its inputs gathered), side by side in one process, in
alternating rounds.

    python benchmarks/bench_facade_layers.py [--dist dist] [--fmu thermal] [--rounds 7] [--steps 200]

Each timed loop starts from one FMU state taken after the first step (restored through ``fmi2SetFMUstate``), so
the three loops take the same steps with the same Newton iterations. The differences are the layers' costs per
call:

* fmpy ``doStep`` less the facade's ``do_step``: the FMI call (ctypes, the loader's table status, pythonfmu's
  GIL handling, argument conversion and log queue);
* the facade's ``do_step`` less ``_step_model``: the facade (the doStep checks, the outputs the coupling needs
  into the value store, the finiteness checks of inputs and outputs, the on-demand groups marked stale).

In a loop of one FMU alone these are the layers' own costs with warm caches; inside a co-simulation they cost
more, as the FE steps do (docs/performance.md, "Why: the instruction cache").
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time

from bench_loader_overhead import instantiate
from built_systems import built_system


def facade_of(model_id: str) -> object:
    """The one facade instance that pythonfmu created in this process for ``model_id``."""
    found = [o for o in gc.get_objects() if getattr(type(o), "MODEL_ID", None) == model_id and hasattr(o, "do_step")]
    if len(found) != 1:
        raise RuntimeError(f"{len(found)} facade instances of {model_id} in this process (expected 1)")
    return found[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--fmu", default="thermal", choices=("thermal", "thermal_uncoupled", "structure"))
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    fmu = built_system(args.dist).parent / f"{args.fmu}.fmu"
    from fmpy import read_model_description

    model_id = read_model_description(str(fmu)).coSimulation.modelIdentifier
    slave, _, _ = instantiate(fmu, "timed")
    h, n = 0.1, args.steps
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)
    start_state = slave.getFMUstate()
    facade = facade_of(model_id)
    t_start = facade.model.t

    def via_fmi() -> None:
        t = t_start
        for _ in range(n):
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h

    def via_facade() -> None:
        t = t_start
        for _ in range(n):
            if not facade.do_step(t, h):
                raise RuntimeError(f"the facade's do_step refused t = {t} s")
            t += h

    def model_step() -> None:
        for _ in range(n):
            facade._step_model(h)

    loops = {"fmpy doStep": via_fmi, "facade do_step": via_facade, "_step_model": model_step}
    samples: dict[str, list[float]] = {k: [] for k in loops}
    for _ in range(args.rounds):
        for name, loop in loops.items():
            slave.setFMUstate(start_state)
            t0 = time.perf_counter()
            loop()
            samples[name].append((time.perf_counter() - t0) / n * 1e6)
    slave.freeFMUstate(start_state)
    slave.terminate()
    slave.freeInstance()
    med = {k: statistics.median(v) for k, v in samples.items()}
    low = {k: min(v) for k, v in samples.items()}
    print(f"{fmu.name}: µs per call, {n} steps of {h} s from one state, {args.rounds} alternating rounds")
    print(f"{'':<18}{'median':>10}{'lowest':>10}")
    for k in loops:
        print(f"{k:<18}{med[k]:>10.1f}{low[k]:>10.1f}")
    print("layers (median, lowest):")
    print(
        f"  the FMI call     {med['fmpy doStep'] - med['facade do_step']:>8.1f}"
        f"{low['fmpy doStep'] - low['facade do_step']:>10.1f}"
    )
    print(
        f"  the facade       {med['facade do_step'] - med['_step_model']:>8.1f}"
        f"{low['facade do_step'] - low['_step_model']:>10.1f}"
    )
    print(f"  doStep / model step: {med['fmpy doStep'] / med['_step_model']:.3f} (median)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
