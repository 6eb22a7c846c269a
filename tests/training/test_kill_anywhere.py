"""A training killed at any moment and run again completes (``run.sh``'s promise).

The run is started and killed with SIGKILL at pseudo-random moments (while it builds its envs,
trains, checkpoints, evaluates or saves), then started again the way ``run.sh`` does: resume
when the folder holds a run, else a fresh start. It must finish with its whole budget, one
progress.csv of well-formed rows and agents that load.
"""

from __future__ import annotations

import csv
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT
from stable_baselines3 import PPO

SMOKE = ROOT / "configs" / "smoke.yaml"
# Long enough that several kills fall inside the run (a session trains about 3k steps/s).
STEPS = 16384
SETS = [
    "--set", f"train.total_timesteps={STEPS}",
    "--set", "train.checkpoint_every_steps=1024",
    "--set", "train.eval_every_steps=2048",
]  # fmt: skip


def _start(out: Path) -> subprocess.Popen[str]:
    resume = ["--resume"] if (out / "config.yaml").exists() else []
    argv = [sys.executable, str(ROOT / "train.py"), "--config", str(SMOKE), "--out", str(out)]
    return subprocess.Popen(
        [*argv, *SETS, *resume], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_killed_at_random_moments_and_run_again_it_completes(tmp_path, seed):
    out = tmp_path / "run"
    rng = random.Random(seed)
    kills = 0
    for _ in range(10):
        proc = _start(out)
        time.sleep(rng.uniform(0.5, 8.0))
        if proc.poll() is not None:
            break
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
    proc = _start(out)
    _, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 0, stderr[-3000:]
    assert kills >= 3  # the moments fell during the run, not after it
    assert PPO.load(out / "final_model.zip").num_timesteps == STEPS
    rows = list(csv.reader((out / "logs" / "progress.csv").open()))
    assert rows and all(len(row) == len(rows[0]) for row in rows)
    for which in ("best", "final"):
        PPO.load(out / f"{which}_model.zip")
