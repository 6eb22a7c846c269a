"""The PPO agent of a run, and what a training session leaves behind.

:func:`new_agent` builds the agent ``run.ppo`` describes (PPO training and distillation alike:
a distilled student is the same network, so evaluation and export read it as they read any
run); :func:`check_fits` refuses a checkpoint trained with another config;
:func:`session_agent` gives a session its agent (new, or the checkpoint's) and
:func:`save_final` its last checkpoint and final agent.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from exo_rl.config.run import RunConfig
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    Checkpoint,
    TrainingError,
    checkpoint_remedy,
    latest_checkpoint,
    load_agent,
    load_stats,
    save_checkpoint,
    save_pair,
    saved_pair,
)
from exo_rl.training.vec_env import normalized

# The torch module of each ppo.activation.
_ACTIVATIONS: dict[str, type[torch.nn.Module]] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}


@dataclass(frozen=True)
class TrainResult:
    """Where a run's outputs are and how far it got.

    Attributes:
        run_dir: the run folder.
        steps: environment steps trained in total.
        session_steps: steps this session trained (0 when the run had reached its budget).
        final_model: path of the final agent, ``final_model.zip`` (its statistics beside it).
        best_model: path of the best evaluated agent, ``best_model.zip``, or None without
            evaluations.
    """

    run_dir: Path
    steps: int
    session_steps: int
    final_model: Path
    best_model: Path | None


def new_agent(run: RunConfig, venv: VecNormalize) -> PPO:
    """A fresh PPO agent: ``run.ppo``'s keys are PPO's own arguments of the same names."""
    p = run.ppo
    activation = _ACTIVATIONS[p.activation]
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


def check_fits(agent: PPO, run: RunConfig, venv: VecEnv) -> None:
    """Raises TrainingError unless a checkpoint's agent is the one ``run`` describes.

    The settings a checkpoint fixes (its spaces, from the env; its networks) must be the
    config's: a config edited since would otherwise be ignored or fail deep inside SB3.
    """
    kwargs = agent.policy_kwargs
    activation = _ACTIVATIONS[run.ppo.activation]
    found = {
        "the observation's shape": (agent.observation_space.shape, venv.observation_space.shape),
        "the action's shape": (agent.action_space.shape, venv.action_space.shape),
        "ppo.net_arch": (list(kwargs.get("net_arch", [])), list(run.ppo.net_arch)),
        "ppo.activation": (kwargs.get("activation_fn"), activation),
    }
    for what, (saved, configured) in found.items():
        if saved != configured:
            raise TrainingError(
                f"the checkpoint's agent has {what} {saved}, the config {configured}: the run "
                "was trained with another config; resume with the run's own config.yaml"
            )


def session_agent(
    run: RunConfig, run_dir: Path, checkpoint: Checkpoint | None, venv: VecEnv
) -> tuple[PPO, VecNormalize]:
    """A session's agent and its statistics around ``venv``: new, or the checkpoint's.

    The statistics' ``training`` and ``norm_reward`` are the caller's to set.
    """
    if checkpoint is None:
        stats = normalized(run, venv, training=True)
        return new_agent(run, stats), stats
    remedy = checkpoint_remedy(run_dir)
    check_fits(load_agent(checkpoint.agent, None, remedy), run, venv)
    stats = load_stats(checkpoint.stats, venv, remedy)
    return load_agent(checkpoint.agent, stats, remedy), stats


def save_final(run_dir: Path, agent: PPO, stats: VecNormalize, trained: bool) -> Path:
    """A session's end: a checkpoint at its last step, the final agent; its path.

    The final agent is written when the session ``trained`` or the folder lacks one.
    """
    latest = latest_checkpoint(run_dir)
    if latest is None or latest.steps != agent.num_timesteps:
        save_checkpoint(run_dir / CHECKPOINTS, agent, stats, agent.num_timesteps)
    final, final_stats = saved_pair(run_dir, "final")
    if trained or not (final.exists() and final_stats.exists()):
        save_pair(agent, stats, final, final_stats)
    return final
