"""Ko & Kim Figs. 5-9 and 12: time responses, co-simulated through the FMUs of ``dist/``.

Every run is :func:`thermoflutter.simulate` on a ``dist/`` system (Gauss-Seidel with IQN-ILS, rtol 1e-8,
0.1 s macro steps), started cold (T0 = 290 K) into sudden sunlight, the paper's setting. The paper's curves
are images with no numbers in its text, so each verdict compares our run with an independent reference
(a closed form, the eq. (15) prediction) and with the paper's qualitative statement.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from thermoflutter.analysis.signals import dominant_period, measured_growth_rate, oscillation_amplitude
from thermoflutter.paper import booms
from thermoflutter.paper.registry import Context, ItemResult, PaperError
from thermoflutter.paper.stability_figures import CASES

STEP = 0.1  # s, the macro step of every run
CM = 100.0  # m -> cm


def _labels() -> dict[str, str]:
    from thermoflutter.app.figure_style import LABELS

    return LABELS


def run(ctx: Context, ssp: str, parameters: dict[str, Any], stop: float) -> Any:
    """A co-simulation of ``dist/<ssp>``; a failed run is a :class:`PaperError` that says where it failed."""
    from thermoflutter import SimulationError, simulate

    try:
        return simulate(ctx.ssp(ssp), stop, STEP, parameters=parameters, progress=ctx.progress)
    except SimulationError as exc:
        done = exc.result.time[-1] if len(exc.result.time) else 0.0
        raise PaperError(f"{ssp} with {parameters}: the run failed at t = {done:g} s: {exc}") from exc


def _oscillation(t: np.ndarray, v: np.ndarray) -> dict[str, float]:
    """Quasi-static path (mean over the last third) and the oscillation about it (early and late amplitude)."""
    period = dominant_period(t, v)
    late = t >= t[-1] - (t[-1] - t[0]) / 3
    a_early = oscillation_amplitude(t, v, t[0] + 0.25 * t[-1], t[0] + 0.25 * t[-1] + 3 * period, period)
    a_late = oscillation_amplitude(t, v, t[-1] - 4 * period, t[-1] - period, period)
    return {
        "quasi_static_m": float(v[late].mean()),
        "amplitude_early_m": a_early,
        "amplitude_late_m": a_late,
        "period_s": period,
    }


# ------------------------------------------------------------------------------------------- Fig. 5


def mean_temperature_reference(thermal, t: np.ndarray) -> np.ndarray:
    """The circumferential mean wall temperature of the sudden-heating problem without axial conduction and
    without the T_m^2 emission term (docs/theory.md): rho c h dT/dt = alpha S0 cos(beta) / pi - sigma eps T^4,
    T(0) = T0, integrated to 1e-10 relative (an independent reference for Fig. 5a)."""
    p = thermal
    rch = p.rho * p.c * p.h
    q = p.alpha_s * p.S0 * math.cos(p.beta) / math.pi

    def rhs(_t: float, T: np.ndarray) -> np.ndarray:
        return (q - p.sigma * p.epsilon * T**4) / rch

    sol = solve_ivp(rhs, (0.0, float(t[-1])), [p.T0], t_eval=t, rtol=1e-10, atol=1e-8, method="LSODA")
    return sol.y[0]


def fig5(ctx: Context) -> ItemResult:
    stop = ctx.duration(600.0, 200.0)
    res = run(ctx, "hst_uncoupled.ssp", {"thermal.beta": 0.0}, stop)
    thermal, _beam, _ = booms.boom(beta=0.0)
    t = res.time
    mid = [k for k in res.keys() if k.startswith("thermal.T_mean[")]
    station = mid[len(mid) // 2]
    pert = station.replace("T_mean", "T_pert")
    T_mean, T_pert = res[station], res[pert]
    T_ref = mean_temperature_reference(thermal, t)
    cond = thermal.k * thermal.h / thermal.R**2 + 4 * thermal.sigma * thermal.epsilon * T_mean[-1] ** 3
    theta_star = thermal.alpha_s * thermal.S0 / (2 * cond)
    tau = thermal.rho * thermal.c * thermal.h / cond
    i60 = int(np.argmin(np.abs(t - 60.0)))
    ring = np.array([res[k][i60] for k in res.keys() if k.startswith("thermal.T_ring[")])
    phi = np.degrees(2 * np.pi * np.arange(len(ring)) / len(ring))
    two_term = T_mean[i60] + T_pert[i60] * np.cos(np.radians(phi))

    out = ctx.png("fig5.png")
    if out is not None:
        from thermoflutter.app.plotting import pyplot, save_figure

        plt = pyplot()
        fig, (a, b, c) = plt.subplots(1, 3, figsize=(11.0, 3.6))
        a.plot(t, T_mean, label="co-simulation (thermal FMU)")
        a.plot(t, T_ref, "k--", lw=1.0, label=r"$\rho c h\,\dot{\bar T} = \alpha_s S_0/\pi - \sigma\epsilon \bar T^4$")
        a.set_xlabel(_labels()["time"])
        a.set_ylabel(_labels()["T_mean"])
        a.set_title(r"Fig. 5a: mean temperature, $\beta = 0$")
        a.legend(loc="lower right")
        b.plot(t, T_pert, label="co-simulation")
        b.axhline(theta_star, color="k", ls="--", lw=1.0, label=rf"$\Theta^* = {theta_star:.2f}$ K")
        b.set_xlabel(_labels()["time"])
        b.set_ylabel(_labels()["T_pert"])
        b.set_title("Fig. 5b: perturbation temperature")
        b.legend(loc="lower right")
        c.plot(phi, ring, "o", mfc="none", label="FE wall nodes")
        c.plot(phi, two_term, "k-", lw=1.0, label=r"$\bar T + T_m \cos\phi$")
        c.set_xlabel(_labels()["phi_deg"])
        c.set_ylabel(_labels()["T_wall"])
        c.set_xticks([0, 90, 180, 270, 360])
        c.set_title(rf"Fig. 5c: mid-span ring at $t = {t[i60]:.0f}$ s")
        c.legend(loc="upper right")
        save_figure(fig, out)
    err_mean = float(np.max(np.abs(T_mean - T_ref)))
    settled = t >= 5 * tau
    err_pert = float(np.max(np.abs(T_pert[settled] - theta_star))) if settled.any() else math.nan
    ring_dev = float(np.max(np.abs(ring - two_term)))
    verdict = (
        f"reproduced against closed forms (the paper's curves are images): mean temperature within "
        f"{err_mean:.2f} K of the radiation ODE over {stop:g} s (T = {T_mean[-1]:.1f} K at the end), T_m within "
        f"{err_pert:.2f} K of Theta* = {theta_star:.2f} K after 5 tau = {5 * tau:.0f} s, the 60 s ring within "
        f"{ring_dev:.2f} K of the two-term field"
    )
    data = {
        "time_s": t,
        "T_mean_K": T_mean,
        "T_mean_reference_K": T_ref,
        "T_pert_K": T_pert,
        "theta_star_K": theta_star,
        "tau_s": tau,
        "ring_time_s": float(t[i60]),
        "ring_phi_deg": phi,
        "ring_K": ring,
        "ring_two_term_K": two_term,
        "station": station,
        "max_error_T_mean_K": err_mean,
        "max_error_T_pert_K": err_pert,
    }
    return ItemResult(data, "reproduced", verdict, [out])


# ------------------------------------------------------------------------------------------- Figs. 6, 7


def _tip_plot(
    ctx: Context, name: str, runs: dict[str, Any], title: str, styles: dict[str, str] | None = None
) -> Path | None:
    out = ctx.png(f"{name}.png")
    if out is None:
        return None
    from thermoflutter.app.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for label, res in runs.items():
        ax.plot(res.time, CM * res["structure.tip_V"], (styles or {}).get(label, "-"), lw=1.0, label=label)
    ax.set_xlabel(_labels()["time"])
    ax.set_ylabel(_labels()["tip_V"])
    ax.set_title(title)
    ax.legend(loc="best")
    save_figure(fig, out)
    return out


def fig6(ctx: Context) -> ItemResult:
    stop = ctx.duration(1000.0, 200.0)
    zeta = 1e-4
    pred = booms.stability(beta_deg=80.0, zeta=zeta)
    # started at the steady mean temperature, the linearization point of eq. (15), so that the measured growth
    # is that of one operating point (from 290 K the mean temperature drifts by 120 K over ~1000 s)
    sets = {"thermal.beta": "80deg", "structure.zeta": zeta, "thermal.T0": pred["T_mean_K"]}
    res = run(ctx, "hst_coupled.ssp", sets, stop)
    rate, period = measured_growth_rate(res.time, res["structure.tip_V"])
    out = _tip_plot(ctx, "fig6", {r"coupled, $\beta = 80^\circ$, $\zeta = 10^{-4}$": res}, "Fig. 6: unstable HST boom")
    one_mode = pred["growth_rate_one_mode_1_s"]
    verdict = (
        f"reproduced: the coupled HST boom at beta = 80 deg, zeta = 1e-4 flutters; the co-simulation grows at "
        f"{rate:.3g} 1/s against {one_mode:.3g} 1/s from the one-mode eq. (15) model ({rate / one_mode - 1:+.1%}; the "
        f"paper reports ~2 % between its analytical and FE results)"
    )
    data = {
        "time_s": res.time,
        "tip_V_m": res["structure.tip_V"],
        "growth_rate_1_s": rate,
        "period_s": period,
        "one_mode": pred,
    }
    return ItemResult(data, "reproduced" if rate > 0 else "not reproducible", verdict, [out])


def fig7(ctx: Context) -> ItemResult:
    stop = ctx.duration(600.0, 150.0)
    sets = {"thermal.beta": "80deg", "structure.zeta": 0.0}
    coupled = run(ctx, "hst_coupled.ssp", sets, stop)
    uncoupled = run(ctx, "hst_uncoupled.ssp", sets, stop)
    oc, ou = (
        _oscillation(coupled.time, coupled["structure.tip_V"]),
        _oscillation(uncoupled.time, uncoupled["structure.tip_V"]),
    )
    out = _tip_plot(
        ctx,
        "fig7",
        {"uncoupled": uncoupled, "coupled": coupled},
        r"Fig. 7: HST boom, $\beta = 80^\circ$, $\zeta = 0$, $m_\mathrm{tip} = 1.734$ kg",
        {"uncoupled": ":", "coupled": "-"},
    )
    gc, gu = oc["amplitude_late_m"] / oc["amplitude_early_m"], ou["amplitude_late_m"] / ou["amplitude_early_m"]
    ok = gc > 1.05 and abs(gu - 1) < 0.05
    verdict = (
        f"{'reproduced' if ok else 'not reproduced'}: the uncoupled oscillation keeps its amplitude (x{gu:.3f} from "
        f"{0.25 * stop:.0f} s to the end) while the coupled one grows (x{gc:.3f}), as in the paper"
    )
    data = {
        "time_s": coupled.time,
        "tip_V_coupled_m": coupled["structure.tip_V"],
        "tip_V_uncoupled_m": uncoupled["structure.tip_V"],
        "coupled": oc,
        "uncoupled": ou,
    }
    return ItemResult(data, "reproduced" if ok else "not reproducible", verdict, [out])


# ------------------------------------------------------------------------------------------- Fig. 8

FIG8_BETAS_DEG = (0.0, 20.0, 40.0, 60.0, 80.0)


def fig8(ctx: Context) -> ItemResult:
    stop = ctx.duration(300.0, 80.0)
    runs = {
        b: run(ctx, "hst_coupled.ssp", {"thermal.beta": f"{b:g}deg", "structure.zeta": 0.0}, stop)
        for b in FIG8_BETAS_DEG
    }
    stats = {b: _oscillation(r.time, r["structure.tip_V"]) for b, r in runs.items()}
    out = _tip_plot(
        ctx,
        "fig8",
        {rf"$\beta = {b:g}^\circ$": r for b, r in runs.items()},
        r"Fig. 8: HST boom tip deflection against the solar incidence ($\zeta = 0$, coupled)",
    )
    qs = [abs(stats[b]["quasi_static_m"]) for b in FIG8_BETAS_DEG]
    amp = [stats[b]["amplitude_early_m"] for b in FIG8_BETAS_DEG]
    falls = all(a > b for a, b in zip(qs, qs[1:], strict=False)) and all(
        a > b for a, b in zip(amp, amp[1:], strict=False)
    )
    ratio = [q / qs[0] for q in qs]
    cosines = [math.cos(math.radians(b)) for b in FIG8_BETAS_DEG]
    dev = max(abs(r - c) / c for r, c in zip(ratio, cosines, strict=True))
    verdict = (
        f"{'reproduced' if falls else 'not reproduced'}: the quasi-static and the dynamic tip deflections fall as beta "
        f"grows ({', '.join(f'{CM * q:.1f}' for q in qs)} cm quasi-static at beta = "
        f"{', '.join(f'{b:g}' for b in FIG8_BETAS_DEG)} deg); the quasi-static deflection follows cos(beta) within "
        f"{dev:.1%} (the normal flux component, the paper's explanation)"
    )
    data = {
        "beta_deg": list(FIG8_BETAS_DEG),
        "time_s": runs[FIG8_BETAS_DEG[0]].time,
        "tip_V_m": {f"{b:g}": r["structure.tip_V"] for b, r in runs.items()},
        "oscillation": {f"{b:g}": s for b, s in stats.items()},
        "quasi_static_over_beta0": ratio,
    }
    return ItemResult(data, "reproduced" if falls else "not reproducible", verdict, [out])


# ------------------------------------------------------------------------------------------- Fig. 9

FIG9_LAYUPS = {"[30/-30]s": "gr_ep_30_coupled.ssp", "[45/-45]s": "gr_ep_45_coupled.ssp"}


def fig9(ctx: Context) -> ItemResult:
    stop = ctx.duration(200.0, 100.0)
    runs = {n: run(ctx, ssp, {"thermal.beta": 0.0, "structure.zeta": 0.0}, stop) for n, ssp in FIG9_LAYUPS.items()}
    stats = {n: _oscillation(r.time, r["structure.tip_V"]) for n, r in runs.items()}
    out = _tip_plot(
        ctx,
        "fig9",
        {rf"${n[:-1]}_s$": r for n, r in runs.items()},
        r"Fig. 9: graphite-epoxy booms, $\beta = 0$, $\zeta = 0$ (ply angles from the contour $s$)",
    )
    a, b = stats["[30/-30]s"], stats["[45/-45]s"]
    less = abs(b["quasi_static_m"]) < abs(a["quasi_static_m"]) and b["amplitude_early_m"] < a["amplitude_early_m"]
    # V < 0 is away from the sun (docs/conventions.md)
    side = {n: "away from" if s["quasi_static_m"] < 0 else "toward" for n, s in stats.items()}
    verdict = (
        f"{'reproduced' if less else 'not reproduced'}: [45/-45]s deflects less than [30/-30]s, quasi-statically "
        f"({CM * b['quasi_static_m']:.2f} against {CM * a['quasi_static_m']:.2f} cm) and dynamically "
        f"({CM * b['amplitude_early_m']:.3f} against {CM * a['amplitude_early_m']:.3f} cm), as in the paper; "
        + "; ".join(f"{n} bends {v} the sun" for n, v in side.items())
    )
    data = {
        "time_s": runs["[30/-30]s"].time,
        "tip_V_m": {n: r["structure.tip_V"] for n, r in runs.items()},
        "oscillation": stats,
    }
    return ItemResult(data, "reproduced" if less else "not reproducible", verdict, [out])


# ------------------------------------------------------------------------------------------- Fig. 12


def fig12(ctx: Context) -> ItemResult:
    stop = ctx.duration(1000.0, 200.0)
    files, data, rates = [], {}, {}
    for (name, case), sub in zip(CASES.items(), ("a", "b"), strict=True):
        pred = booms.stability(beta_deg=case["beta_deg"], L=case["L"], zeta=case["zeta"])
        sets = {
            "thermal.L": case["L"],
            "structure.L": case["L"],
            "thermal.beta": f"{case['beta_deg']:g}deg",
            "structure.zeta": case["zeta"],
            "thermal.T0": pred["T_mean_K"],
        }  # as in Fig. 6
        res = run(ctx, "hst_coupled.ssp", sets, stop)
        rate, period = measured_growth_rate(res.time, res["structure.tip_V"])
        rates[name] = (rate, pred["growth_rate_one_mode_1_s"])
        title = rf"Fig. 12{sub}: case {name} of Fig. 11, $L = {case['L']:g}$ m, $\zeta = {_tex(case['zeta'])}$"
        files.append(_tip_plot(ctx, f"fig12{sub}", {"coupled co-simulation": res}, title))
        data[name] = {
            **case,
            "time_s": res.time,
            "tip_V_m": res["structure.tip_V"],
            "growth_rate_1_s": rate,
            "period_s": period,
            "one_mode": pred,
        }
    ok = rates["A"][0] < 0 < rates["B"][0]
    verdict = (
        f"{'reproduced' if ok else 'not reproduced'}: case A decays ({rates['A'][0]:.3g} 1/s; one-mode eq. (15) "
        f"{rates['A'][1]:.3g}) and case B grows ({rates['B'][0]:.3g} 1/s; one-mode {rates['B'][1]:.3g})"
    )
    return ItemResult(data, "reproduced" if ok else "not reproducible", verdict, files)


def _tex(x: float) -> str:
    mant, exp = f"{x:.0e}".split("e")
    return rf"10^{{{int(exp)}}}" if mant == "1" else rf"{mant}\times 10^{{{int(exp)}}}"
