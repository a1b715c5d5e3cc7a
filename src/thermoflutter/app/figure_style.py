"""The one style of every figure the product draws (run plots, stability maps, the paper's figures): a
journal look (STIX serif text and mathtext, 9 pt, thin axes, a light grid) applied by
:func:`thermoflutter.app.plotting.pyplot`, so that no plot sets fonts or sizes of its own."""

from __future__ import annotations

from typing import Any

#: matplotlib rcParams of the product's figures
STYLE: dict[str, Any] = {
    "font.family": "STIXGeneral",
    "mathtext.fontset": "stix",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.5,
    "legend.fontsize": 7.5,
    "legend.framealpha": 0.85,
    "xtick.labelsize": 8.5,
    "ytick.labelsize": 8.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "axes.linewidth": 0.8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.3,
    "lines.markersize": 4.0,
    "figure.dpi": 100.0,
    "savefig.dpi": 150.0,
    "axes.formatter.use_mathtext": True,
}

#: the symbols of the paper's quantities, as mathtext, with their units (one place for every axis label)
LABELS: dict[str, str] = {
    "time": r"time $t$ (s)",
    "tip_V": r"tip deflection $V(L)$ (cm)",
    "kappa": r"$\kappa = 1/(\omega_1\tau)$ (1)",
    "eta": r"$\eta = \alpha_T\,\Theta^*\,(B/R)\,\sin\beta$ (1)",
    "mu": r"spin rate $\mu = \Omega/\omega_1$ (1)",
    "beta_deg": r"solar incidence $\beta$ (deg)",
    "zeta": r"damping ratio $\zeta$ (1)",
    "zeta_critical": r"critical damping ratio $\zeta_\mathrm{cr}$ (1)",
    "T_mean": r"mean wall temperature $\bar T$ (K)",
    "T_pert": r"perturbation temperature $T_m$ (K)",
    "phi_deg": r"circumferential angle $\phi$ (deg)",
    "phi_sun_deg": r"circumferential angle $\phi$ from the +Y (sun) side (deg)",
    "T_wall": r"wall temperature $T$ (K)",
    "frequency_ratio": r"$\omega/\omega_1$, rotating frame (1)",
    "tip_osc": r"$V(L) - \overline{V(L)}$ (cm)",
    "mode": r"mode number $j$ (1)",
    "frequency_hz": r"natural frequency $f_j$ (Hz)",
    "passes": r"coupling passes per step $k$ (1)",
    "residual": r"final residual $\|\tilde{x} - x\|\,/\,\|\tilde{x}\|$ (1)",
    "step": r"macro step $h$ (s)",
    "growth": r"growth rate $\sigma$ (1/s)",
}

#: mathtext symbols of the parameters a sweep's axes may carry (others are labelled by their name)
SYMBOLS: dict[str, str] = {
    "beta": r"solar incidence $\beta$",
    "zeta": r"damping ratio $\zeta$",
    "Omega": r"spin rate $\Omega$",
    "L": r"length $L$",
    "tip_mass": r"tip mass $m_\mathrm{tip}$",
    "alpha_s": r"absorptivity $\alpha_s$",
    "epsilon": r"emissivity $\epsilon$",
    "R": r"radius $R$",
    "h": r"wall thickness $h$",
    "E": r"Young's modulus $E$",
}


def axis_label(parameter: str, unit: str) -> str:
    """``symbol (unit)`` of a parameter (``component.name`` or ``name``); ``1`` for a dimensionless one."""
    name = parameter.rsplit(".", 1)[-1]
    return f"{SYMBOLS.get(name, name)} ({unit or '1'})"
