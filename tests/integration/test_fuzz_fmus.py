"""Fuzzing the FMUs through fmpy (hypothesis): non-finite, huge, tiny and negative inputs and parameters, and
calls in the wrong order. Whatever the importer does, the FMU answers with an FMI status (an invalid input is
never OK; nothing is fmi2Fatal, which in pythonfmu 0.7 releases the instance), logs a message naming the
variable and the value through the logger callback, and the host process survives: a new instance works.
The master's errors name the component and the variable (``FmuError``/``FmuStepRejected``)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cosim_master.component import StepRejected
from cosim_master.fmpy_component import FmpyComponent, FmuError, FmuStepRejected

FMUS = ["thermal", "thermal_uncoupled", "structure"]
SPECIAL = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-308, -1e-308, 5e-324, -1.0, -1e6, 0.0]
NONFINITE = [math.nan, math.inf, -math.inf]
FUZZ = settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture], derandomize=True
)

values = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True, width=64))


class Stepped:
    """An initialized instance with a saved state to return to before every example."""

    def __init__(self, dist: Path, fmu: str) -> None:
        self.comp = FmpyComponent(f"fuzz_{fmu}", dist / f"{fmu}.fmu")
        self.comp.setup(0.0, {"beta": np.radians(80.0)} if fmu.startswith("thermal") else {})
        self.inputs = self.comp.variable_names("input")
        self.ins = np.array([self.comp.reference(n) for n in self.inputs])
        self.outs = np.array([self.comp.reference(n) for n in self.comp.variable_names("output")])
        self.u0 = np.array([0.01 if "slope" in n else 0.5 for n in self.inputs])
        self.comp.set(self.ins, self.u0)
        self.comp.do_step(0.0, 0.1)
        self.t = 0.1
        self.state = self.comp.save_state()
        self.comp.do_step(self.t, 0.1)
        self.y_ref = self.comp.get(self.outs)

    def reset(self) -> None:
        self.comp.restore_state(self.state)

    def check_still_works(self) -> None:
        """After a rejected call the restored instance steps to the reference result, bit for bit."""
        self.reset()
        self.comp.do_step(self.t, 0.1)
        assert np.array_equal(self.comp.get(self.outs), self.y_ref)


@pytest.fixture(scope="module")
def stepped(dist: Path) -> dict[str, Stepped]:
    out = {fmu: Stepped(dist, fmu) for fmu in FMUS}
    yield out
    for s in out.values():
        s.comp.free_state(s.state)
        s.comp.terminate()


def _logged_since(comp: FmpyComponent, n: int) -> list[str]:
    return comp.messages[-(comp._n_logged - n) :] if comp._n_logged > n else []


@FUZZ
@given(fmu=st.sampled_from(FMUS), index=st.integers(0, 10_000), value=values)
def test_fuzzed_input_is_rejected_at_do_step_or_gives_finite_outputs(
    stepped: dict[str, Stepped], fmu: str, index: int, value: float
) -> None:
    s = stepped[fmu]
    comp = s.comp
    s.reset()
    name = s.inputs[index % len(s.inputs)]
    comp.set(np.array([comp.reference(name)]), np.array([value]))  # accepted: checked at doStep
    n = comp._n_logged
    if not math.isfinite(value):
        with pytest.raises(FmuStepRejected) as info:
            comp.do_step(s.t, 0.1)
        assert info.value.component == comp.name and info.value.variable == name, (str(info.value), comp.messages[-3:])
        assert f"{name} = {value!r}" in str(info.value)
        assert any(f"{name} = {value!r}" in m and m.startswith("[ERROR]") for m in _logged_since(comp, n))
    else:
        try:
            comp.do_step(s.t, 0.1)
        except StepRejected as exc:  # e.g. 1e308 N thermal force: the step gives non-finite outputs
            assert _logged_since(comp, n), "a rejected step must log its reason"
            assert "not finite" in str(exc) or "failed" in str(exc), str(exc)
        else:
            assert np.isfinite(comp.get(s.outs)).all()  # accepted only with finite outputs
    assert not comp._fatal
    s.check_still_works()


@settings(max_examples=24, deadline=None, derandomize=True)
@given(fmu=st.sampled_from(FMUS), data=st.data(), value=st.one_of(st.sampled_from(SPECIAL), st.floats()))
def test_fuzzed_parameter_fails_initialization_naming_it_or_initializes(
    dist: Path, fmu: str, data: st.DataObject, value: float
) -> None:
    comp = FmpyComponent("fuzz_param", dist / f"{fmu}.fmu")
    reals = [v.name for v in comp.model_description.modelVariables if v.causality == "parameter" and v.type == "Real"]
    name = data.draw(st.sampled_from(reals), label="parameter")
    try:
        try:
            comp.setup(0.0, {name: value})
        except FmuError as exc:
            assert exc.component == "fuzz_param" and name in str(exc), str(exc)
            assert comp.messages and comp.messages[-1].startswith("[ERROR]")
            with pytest.raises(StepRejected, match="initialization failed"):  # and every later step refused
                comp.do_step(0.0, 0.1)
        else:
            assert math.isfinite(value), f"{name} = {value!r} was accepted"
            try:
                comp.do_step(0.0, 0.1)
            except StepRejected as exc:  # an extreme but finite parameter may still make the step diverge
                assert "not finite" in str(exc) or "failed" in str(exc), str(exc)
        assert not comp._fatal
    finally:
        comp.terminate()


@FUZZ
@given(
    fmu=st.sampled_from(FMUS),
    h=st.one_of(st.sampled_from([0.0, -0.1, -math.inf, math.nan, -5e-324]), st.floats(max_value=0.0)),
)
def test_non_positive_or_nan_step_size_is_refused(stepped: dict[str, Stepped], fmu: str, h: float) -> None:
    s = stepped[fmu]
    s.reset()
    with pytest.raises(FmuStepRejected, match="step size"):
        s.comp.do_step(s.t, h)
    assert s.comp.messages[-1].startswith("[ERROR]") and repr(h) in s.comp.messages[-1]
    s.check_still_works()


@FUZZ
@given(
    fmu=st.sampled_from(FMUS), t=st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 1e308]), st.floats())
)
def test_do_step_at_a_time_other_than_the_model_time_is_refused(
    stepped: dict[str, Stepped], fmu: str, t: float
) -> None:
    s = stepped[fmu]
    s.reset()
    if t == s.t:
        return
    with pytest.raises(FmuStepRejected, match="restore a state"):
        s.comp.do_step(t, 0.1)
    s.check_still_works()


@FUZZ
@given(fmu=st.sampled_from(FMUS), vr=st.one_of(st.integers(100_000, 2**32 - 1), st.sampled_from([2**32 - 1])))
def test_unknown_value_references_are_errors_not_fatal(stepped: dict[str, Stepped], fmu: str, vr: int) -> None:
    s = stepped[fmu]
    s.reset()
    with pytest.raises(FmuError, match=f"unknown value reference {vr}") as info:
        s.comp.get(np.array([vr]))
    assert info.value.component == s.comp.name
    with pytest.raises(FmuError, match=f"unknown value reference {vr}"):
        s.comp.set(np.array([vr]), np.array([1.0]))
    assert not s.comp._fatal
    s.check_still_works()


def _fresh(dist: Path, fmu: str = "thermal") -> FmpyComponent:
    comp = FmpyComponent("order", dist / f"{fmu}.fmu")
    comp.slave.instantiate(callbacks=comp._callbacks, loggingOn=True)
    comp._instantiated = True
    return comp


def _expect_error(comp: FmpyComponent, call: Callable[[], object], *words: str) -> str:
    """``call`` must return fmi2Error (fmpy raises; the FMU's native loader returns the status the facade logged,
    also for the calls that pythonfmu itself answers fmi2OK) with a logged message containing every word."""
    n = comp._n_logged
    with pytest.raises(Exception, match=r"failed with status 3 \(error\)"):
        call()
    logged = " ".join(_logged_since(comp, n))
    for w in words:
        assert w in logged, (w, logged)
    assert not comp._fatal
    return logged


def test_calls_in_the_wrong_order_are_errors_and_the_host_survives(dist: Path) -> None:
    """pythonfmu callbacks other than doStep cannot return an error status without an exception (which is
    fmi2Fatal): the facade logs the error and the FMU's native loader returns fmi2Error from the call itself;
    the instance then goes on as if the call had not been made (no later doStep is refused for it)."""
    comp = _fresh(dist)
    s = comp.slave
    beta = comp.reference("beta")
    beta0 = s.getReal([beta])[0]
    states = []
    _expect_error(comp, lambda: s.doStep(0.0, 0.1), "before initialization")
    _expect_error(comp, lambda: states.append(s.getFMUstate()), "before initialization")
    _expect_error(comp, lambda: s.exitInitializationMode(), "exitInitializationMode", "instantiated mode")
    _expect_error(comp, lambda: s.doStep(0.0, 0.1), "before initialization")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    _expect_error(comp, lambda: s.doStep(0.0, 0.1), "before initialization")
    _expect_error(comp, lambda: s.setReal([comp.reference("T_mean[1]")], [1.0]), "T_mean[1]", "cannot be set")
    _expect_error(comp, lambda: s.setReal([comp.reference("n_x")], [3.0]), "n_x", "not of type Real")
    _expect_error(comp, lambda: s.getInteger([beta]), "beta", "not of type Integer")
    _expect_error(comp, lambda: s.setBoolean([beta], [True]), "beta", "not of type Boolean")
    s.exitInitializationMode()
    _expect_error(comp, lambda: s.setReal([beta], [0.5]), "beta = 0.5", "after initialization")
    _expect_error(comp, lambda: s.enterInitializationMode(), "enterInitializationMode", "step mode")
    _expect_error(comp, lambda: s.doStep(0.0, 0.0), "step size")
    comp.do_step(0.0, 0.1)  # each refusal was its call's error: the instance steps, the refused calls changed nothing
    assert s.getReal([beta])[0] == beta0
    for st_ in states:
        comp.free_state(st_)
    comp.terminate()


def test_restoring_a_state_taken_before_initialization_is_refused(dist: Path) -> None:
    import ctypes

    from fmpy.fmi2 import fmi2FMUstate

    comp = _fresh(dist, "structure")
    empty = fmi2FMUstate()  # a host that ignores fmi2Error from getFMUstate keeps an empty state
    assert comp._raw["fmi2GetFMUstate"](comp._c, ctypes.byref(empty)) == 3
    comp.slave.setupExperiment(startTime=0.0)
    comp.slave.enterInitializationMode()
    comp.slave.exitInitializationMode()
    with pytest.raises(FmuError, match="before initialization"):
        comp.restore_state(empty)
    with pytest.raises(FmuStepRejected, match="setFMUstate rejected"):
        comp.do_step(0.0, 0.1)
    comp.free_state(empty)
    comp.terminate()


def test_the_host_survives_and_new_instances_work(dist: Path) -> None:
    """Run last in this module: after every rejection above, fresh instances of every FMU still work."""
    for fmu in FMUS:
        comp = FmpyComponent(f"after_{fmu}", dist / f"{fmu}.fmu")
        comp.setup(0.0, {})
        comp.do_step(0.0, 0.1)
        outs = np.array([comp.reference(n) for n in comp.variable_names("output")])
        assert np.isfinite(comp.get(outs)).all()
        comp.terminate()


# ------------------------------------------------------------------------------------------------- master
def _coupled(dist: Path, sets: list[str]):
    from cosim_master import CoSimulation, CouplingOptions
    from thermoflutter.io.system import prepare

    prepared = prepare(dist / "hst_coupled.ssp", sets)
    comps = {n: FmpyComponent(n, prepared.ssp.fmu_path(n)) for n in prepared.system.components}
    co = CoSimulation(comps, prepared.system.connections, CouplingOptions())
    return co, comps, prepared


def _close(comps: dict[str, FmpyComponent], prepared) -> None:
    for c in comps.values():
        c.terminate()
    prepared.close()


def test_coupled_run_names_the_fmu_and_variable_that_failed_initialization(dist: Path) -> None:
    """A parameter that passes the range checks but makes an initial output non-finite (alpha_T = 1e300:
    N_T = 0 * inf)."""
    co, comps, prepared = _coupled(dist, ["thermal.alpha_T=1e300"])
    try:
        with pytest.raises(FmuError) as info:
            co.setup(0.0, prepared.parameters)
        assert info.value.component == "thermal" and info.value.variable == "N_T[1]"
        assert "component 'thermal'" in str(info.value) and "N_T[1] = nan" in str(info.value)
    finally:
        _close(comps, prepared)


def _fmu_class(module: str, name: str) -> type:
    """The class of a loaded FMU: pythonfmu runs the FMUs in the host's interpreter, so a test can patch it to
    play a misbehaving FMU."""
    import sys

    return getattr(sys.modules[module], name)


def test_coupled_run_names_the_fmu_and_variable_of_a_rejected_step(dist: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The structure's solver goes wrong in the third step (a NaN slope): the structure FMU discards the step,
    and the master's error names the component and the variable."""
    co, comps, prepared = _coupled(dist, ["thermal.beta=80deg"])
    try:
        co.setup(0.0, prepared.parameters)
        cls = _fmu_class("structure_fmu", "ThermoflutterStructure")
        original = cls._refresh_outputs

        def bad_refresh(self) -> None:
            original(self)
            if self.model.t > 0.25:
                self._outputs["slope_V"][7] = math.nan

        monkeypatch.setattr(cls, "_refresh_outputs", bad_refresh)
        with pytest.raises(StepRejected) as info:
            for _ in range(5):
                co.step(0.1)
        exc = info.value
        assert exc.component == "structure" and getattr(exc, "variable", None) == "slope_V[8]"
        assert "component 'structure'" in str(exc) and "slope_V[8] = nan" in str(exc)
    finally:
        _close(comps, prepared)


def test_coupled_run_names_the_fmu_and_variable_of_non_finite_outputs(
    dist: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A (third-party-like) FMU that returns OK with a NaN output: the master refuses to feed it to the other
    FMU and names the producing component and variable (not the component that would have received it)."""
    co, comps, prepared = _coupled(dist, ["thermal.beta=80deg"])
    try:
        co.setup(0.0, prepared.parameters)
        cls = _fmu_class("thermal_fmu", "ThermoflutterThermal")
        original = cls.do_step

        def lying_step(self, current_time: float, step_size: float) -> bool:
            ok = original(self, current_time, step_size)
            if ok and current_time > 0.15:
                self._outputs["M_T_V"][4] = math.nan  # after the FMU's own output check: status OK
            return ok

        monkeypatch.setattr(cls, "do_step", lying_step)
        with pytest.raises(Exception) as info:
            for _ in range(5):
                co.step(0.1)
        msg = str(info.value)
        assert "'thermal'" in msg and "M_T_V[5] = nan" in msg, msg
        assert "'structure'" not in msg, msg
    finally:
        _close(comps, prepared)


def test_each_fmu_log_reaches_its_own_component(dist: Path) -> None:
    """fmpy's native logger proxy keeps one global Python logger: FmpyComponent routes every message by the
    componentEnvironment token, so the error of the first of several live instances is reported by it."""
    comps = [FmpyComponent(f"live_{f}", dist / f"{f}.fmu") for f in FMUS]
    try:
        for c in comps:
            c.setup(0.0, {})
        first = comps[0]
        first.set(np.array([first.reference("slope_W[2]")]), np.array([math.inf]))
        with pytest.raises(FmuStepRejected, match=r"slope_W\[2\] = inf") as info:
            first.do_step(0.0, 0.1)
        assert info.value.component == "live_thermal" and info.value.variable == "slope_W[2]"
        assert all(not c.messages for c in comps[1:])
    finally:
        for c in comps:
            c.terminate()
