"""Thin-walled boom thermal finite-element model (Ko & Kim, paper eq. (1), (2), (12)); numpy/scipy only."""

from . import geometry
from .model import ThermalModel, ThermalSolverError, ThermalState, chord_serves
from .params import ParameterError, ThermalParams

__all__ = [
    "ThermalParams",
    "ThermalModel",
    "ThermalSolverError",
    "ThermalState",
    "ParameterError",
    "chord_serves",
    "geometry",
]
