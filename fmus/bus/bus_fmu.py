"""FMI 2.0 co-simulation facade of the rigid spacecraft bus (``bus_dynamics``), built with pythonfmu.

Inputs: the boom's root loads ``root_force_V``, ``root_force_W`` (N), ``root_moment_V``, ``root_moment_W`` (N m)
(the structural FMU's outputs of the same names). Outputs: ``attitude_V``, ``attitude_W`` (rad), their rates
(rad/s) and accelerations (rad/s2), and the clamp's velocity ``attach_vel_V/W`` (m/s) and acceleration
``attach_acc_V``, ``attach_acc_W`` (m/s2), to
be connected to the structural FMU's base-motion inputs and the thermal FMU's attitude inputs.
"""

from __future__ import annotations

from typing import Any

from bus_dynamics import BusModel, BusParams
from bus_dynamics.model import LOADS
from fmu_support import FacadeBase, hold_module_dict

hold_module_dict(globals())  # pythonfmu 0.7 findClass reference-count bug, see fmu_support.facade

#: the outputs (BusModel.outputs): name, unit, what
OUTPUTS = (
    ("attitude_V", "rad", "attitude angle in the XY plane (about +Z, the sense of the boom's psi_V)"),
    ("attitude_W", "rad", "attitude angle in the XZ plane (about -Y, the sense of the boom's psi_W)"),
    ("attitude_rate_V", "rad/s", "rate of attitude_V"),
    ("attitude_rate_W", "rad/s", "rate of attitude_W"),
    ("attitude_acc_V", "rad/s2", "angular acceleration of attitude_V"),
    ("attitude_acc_W", "rad/s2", "angular acceleration of attitude_W"),
    ("attach_vel_V", "m/s", "velocity of the clamp along Y (r_attach attitude_rate_V)"),
    ("attach_vel_W", "m/s", "velocity of the clamp along Z (r_attach attitude_rate_W)"),
    ("attach_acc_V", "m/s2", "acceleration of the clamp along Y (r_attach attitude_acc_V)"),
    ("attach_acc_W", "m/s2", "acceleration of the clamp along Z (r_attach attitude_acc_W)"),
)
_INPUT_TEXT = {
    "root_force_V": ("N", "shear force along Y the boom exerts at the clamp"),
    "root_force_W": ("N", "shear force along Z the boom exerts at the clamp"),
    "root_moment_V": ("N.m", "bending moment about +Z the boom exerts at the clamp"),
    "root_moment_W": ("N.m", "bending moment about -Y the boom exerts at the clamp"),
}


class ThermoflutterBus(FacadeBase):
    """Rigid spacecraft bus, small-angle attitude about two axes, PD attitude control, Newmark integration."""

    MODEL_ID = "ThermoflutterBus"
    author = "thermoflutter"
    description = (
        "Rigid spacecraft bus in small-angle attitude motion about its two transverse axes, driven by the boom's "
        "root loads, with a PD attitude controller (Newmark average acceleration). Needs Python 3 with numpy in "
        "the importing process."
    )

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._params_from(BusParams.schema())
        for name in LOADS:
            unit, what = _INPUT_TEXT[name]
            self._scalar_input(name, unit, what)
        for name, unit, what in OUTPUTS:
            self._scalar_output(name, unit, what)
        self._start_time = 0.0

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None) -> None:
        self._start_time = float(start_time)

    def _loads(self):
        return self._input_values(LOADS)

    def _build_model(self, params: dict[str, Any]) -> BusModel:
        model = BusModel(BusParams(**params))
        model.initialize(self._start_time, self._loads())
        return model

    def _step_model(self, dt: float) -> None:
        self.model.step(dt, self._loads())

    def _refresh_outputs(self) -> None:
        """No array outputs: the scalars are computed when read (_lazy_scalars)."""

    def _lazy_scalars(self, groups: frozenset[str]) -> dict[str, float]:
        return self.model.outputs()
