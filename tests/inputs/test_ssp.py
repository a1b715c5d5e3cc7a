"""SSP files: the committed sources are current, and the built archives validate against the SSP 1.0
schemas (SSD through fmpy, SSV through the SSV schema)."""

from __future__ import annotations

import zipfile
from pathlib import Path

from fmpy.ssp.ssd import read_ssd

from thermoflutter.app.build import DEFAULT_ELEMENTS, hst_system, source_root
from thermoflutter.app.cli import validate_ssv_files
from thermoflutter.io.ssp import read_ssv, system_to_ssd

ROOT = source_root()


def test_committed_ssd_sources_match_the_generator() -> None:
    for name, fmu in (("hst_coupled", "thermal.fmu"), ("hst_uncoupled", "thermal_uncoupled.fmu")):
        text = (ROOT / "ssp" / f"{name}.ssd").read_text()
        assert text == system_to_ssd(hst_system(fmu, DEFAULT_ELEMENTS + 1, name)), (
            "ssp/ is stale: run `thermoflutter build --write-sources`"
        )


def test_committed_parameter_sets_are_the_solver_defaults() -> None:
    from beam_fe import BeamParams
    from thermal_fe import ThermalParams

    th = read_ssv((ROOT / "ssp" / "hst_thermal.ssv").read_bytes())
    st = read_ssv((ROOT / "ssp" / "hst_structure.ssv").read_bytes())
    # paper Table 2 (Thornton & Kim's HST data)
    assert th["alpha_s"] == 0.5 and th["alpha_T"] == 1.692e-5 and th["S0"] == 1350.0 and th["epsilon"] == 0.13
    assert th["c"] == 502.0 and th["rho"] == 7010.0 and th["h"] == 2.35e-4 and th["k"] == 16.61
    assert th["R"] == 1.092e-2 and th["L"] == 5.91 and th["T0"] == 290.0 and th["T_med"] == 0.0
    assert st["E"] == 1.93e11 and st["tip_mass"] == 1.734 and st["nu"] == 0.3 and st["L"] == th["L"]
    assert ThermalParams().S0 == th["S0"] and BeamParams().tip_mass == st["tip_mass"]


def test_built_archives_validate_against_the_ssp_schemas(dist: Path, tmp_path: Path) -> None:
    for name in ("hst_coupled", "hst_uncoupled"):
        ssd = read_ssd(str(dist / f"{name}.ssp"), validate=True)
        assert {c.name for c in ssd.system.elements} == {"thermal", "structure"}
        assert len(ssd.system.connections) == 5 * (DEFAULT_ELEMENTS + 1)
        with zipfile.ZipFile(dist / f"{name}.ssp") as z:
            z.extractall(tmp_path / name)
        assert validate_ssv_files(sorted((tmp_path / name / "resources").glob("*.ssv"))) == []
