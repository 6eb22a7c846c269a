"""The residual action: the policy's action added to an analytic base controller, then clipped.

With ``train.residual`` the agent learns a correction to the baseline named by
``train.residual_base``:

- ``lagrange``: the feedforward of ``run.baselines.lagrange``, a table over the gait phase. In
  the training envs the env's compiled step adds it (:func:`base_torque_for` is the env's
  ``base_torque``);
- ``lagrange_pd``: that feedforward plus the PD feedback of ``run.baselines.pd``, a function of
  the observation, added by :class:`ResidualVecEnv` around the training envs;
- ``phase_profile``: the assistance profile of ``run.baselines.profile`` over the gait phase
  the observation shows (on the sensor observation, the device's estimate), added the same way.

In evaluation :class:`exo_rl.training.policy.TrainedPolicy` adds either with
:func:`with_feedforward`, the baseline's own ``predict`` (the one the evaluation reports as the
baseline). All run the clip of :func:`exo_rl.envs.feedforward.residual_actions`.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from exo_rl.config.env import EnvConfig
from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import (
    Controller,
    LagrangeFeedforward,
    device_feedforward,
    episode_base_torque,
)
from exo_rl.control.profile import PhaseProfile
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.feedforward import residual_actions
from exo_rl.envs.observations import ObservationLayout, layout_for
from exo_rl.envs.wearers import BaseTorque


def base_torque_for(run: RunConfig) -> BaseTorque | None:
    """The training envs' ``base_torque`` with ``train.residual`` on ``lagrange`` (else None).

    With the fitting in the observation, the function of an episode's config that gives the
    Lagrange table of its fitting (:func:`exo_rl.control.baselines.episode_base_torque`,
    what the feedforward reads from that episode's observations); without it, the table of
    the fixed config.
    """
    if not run.train.residual or run.train.residual_base != "lagrange":
        return None
    lag = run.baselines.lagrange
    options = (lag.equations, lag.share, lag.phases)
    if run.env.observation.fitting:
        return functools.partial(episode_base_torque, run.env, options)
    return device_feedforward(run.env, None, *options)


def feedforward_for(run: RunConfig, env: ExoAssistEnv) -> Controller:
    """The residual's base (``run.train.residual_base``) for ``env`` (its own config)."""
    return _base_controller(run, env.cfg, env.layout)


def with_residual_base(run: RunConfig, venv: VecEnv) -> VecEnv:
    """``venv`` (envs of ``run.env``) inside its residual base, if that base reads observations.

    ``lagrange_pd``, ``phase_profile``: in :class:`ResidualVecEnv`; no residual, or the
    feedforward (which the envs' own step adds): ``venv`` itself.
    """
    base = residual_base_for(run)
    return venv if base is None else ResidualVecEnv(venv, base, run.train.residual_authority)


def residual_base_for(run: RunConfig) -> Controller | None:
    """The base added around envs of ``run.env`` (``lagrange_pd``, ``phase_profile``), or None.

    None without a residual, or with the feedforward the envs' own step adds (``lagrange``).
    """
    if not run.train.residual or run.train.residual_base == "lagrange":
        return None
    return _base_controller(run, run.env, layout_for(run.env))


def _base_controller(run: RunConfig, env_cfg: EnvConfig, layout: ObservationLayout) -> Controller:
    """The baseline ``run.train.residual_base`` for envs of ``env_cfg`` (their layout).

    Its PD gains are ``train.residual_pd_scale`` times the tuned ones (``baselines.pd``);
    it reads the observation's phase (``baselines.phase`` is for the comparison; the sensor
    observation's is the device's estimate).
    """
    scale, pd = run.train.residual_pd_scale, run.baselines.pd
    gains = {k: scale * v for k, v in pd.model_dump().items()}
    # the base reads the env's own observation, whatever phase the baselines are compared on
    phase = "estimated" if layout.sensors else "simulator"
    update = {"pd": pd.model_copy(update=gains), "phase": phase}
    baselines = run.baselines.model_copy(update=update)
    base = build_baseline(run.train.residual_base, env_cfg, layout, baselines)
    assert isinstance(base, LagrangeFeedforward | PhaseProfile)
    return base


class ResidualVecEnv(VecEnvWrapper):
    """Envs whose actions are residuals on a base controller computed from the observation.

    For a base the env's compiled step cannot add (``residual_base: lagrange_pd``, whose PD
    reads the joint angles and velocities; ``phase_profile``): the action sent to the envs is
    :func:`with_feedforward` of the policy's action at each env's last (raw) observation, as
    :class:`exo_rl.training.policy.TrainedPolicy` does in evaluation. It sits inside the
    mirror and the normalisation, next to the envs.
    """

    def __init__(self, venv: VecEnv, base: Controller, authority: float = 1.0) -> None:
        super().__init__(venv)
        self.base, self.authority = base, authority
        self._obs: NDArray[Any] | None = None

    def reset(self) -> Any:
        """The envs' first observations (kept: the base acts on them)."""
        obs = self.venv.reset()
        self._obs = np.asarray(obs)
        return obs

    def step_async(self, actions: NDArray[Any]) -> None:
        """Sends the residual ``actions`` plus the base at the last observations."""
        if self._obs is None:
            raise RuntimeError("ResidualVecEnv.step_async before reset")
        self.venv.step_async(with_feedforward(actions, self.base, self._obs, self.authority))

    def step_wait(self) -> Any:
        """The step's results (the observations kept for the next step's base)."""
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = np.asarray(obs)
        return obs, rewards, dones, infos


def with_feedforward(
    action: Any,
    feedforward: Controller,
    observation: NDArray[Any],
    authority: float = 1.0,
) -> NDArray[np.float32]:
    """``authority`` x ``action`` plus the feedforward at ``observation`` (raw), clipped.

    Clipped to [-1, 1]; ``authority`` is ``train.residual_authority``, how far from its base
    the residual may move. One observation or a batch (leading axis), as the env's step adds
    its base.
    """
    base, _ = feedforward.predict(observation)
    residual = np.asarray(action, dtype=np.float32) * np.float32(authority)
    if residual.shape != base.shape:
        raise ValueError(
            f"actions of shape {residual.shape} for observations giving {base.shape} actions"
        )
    total = residual_actions(np.atleast_2d(residual), np.atleast_2d(base))
    return total.reshape(residual.shape)
