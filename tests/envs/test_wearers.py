"""The env's drawn wearers: one model per wearer, built from its episode's config, kept."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from exo_rl.body.anthropometry import WearerBody, segment_parameters, wearer_body
from exo_rl.body.exo import (
    ExoskeletonFitError,
    check_fits_exoskeleton,
    draw_fitted_env,
    fits_exoskeleton,
)
from exo_rl.config.draw import draw_env
from exo_rl.config.loader import load_run_config
from exo_rl.config.section import fixed_choice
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


def _proportions(thigh=(0.88, 1.04), shank=(0.94, 1.04)):
    wearer = _generalist().wearer.model_copy(
        update={"thigh_length_scale": thigh, "shank_length_scale": shank}
    )
    return _generalist().model_copy(update={"wearer": wearer})


def test_drawn_proportions_give_wearers_the_exoskeleton_fits():
    """Each episode's thigh and shank: the table's times its drawn scales, one Table 1 fits;
    the draws it does not fit are drawn again, and the rest are drawn as draw_env draws."""
    cfg = _proportions()
    env = ExoAssistEnv(cfg)
    scales = []
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        w = env.episode_config.wearer
        scales.append((w.thigh_length_scale, w.shank_length_scale))
        sex, name = fixed_choice(w.sex, "sex"), fixed_choice(w.table, "table")
        table = segment_parameters(WearerBody(w.height_m, w.mass_kg, sex, name))
        seg = env.physics.plan.segments
        assert seg.thigh.length_m == pytest.approx(w.thigh_length_scale * table.thigh.length_m)
        assert seg.shank.length_m == pytest.approx(w.shank_length_scale * table.shank.length_m)
        check_fits_exoskeleton(seg)
        fitting = dict(zip(FITTING_NAMES, obs[env.layout.slices["fitting"]], strict=True))
        np.testing.assert_allclose(fitting["thigh_link_m"], seg.thigh.length_m, rtol=1e-6)
        np.testing.assert_allclose(fitting["shank_link_m"], seg.shank.length_m, rtol=1e-6)
    assert len(set(scales)) == 8 and all(0.88 <= a <= 1.04 and 0.94 <= b <= 1.04 for a, b in scales)
    # the rejection: the draws in order from one generator, the first that fits kept
    rng, again = np.random.default_rng(3), np.random.default_rng(3)
    kept, rejected = draw_fitted_env(cfg, rng), 0
    while not fits_exoskeleton((first := draw_env(cfg, again)).wearer):
        rejected += 1
    assert first == kept
    rng = np.random.default_rng(4)
    draws = [draw_env(cfg, rng).wearer for _ in range(400)]
    fit = np.mean([fits_exoskeleton(w) for w in draws])
    assert 0.55 < fit < 0.8  # the generalist's ranges: a third drawn again (fitting_fraction)


def test_fixed_proportions_draw_what_draw_env_draws():
    cfg = _generalist()  # scales fixed at 1: every draw fits, none drawn again
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    for _ in range(20):
        assert draw_fitted_env(cfg, a) == draw_env(cfg, b)


def test_a_config_whose_wearers_never_fit_is_named():
    cfg = _proportions(thigh=(0.80, 0.81))  # a thigh too short for Table 1 at every stature
    with pytest.raises(ExoskeletonFitError, match=r"none of 200 wearers .*thigh_length_scale"):
        draw_fitted_env(cfg, np.random.default_rng(0))
