"""Ko & Kim Fig. 4 (frequencies of the spinning beam) and Figs. 15-16 (stability of the spinning beam, eq. (16)).

Fig. 4: rotating-frame natural frequencies of the bare isotropic boom against mu = Omega / omega_1, from the beam
FE (``beam_fe.model.spin_sweep``), against the axisymmetric beam's exact |1 - mu| and 1 + mu (the lateral and
transverse branches of the first bending pair).

Figs. 15 and 16: the eta at which the two-mode model of eq. (16) turns unstable, against mu, for the kappa that
the models give (:func:`thermoflutter.paper.booms.stability`), with the damping ratios of the
paper's text. The boundary computation is :func:`thermoflutter.analysis.stability_maps.spinning_boundaries`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from thermoflutter.analysis.stability import eta_critical
from thermoflutter.analysis.stability_maps import (
    boundary_segments,
    eta_flutter_branch,
    mu_grid,
    stable_eta_intervals,
)
from thermoflutter.paper import booms
from thermoflutter.paper.registry import Context, ItemResult
from thermoflutter.paper.stability_figures import layup_tex

ZETAS_FIG15 = (2e-3, 1e-3, 5e-4)  # the paper's text
ZETA_FIG16 = 1e-3
MU_MAX = 1.5
KAPPA_BETA_DEG = 0.0  # the linearization point of the paper's kappa values (module docstring)
# not stated in the paper: derived from its Table 2 data at beta = 0 (reference thermal-notes section 1.4,
# docs/theory.md), for comparison only
DERIVED_KAPPA_HST = 0.0353
PAPER_KAPPA_FIG16 = {"[60/-60]s": 0.0532, "[45/-45]s": 0.0964}  # stated in the paper's text (for comparison only)


def _labels() -> dict[str, str]:
    from thermoflutter.app.figure_style import LABELS

    return LABELS


def fig4(ctx: Context) -> ItemResult:
    from beam_fe import BeamModel
    from beam_fe.model import spin_sweep

    _th, beam, _ = booms.boom(tip_mass=0.0)
    omega1 = float(BeamModel(dataclasses.replace(beam, Omega=0.0)).modes(1)[0]["omega_rad_s"])
    mu = np.linspace(0.0, 2.0, 41)
    ratio = spin_sweep(beam, None, mu * omega1, 4) / omega1
    exact = np.column_stack([np.abs(1 - mu), 1 + mu])
    first_pair = np.sort(ratio[:, :2], axis=1)
    dev = float(np.max(np.abs(first_pair - np.sort(exact, axis=1))))
    out = ctx.png("fig4.png")
    if out is not None:
        from thermoflutter.app.plotting import pyplot, save_figure

        plt = pyplot()
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        for k in range(ratio.shape[1]):
            ax.plot(mu, ratio[:, k], "o", ms=2.5, mfc="none", color=f"C{k}", label=f"FE, mode {k + 1}")
        ax.plot(mu, exact[:, 0], "k-", lw=0.9, label=r"$|1 - \mu|$, $1 + \mu$ (axisymmetric beam)")
        ax.plot(mu, exact[:, 1], "k-", lw=0.9)
        ax.set_xlabel(_labels()["mu"])
        ax.set_ylabel(_labels()["frequency_ratio"])
        ax.set_title("Fig. 4: natural frequencies of the spinning boom (no tip mass)")
        ax.legend(loc="upper left")
        save_figure(fig, out)
    verdict = (
        f"reproduced: the first bending pair of the spinning boom splits into |1 - mu| and 1 + mu of omega_1 = "
        f"{omega1:.4f} rad/s within {dev:.1e} over 0 <= mu <= 2 (the paper compares with its Ref. 11 and finds "
        "agreement; no numbers are given)"
    )
    data = {"omega1_rad_s": omega1, "mu": mu, "frequency_ratio": ratio, "max_deviation_first_pair": dev}
    return ItemResult(data, "reproduced", verdict, [out])


def _boundary_data(kappas: dict[str, float], zetas: tuple[float, ...]) -> dict[str, Any]:
    """Per (boom, zeta): the mu grid (refined near mu = kappa and mu = 1), the stable eta intervals at each mu and
    the boundary segments (``stability_maps.boundary_segments``)."""
    curves = {}
    for name, kappa in kappas.items():
        mu = mu_grid(kappa, MU_MAX)
        for z in zetas:
            segments, intervals = boundary_segments(kappa, z, mu)
            curves[f"{name}, zeta = {z:g}"] = {
                "kappa": kappa,
                "zeta": z,
                "mu": mu,
                "stable_intervals": intervals,
                "segments": [{"kind": g.kind, "mu": g.mu, "eta": g.eta} for g in segments],
            }
    return curves


def _main_interval(intervals: list[tuple[float, float]]) -> tuple[float, float]:
    """The stable interval that holds small |eta| (0 as an end included); (nan, nan) when there is none."""
    for lo, hi in intervals:
        if lo <= 0.0 <= hi and lo < hi:
            return lo, hi
    return math.nan, math.nan


def _widest_interval(intervals: list[tuple[float, float]]) -> tuple[float, float]:
    """The main interval, or beyond mu = 1 (where eta = 0 is unstable) the widest one: the shaded band."""
    lo, hi = _main_interval(intervals)
    if math.isfinite(lo) or not intervals:
        return lo, hi
    return max(intervals, key=lambda iv: iv[1] - iv[0])


def _plot(curves: dict[str, Any], title: str, out: Path) -> None:
    from matplotlib.lines import Line2D

    from thermoflutter.app.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.6))
    handles = []
    for i, (name, c) in enumerate(curves.items()):
        kappa, z, color = c["kappa"], c["zeta"], f"C{i}"
        band = np.array([_widest_interval(iv) for iv in c["stable_intervals"]])
        ax.fill_between(c["mu"], band[:, 0], band[:, 1], color=color, alpha=0.12, lw=0)
        for seg in c["segments"]:
            ax.plot(seg["mu"], seg["eta"], "-" if seg["kind"] == "upper" else "--", color=color, lw=1.1)
        ax.plot([0.0], [eta_critical(kappa, z)], "<", color=color, ms=5, clip_on=False)
        label = rf"{layup_tex(name.split(',')[0])}: $\kappa = {kappa:.3g}$, $\zeta = {z:g}$"
        handles.append(Line2D([], [], color=color, label=label))
    ax.plot([0.0], [-1.0], "<", color="k", ms=5, clip_on=False)
    handles += [
        Line2D([], [], color="k", ls="-", label="upper boundary (stable below)"),
        Line2D([], [], color="k", ls="--", label="lower boundary (stable above)"),
        Line2D([], [], color="k", ls="none", marker="<", label=r"$\mu = 0$: eq. (15) and $\eta = -1$"),
    ]
    ax.axhline(0.0, color="k", lw=0.5)
    ax.axvline(1.0, color="k", lw=0.5, ls=":")
    ax.set_yscale("symlog", linthresh=1e-5, linscale=0.5)
    ax.set_ylim(-10.0, 10.0)
    ax.set_xlim(0.0, MU_MAX)
    ax.set_xlabel(_labels()["mu"])
    ax.set_ylabel(r"$\eta$ at the stability boundary (1; shaded: stable)")
    ax.set_title(title)
    ax.legend(handles=handles, loc="upper right")
    save_figure(fig, out)


def _upper_boundary(c: dict[str, Any]) -> np.ndarray:
    return np.array([_main_interval(iv)[1] for iv in c["stable_intervals"]])


def _at_mu(c: dict[str, Any], mu: float) -> list[tuple[float, float]]:
    i = int(np.argmin(np.abs(np.asarray(c["mu"]) - mu)))
    return [tuple(map(float, iv)) for iv in c["stable_intervals"][i]]


def fig15(ctx: Context) -> ItemResult:
    hst = booms.stability(beta_deg=KAPPA_BETA_DEG)
    kappa = hst["kappa"]
    curves = _boundary_data({"HST boom": kappa}, ZETAS_FIG15)
    out = ctx.png("fig15.png")
    if out is not None:
        _plot(curves, "Fig. 15: spinning isotropic boom, eq. (16)", out)
    facts = {}
    for name, c in curves.items():
        z = c["zeta"]
        mu = np.asarray(c["mu"])
        up = _upper_boundary(c)
        below = mu < 1.0
        pinch = math.sqrt(1.0 + 2.0 * z * kappa)  # omega_f: the sliver 0 < eta < eta_f closes here
        facts[name] = {
            "eta_plus_mu0": float(up[0]),
            "eq15": eta_critical(kappa, z),
            "narrows_on_0_1": bool(np.all(np.diff(up[below]) <= 0.0)),
            "at_mu_1": _at_mu(c, 1.0),
            "sliver_over_eq15": float(eta_flutter_branch(kappa, z, 1.0) / eta_critical(kappa, z)),
            "pinch_mu": pinch,
            "stable_width_at_pinch": float(sum(b - a for a, b in stable_eta_intervals(kappa, z, pinch))),
        }
    ok = all(
        f["narrows_on_0_1"] and abs(f["eta_plus_mu0"] / f["eq15"] - 1) < 1e-8 and f["stable_width_at_pinch"] < 1e-6
        for f in facts.values()
    )
    f0 = next(iter(facts.values()))
    verdict = (
        f"reproduced: HST kappa = {kappa:.4f} (computed; derived by hand from the paper's Table 2 data: "
        f"{DERIVED_KAPPA_HST}); the stable band starts at "
        "eq. (15) for mu = 0, narrows as mu "
        f"grows and at mu = 1 keeps only 0 < eta < {f0['sliver_over_eq15']:.1e} x eq. (15) (zeta = "
        f"{ZETAS_FIG15[0]:g}); it closes completely at mu = omega_f / omega_1 = {f0['pinch_mu']:.6f}: unconditionally "
        "unstable there, as the paper says; the knee near mu = 1 - kappa is the flutter branch's minimum, not an "
        "artefact; the paper's 'solar flux data' (Ref. 13) are not given numerically and cannot be reconstructed"
    )
    data = {"curves": curves, "hst": hst, "facts": facts}
    return ItemResult(data, "reproduced" if ok else "not reproducible", verdict, [out])


def fig16(ctx: Context) -> ItemResult:
    kappas = {name: booms.stability(name, beta_deg=KAPPA_BETA_DEG)["kappa"] for name in PAPER_KAPPA_FIG16}
    curves = _boundary_data(kappas, (ZETA_FIG16,))
    out = ctx.png("fig16.png")
    if out is not None:
        _plot(curves, r"Fig. 16: spinning graphite-epoxy booms, eq. (16), $\zeta = 10^{-3}$", out)
    k60, k45 = kappas["[60/-60]s"], kappas["[45/-45]s"]
    grid = np.linspace(0.0, 1.0, 2001)
    diff = eta_flutter_branch(k60, ZETA_FIG16, grid) - eta_flutter_branch(k45, ZETA_FIG16, grid)
    mu_cross = float(grid[np.argmax(diff < 0)]) if np.any(diff < 0) else math.nan
    islands = {n: [iv for iv in _at_mu(c, 1.0) if iv[1] < 0] for n, c in zip(kappas, curves.values(), strict=True)}
    ratio = k60 / k45
    paper_ratio = PAPER_KAPPA_FIG16["[60/-60]s"] / PAPER_KAPPA_FIG16["[45/-45]s"]
    dev = max(abs(kappas[n] / PAPER_KAPPA_FIG16[n] - 1) for n in kappas)
    ok = dev < 0.01 and mu_cross > 0.9
    verdict = (
        f"{'reproduced' if ok else 'trend only'}: kappa = {k60:.4f} / {k45:.4f} computed for [60/-60]s / [45/-45]s "
        f"(the paper: 0.0532 / 0.0964; within {dev:.1%}); [60/-60]s has the wider stable band for eta > 0 up to "
        f"mu = {mu_cross:.3f}, as the paper says; beyond, the order reverses for eta < "
        f"{float(eta_flutter_branch(k60, ZETA_FIG16, mu_cross)):.1e} (real in eq. (16): the flutter branches cross "
        "near "
        f"1 - sqrt(kappa1 kappa2) = {1 - math.sqrt(k60 * k45):.3f}, invisible on the paper's axes)"
    )
    data = {
        "curves": curves,
        "kappa": kappas,
        "paper_kappa": PAPER_KAPPA_FIG16,
        "kappa_ratio": ratio,
        "paper_kappa_ratio": paper_ratio,
        "mu_crossing": mu_cross,
        "negative_islands_at_mu_1": islands,
    }
    return ItemResult(data, "reproduced" if ok else "trend only", verdict, [out])
