"""The in-memory API: :func:`simulate` runs an SSP system as ``thermoflutter run`` does and returns the
recorded outputs as numpy arrays with the run's summary (the role of ``fmpy.simulate_fmu``)::

    from thermoflutter import simulate
    result = simulate("dist/hst_coupled.ssp", stop=100, step=0.1, parameters={"thermal.beta": "80deg"})
    result["structure.tip_V"]      # numpy array on result.time
    result.summary                 # the dict that `run --json` prints
    result.to_dataframe()          # pandas, where installed

``thermoflutter run`` is this run with writers attached (:class:`~thermoflutter.app.observers.CsvWriter`,
the iteration and step logs): the numbers are the same, bit for bit.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cosim_master import CouplingOptions
from thermoflutter.app.observers import OBSERVER_HOOKS, ArrayRecorder, RunObserver
from thermoflutter.app.runner import SET_BY_RUN, RunOptions, run
from thermoflutter.io.system import InputError, prepare

__all__ = ["SimulationError", "SimulationResult", "simulate"]


class SimulationError(RuntimeError):
    """A run that did not complete; ``result`` holds what it computed up to the failure. Where the coupling
    failed (``__cause__`` a :class:`cosim_master.CouplingError`): ``time`` the end of the step tried [s],
    ``step`` its number (from 1), ``iterations`` its passes and ``residuals`` their relative fixed-point
    residuals (one dict per pass, field -> value); None otherwise (``__cause__`` says what ended the run)."""

    def __init__(self, message: str, result: SimulationResult, cause: BaseException | None = None) -> None:
        super().__init__(message)
        self.result = result
        self.time: float | None = getattr(cause, "time", None)
        self.step: int | None = getattr(cause, "step", None)
        self.iterations: int | None = getattr(cause, "iterations", None)
        self.residuals: list[dict[str, float]] | None = getattr(cause, "residuals", None)


@dataclass
class SimulationResult:
    """The recorded outputs of a run: ``time`` [s] and one array per variable, by ``component.variable``
    (``result["structure.tip_V"]``), their ``units``, and the run's ``summary``."""

    time: np.ndarray
    values: np.ndarray
    variables: list[str]
    units: dict[str, str]
    summary: dict[str, Any]
    ok: bool = True
    error: str = ""
    _index: dict[str, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._index = {name: i for i, name in enumerate(self.variables)}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.values[:, self._index[name]]
        except KeyError:
            raise KeyError(
                f"no recorded variable {name!r}; recorded: {', '.join(self.variables)} "
                "(record='all' records every output)"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def keys(self) -> list[str]:
        """The recorded variables (``component.variable``)."""
        return list(self.variables)

    def to_dataframe(self) -> Any:
        """A pandas DataFrame indexed by time, one column per variable (``component.variable [unit]``)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - pandas is optional
            raise ImportError("to_dataframe() needs pandas (pip install pandas)") from exc
        columns = [f"{v} [{self.units[v]}]" for v in self.variables]
        return pd.DataFrame(self.values, index=pd.Index(self.time, name="time [s]"), columns=columns)


def parameter_settings(parameters: Mapping[str, Any] | None) -> list[str]:
    """``{"thermal.beta": "80deg", "structure.zeta": 0.01}`` -> the ``--set`` items ``thermal.beta=80deg``,
    ``structure.zeta=0.01`` (numbers written so that they read back exactly; a key without a component sets
    the parameter in every component that has it, as ``--set Omega=0.3`` does)."""
    items = []
    for key, value in (parameters or {}).items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, int | float | np.floating | np.integer):
            text = repr(float(value)) if not isinstance(value, int | np.integer) else str(int(value))
        elif isinstance(value, str):
            text = value
        else:
            raise InputError(f"parameters[{key!r}] = {value!r}: give a number or a string such as '80deg'")
        items.append(f"{key}={text}")
    return items


_RUN_FIELDS = {f.name for f in dataclasses.fields(RunOptions)} - {"stop", "step", "start", "settings"}
_COUPLING_FIELDS = {f.name for f in dataclasses.fields(CouplingOptions)} - set(SET_BY_RUN)


def simulate(
    ssp: str | Path,
    stop: float,
    step: float,
    *,
    start: float = 0.0,
    parameters: Mapping[str, Any] | None = None,
    observers: Sequence[RunObserver] = (),
    raise_on_failure: bool = True,
    **options: Any,
) -> SimulationResult:
    """Run an SSP system from ``start`` to ``stop`` with macro steps ``step`` [s] and return its outputs.

    ``parameters``: ``{"component.parameter": value}`` with the same keys and unit strings as ``--set``
    (``{"thermal.beta": "80deg"}``). ``options``: the fields of :class:`~thermoflutter.app.runner.RunOptions`
    (``coupling``, ``explicit``, ``order``, ``record``, ``output_interval``, ``progress``,
    ``integrator_order``) and of :class:`cosim_master.CouplingOptions` (``rtol``, ``acceleration``,
    ``adaptive``, ...; their defaults are the command line's). ``observers`` get the run as it goes (e.g. a
    :class:`~thermoflutter.app.observers.CsvWriter`). Bad input raises
    :class:`~thermoflutter.io.system.InputError` before anything runs; a run that fails raises
    :class:`SimulationError` with the result computed so far (or, with ``raise_on_failure=False``, returns
    it with ``ok`` False).
    """
    given = observers
    try:  # once: a generator is consumed
        observers = None if isinstance(given, (str, bytes)) else list(given)
    except TypeError:  # not iterable
        observers = None
    if observers is None or not all(hasattr(o, h) for o in observers for h in OBSERVER_HOOKS):
        raise InputError(
            f"observers = {given!r}: a sequence of run observers, objects with start, sample, step and close "
            "(thermoflutter.app.observers: CsvWriter, StepLog, IterationLog, ...)"
        )
    unknown = sorted(set(options) - _RUN_FIELDS - _COUPLING_FIELDS)
    if unknown:
        raise InputError(
            f"simulate() got unknown option(s) {', '.join(unknown)}; options: "
            f"{', '.join(sorted(_RUN_FIELDS | _COUPLING_FIELDS))}"
        )
    run_kw = {k: v for k, v in options.items() if k in _RUN_FIELDS}
    settings = CouplingOptions(**{k: v for k, v in options.items() if k in _COUPLING_FIELDS})
    run_kw.setdefault("progress", False)
    if "order" in run_kw:  # "thermal,structure" as on the command line, or a sequence of names
        order = run_kw["order"]
        run_kw["order"] = tuple(order.split(",")) if isinstance(order, str) else tuple(order)
    opts = RunOptions(stop=stop, step=step, start=start, settings=settings, **run_kw)
    opts.validate()
    prepared = prepare(ssp, parameter_settings(parameters), origin="parameters")
    recorder = ArrayRecorder()
    try:
        outcome = run(prepared, opts, [recorder, *observers])
    finally:
        prepared.close()
    names = [f"{c}.{v}" for c, v in recorder.variables]
    result = SimulationResult(
        recorder.time.copy(),
        recorder.values.copy(),
        names,
        dict(zip(names, recorder.units, strict=True)),
        outcome.summary,
        outcome.ok,
        outcome.error,
    )
    for warning in outcome.summary.get("warnings", []):  # once for the run (runner.model_validity_warnings)
        warnings.warn(warning, RuntimeWarning, stacklevel=2)
    if not outcome.ok and raise_on_failure:
        raise SimulationError(outcome.summary.get("message", outcome.error), result, outcome.cause) from outcome.cause
    return result
