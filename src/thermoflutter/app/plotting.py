"""PNG figures of runs: tip deflection (the analogue of Ko & Kim Figs. 5a and 7), temperatures (Fig. 5b),
and the comparison of a coupled and an uncoupled run (Fig. 7)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

from thermoflutter.analysis.signals import oscillation_about_mean


def pyplot() -> Any:
    """matplotlib's pyplot on the non-interactive Agg backend (figures are written to files); a clear error
    when matplotlib is not installed (it is the ``[plot]`` extra)."""
    try:
        import matplotlib
    except ImportError as exc:
        raise ImportError("plots need matplotlib: pip install 'thermoflutter[plot]'") from exc

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from thermoflutter.app.figure_style import STYLE

    plt.rcParams.update(STYLE)
    return plt


def save_figure(fig: Any, out: Path) -> Path:
    """Lay out, write (at the style's ``savefig.dpi``) and close a figure; returns its path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return Path(out)


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """(header, rows) of a results CSV. A last line without its newline is dropped: a run killed inside a block's
    write can leave one partial row at the end (observers._CsvLog)."""
    with open(path) as f:
        text = f.read()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.reader(text.splitlines()))
    head = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float)
    return head, data.reshape(-1, len(head))


def column(head: list[str], data: np.ndarray, prefix: str) -> np.ndarray | None:
    for i, h in enumerate(head):
        if h.split(" [")[0] == prefix:
            return data[:, i]
    return None


def coincident_curves(curves: list[tuple[str, np.ndarray]]) -> list[tuple[list[str], np.ndarray]]:
    """Curves ``(label, values)`` grouped where they coincide on a plot: ``([labels], values)`` per group, in order.
    Two curves coincide when they differ by at most 1e-4 of the span of all the values (well below a line's
    width at any figure size)."""
    if not curves:
        return []
    finite = np.concatenate([v[np.isfinite(v)] for _, v in curves])
    span = float(finite.max() - finite.min()) if finite.size else 0.0
    groups: list[tuple[list[str], np.ndarray]] = []
    for label, values in curves:
        for labels, first in groups:
            if first.shape == values.shape and bool(np.all(np.abs(first - values) <= 1e-4 * span)):
                labels.append(label)
                break
        else:
            groups.append(([label], values))
    return groups


def plot_run(
    csv_path: Path,
    stem: Path,
    spacecraft_hz: tuple[float, float] | None = None,
    history: Any = None,
    rtol: float | None = None,
) -> list[Path]:
    """The run's figures from its CSV: tip deflection, wall temperatures, the ring temperature, with a bus the
    pointing jitter, and with ``history`` (a :class:`thermoflutter.app.observers.CouplingHistory` of the
    co-simulation) the coupling history against ``rtol`` (``spacecraft_hz``: the boom's and the attitude control's
    frequencies to mark)."""
    from thermoflutter.app.figure_style import LABELS

    plt = pyplot()
    head, data = read_csv(csv_path)
    t = data[:, 0]
    figs = []
    tip = column(head, data, "structure.tip_V")
    if tip is not None:
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(t, tip * 100)
        ax.set_xlabel(LABELS["time"])
        ax.set_ylabel(LABELS["tip_V"])
        ax.set_title("Tip deflection (cf. Ko & Kim Figs. 5a, 7)")
        figs.append(save_figure(fig, Path(f"{stem}_tip.png")))
    tcols = [(i, h) for i, h in enumerate(head) if h.startswith("thermal.T_mean") or h.startswith("thermal.T_pert")]
    if tcols:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
        for axis, prefix, symbol in ((a1, "thermal.T_mean", r"\bar T"), (a2, "thermal.T_pert", "T_m")):
            curves = [
                (h.split(" [")[0].split("[")[1].rstrip("]"), data[:, i]) for i, h in tcols if h.startswith(prefix)
            ]
            for stations, values in coincident_curves(curves):
                label = f"${symbol}$, station {stations[0]}"
                if len(stations) > 1:  # (an uncoupled boom heats its stations alike: one line, not hidden ones)
                    label = f"${symbol}$, stations {', '.join(stations)} (coincide)"
                axis.plot(t, values, label=label)
        a1.set_ylabel(LABELS["T_mean"])
        a2.set_ylabel(LABELS["T_pert"])
        for a in (a1, a2):
            a.set_xlabel(LABELS["time"])
            a.legend()
        fig.suptitle("Wall temperatures (cf. Ko & Kim Fig. 5b)")
        figs.append(save_figure(fig, Path(f"{stem}_temperature.png")))
    jitter_png = plot_jitter(csv_path, Path(f"{stem}_jitter.png"), *(spacecraft_hz or (None, None)))
    if jitter_png is not None:
        figs.append(jitter_png)
    t_end = float(data[-1, 0])
    ring = plot_ring(
        csv_path, Path(f"{stem}_ring.png"), tuple(x for x in (10.0, 60.0, 600.0) if x <= t_end) or (t_end,)
    )
    if ring is not None:
        figs.append(ring)
    if history is not None and len(history.time):
        figs.append(plot_coupling_history(history, Path(f"{stem}_coupling.png"), rtol))
    return figs


def plot_coupling_history(history: Any, out: Path, rtol: float | None = None) -> Path:
    """The co-simulation's coupling history, what to look at first when a run misbehaves: the coupling passes of
    every macro step, the final fixed-point residual (the largest of the fed-back fields' relative residuals in the
    step's last pass) against the convergence tolerance ``rtol``, and, when the steps vary (adaptive, cut), the step
    size. ``history``: a :class:`thermoflutter.app.observers.CouplingHistory`."""
    from matplotlib.ticker import MaxNLocator

    from thermoflutter.app.figure_style import LABELS

    plt = pyplot()
    t, h = history.time, history.h
    varying = bool(np.ptp(h) > 1e-9 * float(np.max(h)))
    fig, axes = plt.subplots(3 if varying else 2, 1, figsize=(7, 7.5 if varying else 5.5), sharex=True)
    a_pass, a_res = axes[0], axes[1]
    a_pass.step(t, history.passes, where="pre")
    a_pass.set_ylabel(LABELS["passes"])
    a_pass.set_ylim(0, max(2, int(np.max(history.passes))) + 0.5)
    a_pass.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count: whole-number ticks
    a_pass.set_title(f"Coupling history: {np.mean(history.passes):.2f} passes per step on average")
    residual = np.where(history.residual > 0, history.residual, np.nan)  # an exact fixed point: off the log axis
    a_res.semilogy(t, residual, ".", ms=2.5, label="final residual of the step")
    if np.all(np.isnan(residual)):  # every step an exact fixed point: nothing fed back (an uncoupled system)
        a_res.text(
            0.5,
            0.5,
            "every final residual is exactly 0 (no fed-back field changed)",
            transform=a_res.transAxes,
            ha="center",
            va="center",
        )
    if rtol is not None:
        a_res.axhline(rtol, color="C3", ls="--", lw=1.0, label=f"rtol = {rtol:g}")
    unconverged = ~history.converged
    if np.any(unconverged):
        a_res.plot(t[unconverged], residual[unconverged], "x", color="C3", label="accepted unconverged")
    a_res.set_ylabel(LABELS["residual"])
    a_res.legend()
    if varying:
        axes[2].step(t, h, where="pre")
        axes[2].set_ylabel(LABELS["step"])
        axes[2].set_yscale("log")
    axes[-1].set_xlabel(LABELS["time"])
    return save_figure(fig, out)


def plot_jitter(
    csv_path: Path, out: Path, boom_hz: float | None = None, control_hz: float | None = None
) -> Path | None:
    """The spacecraft's pointing (a run with a bus): the attitude theta_V, theta_W in arcseconds against time, the
    jitter (the attitude about its moving mean over 20 s; a run longer than 20 min: around its largest event after
    the first 10 min, e.g. an eclipse transition), and the amplitude spectrum of the attitude.
    ``boom_hz``, ``control_hz``: frequencies to mark (the boom's first, the controller's). None without the bus's
    attitude columns."""
    from thermoflutter.analysis.signals import ARCSEC_PER_RAD, amplitude_spectrum, jitter

    head, data = read_csv(csv_path)
    theta_v = column(head, data, "bus.attitude_V")
    if theta_v is None or data.shape[0] < 16:
        return None
    theta_w = column(head, data, "bus.attitude_W")
    t = data[:, 0]
    plt = pyplot()
    fig, (a_time, a_jit, a_spec) = plt.subplots(3, 1, figsize=(7.0, 8.0))
    scale, unit = (3600.0, "h") if t[-1] - t[0] > 7200.0 else (60.0, "min") if t[-1] - t[0] > 600.0 else (1.0, "s")
    a_time.plot(t / scale, theta_v * ARCSEC_PER_RAD, label=r"$\theta_V$ (sun plane)")
    if theta_w is not None and np.any(theta_w):
        a_time.plot(t / scale, theta_w * ARCSEC_PER_RAD, label=r"$\theta_W$", lw=0.8)
    a_time.set_xlabel(rf"time $t$ ({unit})")
    a_time.set_ylabel(r"attitude $\theta_\mathrm{bus}$ (arcsec)")
    a_time.set_title("Pointing of the spacecraft")
    a_time.legend()
    tj, jv = jitter(t, theta_v, 20.0)
    title = "Jitter: the attitude about its 20 s moving mean"
    if tj.size and tj[-1] - tj[0] > 1200.0:  # a long run: zoom on its largest event after the start's transient
        late = tj > tj[0] + 600.0
        t_event = float(tj[late][np.argmax(np.abs(jv[late]))])
        window = (tj >= t_event - 60.0) & (tj <= t_event + 240.0)
        tj, jv = tj[window], jv[window]
        title += f", around its largest event after 600 s (t = {t_event:.0f} s)"
    a_jit.plot(tj, jv * ARCSEC_PER_RAD, lw=0.8)
    a_jit.set_xlabel(r"time $t$ (s)")
    a_jit.set_ylabel(r"jitter $\theta_V - \overline{\theta_V}^{\,20\,\mathrm{s}}$ (arcsec)")
    a_jit.set_title(title)
    f, amp = amplitude_spectrum(t, theta_v)
    keep = f > 0
    a_spec.loglog(f[keep], np.maximum(amp[keep] * ARCSEC_PER_RAD, 1e-12), lw=0.7)
    for freq, name in ((boom_hz, "boom, first mode"), (control_hz, "attitude control")):
        if freq:
            a_spec.axvline(freq, color="C3" if name.startswith("boom") else "C2", ls="--", lw=0.8, label=name)
    if boom_hz or control_hz:
        a_spec.legend()
    a_spec.set_xlabel(r"frequency $f$ (Hz)")
    a_spec.set_ylabel(r"amplitude of $\theta_V$ (arcsec)")
    a_spec.set_title("Amplitude spectrum of the attitude (Hann window)")
    return save_figure(fig, out)


def plot_comparison(runs: dict[str, Path], out: Path, title: str, periods: dict[str, float] | None = None) -> Path:
    """Tip deflection of several runs; with ``periods`` (s, each run's first bending period) a second panel
    with the oscillation about the quasi-static path, where thermal flutter shows as a growing envelope."""
    from thermoflutter.app.figure_style import LABELS

    plt = pyplot()
    if periods is None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        axes = [ax]
    else:
        fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for label, path in runs.items():
        head, data = read_csv(path)
        tip = column(head, data, "structure.tip_V")
        axes[0].plot(data[:, 0], tip * 100, label=label)
        if periods is not None:
            t_osc, osc = oscillation_about_mean(data[:, 0], tip, periods[label])
            axes[1].plot(t_osc, osc * 100, lw=0.8, label=f"{label} (period {periods[label]:.2f} s)")
    axes[0].set_ylabel(LABELS["tip_V"])
    axes[0].set_title(title)
    if periods is not None:
        axes[1].set_ylabel(LABELS["tip_osc"])
        axes[1].set_title("oscillation about the quasi-static path (moving mean over one period of each run)")
    axes[-1].set_xlabel(LABELS["time"])
    for ax in axes:
        ax.legend()
    return save_figure(fig, out)


def plot_modes(rows: list[dict], out: Path) -> Path:
    """The natural frequencies (Hz, log scale: markers, each with its value) of the modes in ``rows``
    (``thermoflutter modes``), coloured by type."""
    from thermoflutter.app.figure_style import LABELS

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    colors = {"lateral": "C0", "transverse": "C1", "torsion": "C2", "extension": "C3"}
    for r in rows:
        f = r["frequency_hz"]
        ax.plot(r["index"], f, "o", ms=7, color=colors.get(r["type"], "C7"), label=r["type"])
        ax.annotate(f"{f:.4g} Hz", (r["index"], f), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_xticks([r["index"] for r in rows])
    ax.set_xlim(0.5, max(r["index"] for r in rows) + 0.9)
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles, strict=False))
    ax.legend(uniq.values(), uniq.keys())
    ax.set_yscale("log")
    ax.set_xlabel(LABELS["mode"])
    ax.set_ylabel(LABELS["frequency_hz"])
    ax.set_title("Natural frequencies of the boom")
    return save_figure(fig, out)


def plot_ring(csv_path: Path, out: Path, times: tuple[float, ...] = (60.0,)) -> Path | None:
    """Temperature around the mid-span cross section at the given times (cf. Ko & Kim Fig. 5c)."""
    from thermoflutter.app.figure_style import LABELS

    head, data = read_csv(csv_path)
    cols = [i for i, h in enumerate(head) if h.startswith("thermal.T_ring[")]
    if not cols:
        return None
    plt = pyplot()
    n = len(cols)
    phi = np.degrees(2 * np.pi * np.arange(n) / n)
    fig, ax = plt.subplots(figsize=(7, 4))
    for tq in times:
        k = int(np.argmin(np.abs(data[:, 0] - tq)))
        ax.plot(
            np.append(phi, 360.0),
            np.append(data[k, cols], data[k, cols[0]]),
            marker="o",
            ms=3,
            label=f"$t$ = {data[k, 0]:g} s",
        )
    ax.set_xlabel(LABELS["phi_sun_deg"])
    ax.set_ylabel(LABELS["T_wall"])
    ax.set_title("Temperature around the mid-span section (cf. Ko & Kim Fig. 5c)")
    ax.legend()
    return save_figure(fig, out)


def plot_spin_sweep(mu: np.ndarray, ratio: np.ndarray, out: Path) -> Path:
    """Dimensionless rotating-frame frequencies against the dimensionless spin rate (cf. Ko & Kim Fig. 4)."""
    from thermoflutter.app.figure_style import LABELS

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k in range(ratio.shape[1]):
        ax.plot(mu, ratio[:, k], marker="o", ms=2, lw=1, label=f"mode {k + 1}")
    ax.plot(mu, np.abs(1 - mu), "k:", lw=0.8, label=r"$|1 - \mu|$, $1 + \mu$ (axisymmetric beam)")
    ax.plot(mu, 1 + mu, "k:", lw=0.8)
    ax.set_xlabel(LABELS["mu"])
    ax.set_ylabel(LABELS["frequency_ratio"])
    ax.set_title("Frequencies of the spinning beam (cf. Ko & Kim Fig. 4)")
    ax.legend()
    return save_figure(fig, out)
