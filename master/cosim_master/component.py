"""The component protocol the coupling algorithms use (FMI 2.0 co-simulation semantics)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

Reader = Callable[[], np.ndarray]  # a prepared get of fixed references: their values now (a new array)
Writer = Callable[[np.ndarray], None]  # a prepared set of fixed references


class StepRejected(RuntimeError):
    """A component could not complete ``do_step`` (FMI Discard/Error); carries the component's message."""

    def __init__(self, component: str, time: float, message: str) -> None:
        super().__init__(f"component {component!r} rejected the step at t = {time:g} s: {message}")
        self.component = component
        self.time = time
        self.message = message


@runtime_checkable
class Component(Protocol):
    """What the master needs of a co-simulation slave.

    Variables are addressed by integer references obtained once from :meth:`reference`;
    ``get``/``set`` move float arrays. ``save_state`` returns an opaque handle that stays valid until
    :meth:`free_state`, and may be restored any number of times.
    """

    name: str

    def reference(self, variable: str) -> int: ...

    def variable_names(self, causality: str | None = None) -> list[str]: ...

    def set(self, refs: np.ndarray, values: np.ndarray) -> None: ...

    def get(self, refs: np.ndarray) -> np.ndarray: ...

    def enter_initialization(self, start_time: float, parameters: dict[str, Any]) -> None: ...

    def exit_initialization(self) -> None: ...

    def do_step(self, t: float, h: float) -> None: ...

    def save_state(self) -> Any: ...

    def restore_state(self, state: Any) -> None: ...

    def free_state(self, state: Any) -> None: ...

    def terminate(self) -> None: ...


def reader(component: Component, refs: np.ndarray) -> Reader:
    """A prepared ``get`` of ``refs``: the component's own (``component.reader(refs)``, which can fix buffers and
    call arguments once), else ``component.get`` bound to ``refs``. The master and the runner read every field and
    every recorded output through one each, made when the run starts."""
    make = getattr(component, "reader", None)
    return make(refs) if make is not None else functools.partial(component.get, refs)


def writer(component: Component, refs: np.ndarray) -> Writer:
    """A prepared ``set`` of ``refs`` (``component.writer(refs)`` when it has one, else ``component.set``)."""
    make = getattr(component, "writer", None)
    return make(refs) if make is not None else functools.partial(component.set, refs)
