"""thermoflutter: thermally induced vibration and thermal flutter of spacecraft booms (Ko & Kim).

``from thermoflutter import simulate`` runs an SSP system in memory (:mod:`thermoflutter.app.simulation`).

Layout: ``thermoflutter.io`` (SSP archives, prepared systems, sections, composites, units),
``thermoflutter.analysis`` (the monolithic reference, stability, the paper's stability maps, signals) and
``thermoflutter.app`` (the command line, runs and observers, sweeps, the build, plots). Packages beside it:
``thermal_fe`` and ``beam_fe`` (the FE solvers), ``parameter_schema`` (their parameter declarations),
``fmu_support`` (the FMU glue) and ``cosim_master`` (the co-simulation master).
"""

from typing import Any

__version__ = "0.1.0"
__all__ = ["InputError", "SimulationError", "SimulationResult", "__version__", "simulate"]


def __getattr__(name: str) -> Any:
    """``simulate``, its result types and the error of bad input, imported on first use (the command line starts
    without them)."""
    if name in ("simulate", "SimulationResult", "SimulationError"):
        from thermoflutter.app import simulation

        return getattr(simulation, name)
    if name == "InputError":
        from thermoflutter.io.system import InputError

        return InputError
    raise AttributeError(f"module 'thermoflutter' has no attribute {name!r}")
