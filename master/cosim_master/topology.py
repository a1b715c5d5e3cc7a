"""Who is coupled to whom: connections, their grouping into fields, and what the coupling order implies.

A :class:`Connection` is one scalar ``src.src_var -> dst.dst_var`` (SSP ``ssd:Connection``). The connections
from one component to another form one :class:`Field`, exchanged as one vector (preCICE's data on a mesh:
one convergence measure and one acceleration block per field). Every input has at most one inbound
connection.

In a Gauss–Seidel pass the components step in the coupling order, so a field into a component that comes
*later* than its source is passed forward within the pass and is consistent with its source by
construction, while a field into an *earlier* component is fed back: it was delivered from the previous
pass (or the prediction) and carries the fixed-point residual H(x) - x the convergence measure and the
acceleration act on (preCICE's ``serial-implicit`` with the second participant's data). In Jacobi (preCICE
``parallel-implicit``) every field is fed back. :attr:`Topology.iterated` lists those fields and
:attr:`Topology.slices` their places in the concatenated vector the acceleration works on.

:attr:`Topology.fixed_step_components` are the components that declare
``canHandleVariableCommunicationStepSize = false`` (FMI 2.0): they refuse step cuts, adaptive steps and a
shorter last step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .component import Component

FloatArray = npt.NDArray[np.float64]  # the values of a field


@dataclass(frozen=True)
class Connection:
    """One scalar connection ``src.src_var -> dst.dst_var`` (SSP ``ssd:Connection``)."""

    src: str
    src_var: str
    dst: str
    dst_var: str


@dataclass
class Field:
    """All connections from one component to another, exchanged as one vector."""

    name: str
    src: str
    dst: str
    src_refs: npt.NDArray[np.int64]
    dst_refs: npt.NDArray[np.int64]
    src_vars: list[str]
    dst_vars: list[str]


class Topology:
    """The fields of ``connections`` between ``components`` and what the coupling order and scheme make of them.

    ``order`` (default: the components as given) must name every component exactly once; every connection
    must join existing variables, and every input have one inbound connection at most (else ValueError).
    """

    def __init__(
        self,
        components: Mapping[str, Component],
        connections: Sequence[Connection],
        scheme: str,
        order: Sequence[str] | None = None,
    ) -> None:
        self.components = components
        order = order or tuple(components)
        missing = [n for n in order if n not in components]
        if missing or len(set(order)) != len(components):
            raise ValueError(
                f"coupling order {order!r} must name every component exactly once (components: {', '.join(components)})"
            )
        self.order: tuple[str, ...] = tuple(order)
        self.fields = self._group(connections)
        # components that declare canHandleVariableCommunicationStepSize = false
        self.fixed_step_components = [name for name, comp in components.items() if _fixed_step(comp)]
        self.into = {n: [f for f in self.fields if f.dst == n] for n in self.order}
        self.out_of = {n: [f for f in self.fields if f.src == n] for n in self.order}
        gs = scheme == "gauss-seidel"
        self.iterated = [f for f in self.fields if not gs or self.feeds_back(f)]  # the fields with a residual
        self.slices: dict[str, slice] = {}
        start = 0
        for f in self.iterated:
            self.slices[f.name] = slice(start, start + len(f.src_refs))
            start += len(f.src_refs)

    def _group(self, connections: Sequence[Connection]) -> list[Field]:
        groups: dict[tuple[str, str], list[Connection]] = {}
        seen_inputs: set[tuple[str, str]] = set()
        for c in connections:
            for comp, var, role in ((c.src, c.src_var, "start"), (c.dst, c.dst_var, "end")):
                if comp not in self.components:
                    raise ValueError(
                        f"connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var}: "
                        f"no component named {comp!r} ({role} element)"
                    )
                try:
                    self.components[comp].reference(var)
                except KeyError:
                    raise ValueError(
                        f"connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var}: component "
                        f"{comp!r} has no variable {var!r}"
                    ) from None
            if (c.dst, c.dst_var) in seen_inputs:
                raise ValueError(f"input {c.dst}.{c.dst_var} has more than one inbound connection")
            seen_inputs.add((c.dst, c.dst_var))
            groups.setdefault((c.src, c.dst), []).append(c)
        fields = []
        for (src, dst), conns in groups.items():
            fields.append(
                Field(
                    name=f"{src}->{dst}",
                    src=src,
                    dst=dst,
                    src_refs=np.array([self.components[src].reference(c.src_var) for c in conns], dtype=np.int64),
                    dst_refs=np.array([self.components[dst].reference(c.dst_var) for c in conns], dtype=np.int64),
                    src_vars=[c.src_var for c in conns],
                    dst_vars=[c.dst_var for c in conns],
                )
            )
        return fields

    def feeds_back(self, f: Field) -> bool:
        """True for a field into a component that comes earlier in the Gauss–Seidel order than its
        source: it was delivered from the previous pass, so its residual is H(x) - x of this pass."""
        return self.order.index(f.dst) < self.order.index(f.src)


def _fixed_step(comp: Component) -> bool:
    """True if ``comp`` declares capabilities and among them not canHandleVariableCommunicationStepSize."""
    capabilities: Any = getattr(comp, "capabilities", {})
    return bool(capabilities) and not capabilities.get("canHandleVariableCommunicationStepSize", False)
