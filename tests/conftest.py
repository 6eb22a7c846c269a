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
