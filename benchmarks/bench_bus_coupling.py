"""The boom <-> bus loop against the bus's inertia (docs/spacecraft.md, "Coupling"): for each ratio J / I_boom
(I_boom: the boom's rigid inertia about the clamp, 68.3 kg m^2 for HST with its tip mass), side by side,

* the explicit schemes: the predicted amplification per step of explicit Gauss-Seidel
  (thermoflutter.analysis.bus_coupling.explicit_amplification) and the growth per step measured in the explicit
  Gauss-Seidel and Jacobi co-simulations through the FMUs;
* the iterative schemes: the predicted contraction of plain Gauss-Seidel passes and the passes per step measured
  with no acceleration, Aitken and IQN-ILS, and IQN-ILS's largest deviation from the monolithic reference;
* the explicit-stability threshold: the ratio where the predicted amplification crosses 1 (bisection).

HST boom with modal damping zeta (default 0.5 %), a free bus (Kp = Kd = 0, r_attach = 0), sun at beta = 30 deg,
macro step 0.1 s.

    python benchmarks/bench_bus_coupling.py [--dist dist] [--stop 200] [--zeta 0.005]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from built_systems import built_system

from beam_fe import BeamModel, BeamParams
from bus_dynamics import BusModel, BusParams
from thermoflutter import simulate
from thermoflutter.analysis.bus_coupling import explicit_amplification, gauss_seidel_contraction

RATIOS = (0.002, 0.005, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0)
STEP = 0.1
# the coupling tolerance of the iterative runs: the bus -> structure field has a rounding floor of 5e-10 to 1e-8
# for a light bus (measured: J = 0.1 I_boom stalls at 5e-10, 0.005 I_boom at 1e-8), so a tighter rtol can stall
RTOL = 1e-8


def growth_per_step(t: np.ndarray, deviation: np.ndarray, window: float = 5.0) -> float:
    """exp(h d ln(envelope)/dt) of a deviation history: the slope of the log of its maxima over windows of
    ``window`` seconds, fitted over the second half of the run (1: bounded)."""
    edges = np.arange(t[0], t[-1] + window, window)
    peaks, mids = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = (t >= a) & (t < b)
        if sel.any() and t[sel][0] >= 0.5 * t[-1]:
            peaks.append(max(float(np.max(deviation[sel])), 1e-300))
            mids.append(0.5 * (a + b))
    if len(peaks) < 3:
        return math.nan
    slope = np.polyfit(mids, np.log(peaks), 1)[0]
    return float(math.exp(slope * STEP))


def predicted_passes(contraction: float) -> float:
    """Passes of plain Gauss-Seidel to reach RTOL from an O(1) relative first error, plus the pass that measures
    it: 1 + ln(RTOL) / ln(contraction) (inf when it does not contract)."""
    return 1.0 + math.log(RTOL) / math.log(contraction) if 0.0 < contraction < 1.0 else math.inf


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--stop", type=float, default=200.0, help="simulated time per run [s]")
    ap.add_argument("--zeta", type=float, default=0.005, help="the boom's modal damping ratio")
    ap.add_argument("--ratios", type=str, default=",".join(str(r) for r in RATIOS))
    args = ap.parse_args()
    dist = built_system(args.dist, "hst_spacecraft.ssp").parent
    beam = BeamModel(BeamParams(zeta=args.zeta))
    inertia = float(beam.rigid_mass[3, 3])

    def bus(ratio: float) -> BusModel:
        return BusModel(BusParams(J_V=ratio * inertia, J_W=ratio * inertia))

    lo, hi = 1.0, 1000.0  # bisection of the explicit threshold on the predicted amplification
    if explicit_amplification(beam, bus(hi), STEP) > 1.0:
        threshold = math.inf
    else:
        for _ in range(14):
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if explicit_amplification(beam, bus(mid), STEP) > 1.0 else (lo, mid)
        threshold = math.sqrt(lo * hi)
    print(
        f"HST boom, zeta = {args.zeta:g}, I_boom = {inertia:.4g} kg m^2, free bus, h = {STEP:g} s, {args.stop:g} s runs"
    )
    print(f"explicit Gauss-Seidel is stable for J / I_boom > {threshold:.3g} (predicted amplification = 1)\n")
    head = (
        f"{'J/I_boom':>9} {'J [kg m2]':>10} | {'expl. GS pred':>13} {'GS meas':>9} {'Jacobi meas':>11} | "
        f"{'GS contr.':>9} {'pred':>5} {'none':>6} {'aitken':>7} {'iqn-ils':>7} {'iqn dev':>8} {'wall [s]':>8}"
    )
    print(head)
    print("-" * len(head))
    for ratio in (float(r) for r in args.ratios.split(",")):
        t0 = time.perf_counter()
        J = ratio * inertia
        parameters = {
            "bus.Kp": "0",
            "bus.Kd": "0",
            "bus.J_V": repr(J),
            "bus.J_W": repr(J),
            "thermal.beta": "30deg",
            "structure.zeta": repr(args.zeta),
        }

        def run(parameters: dict[str, str] = parameters, **kw):
            return simulate(
                dist / "hst_spacecraft.ssp", args.stop, STEP, parameters=parameters, raise_on_failure=False, **kw
            )

        mono = run(coupling="monolithic")
        measured = {}
        for name, kw in (("gs", {"explicit": True}), ("jacobi", {"explicit": True, "coupling": "jacobi"})):
            r = run(**kw)
            n = len(r.time)
            dev = np.abs(r["bus.attitude_rate_V"] - mono["bus.attitude_rate_V"][:n])
            measured[name] = growth_per_step(r.time, dev) if r.ok and np.all(np.isfinite(dev)) else math.inf
        passes = {}
        deviation = math.nan
        for acc in ("none", "aitken", "iqn-ils"):
            r = run(acceleration=acc, rtol=RTOL)
            passes[acc] = r.summary["iterations_per_step"] if r.ok else math.nan
            if acc == "iqn-ils" and r.ok:
                peak = float(np.max(np.abs(mono["structure.tip_V"])))
                deviation = float(np.max(np.abs(r["structure.tip_V"] - mono["structure.tip_V"]))) / peak
        predicted = explicit_amplification(beam, bus(ratio), STEP)
        contraction = gauss_seidel_contraction(beam, bus(ratio), STEP)
        print(
            f"{ratio:>9.3g} {J:>10.4g} | {predicted:>13.6f} {measured['gs']:>9.6f} {measured['jacobi']:>11.6f} | "
            f"{contraction:>9.3g} {predicted_passes(contraction):>5.1f} {passes['none']:>6.2f} "
            f"{passes['aitken']:>7.2f} {passes['iqn-ils']:>7.2f} "
            f"{deviation:>8.1e} {time.perf_counter() - t0:>8.1f}"
        )
    print(f"\npasses at rtol {RTOL:g}; pred: plain Gauss-Seidel's passes predicted from its contraction")
    print("nan passes: the scheme did not converge within 50 passes (plain Gauss-Seidel diverges once its")
    print("contraction exceeds 1: a bus lighter than the boom's apparent inertia at the step)")


if __name__ == "__main__":
    main()
