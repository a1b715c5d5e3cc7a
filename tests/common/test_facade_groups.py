"""On-demand scalar outputs are computed by group, only when an output of the group is read (fmu_support.FacadeBase,
in process through the thermal FMU's class): reading the temperature range does not evaluate the solar load of the
powers, and the station outputs written straight into the store equal the model's outputs() bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from in_process_facade import initialized


def _thermal(tmp_path: Path):
    return initialized("thermal", "thermal_fmu", "ThermoflutterThermal", tmp_path, beta=1.3)


def _refs(slave, names: list[str]) -> list[int]:
    by_name = {v.name: vr for vr, v in slave.vars.items()}
    return [by_name[n] for n in names]


def test_reading_the_temperature_range_does_not_compute_the_powers(tmp_path: Path) -> None:
    slave = _thermal(tmp_path)
    calls = {"powers": 0, "range": 0}
    model = slave.model
    for name in calls:
        original = getattr(model, {"powers": "powers", "range": "temperature_range"}[name])

        def counted(original=original, name=name):
            calls[name] += 1
            return original()

        setattr(model, {"powers": "powers", "range": "temperature_range"}[name], counted)
    slave.set_real(_refs(slave, ["slope_V[3]"]), [0.01])
    assert slave.do_step(0.0, 0.1)
    t_max, t_min = slave.get_real(_refs(slave, ["T_max", "T_min"]))
    assert calls == {"powers": 0, "range": 1}
    assert t_max == float(model.T.max()) and t_min == float(model.T.min())
    absorbed, emitted = slave.get_real(_refs(slave, ["absorbed_power", "emitted_power"]))
    assert calls == {"powers": 1, "range": 1}
    assert absorbed == model._absorbed() and emitted == model._emitted() and absorbed > 0.0
    slave.get_real(_refs(slave, ["T_max", "absorbed_power"]))  # both fresh until the next step
    assert calls == {"powers": 1, "range": 1}


def test_station_outputs_in_the_store_are_the_models_outputs_bit_for_bit(tmp_path: Path) -> None:
    slave = _thermal(tmp_path)
    n = slave.n_x + 1
    slave.set_real(_refs(slave, [f"slope_V[{i}]" for i in range(1, n + 1)]), list(np.linspace(0, 0.02, n)))
    for k in range(4):
        assert slave.do_step(0.1 * k, 0.1)
    expected = slave.model.outputs()
    for name in ("T_mean", "T_pert", "N_T", "M_T_V", "M_T_W", "T_ring"):
        size = slave.n_phi if name == "T_ring" else n
        got = slave.get_real(_refs(slave, [f"{name}[{i}]" for i in range(1, size + 1)]))
        assert np.array_equal(got, expected[name]), name
    Tm = slave.model.T.reshape(n, slave.n_phi)  # the outputs' definition (eq. (1)'s first harmonic), formed apart
    assert np.array_equal(expected["T_mean"], Tm @ slave.model._w0 / (2.0 * np.pi))
    assert np.array_equal(expected["T_pert"], np.hypot(Tm @ slave.model._wc / np.pi, Tm @ slave.model._ws / np.pi))
