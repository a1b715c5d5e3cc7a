"""An SSP system prepared for a run: parameter sets merged with ``--set`` overrides and validated against
the solvers' parameter ranges *before* any FMU is instantiated."""

from __future__ import annotations

import json
import math
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fmpy import read_model_description

from beam_fe import BeamParams, CrossSection
from beam_fe.coefficients import default_parameters, section_from_parameters
from bus_dynamics import BusParams
from fmu_support.fmi_parameters import solver_values
from parameter_schema import ParameterError
from thermal_fe import ThermalParams
from thermoflutter.io.ssp import OpenedSSP, SSPError, open_ssp
from thermoflutter.io.units import parse_value

THERMAL_MODELS = {"ThermoflutterThermal": True, "ThermoflutterThermalUncoupled": False}
STRUCTURE_MODELS = {"ThermoflutterStructure"}
BUS_MODELS = {"ThermoflutterBus"}


class InputError(ValueError):
    """Bad user input (file, option or parameter); the message names the culprit."""


@dataclass
class PreparedSystem:
    ssp: OpenedSSP
    parameters: dict[str, dict[str, Any]]
    model_names: dict[str, str]
    build_config: dict[str, dict[str, Any]]
    variables: dict[str, dict[str, Any]] = field(default_factory=dict)  # comp -> name -> fmpy variable
    # (comp, name) -> the override's text as given (--set thermal.beta=100deg: "100deg"), for the errors
    given: dict[tuple[str, str], str] = field(default_factory=dict)

    @property
    def system(self):
        return self.ssp.system

    def unit(self, component: str, variable: str) -> str:
        v = self.variables[component].get(variable)
        unit = getattr(v, "unit", None) if v is not None else None
        return unit or "1"

    def thermal_params(self, component: str = "thermal") -> ThermalParams:
        """The thermal solver's parameters of a component (the SSP's FMI values, "not given" restored), with
        the FMU's build-time mesh and variant."""
        cfg = self.build_config[component]
        return thermal_params_from(
            self.parameters[component],
            n_x=int(cfg["n_x"]),
            n_phi=int(cfg["n_phi"]),
            coupled=THERMAL_MODELS[self.model_names[component]],
        )

    def beam_params(self, component: str = "structure") -> BeamParams:
        """The beam solver's parameters of a component (without the section coefficients)."""
        return beam_params_from(self.parameters[component], n_el=int(self.build_config[component]["n_el"]))

    def beam_section(self, component: str = "structure") -> CrossSection | None:
        """The CrossSection given by the section coefficients (``section_given``), or None (isotropic tube)."""
        return beam_section_from(self.parameters[component])

    def bus_params(self, component: str | None = None) -> BusParams:
        """The bus parameters of a component (default: the system's bus, :attr:`bus_component`)."""
        comp = component or self.bus_component
        if comp is None:
            raise InputError("the system has no spacecraft bus (no component is a ThermoflutterBus)")
        schema = BusParams.schema()
        values = {k: v for k, v in self.parameters.get(comp, {}).items() if k in schema}
        return BusParams(**solver_values(schema, values))

    @property
    def bus_component(self) -> str | None:
        """The name of the spacecraft bus component (ThermoflutterBus), or None."""
        return next((c for c, m in self.model_names.items() if m in BUS_MODELS), None)

    def with_sets(self, sets: list[str], origin: str = "--set") -> PreparedSystem:
        """This system with more overrides (names and values parsed, not yet validated: :func:`validate`),
        sharing its opened archive (close this one, not the copy)."""
        params = {k: dict(v) for k, v in self.parameters.items()}
        given = dict(self.given)
        _apply_sets(params, sets, self.variables, origin, given)
        return PreparedSystem(self.ssp, params, self.model_names, self.build_config, self.variables, given)

    def close(self) -> None:
        self.ssp.close()


def thermal_params_from(values: Mapping[str, Any], **fixed: Any) -> ThermalParams:
    """:class:`ThermalParams` from a thermal FMU's FMI or SSP parameter values (names the solver does not
    declare are left out, 0 of an optional parameter is "not given"); ``fixed`` values override them."""
    schema = ThermalParams.schema()
    return ThermalParams(**{**solver_values(schema, {k: v for k, v in values.items() if k in schema}), **fixed})


def beam_params_from(values: Mapping[str, Any], **fixed: Any) -> BeamParams:
    """:class:`BeamParams` from a structural FMU's FMI or SSP parameter values (the section coefficients and
    other undeclared names left out); ``fixed`` values override them."""
    schema = BeamParams.schema()
    return BeamParams(**{**solver_values(schema, {k: v for k, v in values.items() if k in schema}), **fixed})


def beam_section_from(values: Mapping[str, Any]) -> CrossSection | None:
    """The CrossSection given by a structural FMU's section coefficients when ``section_given`` is true (the
    coefficients not in ``values`` at their FMI start value), else None (the isotropic tube)."""
    if not values.get("section_given", False):
        return None
    defaults = default_parameters()
    return section_from_parameters({**defaults, **{k: v for k, v in values.items() if k in defaults}})


def _fmu_build_config(fmu: Path) -> dict[str, Any]:
    with zipfile.ZipFile(fmu) as zf:
        for name in zf.namelist():
            if name.startswith("resources/") and name.endswith("_build.json") and name.count("/") == 1:
                return json.loads(zf.read(name))
    return {}


def prepare(ssp_path: str | Path, sets: list[str] | None = None, origin: str = "--set") -> PreparedSystem:
    """Open the SSP, merge ``component.parameter=value`` overrides, validate everything. ``origin`` is how the
    errors name the overrides: ``--set`` (the command line) or ``parameters`` (:func:`thermoflutter.simulate`)."""
    prepared = assemble(ssp_path, sets, origin)
    try:
        validate(prepared)
    except BaseException:
        prepared.close()
        raise
    return prepared


def assemble(ssp_path: str | Path, sets: list[str] | None = None, origin: str = "--set") -> PreparedSystem:
    """:func:`prepare` without the solvers' parameter validation: the archive opened, its components' model
    descriptions read, the overrides merged and the names checked (:class:`InputError` at the first problem of
    these); the parameter values are then checked by :func:`validate` or listed by :func:`parameter_problems`."""
    try:
        opened = open_ssp(ssp_path)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    except (SSPError, zipfile.BadZipFile) as exc:
        msg = str(exc) if str(exc).startswith(str(ssp_path)) else f"{ssp_path}: {exc}"
        if Path(ssp_path).suffix.lower() == ".fmu":
            msg += " (an FMU is one component: give the .ssp system that holds it, such as dist/hst_coupled.ssp)"
        raise InputError(msg) from None
    try:
        return _assemble_opened(opened, ssp_path, sets, origin)
    except BaseException:
        opened.close()
        raise


def _assemble_opened(opened: OpenedSSP, ssp_path: str | Path, sets: list[str] | None, origin: str) -> PreparedSystem:
    """:func:`assemble` after the archive is open."""
    model_names: dict[str, str] = {}
    build_config: dict[str, dict[str, Any]] = {}
    variables: dict[str, dict[str, Any]] = {}
    for name in opened.system.components:
        fmu = opened.fmu_path(name)
        if not fmu.exists():
            raise InputError(
                f"{ssp_path}: component {name!r} refers to {opened.system.components[name].source!r}, "
                "which is not in the archive"
            )
        try:
            md = read_model_description(str(fmu))
        except Exception as exc:  # fmpy's ValidationError (its problems), a damaged archive or XML
            problems = getattr(exc, "problems", None)
            detail = "; ".join(str(p) for p in problems) if problems else f"{type(exc).__name__}: {exc}"
            raise InputError(
                f"{ssp_path}: component {name!r} ({opened.system.components[name].source}) is not a valid FMU: {detail}"
            ) from None
        model_names[name] = md.modelName
        build_config[name] = _fmu_build_config(fmu)
        variables[name] = {v.name: v for v in md.modelVariables}
    params = {k: dict(v) for k, v in opened.parameters.items()}
    for comp, p in params.items():
        for pname in p:
            if pname not in variables[comp] or variables[comp][pname].causality != "parameter":
                raise InputError(
                    f"{ssp_path}: the parameter set of {comp!r} names {pname!r}, "
                    f"which is not a parameter of {model_names[comp]}"
                )
    given: dict[tuple[str, str], str] = {}
    _apply_sets(params, sets or [], variables, origin, given)
    # connections must name existing variables
    for c in opened.system.connections:
        for comp, var in ((c.src, c.src_var), (c.dst, c.dst_var)):
            if comp not in variables:
                raise InputError(
                    f"{ssp_path}: connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var} names "
                    f"component {comp!r}, which does not exist"
                )
            if var not in variables[comp]:
                raise InputError(
                    f"{ssp_path}: connection {c.src}.{c.src_var} -> {c.dst}.{c.dst_var}: "
                    f"component {comp!r} has no variable {var!r}"
                )
    return PreparedSystem(opened, params, model_names, build_config, variables, given)


def _apply_sets(
    params: dict[str, dict[str, Any]],
    sets: list[str],
    variables: dict[str, dict[str, Any]],
    origin: str,
    given: dict[tuple[str, str], str] | None = None,
) -> None:
    """Merge ``component.parameter=value`` overrides into ``params`` (``parameter=value``: every component that
    has it), each parsed against its variable (:class:`InputError` at the first bad one); ``given`` collects
    each override's text."""

    def store(comp: str, pname: str, value: Any) -> None:
        params.setdefault(comp, {})[pname] = value
        if given is not None:
            given[(comp, pname)] = item.split("=", 1)[1].strip()

    for item in sets:
        key = item.split("=", 1)[0].strip()
        if "=" in item and "." not in key:
            # NAME=value without a component: every component that has the parameter (e.g. Omega)
            owners = [c for c, v in variables.items() if key in v and v[key].causality == "parameter"]
            if not owners:
                import difflib

                every = sorted({n for v in variables.values() for n, var in v.items() if var.causality == "parameter"})
                near = difflib.get_close_matches(key, every, n=3)
                hint = f" (did you mean {', '.join(near)}?)" if near else f" (components: {', '.join(variables)})"
                raise InputError(f"{_named(item, origin)}: no component has a parameter {key!r}{hint}")
            for comp in owners:
                store(*_parse_set(f"{comp}.{item}", variables, origin))
            continue
        store(*_parse_set(item, variables, origin))


def _has_unit(text: str | None) -> bool:
    """Whether an override's text is more than a plain number (``100deg``, not ``-1``): worth quoting beside its
    SI value in an error."""
    if not text:
        return False
    try:
        float(text)
    except ValueError:
        return True
    return False


def _named(item: str, origin: str) -> str:
    """An override as its errors name it: ``--set 'thermal.beta=80deg'`` on the command line,
    ``parameters['thermal.beta'] = '80deg'`` from :func:`thermoflutter.simulate`."""
    if origin == "--set" or "=" not in item:
        return f"{origin} {item!r}"
    key, raw = item.split("=", 1)
    return f"{origin}[{key!r}] = {raw!r}"


def _parse_set(item: str, variables: dict[str, dict[str, Any]], origin: str = "--set") -> tuple[str, str, Any]:
    if "=" not in item or "." not in item.split("=", 1)[0]:
        if origin == "--set":
            expected = "component.parameter=value (e.g. thermal.beta=80deg) or parameter=value for every component"
            expected += " that has it (e.g. Omega=0.3)"
        else:
            expected = "the key 'component.parameter' (e.g. 'thermal.beta') or 'parameter' for every component"
            expected += " that has it (e.g. 'Omega')"
        raise InputError(f"{_named(item, origin)}: expected {expected}")
    key, raw = item.split("=", 1)
    comp, pname = key.strip().split(".", 1)
    if comp not in variables:
        raise InputError(f"{_named(item, origin)}: no component {comp!r} (components: {', '.join(variables)})")
    var = variables[comp].get(pname)
    if var is None or var.causality != "parameter":
        names = sorted(n for n, v in variables[comp].items() if v.causality == "parameter")
        raise InputError(
            f"{_named(item, origin)}: component {comp!r} has no parameter {pname!r} (parameters: {', '.join(names)})"
        )
    not_boolean = f"{origin}: {comp}.{pname} = {raw!r} must be true or false (or 1 or 0)"
    try:
        value = parse_value(raw, f"{comp}.{pname}", getattr(var, "unit", None) or "1")
    except ValueError as exc:
        raise InputError(not_boolean if var.type == "Boolean" else f"{origin}: {exc}") from None
    if var.type == "Integer":
        if isinstance(value, bool) or not float(value).is_integer():
            raise InputError(f"{origin}: {comp}.{pname} = {raw!r} must be an integer")
        value = int(value)
    elif var.type == "Boolean":
        if not isinstance(value, bool):
            if value not in (0, 1):
                raise InputError(not_boolean)
            value = bool(value)
    elif isinstance(value, bool):
        raise InputError(f"{origin}: {comp}.{pname} = {raw!r} must be a number")
    return comp, pname, value


def validate(prepared: PreparedSystem) -> None:
    """Run the solvers' own parameter validation (names parameter, value and valid range): an
    :class:`InputError` with the first problem of :func:`parameter_problems`."""
    problems = parameter_problems(prepared, first_only=True)
    if problems:
        raise InputError(problems[0])


def parameter_problems(prepared: PreparedSystem, first_only: bool = False) -> list[str]:
    """Every parameter problem of the system (each naming the component, the parameter, its value and the valid
    range), component by component in declaration order: each declared value on its own, then, where those are
    valid, the checks across values (the eclipse window, the section coefficients). ``first_only``: stop at
    the first."""
    problems: list[str] = []
    for comp, model in prepared.model_names.items():
        if model in THERMAL_MODELS:
            params: Any = prepared.thermal_params
        elif model in STRUCTURE_MODELS:
            params = prepared.beam_params
        elif model in BUS_MODELS:
            params = prepared.bus_params
        else:
            problems += [
                f"component {comp!r}: {comp}.{pname} = {value!r} is not finite"
                for pname, value in prepared.parameters.get(comp, {}).items()
                if isinstance(value, float) and not math.isfinite(value)
            ]
            if first_only and problems:
                return problems[:1]
            continue
        try:
            values = params(comp)
            each = []
            for declared in values.schema():
                try:
                    declared.check(getattr(values, declared.name))
                except (ParameterError, TypeError, ValueError) as exc:
                    raw = prepared.given.get((comp, declared.name))
                    each.append(f"component {comp!r}: {exc}" + (f" (given as {raw!r})" if _has_unit(raw) else ""))
                    if first_only:
                        return [*problems, *each][:1]
            problems += each
            if not each:
                values.validate()
                if model in STRUCTURE_MODELS:
                    prepared.beam_section(comp)
        except (ParameterError, TypeError, ValueError) as exc:
            problems.append(f"component {comp!r}: {exc}")
        if first_only and problems:
            return problems[:1]
    return problems
