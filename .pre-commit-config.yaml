# Checks run by `git commit` after `.venv/bin/pre-commit install`, or by hand:
#   .venv/bin/pre-commit run --all-files
# Local hooks on the project's venv (.venv, the versions of pyproject's [dev]/[test] extras): nothing is
# downloaded, and ruff/mypy read their configuration from pyproject.toml as on the command line.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (lint)
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]

      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --force-exclude
        language: system
        types_or: [python, pyi]

      - id: mypy
        name: mypy (strict packages)
        entry: .venv/bin/mypy -p parameter_schema -p thermal_fe -p beam_fe -p bus_dynamics -p cosim_master
        language: system
        # mypy checks the packages as a whole (imports across modules), so it gets no file names
        pass_filenames: false
        types_or: [python, pyi]
