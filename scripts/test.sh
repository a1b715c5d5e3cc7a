#!/usr/bin/env bash
# Set up the environment and run the test suite (lint + pytest). A run that collects no tests fails
# (pytest exits 5).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup_env.sh test
.venv/bin/ruff check .
.venv/bin/python -m pytest "$@"
