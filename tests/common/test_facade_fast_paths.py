"""The facades' per-step fast paths give what the plain paths give, bit for bit (issue 14): the model's input arrays
gathered from the value store, the doStep checks, and a state restored without the model's checks (set_own_state,
for a state the instance took itself) against one restored with them (set_state)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from in_process_facade import initialized


def _structure(tmp_path: Path):
    return initialized("structure", "structure_fmu", "ThermoflutterStructure", tmp_path)


def _set(slave, values: dict[str, float]) -> None:
    by_name = {v.name: vr for vr, v in slave.vars.items()}
    slave.set_real([by_name[n] for n in values], list(values.values()))


def _driven(slave, rng: np.random.Generator) -> dict[str, float]:
    """Random thermal loads and base motion, rates and angles, set through fmi2SetReal."""
    n = slave.n_el + 1
    values = {f"{name}[{i + 1}]": float(rng.normal(scale=scale)) for name, scale in _LOADS for i in range(n)}
    for name in ("base_acc_U", "base_acc_V", "base_acc_W", "base_angular_acc_V", "base_angular_acc_W"):
        values[name] = float(rng.normal(scale=1e-3))
    for name in ("base_vel_U", "base_vel_V", "base_vel_W", "base_angular_rate_V", "base_angular_rate_W"):
        values[name] = float(rng.normal(scale=1e-3))
    values["base_angle_V"], values["base_angle_W"] = float(rng.normal(scale=1e-4)), float(rng.normal(scale=1e-4))
    _set(slave, values)
    return values


_LOADS = (("N_T", 1e3), ("M_T_V", 10.0), ("M_T_W", 10.0))


def test_gathered_inputs_are_the_named_inputs_bit_for_bit_and_copies(tmp_path: Path) -> None:
    slave = _structure(tmp_path)
    values = _driven(slave, np.random.default_rng(1))
    n = slave.n_el + 1
    loads = np.array([values[f"{name}[{i + 1}]"] for name, _s in _LOADS for i in range(n)])
    gathered = slave._loads()
    assert gathered.tobytes() == loads.tobytes()
    names = ("base_acc_U", "base_acc_V", "base_acc_W", "base_angular_acc_V", "base_angular_acc_W")
    assert slave._base().tobytes() == np.array([values[k] for k in names]).tobytes()
    gathered[:] = 0.0  # a copy: the store keeps the inputs
    assert slave._loads().tobytes() == loads.tobytes()


def test_a_step_through_the_facade_is_the_models_step_bit_for_bit(tmp_path: Path) -> None:
    """The facade's doStep (gathered inputs, the checks in _step_refusal, finiteness by one reduction) against the
    model stepped directly with the same inputs as plain lists."""
    slave = _structure(tmp_path)
    twin = _structure(tmp_path / "twin")
    rng = np.random.default_rng(2)
    for k in range(5):
        values = _driven(slave, rng)
        n = slave.n_el + 1
        loads = [values[f"{name}[{i + 1}]"] for name, _s in _LOADS for i in range(n)]
        base = [
            values[k] for k in ("base_acc_U", "base_acc_V", "base_acc_W", "base_angular_acc_V", "base_angular_acc_W")
        ]
        rates = [
            values[k] for k in ("base_vel_U", "base_vel_V", "base_vel_W", "base_angular_rate_V", "base_angular_rate_W")
        ]
        assert slave.do_step(0.1 * k, 0.1)
        twin.model.step(0.1, loads, base, rates)
        out = twin.model.outputs()
        assert slave._outputs["slope_V"].tobytes() == out["slope_V"].tobytes()
        assert slave._outputs["slope_W"].tobytes() == out["slope_W"].tobytes()
        by_name = {v.name: vr for vr, v in slave.vars.items()}
        assert slave.get_real([by_name["tip_V"]]) == [out["tip_V"]]


@pytest.mark.parametrize(
    ("t", "h"),
    [(0.0, 0.0), (0.0, -0.1), (0.0, math.inf), (0.0, math.nan), (5.0, 0.1), (math.inf, 0.1), (math.nan, 0.1)],
)
def test_a_refused_step_steps_nothing_and_leaves_the_instance_usable(tmp_path: Path, t: float, h: float) -> None:
    slave = _structure(tmp_path)
    assert not slave.do_step(t, h)
    assert slave.model.t == 0.0  # nothing stepped
    assert slave.do_step(0.0, 0.1)  # a refused step leaves the instance usable


def test_a_non_finite_input_is_refused_by_name(tmp_path: Path) -> None:
    slave = _structure(tmp_path)
    _set(slave, {"N_T[3]": math.nan})
    assert not slave.do_step(0.0, 0.1)
    assert any("N_T[3]" in str(entry) for entry in slave.log_queue)


def test_large_finite_inputs_whose_sum_overflows_are_not_refused(tmp_path: Path) -> None:
    """The finiteness test by a sum falls back to the full test when the sum overflows."""
    slave = _structure(tmp_path)
    _set(slave, {"base_angle_V": 1.5e308, "base_angle_W": 1.5e308})  # angles enter no step: only the check sees them
    assert slave.do_step(0.0, 0.1)


def test_an_own_state_restores_like_a_checked_one(tmp_path: Path) -> None:
    """Restore (own state, no checks) and deserialize (a foreign state, checked) give the same next step."""
    slave = _structure(tmp_path)
    rng = np.random.default_rng(3)
    _driven(slave, rng)
    assert slave.do_step(0.0, 0.1)
    state = slave._get_fmu_state()
    blob = slave._fmu_state_to_bytes(state)
    assert slave.do_step(0.1, 0.1)
    first = slave._outputs["slope_V"].copy()
    slave._set_fmu_state(state)
    assert slave.do_step(0.1, 0.1)
    assert slave._outputs["slope_V"].tobytes() == first.tobytes()
    slave._set_fmu_state(slave._fmu_state_from_bytes(blob))
    assert slave.do_step(0.1, 0.1)
    assert slave._outputs["slope_V"].tobytes() == first.tobytes()
