"""The parameter tables of ``docs/parameters.md``, generated from the declarations (``ThermalParams``,
``BeamParams`` and the section coefficients): ``python -m thermoflutter.app.parameter_docs > docs/parameters.md``.
A test checks that the committed page is what this writes."""

from __future__ import annotations

import sys


def render() -> str:
    """The whole page (Markdown)."""
    from beam_fe.coefficients import section_parameters
    from beam_fe.params import BeamParams
    from parameter_schema import ParameterSchema
    from thermal_fe import ThermalParams

    section = ParameterSchema("section", section_parameters())
    parts = [
        "# Parameters\n",
        "Generated from the declarations in `fmus/thermal/thermal_fe/params.py`, `fmus/structure/beam_fe/params.py`"
        " and `fmus/structure/beam_fe/coefficients.py` by `python -m thermoflutter.app.parameter_docs` (a test checks"
        " that this page is current). The same declarations give the FMUs' model descriptions (description,"
        " unit, `min`/`max`), the solvers' validation and the dimension check of `--set`.\n",
        "* Values are SI. `--set` takes a plain SI number or a value with a unit of the same dimension (pint:"
        " `80deg`, `590cm`, `0.235mm`, `300rpm`, `20degC`); a unit of another dimension is an error.\n"
        "* *Not given* (an optional parameter): the solver's NaN or None; in the FMUs and the SSP parameter sets"
        " it is written as 0.\n"
        "* *Build time*: fixed when the FMU is built (`thermoflutter build --elements/--circumferential`),"
        " visible as a constant; *set by the FMU*: the variant of the FMU decides it.\n",
        "## Thermal FMU (`thermal.fmu`, `thermal_uncoupled.fmu`): `thermal_fe.ThermalParams`\n",
        ThermalParams.schema().markdown_table(),
        "## Structural FMU (`structure.fmu`): `beam_fe.BeamParams`\n",
        BeamParams.schema().markdown_table(),
        "## Structural FMU: a given cross-section (`beam_fe.coefficients`)\n",
        "With `section_given` true the section is given by the stiffness entries `a[i,j]` (i <= j, over the"
        " generalized strains extension, bending_V, bending_W, shear_V, shear_W, warping, twist) and the inertia"
        " terms, as `thermoflutter section` computes them (docs/sections.md).\n",
        section.markdown_table(),
    ]
    return "\n".join(parts)


if __name__ == "__main__":
    sys.stdout.write(render())
