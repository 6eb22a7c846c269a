"""The residual action: the policy's action added to the Lagrange feedforward, then clipped.

With ``train.residual`` the agent learns a correction to the feedforward of
``run.baselines.lagrange``. In the training envs the env's compiled step adds it
(:func:`base_torque_for` is the env's ``base_torque``); in evaluation
:class:`exo_rl.training.policy.TrainedPolicy` adds it with :func:`with_feedforward`. Both run
the definitions of :mod:`exo_rl.envs.feedforward`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import LagrangeFeedforward, MotorMap, lagrange_torque, motors_of
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.feedforward import PhaseTorque, residual_actions


def base_torque_for(run: RunConfig) -> PhaseTorque | None:
    """The training envs' ``base_torque``: the Lagrange table with ``train.residual``, else None."""
    if not run.train.residual:
        return None
    lag = run.baselines.lagrange
    return lagrange_torque(run.env, lag.equations, lag.share, lag.phases)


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
