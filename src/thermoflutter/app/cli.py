"""The thermoflutter command line: build, validate, run, modes, stability, sweep, paper, section.

Exit codes: 0 success; 1 a run or build that failed (results so far are kept); 2 bad input (the
message names the culprit); for ``validate`` the number of problems found.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

from thermoflutter import __version__

EXAMPLES = """examples:
  thermoflutter build
  thermoflutter modes dist/hst_coupled.ssp --count 6
  thermoflutter run dist/hst_coupled.ssp --stop 200 --step 0.1 --set thermal.beta=80deg --out results.csv --plot
  thermoflutter run dist/hst_coupled.ssp --stop 200 --step 0.1 --coupling monolithic --out mono.csv
  thermoflutter validate
"""


def _err(msg: str) -> None:
    print(f"thermoflutter: error: {msg}", file=sys.stderr)


def _json_default(o: Any) -> Any:
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return str(o)


def _print_json(obj: Any) -> None:
    def clean(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x

    print(json.dumps(clean(obj), indent=2, default=_json_default))


# ----------------------------------------------------------------------------------------------- build
def cmd_build(args: argparse.Namespace) -> int:
    from thermoflutter.app.build import BuildError, build_all, source_root, write_ssp_sources

    if args.write_sources:
        for p in write_ssp_sources(source_root()):
            print(f"wrote {p}")
        return 0
    try:
        built = build_all(
            Path(args.dist),
            n_el=args.elements,
            n_phi=args.circumferential,
            log=(lambda m: None) if args.json else print,
        )
    except BuildError as exc:
        _err(str(exc))
        return 1
    if args.json:
        _print_json({k: str(v) for k, v in built.items()})
    return 0


# -------------------------------------------------------------------------------------------- validate
def cmd_validate(args: argparse.Namespace) -> int:
    from fmpy.validation import validate_fmu

    paths = [Path(p) for p in args.paths] or sorted(Path(args.dist).glob("*.fmu")) + sorted(
        Path(args.dist).glob("*.ssp")
    )
    if not paths:
        _err(f"nothing to validate: no .fmu or .ssp in {args.dist} (run `thermoflutter build` first)")
        return 1
    from thermoflutter.app.native_loader import inspect_binary

    problems = 0
    report: dict[str, list[str]] = {}
    binaries: dict[str, dict[str, str]] = {}
    for p in paths:
        if not p.exists():
            report[str(p)] = [f"{p} does not exist"]
        elif p.suffix == ".fmu":
            report[str(p)] = _validate_fmu(p, validate_fmu)
            if not report[str(p)]:  # a readable FMU: which linux64 binary it carries
                binaries[str(p)], loader_problems = inspect_binary(p)
                report[str(p)] += loader_problems
        elif p.suffix == ".ssp":
            report[str(p)] = _validate_ssp(p)
        else:
            report[str(p)] = [f"{p}: unknown file type (expected .fmu or .ssp)"]
        problems += len(report[str(p)])
    if args.json:
        _print_json({"problems": problems, "files": report, "binaries": binaries})
    else:
        for p, probs in report.items():
            print(f"{p}: {'OK' if not probs else str(len(probs)) + ' problem(s)'}")
            if p in binaries:
                b = binaries[p]
                where = f" (python = {b['python']}, libpython = {b['libpython']})" if "python" in b else ""
                print(f"  binary: {b['binary']}: {b['detail']}{where}")
            for msg in probs:
                print(f"  - {msg}")
        print(f"{problems} problem(s) in {len(report)} file(s)")
    return min(problems, 125)


def _validate_fmu(path: Path, validate_fmu: Any) -> list[str]:
    """fmpy's problems with an FMU's model description, or why it cannot be read at all (not a ZIP archive, no
    modelDescription.xml, a damaged archive): never a traceback."""
    import zipfile

    if not zipfile.is_zipfile(path):
        return [f"not an FMU (not a ZIP archive): {path}"]
    try:
        return list(validate_fmu(str(path)))
    except Exception as exc:  # fmpy reads the archive: a damaged one raises KeyError, BadZipFile, XML errors
        return [f"the FMU cannot be read: {type(exc).__name__}: {exc}"]


def validate_ssv_files(paths: list[Path]) -> list[str]:
    """Check parameter files against the SSP 1.0 SSV schema shipped with fmpy."""
    import os

    import fmpy
    from lxml import etree

    xsd = os.path.join(os.path.dirname(fmpy.__file__), "ssp", "schema", "SystemStructureParameterValues.xsd")
    schema = etree.XMLSchema(etree.parse(xsd))
    probs = []
    parser = etree.XMLParser(resolve_entities=False, no_network=True)
    for p in paths:
        try:
            document = etree.parse(str(p), parser)
        except etree.XMLSyntaxError as exc:  # a damaged file is a problem of its own, not a traceback
            probs.append(f"{p.name}: not an XML document: {exc}")
            continue
        if not schema.validate(document):
            probs.append(f"{p.name}: {schema.error_log.last_error}")
    return probs


def _validate_ssp(path: Path) -> list[str]:
    """The problems of an SSP archive, each counted once: an archive that cannot be opened is one problem; else
    the SSD's schema, the parameter sets' files and each FMU (fmpy's validation), then, when those hold, the
    system as a run sees it (names, connections) and every parameter value (each naming component, parameter,
    value and valid range)."""
    import tempfile

    from fmpy.ssp.ssd import read_ssd
    from fmpy.validation import validate_fmu

    from thermoflutter.io.system import InputError, assemble, parameter_problems

    probs: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        from cosim_master.archive import safe_extract

        try:
            folder = safe_extract(path, tmp)  # refuses path traversal before fmpy opens the archive
        except Exception as exc:
            return [f"not a readable SSP archive: {exc}"]
        probs += validate_ssv_files(sorted((folder / "resources").glob("*.ssv")))
        if not probs:  # fmpy reads the parameter files with the SSD: a damaged one would be counted again
            try:
                read_ssd(str(path), validate=True)
            except Exception as exc:
                probs.append(f"SSD schema validation failed: {exc}")
        for fmu in sorted((folder / "resources").glob("*.fmu")):
            probs += [
                f"{fmu.name}: {m.replace(str(fmu), f'resources/{fmu.name}')}" for m in _validate_fmu(fmu, validate_fmu)
            ]
    if probs:
        return probs  # the system cannot be read as a run reads it: its problems would be these again
    try:
        prepared = assemble(path)
    except InputError as exc:
        return [str(exc)]
    try:
        return parameter_problems(prepared)
    finally:
        prepared.close()


# ------------------------------------------------------------------------------------------------- run
def cmd_run(args: argparse.Namespace) -> int:
    from thermoflutter.app.observers import CouplingHistory, CsvWriter, IterationLog, RunObserver, StepLog
    from thermoflutter.app.runner import RunOptions, run
    from thermoflutter.io.system import InputError, prepare

    opts = RunOptions(
        stop=args.stop,
        step=args.step,
        start=args.start,
        coupling=args.coupling,
        explicit=args.explicit,
        order=tuple(args.order.split(",")) if args.order else None,
        record=args.record,
        output_interval=args.output_interval,
        progress=False if args.json else None,
        integrator_order=args.integrator_order,
        settings=coupling_settings(args),
    )
    if args.plot and not args.out:
        _err("--plot draws the plots from the results CSV: give --out FILE.csv as well")
        return 2
    try:
        opts.validate()
        prepared = prepare(args.ssp, args.set)
    except InputError as exc:
        _err(str(exc))
        return 2
    out = Path(args.out) if args.out else None
    writers: list[RunObserver] = [CsvWriter(out)] if out else []
    if args.log_iterations:
        writers.append(IterationLog(args.log_iterations))
    if args.log_steps:
        writers.append(StepLog(args.log_steps))
    history = CouplingHistory() if args.plot and opts.coupling != "monolithic" else None
    if history is not None:
        writers.append(history)
    try:
        result = run(prepared, opts, writers)
        if args.plot and out is not None and result.summary["rows_written"] > 1:
            from thermoflutter.app.plotting import plot_run

            rtol = None if opts.explicit else opts.settings.rtol
            figs = plot_run(out, out.with_suffix(""), _spacecraft_frequencies(prepared), history, rtol)
            result.summary["plots"] = [str(f) for f in figs]
    except InputError as exc:
        _err(str(exc))
        return 2
    finally:
        prepared.close()
    s = result.summary
    if args.json:
        _print_json(s)
    else:
        from thermoflutter.app.tables import table

        print(f"{s['status']}: {s['coupling']} coupling" + (f"; results in {out}" if out else ""))
        print(
            table(
                [
                    ("macro steps", s["macro_steps"], "-"),
                    ("reached time", s["reached_time_s"], "s"),
                    ("wall time", s["wall_time_s"], "s"),
                    ("wall time per step", s["time_per_step_ms"], "ms"),
                    ("wall time per step without the setup", s["time_per_step_without_setup_ms"], "ms"),
                    ("iterations (coupling passes)", s["iterations_total"], "-"),
                    ("iterations per step", s["iterations_per_step"], "1"),
                    ("most iterations in a step", s["iterations_max"], "-"),
                    ("peak |tip_V|", s["tip_deflection_peak_m"], "m"),
                ]
            )
        )
        if s["last_step_s"] is not None and s["last_step_s"] != s["step_s"] and s["status"] == "completed":
            print(
                f"thermoflutter: note: stop - start = {s['stop_s'] - s['start_s']:g} s is not a whole number of "
                f"{s['step_s']:g} s steps: the last step was {s['last_step_s']:.6g} s",
                file=sys.stderr,
            )
        for warning in s.get("warnings", []):
            print(f"thermoflutter: warning: {warning}", file=sys.stderr)
        if s.get("timing"):
            print(format_timing(s["timing"]))
    if not result.ok:
        _err(s["message"])
        return 1
    return 0


def _coupling_flags() -> list[tuple[str, dict[str, Any]]]:
    """(flag, argparse keywords) of every CouplingOptions field with a flag, from the field's declaration
    (its default and its ``help``, ``flag`` and ``choices`` metadata)."""
    from cosim_master.options import option_fields

    flags = []
    for f in option_fields():
        meta = f.metadata
        if meta.get("cli") is False:  # run's own flags: --coupling, --explicit, --order, --accept-nonconverged, ...
            continue
        flag = meta.get("flag", "--" + f.name.replace("_", "-"))
        default = f.default
        kw: dict[str, Any] = {"dest": f.name, "default": default}
        if isinstance(default, bool):
            kw["action"] = "store_true"
            kw["help"] = meta["help"]
        else:
            kw["type"] = meta.get("type") or (type(default) if default is not None else float)
            if "choices" in meta:
                kw["choices"] = list(meta["choices"])
            shown = (
                ""
                if default is None
                else f" (default {default:g})"
                if isinstance(default, float)
                else f" (default {default})"
            )
            kw["help"] = meta["help"] + shown
        flags.append((flag, kw))
    return flags


def add_coupling_flags(parser: argparse.ArgumentParser) -> None:
    """The master's options as flags, generated from :class:`cosim_master.CouplingOptions`."""
    for flag, kw in _coupling_flags():
        parser.add_argument(flag, **kw)


def coupling_settings(args: argparse.Namespace) -> Any:
    """The :class:`cosim_master.CouplingOptions` of the parsed flags."""
    from cosim_master import CouplingOptions

    values = {kw["dest"]: getattr(args, kw["dest"]) for _flag, kw in _coupling_flags()}
    return CouplingOptions(**values, on_nonconvergence="warn" if args.accept_nonconverged else "error")


def format_timing(timing: dict) -> str:
    """The run summary's timing table as text (the setup's parts are inside the setup row)."""
    from thermoflutter.app.tables import columns

    rows = [
        [name, row["s"], row["ms_per_step"], 100 * row["share"]]
        for name, row in timing.items()
        if not name.startswith("_")
    ]
    text = columns(["where the time went", "time (s)", "per step (ms)", "share (%)"], rows, digits=3)
    return text + f"\ncoupling passes: {timing.get('_passes', 0)}"


# ----------------------------------------------------------------------------------------------- modes
def cmd_modes(args: argparse.Namespace) -> int:
    from beam_fe import BeamModel
    from thermoflutter.io.system import InputError, prepare

    try:
        if args.count < 1:
            raise InputError(f"count = {args.count} is out of range: must be >= 1")
        if args.spin_sweep is not None and not (math.isfinite(args.spin_sweep) and args.spin_sweep > 0):
            raise InputError(f"spin-sweep = {args.spin_sweep!r} is out of range: mu_max must be finite and > 0")
        if args.spin_sweep is not None and args.points < 2:
            raise InputError(f"points = {args.points} is out of range: a spin sweep needs >= 2 spin rates")
        prepared = prepare(args.ssp, args.set)
    except InputError as exc:
        _err(str(exc))
        return 2
    try:
        section = prepared.beam_section()
        if args.section:
            from thermoflutter.io.sections import SectionFileError, cross_section_from_file

            try:
                section = cross_section_from_file(args.section)
            except SectionFileError as exc:
                _err(str(exc))
                return 2
        bus = prepared.bus_component
        if bus is not None and (args.spin_sweep is not None or prepared.beam_params().Omega != 0.0):
            _err(
                f"the boom on a spacecraft bus ({bus!r}) is not modelled spinning: its base rotation couples with "
                "the spin (set structure.Omega = 0, or take a system without a bus)"
            )
            return 2
        if args.spin_sweep is not None:
            return _spin_sweep(args, prepared.beam_params(), section)
        model = BeamModel(prepared.beam_params(), section=section)
        if bus is not None:
            return _spacecraft_modes(args, model, prepared.bus_params())
        modes = model.modes(args.count)
    finally:
        prepared.close()
    rows = [
        {
            "index": i + 1,
            "frequency_hz": float(m["frequency_hz"]),
            "omega_rad_s": float(m["omega_rad_s"]),
            "type": m["type"],
            "whirl": m.get("whirl", "none"),
            "stable": bool(m.get("stable", True)),
            "growth_rate_1_s": float(m.get("growth_rate_1_s", 0.0)),
        }
        for i, m in enumerate(modes)
    ]
    if args.plot:
        from thermoflutter.app.plotting import plot_modes

        plot_modes(rows, Path(args.plot))
    if args.json:
        _print_json({"modes": rows})
    else:
        if model.Omega != 0.0:
            print(f"spin rate Omega = {model.Omega:g} rad/s: frequencies in the rotating frame")
        from thermoflutter.app.tables import columns

        header = ["mode", "frequency (Hz)", "omega (rad/s)", "growth (1/s)", "type", "whirl", "stable"]
        keys = ("index", "frequency_hz", "omega_rad_s", "growth_rate_1_s", "type", "whirl", "stable")
        print(columns(header, [[r[k] for k in keys] for r in rows]))  # numbers to 5 digits, never -0
    return 0


def _spacecraft_frequencies(prepared) -> tuple[float, float] | None:
    """(the boom's first frequency, the attitude control's) [Hz] of a system with a bus, for the jitter plot: the
    lowest boom + bus modes with the bus's share of the kinetic energy below and above one half (0 for a free bus's
    control); None without a bus or spinning."""
    if prepared.bus_component is None or prepared.beam_params().Omega != 0.0:
        return None
    from beam_fe import BeamModel
    from bus_dynamics import BusModel
    from thermoflutter.analysis.spacecraft import BeamOnBus

    beam = BeamModel(prepared.beam_params(), section=prepared.beam_section())
    modes, _ = BeamOnBus(beam, BusModel(prepared.bus_params())).modes(4)
    boom = next((m["frequency_hz"] for m in modes if m["bus_energy_share"] < 0.5), 0.0)
    control = next((m["frequency_hz"] for m in modes if m["bus_energy_share"] >= 0.5), 0.0)
    return boom, control


def _spacecraft_modes(args: argparse.Namespace, beam, bus_params) -> int:
    """Modes of the boom on the bus: the bus attitude as two more DOFs of the FE model
    (thermoflutter.analysis.spacecraft.BeamOnBus); the rigid-body modes of a free bus are counted, not listed."""
    from bus_dynamics import BusModel
    from thermoflutter.analysis.spacecraft import BeamOnBus

    modes, n_rigid = BeamOnBus(beam, BusModel(bus_params)).modes(args.count)
    rows = [
        {
            "index": i + 1,
            "frequency_hz": m["frequency_hz"],
            "omega_rad_s": m["omega_rad_s"],
            "type": m["type"],
            "whirl": "none",
            "stable": bool(m["growth_rate_1_s"] <= 0.0),
            "growth_rate_1_s": m["growth_rate_1_s"],
            "bus_energy_share": m["bus_energy_share"],
        }
        for i, m in enumerate(modes)
    ]
    clamped = [float(w) for w in beam.eigensolution(min(args.count, 2))[0]]
    if args.plot:
        from thermoflutter.app.plotting import plot_modes

        plot_modes(rows, Path(args.plot))
    if args.json:
        _print_json({"modes": rows, "rigid_body_modes": n_rigid, "clamped_omega_rad_s": clamped, "with_bus": True})
        return 0
    print(
        f"boom + bus ({bus_params.J_V:g}, {bus_params.J_W:g} kg m^2, r_attach {bus_params.r_attach:g} m, "
        f"Kp {bus_params.Kp:g} N m/rad, Kd {bus_params.Kd:g} N m s/rad): {n_rigid} rigid-body modes (not listed); "
        f"clamped boom omega_1 = {clamped[0]:.6g} rad/s"
    )
    from thermoflutter.app.tables import columns

    header = ["mode", "frequency (Hz)", "omega (rad/s)", "growth (1/s)", "type", "bus energy share (1)"]
    keys = ("index", "frequency_hz", "omega_rad_s", "growth_rate_1_s", "type", "bus_energy_share")
    print(columns(header, [[r[k] for k in keys] for r in rows]))
    return 0


def _spin_sweep(args: argparse.Namespace, params, section) -> int:
    """Frequencies versus spin rate, dimensionless (Ko & Kim Fig. 4): omega/omega_1 against mu = Omega/omega_1."""
    import dataclasses

    import numpy as np

    from beam_fe import BeamModel
    from beam_fe.model import spin_sweep

    base = BeamModel(dataclasses.replace(params, Omega=0.0), section=section)
    omega1 = float(base.modes(1)[0]["omega_rad_s"])
    mu = np.linspace(0.0, float(args.spin_sweep), int(args.points))
    w = spin_sweep(params, section, mu * omega1, args.count)
    ratio = w / omega1
    if args.plot:
        from thermoflutter.app.plotting import plot_spin_sweep

        plot_spin_sweep(mu, ratio, Path(args.plot))
    if args.json:
        _print_json({"omega1_rad_s": omega1, "mu": mu.tolist(), "frequency_ratio": ratio.tolist(), "frame": "rotating"})
    else:
        print(f"rotating-frame frequencies / omega_1 (omega_1 = {omega1:.6g} rad/s) against mu = Omega / omega_1")
        print(f"{'mu':>6}  " + "  ".join(f"{'mode ' + str(k + 1):>9}" for k in range(args.count)))
        for m_, row in zip(mu, ratio, strict=True):
            print(f"{m_:>6.3f}  " + "  ".join(f"{x:>9.4f}" for x in row))
    return 0


# ------------------------------------------------------------------------------------------- stability
def cmd_stability(args: argparse.Namespace) -> int:
    from thermoflutter.analysis.stability import (
        NEUTRAL_GROWTH_PER_RADIAN,
        SteadyStateError,
        check_mean_temperature,
        check_not_spinning,
        growth_verdict,
        one_mode_stability,
    )
    from thermoflutter.io.system import InputError, prepare

    if args.T_mean is not None:
        try:
            check_mean_temperature(args.T_mean, "--T-mean")
        except ValueError as exc:
            _err(str(exc))
            return 2
    try:
        prepared = prepare(args.ssp, args.set)
    except InputError as exc:
        _err(str(exc))
        return 2
    try:
        check_not_spinning(prepared.thermal_params(), prepared.beam_params())  # before eq. (15), which ignores spin
        r = one_mode_stability(
            prepared.thermal_params(), prepared.beam_params(), prepared.beam_section(), T_mean=args.T_mean
        )
        full = clamped = None
        boundary: dict[str, float] = {}
        bus = prepared.bus_params() if prepared.bus_component is not None else None
        if not args.one_mode_only:
            from thermoflutter.analysis.linear_stability import LinearModel, linear_stability

            model = (prepared.thermal_params(), prepared.beam_params(), prepared.beam_section())
            if bus is None:
                full = linear_stability(*model)
            else:  # the system's and the clamped boom's growth and damping boundary: the bus's shift of both
                zeta = float(prepared.beam_params().zeta)
                on_bus, on_clamp = LinearModel(*model, 40, bus), LinearModel(*model, 40, None)
                full, clamped = on_bus.solve(zeta), on_clamp.solve(zeta)
                boundary = {
                    "zeta_critical_full_model": on_bus.critical_damping(),
                    "clamped_zeta_critical_full_model": on_clamp.critical_damping(),
                }
    except SteadyStateError as exc:  # Newton found no state to linearize about: say so, no traceback
        _err(f"stability: {exc}")
        return 1
    except ValueError as exc:  # a system the analyses cannot take (check_heated): bad input
        _err(f"stability: {exc}")
        return 2
    finally:
        prepared.close()
    d = r.as_dict()
    if full is not None:
        d.update(
            growth_rate_1_s=full.growth_rate_1_s,
            full_model_frequency_rad_s=full.frequency_rad_s,
            full_model_T_mean_K=full.T_mean_K,
            full_model_verdict=growth_verdict(full.growth_rate_1_s, full.frequency_rad_s),
            # which mode that is: the lateral (V) one of eq. (15), or the transverse (W), which the heating does
            # not feed (then the lateral mode's own rate, the one to compare with the one-mode estimate)
            full_model_plane=full.plane,
        )
        if full.plane == "transverse" and full.lateral_eigenvalue is not None:
            d["full_model_lateral_growth_rate_1_s"] = full.lateral_eigenvalue.real
        d["full_model_stable"] = d["full_model_verdict"] == "stable"  # strictly, as the one-mode "stable"
    if bus is not None:
        d["bus"] = dataclasses.asdict(bus)  # the one-mode criterion above is the clamped boom's
        if clamped is not None:
            d.update(
                clamped_growth_rate_1_s=clamped.growth_rate_1_s,
                clamped_frequency_rad_s=clamped.frequency_rad_s,
                bus_growth_shift_1_s=full.growth_rate_1_s - clamped.growth_rate_1_s,
                **boundary,
            )
    if args.json:
        _print_json(d)
    else:
        from thermoflutter.app.tables import table, unit_of

        print("one-mode thermal-flutter criterion (Ko & Kim eq. (15)) and the full linear model")
        print(table([(k, v, unit_of(k, v)) for k, v in d.items() if k != "bus"]))
        if bus is not None:
            print(
                f"  on the bus (J_V {bus.J_V:g} kg m^2, r_attach {bus.r_attach:g} m, Kp {bus.Kp:g} N m/rad, "
                f"Kd {bus.Kd:g} N m s/rad): the full model's growth rate is the boom + bus system's; the one-mode "
                "criterion is the clamped boom's"
            )

        def said(verdict: str) -> str:
            return verdict.upper() if verdict == "unstable" else verdict

        eta_text = f"eta = {r.eta:.4g} against eta_crit = {r.eta_critical:.4g}"
        one_mode = f"one-mode criterion (eq. (15)) {said(r.verdict)}: {eta_text}"
        if full is None:
            print(f"  -> {one_mode}")
        else:
            lateral = d.get("full_model_lateral_growth_rate_1_s")
            mode = (
                f" (the transverse mode, which the heating does not feed; the lateral mode of eq. (15): {lateral:.4g}"
                " 1/s)"
                if lateral is not None
                else ""
            )
            print(
                f"  -> full linear model {said(d['full_model_verdict'])}: growth rate {full.growth_rate_1_s:.4g} 1/s "
                f"at {full.frequency_rad_s:.4g} rad/s{mode}; {one_mode}"
            )
            print(
                f"neutral: a growth rate within {NEUTRAL_GROWTH_PER_RADIAN:g} of the frequency, or on the "
                "boundary of eq. (15)"
            )
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    from thermoflutter.app.paper_command import generate, resolve_items
    from thermoflutter.io.system import InputError

    try:
        names = resolve_items(args.items)
        summaries = generate(
            names,
            Path(args.out),
            Path(args.dist),
            workers=args.workers,
            quick=args.quick,
            progress=False if args.json else None,
        )
    except InputError as exc:
        _err(str(exc))
        return 2
    failed = [s for s in summaries if s["status"] == "failed"]
    if args.json:
        if names == ["table1"] and not failed:
            _print_json(json.loads((Path(args.out) / "table1.json").read_text())["data"]["rows"])
        else:
            _print_json(summaries)
    else:
        for s in summaries:
            print(f"{s['name']:<7} {s['status']:<17} {s['verdict']}")
        print(f"files in {args.out}")
    for s in failed:
        _err(f"{s['name']}: {s['verdict']}")
    skipped = sorted({s["figures_skipped"].split(": ", 1)[1] for s in summaries if "figures_skipped" in s})
    for why in skipped:
        _err(f"warning: no figures drawn: {why}")
    return 1 if failed else 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from thermoflutter.app.sweep import map_annotations, plot_sweep, run_sweep
    from thermoflutter.io.system import InputError

    try:
        summary = run_sweep(
            args.ssp,
            args.grid,
            args.set,
            args.mode,
            Path(args.out),
            scheduler=args.scheduler,
            workers=args.workers,
            stop=args.stop,
            step=args.step,
            progress=False if args.json else None,
        )
    except InputError as exc:
        _err(str(exc))
        return 2
    if args.plot and summary["points"] > summary["failed"]:
        axes = [g.split("=", 1)[0] for g in args.grid]
        value = "growth_rate_1_s" if args.mode == "criterion" else "growth_rate_measured_1_s"
        x, y = axes[0], axes[1] if len(axes) > 1 else None
        units, boundary = map_annotations(args.ssp, args.set, Path(args.out), x, y, args.mode)
        plot_sweep(Path(args.out), Path(args.plot), x, y, value, units=units, boundary=boundary)
        summary["plot"] = args.plot
    if args.json:
        _print_json(summary)
    else:
        print(
            f"{summary['points']} points, {summary['failed']} failed, {summary['wall_time_s']:.1f} s; "
            f"results in {summary['results_csv']}"
        )
        if summary.get("step_work_s"):
            print(
                f"step work of the points {summary['step_work_s']:.1f} s, their setups {summary['setup_s']:.1f} s; "
                f"wall time / step work {summary['wall_per_step_work']:.2f}"
            )
        for f in summary["failures"]:
            print(f"  failed: {f}")
    return 1 if summary["points"] and summary["failed"] == summary["points"] else 0


# --------------------------------------------------------------------------------------------- section
def cmd_section(args: argparse.Namespace) -> int:
    from thermoflutter.io.composite import layup_description
    from thermoflutter.io.sections import SectionFileError, section_summary

    try:
        summary = section_summary(args.file)
        summary["stacking"] = layup_description(args.file)
    except SectionFileError as exc:
        _err(str(exc))
        return 2
    if args.json:
        _print_json(summary)
        return 0
    u = summary["units"]
    print(f"cross section {args.file}")
    print(f"  stacking           {summary['stacking']}")
    for key in (
        "EA",
        "GA_lateral",
        "GA_transverse",
        "EI_lateral",
        "EI_transverse",
        "GJ",
        "extension_twist",
        "mass_per_length",
        "rotary_inertia_V",
        "rotary_inertia_W",
        "polar_inertia",
        "warping_inertia",
    ):
        print(f"  {key:<18} {summary[key]:>14.6g} {u[key]}")
    names = summary["dofs"]
    print("  stiffness matrix a (rows/columns: " + ", ".join(names) + ")")
    for name, row in zip(names, summary["a"], strict=True):
        print(f"  {name:>10} " + " ".join(f"{x:>12.5g}" for x in row))
    return 0


# ------------------------------------------------------------------------------------------------ main
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="thermoflutter",
        description=__doc__.split("\n")[0],
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    version = f"thermoflutter {__version__} (Python {sys.version.split()[0]})"
    p.add_argument("--version", action="version", version=version)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="build the FMUs and SSP archives into dist/")
    b.add_argument("--dist", default="dist", help="output folder (default: dist)")
    b.add_argument("--elements", type=int, default=30, help="axial elements of both FE models (default 30)")
    b.add_argument(
        "--circumferential", type=int, default=24, help="circumferential elements of the thermal model (default 24)"
    )
    b.add_argument(
        "--write-sources",
        action="store_true",
        help="only rewrite the committed ssp/ sources (parameter sets, default-mesh SSDs)",
    )
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=cmd_build)

    v = sub.add_parser("validate", help="validate FMUs (fmpy) and SSPs (SSP 1.0 schema); exit code = problems")
    v.add_argument("paths", nargs="*", help=".fmu or .ssp files (default: everything in dist/)")
    v.add_argument(
        "--dist", default="dist", help="folder whose .fmu and .ssp files are checked when no paths are given"
    )
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_validate)

    r = sub.add_parser("run", help="run a coupled simulation of an SSP system")
    r.add_argument("ssp", help="the .ssp archive (e.g. dist/hst_coupled.ssp)")
    r.add_argument("--stop", type=float, required=True, help="stop time [s]")
    r.add_argument("--step", type=float, required=True, help="macro (communication) step [s]")
    r.add_argument("--start", type=float, default=0.0, help="start time [s] (default 0)")
    r.add_argument("--coupling", default="gauss-seidel", choices=["gauss-seidel", "jacobi", "monolithic"])
    r.add_argument("--explicit", action="store_true", help="one pass per macro step, no iteration or rollback")
    add_coupling_flags(r)
    r.add_argument(
        "--integrator-order",
        type=int,
        default=None,
        help="adaptive doubling: order of the FMUs' integrators (default: 2 for Crank-Nicolson, "
        "1 when thermal.theta != 0.5)",
    )
    r.add_argument(
        "--accept-nonconverged",
        action="store_true",
        help="accept a step that did not converge, with a warning (default: error)",
    )
    r.add_argument(
        "--order",
        default=None,
        help="Gauss-Seidel order, components separated by commas; those it leaves out follow (default "
        "thermal,structure)",
    )
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.PARAMETER=VALUE",
        help="override a parameter, units allowed: --set thermal.beta=80deg",
    )
    r.add_argument("--out", help="results CSV (time and one column per variable, with units)")
    r.add_argument("--record", default="default", choices=["default", "all"], help="which outputs go to the CSV")
    r.add_argument("--output-interval", type=int, default=1, help="write every N-th macro step (default 1)")
    r.add_argument("--log-iterations", help="per-pass residual and timing log (CSV)")
    r.add_argument("--log-steps", help="per-step log: h, passes, cuts, error estimate, timings (CSV)")
    r.add_argument("--plot", action="store_true", help="write PNG figures next to the CSV")
    r.add_argument("--json", action="store_true", help="print the summary as JSON")
    r.set_defaults(func=cmd_run)

    st = sub.add_parser("stability", help="one-mode thermal-flutter criterion (eq. (15)) from the FE models")
    st.add_argument("ssp")
    st.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.PARAMETER=VALUE",
        help="a parameter of a component, with a unit or in SI (thermal.beta=80deg); repeatable",
    )
    st.add_argument(
        "--T-mean",
        dest="T_mean",
        type=float,
        default=None,
        help="mean wall temperature of the one-mode criterion's linearization [K], > 0 (default: the steady state at "
        "beta); the full linear model always linearizes about its own steady state",
    )
    st.add_argument(
        "--one-mode-only",
        action="store_true",
        help="skip the full-model linear stability (eigenvalues of the linearized coupled FE model)",
    )
    st.add_argument("--json", action="store_true")
    st.set_defaults(func=cmd_stability)

    pp = sub.add_parser("paper", help="regenerate Ko & Kim's tables and figures (PNG, JSON, verdicts)")
    pp.add_argument(
        "items", nargs="*", default=["all"], metavar="ITEM", help="table1, fig4 ... fig16, or all (default)"
    )
    pp.add_argument("--out", default="results/paper", help="folder of the PNG, JSON and Markdown files")
    pp.add_argument("--dist", default="dist", help="folder of the built systems (thermoflutter build)")
    pp.add_argument("--workers", type=int, default=2, help="Dask worker processes for several items (0 = serial)")
    pp.add_argument("--quick", action="store_true", help="shorter co-simulations (a smoke run; same verdict logic)")
    pp.add_argument("--json", action="store_true", help="table1 alone: its rows; otherwise the items' summaries")
    pp.set_defaults(func=cmd_paper)

    sw = sub.add_parser(
        "sweep",
        help="parameter grids on Dask (criterion or co-simulation per point); exit 1 if every point failed",
    )
    sw.add_argument("ssp")
    sw.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="COMPONENT.PARAMETER=a,b,c|start:stop:n",
        help="a grid axis, e.g. --grid thermal.beta=10deg:80deg:8 --grid structure.zeta=1e-4,1e-3",
    )
    sw.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.PARAMETER=VALUE",
        help="a parameter of a component, with a unit or in SI (thermal.beta=80deg); repeatable",
    )
    sw.add_argument("--mode", default="criterion", choices=["criterion", "cosim"])
    sw.add_argument("--stop", type=float, default=300.0, help="cosim: stop time [s] (default 300)")
    sw.add_argument("--step", type=float, default=0.1, help="cosim: macro step [s] (default 0.1)")
    sw.add_argument("--scheduler", help="address of a Dask scheduler (default: a local cluster)")
    sw.add_argument(
        "--workers", type=int, default=2, help="local cluster worker processes (default 2; 0 = serial in this process)"
    )
    sw.add_argument("--out", required=True, help="results CSV")
    sw.add_argument("--plot", help="PNG stability map of the sweep")
    sw.add_argument("--json", action="store_true")
    sw.set_defaults(func=cmd_sweep)

    c = sub.add_parser("section", help="stiffness and mass coefficients of a thin-walled cross section (TOML)")
    c.add_argument("file", help="section description, e.g. examples/sections/chandra_cus_box.toml")
    c.add_argument("--json", action="store_true", help="print a, dofs, EA, GJ, EI_lateral, ... as JSON")
    c.set_defaults(func=cmd_section)

    m = sub.add_parser("modes", help="natural frequencies and mode types of the structure of an SSP system")
    m.add_argument("ssp")
    m.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="COMPONENT.PARAMETER=VALUE",
        help="a parameter of a component, with a unit or in SI (thermal.beta=80deg); repeatable",
    )
    m.add_argument("--count", type=int, default=6, help="modes listed, lowest first (default 6)")
    m.add_argument("--section", help="use this TOML cross section (examples/sections/) instead of the SSP's")
    m.add_argument(
        "--spin-sweep",
        type=float,
        metavar="MU_MAX",
        help="frequencies versus spin rate, mu = Omega/omega_1 from 0 to MU_MAX (Ko & Kim Fig. 4)",
    )
    m.add_argument("--points", type=int, default=21, help="spin rates of --spin-sweep (default 21)")
    m.add_argument("--plot", help="write a PNG of the frequencies")
    m.add_argument("--json", action="store_true")
    m.set_defaults(func=cmd_modes)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "plot", None):
        from thermoflutter.app.extras import require_extra
        from thermoflutter.io.system import InputError

        try:  # before any work: a figure was asked for
            require_extra("plot")
        except InputError as exc:
            _err(str(exc))
            return 2
    try:
        return int(args.func(args))
    except BrokenPipeError:  # output piped into `head` and the like
        return 0


def console_main() -> None:
    """The ``thermoflutter`` command: :func:`main` and a normal exit with its status."""
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    console_main()
