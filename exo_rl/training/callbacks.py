"""The SB3 callbacks of a training run: checkpoints, the best agent's statistics, reward terms.

Inside a callback, ``self.model`` is SB3's name for the agent being trained.
"""

from __future__ import annotations

from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.config.env import TERM_NAMES
from exo_rl.training.run_folder import atomic_write, save_checkpoint


class CheckpointEvery(BaseCallback):
    """Saves agent + normalisation every ``every`` steps and points ``latest.json`` at them."""

    def __init__(self, folder: Path, every: int) -> None:
        super().__init__()
        self.folder, self.every = folder, every
        self._next = every

    def _init_callback(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self._next = (self.num_timesteps // self.every + 1) * self.every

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


class SaveBestStatistics(BaseCallback):
    """With EvalCallback's new best agent, saves the training env's normalisation too."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        stats = self.model.get_env()
        assert isinstance(stats, VecNormalize)
        atomic_write(self.path, lambda p: stats.save(str(p)))
        return True


class RewardTermLogger(BaseCallback):
    """Logs the mean of each weighted reward term over the rollout (``reward_terms/<name>``)."""

    def __init__(self) -> None:
        super().__init__()
        self._sums = dict.fromkeys(TERM_NAMES, 0.0)
        self._n = 0

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            for name in TERM_NAMES:
                self._sums[name] += float(info.get(f"reward_{name}", 0.0))
            self._n += 1
        return True

    def _on_rollout_end(self) -> None:
        if self._n:
            for name, total in self._sums.items():
                self.logger.record(f"reward_terms/{name}", total / self._n)
        self._sums = dict.fromkeys(TERM_NAMES, 0.0)
        self._n = 0
