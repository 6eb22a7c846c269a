"""A run started from another run's agent (train.init_from): what it takes, what it refuses."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3.common.logger import configure

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.evaluation.runner import resolve_policies
from exo_rl.training.agent import session_agent
from exo_rl.training.callbacks import CriticWarmup
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    TrainingError,
    load_agent,
    load_stats,
    saved_pair,
)
from exo_rl.training.trainer import train
from exo_rl.training.vec_env import vec_env_for

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"


@pytest.fixture(scope="module")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A smoke run trained for 1,024 steps (its best and final agents saved)."""
    run = load_run_config(SMOKE, ["train.total_timesteps=1024", "train.eval_every_steps=512"])
    return train(run, tmp_path_factory.mktemp("runs") / "source", argv=["test"]).run_dir


def _started(source: Path, *more: str):
    run = load_run_config(SMOKE, [f"train.init_from={source}", *more])
    venv = vec_env_for(run, run.train.n_envs, run.train.seed)
    return run, venv


def _refused(source: Path, match: str, *more: str) -> None:
    """A first session started from ``source`` (with ``more``) raises TrainingError ``match``."""
    run, venv = _started(source, *more)
    try:
        with pytest.raises(TrainingError, match=match):
            session_agent(run, source, None, venv)
    finally:
        venv.close()


def test_a_started_agent_holds_the_other_runs_networks_and_statistics_and_its_own_ppo(source):
    # another reward, learning rate and wearer: what fine-tuning changes
    run, venv = _started(
        source,
        "train.init_model=final",
        "env.reward.tracking_sigma_deg=3.0",
        "ppo.learning_rate=1e-4",
        "env.wearer.mass_kg=[60.0, 60.0]",
    )
    try:
        agent, stats = session_agent(run, source, None, venv)
        agent_path, stats_path = saved_pair(source, "final")
        saved = load_agent(agent_path, None, "")
        saved_stats = load_stats(stats_path, venv, "")
        mine, theirs = agent.policy.state_dict(), saved.policy.state_dict()
        assert mine.keys() == theirs.keys()
        for key in mine:
            torch.testing.assert_close(mine[key], theirs[key], rtol=0, atol=0)
        np.testing.assert_array_equal(stats.obs_rms.mean, saved_stats.obs_rms.mean)
        np.testing.assert_array_equal(stats.obs_rms.var, saved_stats.obs_rms.var)
        assert stats.obs_rms is not saved_stats.obs_rms  # a copy: this run updates its own
        assert stats.ret_rms.count < 1.0 < saved_stats.ret_rms.count  # the reward's: new
        assert agent.learning_rate == pytest.approx(1e-4)
        assert agent.num_timesteps == 0
        # the same actions on the same normalised observations
        obs = stats.normalize_obs(venv.reset())
        np.testing.assert_array_equal(
            agent.predict(obs, deterministic=True)[0], saved.predict(obs, deterministic=True)[0]
        )
    finally:
        venv.close()


def test_a_fine_tuned_run_trains_its_own_budget_and_its_report_says_where_it_started(
    source, tmp_path
):
    run = load_run_config(SMOKE, [f"train.init_from={source}", "train.total_timesteps=512"])
    result = train(run, tmp_path / "tuned", argv=["test"])
    assert result.steps == 512
    (note,) = resolve_policies(run, [str(result.run_dir)], []).notes
    assert f"trained by PPO, started from {source}'s best agent" in note


@pytest.mark.parametrize(
    ("override", "named"),
    [
        ("env.observation.lookahead_s=[0.05]", "env.observation.lookahead_s"),
        ("train.residual_base=phase_profile", "train.residual_base"),
        ("baselines.pd.hip_kp_nm_per_rad=100.0", "baselines.pd.hip_kp_nm_per_rad"),
        ("train.mirror=false", "train.mirror"),
        ("env.exo.knee_peak_torque_nm=50.0", "env.exo.knee_peak_torque_nm 40.0 there, 50.0"),
        ("train.normalize_observation=false", "train.normalize_observation True there, False"),
        ("env.sim.control_dt_s=0.01", "env.sim.control_dt_s"),
    ],
)
def test_a_run_that_would_see_or_act_otherwise_is_refused_naming_the_key(source, override, named):
    _refused(source, rf"train.init_from .*{named}", override)


def test_other_networks_or_no_run_there_are_refused_naming_train_init_from(source, tmp_path):
    _refused(source, r"train.init_from .*ppo.net_arch \[128, 128\]", "ppo.net_arch=[32, 32]")
    _refused(tmp_path, r"train.init_from .*not a run folder")


def test_a_missing_agent_is_refused_naming_the_one_saved(source, tmp_path):
    only_final = tmp_path / "only_final"
    shutil.copytree(source, only_final)
    for path in saved_pair(only_final, "best"):
        path.unlink()
    _refused(only_final, r"no best agent there .*train.init_model: final")  # init_model: best


def test_a_fine_tuned_run_resumes_from_its_own_checkpoint_not_the_source(source, tmp_path):
    overrides = [f"train.init_from={source}", "train.checkpoint_every_steps=512"]
    first = load_run_config(SMOKE, [*overrides, "train.total_timesteps=512"])
    out = train(first, tmp_path / "tuned", argv=["test"]).run_dir
    # the source gone: a resume needs nothing of it
    moved = tmp_path / "moved"
    shutil.move(str(source), moved)
    try:
        resumed = train(first, out, resume=True, argv=["test"])
        assert resumed.steps == 512 and resumed.session_steps == 0
    finally:
        shutil.move(str(moved), source)


def _changed(agent_path: Path, source: Path) -> dict[str, bool]:
    """Per parameter of the policy: whether the agent saved there differs from source's best."""
    mine = load_agent(agent_path, None, "").policy.state_dict()
    theirs = load_agent(saved_pair(source, "best")[0], None, "").policy.state_dict()
    return {key: not torch.equal(mine[key], theirs[key]) for key in mine}


def test_a_critic_warmup_trains_the_value_network_alone_then_both(source, tmp_path):
    # smoke's rollouts are 512 steps: the first update in the warm-up, the next two after it;
    # the checkpoint at 1,024 steps is saved in the second rollout, before its update
    run = load_run_config(
        SMOKE,
        [
            f"train.init_from={source}",
            "train.critic_warmup_steps=512",
            "train.total_timesteps=1536",
            "train.checkpoint_every_steps=1024",
        ],
    )
    out = train(run, tmp_path / "tuned", argv=["test"]).run_dir
    changed = _changed(out / CHECKPOINTS / "step_1024.zip", source)
    value = {k for k in changed if k.startswith(("value_net.", "mlp_extractor.value_net."))}
    assert value and all(changed[k] for k in value)
    actor = set(changed) - value
    assert "log_std" in actor and "action_net.weight" in actor
    assert not any(changed[k] for k in actor)
    changed = _changed(saved_pair(out, "final")[0], source)
    assert all(changed[k] for k in actor)


def test_a_critic_warmup_holds_by_the_agents_own_count_as_a_resumed_session_would(source):
    agent = load_agent(saved_pair(source, "best")[0], None, "")
    agent.set_logger(configure(None, []))
    warmup = CriticWarmup(1024)
    warmup.init_callback(agent)
    for steps, held in ((512, True), (1024, True), (1536, False), (512, True)):
        agent.num_timesteps = steps  # a checkpoint's count, as a resumed agent has it
        warmup.on_rollout_end()
        assert all(p.requires_grad is not held for p in warmup.actor_parameters())
        assert all(p.requires_grad for p in agent.policy.value_net.parameters())
    assert len(warmup.actor_parameters()) == 7  # two hidden layers, the action head, log_std


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["train.critic_warmup_steps=512"], r"train.critic_warmup_steps \(512\) warms the value"),
        (
            ["train.critic_warmup_steps=512", "distill.teacher=runs/t"],
            r"train.critic_warmup_steps \(512\) warms PPO's.*distill.teacher: null",
        ),
        (
            ["train.init_from=runs/x", "train.critic_warmup_steps=2048"],
            r"train.critic_warmup_steps \(2048\) must be below train.total_timesteps \(2048\)",
        ),
    ],
)
def test_a_critic_warmup_without_an_agent_to_warm_under_dagger_or_past_the_budget_is_refused(
    overrides, message
):
    with pytest.raises(ConfigError, match=message):
        load_run_config(SMOKE, overrides)
