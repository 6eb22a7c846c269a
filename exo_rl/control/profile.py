"""The phase-scheduled assistance baseline: a torque curve over the gait cycle, per wearer.

Published hip and knee exoskeletons mostly assist with a fixed torque profile of the gait
phase, scaled to the wearer (:class:`exo_rl.config.baselines.ProfileConfig`, its sources).
:class:`PhaseProfile` gives the impaired leg's hip and knee, at each leg's own phase (the right
leg's observed phase, the left's half a cycle on), mass × (flexion bump - extension bump), each
bump a raised cosine (:func:`bump`); the healthy leg gets nothing. The mass and the impaired
side are the fitting's (what the clinician enters); without a fitting in the observation, the
config's, which must then be fixed. Clipped to the design limits like every baseline.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.baselines import PROFILE_JOINTS, ProfileConfig
from exo_rl.config.draw import require_fixed
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.control.baselines import Controller, MotorMap, phase_of
from exo_rl.envs.observations import FITTING_NAMES, ObservationLayout
from exo_rl.names import HALF_CYCLE, MOTORISED_JOINTS, N_MOTOR, SIDES

FloatArray = NDArray[np.float64]
PERCENT = 100.0
if PROFILE_JOINTS != MOTORISED_JOINTS:  # the profile's columns are the motors' (hip, knee)
    raise ImportError(f"the profile's joints {PROFILE_JOINTS} must be {MOTORISED_JOINTS}")


def bump(phase: FloatArray, peak_percent: float, width_percent: float) -> FloatArray:
    """A raised cosine of height 1 at ``peak_percent`` of the cycle, zero beyond ± width / 2.

    Periodic: a bump near heel strike wraps around the cycle's ends.
    """
    distance = np.mod(np.asarray(phase) - peak_percent / PERCENT + 0.5, 1.0) - 0.5
    half = 0.5 * width_percent / PERCENT
    inside = np.abs(distance) < half
    return np.where(inside, 0.5 * (1.0 + np.cos(math.pi * distance / half)), 0.0)


def _bump_nm_per_kg(
    profile: ProfileConfig, joint: str, direction: str, phase: FloatArray
) -> FloatArray:
    magnitude, peak, width = profile.bump(joint, direction)
    return np.asarray(magnitude * bump(phase, peak, width), dtype=np.float64)


def profile_nm_per_kg(profile: ProfileConfig, phase: FloatArray) -> FloatArray:
    """The profile's (hip, knee) torque per body mass at a leg's phase, N·m/kg, (..., 2)."""
    torque = [
        _bump_nm_per_kg(profile, joint, "flexion", phase)
        - _bump_nm_per_kg(profile, joint, "extension", phase)
        for joint in PROFILE_JOINTS
    ]
    return np.stack(torque, axis=-1)


class PhaseProfile(Controller):
    """:func:`profile_nm_per_kg` × the wearer's mass on the impaired leg (module docstring)."""

    def __init__(
        self,
        env_cfg: EnvConfig,
        layout: ObservationLayout,
        motors: MotorMap,
        profile: ProfileConfig,
    ) -> None:
        """Args: the env's config, observation layout and motor map; the profile.

        Raises:
            ValueError: no fitting in the observation and a drawn mass or a random side.
        """
        super().__init__(layout, motors)
        self.profile = profile
        self._fitted = "fitting" in layout.slices
        if not self._fitted:
            require_fixed(env_cfg, "a phase profile whose observation has no fitting")
            if env_cfg.impairment.side == "random":
                raise ValueError(
                    "phase_profile needs the impaired side: observe the fitting "
                    "(observation.fitting: true) or fix impairment.side"
                )
            self._mass = fixed_number(env_cfg.wearer.mass_kg, "wearer.mass_kg")
            self._left = env_cfg.impairment.side == "left"

    def _wearers(self, obs: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Each observation's mass (kg) and whether its impaired leg is the left."""
        n = obs.shape[0]
        if not self._fitted:
            return np.full(n, self._mass), np.full(n, self._left)
        part = self.layout.part(obs, "fitting").astype(np.float64)
        mass = part[:, FITTING_NAMES.index("mass_kg")]
        return mass, part[:, FITTING_NAMES.index("impaired_side_left")] > 0.0

    def commanded_torque_nm(self, obs: FloatArray) -> FloatArray:
        """Motor torques [left hip, knee, right hip, knee] before clipping, N·m, (n, 4)."""
        right_phase = phase_of(self.layout, obs)
        mass, left_impaired = self._wearers(obs)
        torque = np.zeros((obs.shape[0], N_MOTOR))
        per_side = len(MOTORISED_JOINTS)
        for s, side in enumerate(SIDES):
            phase = np.mod(right_phase - (HALF_CYCLE if side == "left" else 0.0), 1.0)
            impaired = left_impaired if side == "left" else ~left_impaired
            leg = profile_nm_per_kg(self.profile, phase) * mass[:, None]
            torque[:, s * per_side : (s + 1) * per_side] = np.where(impaired[:, None], leg, 0.0)
        return torque

    def actions(self, obs: FloatArray) -> NDArray[np.float32]:
        """The profile's torques clipped to the design limits, over the hardware peak."""
        return self.motors.action(self.commanded_torque_nm(obs))
