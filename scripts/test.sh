#!/usr/bin/env bash
# Set up the environment and run the checks and the test suite: ruff (lint and format), mypy (strict on the numerics and the
# master), the API docs build, pytest. A run that collects no tests fails (pytest exits 5).
# scripts/test.sh --all runs the tests marked slow at full length (CI runs them in a reduced form).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup_env.sh test
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/mypy -p parameter_schema -p thermal_fe -p beam_fe -p bus_dynamics -p cosim_master
bash scripts/docs.sh
.venv/bin/python -m pytest --durations=15 "$@"
