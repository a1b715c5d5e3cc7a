"""Cross sections described in TOML files (``thermoflutter section FILE.toml``).

Format (every key documented in docs/sections.md; examples in examples/sections/)::

    [section]
    shape = "box"              # "box" or "circle"
    width = 0.953              # box: mid-line (or outer) size along Y (lateral direction)
    height = 0.530             # box: size along Z (transverse direction)
    radius = 0.0109            # circle: mid-line radius
    dimensions = "outer"       # "midline" (default) or "outer" (the wall thickness is removed)
    length_unit = "in"         # "m" (default), "mm", "in"
    layup = "CUS"              # "CUS" (default) or "CAS" (one laminate for every wall)
    include_A44 = true         # Librescu's transverse-shear term of the wall (default true)

    [materials.gr_ep]          # one table per material
    stress_unit = "Msi"        # "Pa" (default), "MPa", "GPa", "psi", "Msi"
    density_unit = "lb.s2/in4" # "kg/m3" (default) or "lb.s2/in4"
    E1 = 20.59                 # and E2, G12, nu12, rho; optional E3, G13, G23, nu23,
    ...                        # alpha1, alpha2 (1/K), k1, k2 (W/(m K)), c (J/(kg K))

    [laminate]                 # the wall laminate of every wall ...
    material = "gr_ep"
    stacking = "[15]6"         # outermost ply first; s = symmetric, a digit = repeat
    ply_thickness = 0.005      # in length_unit
    angle_from = "s"           # "s" (Librescu: from the contour toward the axis) or "axis"

    [walls.top]                # ... or one laminate per box wall: top, bottom, left, right
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
STRESS = {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9, "psi": 6894.757293168, "Msi": 6894.757293168e6}
DENSITY = {"kg/m3": 1.0, "lb.s2/in4": 4.4482216152605 / 0.0254**4}
MATERIAL_KEYS = {"E1", "E2", "E3", "G12", "G13", "G23", "nu12", "nu23", "rho", "alpha1", "alpha2", "k1", "k2", "c"}
STRESS_KEYS = {"E1", "E2", "E3", "G12", "G13", "G23"}


class SectionFileError(ValueError):
    """A section file that cannot be read; the message names the file, the key and what was expected."""


def _get(table: dict, key: str, where: str, kind: type | tuple = (int, float), default: Any = ...) -> Any:
    if key not in table:
        if default is ...:
            raise SectionFileError(f"{where}: missing key {key!r}")
        return default
    value = table[key]
    if kind in ((int, float), float) and isinstance(value, bool):
        raise SectionFileError(f"{where}: {key} = {value!r} must be a number")
    if not isinstance(value, kind):
        raise SectionFileError(f"{where}: {key} = {value!r} has the wrong type")
    if isinstance(value, float) and not math.isfinite(value):
        raise SectionFileError(f"{where}: {key} = {value!r} must be finite")
    return value


def _choice(table: dict, key: str, where: str, choices: dict | tuple, default: str) -> str:
    value = _get(table, key, where, str, default)
    if value not in choices:
        raise SectionFileError(f"{where}: {key} = {value!r} is not one of {', '.join(choices)}")
    return value


def load_section(path: str | Path):
    """Read a TOML section file and return the beam_fe.thinwall section object."""
    from beam_fe.laminate import Laminate, LaminateError, Material, parse_stacking
    from beam_fe.thinwall import BoxSection, CircularSection

    path = Path(path)
    if not path.exists():
        raise SectionFileError(f"section file {str(path)!r} does not exist")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SectionFileError(f"{path}: not valid TOML: {exc}") from None
    sec = doc.get("section")
    if not isinstance(sec, dict):
        raise SectionFileError(f"{path}: missing [section] table")
    where = f"{path.name} [section]"
    lu = LENGTH[_choice(sec, "length_unit", where, LENGTH, "m")]
    shape = _choice(sec, "shape", where, ("box", "circle"), "box")
    materials: dict[str, Any] = {}
    for name, m in (doc.get("materials") or {}).items():
        mw = f"{path.name} [materials.{name}]"
        su = STRESS[_choice(m, "stress_unit", mw, STRESS, "Pa")]
        du = DENSITY[_choice(m, "density_unit", mw, DENSITY, "kg/m3")]
        unknown = set(m) - MATERIAL_KEYS - {"stress_unit", "density_unit"}
        if unknown:
            raise SectionFileError(f"{mw}: unknown key(s) {', '.join(sorted(unknown))}")
        vals = {k: float(_get(m, k, mw)) for k in MATERIAL_KEYS if k in m}
        for k in ("E1", "E2", "G12", "nu12", "rho"):
            if k not in vals:
                raise SectionFileError(f"{mw}: missing key {k!r}")
        for k in STRESS_KEYS & set(vals):
            vals[k] *= su
        vals["rho"] *= du
        try:
            mat = Material(name=name, **vals)
            mat.validate()
        except LaminateError as exc:
            raise SectionFileError(f"{mw}: {exc}") from None
        materials[name] = mat

    def laminate(table: dict, lw: str) -> Any:
        mname = _get(table, "material", lw, str)
        if mname not in materials:
            raise SectionFileError(f"{lw}: material {mname!r} is not defined (materials: {', '.join(materials)})")
        stacking = _get(table, "stacking", lw, str)
        t = float(_get(table, "ply_thickness", lw)) * lu
        angle_from = _choice(table, "angle_from", lw, ("s", "axis"), "s")
        try:
            return Laminate(parse_stacking(stacking, materials[mname], t, angle_from=angle_from))
        except LaminateError as exc:
            raise SectionFileError(f"{lw}: {exc}") from None

    walls_doc = doc.get("walls")
    include_A44 = bool(_get(sec, "include_A44", where, bool, True))
    shear_model = _choice(sec, "shear_model", where, ("librescu", "shear-flow"), "librescu")
    options = {"include_A44": include_A44, "shear_model": shear_model}
    layup = _choice(sec, "layup", where, ("CUS", "CAS"), "CUS")
    try:
        if shape == "circle":
            R = float(_get(sec, "radius", where)) * lu
            lam = laminate(doc.get("laminate") or {}, f"{path.name} [laminate]")
            if _choice(sec, "dimensions", where, ("midline", "outer"), "midline") == "outer":
                R -= 0.5 * lam.thickness
            return CircularSection(R, lam, layup=layup), options
        width = float(_get(sec, "width", where)) * lu
        height = float(_get(sec, "height", where)) * lu
        dims = _choice(sec, "dimensions", where, ("midline", "outer"), "midline")
        if walls_doc:
            walls = {k: laminate(v, f"{path.name} [walls.{k}]") for k, v in walls_doc.items()}
            missing = {"top", "bottom", "left", "right"} - set(walls)
            if missing:
                raise SectionFileError(f"{path.name} [walls]: missing wall(s) {', '.join(sorted(missing))}")
            return BoxSection(width, height, walls=walls, dimensions=dims), options
        lam = laminate(doc.get("laminate") or {}, f"{path.name} [laminate]")
        return BoxSection(width, height, laminate=lam, layup=layup, dimensions=dims), options
    except (ValueError, LaminateError) as exc:
        if isinstance(exc, SectionFileError):
            raise
        raise SectionFileError(f"{path.name}: {exc}") from None


def section_stiffness(path: str | Path):
    """Section properties of a TOML file and the 7x7 stiffness of its ``shear_model``."""
    from beam_fe.thinwall import section_properties

    section, options = load_section(path)
    props = section_properties(section, include_A44=options["include_A44"])
    a = props.a
    if options["shear_model"] == "shear-flow":
        from beam_fe.shearflow import ShearFlowError, timoshenko_7x7

        try:
            a = timoshenko_7x7(section, include_warping_from=props)
        except ShearFlowError as exc:
            raise SectionFileError(f"{path}: shear_model = 'shear-flow': {exc}") from None
    return props, a, options


def section_summary(path: str | Path) -> dict[str, Any]:
    """The stiffness and mass coefficients of a TOML section, as printed by ``thermoflutter section``."""
    import numpy as np

    props, a_raw, options = section_stiffness(path)
    a = np.array(a_raw, dtype=float)
    scale = np.sqrt(np.abs(np.outer(np.diag(a), np.diag(a))))
    a[np.abs(a) < 1e-12 * scale] = 0.0  # contour-integration round-off of couplings that vanish exactly
    a = [[float(x) for x in row] for row in a]
    return {
        "file": str(path),
        "dofs": list(props.strain_names),
        "a": a,
        "shear_model": options["shear_model"],
        "EA": a[0][0],
        "GJ": a[6][6],
        "EI_lateral": a[1][1],
        "EI_transverse": a[2][2],
        "extension_twist": a[0][6],
        "GA_lateral": a[3][3],
        "GA_transverse": a[4][4],
        "mass_per_length": float(props.mass_per_length),
        "rotary_inertia_V": float(props.rotary_inertia_V),
        "rotary_inertia_W": float(props.rotary_inertia_W),
        "polar_inertia": float(props.polar_inertia),
        "warping_inertia": float(props.warping_inertia),
        "units": {
            "EA": "N",
            "GJ": "N.m2",
            "EI_lateral": "N.m2",
            "EI_transverse": "N.m2",
            "extension_twist": "N.m",
            "GA_lateral": "N",
            "GA_transverse": "N",
            "mass_per_length": "kg/m",
            "rotary_inertia_V": "kg.m",
            "rotary_inertia_W": "kg.m",
            "polar_inertia": "kg.m",
            "warping_inertia": "kg.m3",
            "a": "SI, conjugate to the generalized strains in dofs (1/m, 1, 1/m^2)",
        },
    }


def cross_section_from_file(path: str | Path):
    """The beam_fe CrossSection of a TOML section file (stiffness and inertia per length)."""
    from beam_fe import CrossSection

    p, a, _options = section_stiffness(path)
    return CrossSection(
        a,
        p.mass_per_length,
        p.rotary_inertia_V,
        p.rotary_inertia_W,
        p.polar_inertia,
        info={"file": str(path)},
        warping_inertia=p.warping_inertia,
    )
