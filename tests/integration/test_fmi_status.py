"""What an importer sees (fmpy's FMU2Slave and simulate_fmu on the built FMUs): a refused parameter, call or state
is fmi2Error at the call that was refused, with the facade's message; a step the solver cannot take is
fmi2Discard (a smaller step may do). pythonfmu itself returns fmi2OK from setters, initialization and state
calls whatever is logged; the FMU's native loader returns the worst status the facade logged in the call
(fmu_support.value_table.ValueTable.report)."""

from __future__ import annotations

from pathlib import Path

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException, calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)


def _slave(dist: Path, fmu: str, messages: list[str]) -> tuple[FMU2Slave, dict[str, int]]:
    path = str(dist / f"{fmu}.fmu")
    md = read_model_description(path)
    s = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName="i"
    )

    def logger(environment, instance, status, category, message):  # noqa: ANN001, ANN202
        messages.append(message.decode())

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    s.instantiate(callbacks=callbacks, loggingOn=True)
    s._test_callbacks = callbacks  # (kept alive as long as the instance)
    return s, {v.name: v.valueReference for v in md.modelVariables}


def _status(call) -> int:  # noqa: ANN001
    try:
        call()
    except FMICallException as exc:
        return int(str(exc).split("status ")[1].split()[0])
    return 0


@pytest.mark.parametrize(("fmu", "name", "value"), [("thermal", "L", -1.0), ("structure", "zeta", 1.0)])
def test_a_refused_parameter_is_an_error_at_initialization(dist: Path, fmu: str, name: str, value: float) -> None:
    messages: list[str] = []
    s, vr = _slave(dist, fmu, messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr[name]], [value])
    assert _status(s.exitInitializationMode) == 3
    assert any(f"{name} = {value}" in m and "out of range" in m for m in messages), messages
    s.terminate()
    s.freeInstance()


def test_refused_calls_are_errors_and_a_step_the_solver_cannot_take_is_a_discard(dist: Path) -> None:
    messages: list[str] = []
    s, vr = _slave(dist, "thermal", messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["max_newton"]], [2])  # too few Newton iterations for a 20 s step
    s.exitInitializationMode()
    assert _status(lambda: s.setReal([vr["L"]], [2.0])) == 3  # a fixed parameter after initialization
    assert _status(lambda: s.getReal([99999])) == 3  # an unknown value reference
    assert _status(lambda: s.doStep(0.0, 0.0)) == 3  # a step size that is not > 0
    assert _status(lambda: s.doStep(5.0, 0.1)) == 3  # not the model's time
    assert _status(lambda: s.doStep(0.0, 20.0)) == 2  # Newton does not converge: a smaller step may
    assert _status(lambda: s.doStep(0.0, 0.1)) == 0  # and does; the refused calls changed nothing
    assert s.getReal([vr["L"]])[0] != 2.0
    s.terminate()
    s.freeInstance()


def test_simulate_fmu_with_a_bad_start_value_fails_instead_of_returning_two_rows(dist: Path) -> None:
    """(fmpy's one-line recipe: before, initialization returned fmi2OK and the run 'succeeded' with the rows at
    t = 0, the message only in a debug log.)"""
    with pytest.raises(Exception, match="fmi2ExitInitializationMode failed with status 3"):
        simulate_fmu(str(dist / "thermal.fmu"), stop_time=1.0, start_values={"L": -1.0})


@pytest.mark.parametrize("fmu", ["thermal", "structure"])
def test_after_terminate_values_are_read_but_not_set_or_stepped_until_reset(dist: Path, fmu: str) -> None:
    """FMI 2.0's state "terminated": gets are allowed, sets and doStep are errors (they were accepted, and the
    model stepped on); fmi2Reset makes the instance usable again."""
    messages: list[str] = []
    s, vr = _slave(dist, fmu, messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 0.1)
    first_input = next(name for name in vr if name.startswith(("slope_V[", "N_T[")))
    out = next(name for name in vr if name.startswith(("T_mean[", "slope_V[")) and name != first_input)
    before = s.getReal([vr[out]])[0]
    s.terminate()
    assert s.getReal([vr[out]])[0] == before
    assert _status(lambda: s.setReal([vr[first_input]], [1e-3])) == 3
    assert _status(lambda: s.doStep(0.1, 0.1)) == 3
    assert any("after fmi2Terminate" in m for m in messages)
    assert s.getReal([vr[out]])[0] == before  # nothing moved
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    assert _status(lambda: s.doStep(0.0, 0.1)) == 0
    s.terminate()
    s.freeInstance()
