"""The booms of the paper's figures as solver parameters, read from the parameter sets the ``dist/`` systems are
made of: the HST boom (paper Table 2; ``ssp/hst_*.ssv``) and the graphite-epoxy tubes (``ssp/gr_ep_*_*.ssv``,
computed from ``examples/sections/gr_ep_tube_*.toml``: the stacking in the paper's convention, ply angles from
the contour s; the HST tube without its tip mass, docs/paper.md).

Nothing here is typed in from the paper's figures: every kappa, eta and critical damping the figures show is
computed by :func:`stability` from these parameters (``one_mode_stability``: omega_1 from the beam FE, tau and
Theta* from the wall data linearized at the steady mean temperature of the thermal FE model).
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from typing import Any

#: the layups of Figs. 9, 13, 14 and 16, paper's names -> parameter sets (ssp/, thermoflutter.app.build)
LAYUPS = {
    "[30/-30]s": "gr_ep_30",
    "[45/-45]s": "gr_ep_45",
    "[60/-60]s": "gr_ep_60",
    "[0/45/-45/90]s": "gr_ep_0_45_m45_90",
}
ISOTROPIC = "isotropic"  # the HST boom's steel tube (Table 2)


@cache
def parameter_sets(name: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """(thermal, structural) FMI parameter values of the committed set ``ssp/<name>_*.ssv``."""
    from thermoflutter.app.build import source_root
    from thermoflutter.io.ssp import read_ssv

    root = source_root() / "ssp"
    return (
        read_ssv((root / f"{name}_thermal.ssv").read_bytes()),
        read_ssv((root / f"{name}_structure.ssv").read_bytes()),
    )


def boom(layup: str = ISOTROPIC, **changes: float) -> tuple[Any, Any, Any]:
    """(ThermalParams, BeamParams, section or None) of a boom; ``changes`` (``L``, ``beta`` in rad, ``zeta``,
    ``tip_mass``) go to whichever solver declares them (L to both)."""
    from thermoflutter.io.system import beam_params_from, beam_section_from, thermal_params_from

    if layup != ISOTROPIC and layup not in LAYUPS:
        raise ValueError(f"layup = {layup!r}: one of {ISOTROPIC}, {', '.join(LAYUPS)}")
    th, st = parameter_sets("hst" if layup == ISOTROPIC else LAYUPS[layup])
    thermal = thermal_params_from(th)
    beam = beam_params_from(st)
    t_fields = {f.name for f in dataclasses.fields(thermal)}
    b_fields = {f.name for f in dataclasses.fields(beam)}
    unknown = set(changes) - t_fields - b_fields
    if unknown:
        raise ValueError(f"unknown boom parameter(s) {sorted(unknown)}")
    thermal = dataclasses.replace(thermal, **{k: v for k, v in changes.items() if k in t_fields})
    beam = dataclasses.replace(beam, **{k: v for k, v in changes.items() if k in b_fields})
    section = None if layup == ISOTROPIC else beam_section_from(st)
    return thermal, beam, section


def stability(layup: str = ISOTROPIC, beta_deg: float = 80.0, **changes: float) -> dict[str, Any]:
    """The eq. (15) criterion of a boom (``OneModeStability.as_dict()``) with its layup, length and beta."""
    from thermoflutter.analysis.stability import one_mode_stability

    thermal, beam, section = boom(layup, beta=math.radians(beta_deg), **changes)
    d = one_mode_stability(thermal, beam, section).as_dict()
    return {"layup": layup, "L_m": thermal.L, "beta_deg": beta_deg, "tip_mass_kg": beam.tip_mass, **d}
