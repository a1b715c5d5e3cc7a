"""cosim_master: an iterative co-simulation master for FMI 2.0 co-simulation components.

The coupling follows preCICE's schemes (implicit and explicit, Gauss–Seidel = serial and Jacobi =
parallel, convergence measures on the fixed-point residual, acceleration with IQN-ILS after Degroote,
Bathe & Vierendeels 2009) and MasterSim's step control (step cut, error-controlled adaptive steps).

Module map:

* :mod:`~cosim_master.coupling`: :class:`CoSimulation`, the façade: builds the parts below, initializes
  the components and runs them (``setup``, ``step``, ``adaptive_step``, ``run``);
* :mod:`~cosim_master.options`: :class:`CouplingOptions`, their validation and
  :func:`~cosim_master.options.option_fields` (the fields with their help text, unit and flag);
* :mod:`~cosim_master.records`: :class:`StepRecord`, :class:`~cosim_master.records.Timers`,
  :class:`CouplingError`;
* :mod:`~cosim_master.topology`: :class:`Connection`, the grouping into fields, the fields fed back in
  the Gauss–Seidel order, the fixed-step components;
* :mod:`~cosim_master.checkpoint`: the master's memory across steps and the
  :class:`~cosim_master.checkpoint.Checkpoint` that saves and restores it with the components' states;
* :mod:`~cosim_master.iteration`: the coupling iteration of one macro step (explicit and implicit passes,
  convergence measure, prediction, acceleration calls);
* :mod:`~cosim_master.time_control`: fixed grid steps, step cut, adaptive steps with their error estimates;
* :mod:`~cosim_master.acceleration`: none, constant relaxation, Aitken, IQN-ILS;
* :mod:`~cosim_master.timegrid`: the uniform time grid t_k = t0 + k h and the communication step sizes;
* :mod:`~cosim_master.component`: the :class:`Component` protocol the master talks to, and
  :class:`StepRejected`;
* :mod:`~cosim_master.fmpy_component`: an FMU as a component, through fmpy (:class:`FmpyComponent
  <cosim_master.fmpy_component.FmpyComponent>`), besides the in-process models of the tests;
* :mod:`~cosim_master.archive`: safe extraction of FMU/SSP archives and XML checks.
"""

from .component import Component, StepRejected
from .coupling import CoSimulation
from .options import CouplingOptions
from .records import CouplingError, StepRecord
from .timegrid import TimeGrid
from .topology import Connection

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
