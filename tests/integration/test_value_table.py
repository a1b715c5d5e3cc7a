"""The FMU loader's value table (fmus/native/fmu_loader.c, fmu_support.value_table): fmi2GetReal/fmi2SetReal of
plain inputs and current outputs are served in C without entering Python, everything else goes to the facade, and
an importer sees the same doubles and statuses either way.

The facade runs in this process (pythonfmu's embedded interpreter is this one), so the tests find the slave object
and count the calls that reach its Python ``get_real``/``set_real``."""

from __future__ import annotations

import gc
import itertools
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from cosim_master.fmpy_component import FmpyComponent

_NAMES = itertools.count()


def _name(stem: str) -> str:
    """An instance name used once in the process (pythonfmu keeps a reference to every freed instance)."""
    return f"{stem}_{next(_NAMES)}"


def _slave(class_name: str, instance: str):
    """The facade object of the FMU instance ``instance`` (pythonfmu keeps it in this interpreter)."""
    found = [
        o for o in gc.get_objects() if type(o).__name__ == class_name and getattr(o, "instance_name", "") == instance
    ]
    assert len(found) == 1, f"{len(found)} live {class_name} objects named {instance!r}"
    return found[0]


class _Counted:
    """Counts the calls that reach a facade method (an instance attribute shadows the class's)."""

    def __init__(self, slave, name: str) -> None:
        self.calls = 0
        original = getattr(slave, name)

        def counted(*args):
            self.calls += 1
            return original(*args)

        setattr(slave, name, counted)


@pytest.fixture
def structure(dist: Path) -> Iterator[tuple[FmpyComponent, object]]:
    name = _name("table_structure")
    comp = FmpyComponent(name, dist / "structure.fmu")
    comp.setup(0.0, {})
    yield comp, _slave("ThermoflutterStructure", name)
    comp.terminate()


def _refs(comp: FmpyComponent, names: list[str]) -> np.ndarray:
    return np.array([comp.reference(n) for n in names], dtype=np.int64)


def test_the_loader_takes_the_table_of_every_instance(dist: Path) -> None:
    for fmu, cls in (("thermal.fmu", "ThermoflutterThermal"), ("structure.fmu", "ThermoflutterStructure")):
        name = _name(f"table_{cls}")
        comp = FmpyComponent(name, dist / fmu)
        try:
            comp.setup(0.0, {})
            slave = _slave(cls, name)
            assert slave._table is not None and slave._table.enabled == 1
            assert slave._table.n == len(slave._real)
        finally:
            comp.terminate()


def test_plain_gets_and_sets_do_not_enter_python_and_give_the_same_doubles(structure) -> None:
    comp, slave = structure
    gets, sets = _Counted(slave, "get_real"), _Counted(slave, "set_real")
    n = slave.n_el + 1
    loads = _refs(comp, [f"{a}[{i}]" for a in ("N_T", "M_T_V", "M_T_W") for i in range(1, n + 1)])
    slopes = _refs(comp, [f"slope_{a}[{i}]" for a in ("V", "W") for i in range(1, n + 1)])
    values = np.linspace(-3.0, 7.0, len(loads)) * np.pi  # doubles with every bit of the mantissa used
    comp.set(loads, values)
    assert sets.calls == 0
    assert np.array_equal(comp.get(loads), values)  # read back from the store, bit for bit
    for k in range(3):
        comp.do_step(0.1 * k, 0.1)
    served = comp.get(slopes)
    assert gets.calls == 0
    # the same values through Python: a request that also names a parameter is forwarded whole
    length = comp.reference("L")
    both = comp.get(np.concatenate([slopes, [length]]))
    assert gets.calls == 1
    assert np.array_equal(both[:-1], served)
    assert np.array_equal(served, slave._real[slopes])


def test_on_demand_outputs_go_to_python_once_per_step_then_are_served(structure) -> None:
    comp, slave = structure
    gets = _Counted(slave, "get_real")
    tip = _refs(comp, ["tip_V", "tip_W"])
    comp.set(_refs(comp, ["M_T_V[1]"]), np.array([5.0]))
    comp.do_step(0.0, 0.1)
    first = comp.get(tip)  # stale after the step: computed by the facade
    assert gets.calls == 1
    again = comp.get(tip)  # fresh now: the loader serves the stored values
    assert gets.calls == 1 and np.array_equal(first, again)
    comp.do_step(0.1, 0.1)
    comp.get(tip)
    assert gets.calls == 2


def test_a_feedthrough_input_is_set_by_python_and_makes_its_outputs_stale(structure) -> None:
    comp, slave = structure
    gets, sets = _Counted(slave, "get_real"), _Counted(slave, "set_real")
    root = _refs(comp, ["root_force_V"])
    comp.do_step(0.0, 0.1)
    before = comp.get(root)
    assert gets.calls == 1
    comp.set(_refs(comp, ["base_acc_V"]), np.array([2.0]))  # the root force depends on it at the same instant
    assert sets.calls == 1
    after = comp.get(root)
    assert gets.calls == 2  # recomputed, not the stale value
    # d'Alembert: the boom's whole mass (and the tip mass) accelerated by 2 m/s^2 adds its inertia at the root
    assert not np.array_equal(before, after)


def test_a_restore_makes_the_on_demand_outputs_stale_and_the_arrays_current(structure) -> None:
    comp, slave = structure
    comp.set(_refs(comp, ["M_T_V[1]"]), np.array([5.0]))
    comp.do_step(0.0, 0.1)
    tip, slope = _refs(comp, ["tip_V"]), _refs(comp, [f"slope_V[{slave.n_el + 1}]"])
    saved_tip, saved_slope = comp.get(tip), comp.get(slope)
    state = comp.save_state()
    comp.do_step(0.1, 0.1)
    assert not np.array_equal(comp.get(tip), saved_tip)
    gets = _Counted(slave, "get_real")
    comp.restore_state(state)
    assert np.array_equal(comp.get(slope), saved_slope) and gets.calls == 0  # the state's array outputs, in C
    assert np.array_equal(comp.get(tip), saved_tip) and gets.calls == 1  # recomputed from the restored model
    comp.free_state(state)


def test_parameters_and_unknown_references_keep_the_facade_behaviour(structure) -> None:
    comp, slave = structure
    gets = _Counted(slave, "get_real")
    assert comp.get(_refs(comp, ["L"]))[0] == slave.L and gets.calls == 1
    with pytest.raises(Exception, match="unknown value reference"):
        comp.get(np.array([len(slave._real) + 7]))
    assert gets.calls == 2


def test_after_fmi2_reset_the_values_go_to_the_new_instance(dist: Path) -> None:
    """pythonfmu's fmi2Reset creates a new Python instance of the FMU class: the loader drops the old instance's
    table and takes the new one's, so that a reset FMU runs exactly as a freshly instantiated one."""
    loads_name = "M_T_V[1]"

    def run(comp: FmpyComponent) -> np.ndarray:
        comp.set(_refs(comp, [loads_name]), np.array([7.5]))
        for k in range(3):
            comp.do_step(0.1 * k, 0.1)
        return comp.get(_refs(comp, ["slope_V[31]", "tip_V"]))

    fresh = FmpyComponent(_name("reset_fresh"), dist / "structure.fmu")
    fresh.setup(0.0, {})
    expected = run(fresh)
    fresh.terminate()
    name = _name("reset")
    comp = FmpyComponent(name, dist / "structure.fmu")
    comp.setup(0.0, {})
    comp.set(_refs(comp, [loads_name]), np.array([-3.0]))
    comp.do_step(0.0, 0.1)
    comp.slave.reset()
    comp.slave.setupExperiment(startTime=0.0)
    comp.slave.enterInitializationMode()
    comp.slave.exitInitializationMode()
    new = [o for o in gc.get_objects() if type(o).__name__ == "ThermoflutterStructure" and o.instance_name == name]
    live = [o for o in new if o.model is not None and o.model.t == 0.0]
    assert len(live) == 1 and live[0]._table is not None and live[0]._table.enabled == 1
    assert np.array_equal(run(comp), expected)
    comp.terminate()
