"""The residual action: the policy's action added to the Lagrange feedforward, then clipped.

With ``train.residual`` the agent learns a correction to the feedforward of
``run.baselines.lagrange``; :class:`ResidualAction` adds it in the training envs and
:class:`exo_rl.training.policy.TrainedPolicy` in evaluation, both with :func:`with_feedforward`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import LagrangeFeedforward, MotorMap, motors_of
from exo_rl.envs.exo_assist import ExoAssistEnv


def feedforward_for(run: RunConfig, env: ExoAssistEnv) -> LagrangeFeedforward:
    """The Lagrange feedforward of ``run.baselines.lagrange`` for ``env`` (its own config)."""
    lag = run.baselines.lagrange
    motors = MotorMap.for_config(env.cfg, motors_of(env.cfg))
    return LagrangeFeedforward(env.cfg, env.layout, motors, lag.equations, lag.share, lag.phases)


def with_feedforward(
    action: Any, feedforward: LagrangeFeedforward, observation: NDArray[Any]
) -> NDArray[np.float32]:
    """``action`` plus the feedforward at ``observation`` (raw), clipped to [-1, 1]."""
    base, _ = feedforward.predict(observation)
    total = np.asarray(action, dtype=np.float32) + base
    return np.asarray(np.clip(total, -1.0, 1.0), dtype=np.float32)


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
        return with_feedforward(action, self.feedforward, self._obs)
