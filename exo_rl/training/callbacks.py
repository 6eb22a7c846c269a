"""The SB3 callbacks of a training run: checkpoints, reward terms, threads, the critic's warm-up.

(Evaluations: logs.py.)

Inside a callback, ``self.model`` is SB3's name for the agent being trained.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import cast

import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.config.reward import TERM_NAMES
from exo_rl.training.run_folder import save_checkpoint


class CheckpointEvery(BaseCallback):
    """Saves agent + normalisation every ``every`` steps and points ``latest.json`` at them.

    Checkpoints fall at the first step count at or past each multiple of ``every``, counted
    from step 0 over all sessions: a resumed session saves its first one at the next multiple.
    """

    def __init__(
        self, folder: Path, every: int, after_save: Callable[[int], None] | None = None
    ) -> None:
        """A checkpoint every ``every`` steps into ``folder``.

        Args:
            folder: the checkpoints folder.
            every: the interval, steps over all envs.
            after_save: called with the step count after each save (the session's clock).
        """
        super().__init__()
        self.folder, self.every, self.after_save = folder, every, after_save
        self._next = every

    def _init_callback(self) -> None:
        # The callback's own num_timesteps is 0 until its first step; the agent's is current.
        self._next = (self.model.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self.save()
            self._next += self.every
        return True

    def save(self) -> None:
        """Writes the pair for the current step count, then latest.json."""
        stats = self.model.get_env()
        assert isinstance(stats, VecNormalize)
        save_checkpoint(self.folder, self.model, stats, self.num_timesteps)  # type: ignore[arg-type]
        if self.after_save is not None:
            self.after_save(self.num_timesteps)


# Each reward term's name and its key in a step's info.
_TERM_KEYS = tuple((name, f"reward_{name}") for name in TERM_NAMES)


class RewardTermLogger(BaseCallback):
    """Logs the mean of each weighted reward term over the rollout (``reward_terms/<name>``)."""

    def __init__(self) -> None:
        super().__init__()
        self._sums = dict.fromkeys(TERM_NAMES, 0.0)
        self._n = 0

    def _on_step(self) -> bool:
        sums = self._sums
        for info in self.locals.get("infos", ()):
            for name, key in _TERM_KEYS:
                sums[name] += float(info.get(key, 0.0))
            self._n += 1
        return True

    def _on_rollout_end(self) -> None:
        if self._n:
            for name, total in self._sums.items():
                self.logger.record(f"reward_terms/{name}", total / self._n)
        self._sums = dict.fromkeys(TERM_NAMES, 0.0)
        self._n = 0


class TorchThreads(BaseCallback):
    """Torch on one thread while PPO collects a rollout, on ``update_threads`` while it learns.

    Collection runs the policy on batches of ``n_envs`` observations, too small for torch to
    split over threads (they only contend with the envs' own threads); the gradient phase's
    minibatches are large enough to gain from them (``benchmarks/train_speed.py``). The
    trainer restores torch's own thread count after training, however it ends.
    """

    def __init__(self, update_threads: int) -> None:
        """Args: the threads of the gradient phase."""
        super().__init__()
        self.update_threads = update_threads

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(1)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self.update_threads)


class CriticWarmup(BaseCallback):
    """The policy held as started while the value network learns, for the first ``steps``.

    An agent started from another run's (``train.init_from``) whose value network never learnt
    its returns (a distilled student's: DAgger fits the policy alone) would take its first PPO
    steps on advantages that are noise. Until the agent's step count passes ``steps`` the
    policy's parameters (its network, action head and exploration noise: every parameter
    outside the value network's path) take no gradient, so that PPO's updates train the value
    network alone; Adam skips parameters without gradients, so their moments start at the
    thaw. Checked at the end of every rollout (before its update) from the agent's own count,
    so a resumed session freezes or not as the first would have. Logs ``train/critic_warmup``,
    1 when the coming update is the value network's alone (in ``progress.csv`` it sits in the
    row of the rollout before that update, beside the previous update's ``train/`` figures).
    """

    def __init__(self, steps: int) -> None:
        """Args: the warm-up, env steps over all envs."""
        super().__init__()
        self.steps = steps

    def actor_parameters(self) -> list[torch.nn.Parameter]:
        """The policy's parameters outside the value network's path."""
        policy = cast(ActorCriticPolicy, self.model.policy)
        paths: list[torch.nn.Module] = [policy.value_net, policy.mlp_extractor.value_net]
        if not policy.share_features_extractor:
            paths.append(policy.vf_features_extractor)
        value = {id(p) for module in paths for p in module.parameters()}
        return [p for p in policy.parameters() if id(p) not in value]

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        frozen = self.model.num_timesteps <= self.steps
        for p in self.actor_parameters():
            p.requires_grad_(not frozen)
        self.logger.record("train/critic_warmup", int(frozen))
