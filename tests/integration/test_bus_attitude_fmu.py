"""The thermal FMU takes the spacecraft's attitude (issue 13 part 2): the sun's incidence on the boom is
cos(beta - dV/dx - theta_bus), so a bus turned by theta heats the boom exactly as a boom sloped by theta."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from thermal_fe import geometry


def _run(dist: Path, slope: float, attitude: float) -> np.ndarray:
    from cosim_master.fmpy_component import FmpyComponent

    comp = FmpyComponent("thermal", dist / "thermal.fmu")
    comp.setup(0.0, {"beta": np.radians(60.0)})
    names = comp.variable_names("input")
    slopes = np.array([comp.reference(n) for n in names if n.startswith("slope_V")])
    comp.set(slopes, np.full(len(slopes), slope))
    comp.set(np.array([comp.reference("attitude_V")]), np.array([attitude]))
    outs = np.array([comp.reference(n) for n in comp.variable_names("output")])
    t = 0.0
    for _ in range(30):
        comp.do_step(t, 0.5)
        t += 0.5
    values = comp.get(outs)
    comp.terminate()
    return values


def test_a_turned_bus_heats_like_a_sloped_boom(dist: Path) -> None:
    turned = _run(dist, 0.0, 0.02)
    sloped = _run(dist, 0.02, 0.0)
    level = _run(dist, 0.0, 0.0)
    assert np.array_equal(turned, sloped)  # 0 + theta and theta + 0: the same doubles in, the same out
    assert not np.allclose(turned, level, rtol=1e-6)  # and the attitude does change the heating


def test_the_frame_sum_is_the_one_place() -> None:
    s = np.array([0.0, -0.01, 0.03])
    assert np.array_equal(geometry.slope_in_sun_frame(s, 0.0), s)
    assert geometry.slope_in_sun_frame(s, 0.02) == pytest.approx(s + 0.02, abs=0)
    # the flux factor of the sum: cos(beta - V' - theta)
    beta = np.radians(60.0)
    np.testing.assert_allclose(
        geometry.flux_factor(beta, geometry.slope_in_sun_frame(s, 0.02)), np.cos(beta - s - 0.02), rtol=1e-15
    )
