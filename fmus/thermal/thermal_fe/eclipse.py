"""Eclipses: the fraction of the solar flux that reaches the boom at time t (the paper's "sudden solar heat
flux", repeated every orbit).

The flux is reduced for ``eclipse_start <= t mod orbit_period < eclipse_end`` (``orbit_period = 0``: one
eclipse, no repeat). At each transition it ramps linearly over ``penumbra`` seconds inside that window: from 1 at
``eclipse_start`` to 0 at ``eclipse_start + penumbra`` (entry), from 0 at ``eclipse_end - penumbra`` to 1 at
``eclipse_end`` (exit); ``penumbra = 0``: the sun switches off and on. ``eclipse_end = eclipse_start`` (the
default, both 0): no eclipse. :meth:`thermal_fe.ThermalParams.validate` checks that the window fits the orbit and
the two ramps fit the window.

The thermal solver samples the fraction at its time levels, like the rest of the flux: the theta-method weights
F(t_n) and F(t_n+1), so a transition is resolved to the step; with ``penumbra = 0`` a step that straddles a
transition averages it (Crank-Nicolson), while a penumbra of a few steps keeps the method's second order.
"""

from __future__ import annotations


def sun_fraction(t: float, eclipse_start: float, eclipse_end: float, orbit_period: float, penumbra: float) -> float:
    """The fraction of the solar flux at time ``t`` [s], in [0, 1] (module docstring)."""
    if eclipse_end <= eclipse_start:
        return 1.0
    tau = t % orbit_period if orbit_period > 0.0 else t
    if tau < eclipse_start or tau >= eclipse_end:
        return 1.0
    if penumbra > 0.0:
        if tau < eclipse_start + penumbra:
            return 1.0 - (tau - eclipse_start) / penumbra
        if tau > eclipse_end - penumbra:
            return (tau - (eclipse_end - penumbra)) / penumbra
    return 0.0
