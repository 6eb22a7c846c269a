"""Physical quantities read off a compiled model once (its ids: :mod:`exo_rl.sim.index`)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from exo_rl.sim.index import ModelIndex

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ModelQuantities:
    """Values of a compiled model that the environment and the studies read, SI units.

    Attributes:
        servo_kp: kp of each of the wearer's servos, N·m/rad, shape (2, 3) [side, joint] (the
            impairment's strength included).
        servo_lead_s: kv / kp of each servo, s, shape (2, 3): ctrl = q_ref + lead · qd_ref
            (:func:`servo_ctrl`).
        belt_speed_m_s: speed of the belt (backward), m/s; 0 unless treadmill.
        standing_hip_height_m: height of the hip joint centres with the pelvis slides at 0:
            standing (sole on the floor, neutral posture), or the fixed height when suspended, m.
    """

    servo_kp: FloatArray
    servo_lead_s: FloatArray
    belt_speed_m_s: float
    standing_hip_height_m: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel, index: ModelIndex) -> ModelQuantities:
        """Reads the values off ``model`` (``index`` is its :class:`ModelIndex`)."""
        human = index.human_actuator
        kp = np.asarray(model.actuator_gainprm[human, 0])
        lead = -model.actuator_biasprm[human, 2] / kp
        kp.flags.writeable = lead.flags.writeable = False
        return cls(
            servo_kp=kp,
            servo_lead_s=lead,
            belt_speed_m_s=float(-model.geom_surfacevel[index.floor_geom, 0]),
            standing_hip_height_m=float(model.body_pos[index.pelvis_body, 2]),
        )


def servo_ctrl(quantities: ModelQuantities, q_ref: ArrayLike, qd_ref: ArrayLike) -> FloatArray:
    """Set points of the wearer's servos that track a reference angle and velocity.

    A position servo with damping gives kp (ctrl - q) - kv q̇; with ctrl = q_ref + (kv/kp) qd_ref
    it gives kp (q_ref - q) + kv (qd_ref - q̇).

    Args:
        quantities: the model's quantities.
        q_ref: reference angles, rad, shape (2, 3) [side, joint] (clinical).
        qd_ref: reference velocities, rad/s, shape (2, 3).

    Returns:
        ctrl values for ``index.human_actuator``, rad, shape (2, 3).
    """
    q, qd = np.asarray(q_ref, dtype=np.float64), np.asarray(qd_ref, dtype=np.float64)
    return np.asarray(q + quantities.servo_lead_s * qd, dtype=np.float64)
