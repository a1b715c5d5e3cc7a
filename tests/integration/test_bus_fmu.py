"""The bus FMU (issue 13 part 3): the boom's root loads in, the attitude and the clamp's acceleration out, equal to
the in-process bus_dynamics model (initialized, like the FMU, with the inputs of the initialization: here 0, the
loads then applied from the first step on)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bus_dynamics import BusModel, BusParams
from bus_dynamics.model import LOADS


def test_bus_fmu_turns_under_the_boom_loads_as_the_model_does(dist: Path) -> None:
    from cosim_master.fmpy_component import FmpyComponent

    params = {"J_V": 250.0, "J_W": 400.0, "r_attach": 1.2, "Kp": 0.0, "Kd": 0.0}
    comp = FmpyComponent("bus", dist / "bus.fmu")
    comp.setup(0.0, params)
    loads = np.array([0.3, -0.2, 0.8, 0.1])  # LOADS order
    comp.set(np.array([comp.reference(n) for n in LOADS]), loads)
    names = ["attitude_V", "attitude_W", "attitude_rate_V", "attach_acc_V", "attach_acc_W"]
    refs = np.array([comp.reference(n) for n in names])
    model = BusModel(BusParams(**params))
    model.initialize(0.0, np.zeros(len(LOADS)))
    t = 0.0
    for _ in range(50):
        comp.do_step(t, 0.1)
        model.step(0.1, loads)
        t += 0.1
    got = comp.get(refs)
    want = np.array([model.outputs()[n] for n in names])
    np.testing.assert_array_equal(got, want)  # the same Python arithmetic inside and outside the FMU
    # a load switched on at t = 0+: Newmark's trapezoid gives theta = a t^2 / 2 - a dt t / 2 + a dt^2 / 4
    a = (loads[2] + 1.2 * loads[0]) / 250.0
    assert got[0] == pytest.approx(a * t**2 / 2 - a * 0.1 * t / 2 + a * 0.1**2 / 4, rel=1e-12)
    assert got[3] == pytest.approx(1.2 * a, rel=1e-12)
    comp.terminate()


def test_bad_bus_parameters_fail_initialization_naming_them(dist: Path) -> None:
    from cosim_master.fmpy_component import FmpyComponent, FmuError

    comp = FmpyComponent("bus", dist / "bus.fmu")
    with pytest.raises(FmuError, match="J_V"):
        comp.setup(0.0, {"J_V": -1.0})
