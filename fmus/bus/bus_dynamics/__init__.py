"""Rigid spacecraft bus in small-angle attitude motion about its two transverse axes (pure numpy): the bus the
boom is clamped to (issue 13), with a PD attitude controller."""

from .model import BusModel, BusSolverError
from .params import BusParams, ParameterError

__all__ = ["BusModel", "BusParams", "BusSolverError", "ParameterError"]
