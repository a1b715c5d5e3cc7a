"""FMI 2.0 co-simulation facade of the thermal FE solver (``thermal_fe``), shared by the coupled and the
uncoupled thermal FMU (``thermal_fmu.py``, ``thermal_uncoupled_fmu.py``), built with pythonfmu.

Inputs: the beam slopes ``slope_V[i]``, ``slope_W[i]`` at the stations (rad, inertial frame).
Outputs: ``T_mean[i]``, ``T_pert[i]`` (K), thermal loads ``N_T[i]`` (N), ``M_T_V[i]``, ``M_T_W[i]`` (N m).
Parameters: the FMI parameters of :meth:`thermal_fe.ThermalParams.schema` (not the build-time mesh sizes).
The physics is eq. (1) of Ko & Kim; this file only moves numbers between FMI and the solver.
"""

from __future__ import annotations

from typing import Any

from fmu_support import FacadeBase, read_build_config
from thermal_fe import ThermalModel, ThermalParams, geometry

_CONFIG_FILE = "thermal_build.json"  # resources/thermal_build.json


class ThermalFacade(FacadeBase):
    """Thermal FE solver of the thin-walled boom wall (Ko & Kim eq. (1)); ``COUPLED`` selects the heating
    cos(beta - dV/dx) (coupled) or cos(beta) (uncoupled)."""

    MODEL_ID = "ThermalFacade"
    COUPLED = True
    author = "thermoflutter"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        defaults = ThermalParams()
        config = read_build_config(__file__, _CONFIG_FILE, self.resources)  # this FMU's mesh
        self.n_x = int(config.get("n_x", defaults.n_x))
        self.n_phi = int(config.get("n_phi", defaults.n_phi))
        n_st = self.n_x + 1
        self._build_constant("n_x", self.n_x, "number of axial elements")
        self._build_constant("n_phi", self.n_phi, "number of circumferential elements")
        self._params_from(ThermalParams.schema())
        self._array_input("slope_V", n_st, "rad", "beam slope dV/dx in the sun plane (inertial)")
        self._array_input("slope_W", n_st, "rad", "beam slope dW/dx out of the sun plane (inertial)")
        self._scalar_input(
            "attitude_V", "rad", "spacecraft attitude angle in the sun plane (about +Z), added to slope_V; 0: fixed"
        )
        self._scalar_input(
            "attitude_W", "rad", "spacecraft attitude angle out of the sun plane (about -Y), added to slope_W"
        )
        self._array_output("T_mean", n_st, "K", "circumferential mean wall temperature")
        self._array_output("T_pert", n_st, "K", "first-harmonic (perturbation) temperature amplitude")
        self._array_output("N_T", n_st, "N", "thermal axial force int E alpha_T (T - T_ref) dA")
        self._array_output("M_T_V", n_st, "N.m", "thermal moment int E alpha_T (T - T_ref) y dA (XY plane)")
        self._array_output("M_T_W", n_st, "N.m", "thermal moment int E alpha_T (T - T_ref) z dA (XZ plane)")
        self._array_output(
            "T_ring",
            self.n_phi,
            "K",
            "wall temperature around the mid-span section (phi_j = 2 pi (j - 1) / n_phi from +Y toward +Z)",
            label="node",
        )
        self._scalar_output("T_max", "K", "maximum wall temperature", "range")
        self._scalar_output("T_min", "K", "minimum wall temperature", "range")
        self._scalar_output("absorbed_power", "W", "absorbed solar power", "power")
        self._scalar_output("emitted_power", "W", "net radiated power", "power")
        self._scalar_output("newton_iterations", "1", "Newton iterations of the last step", "solver")
        self._iterations = 0

    def _build_model(self, params: dict[str, Any]) -> ThermalModel:
        model = ThermalModel(ThermalParams(**params, n_x=self.n_x, n_phi=self.n_phi, coupled=self.COUPLED))
        model.initialize(0.0 if self._start_time is None else self._start_time, *self._slopes())
        return model

    def _slopes(self) -> tuple[Any, Any]:
        """The slopes in the sun's frame: the structure's (relative to the spacecraft) turned by its attitude."""
        return (
            geometry.slope_in_sun_frame(self._inputs["slope_V"], self._inputs["attitude_V"][0]),
            geometry.slope_in_sun_frame(self._inputs["slope_W"], self._inputs["attitude_W"][0]),
        )

    _start_time: float | None = None

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None) -> None:
        self._start_time = float(start_time)

    def _step_model(self, dt: float) -> None:
        self._iterations = self.model.step(dt, *self._slopes())

    def _refresh_outputs(self) -> None:
        self.model.station_outputs(self._outputs)  # straight into the FMU's output store

    def _lazy_scalars(self, groups: frozenset[str]) -> dict[str, float]:
        """The groups asked for: the temperature range ("range"), the absorbed and radiated powers ("power", which
        evaluate the solar load) and the Newton iterations of the last step ("solver")."""
        out: dict[str, float] = {}
        if "range" in groups:
            out.update(self.model.temperature_range())
        if "power" in groups:
            out.update(self.model.powers())
        if "solver" in groups:
            out["newton_iterations"] = float(self._iterations)
        return out
