"""What the wearer's nervous system does: track the reference gait with its own joint torques.

The wearer's muscles are PD servos that run inside MuJoCo at every physics step (position
actuators ``human_<side>_<joint>``, gains and torque limits written by :mod:`exo_rl.model`
from :class:`exo_rl.config.NeuralConfig` and the impairment's strength, so weakness caps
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
(:func:`exo_rl.impairment.resistance_torques`) go to the ``reflex_*`` motors.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.gait.reference import GaitReference, GaitTable
from exo_rl.impairment import ImpairmentSample, resistance_torques
from exo_rl.model_parts import MIN_SERVO_STRENGTH
from exo_rl.names import JOINTS, SIDES

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class WearerCommand:
    """The wearer's commands of one control step, arrays of shape (2, 3) [side, joint].

    Attributes:
        servo_target: targets u of the ``human_*`` servos, rad.
        reflex_torque_nm: torques of the ``reflex_*`` motors, N·m.
        q_ref: the reference angles, rad (ankle 0).
    """

    servo_target: FloatArray
    reflex_torque_nm: FloatArray
    q_ref: FloatArray


class Wearer:
    """The wearer's controller for one episode (a gait, servo gains, an impairment)."""

    def __init__(
        self,
        gait: GaitReference,
        impairment: ImpairmentSample,
        servo_lead_s: FloatArray,
        servo_kp: FloatArray,
        table: GaitTable | None = None,
    ) -> None:
        """Prepares the controller.

        Args:
            gait: the reference gait (right leg at phase 0 = right heel strike).
            impairment: this episode's impairment.
            servo_lead_s: k_v / k_p of each servo, s, shape (2, 3).
            servo_kp: k_p of each servo, N·m/rad, shape (2, 3).
            table: ``gait`` tabulated (an environment builds it once, not per episode);
                None tabulates it here.
        """
        self.gait = gait
        self.table = GaitTable(gait) if table is None else table
        self.impairment = impairment
        self.servo_lead_s = np.asarray(servo_lead_s, dtype=np.float64)
        self.servo_kp = np.asarray(servo_kp, dtype=np.float64)
        strength = np.array([[impairment.strength(side, j) for j in JOINTS] for side in SIDES])
        # The servo's gains carry the strength (the model scales them), so the feedforward is
        # divided by the healthy gain: a weak joint delivers strength × the support torque.
        self.healthy_kp = self.servo_kp / np.maximum(strength, MIN_SERVO_STRENGTH)
        # Only spasticity and contractures cause reflex torques (weakness is in the servo's
        # gains): the other joints' reflex torque is 0 and is not evaluated.
        self._resisting = [
            (len(JOINTS) * i + j, imp)
            for i, side in enumerate(SIDES)
            for j, joint in enumerate(JOINTS)
            if (imp := impairment.joint(side, joint)).spasticity_nm_s_per_rad > 0.0
            or imp.rom_rad is not None
        ]
        self._lead = self.servo_lead_s.ravel().tolist()
        self._healthy_kp = self.healthy_kp.ravel().tolist()

    def reference(self, t: float) -> tuple[FloatArray, FloatArray]:
        """Reference angles and velocities at ``t`` (s), shapes (2, 3) [side, joint]."""
        return self.table.at(t)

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
        flat = [np.ravel(x).tolist() for x in (q_ref, qd_ref, q, qd, support_nm)]
        target, reflex = self.controls(*flat)
        return WearerCommand(np.reshape(target, (2, 3)), np.reshape(reflex, (2, 3)), q_ref)

    def controls(
        self,
        q_ref: Sequence[float],
        qd_ref: Sequence[float],
        q: Sequence[float],
        qd: Sequence[float],
        support_nm: Sequence[float],
    ) -> tuple[list[float], list[float]]:
        """:meth:`command` on flat side-major sequences of 6 floats (the environment's step).

        Args:
            q_ref: reference angles, rad.
            qd_ref: reference velocities, rad/s.
            q: joint angles, rad.
            qd: joint velocities, rad/s.
            support_nm: the support feedforward torque, N·m.

        Returns:
            (servo targets u, rad; reflex torques, N·m), flat side-major lists of 6.
        """
        lead, kp = self._lead, self._healthy_kp
        target = [q_ref[k] + lead[k] * qd_ref[k] + support_nm[k] / kp[k] for k in range(len(kp))]
        reflex = [0.0] * len(kp)
        for k, impairment in self._resisting:
            reflex[k] = resistance_torques(impairment, q[k], qd[k])
        return target, reflex
