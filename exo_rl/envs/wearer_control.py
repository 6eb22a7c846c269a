"""What the wearer's nervous system does: track the reference gait with its own joint torques.

The wearer's muscles are PD servos that run inside MuJoCo at every physics step (position
actuators ``human_<side>_<joint>``, gains and torque limits written by :mod:`exo_rl.sim.builder`
from :class:`exo_rl.config.env.NeuralConfig` and the impairment's strength, so weakness caps
what the wearer can produce). Once per control step the wearer sets each servo's target to

    u = q_ref + (k_v / k_p) · q̇_ref + τ_support / k_p,

so that the servo torque k_p (u - q) - k_v q̇ = k_p (q_ref - q) + k_v (q̇_ref - q̇) + τ_support:
tracking of the reference angle and velocity plus a feedforward τ_support that holds the body
up. τ_support (computed by :mod:`exo_rl.envs.physics`) is the joint torque that balances
gravity with the body weight (less the harness) carried by the feet on the floor: an
anti-gravity support synergy; without it a PD servo of physiological bandwidth cannot carry
stance (the model's stability sweep shows the collapse). The ankle follows the gait's ankle
curve where the preset has one (the OpenSim refit), else neutral (0). The impaired leg's
spasticity and contractures
(:func:`exo_rl.body.impairment.resistance_torques`) go to the ``reflex_*`` motors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ImpairmentSample, resistance_torques
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, SIDES
from exo_rl.sim.index import reference_angles
from exo_rl.sim.plan import MIN_SERVO_STRENGTH

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class WearerCommand:
    """The wearer's commands of one control step, arrays of shape (2, 3) [side, joint].

    Attributes:
        servo_target: targets u of the ``human_*`` servos, rad.
        reflex_torque_nm: torques of the ``reflex_*`` motors, N·m.
        q_ref: the reference angles, rad (the ankle's from the gait, 0 without one).
    """

    servo_target: FloatArray
    reflex_torque_nm: FloatArray
    q_ref: FloatArray


class Wearer:
    """The wearer's controller for one episode (a gait, servo gains, an impairment).

    This is the definition; the environment's step runs it compiled
    (:func:`exo_rl.envs.kernels.control`, with :attr:`healthy_kp` from here).
    """

    def __init__(
        self,
        gait: GaitReference,
        impairment: ImpairmentSample,
        servo_lead_s: FloatArray,
        servo_kp: FloatArray,
    ) -> None:
        """Prepares the controller.

        Args:
            gait: the reference gait (right leg at phase 0 = right heel strike).
            impairment: this episode's impairment.
            servo_lead_s: k_v / k_p of each servo, s, shape (2, 3).
            servo_kp: k_p of each servo, N·m/rad, shape (2, 3).
        """
        self.gait = gait
        self.impairment = impairment
        self.servo_lead_s = np.asarray(servo_lead_s, dtype=np.float64)
        self.servo_kp = np.asarray(servo_kp, dtype=np.float64)
        strength = np.array([[impairment.strength(side, j) for j in JOINTS] for side in SIDES])
        # The servo's gains carry the strength (the model scales them), so the feedforward is
        # divided by the healthy gain: a weak joint delivers strength × the support torque.
        self.healthy_kp = self.servo_kp / np.maximum(strength, MIN_SERVO_STRENGTH)

    def reference(self, t: float) -> tuple[FloatArray, FloatArray]:
        """Reference angles and velocities at ``t`` (s), shapes (2, 3) [side, joint]."""
        return reference_angles(self.gait, t)

    def command(
        self, t: float, q: FloatArray, qd: FloatArray, support_nm: FloatArray
    ) -> WearerCommand:
        """Servo targets and reflex torques at time ``t`` (s since right heel strike).

        Args:
            t: time, s.
            q: joint angles, rad, shape (2, 3).
            qd: joint velocities, rad/s, shape (2, 3).
            support_nm: the support feedforward torque, N·m, shape (2, 3).
        """
        q_ref, qd_ref = self.reference(t)
        target = q_ref + self.servo_lead_s * qd_ref + np.asarray(support_nm) / self.healthy_kp
        reflex = np.array(
            [
                [
                    resistance_torques(self.impairment.joint(side, joint), q[i, j], qd[i, j])
                    for j, joint in enumerate(JOINTS)
                ]
                for i, side in enumerate(SIDES)
            ]
        )
        return WearerCommand(target, reflex, q_ref)
