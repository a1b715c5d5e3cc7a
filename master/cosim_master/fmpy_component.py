"""An FMI 2.0 co-simulation FMU as a :class:`~cosim_master.component.Component`, through fmpy.

Value exchange goes straight to ``fmi2GetReal``/``fmi2SetReal`` with preallocated ctypes buffers (the
fmpy wrappers check the status and raise); the FMU's log messages are captured per instance so that a
rejected step reports the FMU's own explanation. Every error raised here names the component (the instance
name) and, where the FMU's message names one of its variables, carries that variable (``.variable``).
"""

from __future__ import annotations

import atexit
import ctypes
import itertools
import re
import shutil
import tempfile
import time
import weakref
import zipfile
from collections.abc import Callable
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
    fmi2FMUstate,
)
from fmpy.model_description import ModelDescription, ScalarVariable

from .archive import check_xml, safe_extract
from .component import StepRejected

_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
_WARNING = 1  # fmi2Warning: a status above it is a failed call
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


_EXTRACTED: dict[str, str] = {}

#: the parts of a component's setup whose wall time it keeps (``FmpyComponent.setup_times``), and what each is
SETUP_PARTS = {
    "load": "load (model description, extraction)",
    "instantiate": "instantiate (FMU classes, parameters)",
    "initialize": "initialize (solver build)",
}


def _status_of(wrapper: Callable[..., object]) -> Callable[..., int]:
    """An fmpy wrapper (raises on a failed call) as a function returning the FMI status."""

    def call(*args: object) -> int:
        try:
            wrapper(*args)
        except Exception:  # fmpy raises FMICallException with the status
            return 3
        return 0

    return call


class _NotInstantiated(dict[str, Any]):
    """Stands in for the call table until the first call: binds it if the slave has been instantiated (also by
    a direct ``slave.instantiate()``), else the call is an error naming the component."""

    def __init__(self, owner: FmpyComponent) -> None:
        super().__init__()
        self.owner = owner

    def __missing__(self, key: str) -> Any:
        owner = self.owner
        if owner._released:
            raise FmuError(
                f"component {owner.name!r}: {key} called after the FMU instance was freed (terminate)", owner.name
            )
        if getattr(owner.slave, "component", None):
            owner._bind_raw_calls()
            return owner._raw[key]
        raise FmuError(f"component {owner.name!r}: {key} called before the FMU was instantiated", owner.name)


_DESCRIPTIONS: dict[str, ModelDescription] = {}  # checked and parsed model descriptions, by FMU content


def _digest(fmu: Path) -> str:
    import hashlib

    return hashlib.sha256(fmu.read_bytes()).hexdigest()


def _shared_extraction(fmu: Path, digest: str | None = None) -> str:
    """One extraction folder per distinct FMU (by content) and process.

    Every extraction of a pythonfmu FMU is a separate copy of its shared library, and each copy keeps a
    thread and an interpreter hook alive after ``fmi2FreeInstance``; many copies in one process corrupt the
    heap at exit, and re-extracting over a loaded copy crashes at once. Re-using the folder makes the loader
    hand out the already loaded library. The folders are removed at exit.
    """
    digest = digest or _digest(fmu)
    folder = _EXTRACTED.get(digest)
    if folder is None or not Path(folder).exists():
        tmp = tempfile.mkdtemp(prefix=f"fmu_{fmu.stem}_")
        try:
            folder = str(safe_extract(fmu, tmp))
        except BaseException:  # an unsafe archive leaves nothing behind
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        _EXTRACTED[digest] = folder
        atexit.register(shutil.rmtree, folder, True)
    return folder


_LIVE: dict[int, weakref.ref[FmpyComponent]] = {}  # componentEnvironment token -> component


_TOKENS = itertools.count(1)


def _forget(token: int) -> Callable[[weakref.ref[FmpyComponent]], None]:
    """The weak reference callback that drops ``token`` from the live components (it must not hold the component)."""

    def callback(_ref: weakref.ref[FmpyComponent]) -> None:
        _LIVE.pop(token, None)

    return callback


def _dispatch_log(
    env: int | None, instance_name: bytes | str, status: int, category: bytes | str, message: bytes | str
) -> None:
    """The one logger callback of every instance. fmpy's native logger proxy (``addLoggerProxy``, which formats
    printf-style messages) keeps the Python logger in a single global slot: with per-instance callbacks every
    FMU's messages would reach the most recently instantiated component (and a freed callback would crash the
    process). The message goes to the component whose ``componentEnvironment`` token the FMU passes back, or,
    for an FMU that does not pass it back, to the latest live component of that instance name."""
    ref = _LIVE.get(int(env or 0))
    comp = ref() if ref is not None else None
    if comp is None:
        name = instance_name.decode("utf-8", errors="replace") if isinstance(instance_name, bytes) else instance_name
        live = [c for c in (r() for r in list(_LIVE.values())) if c is not None and c.name == name]
        comp = live[-1] if live else None
    if comp is not None:
        comp._log(env, instance_name, status, category, message)


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch_log)  # module level: never freed while an FMU may log
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*(?:\[[0-9, ]+\])?")


class FmuError(RuntimeError):
    """An FMI call failed outside a time step (instantiation, parameters, values, state handling);
    ``component`` is the instance name, ``variable`` the variable the FMU's message names (None if none)."""

    def __init__(self, message: str, component: str | None = None, variable: str | None = None) -> None:
        super().__init__(message)
        self.component = component
        self.variable = variable


class FmuStepRejected(StepRejected):
    """``doStep`` of an FMU returned Discard/Error; ``variable`` is the variable the FMU's message names."""

    def __init__(self, component: str, time: float, message: str, variable: str | None = None) -> None:
        super().__init__(component, time, message)
        self.variable = variable


def _read_model_description(fmu: Path, digest: str | None = None) -> ModelDescription:
    """fmpy's model description of ``fmu`` after the XML passed :func:`~cosim_master.archive.check_xml`
    (fmpy parses with lxml, which expands internal entities); with the FMU's ``digest``, parsed once per content
    and process (the description is only read, never changed)."""
    if digest is not None and digest in _DESCRIPTIONS:
        return _DESCRIPTIONS[digest]
    description = _parse_model_description(fmu)
    if digest is not None:
        _DESCRIPTIONS[digest] = description
    return description


def _parse_model_description(fmu: Path) -> ModelDescription:
    try:
        with zipfile.ZipFile(fmu) as zf:
            xml = zf.read("modelDescription.xml")
    except (OSError, KeyError, zipfile.BadZipFile) as exc:
        raise FmuError(f"{fmu.name}: not an FMU (no readable modelDescription.xml): {exc}") from None
    try:
        check_xml(xml, f"{fmu.name}:modelDescription.xml")
    except ValueError as exc:
        raise FmuError(str(exc)) from None
    return read_model_description(str(fmu))


class FmpyComponent:
    """A co-simulation FMU driven through fmpy's low-level :class:`FMU2Slave`."""

    def __init__(self, name: str, fmu_path: str | Path, unzip_dir: str | Path | None = None) -> None:
        t0 = time.perf_counter()
        self.name = name
        self.fmu_path = Path(fmu_path)
        digest = _digest(self.fmu_path) if self.fmu_path.is_file() else None
        self.model_description = _read_model_description(self.fmu_path, digest)
        if unzip_dir is None:
            self.unzip_dir = _shared_extraction(self.fmu_path, digest)
        else:
            self.unzip_dir = str(safe_extract(self.fmu_path, unzip_dir))
        self._vars = {v.name: v for v in self.model_description.modelVariables}
        self.messages: list[str] = []
        self._callbacks = fmi2CallbackFunctions()
        self._token = next(_TOKENS)
        _LIVE[self._token] = weakref.ref(self, _forget(self._token))
        self._callbacks.componentEnvironment = self._token
        self._callbacks.logger = _LOGGER
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(self._callbacks))
        except Exception:  # the proxy only formats printf-style messages: the FMU works without it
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
        self._readers: dict[bytes, Callable[[], np.ndarray]] = {}  # get/set plans by the references' bytes
        self._writers: dict[bytes, Callable[[np.ndarray], None]] = {}
        self._raw: dict[str, Any] = _NotInstantiated(self)
        self._c = None
        self._released = False
        self._instantiated = False
        self._n_logged = 0
        self._n_errors = 0
        self._fatal = False
        # wall time of the setup's parts [s] (SETUP_PARTS); the load is done by now
        self.setup_times = dict.fromkeys(SETUP_PARTS, 0.0)
        self.setup_times["load"] = time.perf_counter() - t0

    # ----------------------------------------------------------------------------- logging
    def _log(
        self,
        component: int | None,
        instance_name: bytes | str,
        status: int,
        category: bytes | str,
        message: bytes | str,
    ) -> None:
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

    def _variable_in(self, message: str) -> str | None:
        """The first of this FMU's variables that ``message`` names, preferring a ``name = value`` form."""
        names = _NAME.findall(message)
        for m in re.finditer(r"([A-Za-z_][A-Za-z0-9_.]*(?:\[[0-9, ]+\])?) = ", message):
            if m.group(1) in self._vars:
                return m.group(1)
        return next((n for n in names if n in self._vars and len(n) > 1), None)

    def _error(self, what: str) -> FmuError:
        """An :class:`FmuError` for a failed call, with the FMU's last message and the variable it names."""
        msg = self.last_message()
        return FmuError(f"component {self.name!r} {what}: {msg}", self.name, self._variable_in(msg))

    # ----------------------------------------------------------------------------- variables
    def variable_names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self._vars.items() if causality is None or v.causality == causality]

    def variable(self, name: str) -> ScalarVariable:
        try:
            return self._vars[name]
        except KeyError:
            raise KeyError(f"component {self.name!r} has no variable {name!r}") from None

    def reference(self, variable: str) -> int:
        return int(self.variable(variable).valueReference)

    def _vr_array(self, refs: np.ndarray) -> Any:
        return (ctypes.c_uint * len(refs))(*[int(r) for r in refs])

    def reader(self, refs: np.ndarray) -> Callable[[], np.ndarray]:
        """A prepared ``fmi2GetReal`` of ``refs``: the reference array, the value buffer and its pointer are made
        once; each call makes the FMI call and returns a copy of the buffer."""
        vr, n = self._vr_array(refs), len(refs)
        buf = np.zeros(n)
        ptr = buf.ctypes.data_as(_DOUBLE_P)

        def read() -> np.ndarray:
            errors = self._n_errors
            # pythonfmu FMUs report a refused value by logging an error
            if self._raw["fmi2GetReal"](self._c, vr, n, ptr) > _WARNING or self._n_errors > errors:
                raise self._error("rejected fmi2GetReal")
            return buf.copy()

        return read

    def writer(self, refs: np.ndarray) -> Callable[[np.ndarray], None]:
        """A prepared ``fmi2SetReal`` of ``refs``: the values are copied into a buffer made once."""
        vr, n = self._vr_array(refs), len(refs)
        buf = np.zeros(n)
        ptr = buf.ctypes.data_as(_DOUBLE_P)

        def write(values: np.ndarray) -> None:
            buf[:] = values
            errors = self._n_errors
            if self._raw["fmi2SetReal"](self._c, vr, n, ptr) > _WARNING or self._n_errors > errors:
                raise self._error("rejected fmi2SetReal")

        return write

    def _plan(self, plans: dict[bytes, Any], refs: np.ndarray, make: Callable[[np.ndarray], Any]) -> Any:
        key = np.asarray(refs, dtype=np.int64).tobytes()
        plan = plans.get(key)
        if plan is None:
            plan = plans[key] = make(refs)
        return plan

    def set(self, refs: np.ndarray, values: np.ndarray) -> None:
        self._plan(self._writers, refs, self.writer)(values)

    def get(self, refs: np.ndarray) -> np.ndarray:
        values: np.ndarray = self._plan(self._readers, refs, self.reader)()
        return values

    def _bind_raw_calls(self) -> None:
        """The hot calls (get/set real, doStep, FMU state) go straight to the ctypes functions that fmpy has
        loaded and typed (``FMU2Slave._functions``), skipping fmpy's two Python wrapper layers (~8 us per
        call, 20 calls per macro step); the status is checked here exactly as fmpy does (> fmi2Warning is an
        error). Falls back to fmpy's public methods when that table is not there."""
        table = getattr(self.slave, "_functions", None)
        names = ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate")
        if isinstance(table, dict) and all(n in table for n in names):
            self._raw = {n: table[n] for n in names}
        else:  # pragma: no cover - other fmpy versions: the wrappers raise instead of returning the status
            self._raw = {n: _status_of(getattr(self.slave, n)) for n in names}
        self._c = self.slave.component

    # ----------------------------------------------------------------------------- life cycle
    def enter_initialization(
        self, start_time: float, parameters: dict[str, Any], stop_time: float | None = None
    ) -> None:
        """Instantiate, set up the experiment, enter initialization mode and apply the parameters
        (by name, checked against the model description)."""
        for pname in parameters:
            var = self.variable(pname)
            if var.causality != "parameter":
                raise KeyError(f"variable {pname!r} of component {self.name!r} is a {var.causality}, not a parameter")
        errors = self._n_errors
        t0 = time.perf_counter()
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
            self._instantiated = True
            self._bind_raw_calls()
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
            raise self._error("failed to enter initialization") from exc
        finally:
            self.setup_times["instantiate"] += time.perf_counter() - t0
        if self._n_errors > errors:  # a refused parameter value is logged as an error
            raise self._error("refused a parameter")

    def exit_initialization(self) -> None:
        errors = self._n_errors
        t0 = time.perf_counter()
        try:
            self.slave.exitInitializationMode()
        except Exception as exc:
            raise self._error("failed to initialize") from exc
        finally:
            self.setup_times["initialize"] += time.perf_counter() - t0
        if self._n_errors > errors:  # an FMU may report a failed initialization by logging an error
            raise self._error("failed to initialize")

    def setup(self, start_time: float, parameters: dict[str, Any], stop_time: float | None = None) -> None:
        """Instantiate, apply parameters and initialize in one call."""
        self.enter_initialization(start_time, parameters, stop_time)
        self.exit_initialization()

    def do_step(self, t: float, h: float) -> None:
        if self._raw["fmi2DoStep"](self._c, t, h, 0) > _WARNING:  # noSetFMUStatePriorToCurrentPoint = false
            msg = self.last_message()
            raise FmuStepRejected(self.name, t, msg, self._variable_in(msg))

    def save_state(self) -> Any:
        state = fmi2FMUstate()
        if self._raw["fmi2GetFMUstate"](self._c, ctypes.byref(state)) > _WARNING:
            raise self._error("failed in getFMUstate")
        return state

    def restore_state(self, state: Any) -> None:
        errors = self._n_errors
        if self._raw["fmi2SetFMUstate"](self._c, state) > _WARNING:
            raise self._error("failed in setFMUstate")
        if self._n_errors > errors:
            raise self._error("failed in setFMUstate")

    def free_state(self, state: Any) -> None:
        if self._raw["fmi2FreeFMUstate"](self._c, ctypes.byref(state)) > _WARNING:
            raise self._error("failed in freeFMUstate")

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
                self._released = True
                self._raw = _NotInstantiated(self)  # a later call is an FmuError, not a call into freed memory
                self._c = None
