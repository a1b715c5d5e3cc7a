"""``thermoflutter build``: the FMUs (pythonfmu) and the SSP archives into ``dist/``.

Each FMU is staged in a temporary folder holding its script, its solver package (``thermal_fe`` or
``beam_fe``), ``fmu_support`` and a ``*_build.json`` with the build-time mesh sizes, then built with
pythonfmu in a separate Python process (pythonfmu imports the script to write the model description,
and module caches must not leak between FMUs). The model description is then post-processed:

* ``unit`` attributes and ``UnitDefinitions`` from the ``[unit]`` at the end of each description;
* ``ModelStructure``: outputs without direct feedthrough (``dependencies=""``: in co-simulation an
  output changes only in ``doStep``) and the ``InitialUnknowns`` that pythonfmu omits (PythonFMU#193);

and every FMU must pass ``fmpy.validation.validate_fmu`` with zero problems. Finally the thermoflutter loader
(``fmus/native/fmu_loader.c``, :mod:`thermoflutter.app.native_loader`), compiled once per build with the machine's
C compiler, is installed in front of pythonfmu's stock library, so that the FMUs load in any FMI host without
``LD_PRELOAD`` and exit cleanly (docs/hosts.md). Without a C compiler the stock binary stays, with a warning.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

from cosim_master import Connection
from parameter_schema import Parameter, ParameterSchema
from thermoflutter import __version__
from thermoflutter.app import native_loader
from thermoflutter.io.ssp import ComponentSpec, Connector, SystemSpec, pack_ssp, params_to_ssv, system_to_ssd
from thermoflutter.io.units import fmi_base_unit

DEFAULT_ELEMENTS = 30
DEFAULT_CIRCUMFERENTIAL = 24


class BuildError(RuntimeError):
    pass


def source_root() -> Path:
    """Where the FMU scripts, the native loader's source, the SSP sources and the example sections are: the
    project checkout this module runs from (editable install), or the copy a wheel carries in
    ``thermoflutter/_project`` (the same layout: ``fmus/``, ``ssp/``, ``examples/sections/``), so that
    ``thermoflutter build`` works from an installed package in any folder."""
    here = Path(__file__).resolve()
    for cand in (here.parents[3], here.parents[1] / "_project"):
        if (cand / "fmus" / "thermal" / "thermal_fmu.py").is_file():
            return cand
    raise BuildError(
        f"cannot find the FMU sources (fmus/thermal/thermal_fmu.py) in {here.parents[3]} or "
        f"{here.parents[1] / '_project'}: reinstall thermoflutter"
    )


@dataclass(frozen=True)
class FmuRecipe:
    file_name: str  # in dist/
    script: str  # relative to the source root
    extra_scripts: tuple[str, ...]
    packages: tuple[str, ...]
    config_name: str
    # direct feedthrough: outputs whose name starts with the key depend on the inputs starting with the value
    feedthrough: tuple[tuple[str, str], ...] = ()


_COMMON = ("fmus/common/fmu_support", "fmus/common/parameter_schema")  # shipped in every FMU
RECIPES = {
    "thermal": FmuRecipe(
        "thermal.fmu",
        "fmus/thermal/thermal_fmu.py",
        ("fmus/thermal/thermal_facade.py",),
        ("fmus/thermal/thermal_fe", *_COMMON),
        "thermal_build.json",
    ),
    "thermal_uncoupled": FmuRecipe(
        "thermal_uncoupled.fmu",
        "fmus/thermal/thermal_uncoupled_fmu.py",
        ("fmus/thermal/thermal_facade.py",),
        ("fmus/thermal/thermal_fe", *_COMMON),
        "thermal_build.json",
    ),
    "structure": FmuRecipe(
        "structure.fmu",
        "fmus/structure/structure_fmu.py",
        (),
        ("fmus/structure/beam_fe", *_COMMON),
        "structure_build.json",
        # the root loads carry the inertia of the base motion at the same instant (BeamModel.root_reactions), the
        # absolute momentum the base rates (BeamModel.momentum)
        feedthrough=(
            ("root_", "base_acc_"),
            ("root_", "base_angular_acc_"),
            ("root_", "base_angular_rate_"),  # a spinning boom's gyroscopic couple
            ("momentum_", "base_vel_"),
            ("momentum_", "base_angular_rate_"),
            ("angular_momentum_", "base_vel_"),
            ("angular_momentum_", "base_angular_rate_"),
            ("angular_momentum_", "base_angle_"),  # a spinning boom's tilted spin
        ),
    ),
    "bus": FmuRecipe("bus.fmu", "fmus/bus/bus_fmu.py", (), ("fmus/bus/bus_dynamics", *_COMMON), "bus_build.json"),
}

_BUILD_ONE = r"""
import sys
staging, script, dest = sys.argv[1], sys.argv[2], sys.argv[3]
project = sys.argv[4:]
sys.path.insert(0, staging)
from pythonfmu.builder import FmuBuilder
FmuBuilder.build_FMU(script, dest=dest, project_files=project, canGetAndSetFMUstate=True,
                     canSerializeFMUstate=True, needsExecutionTool=True)
"""


def _ignore(_dir: str, names: list[str]) -> list[str]:
    return [n for n in names if n == "__pycache__" or n.endswith(".pyc")]


# what the FMU scripts and their solver packages import besides the standard library and the pythonfmu copy
# that every FMU carries: installed in the importing host's Python from resources/requirements.txt
FMU_REQUIREMENTS = ("numpy", "scipy")


def _declared_dependencies(root: Path) -> list[str]:
    """The project's dependency specifiers: from ``pyproject.toml`` in a checkout, else from the installed
    distribution's metadata (the same list; extras' requirements left out)."""
    pyproject = root / "pyproject.toml"
    if pyproject.is_file():
        import tomllib

        return list(tomllib.loads(pyproject.read_text())["project"]["dependencies"])
    from importlib.metadata import requires

    return [r.split(";")[0] for r in requires("thermoflutter") or [] if "extra ==" not in r]


def fmu_requirements(root: Path) -> str:
    """The ``resources/requirements.txt`` of every FMU (``pythonfmu deploy -f X.fmu`` pip-installs it into the
    Python that runs the FMU): the numpy and scipy version ranges of the project's ``pyproject.toml``.

    Ranges rather than the build machine's exact versions: the FMU is deployed into someone else's
    environment, where exact pins would make pip up- or downgrade packages the host also uses; the ranges are
    what the project itself declares to work with.
    """
    deps = _declared_dependencies(root)
    by_name = {re.match(r"[A-Za-z0-9_.\-]+", d).group(0).lower(): d.replace(" ", "") for d in deps}
    missing = [n for n in FMU_REQUIREMENTS if n not in by_name]
    if missing:
        raise BuildError(f"the project declares no {', '.join(missing)}: cannot write the FMUs' requirements.txt")
    from importlib.metadata import version

    built_with = ", ".join(f"{n} {version(n)}" for n in FMU_REQUIREMENTS)
    lines = [
        "# Python packages this FMU imports in the host's interpreter; install them with",
        "#   pythonfmu deploy -f <this FMU>",
        f"# built and tested with Python {sys.version.split()[0]}, {built_with}",
        *(by_name[n] for n in FMU_REQUIREMENTS),
    ]
    return "\n".join(lines) + "\n"


def build_fmu(
    kind: str,
    dist: Path,
    config: dict,
    root: Path | None = None,
    loader: Path | None = None,
    python_env: native_loader.PythonEnvironment | None = None,
) -> Path:
    """Build one FMU (``thermal``, ``thermal_uncoupled`` or ``structure``) into ``dist``; with ``loader`` (a
    compiled :mod:`~thermoflutter.app.native_loader`), install it in front of the stock library."""
    root = root or source_root()
    recipe = RECIPES[kind]
    dist.mkdir(parents=True, exist_ok=True)
    out = (dist / recipe.file_name).resolve()
    with tempfile.TemporaryDirectory(prefix=f"tf_build_{kind}_") as tmp:
        staging = Path(tmp) / "src"
        staging.mkdir()
        script = staging / Path(recipe.script).name
        shutil.copy2(root / recipe.script, script)
        project = []
        for extra in recipe.extra_scripts:
            shutil.copy2(root / extra, staging / Path(extra).name)
            project.append(str(staging / Path(extra).name))
        for pkg in recipe.packages:
            shutil.copytree(root / pkg, staging / Path(pkg).name, ignore=_ignore)
            project.append(str(staging / Path(pkg).name))
        cfg = staging / recipe.config_name
        cfg.write_text(json.dumps(config, indent=1))
        project.append(str(cfg))
        requirements = staging / "requirements.txt"
        requirements.write_text(fmu_requirements(root))
        project.append(str(requirements))
        proc = subprocess.run(
            [sys.executable, "-c", _BUILD_ONE, str(staging), str(script), str(out), *project],
            capture_output=True,
            text=True,
            cwd=tmp,
        )
        if proc.returncode != 0 or not out.exists():
            raise BuildError(f"pythonfmu failed to build {recipe.file_name}:\n{proc.stdout}\n{proc.stderr}")
    postprocess_model_description(out, fmu_parameter_schema(kind), recipe.feedthrough)
    if loader is not None:
        native_loader.install_loader(out, loader, python_env or native_loader.build_python_environment())
    return out


def compile_loader_or_warn(root: Path, folder: Path, log=print) -> Path | None:
    """The loader compiled into ``folder``, or None (with a warning) when the machine has no C compiler. A
    compiler that fails on our source is an error, not a fallback."""
    compiler = native_loader.c_compiler()
    if compiler is None:
        log(
            "warning: no C compiler ($CC, cc or gcc): the FMUs carry pythonfmu's stock binary, which needs "
            "LD_PRELOAD of libpython in hosts without Python and can abort at exit (docs/hosts.md); install a C "
            "compiler and rebuild"
        )
        return None
    try:
        return native_loader.compile_loader(root, folder / "fmu_loader.so", compiler)
    except native_loader.LoaderBuildError as exc:
        raise BuildError(f"cannot compile the FMU loader: {exc}") from exc


_UNIT_RX = re.compile(r"\s*\[([^\[\]]+)\]\s*$")


def fmu_parameter_schema(kind: str) -> ParameterSchema:
    """The declared parameters of an FMU kind (``thermal``, ``thermal_uncoupled``, ``structure``, ``bus``)."""
    if kind == "bus":
        from bus_dynamics import BusParams

        return BusParams.schema()
    if kind == "structure":
        from beam_fe.coefficients import structure_schema

        return structure_schema()
    from thermal_fe import ThermalParams

    return ThermalParams.schema()


def _bounds(p: Parameter) -> dict[str, str]:
    """FMI ``min``/``max`` of a declared parameter: its bounds (an open bound as the closed one, the FMU's
    own check being exact); none for an optional parameter, whose sentinel 0 may lie outside them."""
    if p.optional or p.kind is bool:
        return {}
    fmt = (lambda v: str(int(v))) if p.kind is int else repr
    out = {}
    if p.minimum is not None:
        out["min"] = fmt(p.minimum)
    if p.maximum is not None:
        out["max"] = fmt(p.maximum)
    return out


def postprocess_model_description(
    fmu: Path, schema: ParameterSchema | None = None, feedthrough: tuple[tuple[str, str], ...] = ()
) -> None:
    """Add the model's ``version`` (the package's), units, the declared parameters' ``min``/``max``, output
    dependencies and InitialUnknowns to a pythonfmu model description. Outputs have no direct feedthrough
    (``dependencies=""``: in co-simulation an output changes only in doStep) except where ``feedthrough`` pairs an
    output name prefix with the prefix of the inputs it depends on at the same instant."""
    with zipfile.ZipFile(fmu) as zf:
        members = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    root = ET.fromstring(members["modelDescription.xml"])
    root.set("version", __version__)  # the model's version: the package's, so an importer can tell builds apart
    units_used: set[str] = set()
    outputs: list[int] = []
    initial_unknowns: list[int] = []
    names: dict[int, str] = {}
    inputs: dict[str, int] = {}
    for idx, sv in enumerate(root.find("ModelVariables"), start=1):
        names[idx] = sv.get("name", "")
        if sv.get("causality") == "input":
            inputs[names[idx]] = idx
        desc = sv.get("description", "")
        real = sv.find("Real")
        m = _UNIT_RX.search(desc)
        typed = real if real is not None else sv.find("Integer")
        if typed is not None and schema is not None and sv.get("causality") == "parameter" and sv.get("name") in schema:
            for k, v in _bounds(schema.get(sv.get("name", ""))).items():
                typed.set(k, v)
        if real is not None and m and m.group(1) != "1":
            real.set("unit", m.group(1))
            units_used.add(m.group(1))
        if sv.get("causality") == "output":
            outputs.append(idx)
            if sv.get("initial") in (None, "calculated", "approx"):
                initial_unknowns.append(idx)
    if units_used:
        ud = ET.Element("UnitDefinitions")
        for u in sorted(units_used):
            ue = ET.SubElement(ud, "Unit", name=u)
            base = fmi_base_unit(u)
            if base:
                ET.SubElement(ue, "BaseUnit", base)
        children = list(root)
        pos = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
        root.insert(pos, ud)
    ms = root.find("ModelStructure")
    for child in list(ms):
        ms.remove(child)
    if outputs:
        o = ET.SubElement(ms, "Outputs")
        for i in outputs:
            deps = [
                j
                for out_prefix, in_prefix in feedthrough
                if names[i].startswith(out_prefix)
                for name, j in inputs.items()
                if name.startswith(in_prefix)
            ]
            ET.SubElement(o, "Unknown", index=str(i), dependencies=" ".join(str(j) for j in sorted(deps)))
    if initial_unknowns:
        iu = ET.SubElement(ms, "InitialUnknowns")
        for i in initial_unknowns:
            ET.SubElement(iu, "Unknown", index=str(i))
    ET.indent(root)
    members["modelDescription.xml"] = (
        '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
    ).encode()
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    tmp.replace(fmu)


def validate_fmus(paths: list[Path]) -> dict[str, list[str]]:
    from fmpy.validation import validate_fmu

    return {p.name: list(validate_fmu(str(p))) for p in paths}


# ------------------------------------------------------------------------------------------ systems
def hst_system(thermal_fmu: str, n_stations: int, name: str, parameter_set: str = "hst") -> SystemSpec:
    """The boom system: ``thermal`` and ``structure`` with slope -> thermal, loads -> structure, parameters
    from ``resources/<parameter_set>_thermal.ssv`` and ``..._structure.ssv``."""
    th = ComponentSpec(
        "thermal", f"resources/{thermal_fmu}", parameter_sources=[f"resources/{parameter_set}_thermal.ssv"]
    )
    st = ComponentSpec(
        "structure", "resources/structure.fmu", parameter_sources=[f"resources/{parameter_set}_structure.ssv"]
    )
    conns: list[Connection] = []
    for i in range(1, n_stations + 1):
        for var in ("slope_V", "slope_W"):
            th.connectors.append(Connector(f"{var}[{i}]", "input", "rad"))
            st.connectors.append(Connector(f"{var}[{i}]", "output", "rad"))
            conns.append(Connection("structure", f"{var}[{i}]", "thermal", f"{var}[{i}]"))
    for var, unit in (("N_T", "N"), ("M_T_V", "N.m"), ("M_T_W", "N.m")):
        for i in range(1, n_stations + 1):
            th.connectors.append(Connector(f"{var}[{i}]", "output", unit))
            st.connectors.append(Connector(f"{var}[{i}]", "input", unit))
            conns.append(Connection("thermal", f"{var}[{i}]", "structure", f"{var}[{i}]"))
    for var, unit in (("tip_V", "m"), ("tip_W", "m")):
        st.connectors.append(Connector(var, "output", unit))
    for i in range(1, n_stations + 1):
        for var in ("T_mean", "T_pert"):
            th.connectors.append(Connector(f"{var}[{i}]", "output", "K"))
    return SystemSpec(
        name=name,
        components={"thermal": th, "structure": st},
        connections=conns,
        start_time=0.0,
        stop_time=1000.0,
        step_size=0.1,
        coupling={
            "scheme": "gauss-seidel",
            "iterative": "true",
            "rtol": "1e-8",
            "atol": "1e-14",
            "maxIterations": "50",
            "order": "thermal,structure",
        },
    )


# the HST boom on a spacecraft (issue 13, docs/spacecraft.md): thermal + structure + bus. The connections added to the
# boom system: the root loads to the bus, its attitude to the heating, its accelerations to the clamp.
BUS_CONNECTIONS = (
    ("structure", "root_force_V", "bus", "root_force_V", "N"),
    ("structure", "root_force_W", "bus", "root_force_W", "N"),
    ("structure", "root_moment_V", "bus", "root_moment_V", "N.m"),
    ("structure", "root_moment_W", "bus", "root_moment_W", "N.m"),
    ("bus", "attitude_V", "thermal", "attitude_V", "rad"),
    ("bus", "attitude_W", "thermal", "attitude_W", "rad"),
    ("bus", "attach_acc_V", "structure", "base_acc_V", "m/s2"),
    ("bus", "attach_acc_W", "structure", "base_acc_W", "m/s2"),
    ("bus", "attitude_acc_V", "structure", "base_angular_acc_V", "rad/s2"),
    ("bus", "attitude_acc_W", "structure", "base_angular_acc_W", "rad/s2"),
    ("bus", "attach_vel_V", "structure", "base_vel_V", "m/s"),
    ("bus", "attach_vel_W", "structure", "base_vel_W", "m/s"),
    ("bus", "attitude_rate_V", "structure", "base_angular_rate_V", "rad/s"),
    ("bus", "attitude_rate_W", "structure", "base_angular_rate_W", "rad/s"),
    ("bus", "attitude_V", "structure", "base_angle_V", "rad"),
    ("bus", "attitude_W", "structure", "base_angle_W", "rad"),
)
#: HST's orbit (95.4 min) with its longest eclipse (36 min) and the Earth's penumbra crossing (~8 s in low orbit):
#: the run starts at an eclipse exit (t = 0: the sun comes on at once, the paper's sudden heat flux), the next
#: eclipse begins at orbit_period - 2160 s.
HST_ORBIT = {"orbit_period": 5724.0, "eclipse_start": 5724.0 - 2160.0, "eclipse_end": 5724.0, "penumbra": 8.0}
#: a bus of the HST's size: transverse inertias of the order of the HST's (about 8e4 kg m^2) and a PD attitude
#: controller of 0.2 rad/s bandwidth (a sixth of the boom's first frequency, 1.19 rad/s), damping ratio 0.7:
#: Kp = J w_c^2, Kd = 2 0.7 J w_c. The clamp on the bus's transverse axes (r_attach = 0), the hub-beam problem whose
#: exact solution the free-bus frequencies are checked against; the HST's arrays sit on the 2.1 m radius of its
#: shell: --set bus.r_attach=2.1 (docs/spacecraft.md gives its effect).
HST_BUS = {"J_V": 8.0e4, "J_W": 8.0e4, "r_attach": 0.0, "Kp": 8.0e4 * 0.2**2, "Kd": 2 * 0.7 * 8.0e4 * 0.2}
SPACECRAFT_SYSTEMS = {"hst_spacecraft": "hst"}  # parameter set -> the boom's base set


def spacecraft_system(
    thermal_fmu: str, n_stations: int, name: str, parameter_set: str = "hst_spacecraft"
) -> SystemSpec:
    """The boom system of :func:`hst_system` with the rigid bus ``bus`` (bus.fmu) connected by
    :data:`BUS_CONNECTIONS`; Gauss-Seidel in the order thermal, structure, bus, two orbits by default."""
    system = hst_system(thermal_fmu, n_stations, name, parameter_set)
    bus = ComponentSpec("bus", "resources/bus.fmu", parameter_sources=[f"resources/{parameter_set}_bus.ssv"])
    system.components["bus"] = bus
    for src, src_var, dst, dst_var, unit in BUS_CONNECTIONS:
        system.components[src].connectors.append(Connector(src_var, "output", unit))
        system.components[dst].connectors.append(Connector(dst_var, "input", unit))
        system.connections.append(Connection(src, src_var, dst, dst_var))
    for var, unit in (
        ("root_torque", "N.m"),
        ("root_force_U", "N"),
        ("momentum_V", "N.s"),
        ("momentum_W", "N.s"),
        ("angular_momentum_V", "N.m.s"),
        ("angular_momentum_W", "N.m.s"),
    ):
        system.components["structure"].connectors.append(Connector(var, "output", unit))
    system.stop_time = 2 * HST_ORBIT["orbit_period"]
    system.coupling = {**system.coupling, "order": "thermal,structure,bus"}
    return system


# composite booms of the paper (Fig. 9): parameter set name -> TOML cross section
# graphite-epoxy booms of Ko & Kim, named by their stacking in the paper's convention (ply angles from the contour s
# toward the beam axis; docs/conventions.md): Fig. 9 ([30/-30]s, [45/-45]s), Fig. 16 ([60/-60]s, [45/-45]s), Fig. 14.
# The HST tube with the composite wall and no tip mass: that boom reproduces both kappa values of the paper's Fig. 16
# (0.0532, 0.0964) to 0.1 % at the beta = 0 steady state; with the HST tip mass they would be 6.8x larger
# (docs/paper.md, "The composite booms").
COMPOSITE_STRUCTURE = {"tip_mass": 0.0}
COMPOSITE_SYSTEMS = {
    "gr_ep_30": "examples/sections/gr_ep_tube_30.toml",
    "gr_ep_45": "examples/sections/gr_ep_tube_45.toml",
    "gr_ep_60": "examples/sections/gr_ep_tube_60.toml",
    "gr_ep_0_45_m45_90": "examples/sections/gr_ep_tube_0_45_m45_90.toml",
}


# spinning booms: parameter set -> (base parameter set, spin rate Omega in rad/s, written into both FMUs' sets)
SPINNING_SYSTEMS = {
    "hst_spinning": ("hst", 0.59694),  # Omega = omega_1 / 2 of the HST boom
    "gr_ep_45_spinning": ("gr_ep_45", 1.32),  # Omega ~ omega_1 / 2 of the [45/-45]s boom (2.645 rad/s)
}


# stress case of the coupling algorithms (docs/coupling.md): a physically stronger boom than HST - low conductivity
# (k = 0.5 W/(m K), a polymer-like wall), ten-fold thermal expansion (3e-4 1/K), 20 m long, sun at grazing
# incidence (beta = 89 deg), 5 % damping. At 50 s macro steps plain Gauss-Seidel stalls (~73 passes per step:
# no convergence within the default 50), Aitken needs ~23 and IQN-ILS ~7 (docs/coupling.md).
# Parameter set -> (base, thermal overrides, structure overrides).
VARIANT_SYSTEMS = {
    "strong_coupling": (
        "hst",
        {"beta": math.radians(89.0), "k": 0.5, "alpha_T": 3e-4, "L": 20.0},
        {"L": 20.0, "zeta": 0.05},
    )
}


def ssv_sources(
    root: Path, parameter_set: str = "hst", components: tuple[str, ...] = ("thermal", "structure")
) -> dict[str, Path]:
    return {f"{parameter_set}_{c}.ssv": root / "ssp" / f"{parameter_set}_{c}.ssv" for c in components}


def build_all(
    dist: Path, n_el: int = DEFAULT_ELEMENTS, n_phi: int = DEFAULT_CIRCUMFERENTIAL, log=print
) -> dict[str, Path]:
    """Build the four FMUs (thermal, its uncoupled variant, structure, bus), validate them, and pack the
    systems (the boom systems and the spacecraft, thermal + structure + bus)."""
    if n_el < 1:
        raise BuildError(f"elements = {n_el} is out of range: must be an integer >= 1")
    if n_phi < 8 or n_phi % 4:
        raise BuildError(f"circumferential = {n_phi} is out of range: must be a multiple of 4 and >= 8")
    root = source_root()
    built: dict[str, Path] = {}
    thermal_cfg = {"n_x": n_el, "n_phi": n_phi}
    python_env = native_loader.build_python_environment()
    if not python_env.libpython:
        log(
            "warning: this Python has no shared libpython (built without --enable-shared): the FMUs run in "
            "Python hosts only"
        )
    with tempfile.TemporaryDirectory(prefix="tf_loader_") as tmp:
        loader = compile_loader_or_warn(root, Path(tmp), log)
        structure_cfg: dict[str, int] = {"n_el": n_el}
        kinds = (
            ("thermal", thermal_cfg),
            ("thermal_uncoupled", thermal_cfg),
            ("structure", structure_cfg),
            ("bus", {}),
        )
        for kind, cfg in kinds:
            built[kind] = build_fmu(kind, dist, cfg, root, loader, python_env)
            log(f"built {built[kind]} ({'thermoflutter loader' if loader else 'stock pythonfmu binary'})")
    problems = validate_fmus(list(built.values()))
    bad = {k: v for k, v in problems.items() if v}
    if bad:
        raise BuildError("FMU validation problems: " + "; ".join(f"{k}: {v}" for k, v in bad.items()))
    ssv = ssv_sources(root)
    for ssp_name, thermal_kind in (("hst_coupled", "thermal"), ("hst_uncoupled", "thermal_uncoupled")):
        system = hst_system(built[thermal_kind].name, n_el + 1, ssp_name)
        ssd = system_to_ssd(system)
        (dist / f"{ssp_name}.ssd").write_text(ssd)
        resources = {built[thermal_kind].name: built[thermal_kind], "structure.fmu": built["structure"], **ssv}
        built[ssp_name] = pack_ssp(dist / f"{ssp_name}.ssp", ssd, resources)
        log(f"packed {built[ssp_name]}")
    for pset in [*COMPOSITE_SYSTEMS, *SPINNING_SYSTEMS, *VARIANT_SYSTEMS]:
        ssp_name = f"{pset}_coupled" if pset in COMPOSITE_SYSTEMS else pset
        ssd = system_to_ssd(hst_system(built["thermal"].name, n_el + 1, ssp_name, parameter_set=pset))
        resources = {
            built["thermal"].name: built["thermal"],
            "structure.fmu": built["structure"],
            **ssv_sources(root, pset),
        }
        built[ssp_name] = pack_ssp(dist / f"{ssp_name}.ssp", ssd, resources)
        log(f"packed {built[ssp_name]}")
    for pset in SPACECRAFT_SYSTEMS:
        ssd = system_to_ssd(spacecraft_system(built["thermal"].name, n_el + 1, pset, parameter_set=pset))
        resources = {
            built["thermal"].name: built["thermal"],
            "structure.fmu": built["structure"],
            "bus.fmu": built["bus"],
            **ssv_sources(root, pset, ("thermal", "structure", "bus")),
        }
        built[pset] = pack_ssp(dist / f"{pset}.ssp", ssd, resources)
        log(f"packed {built[pset]}")
    return built


def write_ssp_sources(root: Path) -> list[Path]:
    """(Re)write the committed SSP sources of ``ssp/``: the parameter sets and the system structures of
    the default mesh (the build regenerates the SSDs for the mesh it builds)."""
    thermal, structure = write_default_ssv(root)
    out = [root / "ssp" / "hst_thermal.ssv", root / "ssp" / "hst_structure.ssv"]
    from beam_fe.coefficients import structure_schema
    from thermal_fe import ThermalParams
    from thermoflutter.io.composite import layup_description

    tunits = {p.name: p.unit for p in ThermalParams.schema()}
    sets: dict[str, tuple[dict, dict]] = {"hst": (thermal, structure)}
    described = {"hst": "HST solar-array boom (Ko & Kim Table 2)"}
    sunits = {p.name: p.unit for p in structure_schema()}
    for pset, toml in COMPOSITE_SYSTEMS.items():
        th, st = composite_sets(root / toml, thermal, structure)
        sets[pset] = (th, st)
        described[pset] = f"graphite-epoxy tube {layup_description(root / toml)}; section file {toml}"
        for comp, params, units in (("thermal", th, tunits), ("structure", st, sunits)):
            p = root / "ssp" / f"{pset}_{comp}.ssv"
            p.write_text(params_to_ssv(f"{pset}_{comp}", params, units, described[pset]))
            out.append(p)
    for pset, (base, omega) in SPINNING_SYSTEMS.items():
        th, st = sets[base]
        what = f"{described[base]}, spinning at Omega = {omega:g} rad/s"
        for comp, params, units in (("thermal", th, tunits), ("structure", st, sunits)):
            p = root / "ssp" / f"{pset}_{comp}.ssv"
            p.write_text(params_to_ssv(f"{pset}_{comp}", {**params, "Omega": omega}, units, what))
            out.append(p)
    for pset, (base, th_over, st_over) in VARIANT_SYSTEMS.items():
        th, st = sets[base]
        for comp, params, units in (("thermal", {**th, **th_over}, tunits), ("structure", {**st, **st_over}, sunits)):
            p = root / "ssp" / f"{pset}_{comp}.ssv"
            p.write_text(params_to_ssv(f"{pset}_{comp}", params, units))
            out.append(p)
    from bus_dynamics import BusParams

    bunits = {p.name: p.unit for p in BusParams.schema()}
    for pset, base in SPACECRAFT_SYSTEMS.items():
        th, st = sets[base]
        what = f"{described[base]} on a rigid bus of the HST's size with a PD attitude controller, from an eclipse exit"
        for comp, params, units in (
            ("thermal", {**th, **HST_ORBIT}, tunits),
            ("structure", st, sunits),
            ("bus", HST_BUS, bunits),
        ):
            p = root / "ssp" / f"{pset}_{comp}.ssv"
            p.write_text(params_to_ssv(f"{pset}_{comp}", params, units, what))
            out.append(p)
    for name, fmu in (("hst_coupled", "thermal.fmu"), ("hst_uncoupled", "thermal_uncoupled.fmu")):
        p = root / "ssp" / f"{name}.ssd"
        p.write_text(system_to_ssd(hst_system(fmu, DEFAULT_ELEMENTS + 1, name)))
        out.append(p)
    return out


def composite_sets(toml: Path, thermal_base: dict, structure_base: dict) -> tuple[dict, dict]:
    """(thermal, structural) parameter values of a composite system: the section file's boom on the HST base
    sets, with :data:`COMPOSITE_STRUCTURE` (no tip mass)."""
    from thermoflutter.io.composite import composite_parameter_sets

    return composite_parameter_sets(toml, thermal_base, {**structure_base, **COMPOSITE_STRUCTURE})


def write_default_ssv(root: Path) -> tuple[dict, dict]:
    """(Re)write ``ssp/hst_*.ssv`` from the solvers' declared HST defaults (paper Table 2), as FMI values (the
    sentinel 0 for a parameter that is not given)."""
    from beam_fe import BeamParams
    from fmu_support.fmi_parameters import fmi_value
    from thermal_fe import ThermalParams

    sets = []
    for schema in (ThermalParams.schema(), BeamParams.schema()):
        fmi = schema.fmi_parameters()
        sets.append(({p.name: fmi_value(p, p.default) for p in fmi}, {p.name: p.unit for p in fmi}))
    (tparams, tunits), (bparams, bunits) = sets
    (root / "ssp" / "hst_thermal.ssv").write_text(params_to_ssv("hst_thermal", tparams, tunits))
    (root / "ssp" / "hst_structure.ssv").write_text(params_to_ssv("hst_structure", bparams, bunits))
    return tparams, bparams
