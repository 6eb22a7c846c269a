"""What the wearer's nervous system does: track the reference gait with its own joint torques.

Pure numpy. The wearer's muscles are PD servos that run inside MuJoCo at every physics step
(position actuators ``human_<side>_<joint>``, gains and torque limits written by
:mod:`exo_rl.model` from :class:`exo_rl.config.NeuralConfig` and the impairment's strength).
Once per control step the wearer sets each servo's target to

    u = q_ref + (k_v / k_p) · q̇_ref,

so that the servo torque k_p (u - q) - k_v q̇ = k_p (q_ref - q) + k_v (q̇_ref - q̇) tracks the
reference velocity as well as its angle; k_v / k_p = 2ζ / ωn for every joint. The ankle has
no reference in the gait presets: its target is neutral (0). The impaired leg's spasticity and
contractures (:func:`exo_rl.impairment.resistance_torques`) go to the ``reflex_*`` motors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.config import NeuralConfig, Side
from exo_rl.gait.reference import GaitReference
from exo_rl.impairment import JOINTS, ImpairmentSample, resistance_torques

FloatArray = NDArray[np.float64]
LEG_ORDER: tuple[Side, Side] = ("left", "right")


def velocity_lead_s(neural: NeuralConfig) -> float:
    """k_v / k_p of the wearer's servos, s (2ζ / ωn)."""
    return 2.0 * neural.damping_ratio / (2.0 * math.pi * neural.natural_frequency_hz)


@dataclass(frozen=True)
class WearerCommand:
    """The wearer's commands of one control step.

    Joint order: left hip, knee, ankle, right hip, knee, ankle.

    Attributes:
        servo_target_rad: targets u of the ``human_*`` servos, rad, shape (6,).
        reflex_torque_nm: torques of the ``reflex_*`` motors, N·m, shape (6,).
        reference_rad: the reference angles of hip and knee (left hip, left knee, right hip,
            right knee), rad, shape (4,).
    """

    servo_target_rad: FloatArray
    reflex_torque_nm: FloatArray
    reference_rad: FloatArray


class Wearer:
    """The wearer's controller for one episode (a gait, a neural config, an impairment)."""

    def __init__(self, gait: GaitReference, neural: NeuralConfig, impairment: ImpairmentSample):
        """Prepares the controller.

        Args:
            gait: the reference gait (right leg at phase 0 = right heel strike).
            neural: the wearer's servo bandwidth and damping.
            impairment: this episode's impairment.
        """
        self.gait = gait
        self.impairment = impairment
        self.lead_s = velocity_lead_s(neural)
        self._joints = [(side, joint) for side in LEG_ORDER for joint in JOINTS]

    def reference(self, t: float) -> FloatArray:
        """Hip and knee reference of both legs at time t (s), rad, shape (4,)."""
        return np.concatenate([self.gait.state(t, side).q for side in LEG_ORDER])

    def command(self, t: float, q: FloatArray, qd: FloatArray) -> WearerCommand:
        """The servo targets and reflex torques at time t (s) for joint state q, qd (6,)."""
        targets = np.zeros(6)
        reference = np.empty(4)
        for leg, side in enumerate(LEG_ORDER):
            state = self.gait.state(t, side)
            targets[3 * leg : 3 * leg + 2] = state.q + self.lead_s * state.qd
            reference[2 * leg : 2 * leg + 2] = state.q
        reflex = np.array(
            [
                resistance_torques(self.impairment.joint(side, joint), float(q[k]), float(qd[k]))
                for k, (side, joint) in enumerate(self._joints)
            ]
        )
        return WearerCommand(targets, reflex, reference)
