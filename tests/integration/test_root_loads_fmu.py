"""The structural FMU's root loads and base motion (issue 13 parts 1 and 2): declared with units, directly
dependent on the base-motion inputs only, the co-simulation's equal to the monolithic reference's, the FMU's equal
to the in-process model's under base motion, and what a rollback restores."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
from fmpy import read_model_description

from beam_fe import BASE_MOTION, BASE_RATES, MOMENTUM, BeamModel, BeamParams
from thermoflutter import simulate

ROOT = ["root_force_U", "root_force_V", "root_force_W", "root_moment_V", "root_moment_W", "root_torque"]


def test_root_loads_are_declared_outputs_with_units_and_feedthrough_from_the_base_only(dist: Path) -> None:
    md = read_model_description(str(dist / "structure.fmu"))
    var = {v.name: v for v in md.modelVariables}
    for name in ROOT:
        assert var[name].causality == "output"
        assert var[name].unit == ("N" if "force" in name else "N.m")
        assert "spacecraft" in var[name].description
    xml = ET.fromstring(zipfile.ZipFile(dist / "structure.fmu").read("modelDescription.xml"))
    index = {v.get("name"): str(i + 1) for i, v in enumerate(xml.iter("ScalarVariable"))}
    deps = {u.get("index"): u.get("dependencies") for u in xml.find("ModelStructure/Outputs")}
    # the base inertia enters at the same instant, and a spinning boom's gyroscopic couple from the base's rotation
    # rates; the thermal loads only through the step (BeamModel.loads)
    base = sorted(int(index[f"base_{n}"]) for n in (*BASE_MOTION, "angular_rate_V", "angular_rate_W"))
    assert all(sorted(map(int, deps[index[name]].split())) == base for name in ROOT)
    assert deps[index["tip_V"]] == "" and deps[index["slope_V[1]"]] == ""
    rates = sorted(int(index[f"base_{n}"]) for n in BASE_RATES)
    angles = sorted(int(index[f"base_angle_{a}"]) for a in "VW")
    assert sorted(map(int, deps[index["momentum_V"]].split())) == rates
    assert sorted(map(int, deps[index["angular_momentum_V"]].split())) == sorted(rates + angles)


def test_cosimulation_root_loads_equal_the_monolithic_ones(dist: Path) -> None:
    """HST, beta = 80 deg, 60 s, Gauss-Seidel at rtol 1e-10 against the monolithic Newton-Newmark: 1e-8 of the
    peak (the issue-2 equality, now for the loads on the spacecraft)."""
    sets = {"thermal.beta": "80deg"}
    a = simulate(dist / "hst_coupled.ssp", 60.0, 0.1, parameters=sets, record="all", rtol=1e-10)
    b = simulate(dist / "hst_coupled.ssp", 60.0, 0.1, parameters=sets, record="all", coupling="monolithic")
    for name in ("root_force_V", "root_moment_V", "root_force_U"):
        x, y = a[f"structure.{name}"], b[f"structure.{name}"]
        peak = np.max(np.abs(y))
        assert peak > 0.0
        assert np.max(np.abs(x - y)) <= 1e-8 * peak, name
    # the boom is bent by heat and vibrates: its root moment oscillates about a small mean (a uniform thermal
    # curvature is stress-free, tests/structure/test_root_loads.py), and the tip mass makes most of it
    m = a["structure.root_moment_V"]
    assert np.max(np.abs(m)) > 1e-3


def test_root_loads_come_from_the_step_and_a_rollback_restores_them(dist: Path) -> None:
    from cosim_master.fmpy_component import FmpyComponent

    comp = FmpyComponent("structure", dist / "structure.fmu")
    comp.setup(0.0, {})
    ins = np.array([comp.reference(n) for n in comp.variable_names("input") if not n.startswith("base_")])
    refs = np.array([comp.reference(n) for n in ROOT])
    comp.set(ins, np.full(len(ins), 0.3))
    comp.do_step(0.0, 0.1)
    state = comp.save_state()
    before = comp.get(refs).copy()
    comp.set(ins, np.full(len(ins), -5.0))  # thermal loads set after the step do not change the outputs
    assert np.array_equal(comp.get(refs), before)
    comp.do_step(0.1, 0.1)
    assert not np.array_equal(comp.get(refs), before)
    comp.restore_state(state)
    assert np.array_equal(comp.get(refs), before)
    comp.free_state(state)
    comp.terminate()


def test_base_motion_through_the_fmu_equals_the_model_and_feeds_through(dist: Path) -> None:
    """A constant attachment acceleration along Y set on the structural FMU: tip and root loads equal the
    in-process BeamModel stepping with the same base motion (the same numbers: 1e-12 of their size), and setting
    the acceleration back to 0 after the step changes the root loads at once by the base inertia term, as the
    model's root_loads(base=0) says (the declared direct feedthrough)."""
    from cosim_master.fmpy_component import FmpyComponent

    comp = FmpyComponent("structure", dist / "structure.fmu")
    comp.setup(0.0, {})
    acc = comp.reference("base_acc_V")
    refs = np.array([comp.reference(n) for n in ["tip_V", *ROOT]])
    model = BeamModel(BeamParams())
    zeros = np.zeros(3 * model.n_stations)
    model.initialize(0.0, zeros)
    base = np.zeros(len(BASE_MOTION))
    base[1] = 0.2
    comp.set(np.array([acc]), np.array([0.2]))
    t = 0.0
    for _ in range(20):
        comp.do_step(t, 0.1)
        model.step(0.1, zeros, base)
        t += 0.1
    got = comp.get(refs)
    want = np.array([model.outputs()["tip_V"], *(model.root_loads()[n] for n in ROOT)])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    assert abs(got[0]) > 1e-4  # the boom lags behind the accelerating bus
    comp.set(np.array([acc]), np.array([0.0]))
    now = comp.get(refs)
    want0 = np.array([model.outputs()["tip_V"], *(model.root_loads(np.zeros(len(BASE_MOTION)))[n] for n in ROOT)])
    np.testing.assert_allclose(now, want0, rtol=1e-12, atol=1e-12 * np.abs(want0).max())
    assert now[0] == got[0] and now[2] != got[2]  # the tip is state, root_force_V feeds through
    comp.terminate()


def test_spinning_boom_on_a_turning_base_through_the_fmu_equals_the_model(dist: Path) -> None:
    """A spinning boom (Omega = 0.5 rad/s) whose base turns (angular accelerations, rates and angles about both
    axes, varying in time): the structural FMU's tip, root loads and momentum equal the in-process BeamModel's
    stepping with the same inputs (1e-12 of their size), the gyroscopic couple included."""
    from cosim_master.fmpy_component import FmpyComponent

    comp = FmpyComponent("structure", dist / "structure.fmu")
    comp.setup(0.0, {"Omega": 0.5})
    names = [f"base_{n}" for n in BASE_MOTION] + [f"base_{n}" for n in BASE_RATES] + ["base_angle_V", "base_angle_W"]
    inputs = np.array([comp.reference(n) for n in names])
    outs = ["tip_V", "tip_W", *ROOT, *MOMENTUM]
    refs = np.array([comp.reference(n) for n in outs])
    model = BeamModel(BeamParams(Omega=0.5))
    zeros = np.zeros(3 * model.n_stations)
    model.initialize(0.0, zeros)
    t = 0.0
    for _ in range(30):
        s = np.sin(0.7 * (t + 0.1))
        acc = np.array([0.0, 0.01 * s, -0.02 * s, 0.003 * s, -0.002 * s])
        rate = np.array([0.0, 0.0, 0.0, 0.004 * s, 0.001 * s])
        angle = np.array([0.001 * s, -0.002 * s])
        comp.set(inputs, np.concatenate([acc, rate, angle]))
        comp.do_step(t, 0.1)
        model.step(0.1, zeros, acc, rate)
        t += 0.1
    got = comp.get(refs)
    mine = {**model.outputs(), **model.root_loads(), **model.momentum(rate, angle)}
    want = np.array([mine[n] for n in outs])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    assert abs(mine["root_moment_W"]) > 1e-6
    comp.terminate()
