"""What the wearer's nervous system does: track the reference gait with its own joint torques.

The wearer's muscles are PD servos that run inside MuJoCo at every physics step (position
actuators ``human_<side>_<joint>``, gains and torque limits written by :mod:`exo_rl.sim.builder`
from :class:`exo_rl.config.env.NeuralConfig` and the impairment's strength, so weakness caps
what the wearer can produce). Once per control step the wearer sets each servo's target to
(:func:`servo_target`)

    u = q_ref + (k_v / k_p) · q̇_ref + τ_support / k_p,

so that the servo torque k_p (u - q) - k_v q̇ = k_p (q_ref - q) + k_v (q̇_ref - q̇) + τ_support:
tracking of the reference angle and velocity plus a feedforward τ_support that holds the body
up (:func:`exo_rl.envs.support.support_torques`, the support synergy). The ankle follows the
gait's ankle curve where the preset has one (the OpenSim refit), else neutral (0). The impaired
leg's spasticity and contractures (:func:`resistance_torque`, from the episode's
:class:`exo_rl.body.impairment.ImpairmentSample`) go to the ``reflex_*`` motors.

The functions here are compiled (:mod:`exo_rl.envs.compiled`) and are what the environment's
step runs (:func:`exo_rl.envs.kernels.control`); :class:`WearerController` holds what they
need of one episode.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ImpairmentSample
from exo_rl.envs.compiled import compiled
from exo_rl.envs.reference import gait_time, wearer_reference
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, N_LEG, SIDES
from exo_rl.sim.plan import MIN_SERVO_STRENGTH
from exo_rl.sim.pose import reference_angles

FloatArray = NDArray[np.float64]


class WearerController:
    """The wearer's controller for one episode (a gait, servo gains, an impairment)."""

    def __init__(
        self,
        gait: GaitReference,
        impairment: ImpairmentSample,
        servo_lead_s: FloatArray,
        servo_kp: FloatArray,
        gait_rows: FloatArray,
        clock: FloatArray,
        reference_floor: FloatArray,
        floor_width: float,
    ) -> None:
        """Prepares the controller.

        Args:
            gait: the reference gait (right leg at phase 0 = right heel strike).
            impairment: this episode's impairment.
            servo_lead_s: k_v / k_p of each servo, s, shape (2, 3).
            servo_kp: k_p of each servo, N·m/rad, shape (2, 3).
            gait_rows: the gait as the compiled step reads it
                (:func:`exo_rl.envs.reference.gait_coefficients`).
            clock: the episode's strides (:func:`exo_rl.envs.reference.gait_clock`).
            reference_floor: each leg joint's floor, rad, flat side-major (-inf: none;
                :func:`exo_rl.envs.reference.floored_reference`).
            floor_width: how gradually the reference bends onto it, rad.
        """
        self.gait = gait
        self.gait_rows = gait_rows
        self.clock = clock
        self.reference_floor = np.asarray(reference_floor, dtype=np.float64)
        self.floor_width = float(floor_width)
        self.impairment = impairment
        self.servo_lead_s = np.asarray(servo_lead_s, dtype=np.float64)
        self.servo_kp = np.asarray(servo_kp, dtype=np.float64)
        strength = np.array([[impairment.strength(side, j) for j in JOINTS] for side in SIDES])
        # The servo's gains carry the strength (the model scales them), so the feedforward is
        # divided by the healthy gain: a weak joint delivers strength × the support torque.
        self.healthy_kp = self.servo_kp / np.maximum(strength, MIN_SERVO_STRENGTH)

    def reference(self, t: float) -> tuple[FloatArray, FloatArray]:
        """The reference as the wearer aims at it at ``t`` (s), shapes (2, 3) [side, joint].

        Angles and velocities of :func:`exo_rl.envs.reference.wearer_reference`, what the
        compiled step runs; without stride variability and floors, the gait's own.
        """
        if self.clock.shape[0] == 0 and np.all(self.reference_floor == -np.inf):
            return reference_angles(self.gait, t)
        at = gait_time(self.clock, self.gait.period_s, t)
        q, qd = np.zeros((len(SIDES), len(JOINTS))), np.zeros((len(SIDES), len(JOINTS)))
        floor, width = self.reference_floor, self.floor_width
        for k in range(N_LEG):
            q.flat[k], qd.flat[k] = wearer_reference(self.gait_rows, k, at, floor[k], width)
        return q, qd

    def delivered_support(self, acting: FloatArray) -> FloatArray:
        """The servos' share of the support torques ``acting``, N·m, shape (2, 3).

        ``acting`` is the support synergy's torque as the healthy servos would give it (flat,
        side-major: the kernel's ``support_nm``); a servo of strength s carries s times it in
        its target (:func:`servo_target`), before its torque limit.
        """
        shape = self.servo_kp.shape
        delivered = np.asarray(acting, dtype=np.float64).reshape(shape) * self.servo_kp
        return np.asarray(delivered / self.healthy_kp, dtype=np.float64)

    def gait_time(self, t: float) -> float:
        """The gait time τ at ``t`` (s): the reference's clock as the wearer walks it."""
        return float(gait_time(self.clock, self.gait.period_s, t)[0])


@compiled
def servo_target(
    q_ref: float, qd_ref: float, lead_s: float, support_nm: float, healthy_kp: float
) -> float:
    """Target u = q_ref + lead · q̇_ref + τ_support / k_p,healthy of one ``human_*`` servo, rad.

    Args:
        q_ref: the joint's reference angle, rad.
        qd_ref: its reference velocity, rad/s.
        lead_s: the servo's k_v / k_p, s.
        support_nm: the joint's support torque, N·m.
        healthy_kp: the servo's k_p at full strength (:attr:`WearerController.healthy_kp`).
    """
    return q_ref + lead_s * qd_ref + support_nm / healthy_kp


@compiled
def resistance_torque(
    q: float,
    qd: float,
    spasticity_gain: float,
    spasticity_threshold: float,
    spasticity_direction: float,
    rom_lo: float,
    rom_hi: float,
    rom_stiffness: float,
) -> float:
    """Spasticity and contracture torque of one joint, N·m (clinical sign, flexion positive).

    Spasticity (Lance 1980): above the stretch-velocity threshold v0 the joint resists with
    -k (|q̇| - v0) sign(q̇), where q̇ stretches the spastic muscles. Contracture: outside the
    range [lo, hi] the joint is pushed back with K_ROM times the distance beyond the bound.
    The parameters are those of the joint's
    :class:`exo_rl.body.impairment.JointImpairment`.

    Args:
        q: joint angle, rad (clinical).
        qd: joint angular velocity, rad/s.
        spasticity_gain: k, N·m·s/rad (0: not spastic).
        spasticity_threshold: v0, rad/s.
        spasticity_direction: +1 resists flexion only, -1 extension only, 0 both.
        rom_lo: lower bound of the range of motion, rad (-inf where not reduced).
        rom_hi: its upper bound, rad (inf where not reduced).
        rom_stiffness: K_ROM, N·m/rad.
    """
    tau = 0.0
    excess = abs(qd) - spasticity_threshold
    stretching = spasticity_direction * qd >= 0.0
    if spasticity_gain > 0.0 and excess > 0.0 and stretching:
        tau -= math.copysign(spasticity_gain * excess, qd)
    if q < rom_lo:
        tau += rom_stiffness * (rom_lo - q)
    elif q > rom_hi:
        tau -= rom_stiffness * (q - rom_hi)
    return tau
