"""PPO training of an assist policy from a :class:`exo_rl.config.run.RunConfig`.

:func:`train` trains SB3's PPO *agent* (the policy and value networks, their optimiser and the
step count) in the envs of :mod:`exo_rl.training.vec_env` and writes the run folder of
:mod:`exo_rl.training.run_folder`. With ``resume=True`` it loads the newest checkpoint (agent,
optimiser, normalisation statistics, step count) and runs the remaining steps on the same
learning-rate schedule. The observation and reward normalisation statistics (``VecNormalize``)
are saved with every agent and restored on load (:func:`exo_rl.training.policy.load_policy`).
With ``train.residual`` the policy's action adds to the Lagrange feedforward
(:mod:`exo_rl.training.residual`), in training and in evaluation alike.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList, EvalCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.config.run import RunConfig
from exo_rl.training.callbacks import CheckpointEvery, RewardTermLogger, SaveBestStatistics
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    LOGS,
    MONITOR,
    open_for_training,
    record_training_time,
    save_pair,
    saved_pair,
)
from exo_rl.training.vec_env import normalized, vec_env_for

EVAL_SEED_OFFSET = 10_000  # periodic evaluations use seeds apart from the training envs'


@dataclass(frozen=True)
class TrainResult:
    """Where a run's outputs are and how far it got.

    Attributes:
        run_dir: the run folder.
        steps: environment steps trained in total.
        final_model: path of the final agent, ``final_model.zip`` (its statistics beside it).
        best_model: path of the best evaluated agent, ``best_model.zip``, or None without
            evaluations.
    """

    run_dir: Path
    steps: int
    final_model: Path
    best_model: Path | None


def _new_agent(run: RunConfig, venv: VecNormalize) -> PPO:
    """A fresh PPO agent: ``run.ppo``'s keys are PPO's own arguments of the same names."""
    p = run.ppo
    activation = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[p.activation]
    return PPO(
        "MlpPolicy",
        venv,
        **p.model_dump(exclude={"net_arch", "activation", "log_std_init"}),
        policy_kwargs={
            "net_arch": list(p.net_arch),
            "activation_fn": activation,
            "log_std_init": p.log_std_init,
        },
        seed=run.train.seed,
        device="cpu",
        verbose=0,
    )


def train(
    run: RunConfig, run_dir: Path, resume: bool = False, argv: Sequence[str] | None = None
) -> TrainResult:
    """Trains (or resumes) the run of ``run`` in ``run_dir`` (see the module docstring).

    Args:
        run: the validated run config.
        run_dir: the run folder (created; must not hold a run unless ``resume``).
        resume: continue the run in ``run_dir`` from its newest checkpoint; ``run`` must
            equal the config saved there.
        argv: the command line to record (default ``sys.argv``).

    Raises:
        exo_rl.training.run_folder.TrainingError: a fresh run into a folder that holds one, a
            resume without a run or a checkpoint, or a resume with another config.
    """
    run_dir = Path(run_dir)
    checkpoint = open_for_training(run_dir, run, resume, argv)

    t = run.train
    set_random_seed(t.seed)
    seed = t.seed + (0 if checkpoint is None else checkpoint.steps)  # fresh env seeds on resume
    train_venv = vec_env_for(run, t.n_envs, seed, run_dir / MONITOR)
    if checkpoint is None:
        venv = normalized(run, train_venv, training=True)
        agent = _new_agent(run, venv)
    else:
        venv = VecNormalize.load(str(checkpoint.stats), train_venv)
        venv.training, venv.norm_reward = True, t.normalize_reward
        agent = PPO.load(checkpoint.agent, env=venv, device="cpu")
    agent.set_logger(configure(str(run_dir / LOGS), ["csv", "tensorboard"]))

    eval_venv = normalized(run, vec_env_for(run, 1, t.seed + EVAL_SEED_OFFSET), training=False)
    per_env = max(t.eval_every_steps // t.n_envs, 1)
    best, best_stats = saved_pair(run_dir, "best")
    evaluation = EvalCallback(
        eval_venv,
        callback_on_new_best=SaveBestStatistics(best_stats),
        n_eval_episodes=t.eval_episodes,
        eval_freq=per_env,
        log_path=str(run_dir / LOGS),
        best_model_save_path=str(run_dir),  # SB3 names it best_model.zip
        deterministic=True,
        verbose=0,
    )
    checkpoints = CheckpointEvery(run_dir / CHECKPOINTS, t.checkpoint_every_steps)
    remaining = t.total_timesteps - agent.num_timesteps
    started = time.perf_counter()
    if remaining > 0:
        agent.learn(
            total_timesteps=remaining,
            callback=CallbackList([checkpoints, evaluation, RewardTermLogger()]),
            reset_num_timesteps=checkpoint is None,
            progress_bar=t.progress_bar,
        )
    checkpoints.save()
    final, final_stats = saved_pair(run_dir, "final")
    save_pair(agent, venv, final, final_stats)
    record_training_time(run_dir, agent.num_timesteps, time.perf_counter() - started)
    train_venv.close()
    eval_venv.close()
    return TrainResult(run_dir, agent.num_timesteps, final, best if best.exists() else None)
