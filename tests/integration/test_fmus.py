"""The FMUs as a third-party importer sees them (fmpy): validation, declared capabilities, units,
self-contained resources, exact rollback through get/set and serialize/deserialize, and errors that are
FMI statuses with a logged message rather than a crash."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim_master.component import StepRejected
from cosim_master.fmpy_component import FmpyComponent, FmuError

FMUS = ["thermal.fmu", "thermal_uncoupled.fmu", "structure.fmu", "bus.fmu"]


@pytest.mark.parametrize("name", FMUS)
def test_fmu_validates_and_declares_state_handling(dist: Path, name: str) -> None:
    assert validate_fmu(str(dist / name)) == []
    md = read_model_description(str(dist / name))
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    units = {v.name: v.unit for v in md.modelVariables}
    if name.startswith("thermal"):
        assert units["T_mean[1]"] == "K" and units["M_T_V[1]"] == "N.m" and units["beta"] == "rad"
        assert units["slope_V[31]"] == "rad"
        assert "[1/K]" in next(v.description for v in md.modelVariables if v.name == "alpha_T")
        assert units["attitude_V"] == "rad"
    elif name == "bus.fmu":
        assert units["attitude_V"] == "rad" and units["attitude_acc_V"] == "rad/s2" and units["J_V"] == "kg.m2"
        assert units["root_force_V"] == "N" and units["root_moment_W"] == "N.m" and units["attach_acc_V"] == "m/s2"
    else:
        assert units["tip_V"] == "m" and units["E"] == "Pa" and units["zeta"] is None
        assert units["root_force_V"] == "N" and units["base_angular_acc_V"] == "rad/s2"


@pytest.mark.parametrize("name", FMUS)
def test_fmu_carries_its_solver_and_not_the_project(dist: Path, name: str) -> None:
    files = zipfile.ZipFile(dist / name).namelist()
    pkg = {"structure.fmu": "beam_fe", "bus.fmu": "bus_dynamics"}.get(name, "thermal_fe")
    assert f"resources/{pkg}/model.py" in files
    assert "resources/fmu_support/state_codec.py" in files
    assert not any("thermoflutter" in f or "cosim_master" in f for f in files)


def _stepped(dist: Path, name: str, steps: int = 5) -> tuple[FmpyComponent, float, np.ndarray, np.ndarray]:
    comp = FmpyComponent("x", dist / name)
    comp.setup(0.0, {"beta": np.radians(80.0)} if name.startswith("thermal") else {})
    ins = np.array([comp.reference(n) for n in comp.variable_names("input")])
    outs = np.array([comp.reference(n) for n in comp.variable_names("output")])
    vals = np.array([0.01 if "slope" in n else 0.5 for n in comp.variable_names("input")])
    comp.set(ins, vals)
    t = 0.0
    for _ in range(steps):
        comp.do_step(t, 0.1)
        t += 0.1
    return comp, t, ins, outs


@pytest.mark.parametrize("name", FMUS)
def test_rollback_is_bit_exact_through_restore_and_deserialize(dist: Path, name: str) -> None:
    comp, t, ins, outs = _stepped(dist, name)
    state = comp.save_state()
    blob = comp.serialize_state(state)
    runs = []
    for restore in (None, "state", "blob"):
        if restore == "state":
            comp.restore_state(state)
        elif restore == "blob":
            s2 = comp.deserialize_state(blob)
            comp.restore_state(s2)
            comp.free_state(s2)
        for k in range(3):
            comp.do_step(t + k * 0.1, 0.1)
        runs.append(comp.get(outs))
    comp.free_state(state)
    comp.terminate()
    assert np.any(runs[0] != 0.0)
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])


def test_restore_then_changed_input_changes_result(dist: Path) -> None:
    comp, t, ins, outs = _stepped(dist, "thermal.fmu")
    state = comp.save_state()
    comp.do_step(t, 0.1)
    y1 = comp.get(outs)
    comp.restore_state(state)
    comp.set(ins, np.full(len(ins), 0.05))
    comp.do_step(t, 0.1)
    y2 = comp.get(outs)
    comp.free_state(state)
    comp.terminate()
    assert not np.array_equal(y1, y2)


@pytest.mark.parametrize("blob", [b"not a thermoflutter state" * 4, b"TFSTATE\x00" + bytes(60)])
def test_foreign_serialized_state_is_rejected_and_the_host_survives(dist: Path, blob: bytes) -> None:
    comp, t, ins, outs = _stepped(dist, "structure.fmu", 1)
    good = comp.save_state()
    bad = comp.deserialize_state(blob)
    with pytest.raises(FmuError, match="serialized state rejected"):
        comp.restore_state(bad)
    with pytest.raises(StepRejected, match="refused"):
        comp.do_step(t, 0.1)
    comp.restore_state(good)  # a valid state makes the instance usable again
    comp.do_step(t, 0.1)
    for s in (good, bad):
        comp.free_state(s)
    comp.terminate()


def test_invalid_parameter_fails_initialization_with_the_parameter_named(dist: Path) -> None:
    comp = FmpyComponent("x", dist / "thermal.fmu")
    with pytest.raises(FmuError, match="epsilon"):
        comp.setup(0.0, {"epsilon": 1.5})
    with pytest.raises(StepRejected, match="epsilon"):
        comp.do_step(0.0, 0.1)
    comp.terminate()


def test_a_numerical_failure_at_initialization_lists_the_changed_parameters(dist: Path) -> None:
    # L = 5e-324 m passes its range check (L > 0) but its element length L / n_x underflows to 0: the
    # construction fails with a division by zero that cannot name its cause; the message lists the suspects
    comp = FmpyComponent("x", dist / "thermal.fmu")
    with pytest.raises(FmuError, match=r"parameters changed from their defaults: L = 5e-324\)"):
        comp.setup(0.0, {"L": 5e-324})
    comp.terminate()


def test_nan_input_is_a_discard_with_the_variable_named(dist: Path) -> None:
    comp, t, ins, outs = _stepped(dist, "structure.fmu", 1)
    ref = comp.reference("M_T_V[3]")
    comp.set(np.array([ref]), np.array([np.nan]))
    with pytest.raises(StepRejected, match=r"M_T_V\[3\]"):
        comp.do_step(t, 0.1)
    comp.terminate()


def test_do_step_at_the_wrong_time_is_refused(dist: Path) -> None:
    comp, t, *_ = _stepped(dist, "thermal.fmu", 2)
    with pytest.raises(StepRejected, match="restore a state"):
        comp.do_step(t + 5.0, 0.1)
    comp.terminate()


CYCLES_SCRIPT = """
import sys
import numpy as np
from cosim_master.fmpy_component import FmpyComponent, FmuError
dist = sys.argv[1]
first = {}
for k in range(int(sys.argv[2])):
    for name in ("thermal", "thermal_uncoupled", "structure"):
        c = FmpyComponent(name, f"{dist}/{name}.fmu")
        c.setup(0.0, {})
        for i in range(3):
            c.do_step(0.1 * i, 0.1)
        outs = np.array([c.reference(n) for n in c.variable_names("output")])
        y = c.get(outs)
        c.terminate()
        assert np.array_equal(first.setdefault(name, y), y), name
print("CYCLES OK")
"""


def test_fmus_survive_repeated_instantiate_free_cycles_in_one_process(dist: Path) -> None:
    """pythonfmu 0.7 drops a reference to the script module's globals at every instantiation; without the
    workaround (fmu_support.hold_module_dict) the second instantiation of a thin FMU script crashes."""
    import subprocess
    import sys

    p = subprocess.run(
        [sys.executable, "-c", CYCLES_SCRIPT, str(dist), "25"], capture_output=True, text=True, timeout=600
    )
    assert p.returncode == 0 and "CYCLES OK" in p.stdout, p.stderr[-3000:]


def test_two_meshes_of_the_same_fmu_in_one_process(dist: Path, tmp_path: Path) -> None:
    """pythonfmu imports the FMU's facade module once per process; each instance reads its mesh from its own
    resources folder, so a 10 x 8 build next to the default one (both in this process) steps with its own
    mesh and reports its own loads."""
    from thermoflutter.app.build import build_all

    small = tmp_path / "small"
    build_all(small, n_el=10, n_phi=8, log=lambda m: None)
    big = FmpyComponent("thermal_default", dist / "thermal.fmu")
    little = FmpyComponent("thermal_small", small / "thermal.fmu")
    try:
        for comp, n_st in ((big, 31), (little, 11)):
            comp.setup(0.0, {"beta": 1.4})
            comp.do_step(0.0, 0.1)
            loads = comp.get(np.array([comp.reference(f"M_T_V[{i}]") for i in range(1, n_st + 1)]))
            assert loads.shape == (n_st,) and np.all(np.isfinite(loads)) and np.any(loads != 0.0)
            n_x = comp.slave.getInteger([comp.reference("n_x")])[0]
            assert n_x == n_st - 1
    finally:
        big.terminate()
        little.terminate()


@pytest.mark.parametrize(
    "fmu, outputs",
    [
        ("structure.fmu", ["tip_V", "tip_W", "tip_U", "slope_V[31]"]),
        ("thermal.fmu", ["T_max", "T_mean[31]", "M_T_V[1]"]),
    ],
)
def test_outputs_read_right_after_a_restore_are_those_of_the_state(dist: Path, fmu: str, outputs: list[str]) -> None:
    """Every output (array and scalar) read straight after fmi2SetFMUstate - without a doStep - is the value
    it had when the state was taken, not the value of the step that was rolled back."""
    comp = FmpyComponent("restore_outputs", dist / fmu)
    try:
        comp.setup(0.0, {"beta": 1.4} if fmu.startswith("thermal") else {})
        inputs = [v for v in comp.variable_names("input")]
        ins = np.array([comp.reference(v) for v in inputs])
        refs = np.array([comp.reference(v) for v in outputs])
        comp.set(ins, np.full(len(ins), 5.0 if fmu.startswith("structure") else 1e-3))
        for k in range(5):
            comp.do_step(0.1 * k, 0.1)
        before = comp.get(refs)
        state = comp.save_state()
        comp.set(ins, np.full(len(ins), 500.0 if fmu.startswith("structure") else 0.05))
        comp.do_step(0.5, 20.0)
        assert not np.array_equal(comp.get(refs), before)
        comp.restore_state(state)
        assert np.array_equal(comp.get(refs), before)
        comp.free_state(state)
    finally:
        comp.terminate()


def test_calls_after_terminate_are_errors_not_crashes(dist: Path) -> None:
    comp = FmpyComponent("after_terminate", dist / "structure.fmu")
    comp.setup(0.0, {})
    ref = np.array([comp.reference("tip_V")])
    comp.get(ref)
    comp.terminate()
    for call in (
        lambda: comp.get(ref),
        lambda: comp.do_step(0.0, 0.1),
        lambda: comp.save_state(),
        lambda: comp.set(np.array([comp.reference("N_T[1]")]), np.zeros(1)),
    ):
        with pytest.raises(FmuError, match="after the FMU instance was freed"):
            call()
    comp.terminate()  # twice is harmless
