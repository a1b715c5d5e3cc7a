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
    "kappa": r"$\kappa = 1/(\omega_1\tau)$",
    "eta": r"$\eta = \alpha_T\,\Theta^*\,(B/R)\,\sin\beta$",
    "mu": r"$\mu = \Omega/\omega_1$",
    "beta_deg": r"solar incidence $\beta$ (deg)",
    "zeta": r"damping ratio $\zeta$",
    "zeta_critical": r"critical damping ratio $\zeta_\mathrm{cr}$",
    "T_mean": r"mean wall temperature $\bar T$ (K)",
    "T_pert": r"perturbation temperature $T_m$ (K)",
    "phi_deg": r"circumferential angle $\phi$ (deg)",
    "T_wall": r"wall temperature $T$ (K)",
    "frequency_ratio": r"$\omega/\omega_1$ (rotating frame)",
}
