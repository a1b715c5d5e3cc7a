"""The command line's summaries (issue 15): a handful of significant digits, aligned columns, a unit on every row,
never ``-0``; the ``--json`` output keeps every digit."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from thermoflutter.app.tables import columns, number, table, unit_of

TF = [sys.executable, "-m", "thermoflutter.app.cli"]


def _tf(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*TF, *args], capture_output=True, text=True, check=False)


def test_numbers_have_five_significant_digits_and_no_negative_zero() -> None:
    assert number(24.839191281053065) == "24.839"
    assert number(-0.0) == "0" and number(-1e-300 * 1e-300) == "0"
    assert number(0.00056966298) == "0.00056966"
    assert number(True) == "yes" and number(7) == "7" and number(float("nan")) == "nan"
    assert unit_of("tau_s", 1.0) == "s" and unit_of("growth_rate_1_s", 1.0) == "1/s"
    assert unit_of("omega1_rad_s", 1.0) == "rad/s" and unit_of("T_mean_K", 1.0) == "K" and unit_of("kappa", 0.1) == "1"
    assert unit_of("stable", False) == "-"


def test_tables_align_their_columns() -> None:
    text = table([("a", 1.5, "s"), ("longer name", -12345.678, "1/s")])
    lines = text.splitlines()
    assert [len(line.split()) for line in lines] == [3, 4]
    assert len({line.index(" s") if line.endswith(" s") else line.index(" 1/s") for line in lines}) == 1
    grid = columns(["mode", "f (Hz)", "type"], [[1, 0.190012345, "lateral"], [12, 2.9, "torsion"]])
    head, *rows = grid.splitlines()
    assert rows[0].index("0.19001") + len("0.19001") == rows[1].index("2.9") + len("2.9")  # right-aligned numbers


def test_the_stability_summary_is_a_table_with_units_and_the_json_keeps_every_digit(dist: Path) -> None:
    ssp = str(dist / "hst_coupled.ssp")
    text = _tf("stability", ssp, "--set", "thermal.beta=80deg")
    assert text.returncode == 0, text.stderr
    rows = [line.split() for line in text.stdout.splitlines()[1:] if line.startswith("  ") and "->" not in line]
    assert len(rows) >= 15 and all(len(r) == 3 for r in rows)  # name, value, unit on every row
    ends = {line.index(r[1]) + len(r[1]) for line, r in zip(text.stdout.splitlines()[1:], rows, strict=False)}
    assert len(ends) == 1  # the values right-aligned in one column
    values = {r[0]: r for r in rows}
    assert values["tau_s"][2] == "s" and values["growth_rate_1_s"][2] == "1/s" and values["kappa"][2] == "1"
    numbers = [r[1] for r in rows if r[1] not in ("yes", "no", "stable", "neutral", "unstable")]
    assert all(len(v.replace("-", "").replace(".", "").lstrip("0").split("e")[0]) <= 5 for v in numbers)
    assert values["verdict"][1] == values["full_model_verdict"][1] == "unstable"
    full = json.loads(_tf("stability", ssp, "--set", "thermal.beta=80deg", "--json").stdout)
    assert len(repr(full["tau_s"])) > 12  # every digit
    assert abs(float(values["tau_s"][1]) / full["tau_s"] - 1) < 5e-5


def test_the_run_summary_is_a_table_with_units(dist: Path, tmp_path: Path) -> None:
    p = _tf("run", str(dist / "hst_coupled.ssp"), "--stop", "0.5", "--step", "0.1", "--out", str(tmp_path / "r.csv"))
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].startswith("completed: gauss-seidel coupling; results in")
    table_rows = {" ".join(line.split()[:-2]): line.split()[-2:] for line in lines[1:10]}
    assert table_rows["macro steps"] == ["5", "-"] and table_rows["reached time"] == ["0.5", "s"]
    assert table_rows["wall time per step without the setup"][1] == "ms"
    assert table_rows["peak |tip_V|"][1] == "m"
    timing = next(i for i, line in enumerate(lines) if line.startswith("where the time went"))
    assert "time (s)" in lines[timing] and "per step (ms)" in lines[timing] and "share (%)" in lines[timing]
