"""The policy protocol: anything evaluated like a stable-baselines3 policy.

Trained PPO agents (:class:`exo_rl.training.policy.TrainedPolicy`) and the analytic baselines
(:mod:`exo_rl.control.baselines`) both answer SB3's ``predict``, so one evaluation path
(:mod:`exo_rl.evaluation`) serves them all. A privileged baseline also has
``begin_episode(env)``, which the rollouts call after each reset to tell it the episode's
wearer (:mod:`exo_rl.control.impedance`).
"""

from __future__ import annotations

from typing import Any, Protocol

from numpy.typing import NDArray


class Predictor(Protocol):
    """SB3's ``predict``: an action for an observation (or a batch) and the recurrent state."""

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[Any, Any]:
        """The action for the observation, and the recurrent state (None if it has none)."""
        ...
