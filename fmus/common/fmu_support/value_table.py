"""The value table a facade shares with the FMU's native loader (``fmus/native/fmu_loader.c``): the flat store of
the Real variables and what the loader may serve from it without entering Python.

``fmi2GetReal``/``fmi2SetReal`` through pythonfmu cost 10-20 us each (the GIL, a Python list of the references,
the call, a list of the values back), about 0.1 ms of every coupled macro step. The loader answers the calls that
are plain copies itself, in well under a microsecond:

* a get of variables that are all current: the array inputs and outputs (written by ``doStep``, a restore or a set)
  and the on-demand scalar outputs of a group that has been computed since it went stale;
* a set of inputs that are all plain (no feedthrough: setting one only stores the value).

Anything else (parameters, constants, stale on-demand outputs, feedthrough inputs, unknown references, non-Real
types) goes to pythonfmu and the facade exactly as before, so an importer sees the same doubles and the same
statuses either way. The layout below is the C struct ``value_table`` of ABI 2; this module and the loader are its
only two places.

The facade hands the table over while pythonfmu instantiates it (the loader takes it only then, on the
instantiating thread), fills it when its store exists (:meth:`ValueTable.bind`) and marks the groups of its
on-demand outputs fresh or stale (:meth:`ValueTable.mark`). Without the loader (the stock binary, a host that loads
the class in process, the tests) :func:`share` returns None and every call takes the Python path.
"""

from __future__ import annotations

import ctypes
import sys
from pathlib import Path

import numpy as np

ABI = 2
KIND_PYTHON = 0  # get: the facade answers
KIND_CURRENT = 1  # get: the stored value is current
KIND_GROUP = 2  # get: KIND_GROUP + g, current while group g is fresh
MAX_GROUPS = 255 - KIND_GROUP
SHARE_FUNCTION = "thermoflutter_share_values"

_U8P = ctypes.POINTER(ctypes.c_uint8)


class ValueTable(ctypes.Structure):
    """The C ``value_table`` (ABI 2). The numpy arrays it points into are kept here, so that they live as long as
    the table."""

    _fields_ = [
        ("abi", ctypes.c_uint64),
        ("enabled", ctypes.c_uint64),
        ("n", ctypes.c_uint64),
        ("n_groups", ctypes.c_uint64),
        ("values", ctypes.POINTER(ctypes.c_double)),
        ("get_kind", _U8P),
        ("set_plain", _U8P),
        ("fresh", _U8P),
        ("call_status", ctypes.c_uint64),
    ]

    def __init__(self) -> None:
        super().__init__(abi=ABI, enabled=0)
        self._arrays: tuple[np.ndarray, ...] = ()
        self._fresh = np.zeros(0, dtype=np.uint8)

    def report(self, status: int) -> None:
        """The facade logged a message of FMI status ``status`` in the present FMI call: the loader, which resets
        ``call_status`` before each call it forwards, returns the worst status reported (pythonfmu returns
        fmi2OK from setters, initialization and state calls whatever the facade logs, and fmi2Discard for every
        refused doStep)."""
        if status > self.call_status:
            self.call_status = status

    def bind(self, values: np.ndarray, get_kind: np.ndarray, set_plain: np.ndarray, n_groups: int) -> None:
        """Point the table at the store ``values`` (float64, by value reference) with the kinds of its entries
        (``get_kind``: :data:`KIND_PYTHON`, :data:`KIND_CURRENT` or :data:`KIND_GROUP` + g; ``set_plain``: 1 for a
        plain input) and ``n_groups`` groups of on-demand outputs, all stale; then enable it."""
        if values.dtype != np.float64 or not values.flags.c_contiguous:
            raise ValueError("the value store must be a contiguous float64 array")
        if n_groups > MAX_GROUPS:
            raise ValueError(f"{n_groups} groups of on-demand outputs: at most {MAX_GROUPS} fit the table")
        self.enabled = 0
        kinds = np.ascontiguousarray(get_kind, dtype=np.uint8)
        plain = np.ascontiguousarray(set_plain, dtype=np.uint8)
        if kinds.shape != values.shape or plain.shape != values.shape:
            raise ValueError("the kinds must have one entry per value reference")
        self._fresh = np.zeros(max(1, n_groups), dtype=np.uint8)
        self._arrays = (values, kinds, plain, self._fresh)
        self.n = values.size
        self.n_groups = n_groups
        self.values = values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.get_kind = kinds.ctypes.data_as(_U8P)
        self.set_plain = plain.ctypes.data_as(_U8P)
        self.fresh = self._fresh.ctypes.data_as(_U8P)
        self.enabled = 1

    def mark(self, groups: list[int] | slice, fresh: bool) -> None:
        """Groups (indices, or a slice: all) of on-demand outputs are now current (``fresh``) or stale."""
        self._fresh[groups] = 1 if fresh else 0

    def mark_all_stale(self) -> None:
        """Every group of on-demand outputs is stale (after a step or a restore)."""
        self._fresh.fill(0)


def loader_library(resources: str | None, model_identifier: str) -> Path | None:
    """The FMU's loader binary beside its resources (``binaries/linux64/<modelIdentifier>.so``), if there is one."""
    if not resources or not sys.platform.startswith("linux"):
        return None
    path = Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}.so"
    return path if path.is_file() else None


def share(resources: str | None, model_identifier: str) -> ValueTable | None:
    """A new table, handed to the FMU's loader if this instance is being created through it; None otherwise
    (no loader, the stock binary, or an instance created in process)."""
    path = loader_library(resources, model_identifier)
    if path is None:
        return None
    try:
        lib = ctypes.CDLL(str(path))  # already loaded by the host: the same handle
        function = getattr(lib, SHARE_FUNCTION)
    except (OSError, AttributeError):  # the stock binary, or a loader without the table
        return None
    function.argtypes = [ctypes.POINTER(ValueTable)]
    function.restype = ctypes.c_int
    table = ValueTable()
    return table if function(ctypes.byref(table)) == 1 else None
