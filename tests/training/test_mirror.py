"""The mirrored view (train.mirror): a left-impaired episode seen as a right-impaired one."""

import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.mirror import Mirror, MirroredVecEnv
from exo_rl.training.policy import load_policy
from exo_rl.training.residual import with_feedforward
from exo_rl.training.trainer import train

# One wearer walking without stride-to-stride variability (its draws would differ between
# two episodes), the fitting observed (the side is read from it), two history steps.
EXACT = ["env.gait.stride_time_cv=0", "env.gait.amplitude_cv=0", "env.observation.fitting=true",
         "env.observation.history_steps=2"]  # fmt: skip


def _env(side, *sets):
    run = load_run_config("configs/specialist.yaml", [*EXACT, f"env.impairment.side={side}", *sets])
    return ExoAssistEnv(run.env)


@pytest.mark.parametrize("sets", [(), ("train.residual=false", "env.exo.actuated=impaired")])
def test_a_left_impaired_episode_mirrored_is_the_right_impaired_one_half_a_cycle_later(sets):
    # The model's legs are mirror images: the left-impaired wearer at phase 0.2, seen through
    # the mirror and driven by the mirrored actions, walks exactly as the right-impaired one
    # started at 0.7 and driven by the actions themselves.
    left, right = _env("left", *sets), _env("right", *sets)
    mirror = Mirror.for_env(left.cfg)
    obs_left, _ = left.reset(seed=1, options={"phase": 0.2})
    obs_right, _ = right.reset(seed=1, options={"phase": 0.7})
    assert np.abs(obs_left - obs_right).max() > 0.1  # the two differ as they are
    rng = np.random.default_rng(0)
    for _ in range(60):
        np.testing.assert_allclose(mirror.observations(obs_left), obs_right, atol=1e-6)
        action = rng.uniform(-0.3, 0.3, right.action_space.shape).astype(np.float32)
        obs_left, *_ = left.step(mirror.actions(action, obs_left))
        obs_right, *_ = right.step(action)
    assert mirror.observations(obs_left)[mirror.side] == -1.0  # shown as right-impaired


def test_right_impaired_observations_pass_unchanged_and_a_batch_mirrors_row_by_row():
    left, right = _env("left"), _env("right")
    mirror = Mirror.for_env(left.cfg)
    obs_left, _ = left.reset(seed=3)
    obs_right, _ = right.reset(seed=3)
    batch = np.stack([obs_left, obs_right])
    seen = mirror.observations(batch)
    np.testing.assert_array_equal(seen[1], obs_right)
    np.testing.assert_array_equal(seen[0], mirror.observations(obs_left))
    actions = np.array([[0.1, 0.2, 0.3, 0.4]] * 2, np.float32)
    expected = np.array([[0.3, 0.4, 0.1, 0.2], [0.1, 0.2, 0.3, 0.4]], np.float32)
    np.testing.assert_array_equal(mirror.actions(actions, batch), expected)


def test_the_vec_env_swaps_a_left_episodes_actions_back_and_mirrors_its_last_observation():
    run = load_run_config("configs/specialist.yaml", [*EXACT, "env.sim.episode_duration_s=0.1"])
    cfgs = [run.env.model_copy(update={"impairment": run.env.impairment.model_copy(
        update={"side": side})}) for side in ("left", "right")]  # fmt: skip
    raw = DummyVecEnv([lambda c=c: ExoAssistEnv(c) for c in cfgs])
    venv = MirroredVecEnv(raw, Mirror.for_env(run.env))
    venv.reset()
    action = np.array([[0.1, 0.2, -0.1, -0.2]] * 2, np.float32)
    for _ in range(4):
        venv.step(action)
    sent = raw.buf_obs[None][:, ExoAssistEnv(cfgs[0]).layout.slices["previous_action"]]
    np.testing.assert_allclose(sent[0], [-0.1, -0.2, 0.1, 0.2])  # the left env: swapped back
    np.testing.assert_allclose(sent[1], [0.1, 0.2, -0.1, -0.2])
    _, _, dones, infos = venv.step(action)  # the fifth step ends both episodes (0.1 s)
    assert dones.all()
    last = infos[0]["terminal_observation"]
    assert last[venv.mirror.side] == -1.0  # the left episode's last observation, mirrored


def test_mirror_without_the_fitting_in_the_observation_is_a_config_error():
    with pytest.raises(ConfigError, match=r"train\.mirror needs env\.observation\.fitting"):
        load_run_config(
            "configs/specialist.yaml", ["train.mirror=true", "env.observation.fitting=false"]
        )


def test_a_mirrored_run_trains_and_its_saved_policy_acts_through_the_mirror(tmp_path):
    run = load_run_config(
        "configs/smoke.yaml",
        ["train.mirror=true", "env.observation.fitting=true", "env.impairment.side=random",
         "train.total_timesteps=256", "train.eval_every_steps=100000"],
    )  # fmt: skip
    folder = train(run, tmp_path / "run", argv=["test"]).run_dir
    loaded = load_policy(folder, "final")
    policy = loaded.policy
    assert policy.mirror is not None
    env = ExoAssistEnv(run.env.model_copy(update={"impairment": run.env.impairment.model_copy(
        update={"side": "left"})}))  # fmt: skip
    obs, _ = env.reset(seed=2)
    action, _ = policy.predict(obs, deterministic=True)
    seen = policy.stats.normalize_obs(policy.mirror.observations(obs))
    agent_action, _ = policy.agent.predict(seen, deterministic=True)
    assert policy.feedforward is not None  # smoke.yaml's run is a residual one
    expected = policy.mirror.actions(np.clip(agent_action, -1, 1), obs)
    expected = with_feedforward(expected, policy.feedforward, obs)
    np.testing.assert_allclose(action, expected, atol=1e-6)
    assert not np.allclose(agent_action, policy.mirror.actions(agent_action, obs))
