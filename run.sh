#!/usr/bin/env bash
# Quick start, main job: set up .venv, then run the paper analysis (writes reports/paper/).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
exec .venv/bin/python -m exo_rl.paper --out reports/paper "$@"
