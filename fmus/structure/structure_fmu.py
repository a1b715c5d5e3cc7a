"""FMI 2.0 co-simulation facade of the structural beam FE solver (``beam_fe``), built with pythonfmu.

Inputs: the thermal loads ``N_T[i]`` (N), ``M_T_V[i]``, ``M_T_W[i]`` (N m) at the stations.
Outputs: ``slope_V[i]``, ``slope_W[i]`` (rad), ``tip_V``, ``tip_W``, ``tip_U`` (m), ``tip_twist`` (rad),
the loads the boom exerts on the spacecraft at the clamp ``root_force_U/V/W`` (N), ``root_moment_V/W``,
``root_torque`` (N m) (``BeamModel.root_loads``), and ``frequency_hz[k]`` (the lowest natural frequencies).
The base-motion inputs ``base_acc_U/V/W`` (m/s2) and ``base_angular_acc_V/W`` (rad/s2) move the clamp with a
moving spacecraft; the root loads depend on them directly (declared in the model structure). The base rates
``base_vel_U/V/W`` (m/s) and ``base_angular_rate_V/W`` (rad/s) enter the boom's absolute momentum outputs
``momentum_U/V/W`` (N s) and ``angular_momentum_V/W`` (N m s, about the clamp), for a system's momentum budget,
and, spinning, the gyroscopic couple of the tilting spin; the base angles ``base_angle_V/W`` (rad) only a spinning
boom's angular momentum.
Equations of motion: Ko & Kim eq. (13), in the rotating frame with the gyroscopic and spin-stiffness terms when
``Omega`` is not 0 (``beam_fe.spin``).
"""

from __future__ import annotations

from typing import Any

from beam_fe import BASE_MOTION, BASE_RATES, MOMENTUM, N_FREQUENCY_OUTPUTS, BeamModel, BeamParams
from beam_fe.coefficients import coefficient_names, section_from_parameters, structure_schema
from fmu_support import FacadeBase, hold_module_dict, read_build_config

hold_module_dict(globals())  # pythonfmu 0.7 findClass reference-count bug, see fmu_support.facade
_CONFIG_FILE = "structure_build.json"
N_FREQUENCIES = N_FREQUENCY_OUTPUTS
#: the sense of each base coordinate (beam_fe.BASE_MOTION, BASE_RATES): a translation of the attachment point or a
#: rotation of the spacecraft
_BASE_SENSES = (
    "of the attachment point along X",
    "of the attachment point along Y",
    "of the attachment point along Z",
    "of the spacecraft in the XY plane (about +Z, as psi_V)",
    "of the spacecraft in the XZ plane (about -Y, as psi_W)",
)


def _base_inputs(names: tuple[str, ...], units: tuple[str, str], kinds: tuple[str, str]) -> tuple:
    """(name, unit, what) of base inputs: translations (the first three) and rotations (the last two)."""
    return tuple(
        (f"base_{name}", units[k >= 3], f"{kinds[k >= 3]} {sense}")
        for k, (name, sense) in enumerate(zip(names, _BASE_SENSES, strict=True))
    )


#: the base-motion inputs (beam_fe.BASE_MOTION): the spacecraft's motion at the clamp, in the root frame
BASE_INPUTS = _base_inputs(BASE_MOTION, ("m/s2", "rad/s2"), ("acceleration", "angular acceleration"))
#: the base rates (beam_fe.BASE_RATES): the momentum; spinning, the gyroscopic couple
RATE_INPUTS = _base_inputs(BASE_RATES, ("m/s", "rad/s"), ("velocity", "angular rate"))
#: the base angles: they enter only a spinning boom's angular momentum (the tilt of its spin), BeamModel.momentum
ANGLE_INPUTS = (
    ("base_angle_V", "rad", "attitude angle of the spacecraft in the XY plane (about +Z, as psi_V)"),
    ("base_angle_W", "rad", "attitude angle of the spacecraft in the XZ plane (about -Y, as psi_W)"),
)
#: the boom's absolute momentum (BeamModel.momentum): name, unit, what
MOMENTUM_OUTPUTS = tuple(
    zip(
        MOMENTUM,
        ("N.s", "N.s", "N.s", "N.m.s", "N.m.s"),
        (
            "linear momentum of the boom along X",
            "linear momentum of the boom along Y",
            "linear momentum of the boom along Z",
            "angular momentum of the boom about the clamp, about +Z (XY plane)",
            "angular momentum of the boom about the clamp, about -Y (XZ plane)",
        ),
        strict=True,
    )
)
#: the root loads (BeamModel.root_loads): name, unit, what (docs/conventions.md, "Root loads")
ROOT_LOADS = (
    ("root_force_U", "N", "axial force (along X)"),
    ("root_force_V", "N", "shear force along Y"),
    ("root_force_W", "N", "shear force along Z"),
    ("root_moment_V", "N.m", "bending moment in the XY plane (about +Z, conjugate to psi_V)"),
    ("root_moment_W", "N.m", "bending moment in the XZ plane (about -Y, conjugate to psi_W)"),
    ("root_torque", "N.m", "torque about +X"),
)


# the inputs the model takes as one array each, in its order: the thermal loads concat(N_T, M_T_V, M_T_W), the base
# motion, its rates and angles
_LOAD_INPUTS = ("N_T", "M_T_V", "M_T_W")
_BASE_NAMES = tuple(name for name, _u, _w in BASE_INPUTS)
_RATE_NAMES = tuple(name for name, _u, _w in RATE_INPUTS)
_ANGLE_NAMES = tuple(name for name, _u, _w in ANGLE_INPUTS)


class ThermoflutterStructure(FacadeBase):
    """Clamped thin-walled beam with tip mass, Timoshenko-type FE, modal damping, Newmark integration."""

    MODEL_ID = "ThermoflutterStructure"
    author = "thermoflutter"
    description = (
        "Structural FE solver of a clamped thin-walled boom with tip mass (Ko & Kim eq. (13)): shear-deformable "
        "beam elements driven by cross-section stiffness and mass coefficients, modal damping, Newmark average "
        "acceleration. Needs Python 3 with numpy and scipy in the importing process."
    )

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        defaults = BeamParams()
        self.n_el = int(read_build_config(__file__, _CONFIG_FILE, self.resources).get("n_el", defaults.n_el))
        n_st = self.n_el + 1
        self._build_constant("n_el", self.n_el, "number of 3-node beam elements")
        self._params_from(structure_schema())
        self._coefficient_names = list(coefficient_names())
        self._array_input("N_T", n_st, "N", "thermal axial force")
        self._array_input("M_T_V", n_st, "N.m", "thermal moment int E alpha_T (T - T_ref) y dA (XY plane)")
        self._array_input("M_T_W", n_st, "N.m", "thermal moment int E alpha_T (T - T_ref) z dA (XZ plane)")
        for name, unit, what in BASE_INPUTS:
            self._scalar_input(name, unit, f"{what}; 0: a motionless clamp", feedthrough=True)
        for name, unit, what in RATE_INPUTS:
            self._scalar_input(
                name, unit, f"{what} (the momentum; spinning: the gyroscopic couple); 0: a motionless clamp", True
            )
        for name, unit, what in ANGLE_INPUTS:
            self._scalar_input(name, unit, f"{what} (a spinning boom's angular momentum only); 0: level", True)
        self._array_output("slope_V", n_st, "rad", "beam slope dV/dx (inertial Y)")
        self._array_output("slope_W", n_st, "rad", "beam slope dW/dx (inertial Z)")
        self._scalar_output("tip_V", "m", "tip displacement along the inertial Y axis (toward the sun)")
        self._scalar_output("tip_W", "m", "tip displacement along the inertial Z axis")
        self._scalar_output("tip_U", "m", "tip axial displacement")
        self._scalar_output("tip_twist", "rad", "tip twist angle")
        for name, unit, what in ROOT_LOADS:
            self._scalar_output(
                name, unit, f"{what} the boom exerts on the spacecraft at the clamp (inertial frame)", "root"
            )
        for name, unit, what in MOMENTUM_OUTPUTS:
            self._scalar_output(name, unit, f"{what} (absolute, inertial frame)", "momentum")
        for k in range(N_FREQUENCIES):
            self._scalar_output(f"frequency_hz[{k + 1}]", "Hz", f"natural frequency {k + 1}")
        self._start_time = 0.0
        self._frequencies: dict[str, float] = {}
        self._motion: dict[str, Any] | None = None

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None) -> None:
        self._start_time = float(start_time)

    def _loads(self):
        return self._input_values(_LOAD_INPUTS)

    def _build_model(self, params: dict[str, Any]) -> BeamModel:
        params = dict(params)
        section = None
        given = params.pop("section_given")
        coeffs = {k: params.pop(k) for k in self._coefficient_names}
        if given:
            section = section_from_parameters(coeffs)
        model = BeamModel(BeamParams(**params, n_el=self.n_el), section=section)
        model.initialize(self._start_time, self._loads())
        freqs = model.frequencies_hz(N_FREQUENCIES)
        self._frequencies = {
            f"frequency_hz[{k + 1}]": float(freqs[k]) if k < len(freqs) else 0.0 for k in range(N_FREQUENCIES)
        }
        return model

    def _base(self):
        return self._input_values(_BASE_NAMES)

    def _rates(self):
        return self._input_values(_RATE_NAMES)

    def _step_model(self, dt: float) -> None:
        self.model.step(dt, self._loads(), self._base(), self._rates())

    def _refresh_outputs(self) -> None:
        out = self.model.outputs()
        self._outputs["slope_V"][:] = out["slope_V"]
        self._outputs["slope_W"][:] = out["slope_W"]
        self._motion = out  # the tip motion of the same state, for the on-demand outputs

    def _after_restore(self) -> None:
        self._motion = None

    def _lazy_scalars(self, groups: frozenset[str]) -> dict[str, float]:
        """From the model's present state (also right after a restore), the groups asked for: the tip motion and
        the frequencies ("outputs"), the root loads ("root", with the base accelerations and rates as set now: the
        outputs' declared direct feedthrough) and the boom's momentum ("momentum")."""
        out: dict[str, float] = {}
        if "outputs" in groups:
            motion = self._motion if self._motion is not None else self.model.outputs()
            out.update({name: float(motion[name]) for name in ("tip_V", "tip_W", "tip_U", "tip_twist")})
            out.update(self._frequencies)
        if "root" in groups:
            root = self.model.root_loads(self._base(), base_rate=self._rates())
            out.update({name: root[name] for name, _u, _w in ROOT_LOADS})
        if "momentum" in groups:
            angles = self._input_values(_ANGLE_NAMES)
            out.update(self.model.momentum(self._rates(), angles))
        return out
