"""`thermoflutter build` from an installed wheel: every source file the build reads is in the copy the wheel
carries (thermoflutter/_project, links to the checkout's folders) and is matched by the package-data patterns
of pyproject.toml, so that the build does not need the source tree. (Checked by hand from a non-editable
install in an empty folder: build, validate and paper fig16 exit 0.)"""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

from thermoflutter.app.build import COMPOSITE_SYSTEMS, RECIPES, _declared_dependencies, fmu_requirements, ssv_sources

ROOT = Path(__file__).resolve().parents[2]
PROJECT = ROOT / "src" / "thermoflutter" / "_project"


def _needed() -> list[str]:
    """Every file below the source root that the build (and the stability maps) read."""
    files: list[str] = []
    for recipe in RECIPES.values():
        files += [recipe.script, *recipe.extra_scripts]
        for pkg in recipe.packages:
            files += [str(p.relative_to(ROOT)) for p in (ROOT / pkg).glob("*.py")]
    files += ["fmus/native/fmu_loader.c", "fmus/native/fmi2_api.h"]
    for pset in ("hst", *COMPOSITE_SYSTEMS):
        files += [str(p.relative_to(ROOT)) for p in ssv_sources(ROOT, pset).values()]
    files += list(COMPOSITE_SYSTEMS.values())
    files += [str(p.relative_to(ROOT)) for p in (ROOT / "examples" / "sections").glob("*.toml")]
    return sorted(set(files))


def test_the_wheel_carries_every_file_the_build_reads() -> None:
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"][
        "thermoflutter"
    ]
    needed = _needed()
    assert len(needed) > 40
    for rel in needed:
        copy = PROJECT / rel
        assert copy.is_file() and copy.read_bytes() == (ROOT / rel).read_bytes(), rel
        assert any(fnmatch.fnmatch(f"_project/{rel}", p) for p in patterns), rel


def test_the_fmu_requirements_come_from_the_installed_metadata_without_pyproject(tmp_path: Path) -> None:
    """Without pyproject.toml (an installed wheel) the FMUs' requirements.txt has the same ranges."""
    from_checkout = fmu_requirements(ROOT).splitlines()[-2:]
    from_metadata = fmu_requirements(tmp_path).splitlines()[-2:]
    norm = [sorted(r.replace("numpy", "").replace("scipy", "").split(",")) for r in from_checkout]
    assert [sorted(r.replace("numpy", "").replace("scipy", "").split(",")) for r in from_metadata] == norm
    assert {d.split("<")[0].split(">")[0] for d in _declared_dependencies(tmp_path)} >= {"numpy", "scipy"}
