"""The residual action: the policy's action added to the Lagrange feedforward, then clipped.

With ``train.residual`` the agent learns a correction to the feedforward of
``run.baselines.lagrange``. In the training envs the env's compiled step adds it
(:func:`base_torque_for` is the env's ``base_torque``); in evaluation
:class:`exo_rl.training.policy.TrainedPolicy` adds it with :func:`with_feedforward`. Both run
the definitions of :mod:`exo_rl.envs.feedforward`.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import (
    LagrangeFeedforward,
    MotorMap,
    device_feedforward,
    episode_base_torque,
    motors_of,
)
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.feedforward import residual_actions
from exo_rl.envs.wearers import BaseTorque


def base_torque_for(run: RunConfig) -> BaseTorque | None:
    """The training envs' ``base_torque`` with ``train.residual`` (else None).

    With the fitting in the observation, the function of an episode's config that gives the
    Lagrange table of its fitting (:func:`exo_rl.control.baselines.episode_base_torque`,
    what the feedforward reads from that episode's observations); without it, the table of
    the fixed config.
    """
    if not run.train.residual:
        return None
    lag = run.baselines.lagrange
    options = (lag.equations, lag.share, lag.phases)
    if run.env.observation.fitting:
        return functools.partial(episode_base_torque, run.env, options)
    return device_feedforward(run.env, None, *options)


def feedforward_for(run: RunConfig, env: ExoAssistEnv) -> LagrangeFeedforward:
    """The Lagrange feedforward of ``run.baselines.lagrange`` for ``env`` (its own config)."""
    lag = run.baselines.lagrange
    motors = MotorMap.for_config(env.cfg, motors_of(env.cfg))
    return LagrangeFeedforward(env.cfg, env.layout, motors, lag.equations, lag.share, lag.phases)


def with_feedforward(
    action: Any, feedforward: LagrangeFeedforward, observation: NDArray[Any]
) -> NDArray[np.float32]:
    """``action`` plus the feedforward at ``observation`` (raw), clipped to [-1, 1].

    One observation or a batch (leading axis), as the env's step adds its base.
    """
    base, _ = feedforward.predict(observation)
    residual = np.asarray(action, dtype=np.float32)
    if residual.shape != base.shape:
        raise ValueError(
            f"actions of shape {residual.shape} for observations giving {base.shape} actions"
        )
    total = residual_actions(np.atleast_2d(residual), np.atleast_2d(base))
    return total.reshape(residual.shape)
