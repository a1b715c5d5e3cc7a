"""cosim_master: an iterative co-simulation master for FMI 2.0 co-simulation components.

The algorithms (:mod:`cosim_master.coupling`) talk to components through the small
:class:`~cosim_master.component.Component` protocol, implemented for FMUs by
:class:`~cosim_master.fmpy_component.FmpyComponent` and by in-process models in the tests.
"""

from .component import Component, StepRejected
from .coupling import (
    Connection,
    CoSimulation,
    CouplingError,
    CouplingOptions,
    StepRecord,
)
from .timegrid import TimeGrid

__all__ = [
    "Component",
    "StepRejected",
    "Connection",
    "CouplingError",
    "CouplingOptions",
    "CoSimulation",
    "StepRecord",
    "TimeGrid",
]
