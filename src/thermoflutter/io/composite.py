"""Composite booms as SSP parameter sets: one TOML cross section (beam_fe.thinwall) drives both FMUs.

The section is computed here, outside the FMUs, and reaches them as parameters (the design rule:
neither FMU needs the other's code):

* structural FMU: ``section_given = true`` and the 28 stiffness entries ``a[i,j]`` and five inertia terms of
  the Librescu–Song section (``beam_fe.coefficients``);
* thermal FMU: the wall of the tube: mid-line radius R, thickness h, density rho = m0/h, specific heat c,
  axial and circumferential conductivities k_x, k_s from the ply angles, and the reduced axial thermal force
  per unit contour length and kelvin n_T that turns the wall temperature into N_T, M_T_V, M_T_W.

Everything else (surface properties, sun, length, tip mass, damping) comes from the base (HST) sets.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from thermoflutter.io.sections import SectionFileError, load_section


def layup_description(toml: str | Path) -> str:
    """The stacking of a section file with its ply-angle convention spelled out, for the parameter sets' and the
    outputs' descriptions, e.g. ``[60/-60]s, ply angles from the contour s toward the beam axis (Librescu-Song,
    90 deg = axial fibres)``."""
    import tomllib

    lam = tomllib.loads(Path(toml).read_text()).get("laminate", {})
    stacking = lam.get("stacking", "?")
    if lam.get("angle_from", "s") == "axis":
        return f"{stacking}, ply angles from the beam axis (0 deg = axial fibres)"
    return f"{stacking}, ply angles from the contour s toward the beam axis (Librescu-Song, 90 deg = axial fibres)"


def composite_parameter_sets(
    toml: str | Path, thermal_base: dict[str, Any], structure_base: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(thermal parameters, structural parameters) of a circular composite boom described by ``toml``."""
    from beam_fe.coefficients import parameters_from_section
    from beam_fe.thinwall import CircularSection

    section, _options = load_section(toml)
    if not isinstance(section, CircularSection):
        raise SectionFileError(
            f"{toml}: the thermal FE model is a circular tube; a {type(section).__name__} "
            "can be analysed (thermoflutter section/modes) but not heated"
        )
    if section.layup != "CUS":
        raise SectionFileError(
            f"{toml}: a CAS tube has different walls above and below; the thermal model "
            "needs one wall laminate (use a CUS layup)"
        )
    lam = section.laminate
    from thermoflutter.io.sections import section_stiffness

    props, a, _options = section_stiffness(toml)
    k_s, k_x = lam.conductivity()
    n_T, m_T = lam.reduced_thermal()
    h = lam.thickness
    c_rho = lam.c_rho()
    thermal = dict(thermal_base)
    thermal.update(R=section.R, h=h, rho=lam.m0 / h, c=c_rho / lam.m0, k=k_s, k_x=k_x, k_s=k_s, n_T=n_T)
    structure = dict(structure_base)
    structure.update(R=section.R, h=h, section_given=True)
    structure.update(
        parameters_from_section(
            a,
            props.mass_per_length,
            props.rotary_inertia_V,
            props.rotary_inertia_W,
            props.polar_inertia,
            props.warping_inertia,
        )
    )
    if abs(m_T) > 1e-9 * abs(n_T) * h:
        raise SectionFileError(
            f"{toml}: the laminate has a thermal moment resultant m_T = {m_T:g} N/K "
            "(unsymmetric stack); the thermal interface carries only n_T"
        )
    n_sT = float(lam.reduced_thermal_all()[1])
    if abs(n_sT) > 1e-9 * abs(n_T):
        raise SectionFileError(
            f"{toml}: the laminate has a thermal shear resultant n_sT = {n_sT:g} N/(m K) (unbalanced stack, e.g. "
            "[30]4): heating would twist and shear the tube, and the thermal interface carries only n_T; use a "
            "balanced stack such as [30/-30]s"
        )
    return thermal, structure
