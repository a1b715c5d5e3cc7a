"""Structural FE model of a thin-walled spacecraft boom (pure numpy/scipy).

Quadratic 3-node shear-deformable (Timoshenko) beam elements driven by a section stiffness matrix (Ko & Kim,
AIAA J. ~2003, eqs. (3)-(6), (11), (13); Librescu & Song, *Thin-Walled Composite Beams*, 2006), thermal
resultant loads, modal damping and Newmark average-acceleration time integration.
"""

from .modal import MODE_TYPES, modes
from .model import BeamModel, BeamSolverError
from .params import BeamParams, ParameterError
from .section import DOF_NAMES, STRAIN_NAMES, CrossSection, circular_tube

__all__ = [
    "BeamParams",
    "BeamModel",
    "CrossSection",
    "circular_tube",
    "ParameterError",
    "BeamSolverError",
    "STRAIN_NAMES",
    "DOF_NAMES",
    "MODE_TYPES",
    "modes",
]
