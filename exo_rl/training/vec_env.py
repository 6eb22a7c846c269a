"""The vectorised envs of a run and their normalisation statistics (``VecNormalize``).

Each env is ``run.env``, its action a residual on the configured base if ``train.residual``
(the Lagrange feedforward in the env's step, :func:`exo_rl.training.residual.base_torque_for`;
feedforward + PD around the envs, :class:`exo_rl.training.residual.ResidualVecEnv`), monitored
(SB3 ``Monitor``); with
``train.mirror`` the envs are seen through the mirrored view (:mod:`exo_rl.training.mirror`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

from exo_rl.config.run import RunConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.wearers import BaseTorque
from exo_rl.training.mirror import Mirror, MirroredVecEnv
from exo_rl.training.residual import base_torque_for, with_residual_base
from exo_rl.training.threaded_vec_env import ThreadedVecEnv


def _env_factory(
    run: RunConfig,
    base_torque: BaseTorque | None,
    monitor_dir: Path | None,
    rank: int,
    append: bool,
) -> Callable[[], gym.Env[Any, Any]]:
    def make() -> gym.Env[Any, Any]:
        env = ExoAssistEnv(run.env, base_torque=base_torque)
        if monitor_dir is None:
            return Monitor(env)
        filename = monitor_dir / f"env_{rank}"
        # SB3 writes the header only when it overrides; an appended file has one already.
        existing = filename.with_name(f"{filename.name}.{Monitor.EXT}").exists()
        return Monitor(env, filename=str(filename), override_existing=not (append and existing))

    return make


# The vector env class of each train.vec_env, given the env factories and the run config.
_VEC_ENVS: dict[str, Callable[[list[Callable[[], gym.Env[Any, Any]]], RunConfig], VecEnv]] = {
    "dummy": lambda fns, _: DummyVecEnv(fns),
    "subproc": lambda fns, _: SubprocVecEnv(fns),
    # ExoAssistEnv returns a new info, with new arrays, every step: no copy needed.
    "threads": lambda fns, run: ThreadedVecEnv(fns, run.train.vec_env_threads, copy_infos=False),
}


def vec_env_for(
    run: RunConfig,
    n_envs: int,
    seed: int,
    monitor_dir: Path | None = None,
    append_monitor: bool = False,
) -> VecEnv:
    """``n_envs`` envs of ``run.env`` (residual actions if configured), seeded seed + i.

    Args:
        run: the run config (``train.vec_env`` picks SB3's ``DummyVecEnv`` or
            ``SubprocVecEnv``, or :class:`ThreadedVecEnv`).
        n_envs: how many envs.
        seed: the seed of the first env.
        monitor_dir: where SB3's Monitor writes ``env_<i>`` episode logs (None: nowhere).
        append_monitor: append to the episode logs there (a resumed run) instead of
            starting them anew.
    """
    base = base_torque_for(run)
    fns = [_env_factory(run, base, monitor_dir, rank, append_monitor) for rank in range(n_envs)]
    venv = _VEC_ENVS[run.train.vec_env](fns, run)
    venv.seed(seed)
    venv = with_residual_base(run, venv)
    if run.train.mirror:
        return MirroredVecEnv(venv, Mirror.for_env(run.env))
    return venv


def normalized(run: RunConfig, venv: VecEnv, training: bool) -> VecNormalize:
    """``venv`` with fresh normalisation statistics as ``run.train`` asks.

    Args:
        run: the run config (which of observation and reward to normalise; the discount).
        venv: the envs to wrap.
        training: update the statistics and normalise the reward (False for evaluation envs,
            whose rewards are reported as they are).
    """
    t = run.train
    return VecNormalize(
        venv,
        training=training,
        norm_obs=t.normalize_observation,
        norm_reward=t.normalize_reward and training,
        gamma=run.ppo.gamma,
    )
