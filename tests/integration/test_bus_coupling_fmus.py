"""The boom <-> bus loop through the FMUs against its predicted stability (thermoflutter.analysis.bus_coupling):
explicit Gauss-Seidel grows by the predicted amplification per step and is stable above the threshold; plain
Gauss-Seidel passes diverge below the boom's apparent inertia, where IQN-ILS converges and reproduces the
monolithic reference (docs/spacecraft.md, "Coupling"; the full table: benchmarks/bench_bus_coupling.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from bus_dynamics import BusModel, BusParams
from thermoflutter import simulate
from thermoflutter.analysis.bus_coupling import explicit_amplification, gauss_seidel_contraction

ZETA = 0.005
BEAM = BeamModel(BeamParams(zeta=ZETA))
I_BOOM = float(BEAM.rigid_mass[3, 3])


def _parameters(ratio: float) -> dict[str, str]:
    J = repr(ratio * I_BOOM)
    bus = {"bus.Kp": "0", "bus.Kd": "0", "bus.J_V": J, "bus.J_W": J}
    return {**bus, "thermal.beta": "30deg", "structure.zeta": repr(ZETA)}


def _run(dist: Path, ratio: float, stop: float, **kw):
    return simulate(dist / "hst_spacecraft.ssp", stop, 0.1, parameters=_parameters(ratio), raise_on_failure=False, **kw)


def _growth_per_step(t: np.ndarray, deviation: np.ndarray, start: float) -> float:
    """exp(h x slope) of ln of the deviation's 5 s maxima after ``start``."""
    mids, peaks = [], []
    for a in np.arange(start, t[-1] - 4.99, 5.0):
        sel = (t >= a) & (t < a + 5.0)
        mids.append(a + 2.5)
        peaks.append(float(np.max(deviation[sel])))
    return math.exp(0.1 * np.polyfit(mids, np.log(peaks), 1)[0])


def _bus(ratio: float) -> BusModel:
    return BusModel(BusParams(J_V=ratio * I_BOOM, J_W=ratio * I_BOOM))


def test_explicit_gauss_seidel_grows_by_the_predicted_amplification(dist: Path) -> None:
    """J = I_boom: the explicit co-simulation's deviation from the monolithic solution grows per step by the
    spectral radius of the explicit step's amplification (1.00628), measured over 40-100 s within 10 % of
    rho - 1 (the growing mode is established after ~40 s; the fit of 5 s maxima leaves a few per cent)."""
    rho = explicit_amplification(BEAM, _bus(1.0), 0.1)
    assert rho > 1.005
    explicit = _run(dist, 1.0, 100.0, explicit=True)
    mono = _run(dist, 1.0, 100.0, coupling="monolithic")
    assert explicit.ok and mono.ok
    deviation = np.abs(explicit["bus.attitude_rate_V"] - mono["bus.attitude_rate_V"])
    measured = _growth_per_step(explicit.time, deviation, start=40.0)
    assert measured - 1.0 == pytest.approx(rho - 1.0, rel=0.1)


@pytest.mark.slow
def test_explicit_gauss_seidel_is_stable_above_the_threshold(dist: Path, full_length: bool) -> None:
    """J = 30 I_boom, above the predicted threshold (11.8): amplification below 1, and the explicit run's
    deviation from the monolithic solution (its lag error, large: ~40 % of the bus rate) saturates by ~200 s and
    then decays instead of growing. Full length (--all): 400 s, the maximum over 300-400 s below that over 150-250 s.
    Reduced (CI): 250 s, the maximum over 200-250 s within 2 % of that over 150-200 s (measured 1.1 %; an
    amplification of 1 + 1.1e-4 per step, the prediction at the threshold's 10 I_boom, would add 5.5 %)."""
    assert explicit_amplification(BEAM, _bus(30.0), 0.1) < 1.0
    stop = 400.0 if full_length else 250.0
    explicit = _run(dist, 30.0, stop, explicit=True)
    mono = _run(dist, 30.0, stop, coupling="monolithic")
    t = explicit.time
    deviation = np.abs(explicit["bus.attitude_rate_V"] - mono["bus.attitude_rate_V"])

    def peak(a: float, b: float) -> float:
        return float(np.max(deviation[(t >= a) & (t < b)]))

    if full_length:
        assert peak(300.0, 400.1) < peak(150.0, 250.0)
    else:
        assert peak(200.0, 250.1) < 1.02 * peak(150.0, 200.0)
    assert float(np.max(deviation)) < float(np.max(np.abs(mono["bus.attitude_rate_V"])))


def test_plain_passes_diverge_below_the_apparent_inertia_and_iqn_ils_converges(dist: Path) -> None:
    """J = 0.005 I_boom = 0.34 kg m^2, below the boom's apparent inertia at h = 0.1 s (0.46 kg m^2): plain
    Gauss-Seidel passes grow by 1.33 per pass and the step fails, named, with its residual history; IQN-ILS
    converges and reproduces the monolithic reference. The bus -> structure field of so light a bus has a rounding
    floor near 1e-8 (its acceleration is the small difference of the boom's inertia terms, I_boom / J = 200 times
    larger), so rtol is 1e-8 here and the agreement 1e-7 of the peaks."""
    assert gauss_seidel_contraction(BEAM, _bus(0.005), 0.1) > 1.2
    plain = _run(dist, 0.005, 5.0, acceleration="none", rtol=1e-8)
    assert not plain.ok and "did not converge" in plain.error and "bus->structure" in plain.error
    iqn = _run(dist, 0.005, 20.0, acceleration="iqn-ils", rtol=1e-8)
    mono = _run(dist, 0.005, 20.0, coupling="monolithic")
    assert iqn.ok, iqn.error
    for name in ("structure.tip_V", "bus.attitude_V", "structure.root_moment_V"):
        peak = float(np.max(np.abs(mono[name])))
        assert float(np.max(np.abs(iqn[name] - mono[name]))) < 1e-7 * peak, name
    assert iqn.summary["iterations_per_step"] < 8.0


def test_plain_gauss_seidel_passes_follow_the_predicted_contraction(dist: Path) -> None:
    """J = 0.1 I_boom: contraction 0.067 per pass, so rtol 1e-9 takes 1 + ln(1e-9)/ln(0.067) = 8.7 passes from an
    O(1) first error; the extrapolated prediction starts closer (measured 8.4 over 200 s); within one pass."""
    c = gauss_seidel_contraction(BEAM, _bus(0.1), 0.1)
    predicted = 1.0 + math.log(1e-9) / math.log(c)
    r = _run(dist, 0.1, 20.0, acceleration="none", rtol=1e-9)
    assert r.ok, r.error
    assert abs(r.summary["iterations_per_step"] - predicted) < 1.0
