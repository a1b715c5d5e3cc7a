#!/usr/bin/env bash
# API reference and documentation site: docs/gen_api.py writes docs/api/*.md (one page per package, from the
# source tree; git-ignored), then mkdocs builds the site into site/ (git-ignored), failing on any warning.
# Usage: bash scripts/docs.sh [extra mkdocs build options, e.g. --site-dir /tmp/site]
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
"$PY" docs/gen_api.py
"$PY" -m mkdocs build --strict "$@"
