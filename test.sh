#!/usr/bin/env bash
# Quick start, tests: set up .venv, then lint, type-check and run the test suite.
# Extra arguments go to pytest (e.g. `bash test.sh -m slow` for the deeper checks).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/mypy
exec .venv/bin/python -m pytest -n 2 "$@"
