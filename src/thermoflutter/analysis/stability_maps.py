"""Stability maps of Ko & Kim Figs. 10, 11, 13-16: the eq. (15) boundaries in the (kappa, eta) plane with
boom configurations computed from the FE models, and the spinning two-mode boundaries in the (mu, eta)
plane (eq. (16); inertial-frame LTI form of the Floquet problem, material damping in the rotating frame,
KK flux-magnitude feedback).

Which configurations the paper marked is not fully legible from its text; the maps here state exactly what
is plotted: the HST boom (Table 2) at beta = 80 deg, the same isotropic tube at other lengths (Fig. 11), the
graphite-epoxy tube (docs/sections.md) at other lengths (Fig. 13) and for several stacking sequences
(Fig. 14), each with its kappa = 1/(omega_1 tau) and eta from `one_mode_stability`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from thermoflutter.analysis.stability import eta_critical, one_mode_stability, spinning_growth_rate

ZETAS_NONSPINNING = (1e-2, 1e-3, 1e-4)
ZETAS_SPINNING = (2e-3, 1e-3, 5e-4)
BETA = math.radians(80.0)
LAYUPS = {
    "[30/-30]s": "gr_ep_tube_30.toml",
    "[45/-45]s": "gr_ep_tube_45.toml",
    "[60/-60]s": "gr_ep_tube_60.toml",
    "[0/45/-45/90]s": "gr_ep_tube_qi.toml",
}


def boundary_curves(zetas=ZETAS_NONSPINNING, kappa=None) -> dict:
    kappa = np.logspace(-3, 2, 400) if kappa is None else np.asarray(kappa)
    return {"kappa": kappa.tolist(), "eta_critical": {f"{z:g}": eta_critical(kappa, z).tolist() for z in zetas}}


def _hst_point(L: float | None = None) -> dict:
    from beam_fe import BeamParams
    from thermal_fe import ThermalParams

    th, bm = ThermalParams(beta=BETA), BeamParams()
    if L is not None:
        th, bm = dataclasses.replace(th, L=L), dataclasses.replace(bm, L=L)
    r = one_mode_stability(th, bm)
    return {"label": f"isotropic L = {th.L:g} m", "L_m": th.L, "kappa": r.kappa, "eta": r.eta}


def _composite_point(toml: Path, L: float | None = None, label: str = "") -> dict:
    from thermoflutter.app.build import source_root
    from thermoflutter.io.composite import composite_parameter_sets
    from thermoflutter.io.ssp import read_ssv
    from thermoflutter.io.system import beam_params_from, beam_section_from, thermal_params_from

    root = source_root()
    base_t = read_ssv((root / "ssp" / "hst_thermal.ssv").read_bytes())
    base_s = read_ssv((root / "ssp" / "hst_structure.ssv").read_bytes())
    th, st = composite_parameter_sets(toml, base_t, base_s)
    length = {} if L is None else {"L": L}
    bp = beam_params_from(st, **length)
    r = one_mode_stability(thermal_params_from(th, beta=BETA, **length), bp, beam_section_from(st))
    return {"label": label or f"L = {bp.L:g} m", "L_m": bp.L, "kappa": r.kappa, "eta": r.eta}


def figure_data(figure: int) -> dict:
    """The data of one figure (boundaries and configuration points)."""
    from thermoflutter.app.build import source_root

    sections = source_root() / "examples" / "sections"
    if figure == 10:
        return {**boundary_curves(), "points": [_hst_point()]}
    if figure == 11:
        return {**boundary_curves(), "points": [_hst_point(L) for L in (2.0, 4.0, 5.91, 8.0, 12.0)]}
    if figure == 13:
        return {
            **boundary_curves(),
            "points": [_composite_point(sections / LAYUPS["[45/-45]s"], L) for L in (2.0, 4.0, 5.91, 8.0)],
        }
    if figure == 14:
        return {
            **boundary_curves(),
            "points": [_composite_point(sections / f, label=name) for name, f in LAYUPS.items()],
        }
    if figure in (15, 16):
        kappas = (
            {"HST kappa = 0.0353": 0.0353}
            if figure == 15
            else {"[60/-60]s kappa = 0.0532": 0.0532, "[45/-45]s kappa = 0.0964": 0.0964}
        )
        zetas = ZETAS_SPINNING if figure == 15 else (1e-3,)
        mu = np.linspace(0.05, 1.5, 59)
        curves = {}
        for name, kappa in kappas.items():
            for z in zetas:
                curves[f"{name}, zeta = {z:g}"] = {
                    "eta_plus": [spinning_boundary(kappa, z, m, +1) for m in mu],
                    "eta_minus": [spinning_boundary(kappa, z, m, -1) for m in mu],
                }
        return {"mu": mu.tolist(), "curves": curves, "model": "KK feedback, damping in the rotating frame"}
    raise ValueError(f"figure = {figure!r}: one of 10, 11, 13, 14, 15, 16")


def spinning_boundary(kappa: float, zeta: float, mu: float, sign: int, eta_max: float = 2.0) -> float:
    """The eta (of the given sign) at which the spinning two-mode system turns unstable (bisection); 0 where
    it is unstable for every eta of that sign (beyond mu = 1 with rotating damping: the whirl instability)."""
    f = lambda e: spinning_growth_rate(kappa, e, zeta, mu, "KK", "rotating")  # noqa: E731
    lo, hi = 1e-9 * sign, eta_max * sign
    if f(lo) > 0:
        return 0.0
    if f(hi) <= 0:
        return math.inf * sign
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if f(mid) > 0 else (mid, hi)
    return 0.5 * (lo + hi)


def plot_figure(figure: int, data: dict, out: Path) -> Path:
    from thermoflutter.app.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.8))
    if figure in (10, 11, 13, 14):
        k = np.array(data["kappa"])
        for z, ec in data["eta_critical"].items():
            ax.loglog(k, ec, lw=1.2, label=f"boundary, zeta = {z}")
        for p in data["points"]:
            if p["eta"] > 0:
                ax.loglog([p["kappa"]], [p["eta"]], "o", label=p["label"])
            else:  # the heating change reinforces the deflection: stable unless eta < -1 (static divergence)
                ax.loglog([p["kappa"]], [abs(p["eta"])], "x", label=f"{p['label']} (|eta|, eta < 0)")
        ax.set_xlabel("kappa = 1 / (omega_1 tau)")
        ax.set_ylabel("eta = alpha_T Theta* (B/R) sin beta")
        ax.set_title(f"Eq. (15) boundaries (cf. Ko & Kim Fig. {figure}): stable below a curve", fontsize=10)
    else:
        mu = np.array(data["mu"])
        for name, c in data["curves"].items():
            (line,) = ax.plot(mu, c["eta_plus"], lw=1.2, label=name)
            ax.plot(mu, c["eta_minus"], lw=1.2, color=line.get_color(), ls="--")
        ax.set_yscale("symlog", linthresh=1e-4)
        ax.set_xlabel("mu = Omega / omega_1")
        ax.set_ylabel("eta at the stability boundary (solid +, dashed -)")
        ax.set_title(f"Spinning beam, eq. (16) (cf. Ko & Kim Fig. {figure})\n{data['model']}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return save_figure(fig, out)
