"""The simulated wearer + exoskeleton: compiled model, data and named accessors.

This is the physics side of the environment (dm_control's split): it owns the MuJoCo model
built by :mod:`exo_rl.sim.builder`, reads its state by name through :class:`ModelIndex`, applies
steps, and reports MuJoCo's instabilities. The task (observation, reward,
termination) lives in :mod:`exo_rl.envs.exo_assist`.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ImpairmentSample
from exo_rl.config.env import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.names import LEG_SITES, SIDES
from exo_rl.sim.builder import ModelIndex, build_model, reference_pose

FloatArray = NDArray[np.float64]
# Floor of the hip's height above the sole in the strut direction, m: keeps the support
# force finite if a collapsing leg folds flat.
MIN_STRUT_HEIGHT_M = 0.2
_X, _Z = 0, 2  # components of a world position: anterior, superior (the sagittal plane)


class Physics:
    """A compiled model for one configuration and impairment, with its data.

    Accessors give arrays shaped [side, joint] (``joint_angles``, ``support_torques``, ...);
    they are the definitions of what the environment's compiled step computes
    (:mod:`exo_rl.envs.kernels`) and serve analysis and tests. Everything they address is
    resolved to indices in ``__init__``.
    """

    def __init__(self, cfg: EnvConfig, gait: GaitReference, impairment: ImpairmentSample):
        """Builds the model (see :func:`exo_rl.sim.builder.build_model`)."""
        self.cfg = cfg
        self.gait = gait
        self.impairment = impairment
        self.model = build_model(cfg, impairment)
        self.data = mujoco.MjData(self.model)
        self.index = ModelIndex.from_model(self.model)
        index, model = self.index, self.model
        self.servo_kp = np.asarray(model.actuator_gainprm[index.human_actuator, 0])
        total_mass = float(np.sum(model.body_mass))
        support = cfg.support.body_weight_support if index.mode != "suspended" else 1.0
        self.supported_weight_n = total_mass * float(-model.opt.gravity[2]) * (1.0 - support)
        qpos_to_joint = {int(a): j for j, a in enumerate(model.jnt_qposadr)}
        # Joint id of each leg joint, flat side-major [left hip, knee, ankle, right ...].
        self.leg_joints = np.array([qpos_to_joint[int(a)] for a in index.qpos.ravel()])
        lo, hi = model.jnt_range[self.leg_joints].T
        self.joint_range = (lo.reshape(2, 3), hi.reshape(2, 3))
        self.sole_sites = index.site[:, LEG_SITES.index("sole")]  # [left, right]
        self.hip_sites = index.site[:, LEG_SITES.index("hip")]
        self._contact_side = _contact_sides(index.floor_geom, index.foot_geom)
        self._exo_gear = model.actuator_gear[index.exo_actuator, 0]

    def reset(self, t: float) -> None:
        """Puts the state on the reference at time ``t`` (s since right heel strike)."""
        mujoco.mj_resetData(self.model, self.data)
        qpos, qvel = reference_pose(self.model, self.index, self.cfg, self.gait, t, self.data)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:], self.data.qvel[:] = qpos, qvel
        mujoco.mj_forward(self.model, self.data)

    def joint_angles(self) -> FloatArray:
        """Leg joint angles (clinical), rad, shape (2, 3) [side, (hip, knee, ankle)]."""
        return np.asarray(self.data.qpos[self.index.qpos])

    def joint_velocities(self) -> FloatArray:
        """Leg joint velocities, rad/s, shape (2, 3)."""
        return np.asarray(self.data.qvel[self.index.dof])

    def pelvis_height(self) -> float:
        """Height of the pelvis origin above the floor, m."""
        return float(self.data.xpos[self.index.pelvis_body, _Z])

    def pelvis_velocity(self) -> FloatArray:
        """Pelvis velocity (anterior, superior), m/s (0 along a held direction)."""
        tx, tz = self.index.pelvis_tx_dof, self.index.pelvis_tz_dof
        qvel = self.data.qvel
        return np.array([0.0 if tx is None else qvel[tx], 0.0 if tz is None else qvel[tz]])

    def foot_contacts(self) -> FloatArray:
        """1.0 where a foot touches the floor (left, right), else 0.0."""
        touching = np.zeros(len(SIDES))
        for g1, g2 in self.data.contact.geom.tolist():
            side = self._contact_side.get((g1, g2))
            if side is not None:
                touching[side] = 1.0
        return touching

    def support_torques(self, contacts: FloatArray) -> FloatArray:
        """Joint torques that hold the legs up with the body weight on the feet, N·m, (2, 3).

        Each foot on the floor carries an equal share W of the supported body weight (less the
        harness) as a force along the line from its sole to its hip (the leg as a strut, as the
        ground reaction force of walking points roughly at the hip), so that its vertical part
        is W. The torques are τ = c(q, q̇) + g(q) - τ_passive - J_soleᵀ F over the leg joints:
        the generalised gravity and velocity forces less the passive ones (the exoskeleton's
        ankle spring and damper, the harness's lift; a wearer used to the device counters
        them), minus that of these forces.

        Args:
            contacts: 1.0 where a foot is on the floor (left, right), shape (2,).
        """
        d, dof = self.data, self.index.dof
        tau = d.qfrc_bias[dof] - d.qfrc_passive[dof]
        stance = np.flatnonzero(np.ravel(contacts))
        if stance.size == 0 or self.index.mode == "suspended":
            return np.asarray(tau)
        share = self.supported_weight_n / stance.size
        qfrc = np.zeros(self.model.nv)  # Σ J_soleᵀ F over the feet on the floor
        for side in stance:
            sole = d.site_xpos[self.sole_sites[side]]
            strut = d.site_xpos[self.hip_sites[side]] - sole
            force = share * np.array([strut[_X] / max(strut[_Z], MIN_STRUT_HEIGHT_M), 0.0, 1.0])
            body = int(self.model.site_bodyid[self.sole_sites[side]])
            mujoco.mj_applyFT(self.model, d, force, np.zeros(3), sole, body, qfrc)
        # No leg joint moves both feet: on each leg joint the sum is one foot's term.
        return np.asarray(tau - qfrc[dof])

    def exo_torques(self) -> FloatArray:
        """Torques the exoskeleton motors deliver, N·m, shape (2, 2) [side, (hip, knee)]."""
        # A motor's actuator_force is gain · ctrl in actuator space; its joint torque is
        # gear · actuator_force (the exo motors' gear is their hardware peak, N·m).
        return np.asarray(self.data.actuator_force[self.index.exo_actuator] * self._exo_gear)


def _contact_sides(floor: int, foot_geoms: NDArray[np.intp]) -> dict[tuple[int, int], int]:
    """Side (0 left, 1 right) of each contact pair (geom1, geom2) of a foot with the floor."""
    sides = {}
    for side, geoms in enumerate(foot_geoms.tolist()):
        for geom in geoms:
            sides[(floor, geom)] = sides[(geom, floor)] = side
    return sides
