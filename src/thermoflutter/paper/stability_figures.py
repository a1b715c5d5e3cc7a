"""Ko & Kim Figs. 10, 11, 13 and 14: the non-spinning stability boundaries of eq. (15).

**Fig. 10** is the (kappa, eta) plane of eq. (15): the boundary eta_cr(kappa; zeta) = 2 zeta (kappa^2 + 2 zeta kappa
+ 1) / kappa for zeta = 1e-2, 1e-3, 1e-4, with the HST solar array (tip mass) and the bare isotropic beam marked.

**Figs. 11, 13 and 14 are reconstructions.** Their captions ("with respect to the length", "to the ply
angles") and the text ("as the length is increased, the unstable region becomes wider") describe boundaries
that move with the boom. In the (kappa, eta) plane the boundary is the same curve for every boom, so those
figures cannot be in that plane. We draw the plane in which a boom's data do move the boundary and which
the text's statements are about: the critical damping ratio zeta_cr (below it the boom flutters) against the
solar incidence beta, one curve per length (Figs. 11, 13) or layup (Fig. 14). zeta_cr is the positive root of
eq. (15) as an equality, 4 kappa zeta^2 + 2 (kappa^2 + 1) zeta - eta kappa = 0, with kappa and eta of the boom at
each beta from the models (:func:`thermoflutter.paper.booms.stability`).

Cases A and B of Fig. 11 (the stable and unstable responses of Figs. 12a and 12b) are two lengths at one
damping and incidence, on either side of their boundaries: :data:`CASES`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from thermoflutter.analysis.stability import eta_critical
from thermoflutter.paper import booms
from thermoflutter.paper.registry import Context, ItemResult

ZETAS = (1e-2, 1e-3, 1e-4)  # Fig. 10's damping ratios (the paper's text)
BETA_DEG = 80.0  # the paper's flutter-prone incidence (Figs. 6, 7)
BETAS_DEG = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 89.0)
BETAS_DEG_QUICK = (10.0, 30.0, 50.0, 70.0, 80.0, 89.0)  # --quick: the same curves on fewer points
LENGTHS_ISOTROPIC = (4.0, 5.91, 8.0, 12.0)  # m; 5.91 m is the HST boom
LENGTHS_COMPOSITE = (4.0, 5.91, 8.0, 12.0)
#: Fig. 11's cases: the same damping and incidence, a short boom (stable, A) and a long one (unstable, B)
CASES = {
    "A": {"L": 4.0, "zeta": 5e-4, "beta_deg": BETA_DEG},
    "B": {"L": 8.0, "zeta": 5e-4, "beta_deg": BETA_DEG},
}


def _labels() -> dict[str, str]:
    from thermoflutter.app.figure_style import LABELS

    return LABELS


def fig10(ctx: Context) -> ItemResult:
    kappa = np.logspace(-3, 2, 401)
    curves = {f"{z:g}": eta_critical(kappa, z) for z in ZETAS}
    points = [
        {"label": "HST solar array (tip mass)", **booms.stability(beta_deg=BETA_DEG)},
        {"label": "isotropic beam (no tip mass)", **booms.stability(beta_deg=BETA_DEG, tip_mass=0.0)},
    ]
    k_least = {z: float(kappa[np.argmin(c)]) for z, c in curves.items()}
    out = ctx.png("fig10.png")
    if out is not None:
        from thermoflutter.app.plotting import pyplot, save_figure

        plt = pyplot()
        fig, ax = plt.subplots(figsize=(5.6, 4.2))
        for (z, c), ls in zip(curves.items(), ("-", "--", ":"), strict=True):
            ax.loglog(kappa, c, "k", ls=ls, label=rf"$\zeta = {_tex_number(float(z))}$")
        for p, m in zip(points, ("o", "s"), strict=True):
            ax.loglog([p["kappa"]], [p["eta"]], m, mfc="none", label=rf"{p['label']}, $\beta = {BETA_DEG:g}^\circ$")
        ax.set_xlabel(_labels()["kappa"])
        ax.set_ylabel(_labels()["eta"])
        ax.set_xlim(1e-3, 1e2)
        ax.set_ylim(1e-4, 1e1)
        ax.text(1.5e-3, 3.0, "unstable above a curve")
        ax.set_title("Fig. 10: stability boundaries of eq. (15)")
        ax.legend(loc="lower right")
        save_figure(fig, out)
    hst = points[0]
    verdict = (
        f"reproduced: the eq. (15) boundaries for zeta = 1e-2, 1e-3, 1e-4 are least stable at kappa = "
        f"{', '.join(f'{k:.3f}' for k in k_least.values())} (the paper: kappa = 1); HST at beta = {BETA_DEG:g} deg: "
        f"kappa = {hst['kappa']:.4f}, eta = {hst['eta']:.4f}, zeta_cr = {hst['zeta_critical']:.3g}"
    )
    data = {"kappa": kappa, "eta_critical": curves, "points": points, "kappa_least_stable": k_least}
    return ItemResult(data, "reproduced", verdict, [out])


def _tex_number(x: float) -> str:
    mant, exp = f"{x:.0e}".split("e")
    return rf"10^{{{int(exp)}}}" if mant == "1" else rf"{mant}\times 10^{{{int(exp)}}}"


def critical_damping_curves(
    configs: dict[str, dict[str, Any]], betas_deg: tuple[float, ...] = BETAS_DEG
) -> dict[str, dict[str, Any]]:
    """zeta_cr, kappa and eta against beta for each configuration (``{"layup": ..., "L": ...}``)."""
    out = {}
    for name, cfg in configs.items():
        cfg = dict(cfg)
        layup = cfg.pop("layup", booms.ISOTROPIC)
        rows = [booms.stability(layup, beta_deg=b, **cfg) for b in betas_deg]
        out[name] = {
            "layup": layup,
            **cfg,
            "beta_deg": list(betas_deg),
            "zeta_critical": [r["zeta_critical"] for r in rows],
            "kappa": [r["kappa"] for r in rows],
            "eta": [r["eta"] for r in rows],
            "omega1_rad_s": rows[0]["omega1_rad_s"],
        }
    return out


def _plot_critical_damping(
    curves: dict[str, dict[str, Any]], title: str, out, cases: dict[str, dict[str, float]] | None = None
) -> None:
    from thermoflutter.app.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.2))
    floor = 1e-6
    for i, (name, c) in enumerate(curves.items()):
        z = np.asarray(c["zeta_critical"])
        if np.all(z <= 0.0):  # eta < 0 at every beta: no flutter for any zeta >= 0
            ax.plot([], [], color=f"C{i}", label=rf"{layup_tex(name)}: $\eta < 0$, stable for every $\zeta \geq 0$")
            continue
        ax.semilogy(c["beta_deg"], np.where(z > 0, z, np.nan), color=f"C{i}", marker="o", ms=2.5, label=layup_tex(name))
    for k, (label, case) in enumerate((cases or {}).items()):
        ax.plot([case["beta_deg"]], [case["zeta"]], "k*", ms=9)
        text = f"{label}: L = {case['L']:g} m, {'stable' if case['stable'] else 'unstable'}"
        ax.annotate(
            text,
            (case["beta_deg"], case["zeta"]),
            xytext=(-110, -16 if k == 0 else 10),
            textcoords="offset points",
            arrowprops={"arrowstyle": "-", "lw": 0.5},
        )
    ax.set_xlabel(_labels()["beta_deg"])
    ax.set_ylabel(_labels()["zeta_critical"])
    ax.set_xlim(0, 90)
    ax.set_ylim(bottom=floor)
    ax.set_title(title)
    ax.text(3, 1.6 * floor, r"unstable below a curve ($\zeta < \zeta_\mathrm{cr}$)")
    ax.legend(loc="upper left")
    save_figure(fig, out)


def _betas(ctx: Context) -> tuple[float, ...]:
    return BETAS_DEG_QUICK if ctx.quick else BETAS_DEG


def layup_tex(name: str) -> str:
    """A stacking name as mathtext, ``[45/-45]s`` -> ``$[45/-45]_s$``; other names unchanged."""
    if name.startswith("[") and name.endswith("]s"):
        return f"${name[:-1]}_s$"
    return name


def _at(curve: dict[str, Any], beta_deg: float) -> float:
    return float(curve["zeta_critical"][list(curve["beta_deg"]).index(beta_deg)])


def fig11(ctx: Context) -> ItemResult:
    configs = {f"L = {L:g} m": {"L": L} for L in LENGTHS_ISOTROPIC}
    curves = critical_damping_curves(configs, _betas(ctx))
    cases = {}
    for name, case in CASES.items():
        s = booms.stability(beta_deg=case["beta_deg"], L=case["L"], zeta=case["zeta"])
        cases[name] = {**case, "zeta_critical": s["zeta_critical"], "stable": bool(s["stable"]), "kappa": s["kappa"]}
    out = ctx.png("fig11.png")
    if out is not None:
        _plot_critical_damping(
            curves, "Fig. 11 (reconstructed): isotropic boom, length", out, {k: dict(v) for k, v in cases.items()}
        )
    z80 = [_at(c, BETA_DEG) for c in curves.values()]
    widening = all(a < b for a, b in zip(z80, z80[1:], strict=False))
    ok = widening and cases["A"]["stable"] and not cases["B"]["stable"]
    verdict = (
        f"reconstructed (zeta_cr against beta): the unstable region widens with length, as the paper says "
        f"({'monotonic' if widening else 'NOT monotonic'}: zeta_cr at {BETA_DEG:g} deg = "
        f"{', '.join(f'{z:.2g}' for z in z80)} for L = {', '.join(f'{L:g}' for L in LENGTHS_ISOTROPIC)} m); "
        f"case A (L = {CASES['A']['L']:g} m) {'stable' if cases['A']['stable'] else 'UNSTABLE'}, case B "
        f"(L = {CASES['B']['L']:g} m) {'stable' if cases['B']['stable'] else 'unstable'} "
        f"at zeta = {CASES['A']['zeta']:g}"
    )
    return ItemResult({"curves": curves, "cases": cases}, "reconstructed" if ok else "not reproducible", verdict, [out])


def fig13(ctx: Context) -> ItemResult:
    configs = {f"L = {L:g} m": {"layup": "[45/-45]s", "L": L} for L in LENGTHS_COMPOSITE}
    curves = critical_damping_curves(configs, _betas(ctx))
    out = ctx.png("fig13.png")
    if out is not None:
        _plot_critical_damping(curves, r"Fig. 13 (reconstructed): $[45/-45]_s$ graphite-epoxy boom, length", out)
    z80 = [_at(c, BETA_DEG) for c in curves.values()]
    widening = all(a < b for a, b in zip(z80, z80[1:], strict=False))
    verdict = (
        f"reconstructed (zeta_cr against beta): the unstable region of the [45/-45]s boom "
        f"{'widens' if widening else 'does NOT widen monotonically'} with length, as the paper says "
        f"(zeta_cr at {BETA_DEG:g} deg = {', '.join(f'{z:.2g}' for z in z80)} for L = "
        f"{', '.join(f'{L:g}' for L in LENGTHS_COMPOSITE)} m)"
    )
    return ItemResult({"curves": curves}, "reconstructed" if widening else "not reproducible", verdict, [out])


def fig14(ctx: Context) -> ItemResult:
    configs = {name: {"layup": name} for name in booms.LAYUPS}
    curves = critical_damping_curves(configs, _betas(ctx))
    out = ctx.png("fig14.png")
    if out is not None:
        _plot_critical_damping(curves, "Fig. 14 (reconstructed): graphite-epoxy boom, stacking sequence", out)
    z80 = {name: _at(c, BETA_DEG) for name, c in curves.items()}
    qi = "[0/45/-45/90]s"
    unstable_others = {n: z for n, z in z80.items() if n != qi and z > 0}
    qi_larger = all(z80[qi] < z for z in unstable_others.values())
    verdict = (
        f"reconstructed (zeta_cr against beta, L = 5.91 m): zeta_cr at {BETA_DEG:g} deg = "
        + ", ".join(f"{n} {z:.2g}" for n, z in z80.items())
        + f"; [0/45/-45/90]s {'has' if qi_larger else 'does NOT have'} a larger stable region than the layups that "
        "can flutter, as the paper says; [60/-60]s has eta < 0 (its fibres 30 deg from the axis give a negative "
        "axial CTE: it bends toward the sun) and cannot flutter in eq. (15)"
    )
    kappas = {n: c["kappa"][c["beta_deg"].index(BETA_DEG)] for n, c in curves.items()}
    return ItemResult(
        {"curves": curves, "kappa_at_80deg": kappas},
        "reconstructed" if qi_larger else "trend only",
        verdict,
        [out],
    )
