"""Shared fixtures: where the OpenSim Gait2354 trial lives (tests using it skip without it),
and running the repository's command-line scripts."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from exo_rl.gait.refit import DATA_ENV_VAR, find_trial_dir


@pytest.fixture(scope="session")
def opensim_dir() -> Path:
    """Folder of the OpenSim trial (beside the checkout, or ``$EXO_RL_OPENSIM_DIR``)."""
    folder = find_trial_dir()
    if folder is None:
        pytest.skip(f"OpenSim trial folder not found (../shared/data/... or ${DATA_ENV_VAR})")
    return folder


ROOT = Path(__file__).resolve().parents[1]


def run_script(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    """Runs ``python <repo>/<script> args`` from the repository root; captures its output."""
    return _run([str(ROOT / script), *args])


def run_module(module: str, *args: str) -> subprocess.CompletedProcess[str]:
    """Runs ``python -m <module> args`` from the repository root; captures its output."""
    return _run(["-m", module, *args])


def _run(argv: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run folder of configs/smoke.yaml trained for 512 steps (a final agent, no best one)."""
    from exo_rl.config.loader import load_run_config
    from exo_rl.training.trainer import train

    run = load_run_config(
        ROOT / "configs" / "smoke.yaml",
        ["train.total_timesteps=512", "train.eval_every_steps=100000"],
    )
    return train(run, tmp_path_factory.mktemp("runs") / "smoke", argv=["test"]).run_dir
