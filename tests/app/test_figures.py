"""Every figure the product draws (issue 15): it is written, it has labelled axes with units, it uses the one style
(thermoflutter.app.figure_style) and it draws what its data say: the sweep map's colour at an unstable point is on
the red (growing) side and at a damped point on the blue side, failed points are marked, the axes are in the grid's
units (log for a geometric grid); the run plots' lines are the CSV's columns; the coupling history shows the passes,
the final residual against rtol and, only when the steps vary, the step size."""

from __future__ import annotations

import csv
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim_master import StepRecord
from thermoflutter.analysis.stability import critical_damping
from thermoflutter.app import plotting
from thermoflutter.app.observers import CouplingHistory
from thermoflutter.app.sweep import geometric, map_annotations, plot_sweep

UNIT = re.compile(r"\(([^()]|\([^()]*\))+\)")  # a "(unit)" somewhere in the label


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> list:
    """The figures saved during a test (captured before save_figure closes them), each checked for its file."""
    figures: list = []
    original = plotting.save_figure

    def capture(fig, out):
        figures.append(fig)
        path = original(fig, out)
        assert path.exists() and path.stat().st_size > 5000, path
        return path

    monkeypatch.setattr(plotting, "save_figure", capture)
    return figures


def _check_axes(fig) -> None:
    """Every data axis of ``fig`` has an x and a y label with a unit, in the style's font."""
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>":
            assert UNIT.search(ax.get_ylabel()), ax.get_ylabel()
            continue
        assert UNIT.search(ax.get_ylabel()), ax.get_ylabel()
        if ax.get_xlabel() or not _shares_x(fig, ax):
            assert UNIT.search(ax.get_xlabel()), ax.get_xlabel()
        assert ax.yaxis.label.get_fontname() == "STIXGeneral"


def _shares_x(fig, ax) -> bool:
    return any(other is not ax and ax.get_shared_x_axes().joined(ax, other) for other in fig.axes)


def _write_sweep(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _criterion_rows(failed: tuple[str, str] | None = None) -> list[dict]:
    """A criterion-mode CSV of a 4 x 3 (beta in deg, geometric zeta) grid: sigma = 1e-3 sin(beta) - 0.3 zeta."""
    rows = []
    for beta in ("10deg", "30deg", "50deg", "80deg"):
        for zeta in ("0.0001", "0.001", "0.01"):
            b, z = math.radians(float(beta[:-3])), float(zeta)
            ok = (beta, zeta) != failed
            rows.append(
                {
                    "thermal.beta": beta,
                    "structure.zeta": zeta,
                    "kappa": 0.0337,
                    "eta": 0.0338 * math.sin(b),
                    "growth_rate_1_s": 1e-3 * math.sin(b) - 0.3 * z if ok else "",
                    "status": "ok" if ok else "failed: Newton diverged (test)",
                }
            )
    return rows


def _cell_rgba(ax, x: float, y: float):
    mesh = next(c for c in ax.collections if c.__class__.__name__ == "QuadMesh")
    xs, ys = np.unique([10.0, 30.0, 50.0, 80.0]), np.unique([1e-4, 1e-3, 1e-2])
    value = mesh.get_array().reshape(ys.size, xs.size)[np.searchsorted(ys, y), np.searchsorted(xs, x)]
    return value, mesh.cmap(mesh.norm(value))


def test_the_sweep_map_colours_growth_red_and_decay_blue(drawn, tmp_path: Path, dist: Path) -> None:
    csv_path = tmp_path / "sweep.csv"
    _write_sweep(csv_path, _criterion_rows(failed=("50deg", "0.001")))
    units, boundary = map_annotations(
        str(dist / "hst_coupled.ssp"), [], csv_path, "thermal.beta", "structure.zeta", "criterion"
    )
    plot_sweep(csv_path, tmp_path / "map.png", "thermal.beta", "structure.zeta", "growth_rate_1_s", units, boundary)
    fig = drawn[-1]
    _check_axes(fig)
    ax = fig.axes[0]
    assert "deg" in ax.get_xlabel() and r"\beta" in ax.get_xlabel()  # the unit the grid was given in
    assert ax.get_xscale() == "linear" and ax.get_yscale() == "log"  # zeta is geometric
    value, (r, _g, b, _a) = _cell_rgba(ax, 80.0, 1e-4)  # sigma = +9.5e-4: growing
    assert value > 0 and r > 2 * b  # the red side of RdBu_r
    value, (r, _g, b, _a) = _cell_rgba(ax, 10.0, 1e-2)  # sigma = -2.8e-3: damped
    assert value < 0 and b > 2 * r  # the blue side
    mesh = next(c for c in ax.collections if c.__class__.__name__ == "QuadMesh")
    assert np.ma.getmaskarray(mesh.get_array()).reshape(3, 4)[1, 2]  # the failed point's cell is left grey
    failed = next(line for line in ax.lines if line.get_label() == "failed point")
    assert failed.get_xdata().tolist() == [50.0] and failed.get_ydata().tolist() == [0.001]
    curve = next(line for line in ax.lines if "eq. (15)" in line.get_label())
    expected = [critical_damping(0.0337, 0.0338 * math.sin(math.radians(d))) for d in (10, 30, 50, 80)]
    assert np.allclose(curve.get_xdata(), [10, 30, 50, 80]) and np.allclose(curve.get_ydata(), expected, rtol=1e-12)
    assert units == {"thermal.beta": "rad", "structure.zeta": "1"}


def test_a_one_axis_sweep_is_a_line_with_its_failed_points_marked(drawn, tmp_path: Path) -> None:
    rows = [r for r in _criterion_rows(failed=("30deg", "0.001")) if r["structure.zeta"] == "0.001"]
    for r in rows:
        del r["structure.zeta"]
    csv_path = tmp_path / "line.csv"
    _write_sweep(csv_path, rows)
    plot_sweep(csv_path, tmp_path / "line.png", "thermal.beta", None, "growth_rate_1_s", {"thermal.beta": "rad"})
    fig = drawn[-1]
    _check_axes(fig)
    ax = fig.axes[0]
    line = ax.lines[0]
    assert line.get_xdata().tolist() == [10.0, 30.0, 50.0, 80.0]
    assert np.isnan(line.get_ydata()[1]) and line.get_ydata()[3] == pytest.approx(
        1e-3 * math.sin(math.radians(80)) - 3e-4
    )
    assert next(x for x in ax.lines if x.get_label() == "failed point").get_xdata().tolist() == [30.0]


def test_geometric_grids_are_recognized() -> None:
    assert geometric(np.array([1e-4, 2e-4, 4e-4, 8e-4]))
    assert geometric(np.array([1e-4, 1e-2]))
    assert not geometric(np.array([10.0, 20.0, 30.0]))
    assert not geometric(np.array([-1.0, 1.0, 3.0]))


def _history(h: list[float]) -> CouplingHistory:
    history = CouplingHistory()
    t = 0.0
    for k, step in enumerate(h):
        t += step
        residuals = [{"a->b": 1e-3}, {"a->b": 10.0 ** (-9 - k % 3)}]
        history.step(StepRecord(k, t, step, 2 + k % 2, True, residuals), {})
    return history


def test_the_coupling_history_shows_passes_residual_against_rtol_and_varying_steps(drawn, tmp_path: Path) -> None:
    fixed = _history([0.1] * 6)
    plotting.plot_coupling_history(fixed, tmp_path / "fixed.png", rtol=1e-8)
    fig = drawn[-1]
    assert len(fig.axes) == 2  # no step-size panel for equal steps
    _check_axes(fig)
    passes, residual = fig.axes
    assert passes.lines[0].get_ydata().tolist() == [2, 3, 2, 3, 2, 3]
    assert all(float(tick).is_integer() for tick in passes.get_yticks())  # a count has whole-number ticks
    assert residual.get_yscale() == "log"
    assert np.allclose(residual.lines[0].get_ydata(), [1e-9, 1e-10, 1e-11] * 2)
    rtol_line = next(line for line in residual.lines if "rtol" in line.get_label())
    assert np.allclose(rtol_line.get_ydata(), 1e-8)
    plotting.plot_coupling_history(_history([0.1, 0.2, 0.4, 0.2]), tmp_path / "adaptive.png", rtol=1e-8)
    fig = drawn[-1]
    assert len(fig.axes) == 3
    _check_axes(fig)
    assert fig.axes[2].lines[0].get_ydata().tolist() == [0.1, 0.2, 0.4, 0.2]


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory: pytest.TempPathFactory, dist: Path) -> Path:
    out = tmp_path_factory.mktemp("run") / "run.csv"
    cmd = [sys.executable, "-m", "thermoflutter.app.cli", "run", str(dist / "hst_coupled.ssp"), "--stop", "12"]
    subprocess.run([*cmd, "--step", "0.1", "--set", "thermal.beta=80deg", "--out", str(out)], check=True)
    return out


def test_the_run_plots_draw_the_csv(drawn, run_csv: Path, tmp_path: Path) -> None:
    head, data = plotting.read_csv(run_csv)
    figs = plotting.plot_run(run_csv, tmp_path / "r", history=_history([0.1] * 4), rtol=1e-8)
    assert [p.name for p in figs] == ["r_tip.png", "r_temperature.png", "r_ring.png", "r_coupling.png"]
    for fig in drawn:
        _check_axes(fig)
    tip = drawn[0].axes[0].lines[0]
    assert np.array_equal(tip.get_ydata(), plotting.column(head, data, "structure.tip_V") * 100)
    assert "cm" in drawn[0].axes[0].get_ylabel()
    mean_ax, pert_ax = drawn[1].axes
    first = next(i for i, h in enumerate(head) if h.startswith("thermal.T_mean"))
    assert np.array_equal(mean_ax.lines[0].get_ydata(), data[:, first])
    assert r"\bar T" in mean_ax.lines[0].get_label()
    ring = drawn[2].axes[0].lines[-1]  # the last time asked for that the run reached (10 s)
    cols = [i for i, h in enumerate(head) if h.startswith("thermal.T_ring[")]
    k = int(np.argmin(np.abs(data[:, 0] - 10.0)))
    assert np.array_equal(ring.get_ydata()[:-1], data[k, cols]) and ring.get_ydata()[-1] == data[k, cols[0]]


def test_the_comparison_modes_and_spin_charts(drawn, run_csv: Path, tmp_path: Path) -> None:
    other = tmp_path / "copy.csv"
    shutil.copy(run_csv, other)
    plotting.plot_comparison(
        {"coupled": run_csv, "again": other}, tmp_path / "cmp.png", "two runs", {"coupled": 5.26, "again": 5.26}
    )
    fig = drawn[-1]
    _check_axes(fig)
    assert [line.get_label() for line in fig.axes[0].lines] == ["coupled", "again"]
    rows = [
        {"index": i + 1, "frequency_hz": f, "type": t}
        for i, (f, t) in enumerate([(0.19, "lateral"), (0.19, "transverse"), (2.9, "lateral")])
    ]
    plotting.plot_modes(rows, tmp_path / "modes.png")
    fig = drawn[-1]
    _check_axes(fig)
    ax = fig.axes[0]
    assert [line.get_ydata()[0] for line in ax.lines] == [0.19, 0.19, 2.9] and ax.get_yscale() == "log"
    assert [text.get_text() for text in ax.texts] == ["0.19 Hz", "0.19 Hz", "2.9 Hz"]  # markers with their values
    mu = np.linspace(0, 1, 5)
    plotting.plot_spin_sweep(mu, np.column_stack([np.abs(1 - mu), 1 + mu]), tmp_path / "spin.png")
    fig = drawn[-1]
    _check_axes(fig)
    assert np.array_equal(fig.axes[0].lines[1].get_ydata(), 1 + mu)


def test_every_product_figure_module_draws_through_the_one_style() -> None:
    """No module sets fonts, sizes or the backend of its own: they all take pyplot() (figure_style.STYLE)."""
    root = Path(__file__).resolve().parents[2]
    sources = list((root / "src" / "thermoflutter").rglob("*.py")) + [root / "docs" / "make_figures.py"]
    for path in sources:
        text = path.read_text()
        if path.name in ("plotting.py", "figure_style.py"):
            continue
        assert "matplotlib.use(" not in text and "rcParams" not in text, path
        assert "fontsize=" not in text and "grid(alpha" not in text, path  # sizes and grids are the style's
        if "subplots(" in text:
            assert "pyplot()" in text, path


@pytest.mark.parametrize("name", ["table1", "fig4", "fig10", "fig11", "fig15"])
def test_the_papers_figures_have_units_on_every_axis_in_the_one_style(drawn, tmp_path: Path, name: str) -> None:
    """The figures of ``thermoflutter paper`` (the ones computed without a co-simulation; --quick) go through the
    same pyplot() and save_figure as the run plots, with a unit on every axis."""
    from thermoflutter.paper import ITEMS, Context, write_item

    summary = write_item(ITEMS[name], Context(tmp_path, Path("dist"), quick=True))
    assert summary["status"] != "failed" and drawn, summary
    for fig in drawn:
        _check_axes(fig)


def test_a_history_of_exact_fixed_points_says_so_on_its_empty_log_axis(drawn, tmp_path: Path) -> None:
    """An uncoupled system: every final residual is exactly 0, which a log axis cannot show."""
    history = CouplingHistory()
    for k in range(4):
        history.step(StepRecord(k, 0.1 * (k + 1), 0.1, 1, True, [{"a->b": 0.0}]), {})
    plotting.plot_coupling_history(history, tmp_path / "exact.png", rtol=1e-8)
    residual = drawn[-1].axes[1]
    assert any("exactly 0" in text.get_text() for text in residual.texts)


def test_coincident_curves_are_one_line_that_names_them_all() -> None:
    """(An uncoupled boom heats its stations alike: three lines drawn on top of each other hid two of them.)"""
    t = np.linspace(0.0, 1.0, 50)
    base = 280.0 + 5.0 * np.sin(t)
    curves = [("1", base), ("6", base + 1e-6), ("11", base.copy()), ("16", base + 0.5)]
    groups = plotting.coincident_curves(curves)
    assert [labels for labels, _ in groups] == [["1", "6", "11"], ["16"]]
    assert groups[0][1] is base and groups[1][1] is curves[3][1]
    assert plotting.coincident_curves([("1", base), ("6", base + 5.0 * 2e-4)])[1][0] == ["6"]  # 2.4e-4 of the span
    assert plotting.coincident_curves([]) == []


def test_the_temperature_plot_names_coincident_stations_once(drawn, tmp_path: Path) -> None:
    t = np.arange(0.0, 20.0, 0.1)
    heads = ["time [s]", "thermal.T_mean[1] [K]", "thermal.T_mean[6] [K]", "thermal.T_pert[1] [K]"]
    heads += ["thermal.T_pert[6] [K]"]
    rows = np.column_stack([t, 290 + np.sin(t), 290 + np.sin(t), np.cos(t), 2 * np.cos(t)])
    path = tmp_path / "u.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(heads)
        w.writerows(rows.tolist())
    plotting.plot_run(path, tmp_path / "u")
    mean_ax, pert_ax = drawn[0].axes
    assert [line.get_label() for line in mean_ax.lines] == [r"$\bar T$, stations 1, 6 (coincide)"]
    assert [line.get_label() for line in pert_ax.lines] == ["$T_m$, station 1", "$T_m$, station 6"]


def test_a_partial_last_row_is_dropped_when_a_run_csv_is_read(tmp_path: Path) -> None:
    """(A SIGKILL inside a block's write can cut the file at a page boundary, in the middle of a row.)"""
    path = tmp_path / "cut.csv"
    path.write_text("time [s],c.x [m]\n0.0,1.5\n0.1,2.5\n0.2,3")
    head, data = plotting.read_csv(path)
    assert head == ["time [s]", "c.x [m]"] and data.tolist() == [[0.0, 1.5], [0.1, 2.5]]
    path.write_text("time [s],c.x [m]\n0.0,1.5\n")
    assert plotting.read_csv(path)[1].tolist() == [[0.0, 1.5]]
