"""PPO training of an assist policy from a :class:`exo_rl.config.run.RunConfig`.

:func:`train` writes one self-contained run folder::

    RUN_DIR/
      config.yaml          the resolved config (every key; ``load_run_config`` reads it back)
      command.txt          the command line that started the run (and each resume)
      versions.json        Python and the key packages
      checkpoints/         step_<n>.zip + step_<n>_vecnormalize.pkl every checkpoint interval,
                           latest.json naming the newest complete pair
      best_model.zip       the best model of the periodic evaluations, and
      best_vecnormalize.pkl  its normalisation statistics
      final_model.zip, final_vecnormalize.pkl   at the end
      training.json        steps and the wall time spent learning, over all sessions
      logs/                progress.csv, TensorBoard events, evaluations.npz
      monitor/             per-env episode logs (SB3 Monitor)

Every file is written to a temporary name and renamed, so a run killed at any moment leaves
the previous checkpoint complete; :func:`train` with ``resume=True`` loads the newest one
(model, optimiser, normalisation statistics, step count) and runs the remaining steps on the
same learning-rate schedule. The observation and reward normalisation statistics
(``VecNormalize``) are saved with every model and restored on load
(:func:`load_policy`). With ``train.residual`` the policy's action adds to the Lagrange
feedforward (:class:`ResidualAction`), in training and in evaluation alike.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from exo_rl.config.env import TERM_NAMES, EnvConfig
from exo_rl.config.loader import dump_run_config
from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import LagrangeFeedforward, MotorMap, motors_of
from exo_rl.envs.exo_assist import ExoAssistEnv

CONFIG_FILE = "config.yaml"
TRAINING_FILE = "training.json"  # steps and wall time of the learning, over all sessions
CHECKPOINTS = "checkpoints"
LATEST = "latest.json"
VERSIONED_PACKAGES = (
    "numpy", "mujoco", "gymnasium", "stable-baselines3", "torch", "numba", "pydantic",
)  # fmt: skip
EVAL_SEED_OFFSET = 10_000  # periodic evaluations use seeds apart from the training envs'


class TrainingError(RuntimeError):
    """A run cannot start or resume (a missing or mismatched run folder)."""


def feedforward_for(run: RunConfig, env: ExoAssistEnv) -> LagrangeFeedforward:
    """The Lagrange feedforward of ``run.baselines.lagrange`` for ``env`` (its own config)."""
    lag = run.baselines.lagrange
    motors = MotorMap.for_config(env.cfg, motors_of(env.cfg))
    return LagrangeFeedforward(env.cfg, env.layout, motors, lag.equations, lag.share, lag.phases)


class ResidualAction(gym.ActionWrapper[Any, Any, Any]):
    """The env with the policy's action added to the Lagrange feedforward (then clipped)."""

    def __init__(self, env: ExoAssistEnv, feedforward: LagrangeFeedforward) -> None:
        """Wraps ``env``; ``feedforward`` is evaluated at each observation."""
        super().__init__(env)
        self.feedforward = feedforward
        self._obs: NDArray[np.float32] | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        """Resets the env and keeps the observation for the first feedforward."""
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Steps with the summed action and keeps the observation for the next feedforward."""
        obs, reward, terminated, truncated, info = super().step(action)
        self._obs = obs
        return obs, float(reward), terminated, truncated, info

    def action(self, action: NDArray[np.float32]) -> NDArray[np.float32]:
        """The residual plus the feedforward at the last observation, clipped to [-1, 1]."""
        if self._obs is None:
            raise RuntimeError("ResidualAction.step() before reset()")
        base, _ = self.feedforward.predict(self._obs)
        total = np.asarray(action, dtype=np.float32) + base
        return np.asarray(np.clip(total, -1.0, 1.0), dtype=np.float32)


def _env_factory(
    run: RunConfig, monitor_dir: Path | None, rank: int
) -> Callable[[], gym.Env[Any, Any]]:
    def make() -> gym.Env[Any, Any]:
        env: gym.Env[Any, Any] = ExoAssistEnv(run.env)
        if run.train.residual:
            env = ResidualAction(env, feedforward_for(run, env))  # type: ignore[arg-type]
        filename = None if monitor_dir is None else str(monitor_dir / f"env_{rank}")
        return Monitor(env, filename=filename)

    return make


def make_vec_env(run: RunConfig, n_envs: int, seed: int, monitor_dir: Path | None = None) -> VecEnv:
    """``n_envs`` envs of ``run.env`` (residual-wrapped if configured), seeded seed + i."""
    fns = [_env_factory(run, monitor_dir, rank) for rank in range(n_envs)]
    venv: VecEnv = DummyVecEnv(fns) if run.train.vec_env == "dummy" else SubprocVecEnv(fns)
    venv.seed(seed)
    return venv


def _normalized(run: RunConfig, venv: VecEnv, training: bool) -> VecNormalize:
    t = run.train
    return VecNormalize(
        venv,
        training=training,
        norm_obs=t.normalize_observation,
        norm_reward=t.normalize_reward and training,
        gamma=run.ppo.gamma,
    )


def _atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Writes ``path`` through a temporary file and a rename (a kill leaves the old file)."""
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def _write_text(path: Path, text: str) -> None:
    """Writes a text file atomically (see :func:`_atomic_write`)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _save_pair(model: PPO, venv: VecNormalize, model_path: Path, stats_path: Path) -> None:
    """Saves a model and its normalisation statistics, each atomically."""
    # SB3 appends .zip to a path without it: give the temporary name its own .zip.
    tmp_model = model_path.with_name(model_path.stem + ".tmp.zip")
    model.save(tmp_model)
    os.replace(tmp_model, model_path)
    _atomic_write(stats_path, lambda p: venv.save(str(p)))


class CheckpointEvery(BaseCallback):
    """Saves model + normalisation every ``every`` steps and points ``latest.json`` at them."""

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
        n = self.num_timesteps
        model_path = self.folder / f"step_{n}.zip"
        stats_path = self.folder / f"step_{n}_vecnormalize.pkl"
        venv = self.model.get_env()
        assert isinstance(venv, VecNormalize)
        _save_pair(self.model, venv, model_path, stats_path)  # type: ignore[arg-type]
        latest = {"steps": n, "model": model_path.name, "vecnormalize": stats_path.name}
        _write_text(self.folder / LATEST, json.dumps(latest))


class SaveBestStatistics(BaseCallback):
    """With EvalCallback's new best model, saves the training env's normalisation too."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        venv = self.model.get_env()
        assert isinstance(venv, VecNormalize)
        _atomic_write(self.path, lambda p: venv.save(str(p)))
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


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in (*VERSIONED_PACKAGES, "exo_rl"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True)
class TrainResult:
    """Where a run's outputs are and how far it got.

    Attributes:
        run_dir: the run folder.
        steps: environment steps trained in total.
        final_model: path of the final model (its statistics beside it).
        best_model: path of the best evaluated model, or None without evaluations.
    """

    run_dir: Path
    steps: int
    final_model: Path
    best_model: Path | None


def _record_training_time(run_dir: Path, steps: int, seconds: float) -> None:
    """Adds a session's wall time to ``training.json`` (steps, wall time over all sessions)."""
    path = run_dir / TRAINING_FILE
    before = json.loads(path.read_text()) if path.exists() else {"wall_time_s": 0.0}
    entry = {"steps": steps, "wall_time_s": float(before["wall_time_s"]) + seconds}
    _write_text(path, json.dumps(entry))


def training_summary(run_dir: Path) -> dict[str, Any] | None:
    """``training.json`` of a finished run (steps, wall time in s over all sessions), or None."""
    path = Path(run_dir) / TRAINING_FILE
    return dict(json.loads(path.read_text())) if path.exists() else None


def _latest_checkpoint(run_dir: Path) -> tuple[Path, Path, int] | None:
    latest = run_dir / CHECKPOINTS / LATEST
    if not latest.exists():
        return None
    entry = json.loads(latest.read_text())
    folder = run_dir / CHECKPOINTS
    return folder / entry["model"], folder / entry["vecnormalize"], int(entry["steps"])


def _ppo(run: RunConfig, venv: VecNormalize) -> PPO:
    """A fresh PPO model: ``run.ppo``'s keys are PPO's own arguments of the same names."""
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
        TrainingError: a fresh run into a folder that holds one, a resume without a run or a
            checkpoint, or a resume with another config.
    """
    run_dir = Path(run_dir)
    config_path = run_dir / CONFIG_FILE
    checkpoint = None
    if resume:
        if not config_path.exists():
            raise TrainingError(f"{run_dir}: no run to resume ({CONFIG_FILE} missing)")
        if config_path.read_text() != dump_run_config(run):
            raise TrainingError(
                f"{run_dir}: the config differs from the run's {CONFIG_FILE}; resume with it"
            )
        checkpoint = _latest_checkpoint(run_dir)
        if checkpoint is None:
            raise TrainingError(f"{run_dir}: no checkpoint to resume from yet")
    elif config_path.exists():
        raise TrainingError(f"{run_dir} already holds a run; use --resume or another --out")
    for sub in (CHECKPOINTS, "logs", "monitor"):
        (run_dir / sub).mkdir(parents=True, exist_ok=True)
    if not resume:
        _write_text(config_path, dump_run_config(run))
        _write_text(run_dir / "versions.json", json.dumps(_versions(), indent=2))
    command = shlex.join(list(sys.argv if argv is None else argv))
    with (run_dir / "command.txt").open("a") as f:
        f.write(("resume: " if resume else "") + command + "\n")

    t = run.train
    set_random_seed(t.seed)
    seed = t.seed + (0 if checkpoint is None else checkpoint[2])  # fresh env seeds on resume
    train_venv = make_vec_env(run, t.n_envs, seed, run_dir / "monitor")
    if checkpoint is None:
        venv = _normalized(run, train_venv, training=True)
        model = _ppo(run, venv)
    else:
        model_path, stats_path, _ = checkpoint
        venv = VecNormalize.load(str(stats_path), train_venv)
        venv.training, venv.norm_reward = True, t.normalize_reward
        model = PPO.load(model_path, env=venv, device="cpu")
    model.set_logger(configure(str(run_dir / "logs"), ["csv", "tensorboard"]))

    eval_venv = _normalized(run, make_vec_env(run, 1, t.seed + EVAL_SEED_OFFSET), training=False)
    per_env = max(t.eval_every_steps // t.n_envs, 1)
    evaluation = EvalCallback(
        eval_venv,
        callback_on_new_best=SaveBestStatistics(run_dir / "best_vecnormalize.pkl"),
        n_eval_episodes=t.eval_episodes,
        eval_freq=per_env,
        log_path=str(run_dir / "logs"),
        best_model_save_path=str(run_dir),
        deterministic=True,
        verbose=0,
    )
    checkpoints = CheckpointEvery(run_dir / CHECKPOINTS, t.checkpoint_every_steps)
    remaining = t.total_timesteps - model.num_timesteps
    started = time.perf_counter()
    if remaining > 0:
        model.learn(
            total_timesteps=remaining,
            callback=CallbackList([checkpoints, evaluation, RewardTermLogger()]),
            reset_num_timesteps=checkpoint is None,
            progress_bar=t.progress_bar,
        )
    checkpoints.save()
    final = run_dir / "final_model.zip"
    _save_pair(model, venv, final, run_dir / "final_vecnormalize.pkl")
    _record_training_time(run_dir, model.num_timesteps, time.perf_counter() - started)
    train_venv.close()
    eval_venv.close()
    best = run_dir / "best_model.zip"
    return TrainResult(run_dir, model.num_timesteps, final, best if best.exists() else None)


class TrainedPolicy:
    """A saved PPO policy with its normalisation statistics, as a predictor.

    Observations are normalised with the saved statistics (frozen); with a residual run the
    Lagrange feedforward is added to the model's action, as in training.
    """

    def __init__(
        self, model: PPO, stats: VecNormalize | None, residual: LagrangeFeedforward | None
    ) -> None:
        """Wraps a model.

        Args:
            model: the PPO model.
            stats: its normalisation statistics (None: observations as they are).
            residual: the feedforward it adds to (None: the model's action alone).
        """
        self.model, self.stats, self.residual = model, stats, residual

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[NDArray[np.float32], Any]:
        """The model's action for raw (unnormalised) observations."""
        obs = np.asarray(observation, dtype=np.float32)
        seen = (
            obs if self.stats is None or not self.stats.norm_obs else self.stats.normalize_obs(obs)
        )
        action, state = self.model.predict(seen, state, episode_start, deterministic)
        action = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0)
        if self.residual is not None:
            base, _ = self.residual.predict(obs)
            action = np.clip(action + base, -1.0, 1.0).astype(np.float32)
        return action, state


def load_policy(
    run_dir: Path, which: str = "best", env_cfg: EnvConfig | None = None
) -> tuple[TrainedPolicy, RunConfig]:
    """The trained policy of a run folder and the run's config.

    Args:
        run_dir: a folder written by :func:`train`.
        which: ``"best"`` (falls back to final when there is no best model), ``"final"``, or
            ``"latest"`` (the newest checkpoint).
        env_cfg: the env the policy will act in (default: the run's own); its observation and
            action spaces must be the model's, and a residual policy's feedforward is
            computed for it (for its wearer).

    Raises:
        TrainingError: a folder without a run or without that model, or spaces that differ.
    """
    from exo_rl.config.loader import load_run_config

    run_dir = Path(run_dir)
    config_path = run_dir / CONFIG_FILE
    if not config_path.exists():
        raise TrainingError(f"{run_dir}: not a run folder ({CONFIG_FILE} missing)")
    run = load_run_config(config_path)
    if which == "latest":
        checkpoint = _latest_checkpoint(run_dir)
        if checkpoint is None:
            raise TrainingError(f"{run_dir}: no checkpoint yet")
        model_path, stats_path, _ = checkpoint
    else:
        names = ["best", "final"] if which == "best" else [which]
        candidates = [
            (run_dir / f"{n}_model.zip", run_dir / f"{n}_vecnormalize.pkl") for n in names
        ]
        found = [c for c in candidates if c[0].exists() and c[1].exists()]
        if not found:
            raise TrainingError(f"{run_dir}: no {which} model (with its normalisation) found")
        model_path, stats_path = found[0]
    model = PPO.load(model_path, device="cpu")
    target = run.env if env_cfg is None else env_cfg
    env = ExoAssistEnv(target)
    for what, ours, theirs in (
        ("observes", model.observation_space.shape, env.observation_space.shape),
        ("acts with", model.action_space.shape, env.action_space.shape),
    ):
        if ours != theirs:
            raise TrainingError(
                f"{model_path}: the model {what} shape {ours}, the env it is evaluated on "
                f"has {theirs}"
            )
    stats = VecNormalize.load(str(stats_path), DummyVecEnv([lambda: env]))
    stats.training, stats.norm_reward = False, False
    residual = feedforward_for(run, env) if run.train.residual else None
    return TrainedPolicy(model, stats, residual), run


__all__ = [
    "ResidualAction",
    "TrainResult",
    "TrainedPolicy",
    "TrainingError",
    "feedforward_for",
    "load_policy",
    "make_vec_env",
    "train",
]
