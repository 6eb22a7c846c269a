"""PPO training from a YAML config: end to end, resume after a kill, reproducibility."""

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import run_script
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.config.loader import dump_run_config, load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.policy import load_policy
from exo_rl.training.run_folder import TrainingError
from exo_rl.training.trainer import train

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"


def _train_cli(*args):
    return run_script("train.py", *args)


def test_smoke_config_trains_and_evaluates_end_to_end_in_subprocesses(tmp_path):
    out = tmp_path / "run"
    done = _train_cli("--config", str(SMOKE), "--out", str(out))
    assert done.returncode == 0, done.stderr[-3000:]
    for name in ("config.yaml", "command.txt", "versions.json", "final_model.zip",
                 "final_vecnormalize.pkl", "best_model.zip", "best_vecnormalize.pkl",
                 "logs/progress.csv", "checkpoints/latest.json"):  # fmt: skip
        assert (out / name).exists(), name
    run = load_run_config(SMOKE)
    assert (out / "config.yaml").read_text() == dump_run_config(run)
    versions = json.loads((out / "versions.json").read_text())
    assert versions["mujoco"] != "not installed" and versions["stable-baselines3"]
    header = (out / "logs" / "progress.csv").read_text().splitlines()[0]
    assert "reward_terms/tracking_exp" in header and "eval/mean_reward" in header
    loaded = load_policy(out)
    assert loaded.run == run and loaded.which == "best" and loaded.note == ""
    policy = loaded.policy
    env = ExoAssistEnv(run.env)
    obs, _ = env.reset(seed=5)
    action, _ = policy.predict(obs, deterministic=True)
    assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1.0)
    # ... and evaluate.py reports it beside the baselines.
    report = tmp_path / "report"
    done = run_script("evaluate.py", "--run", str(out), "--episodes", "1", "--out", str(report))
    assert done.returncode == 0, done.stderr[-3000:]
    assert "| PPO run |" in (report / "report.md").read_text()


def test_a_bad_config_or_folder_exits_2_with_the_reason(tmp_path):
    done = _train_cli("--config", str(SMOKE), "--set", "ppo.lerning_rate=1e-4")
    assert done.returncode == 2 and "did you mean 'learning_rate'" in done.stderr
    assert "Traceback" not in done.stderr
    done = _train_cli("--config", str(SMOKE), "--out", str(tmp_path / "none"), "--resume")
    assert done.returncode == 2 and "no run to resume" in done.stderr


def _count(stats_path):
    """Samples behind saved normalisation statistics (VecNormalize pickles itself)."""
    with open(stats_path, "rb") as f:
        stats = pickle.load(f)
    assert isinstance(stats, VecNormalize)
    return stats.obs_rms.count


def test_resume_after_a_killed_run_restores_statistics_and_step_count(tmp_path):
    out = tmp_path / "run"
    sets = ["--set", "train.total_timesteps=4096", "--set", "train.checkpoint_every_steps=1024"]
    args = [sys.executable, str(ROOT / "train.py"), "--config", str(SMOKE), "--out", str(out)]
    proc = subprocess.Popen([*args, *sets], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    latest = out / "checkpoints" / "latest.json"
    deadline = time.monotonic() + 300
    while not (latest.exists() and json.loads(latest.read_text())["steps"] >= 1024):
        assert proc.poll() is None, proc.stderr.read()[-3000:] if proc.stderr else ""
        assert time.monotonic() < deadline, "no checkpoint within 300 s"
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)  # no chance to clean up
    proc.wait()
    entry = json.loads(latest.read_text())
    assert entry["steps"] < 4096 and not (out / "final_model.zip").exists()
    checkpoint_count = _count(out / "checkpoints" / entry["vecnormalize"])
    done = _train_cli("--config", str(SMOKE), "--out", str(out), "--resume", *sets)
    assert done.returncode == 0, done.stderr[-3000:]
    final = PPO.load(out / "final_model.zip")
    assert final.num_timesteps == 4096
    # The statistics continued from the checkpoint's (not restarted from zero).
    assert _count(out / "final_vecnormalize.pkl") > checkpoint_count + 4096 - entry["steps"] - 1
    assert "resume:" in (out / "command.txt").read_text()
    with pytest.raises(TrainingError, match="already holds a run"):
        train(load_run_config(SMOKE), out)
    with pytest.raises(TrainingError, match="config differs"):
        train(load_run_config(SMOKE, ["ppo.learning_rate=1e-3"]), out, resume=True)


def test_two_runs_with_the_same_seed_give_the_same_policy(tmp_path):
    run = load_run_config(SMOKE, ["train.total_timesteps=1024", "train.eval_every_steps=100000"])
    models = []
    for name in ("a", "b"):
        result = train(run, tmp_path / name, argv=["test"])
        models.append(PPO.load(result.final_model).policy.state_dict())
    assert all(torch.equal(models[0][k], models[1][k]) for k in models[0])
    other = load_run_config(SMOKE, ["train.total_timesteps=1024", "train.seed=7"])
    changed = PPO.load(train(other, tmp_path / "c", argv=["test"]).final_model).policy
    assert not all(torch.equal(models[0][k], v) for k, v in changed.state_dict().items())


def test_load_policy_rejects_a_model_whose_observation_does_not_match(tmp_path):
    run = load_run_config(SMOKE, ["train.total_timesteps=512", "train.eval_every_steps=100000"])
    result = train(run, tmp_path / "run", argv=["test"])
    config = result.run_dir / "config.yaml"
    config.write_text(
        config.read_text().replace("lookahead_s: [0.05, 0.1, 0.2]", "lookahead_s: [0.05]")
    )
    with pytest.raises(TrainingError, match="observes shape"):
        load_policy(result.run_dir, "final")
    with pytest.raises(TrainingError, match="not a run folder"):
        load_policy(tmp_path)


def test_torch_runs_on_one_thread_collecting_and_on_update_threads_learning(tmp_path):
    """train.update_threads in the gradient phase, 1 in collection, restored after; an extra
    callback that returns False stops the session, whose agent is saved at that step."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Watch(BaseCallback):
        def __init__(self):
            super().__init__()
            self.collecting, self.learning = set(), set()

        def _on_step(self):
            self.collecting.add(torch.get_num_threads())
            return self.num_timesteps < 1024

        def _on_rollout_end(self):  # after the run's own: the update's threads are set
            self.learning.add(torch.get_num_threads())

    before = torch.get_num_threads()
    run = load_run_config(SMOKE, ["train.update_threads=3", "train.eval_every_steps=100000"])
    watch = Watch()
    result = train(run, tmp_path / "run", argv=["test"], callbacks=[watch])
    assert watch.collecting == {1}
    assert watch.learning == {3}
    assert torch.get_num_threads() == before
    assert result.steps == 1024 < run.train.total_timesteps
    assert PPO.load(result.final_model).num_timesteps == 1024
