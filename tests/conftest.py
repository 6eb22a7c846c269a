"""Shared fixtures: where the OpenSim Gait2354 trial lives (tests using it skip without it)."""

from __future__ import annotations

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
