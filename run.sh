#!/usr/bin/env bash
# Quick start, main job: set up .venv, run the paper analysis (reports/paper/), train PPO on the
# default config, the generalist (runs/default/), evaluate it against the analytic baselines on
# the held-out suite (reports/heldout/: every condition, the worst case per policy, the heat
# map) and on its own training distribution's held-out seeds (reports/default/), then size the
# motors over the wearer grid with the trained policy's demand beside it (reports/sizing/).
# Idempotent, and safe to kill at any point: run again, it resumes an interrupted training from
# its newest checkpoint (train.py --resume finishes a run that had trained its budget without
# training again) and writes the reports anew.
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
py=.venv/bin/python
"$py" -m exo_rl.studies.paper --out reports/paper
run=runs/default
if [ -f "$run/config.yaml" ]; then
  echo "[run.sh] $run holds a run: resuming it (delete the folder to train again)"
  "$py" train.py --config configs/base.yaml --out "$run" --resume
else
  "$py" train.py --config configs/base.yaml --out "$run"
fi
"$py" evaluate.py --run "$run" --suite configs/eval/heldout.yaml --out reports/heldout
"$py" evaluate.py --run "$run" --out reports/default
"$py" -m exo_rl.studies.sizing --config configs/base.yaml --run "$run" --out reports/sizing
