"""The component protocol the coupling algorithms use (FMI 2.0 co-simulation semantics)."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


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
