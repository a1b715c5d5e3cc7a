"""Cross-section coefficients as flat named parameters (FMI parameters of the structural FMU, SSP ``.ssv``).

A composite section is computed outside the FMU (``beam_fe.thinwall`` from a TOML file by
``thermoflutter``) and reaches the FMU as the 28 independent entries ``a[i,j]`` (i <= j, 1-based over
:data:`~beam_fe.section.STRAIN_NAMES_7`) of the symmetric stiffness matrix plus five inertia terms; the
Boolean ``section_given`` selects them instead of the isotropic tube (E, nu, rho, R, h). Units: with the
length dimensions L = (0, 1, 1, 0, 0, 2, 1) of the generalized strains (extension, bending_V, bending_W,
shear_V, shear_W, warping = -phi'', twist = phi'), ``a[i,j]`` is in N m^(L_i + L_j).
"""

from __future__ import annotations

import math

import numpy as np

from parameter_schema import Parameter, ParameterSchema

from .params import BeamParams
from .section import CrossSection

_LENGTH_DIM = (0, 1, 1, 0, 0, 2, 1)
MASS_TERMS: dict[str, tuple[str, str]] = {
    "mass_per_length": ("kg/m", "mass per unit length of the given section"),
    "rotary_inertia_V": ("kg.m", "rotary inertia per length of the rotation psi_V of the given section"),
    "rotary_inertia_W": ("kg.m", "rotary inertia per length of the rotation psi_W of the given section"),
    "polar_inertia": ("kg.m", "polar mass moment per length of the given section"),
    "warping_inertia": ("kg.m3", "warping inertia per length of the given section"),
}


def _unit(i: int, j: int) -> str:
    e = _LENGTH_DIM[i] + _LENGTH_DIM[j]
    return "N" if e == 0 else ("N.m" if e == 1 else f"N.m{e}")


def coefficient_names() -> dict[str, tuple[str, str]]:
    """name -> (unit, description) of the 28 stiffness entries and the 5 inertia terms."""
    from .section import STRAIN_NAMES_7

    out: dict[str, tuple[str, str]] = {}
    for i in range(7):
        for j in range(i, 7):
            out[f"a[{i + 1},{j + 1}]"] = (
                _unit(i, j),
                f"section stiffness a_{i + 1}{j + 1} ({STRAIN_NAMES_7[i]} x {STRAIN_NAMES_7[j]}) of the given section",
            )
    out.update(MASS_TERMS)
    return out


SECTION_GIVEN = Parameter(
    "section_given",
    bool,
    False,
    "1",
    "true: the section is given by a[i,j] and the inertia terms (a composite section "
    "computed by thermoflutter); false: isotropic tube from E, nu, rho, R, h",
)


def section_parameters() -> tuple[Parameter, ...]:
    """The declarations of ``section_given``, the 28 ``a[i,j]`` (finite) and the 5 inertia terms (>= 0; the
    mass per length must be > 0 when the section is given, checked by :func:`section_from_parameters`)."""
    out = [SECTION_GIVEN]
    for name, (unit, desc) in coefficient_names().items():
        out.append(Parameter(name, float, 0.0, unit, desc, minimum=0.0 if name in MASS_TERMS else None))
    return tuple(out)


def structure_schema() -> ParameterSchema:
    """Every parameter of the structural model: :class:`BeamParams` and the section parameters."""
    return BeamParams.schema().extended("structure", section_parameters())


def section_from_parameters(values: dict[str, float]) -> CrossSection:
    """The CrossSection described by the flat parameters (names of :func:`coefficient_names`)."""
    a = np.zeros((7, 7))
    for i in range(7):
        for j in range(i, 7):
            v = float(values[f"a[{i + 1},{j + 1}]"])
            if not math.isfinite(v):
                raise ValueError(f"a[{i + 1},{j + 1}] = {v!r} must be finite")
            a[i, j] = a[j, i] = v
    mass = {k: float(values[k]) for k in MASS_TERMS}
    for k, v in mass.items():
        if not (math.isfinite(v) and v >= 0.0):
            raise ValueError(f"{k} = {v!r} {MASS_TERMS[k][0]} is out of range: must be finite and >= 0")
    if mass["mass_per_length"] <= 0.0:
        raise ValueError(f"mass_per_length = {mass['mass_per_length']!r} kg/m is out of range: must be > 0")
    return CrossSection(
        a,
        mass["mass_per_length"],
        mass["rotary_inertia_V"],
        mass["rotary_inertia_W"],
        mass["polar_inertia"],
        info={"given": True},
        warping_inertia=mass["warping_inertia"],
    )


def parameters_from_section(
    stiffness: np.ndarray,
    mass_per_length: float,
    rotary_inertia_V: float,
    rotary_inertia_W: float,
    polar_inertia: float,
    warping_inertia: float,
) -> dict[str, float]:
    """Inverse of :func:`section_from_parameters` (symmetrizes the stiffness)."""
    a = 0.5 * (np.asarray(stiffness, dtype=float) + np.asarray(stiffness, dtype=float).T)
    out = {f"a[{i + 1},{j + 1}]": float(a[i, j]) for i in range(7) for j in range(i, 7)}
    out.update(
        mass_per_length=float(mass_per_length),
        rotary_inertia_V=float(rotary_inertia_V),
        rotary_inertia_W=float(rotary_inertia_W),
        polar_inertia=float(polar_inertia),
        warping_inertia=float(warping_inertia),
    )
    return out


def default_parameters() -> dict[str, float]:
    """Start values: all zero (only used when ``section_given`` is true, and then they must be set)."""
    return {name: 0.0 for name in coefficient_names()}
