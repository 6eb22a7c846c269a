"""The privileged impedance baseline: the impaired joints' missing servo stiffness and damping.

The wearer's servos (:mod:`exo_rl.envs.wearer_control`) are k_p (q_ref - q) + k_v (q̇_ref - q̇)
with gains scaled by each joint's strength. :class:`ImpedancePrivileged` gives back what the
impairment took, (k_p,healthy - k_p) (q_ref - q) + (k_v,healthy - k_v) (q̇_ref - q̇) per motor,
untuned. It must be told each episode's wearer (:meth:`ImpedancePrivileged.begin_episode`,
which the rollouts call after every reset): the gains carry the impairment's strength, which
no device measures. That makes it a reference for what knowing the impairment is worth, not
a competitor: the reports name it privileged and leave it out of "the best baseline"
(:data:`exo_rl.config.baselines.PRIVILEGED_BASELINES`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.control.baselines import Controller, MotorMap, rows_by_fitting, tracking_errors
from exo_rl.envs.observations import ObservationLayout
from exo_rl.names import MOTOR_JOINT

FloatArray = NDArray[np.float64]


class ImpedancePrivileged(Controller):
    """The missing servo impedance of the episode's wearer (module docstring)."""

    def __init__(self, env_cfg: EnvConfig, layout: ObservationLayout, motors: MotorMap) -> None:
        """Args: the env's config, observation layout and motor map."""
        super().__init__(layout, motors)
        self.env_cfg = env_cfg
        self._gains: tuple[FloatArray, FloatArray] | None = None

    def begin_episode(self, env: Any) -> None:
        """Reads the episode's servo gains from the env (an :class:`ExoAssistEnv`) after reset."""
        wearer = env.wearer_controller
        missing = np.maximum(wearer.healthy_kp - wearer.servo_kp, 0.0)  # (2, 3) N·m/rad
        joints = list(MOTOR_JOINT)
        kp = missing.ravel()[joints]
        kv = (missing * wearer.servo_lead_s).ravel()[joints]  # k_v = lead · k_p
        self._gains = (kp, kv)

    def actions(self, obs: FloatArray) -> NDArray[np.float32]:
        """The missing impedance's torques clipped to the design limits, over the peak.

        Raises:
            RuntimeError: before the first :meth:`begin_episode`.
        """
        if self._gains is None:
            raise RuntimeError(
                "impedance_privileged has not been told the episode's wearer: call "
                "begin_episode(env) after each reset (exo_rl.evaluation.rollout does)"
            )
        kp, kv = self._gains
        torque = np.empty((obs.shape[0], len(kp)))
        for fitting, rows in rows_by_fitting(self.layout, obs).items():
            error, rate_error = tracking_errors(self.env_cfg, self.layout, obs[rows], fitting)
            torque[rows] = kp * error + kv * rate_error
        return self.motors.action(torque)
