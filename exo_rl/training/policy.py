"""A trained policy loaded from its run folder, as a predictor for evaluation."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from exo_rl.config.env import EnvConfig
from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import Controller
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.mirror import Mirror
from exo_rl.training.residual import feedforward_for, with_feedforward
from exo_rl.training.run_folder import (
    DamagedArtefact,
    TrainingError,
    latest_checkpoint,
    load_agent,
    load_stats,
    saved_pair,
    saved_run,
)


class TrainedPolicy:
    """A saved PPO agent with its normalisation statistics, as a predictor.

    Observations are seen through the run's mirrored view if it has one, then normalised with
    the saved statistics (frozen); the action's legs are swapped back where mirrored, and with
    a residual run its base (``train.residual_base``) is added to it, as in training.
    """

    def __init__(
        self,
        agent: PPO,
        stats: VecNormalize | None,
        feedforward: Controller | None,
        mirror: Mirror | None = None,
        authority: float = 1.0,
    ) -> None:
        """Wraps an agent.

        Args:
            agent: the PPO agent.
            stats: its normalisation statistics (None: observations as they are).
            feedforward: the feedforward its action adds to (None: the agent's action alone).
            mirror: the mirrored view it was trained through (None: none).
            authority: the scale of its action before the feedforward adds
                (``train.residual_authority``).
        """
        self.agent, self.stats, self.feedforward = agent, stats, feedforward
        self.mirror, self.authority = mirror, authority

    def policy_action(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[NDArray[np.float32], Any]:
        """The agent's own action for raw observations: before a residual's base is added.

        The observation seen through the mirror and normalised, the agent's action clipped to
        [-1, 1] and its legs swapped back (with ``deterministic=True``, what
        :mod:`exo_rl.export` writes to ONNX).
        """
        obs = np.asarray(observation, dtype=np.float32)
        seen: NDArray[Any] = obs if self.mirror is None else self.mirror.observations(obs)
        if self.stats is not None and self.stats.norm_obs:
            seen = np.asarray(self.stats.normalize_obs(seen))
        action, state = self.agent.predict(seen, state, episode_start, deterministic)
        action = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0)
        if self.mirror is not None:
            action = self.mirror.actions(action, obs)
        return action, state

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[NDArray[np.float32], Any]:
        """The action for raw (unnormalised) observations: the agent's, plus its base."""
        action, state = self.policy_action(observation, state, episode_start, deterministic)
        if self.feedforward is not None:
            obs = np.asarray(observation, dtype=np.float32)
            action = with_feedforward(action, self.feedforward, obs, self.authority)
        return action, state


@dataclass(frozen=True)
class LoadedPolicy:
    """A run's trained policy as :func:`load_policy` found it.

    Attributes:
        policy: the predictor.
        run: the run's own config.
        which: the saved agent used (``"best"``, ``"final"`` or ``"latest"``).
        note: why it is not the one asked for (the best agent missing), or empty.
    """

    policy: TrainedPolicy
    run: RunConfig
    which: str
    note: str


def _saved_files(run_dir: Path, which: str) -> tuple[Path, Path, str, str]:
    """The agent and statistics files of ``which``, the one used, and why (see load_policy)."""
    if which == "latest":
        checkpoint = latest_checkpoint(run_dir)
        if checkpoint is None:
            raise TrainingError(f"{run_dir}: no checkpoint yet (checkpoints/latest.json missing)")
        return checkpoint.agent, checkpoint.stats, which, ""
    best_agent, best_stats = saved_pair(run_dir, "best")
    if which == "best" and best_agent.exists() != best_stats.exists():
        present, absent = (
            (best_agent, best_stats) if best_agent.exists() else (best_stats, best_agent)
        )
        raise DamagedArtefact(
            absent,
            f"missing, while {present.name} is there",
            f"evaluate {run_dir}:final or {run_dir}:latest instead",
        )
    names = ["best", "final"] if which == "best" else [which]
    for name in names:
        agent, stats = saved_pair(run_dir, name)
        if agent.exists() and stats.exists():
            note = ""
            if name != which:
                note = f"no best agent ({best_agent.name} missing): the final agent was evaluated"
            return agent, stats, name, note
    raise TrainingError(
        f"{run_dir}: no {which} agent with its normalisation "
        f"({' or '.join(f'{n}_model.zip' for n in names)}); training has not finished: "
        f"evaluate {run_dir}:latest for its newest checkpoint"
    )


def load_policy(
    run_dir: Path, which: str = "best", env_cfg: EnvConfig | None = None
) -> LoadedPolicy:
    """The trained policy of a run folder, the run's config and the saved agent used.

    Args:
        run_dir: a folder written by :func:`exo_rl.training.trainer.train`.
        which: ``"best"`` (falls back to final when there is no best agent, and says so in
            the note), ``"final"``, or ``"latest"`` (the newest checkpoint).
        env_cfg: the env the policy will act in (default: the run's own); its observation and
            action spaces must be the agent's, and a residual policy's feedforward is
            computed for it (for its wearer).

    Raises:
        TrainingError: a folder without a run or without that agent, or spaces that differ.
        DamagedArtefact: a saved file that is missing or cannot be read back.
    """
    run_dir = Path(run_dir)
    run = saved_run(run_dir)
    agent_path, stats_path, used, note = _saved_files(run_dir, which)
    others = [w for w in ("best", "final", "latest") if w != used]
    remedy = f"evaluate {' or '.join(f'{run_dir}:{w}' for w in others)} instead"
    agent = load_agent(agent_path, None, remedy)
    target = run.env if env_cfg is None else env_cfg
    env = ExoAssistEnv(target)
    for what, ours, theirs in (
        ("observes", agent.observation_space.shape, env.observation_space.shape),
        ("acts with", agent.action_space.shape, env.action_space.shape),
    ):
        if ours != theirs:
            raise TrainingError(
                f"{agent_path}: the agent {what} shape {ours}, the env it is evaluated on "
                f"has {theirs}"
            )
    stats = load_stats(stats_path, DummyVecEnv([lambda: env]), remedy)
    stats.training, stats.norm_reward = False, False
    feedforward = feedforward_for(run, env) if run.train.residual else None
    mirror = Mirror.for_env(target) if run.train.mirror else None
    policy = TrainedPolicy(agent, stats, feedforward, mirror, run.train.residual_authority)
    return LoadedPolicy(policy, run, used, note)
