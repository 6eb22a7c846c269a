"""The simulated wearer + exoskeleton: compiled model, data and named accessors.

This is the physics side of the environment (dm_control's split): it owns the MuJoCo model
built by :mod:`exo_rl.sim.builder`, reads its state by name through :class:`ModelIndex`, applies
steps, reports MuJoCo's instabilities, and says whether the physics step can hold the model at
all (:attr:`Physics.stability`, from :func:`exo_rl.sim.stability.assess_stability`: MuJoCo
gives no warning for a step too long for the servos' stiffness). The task is
:mod:`exo_rl.envs.exo_assist`, its compiled step :mod:`exo_rl.envs.kernels` (observation, reward,
termination).

The feet's contact with the floor has one source, each foot's contact sensor, read by
:func:`foot_contacts` both in the environment's compiled step and in
:meth:`Physics.foot_contacts`.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ImpairmentSample
from exo_rl.config.draw import require_fixed
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.envs.compiled import compiled
from exo_rl.gait.reference import GaitReference
from exo_rl.names import FOOT_POINTS, LEG_SITES, SIDES
from exo_rl.sim.builder import build_model
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import model_plan
from exo_rl.sim.pose import reference_pose
from exo_rl.sim.quantities import ModelQuantities
from exo_rl.sim.stability import StabilityAssessment, gait_stability

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.integer[Any]]
_X, _Z = 0, 2  # components of a world position: anterior, superior


class Physics:
    """A compiled model for one configuration and impairment, with its data.

    Accessors give arrays shaped [side, joint] (``joint_angles``, ``foot_contacts``, ...) of the
    current state, for analysis and tests (the environment's compiled step reads MjData
    itself, :mod:`exo_rl.envs.kernels`). Everything they address is resolved to indices in
    ``__init__``.

    Attributes:
        stability: whether ``cfg.sim.timestep_s`` with ``cfg.sim.integrator`` holds the model's
            stiffest modes over the gait cycle (:func:`exo_rl.sim.stability.gait_stability`)
            (``stability.stable``; ``stability.message`` says it in one line naming the keys).
    """

    def __init__(self, cfg: EnvConfig, gait: GaitReference, impairment: ImpairmentSample):
        """Builds the model of one episode's config (see :func:`exo_rl.sim.builder.build_model`).

        Raises:
            ValueError: if ``cfg`` still draws its body, support or stride
                (:func:`exo_rl.config.draw.draw_env` gives an episode's).
        """
        require_fixed(cfg, "the model")
        self.cfg = cfg
        self.gait = gait
        self.impairment = impairment
        self.plan = model_plan(cfg, impairment)
        self.model = build_model(cfg, impairment, self.plan)
        self.data = mujoco.MjData(self.model)
        self.index = ModelIndex.from_model(self.model)
        self.quantities = ModelQuantities.from_model(self.model, self.index)
        index, model = self.index, self.model
        self.stability: StabilityAssessment = gait_stability(model, index, gait, self.data)
        mujoco.mj_resetData(model, self.data)  # the assessment computed in it
        total_mass = float(np.sum(model.body_mass))
        bws = fixed_number(cfg.support.body_weight_support, "support.body_weight_support")
        self.body_weight_support = bws
        support = bws if index.mode != "suspended" else 1.0
        self.supported_weight_n = total_mass * float(-model.opt.gravity[2]) * (1.0 - support)
        qpos_to_joint = {int(a): j for j, a in enumerate(model.jnt_qposadr)}
        # Joint id of each leg joint, flat side-major [left hip, knee, ankle, right ...].
        self.leg_joints = np.array([qpos_to_joint[int(a)] for a in index.qpos.ravel()])
        lo, hi = model.jnt_range[self.leg_joints].T
        self.joint_range = (lo.reshape(2, 3), hi.reshape(2, 3))
        self.sole_sites = index.site[:, LEG_SITES.index("sole")]  # [left, right]
        self.hip_sites = index.site[:, LEG_SITES.index("hip")]
        human = index.human_actuator
        # what each servo can give (strength × healthy peak, its force range), N·m
        self.wearer_capacity_nm = np.asarray(model.actuator_forcerange[human, 1], dtype=np.float64)
        self._foot_of_geom = {int(g): side for side in range(2) for g in index.foot_geom[side]}
        self._contact_force = np.zeros(6)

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

    def wearer_torques(self) -> tuple[FloatArray, FloatArray]:
        """The wearer's joint torques at the last physics step, N·m, each shape (2, 3).

        Returns:
            The servos' (the wearer's muscles, within ± :attr:`wearer_capacity_nm`), and the
            reflex motors' (spasticity and contracture, :mod:`exo_rl.envs.wearer_control`).
        """
        force, gear, index = self.data.actuator_force, self.model.actuator_gear[:, 0], self.index
        servo = force[index.human_actuator] * gear[index.human_actuator]
        reflex = force[index.reflex_actuator] * gear[index.reflex_actuator]
        return np.asarray(servo, dtype=np.float64), np.asarray(reflex, dtype=np.float64)

    def ground_forces(self) -> FloatArray:
        """The floor's force on each foot (anterior, superior), N, shape (2, 2) [side, axis].

        The sum over the foot's contacts with the floor of MuJoCo's contact force
        (``mj_contactForce``, in the contact frame) turned into the world frame.
        """
        out = np.zeros((len(SIDES), 2))
        data, floor, f = self.data, self.index.floor_geom, self._contact_force
        for i in range(data.ncon):
            contact = data.contact[i]
            g1, g2 = int(contact.geom1), int(contact.geom2)
            if floor not in (g1, g2):
                continue
            side = self._foot_of_geom.get(g2 if g1 == floor else g1)
            if side is None:
                continue
            mujoco.mj_contactForce(self.model, data, i, f)
            world = contact.frame.reshape(3, 3).T @ f[:3]  # the force geom1 exerts on geom2
            on_foot = world if g1 == floor else -world
            out[side] += on_foot[[_X, _Z]]
        return out

    def foot_points(self) -> FloatArray:
        """Anterior position and height of each foot's heel and toe, m, shape (2, 2, 2).

        [side, (heel, toe), (anterior, height)]: the lowest point of each contact sphere
        (its centre less its radius), the floor's plane at height 0.
        """
        geoms = self.index.foot_geom  # (2, 2) [side, point]
        xpos = self.data.geom_xpos[geoms]  # (2, 2, 3)
        out = np.stack([xpos[..., _X], xpos[..., _Z] - self.model.geom_size[geoms, 0]], axis=-1)
        return np.asarray(out, dtype=np.float64).reshape(len(SIDES), len(FOOT_POINTS), 2)

    def foot_contacts(self) -> FloatArray:
        """1.0 where a foot touches the floor (left, right), else 0.0 (:func:`foot_contacts`)."""
        touching = np.zeros(len(SIDES))
        foot_contacts(self.data.sensordata, self.index.foot_floor_sensor, touching)
        return touching


@compiled
def foot_contacts(sensordata: FloatArray, sensors: IntArray, out: FloatArray) -> None:
    """out[side] = 1.0 where the foot's floor-contact sensor counts a contact, else 0.0.

    Args:
        sensordata: MjData's sensordata.
        sensors: the sensordata address of each foot's contact sensor (left, right),
            :attr:`exo_rl.sim.index.ModelIndex.foot_floor_sensor`.
        out: receives the contacts, shape (2,).
    """
    for side in range(2):
        out[side] = 1.0 if sensordata[sensors[side]] > 0.0 else 0.0
