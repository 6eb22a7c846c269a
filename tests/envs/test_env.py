import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from exo_rl.config.env import EnvConfig
from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs import ENV_ID
from exo_rl.envs.exo_assist import ExoAssistEnv

SUSPENDED = EnvConfig(support={"mode": "suspended"})


@pytest.fixture(scope="module")
def env():
    e = ExoAssistEnv()
    yield e
    e.close()


def _rollout(env, seed, n_steps, action_seed=0):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for _ in range(n_steps):
        obs, reward, terminated, truncated, _ = env.step(
            env.action_space.sample() * 0
            + rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        )
        trace.append(obs)
        trace.append(np.array([reward], np.float32))
        if terminated or truncated:
            obs, _ = env.reset()
            trace.append(obs)
    return np.concatenate(trace)


def test_gymnasium_check_env_passes_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(ExoAssistEnv(), skip_render_check=True)


def test_sb3_check_env_passes_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(ExoAssistEnv(), warn=True)


def test_registered_and_vectorisable():
    env = gym.make(ENV_ID, config=SUSPENDED)
    assert isinstance(env.unwrapped, ExoAssistEnv)
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync", config=SUSPENDED)
    obs, _ = venv.reset(seed=1)
    obs, reward, *_ = venv.step(np.zeros((2, 4), np.float32))
    assert obs.shape == (2, env.observation_space.shape[0]) and reward.shape == (2,)
    venv.close()


def test_same_seed_gives_bit_identical_trajectories_over_500_steps():
    a = _rollout(ExoAssistEnv(), seed=7, n_steps=500)
    b = _rollout(ExoAssistEnv(), seed=7, n_steps=500)
    np.testing.assert_array_equal(a, b)
    c = _rollout(ExoAssistEnv(), seed=8, n_steps=20)
    assert not np.array_equal(a[: c.size], c)


def test_pickle_round_trip_gives_the_same_episode():
    env = ExoAssistEnv(SUSPENDED)
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(_rollout(env, 3, 50), _rollout(clone, 3, 50))


def test_bad_actions_raise_and_out_of_range_actions_are_clipped(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0], np.float32))
    first = ExoAssistEnv(SUSPENDED)
    second = ExoAssistEnv(SUSPENDED)
    first.reset(seed=5)
    second.reset(seed=5)
    big = first.step(np.array([5.0, -7.0, 1.0, 0.5], np.float32))[0]
    unit = second.step(np.array([1.0, -1.0, 1.0, 0.5], np.float32))[0]
    np.testing.assert_array_equal(big, unit)


def test_reward_terms_add_up_exactly(env):
    env.reset(seed=2)
    rng = np.random.default_rng(2)
    for _ in range(50):
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        assert reward == sum(info[f"reward_{name}"] for name in TERM_NAMES)
        assert all(info[f"raw_{name}"] >= 0.0 for name in TERM_NAMES)
        if terminated or truncated:
            env.reset()


def test_random_actions_never_give_non_finite_observations():
    env = ExoAssistEnv()
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(150):
            obs, reward, terminated, truncated, _ = env.step(
                rng.uniform(-1, 1, 4).astype(np.float32)
            )
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)
            assert env.observation_space.contains(obs)
            if terminated or truncated:
                break


def test_injected_instability_ends_the_episode_with_a_flag_and_reset_is_clean():
    env = ExoAssistEnv(SUSPENDED)
    env.reset(seed=0)
    env.data.qvel[env.physics.index.dof[0, 1]] = 1e12  # a diverged knee
    obs, reward, terminated, truncated, info = env.step(np.zeros(4, np.float32))
    assert terminated and not truncated
    assert info["physics_error"].startswith("mjWARN_BAD")  # BADQVEL, BADQACC or BADQPOS
    assert np.all(np.isfinite(obs)) and reward == 0.0
    obs, _ = env.reset(seed=0)
    obs, _, terminated, _, info = env.step(np.zeros(4, np.float32))
    assert not terminated and info["physics_error"] == "" and np.all(np.isfinite(obs))


def test_a_step_too_long_for_the_model_ends_every_episode_at_its_first_step():
    cfg = EnvConfig(sim={"integrator": "Euler", "timestep_s": 0.02})
    with pytest.warns(UserWarning, match="every episode will end at its first step"):
        env = ExoAssistEnv(cfg)
    stability = env.physics.stability
    assert not stability.stable and stability.ratio > 1.0
    assert "env.sim.timestep_s: 0.02 s with env.sim.integrator Euler" in stability.message
    for seed in (0, 1):
        first, _ = env.reset(seed=seed)
        qpos = env.data.qpos.copy()
        obs, reward, terminated, truncated, info = env.step(np.zeros(4, np.float32))
        assert terminated and not truncated and reward == 0.0
        assert info["physics_error"] == "unstable_timestep" and info["failure"] == "instability"
        assert all(info[f"reward_{name}"] == 0.0 for name in TERM_NAMES)
        np.testing.assert_array_equal(obs, first)  # nothing was simulated
        np.testing.assert_array_equal(env.data.qpos, qpos)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(4, np.nan, np.float32))


def test_the_default_step_holds_the_model(env):
    assert env.physics.stability.stable and env.physics.stability.ratio < 0.25


def test_time_limit_truncates():
    cfg = EnvConfig(support={"mode": "suspended"}, sim={"episode_duration_s": 0.1})
    env = ExoAssistEnv(cfg)
    env.reset(seed=0)
    flags = [env.step(np.zeros(4, np.float32))[2:4] for _ in range(cfg.sim.max_episode_steps)]
    assert flags[-1] == (False, True)
    assert not any(truncated for _, truncated in flags[:-1])


def test_observation_layout_is_exposed_and_decodes_the_state(env):
    obs, _ = env.reset(seed=4, options={"phase": 0.25})
    layout = env.layout
    assert env.observation_structure == layout.slices
    angles = layout.part(obs, "joint_angle_rad")
    np.testing.assert_allclose(angles, env.physics.joint_angles().ravel(), atol=1e-6)
    sin, cos = layout.part(obs, "gait_phase_sin_cos")
    assert np.arctan2(sin, cos) == pytest.approx(2 * np.pi * 0.25, abs=1e-5)


def _tracking_rms_deg(cfg, seconds=4.0, settle_s=1.0):
    env = ExoAssistEnv(cfg)
    env.reset(seed=0, options={"phase": 0.0})
    errors = []
    for k in range(round(seconds / env.dt)):
        _, _, terminated, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
        assert not terminated, info["failure"]
        if k * env.dt >= settle_s:
            q_ref = env.wearer_controller.reference(env._t)[0]
            errors.append(env.physics.joint_angles()[:, :2] - q_ref[:, :2])
    return np.rad2deg(np.sqrt(np.mean(np.square(errors), axis=0)))  # [side, (hip, knee)]


@pytest.mark.parametrize("mode", ["treadmill", "overground", "suspended"])
def test_healthy_wearer_tracks_the_reference(mode):
    healthy = {"hip": {}, "knee": {}, "ankle": {}}
    rms = _tracking_rms_deg(EnvConfig(impairment=healthy, support={"mode": mode}))
    assert rms[:, 0].max() < 3.0 and rms[:, 1].max() < 7.0, rms


@pytest.mark.parametrize("version", [0, 1])
def test_unassisted_impaired_leg_fails_to_follow_and_the_healthy_leg_follows(version):
    rms = _tracking_rms_deg(EnvConfig(version=version))  # default: left leg impaired
    left, right = rms
    assert right[0] < 3.0 and right[1] < 7.0
    # v1's healthy hip tracks a little worse than v0's (2.0 against 1.8 deg), its impaired hip
    # better (2.5 against 3.5)
    assert left[1] > 1.5 * right[1] and left[0] > (1.5 if version == 0 else 1.15) * right[0], rms


def test_unassisted_impaired_wearer_overground_shows_its_deficits():
    """v1 overground with the default harness: the impaired knee tracks worse than the
    healthy wearer's while it walks, and it falls within 5 s, where the healthy wearer walks
    on; without the harness it falls sooner."""
    healthy = {"hip": {}, "knee": {}, "ankle": {}}
    overground = EnvConfig(support={"mode": "overground"})
    impaired = _tracking_rms_deg(overground, seconds=3.0)
    healthy_overground = EnvConfig(impairment=healthy, support={"mode": "overground"})
    reference = _tracking_rms_deg(healthy_overground)
    assert impaired[0, 1] > 1.4 * reference[0, 1], (impaired, reference)
    unheld = EnvConfig(support={"mode": "overground", "body_weight_support": 0.0})
    cases = (("held", overground), ("unheld", unheld), ("healthy", healthy_overground))
    fell = {name: _seconds_to_collapse(cfg) for name, cfg in cases}
    assert fell["unheld"] < fell["held"] < 5.0 and fell["healthy"] == math.inf, fell


def _seconds_to_collapse(cfg, seconds=5.0):
    env = ExoAssistEnv(cfg)
    env.reset(seed=0, options={"phase": 0.0})
    for k in range(round(seconds / env.dt)):
        _, _, terminated, _, info = env.step(np.zeros(4, np.float32))
        if terminated:
            assert info["failure"] == "collapse"
            return (k + 1) * env.dt
    return math.inf


def test_every_step_returns_new_objects():
    """A new info, new arrays in it and a new observation every step, a failed one too
    (ThreadedVecEnv hands them on uncopied: exo_rl.training.vec_env)."""
    env = ExoAssistEnv(SUSPENDED)
    env.reset(seed=0)
    seen = []
    for _ in range(3):
        obs, _, _, _, info = env.step(env.action_space.sample())
        seen.append((obs, info, info["exo_torque_nm"]))
    env.data.qvel[env.physics.index.dof[0, 1]] = 1e12  # an instability: the failed step's path
    obs, _, terminated, _, info = env.step(env.action_space.sample())
    assert terminated and info["failure"] == "instability"
    seen.append((obs, info, info["exo_torque_nm"]))
    for kind in range(3):
        ids = {id(step[kind]) for step in seen}
        assert len(ids) == len(seen)
    assert not any(np.shares_memory(a[0], b[0]) for a in seen for b in seen if a is not b)
    assert not any(np.shares_memory(step[0], env._last_obs) for step in seen)
