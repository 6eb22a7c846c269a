"""Property-based fuzz of what the loader accepts: every environment key drawn within its
declared bounds (boundaries included), hostile actions, and the environment must hold: no
exception, finite observations and rewards, and every early end named."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import ROOT
from fuzz_strategies import (
    FUZZ,
    SUITE,
    _in_range_value,
    as_yaml_mapping,
    in_range_env,
    leaf_paths,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.sim.checks import check_env

SMOKE = ROOT / "configs" / "smoke.yaml"
ACTIONS = st.lists(
    st.one_of(
        st.floats(-1.0, 1.0),
        st.sampled_from([-1.0, 1.0, 0.0, -1e6, 1e6, 1e300, -1e300]),
        st.floats(allow_nan=False, allow_infinity=False),
    ),
    min_size=4,
    max_size=4,
)
STEPS = {"taken": 0, "episodes": 0, "refused": 0}


@pytest.fixture(scope="module", autouse=True)
def _fuzz_count():
    """Prints how much the fuzz covered (``pytest -s``): steps, episodes, refused configs."""
    yield
    print(f"\nenv fuzz: {STEPS}")


def _walk(tmp_path: Path, overrides: dict, actions: list[list[float]], seed: int) -> None:
    path = tmp_path / "fuzzed.yaml"
    path.write_text(f"extends: {SMOKE}\n{yaml.safe_dump(as_yaml_mapping(overrides))}")
    try:
        run = load_run_config(path)
        check_env(run.env, str(path))
    except ConfigError:
        STEPS["refused"] += 1
        return
    env = ExoAssistEnv(run.env)
    obs, _ = env.reset(seed=seed)
    assert np.all(np.isfinite(obs))
    STEPS["episodes"] += 1
    n = env.action_space.shape[0]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(np.asarray(action[:n]))
        STEPS["taken"] += 1
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert env.observation_space.contains(obs)
        if terminated:
            assert info["failure"] or info["physics_error"], info
        if terminated or truncated:
            obs, _ = env.reset()
            assert np.all(np.isfinite(obs))
            STEPS["episodes"] += 1


@settings(SUITE, max_examples=12)
@given(
    overrides=in_range_env(),
    actions=st.lists(ACTIONS, min_size=1, max_size=40),
    seed=st.integers(0, 2**32 - 1),
)
def test_what_the_checks_accept_the_env_holds(tmp_path, overrides, actions, seed):
    _walk(tmp_path, overrides, actions, seed)


@pytest.mark.slow
@settings(FUZZ, max_examples=1000)
@given(
    overrides=in_range_env(keys=10),
    actions=st.lists(ACTIONS, min_size=50, max_size=300),
    seed=st.integers(0, 2**32 - 1),
)
def test_what_the_checks_accept_the_env_holds_deep(tmp_path, overrides, actions, seed):
    _walk(tmp_path, overrides, actions, seed)


def test_every_env_key_has_a_strategy_within_its_bounds():
    """The fuzzing above draws a few keys per example: a key with no strategy would fail
    only when drawn (``do_no_harm_band_deg`` did, one run in many)."""
    for path in leaf_paths(EnvConfig):
        model: Any = EnvConfig
        for key in path[:-1]:
            model = model.model_fields[key].annotation
        _in_range_value(path[-1], model.model_fields[path[-1]])  # raises for a missing one
