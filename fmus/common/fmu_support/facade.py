"""A thin pythonfmu facade base: parameters, array inputs/outputs, full-state rollback.

Design rules (see docs/theory.md §F1):

* every solver array lives in the numerics model; ``_get_fmu_state`` returns *copies* of the model state
  and of the inputs, ``_set_fmu_state`` copies them back (one state may be restored many times);
* serialized states use :mod:`fmu_support.state_codec` (npz + checksum, never pickle);
* a Python exception inside a pythonfmu callback is fatal for the instance, so ``do_step`` catches every
  error, logs it and returns ``False``; with the FMU's native loader each FMI call returns the worst status the
  facade logged in it (:meth:`FacadeBase.log`): a refused call, parameter or state is fmi2Error, a step the
  solver could not take (an exception in the model's step, non-finite outputs) fmi2Discard (a smaller step may
  do); pythonfmu's own binary returns fmi2OK or fmi2Discard whatever is logged;
* units go into the descriptions as a trailing ``[unit]``; ``thermoflutter build`` turns them into FMI
  ``unit`` attributes and ``UnitDefinitions``.
"""

from __future__ import annotations

import ctypes
import json
import math
import operator
from pathlib import Path
from typing import Any

import numpy as np
from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from parameter_schema import ParameterError, ParameterSchema

from . import value_table
from .fmi_parameters import fmi_description, fmi_value, solver_values
from .state_codec import decode_state, encode_state


def read_build_config(script_file: str, name: str, resources: str | None = None) -> dict[str, Any]:
    """Read the build-time configuration (mesh sizes) that the build writes into the FMU's resources.

    ``resources`` (the instance's resources folder, given to every instance by pythonfmu) comes first: the
    facade module is imported once per process, so two builds of the same FMU with different meshes in one
    process would otherwise both get the mesh of the first one; the file next to ``script_file`` is the
    fallback (the build's own model-description export)."""
    for folder in ((Path(resources),) if resources else ()) + (Path(script_file).parent,):
        path = folder / name
        if path.exists():
            return json.loads(path.read_text())
    return {}


def hold_module_dict(module_globals: dict) -> None:
    """Work around a reference-count bug of pythonfmu 0.7's C++ ``findClass`` (PySlaveInstance.cpp): on every
    instantiation it re-executes the FMU script in the module's globals and then ``Py_DECREF``s that
    *borrowed* dictionary. A thin script module holds only one reference to its dictionary, so the second
    instantiation in a process finds it freed and crashes. Every FMU script calls this at top level: the
    call runs at import and again at each re-execution, just before the stray ``Py_DECREF``, so the
    dictionary never drops below its real owners (each instantiation leaks one reference, harmlessly)."""
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(module_globals))


def _same_value(a: Any, b: Any) -> bool:
    """Equal, with NaN equal to NaN (the "not given" sentinel of some parameters)."""
    both_nan = isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)
    return both_nan or bool(a == b)


def _text(msg: str) -> np.ndarray:
    return np.frombuffer(msg.encode(), dtype=np.uint8).copy()


def _untext(arr: Any) -> str:
    return bytes(np.asarray(arr, dtype=np.uint8)).decode(errors="replace")


class _State(dict):
    """An FMU state (the object behind an ``fmi2FMUstate`` handle): ``model``, the solver's state, and (for the
    serialized form) ``inputs``, the input arrays by name. Its values never change after ``fmi2GetFMUstate``, so
    its serialized form is computed once: fmpy (like most importers) calls ``fmi2SerializedFMUstateSize`` and then
    ``fmi2SerializeFMUstate``, which both need the bytes. ``local`` (in memory only, never serialized): the
    instance that took the state and the input and array-output blocks of its store, which restoring the state
    there copies back in two assignments (the array outputs are those ``_refresh_outputs`` would compute; scalar
    outputs are lazy: recomputed from the restored model on demand); ``inputs`` is made from them only when the
    state is serialized."""

    __slots__ = ("blob", "local")


class FacadeBase(Fmi2Slave):
    """Common machinery of the thermoflutter FMUs. Subclasses implement ``_build_model``,
    ``_step_model`` and ``_refresh_outputs``."""

    MODEL_ID = "base"
    # the model description's DefaultExperiment: what fmuCheck, fmpy and other hosts run when not told
    # otherwise (100 s of the boom at the 0.1 s macro step of the HST system)
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=100.0, step_size=0.1)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model: Any = None
        self._inputs: dict[str, np.ndarray] = {}
        self._outputs: dict[str, np.ndarray] = {}
        self._variable_names: dict[str, list[str]] = {}  # input/output array -> its FMI variable names
        self._feedthrough_inputs: set[str] = set()  # inputs that scalar outputs depend on at the same instant
        self._scalar_outputs: dict[str, float] = {}
        self._scalar_group: dict[str, str] = {}  # scalar output -> its group, computed together on demand
        self._all_groups: frozenset[str] = frozenset()
        # groups whose values predate the state or the feedthrough inputs (immutable: rebound, never changed)
        self._stale_groups: frozenset[str] = frozenset()
        self._param_names: list[str] = []
        self._param_defaults: dict[str, Any] = {}
        self._schema = ParameterSchema(self.MODEL_ID, ())
        self.failed_message = ""
        self._real: np.ndarray | None = None  # flat store of the array/scalar variables, by value reference
        # the store shared with the FMU's native loader, which then serves plain gets and sets itself (None: no
        # loader, every call comes here; fmu_support.value_table)
        self._table = value_table.share(getattr(self, "resources", None), type(self).__name__)
        self._mark_all_stale()
        self._mode = "instantiated"  # -> "initialization" -> "step" -> "terminated" (fmi2Reset: a new instance)
        # an error in a callback that cannot return a status (pythonfmu signals errors only by exceptions,
        # which are fatal): logged at once; the native loader returns it as the call's fmi2Error, and without the
        # loader the next doStep is discarded with it (_callback_error)
        self._pending_error = ""

    def log(self, msg: str, status: Fmi2Status = Fmi2Status.ok, category: str | None = None, debug: Any = None) -> None:
        """pythonfmu's log, and the status kept for the FMI call that logs it: the native loader returns the worst
        status (discard or above) that the facade logged in a call (``value_table.ValueTable.report``)."""
        super().log(msg, status, category)
        table = getattr(self, "_table", None)
        if table is not None and status.value >= Fmi2Status.discard.value:
            table.report(status.value)

    # ----------------------------------------------------------------------------- registration helpers
    def _param(self, name: str, value: Any, unit: str, description: str) -> None:
        """Register one parameter (``unit`` "" when ``description`` already ends in ``[unit]``)."""
        setattr(self, name, value)
        self._param_defaults[name] = value
        desc = f"{description} [{unit}]" if unit else description
        common = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed, description=desc)
        if isinstance(value, bool):
            self.register_variable(Boolean(name, **common))
        elif isinstance(value, int):
            self.register_variable(Integer(name, **common))
        else:
            self.register_variable(Real(name, **common))
        self._param_names.append(name)

    def _params_from(self, schema: ParameterSchema) -> None:
        """Register the FMI parameters of a schema (not the build-time ones) with their declared defaults as
        start values (the sentinel 0 for an optional parameter, :mod:`fmu_support.fmi_parameters`). The
        instance then hands the solver values to ``_build_model`` (0 back to "not given", once)."""
        self._schema = schema
        for p in schema.fmi_parameters():
            self._param(p.name, fmi_value(p, p.default), "", fmi_description(p))

    def _build_constant(self, name: str, value: int, description: str) -> None:
        """A build-time structural size (mesh), visible to importers as a constant."""
        setattr(self, name, int(value))
        self.register_variable(
            Integer(
                name,
                causality=Fmi2Causality.local,
                variability=Fmi2Variability.constant,
                description=f"{description} (fixed when the FMU is built: "
                "thermoflutter build --elements/--circumferential)",
            )
        )

    def _array_input(self, name: str, n: int, unit: str, description: str) -> None:
        """An input array ``name[1]`` .. ``name[n]`` (one Real per station)."""
        self._inputs[name] = np.zeros(n)
        self._array_variables(self._inputs, name, Fmi2Causality.input, unit, description, "station")

    def _scalar_input(self, name: str, unit: str, description: str, feedthrough: bool = False) -> None:
        """A scalar input ``name``, held like an input array of one value (``self._inputs[name][0]``);
        ``feedthrough``: the scalar outputs depend on it directly, so setting it makes them be recomputed."""
        self._inputs[name] = np.zeros(1)
        if feedthrough:
            self._feedthrough_inputs.add(name)
        self._variable_names[name] = [name]
        store = self._inputs
        self.register_variable(
            Real(
                name,
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description=f"{description} [{unit}]" if unit else description,
                getter=lambda: store[name][0],
                setter=lambda v: store[name].__setitem__(0, v),
            ),
            nested=False,
        )

    def _array_output(self, name: str, n: int, unit: str, description: str, label: str = "station") -> None:
        """An output array ``name[1]`` .. ``name[n]`` (one Real per station, or per ``label``)."""
        self._outputs[name] = np.zeros(n)
        self._array_variables(self._outputs, name, Fmi2Causality.output, unit, description, label)

    def _array_variables(
        self, store: dict[str, np.ndarray], name: str, causality: Fmi2Causality, unit: str, description: str, label: str
    ) -> None:
        settable = causality == Fmi2Causality.input
        self._variable_names[name] = [f"{name}[{i + 1}]" for i in range(len(store[name]))]
        for i in range(len(store[name])):
            self.register_variable(
                Real(
                    f"{name}[{i + 1}]",
                    causality=causality,
                    variability=Fmi2Variability.continuous,
                    description=f"{description}, {label} {i + 1} [{unit}]",
                    getter=lambda name=name, i=i: store[name][i],
                    setter=(lambda v, name=name, i=i: store[name].__setitem__(i, v)) if settable else None,
                ),
                nested=False,
            )

    def _mark_all_stale(self) -> None:
        """Every on-demand group is stale (after a step, a restore or a feedthrough input): each is recomputed
        when one of its outputs is read (:meth:`_update_lazy`)."""
        self._stale_groups = self._all_groups
        if self._table is not None and self._real is not None:
            self._table.mark_all_stale()

    def _scalar_output(self, name: str, unit: str, description: str, group: str = "outputs") -> None:
        """A scalar output computed on demand by :meth:`_lazy_scalars`, with the others of its ``group``."""
        self._scalar_outputs[name] = 0.0
        self._scalar_group[name] = group
        self._all_groups = frozenset(self._scalar_group.values())
        self._stale_groups = self._stale_groups | {group}
        self.register_variable(
            Real(
                name,
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                description=f"{description} [{unit}]" if unit else description,
                getter=lambda name=name: self._scalar(name),
            ),
            nested=False,
        )

    # ----------------------------------------------------------------------------- fast value exchange
    def _build_fast_path(self) -> None:
        """One flat float array indexed by value reference holds every input and output; the named arrays
        become views of it, so ``get_real``/``set_real`` of many values are one numpy gather/scatter instead
        of pythonfmu's per-variable Python calls (about 1 us per value)."""
        n = len(self.vars)
        self._real = np.zeros(n)
        self._get_mask = np.zeros(n, dtype=bool)
        self._set_mask = np.zeros(n, dtype=bool)
        self._lazy_mask = np.zeros(n, dtype=bool)
        self._feedthrough_mask = np.zeros(n, dtype=bool)
        self._plans_get: dict[tuple, tuple[Any, Any] | None] = {}
        self._plans_set: dict[tuple, tuple[Any, Any] | None] = {}
        self._scalar_vr: dict[str, int] = {}
        by_name = {v.name: vr for vr, v in self.vars.items()}
        self._input_slices: dict[str, slice] = {}
        self._gathers: dict[tuple[str, ...], np.ndarray] = {}
        for store, settable in ((self._inputs, True), (self._outputs, False)):
            for name, arr in list(store.items()):
                vr0 = by_name[self._variable_names[name][0]]
                if settable:
                    self._input_slices[name] = slice(vr0, vr0 + len(arr))
                view = self._real[vr0 : vr0 + len(arr)]
                view[:] = arr
                store[name] = view
                self._get_mask[vr0 : vr0 + len(arr)] = True
                if settable:
                    self._set_mask[vr0 : vr0 + len(arr)] = True
        for name in self._feedthrough_inputs:
            self._feedthrough_mask[by_name[name]] = True
        self._groups = sorted(set(self._scalar_group.values()))
        self._group_of = np.full(n, -1, dtype=np.intp)  # the group index of a scalar output's value reference
        for name, value in self._scalar_outputs.items():
            vr = by_name[name]
            self._scalar_vr[name] = vr
            self._real[vr] = value
            self._get_mask[vr] = True
            self._lazy_mask[vr] = True
            self._group_of[vr] = self._groups.index(self._scalar_group[name])
        # each group's scalar outputs: their value references and names, for writing them into the store
        members: dict[str, tuple[list[int], list[str]]] = {g: ([], []) for g in self._groups}
        for name, vr in self._scalar_vr.items():
            members[self._scalar_group[name]][0].append(vr)
            members[self._scalar_group[name]][1].append(name)
        # per group: its value references, and a getter of its values from the outputs by name (a tuple, or the
        # one value)
        self._group_members: dict[str, tuple[list[int], Any]] = {
            g: (vrs, operator.itemgetter(*names)) for g, (vrs, names) in members.items()
        }
        self._group_index = {g: i for i, g in enumerate(self._groups)}
        self._input_block = self._block([by_name[v] for n in self._inputs for v in self._variable_names[n]])
        self._output_block = self._block([by_name[v] for n in self._outputs for v in self._variable_names[n]])
        if self._table is not None:
            self._share_store()

    def _share_store(self) -> None:
        """Hand the store to the loader: the array variables and scalar inputs are always current, an on-demand
        output is current while its group is fresh; the inputs without feedthrough are plain to set."""
        kinds = np.where(self._get_mask, value_table.KIND_CURRENT, value_table.KIND_PYTHON)
        lazy = self._lazy_mask
        kinds[lazy] = value_table.KIND_GROUP + self._group_of[lazy]
        plain = self._set_mask & ~self._feedthrough_mask
        self._table.bind(self._real, kinds, plain, len(self._groups))
        self._table.mark([i for i, g in enumerate(self._groups) if g not in self._stale_groups], True)

    def _block(self, vrs: list[int]) -> tuple[Any, np.ndarray]:
        """(index, value references) of a group of array variables in the flat store: a slice when they are
        contiguous (registration order), so that the finiteness check at doStep is one vectorized call on a
        view."""
        vrs_arr = np.asarray(sorted(vrs), dtype=np.intp)
        if vrs_arr.size and vrs_arr[-1] - vrs_arr[0] + 1 == vrs_arr.size:
            return slice(int(vrs_arr[0]), int(vrs_arr[-1]) + 1), vrs_arr
        return vrs_arr, vrs_arr

    def _input_values(self, names: tuple[str, ...]) -> np.ndarray:
        """The present values of the inputs ``names`` (arrays and scalars, in this order) as one new array: one
        gather from the value store, through the value references kept per ``names``."""
        if self._real is None:
            return np.concatenate([self._inputs[name] for name in names])
        index = self._gathers.get(names)
        if index is None:
            slices = [self._input_slices[n] for n in names]
            index = self._gathers[names] = np.concatenate([np.arange(s.start, s.stop) for s in slices])
        values: np.ndarray = self._real[index]  # a gather: a copy
        return values

    def _first_nonfinite(self, block: tuple[Any, np.ndarray]) -> str | None:
        """``name = value`` of the first non-finite variable of a block, or None when all are finite."""
        index, vrs = block
        values = self._real[index]
        if math.isfinite(np.add.reduce(values)) or np.isfinite(values).all():  # the sum: one pass, no temporary
            return None
        k = int(np.flatnonzero(~np.isfinite(values))[0])
        vr = int(vrs[k])
        return f"{self.vars[vr].name} = {float(self._real[vr])!r}"

    _PLAN_CACHE_SIZE = 64

    def _plan(self, vrs: list[int], mask: np.ndarray) -> tuple[Any, Any] | None:
        """(index into the flat store, the groups of the lazy outputs it reads (get: a frozenset) or whether it
        sets a feedthrough input (set: a bool)) for a list of value references that the fast path serves, else
        None. The index is a slice when the references are
        consecutive (an array variable in order), a gather array otherwise. Cached by the exact tuple of
        references: importers repeat the same lists every step."""
        key = tuple(vrs)
        cache = self._plans_get if mask is self._get_mask else self._plans_set
        if key in cache:
            return cache[key]
        idx = np.fromiter(vrs, dtype=np.intp, count=len(vrs))
        plan = None
        # unsigned view: pythonfmu passes value references >= 2**31 as negative ints, which must not wrap around
        if idx.size and idx.view(np.uintp).max() < len(self._real) and mask[idx].all():
            contiguous = idx.size == 1 or bool(np.all(np.diff(idx) == 1))
            index = slice(int(idx[0]), int(idx[-1]) + 1) if contiguous else idx
            if mask is self._get_mask:
                ids = self._group_of[idx]
                plan = (index, frozenset(self._groups[int(g)] for g in np.unique(ids[ids >= 0])))
            else:
                plan = (index, bool(self._feedthrough_mask[idx].any()))
        if len(cache) < self._PLAN_CACHE_SIZE:
            cache[key] = plan
        return plan

    def get_real(self, vrs: list[int]) -> list[float]:
        if self._real is None:
            self._build_fast_path()
        plan = self._plan(vrs, self._get_mask)
        if plan is None:
            return self._slow_get(vrs, Real, float, math.nan)
        index, groups = plan
        if groups and self.model is not None and not groups.isdisjoint(self._stale_groups):
            self._update_lazy(groups & self._stale_groups)
        return self._real[index].tolist()

    def terminate(self) -> None:
        """fmi2Terminate: the instance's values may still be read (FMI 2.0 state "terminated"), but no more set or
        stepped until fmi2Reset; the loader's table stops serving sets (every call then comes here)."""
        self._mode = "terminated"
        if self._table is not None:
            self._table.enabled = 0

    def _refused_after_terminate(self, kind: type, vrs: list[int]) -> bool:
        """Whether a set of ``kind`` is refused because the instance is terminated (logged as the call's error)."""
        if self._mode != "terminated":
            return False
        self._callback_error(f"set{kind.__name__} after fmi2Terminate (value references {list(vrs)[:5]}): ignored")
        return True

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        if self._refused_after_terminate(Real, vrs):
            return
        if self._real is None:
            self._build_fast_path()
        plan = self._plan(vrs, self._set_mask)
        if plan is None:
            self._slow_set(vrs, values, Real)
            return
        self._real[plan[0]] = values
        if plan[1]:
            self._mark_all_stale()

    def get_integer(self, vrs: list[int]) -> list[int]:
        return self._slow_get(vrs, Integer, int, 0)

    def set_integer(self, vrs: list[int], values: list[int]) -> None:
        self._slow_set(vrs, values, Integer)

    def get_boolean(self, vrs: list[int]) -> list[bool]:
        return self._slow_get(vrs, Boolean, bool, False)

    def set_boolean(self, vrs: list[int], values: list[bool]) -> None:
        self._slow_set(vrs, values, Boolean)

    def get_string(self, vrs: list[int]) -> list[str]:
        return self._slow_get(vrs, String, str, "")

    def set_string(self, vrs: list[int], values: list[str]) -> None:
        self._slow_set(vrs, values, String)

    def _callback_error(self, message: str) -> None:
        """Log an error of a callback that has no error status in pythonfmu: the native loader returns it as the
        call's fmi2Error; without the loader the next doStep reports it."""
        msg = f"{self.MODEL_ID}: {message}"
        self.log(msg, Fmi2Status.error)
        # through the native loader the call itself returns fmi2Error (log): only pythonfmu's own binary, which
        # returns fmi2OK, needs the next doStep to report it
        if not self._pending_error and self._table is None:
            self._pending_error = msg

    def _slow_get(self, vrs: list[int], kind: type, cast: Any, invalid: Any) -> list[Any]:
        """Per-variable get (parameters, constants, non-Real types). An unknown value reference or a type
        mismatch is logged as an error and yields ``invalid`` (NaN for reals): an exception here would be
        fmi2Fatal and release the instance (see exit_initialization_mode)."""
        out = []
        for vr in vrs:
            var = self.vars.get(vr)
            try:
                if var is None:
                    raise LookupError(f"unknown value reference {vr % 2**32}")  # pythonfmu passes it signed
                if not isinstance(var, kind):
                    raise TypeError(f"variable {var.name} (value reference {vr}) is not of type {kind.__name__}")
                out.append(cast(var.getter()))
            except Exception as exc:
                self._callback_error(f"get{kind.__name__}: {exc}")
                out.append(invalid)
        return out

    def _slow_set(self, vrs: list[int], values: list[Any], kind: type) -> None:
        """Per-variable set with the FMI rules checked: unknown references, type mismatches, outputs and
        constants, and fixed parameters after initialization are refused with a logged error naming the
        variable and the value (the value is not applied; :meth:`_callback_error` reports it)."""
        if self._refused_after_terminate(kind, vrs):
            return
        for vr, value in zip(vrs, values, strict=False):
            var = self.vars.get(vr)
            try:
                if var is None:
                    raise LookupError(f"unknown value reference {vr % 2**32} (value {value!r})")
                if not isinstance(var, kind):
                    raise TypeError(f"variable {var.name} (value reference {vr}) is not of type {kind.__name__}")
                if var.setter is None or var.causality not in (Fmi2Causality.parameter, Fmi2Causality.input):
                    causality = getattr(var.causality, "name", "local")
                    raise PermissionError(
                        f"variable {var.name} (causality {causality}) cannot be set (value {value!r})"
                    )
                if var.causality == Fmi2Causality.parameter and self._mode == "step":
                    raise PermissionError(
                        f"parameter {var.name} = {value!r} cannot be changed after initialization (variability fixed)"
                    )
                var.setter(value)
                if var.name in self._feedthrough_inputs:
                    self._mark_all_stale()
            except Exception as exc:
                self._callback_error(f"set{kind.__name__}: {exc}")

    def _update_lazy(self, groups: set[str] | frozenset[str] | None = None) -> None:
        """Compute the stale on-demand scalar outputs of ``groups`` (None: all stale groups). No exception may
        leave it (it runs inside fmi2GetReal, where pythonfmu turns one into fmi2Fatal and releases the instance):
        a model that cannot give them (an output its model raises on) logs the error, the outputs read NaN, and
        the next doStep is refused with the message."""
        wanted = frozenset(self._stale_groups if groups is None else groups)
        try:
            self._scalar_outputs.update(self._lazy_scalars(wanted))
        except Exception as exc:
            t = getattr(self.model, "t", math.nan)
            self._callback_error(f"outputs at t = {t!r} s cannot be computed: {exc}")
            for name, group in self._scalar_group.items():
                if group in wanted:
                    self._scalar_outputs[name] = math.nan
        self._stale_groups -= wanted
        if self._real is not None:
            values = self._scalar_outputs
            for group in wanted:
                vrs, of_group = self._group_members[group]
                self._real[vrs] = of_group(values)
            if self._table is not None:  # the values are in the store before the loader may serve them
                self._table.mark([self._group_index[g] for g in wanted], True)

    def _scalar(self, name: str) -> float:
        group = self._scalar_group.get(name)
        if group in self._stale_groups and self.model is not None:  # importers may read before initialization
            self._update_lazy({group})
        return self._scalar_outputs[name]

    def _lazy_scalars(self, groups: frozenset[str]) -> dict[str, float]:
        """The scalar outputs of ``groups``, computed only when an importer reads one of them (after a step, a
        restore or a feedthrough input); a facade may return more than asked."""
        return {}

    def _changed_parameters(self, exc: Exception) -> str:
        """For a failure that is not a range check naming its parameter (an overflow or a singular matrix in
        the model's construction): the parameters the importer set away from their defaults, the suspects."""
        if isinstance(exc, ParameterError):
            return ""
        changed = [
            f"{name} = {getattr(self, name)!r}"
            for name, default in self._param_defaults.items()
            if not _same_value(getattr(self, name), default)
        ]
        return f" (parameters changed from their defaults: {', '.join(changed) if changed else 'none'})"

    def _param_values(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self._param_names}

    # ----------------------------------------------------------------------------- FMI callbacks
    def enter_initialization_mode(self) -> None:
        if self._mode != "instantiated":
            self._callback_error(f"enterInitializationMode called in {self._mode} mode (ignored)")
            return
        self._mode = "initialization"

    def exit_initialization_mode(self) -> None:
        # no exception may leave a pythonfmu callback: it turns into fmi2Fatal *and* pythonfmu 0.7 releases
        # the instance's objects, so the importer's later fmi2FreeInstance frees them twice (heap corruption).
        # A failed initialization is logged as an error and every later doStep is discarded with the reason.
        if self._mode != "initialization":
            self._callback_error(f"exitInitializationMode called in {self._mode} mode (ignored)")
            return
        self._mode = "step"
        try:
            for name in self._param_names:
                value = getattr(self, name)
                if isinstance(value, float) and not math.isfinite(value):
                    raise ValueError(f"parameter {name} = {value!r} is not finite")
            self.model = self._build_model(solver_values(self._schema, self._param_values()))
            self._refresh_outputs()
            if self._real is None:
                self._build_fast_path()
            bad = self._first_nonfinite(self._output_block)
            if bad:
                raise ValueError(f"initial output {bad} is not finite (check the parameters)")
            self._mark_all_stale()
            self.failed_message = ""
        except Exception as exc:
            self.model = None
            self.failed_message = f"{self.MODEL_ID}: initialization failed: {exc}{self._changed_parameters(exc)}"
            self.log(self.failed_message, Fmi2Status.error)

    def _step_refusal(self, current_time: float, step_size: float) -> str | None:
        """Why a doStep at ``current_time`` by ``step_size`` is refused (None: it is not); builds the value store on
        the first step. An earlier callback error is reported once, then cleared."""
        if self._pending_error:
            msg, self._pending_error = self._pending_error, ""
            return f"doStep refused after an earlier error: {msg}"
        if self.failed_message:
            return f"doStep refused: {self.failed_message}"
        if self._mode == "terminated":
            return "doStep after fmi2Terminate (reset the instance, or instantiate a new one, to step again)"
        if self.model is None:
            return "doStep called before initialization"
        if not (math.isfinite(step_size) and step_size > 0):
            return f"communication step size {step_size!r} must be > 0"
        tol = 1e-9 * max(1.0, abs(current_time))
        if not (math.isfinite(current_time) and abs(current_time - self.model.t) <= tol):
            return (
                f"doStep at t = {current_time!r} s but the model is at t = {self.model.t!r} s "
                "(restore a state to go back in time)"
            )
        if self._real is None:
            self._build_fast_path()
        return None

    def do_step(self, current_time: float, step_size: float) -> bool:
        try:
            refusal = self._step_refusal(current_time, step_size)
            if refusal:
                self.log(f"{self.MODEL_ID}: {refusal}", Fmi2Status.error)
                return False
            bad = self._first_nonfinite(self._input_block)  # one vectorized check of every input
            if bad:
                self.log(f"{self.MODEL_ID}: input {bad} is not finite at t = {current_time} s", Fmi2Status.error)
                return False
            self._step_model(step_size)
            self._refresh_outputs()
            self._mark_all_stale()
            bad = self._first_nonfinite(self._output_block)
            if bad:
                self.log(
                    f"{self.MODEL_ID}: the step from t = {current_time} s by {step_size} s gave the non-finite "
                    f"output {bad} (restore a state before stepping again)",
                    Fmi2Status.discard,
                )
                return False
            return True
        except Exception as exc:  # never let an exception through: it is fatal in pythonfmu
            # the solver could not take this step (e.g. Newton did not converge): fmi2Discard, a smaller one may
            self.log(f"{self.MODEL_ID}: doStep failed at t = {current_time} s: {exc}", Fmi2Status.discard)
            return False

    # ----------------------------------------------------------------------------- state handling
    def _get_fmu_state(self) -> dict[str, Any]:
        if self.model is None:
            self.log(f"{self.MODEL_ID}: getFMUstate before initialization: the state is empty", Fmi2Status.error)
            return _State(__error__=_text("getFMUstate was called before initialization"))
        state = _State(model=self.model.get_state())
        state.local = (self, self._real[self._input_block[0]].copy(), self._real[self._output_block[0]].copy())
        return state

    def _input_arrays(self, block: np.ndarray) -> dict[str, np.ndarray]:
        """The input arrays by name of a saved input block (the serialized form of a state)."""
        store = np.zeros_like(self._real)
        store[self._input_block[0]] = block
        return {name: store[where].copy() for name, where in self._input_slices.items()}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        try:
            local = getattr(state, "local", None)
            if local is not None and local[0] is self:  # taken here, from this store: nothing to validate
                self.model.set_own_state(state["model"])
                self._real[self._input_block[0]] = local[1]
                self._real[self._output_block[0]] = local[2]
            else:  # a deserialized state (or another instance's): validated, outputs from the model state
                self._restore_foreign(state)
            self._after_restore()
            self._mark_all_stale()
            self.failed_message = ""
            self._pending_error = ""
        except Exception as exc:
            self.failed_message = f"{self.MODEL_ID}: setFMUstate rejected the state: {exc}"
            self.log(self.failed_message, Fmi2Status.error)

    def _restore_foreign(self, state: dict[str, Any]) -> None:
        """Put back a state this instance did not take, after checking it field by field (a forged or damaged
        state raises, naming what is wrong)."""
        if "__error__" in state:
            raise ValueError(_untext(state["__error__"]))
        if self.model is None:
            raise RuntimeError("setFMUstate before initialization")
        inputs = state["inputs"]
        if inputs.keys() != self._inputs.keys():
            raise ValueError(f"the state's inputs {sorted(inputs)} are not this FMU's {sorted(self._inputs)}")
        for k, v in inputs.items():
            if np.shape(v) != self._inputs[k].shape:  # no silent broadcasting of a forged state
                raise ValueError(f"the state's input {k} has shape {np.shape(v)}, expected {self._inputs[k].shape}")
        self.model.set_state(state["model"])
        for k, v in inputs.items():
            self._inputs[k][:] = v
        self._refresh_outputs()

    @classmethod
    def _fmu_state_to_bytes(cls, state: dict[str, Any]) -> bytes:
        blob = getattr(state, "blob", None)
        if blob is None:
            local = getattr(state, "local", None)
            if local is not None and "inputs" not in state:
                state["inputs"] = local[0]._input_arrays(local[1])
            blob = encode_state(state, cls.MODEL_ID)
            if isinstance(state, _State):
                state.blob = blob
        return blob

    @classmethod
    def _fmu_state_from_bytes(cls, blob: bytes) -> dict[str, Any]:
        """A foreign or damaged blob yields an error state: setFMUstate with it logs the reason and the
        instance refuses to step until a valid state is set (no exception, see exit_initialization_mode)."""
        try:
            return decode_state(blob, cls.MODEL_ID)
        except Exception as exc:
            return {"__error__": _text(f"serialized state rejected: {exc}")}

    # ----------------------------------------------------------------------------- subclass hooks
    def _build_model(self, params: dict[str, Any]) -> Any:  # pragma: no cover - abstract
        """The solver for the parameter values (solver values: "not given" is NaN or None, not 0)."""
        raise NotImplementedError

    def _step_model(self, dt: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _refresh_outputs(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _after_restore(self) -> None:
        """A state was restored (the array outputs are the state's): drop what a facade keeps of the last step."""
