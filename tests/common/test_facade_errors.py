"""The FMU facade's error paths in process (fmu_support.FacadeBase, through the bus FMU's class): an exception may
never leave a pythonfmu callback (it would be fmi2Fatal and release the instance, and the importer's process
crashed), so a failure is logged as an error, the outputs read NaN and the next doStep is refused with it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from in_process_facade import initialized


def _initialized(folder: str, module: str, cls: str, tmp_path: Path):
    return initialized(folder, module, cls, tmp_path)


@pytest.fixture
def bus_slave(tmp_path: Path):
    slave = _initialized("bus", "bus_fmu", "ThermoflutterBus", tmp_path)
    assert slave.do_step(0.0, 0.1)
    return slave


def _reference(slave, name: str) -> int:
    return next(vr for vr, v in slave.vars.items() if v.name == name)


def _messages(slave) -> list[str]:
    return [str(entry) for entry in slave.log_queue]


def test_an_output_that_cannot_be_computed_is_an_error_not_an_exception(bus_slave, monkeypatch) -> None:
    def broken() -> dict[str, float]:
        raise RuntimeError("the model cannot give its outputs")

    monkeypatch.setattr(bus_slave.model, "outputs", broken)
    bus_slave._mark_all_stale()
    values = bus_slave.get_real([_reference(bus_slave, "attitude_V")])  # must not raise
    assert math.isnan(values[0])
    assert any("cannot be computed: the model cannot give its outputs" in m for m in _messages(bus_slave))
    assert not bus_slave.do_step(0.1, 0.1)  # refused, with the message
    assert any("doStep refused after an earlier error" in m for m in _messages(bus_slave))
    monkeypatch.undo()
    bus_slave._mark_all_stale()
    assert bus_slave.do_step(0.1, 0.1)  # the error was reported once; the instance steps again
    assert math.isfinite(bus_slave.get_real([_reference(bus_slave, "attitude_V")])[0])


def test_on_demand_outputs_are_computed_by_group_when_read(tmp_path: Path, monkeypatch) -> None:
    """The structural facade's on-demand outputs come in groups (tip motion, root loads, momentum): reading the tip
    computes neither the root loads nor the momentum; reading a root load computes the root loads once until the
    next step or a feedthrough input makes them stale (the per-step cost of the loads is paid only by their
    readers)."""
    slave = _initialized("structure", "structure_fmu", "ThermoflutterStructure", tmp_path)
    calls = {"root_loads": 0, "momentum": 0}
    for name in calls:
        real = getattr(slave.model, name)

        def counted(*args, _real=real, _name=name, **kw):
            calls[_name] += 1
            return _real(*args, **kw)

        monkeypatch.setattr(slave.model, name, counted)
    assert slave.do_step(0.0, 0.1)
    slave.get_real([_reference(slave, "tip_V")])
    assert calls == {"root_loads": 0, "momentum": 0}
    root = [_reference(slave, "root_force_V"), _reference(slave, "root_moment_V")]
    slave.get_real(root)
    slave.get_real(root)
    assert calls == {"root_loads": 1, "momentum": 0}
    slave.set_real([_reference(slave, "base_acc_V")], [0.5])  # a feedthrough input: the loads are stale
    with_base = slave.get_real(root)
    assert calls["root_loads"] == 2 and with_base != [0.0, 0.0]
    assert slave.do_step(0.1, 0.1)
    slave.get_real([_reference(slave, "angular_momentum_V")])
    assert calls == {"root_loads": 2, "momentum": 1}
