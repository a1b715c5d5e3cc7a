"""An FMI 2.0 co-simulation FMU as a :class:`~cosim_master.component.Component`, through fmpy.

Value exchange goes straight to ``fmi2GetReal``/``fmi2SetReal`` with preallocated ctypes buffers (the
fmpy wrappers check the status and raise); the FMU's log messages are captured per instance so that a
rejected step reports the FMU's own explanation.
"""

from __future__ import annotations

import atexit
import ctypes
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from .archive import safe_extract
from .component import StepRejected

_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


_EXTRACTED: dict[str, str] = {}


def _shared_extraction(fmu: Path) -> str:
    """One extraction folder per distinct FMU (by content) and process.

    Every extraction of a pythonfmu FMU is a separate copy of its shared library, and each copy keeps a
    thread and an interpreter hook alive after ``fmi2FreeInstance``; many copies in one process corrupt the
    heap at exit, and re-extracting over a loaded copy crashes at once. Re-using the folder makes the loader
    hand out the already loaded library. The folders are removed at exit.
    """
    import hashlib

    digest = hashlib.sha256(fmu.read_bytes()).hexdigest()
    folder = _EXTRACTED.get(digest)
    if folder is None or not Path(folder).exists():
        folder = str(safe_extract(fmu, tempfile.mkdtemp(prefix=f"fmu_{fmu.stem}_")))
        _EXTRACTED[digest] = folder
        atexit.register(shutil.rmtree, folder, True)
    return folder


class FmuError(RuntimeError):
    """An FMI call failed outside a time step (instantiation, parameters, state handling)."""


class FmpyComponent:
    """A co-simulation FMU driven through fmpy's low-level :class:`FMU2Slave`."""

    def __init__(self, name: str, fmu_path: str | Path, unzip_dir: str | Path | None = None) -> None:
        self.name = name
        self.fmu_path = Path(fmu_path)
        self.model_description = read_model_description(str(self.fmu_path))
        if unzip_dir is None:
            self.unzip_dir = _shared_extraction(self.fmu_path)
        else:
            self.unzip_dir = str(safe_extract(self.fmu_path, unzip_dir))
        self._vars = {v.name: v for v in self.model_description.modelVariables}
        self.messages: list[str] = []
        self._callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(self._callbacks))
        except Exception:  # noqa: BLE001 - the proxy only formats printf-style messages
            pass
        cs = self.model_description.coSimulation
        if cs is None:
            raise FmuError(f"{self.fmu_path.name} is not a co-simulation FMU")
        self.capabilities = {
            "canGetAndSetFMUstate": bool(cs.canGetAndSetFMUstate),
            "canSerializeFMUstate": bool(cs.canSerializeFMUstate),
            "canHandleVariableCommunicationStepSize": bool(cs.canHandleVariableCommunicationStepSize),
        }
        self.slave = FMU2Slave(
            guid=self.model_description.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=cs.modelIdentifier,
            instanceName=name,
        )
        self._buffers: dict[bytes, tuple[Any, np.ndarray]] = {}
        self._instantiated = False
        self._n_logged = 0
        self._n_errors = 0
        self._fatal = False

    # ----------------------------------------------------------------------------- logging
    def _log(self, component, instance_name, status, category, message) -> None:  # noqa: ANN001
        text = message.decode("utf-8", errors="replace") if isinstance(message, bytes) else str(message)
        label = _LABELS[status] if 0 <= status < len(_LABELS) else str(status)
        self.messages.append(f"[{label}] {text}")
        del self.messages[:-50]
        self._n_logged += 1
        if status >= 3:
            self._n_errors += 1
            if status == 4:
                self._fatal = True

    def last_message(self) -> str:
        return self.messages[-1] if self.messages else "(the FMU logged no message)"

    # ----------------------------------------------------------------------------- variables
    def variable_names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self._vars.items() if causality is None or v.causality == causality]

    def variable(self, name: str):  # noqa: ANN201 - fmpy ScalarVariable
        try:
            return self._vars[name]
        except KeyError:
            raise KeyError(f"component {self.name!r} has no variable {name!r}") from None

    def reference(self, variable: str) -> int:
        return int(self.variable(variable).valueReference)

    def _buffer(self, refs: np.ndarray) -> tuple[Any, np.ndarray]:
        key = np.asarray(refs, dtype=np.int64).tobytes()
        hit = self._buffers.get(key)
        if hit is None:
            vr = (ctypes.c_uint * len(refs))(*[int(r) for r in refs])
            hit = (vr, np.zeros(len(refs)))
            self._buffers[key] = hit
        return hit

    def set(self, refs: np.ndarray, values: np.ndarray) -> None:
        vr, _ = self._buffer(refs)
        vals = np.ascontiguousarray(values, dtype=float)
        self.slave.fmi2SetReal(self.slave.component, vr, len(refs),
                               vals.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))

    def get(self, refs: np.ndarray) -> np.ndarray:
        vr, buf = self._buffer(refs)
        self.slave.fmi2GetReal(self.slave.component, vr, len(refs),
                               buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        return buf.copy()

    # ----------------------------------------------------------------------------- life cycle
    def enter_initialization(self, start_time: float, parameters: dict[str, Any],
                             stop_time: float | None = None) -> None:
        """Instantiate, set up the experiment, enter initialization mode and apply the parameters
        (by name, checked against the model description)."""
        for pname in parameters:
            var = self.variable(pname)
            if var.causality != "parameter":
                raise KeyError(f"variable {pname!r} of component {self.name!r} is a {var.causality}, "
                               "not a parameter")
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
            self._instantiated = True
            self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
            self.slave.enterInitializationMode()
            for pname, value in parameters.items():
                var = self._vars[pname]
                vr = [var.valueReference]
                if var.type == "Real":
                    self.slave.setReal(vr, [float(value)])
                elif var.type == "Integer":
                    self.slave.setInteger(vr, [int(value)])
                elif var.type == "Boolean":
                    self.slave.setBoolean(vr, [bool(value)])
                else:
                    self.slave.setString(vr, [str(value)])
        except Exception as exc:
            raise FmuError(f"component {self.name!r} failed to enter initialization: {self.last_message()}") \
                from exc

    def exit_initialization(self) -> None:
        errors = self._n_errors
        try:
            self.slave.exitInitializationMode()
        except Exception as exc:
            raise FmuError(f"component {self.name!r} failed to initialize: {self.last_message()}") from exc
        if self._n_errors > errors:  # an FMU may report a failed initialization by logging an error
            raise FmuError(f"component {self.name!r} failed to initialize: {self.last_message()}")

    def setup(self, start_time: float, parameters: dict[str, Any], stop_time: float | None = None) -> None:
        """Instantiate, apply parameters and initialize in one call."""
        self.enter_initialization(start_time, parameters, stop_time)
        self.exit_initialization()

    def do_step(self, t: float, h: float) -> None:
        try:
            self.slave.doStep(t, h, noSetFMUStatePriorToCurrentPoint=False)
        except Exception as exc:
            raise StepRejected(self.name, t, self.last_message()) from exc

    def save_state(self) -> Any:
        return self.slave.getFMUstate()

    def restore_state(self, state: Any) -> None:
        errors = self._n_errors
        try:
            self.slave.setFMUstate(state)
        except Exception as exc:
            raise FmuError(f"component {self.name!r}: setFMUstate failed: {self.last_message()}") from exc
        if self._n_errors > errors:
            raise FmuError(f"component {self.name!r}: setFMUstate failed: {self.last_message()}")

    def free_state(self, state: Any) -> None:
        self.slave.freeFMUstate(state)

    def serialize_state(self, state: Any) -> bytes:
        return bytes(self.slave.serializeFMUstate(state))

    def deserialize_state(self, blob: bytes) -> Any:
        return self.slave.deSerializeFMUstate(blob)

    def terminate(self) -> None:
        if self._instantiated:
            try:
                if not self._fatal:
                    self.slave.terminate()
            finally:
                # after fmi2Fatal pythonfmu 0.7 has already released the instance's objects, and
                # fmi2FreeInstance would release them again: leak the instance instead of corrupting the heap
                if not self._fatal:
                    self.slave.freeInstance()
                self._instantiated = False
