"""The env's drawn wearers: one model per wearer, built from its episode's config, kept."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from exo_rl.body.anthropometry import segment_parameters, wearer_body
from exo_rl.config.loader import load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.observations import FITTING_NAMES
from exo_rl.sim.builder import build_model

ROOT = Path(__file__).resolve().parents[2]


def _generalist():
    return load_run_config(ROOT / "configs" / "base.yaml").env


def test_each_episode_draws_a_wearer_and_its_model_is_built_from_it():
    env = ExoAssistEnv(_generalist())
    seen = set()
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        episode = env.episode_config
        seen.add((episode.wearer.height_m, episode.wearer.mass_kg, episode.support.mode))
        fresh = build_model(episode, env.physics.impairment)
        np.testing.assert_array_equal(env.model.body_mass, fresh.body_mass)
        np.testing.assert_array_equal(env.model.actuator_forcerange, fresh.actuator_forcerange)
        assert env.model.opt.timestep == fresh.opt.timestep
        # the observation's fitting is the episode's: stature, mass, links, stride, side
        fitting = dict(zip(FITTING_NAMES, obs[env.layout.slices["fitting"]], strict=True))
        seg = segment_parameters(wearer_body(episode.wearer))
        np.testing.assert_allclose(fitting["stature_m"], episode.wearer.height_m, rtol=1e-6)
        np.testing.assert_allclose(fitting["mass_kg"], episode.wearer.mass_kg, rtol=1e-6)
        np.testing.assert_allclose(fitting["thigh_link_m"], seg.thigh.length_m, rtol=1e-6)
        np.testing.assert_allclose(fitting["stride_time_s"], env.gait.period_s, rtol=1e-6)
        side = 1.0 if env.physics.impairment.side == "left" else -1.0
        assert fitting["impaired_side_left"] == side
        assert fitting["overground"] == float(episode.support.mode == "overground")
    assert len(seen) == 6


def test_a_wearer_drawn_again_takes_its_kept_model():
    env = ExoAssistEnv(_generalist())
    env.reset(seed=11)
    model, builds = env.model, env.wearers.builds
    env.reset(seed=12)
    assert env.model is not model and env.wearers.builds == builds + 1
    env.reset(seed=11)  # the same draw: the same wearer and impairment
    assert env.model is model and env.wearers.builds == builds + 1
    first = env.step(np.zeros(4, np.float32))[0]
    again = ExoAssistEnv(_generalist())
    again.reset(seed=11)  # a fresh env builds it anew and steps the same
    np.testing.assert_array_equal(again.step(np.zeros(4, np.float32))[0], first)


def test_the_cache_holds_at_most_its_size(monkeypatch):
    monkeypatch.setattr("exo_rl.envs.wearers.MODEL_CACHE_SIZE", 3)
    env = ExoAssistEnv(_generalist())
    for seed in range(6):
        env.reset(seed=seed)
        assert len(env.wearers) <= 3
    assert isinstance(env.model, mujoco.MjModel)
