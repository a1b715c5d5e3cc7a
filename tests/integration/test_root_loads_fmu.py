"""The structural FMU's root loads (issue 13 part 1): declared with units and without direct feedthrough, the
co-simulation's equal to the monolithic reference's, and what a rollback restores."""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
from fmpy import read_model_description

from thermoflutter import simulate

ROOT = ["root_force_U", "root_force_V", "root_force_W", "root_moment_V", "root_moment_W", "root_torque"]


def test_root_loads_are_declared_outputs_with_units_and_no_feedthrough(dist: Path) -> None:
    md = read_model_description(str(dist / "structure.fmu"))
    var = {v.name: v for v in md.modelVariables}
    for name in ROOT:
        assert var[name].causality == "output"
        assert var[name].unit == ("N" if "force" in name else "N.m")
        assert "spacecraft" in var[name].description
    xml = ET.fromstring(zipfile.ZipFile(dist / "structure.fmu").read("modelDescription.xml"))
    index = {v.get("name"): str(i + 1) for i, v in enumerate(xml.iter("ScalarVariable"))}
    deps = {u.get("index"): u.get("dependencies") for u in xml.find("ModelStructure/Outputs")}
    # an output changes only in doStep: the loads are those of the step (BeamModel.loads), not the inputs set since
    assert all(deps[index[name]] == "" for name in ROOT)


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
    ins = np.array([comp.reference(n) for n in comp.variable_names("input")])
    refs = np.array([comp.reference(n) for n in ROOT])
    comp.set(ins, np.full(len(ins), 0.3))
    comp.do_step(0.0, 0.1)
    state = comp.save_state()
    before = comp.get(refs).copy()
    comp.set(ins, np.full(len(ins), -5.0))  # inputs set after the step do not change the outputs
    assert np.array_equal(comp.get(refs), before)
    comp.do_step(0.1, 0.1)
    assert not np.array_equal(comp.get(refs), before)
    comp.restore_state(state)
    assert np.array_equal(comp.get(refs), before)
    comp.free_state(state)
    comp.terminate()
