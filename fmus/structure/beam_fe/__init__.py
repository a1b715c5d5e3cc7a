"""Structural FE model of a thin-walled spacecraft boom (pure numpy/scipy).

3-node shear-deformable (Timoshenko) beam elements with restrained (Vlasov) warping, driven by a 7x7 section
stiffness matrix over ``STRAIN_NAMES_7`` (Ko & Kim,
AIAA J. ~2003, eqs. (3)-(6), (11), (13); Librescu & Song, *Thin-Walled Composite Beams*, 2006), thermal
resultant loads, modal damping and Newmark average-acceleration time integration.
"""

from .modal import MODE_TYPES, modes
from .model import BASE_MOTION, BASE_RATES, MOMENTUM, N_FREQUENCY_OUTPUTS, BeamModel, BeamSolverError, spin_sweep
from .params import BeamParams, ParameterError
from .section import (
    DOF_NAMES,
    INERTIA_FIELDS,
    STRAIN_NAMES,
    STRAIN_NAMES_7,
    CrossSection,
    circular_tube,
    legacy_to_7,
)

__all__ = [
    "BeamParams",
    "BeamModel",
    "CrossSection",
    "circular_tube",
    "ParameterError",
    "BeamSolverError",
    "STRAIN_NAMES",
    "STRAIN_NAMES_7",
    "INERTIA_FIELDS",
    "legacy_to_7",
    "DOF_NAMES",
    "MODE_TYPES",
    "modes",
    "spin_sweep",
    "N_FREQUENCY_OUTPUTS",
    "BASE_MOTION",
    "BASE_RATES",
    "MOMENTUM",
]
