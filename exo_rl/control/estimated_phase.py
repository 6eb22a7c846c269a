"""A baseline that walks on the gait phase a device estimates, not on the simulator's clock.

The analytic controllers read two things off the observation that a device does not measure:
the gait phase (``gait_phase_sin_cos``) and the reference angles the wearer aims at
(``reference_angle_rad``, now and at each look-ahead). :class:`OnEstimatedPhase` gives its
controller an observation with both replaced by what a device has: the phase of
:func:`device_estimator` (the hip angles and the insoles) and
the reference of the device's model of the wearer (:func:`exo_rl.device.fitting.device_env`)
at that phase and at each look-ahead after it. Everything else passes as it is (the joint
velocities are still exact: the sensor mode of the observation is another piece).

The estimator has a state: one observation per call, and ``episode_start`` (or the first
call) starts it anew from that observation's fitting.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.control.baselines import observed_fittings
from exo_rl.control.predictor import Predictor
from exo_rl.device.fitting import device_env
from exo_rl.device.phase_estimation import PhasePortrait
from exo_rl.envs.observations import ObservationLayout
from exo_rl.names import JOINTS, SIDES
from exo_rl.sim.plan import reference_gait

_HIPS = [len(JOINTS) * s + JOINTS.index("hip") for s in range(len(SIDES))]


def device_estimator(
    env_cfg: EnvConfig, layout: ObservationLayout, first_obs: NDArray[np.floating], dt_s: float
) -> PhasePortrait:
    """The estimator a device set to the fitting of ``first_obs`` runs (one episode's).

    Its reference gait is the device's model of the wearer
    (:func:`exo_rl.device.fitting.device_env`: the config's centre at the fitting entered),
    as the analytic baselines have it; without a fitting in the observation, the config's own.
    """
    fitting = observed_fittings(layout, np.asarray(first_obs, np.float64)[None])[0]
    return PhasePortrait(reference_gait(device_env(env_cfg, fitting)), dt_s)


class OnEstimatedPhase:
    """``controller`` on the estimated phase and the device's reference (module docstring)."""

    def __init__(self, controller: Predictor, env_cfg: EnvConfig, layout: ObservationLayout):
        """Wraps ``controller``, acting in envs of ``env_cfg`` (observations of ``layout``)."""
        self.controller, self.env_cfg, self.layout = controller, env_cfg, layout
        self._estimator: PhasePortrait | None = None

    def begin_episode(self, env: Any) -> None:
        """Passes a privileged controller's episode on (the estimator restarts on its own)."""
        begin = getattr(self.controller, "begin_episode", None)
        if begin is not None:
            begin(env)

    def seen(self, observation: NDArray[Any], start: bool) -> NDArray[np.float32]:
        """The observation as the controller sees it: the estimated phase and reference."""
        obs = np.array(observation, dtype=np.float32).reshape(-1)
        if start or self._estimator is None:
            dt = self.env_cfg.sim.control_dt_s
            self._estimator = device_estimator(self.env_cfg, self.layout, obs, dt)
        hips = self.layout.part(obs, "joint_angle_rad")[_HIPS]
        phase = self._estimator.update(hips, self.layout.part(obs, "foot_contact"))
        obs[self.layout.slices["gait_phase_sin_cos"]] = (
            math.sin(2.0 * math.pi * phase),
            math.cos(2.0 * math.pi * phase),
        )
        lookahead = self.env_cfg.observation.lookahead_s
        obs[self.layout.slices["reference_angle_rad"]] = self._estimator.reference.at(
            phase, lookahead
        )
        return obs

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[Any, Any]:
        """The controller's action on the device's view of one observation.

        Raises:
            ValueError: a batch of more than one observation (the estimator has a state).
        """
        batch = np.atleast_2d(np.asarray(observation))
        if batch.shape[0] != 1:
            raise ValueError(
                f"OnEstimatedPhase takes one observation at a time, got {batch.shape[0]}"
            )
        start = episode_start is not None and bool(np.any(episode_start))
        seen = self.seen(batch[0], start).reshape(np.shape(observation))
        return self.controller.predict(seen, state, episode_start, deterministic)
