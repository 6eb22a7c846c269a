"""The simulated wearer + exoskeleton: compiled model, data and named accessors.

This is the physics side of the environment (dm_control's split): it owns the MuJoCo model
built by :mod:`exo_rl.model`, reads its state by name through :class:`ModelIndex`, applies
controls and steps, and reports MuJoCo's instabilities. The task (observation, reward,
termination) lives in :mod:`exo_rl.envs.exo_assist`.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.impairment import ImpairmentSample
from exo_rl.model import ModelIndex, build_model, reference_pose
from exo_rl.names import LEG_SITES

FloatArray = NDArray[np.float64]
# MuJoCo warnings that mean the simulation went unstable (or lost contacts it needed).
INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)
_WARNING_IDS = np.array([int(w) for w in INSTABILITY_WARNINGS])
# Floor of the hip's height above the sole in the strut direction, m: keeps the support
# force finite if a collapsing leg folds flat.
_MIN_STRUT_HEIGHT_M = 0.2


class Physics:
    """A compiled model for one configuration and impairment, with its data."""

    def __init__(self, cfg: EnvConfig, gait: GaitReference, impairment: ImpairmentSample):
        """Builds the model (see :func:`exo_rl.model.build_model`)."""
        self.cfg = cfg
        self.gait = gait
        self.impairment = impairment
        self.model = build_model(cfg, impairment)
        self.data = mujoco.MjData(self.model)
        self.index = ModelIndex.from_model(self.model)
        self.servo_kp = np.asarray(self.model.actuator_gainprm[self.index.human_actuator, 0])
        self._jacp = np.zeros((3, self.model.nv))
        self._foot_geoms = {
            int(g): side for side, row in enumerate(self.index.foot_geom) for g in row
        }
        self._sole_sites = self.index.site[:, LEG_SITES.index("sole")]
        self._hip_sites = self.index.site[:, LEG_SITES.index("hip")]
        total_mass = float(np.sum(self.model.body_mass))
        support = cfg.support.body_weight_support if self.index.mode != "suspended" else 1.0
        self.supported_weight_n = total_mass * float(-self.model.opt.gravity[2]) * (1.0 - support)
        lo, hi = self.model.jnt_range[self._leg_joints()].T
        self.joint_range = (lo.reshape(2, 3), hi.reshape(2, 3))

    def _leg_joints(self) -> NDArray[np.intp]:
        qpos_to_joint = {int(a): j for j, a in enumerate(self.model.jnt_qposadr)}
        return np.array([qpos_to_joint[int(a)] for a in self.index.qpos.ravel()], dtype=np.intp)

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
        return float(self.data.xpos[self.index.pelvis_body, 2])

    def pelvis_velocity(self) -> FloatArray:
        """Pelvis velocity (anterior, superior), m/s (0 along a held direction)."""
        v = np.zeros(2)
        if self.index.pelvis_tx_dof is not None:
            v[0] = self.data.qvel[self.index.pelvis_tx_dof]
        if self.index.pelvis_tz_dof is not None:
            v[1] = self.data.qvel[self.index.pelvis_tz_dof]
        return v

    def foot_contacts(self) -> FloatArray:
        """1.0 where a foot touches the floor (left, right), else 0.0."""
        touching = np.zeros(2)
        floor = self.index.floor_geom
        for k in range(self.data.ncon):
            g1, g2 = int(self.data.contact.geom1[k]), int(self.data.contact.geom2[k])
            other = g2 if g1 == floor else g1 if g2 == floor else -1
            if other in self._foot_geoms:
                touching[self._foot_geoms[other]] = 1.0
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
        """
        d = self.data
        tau = np.asarray(d.qfrc_bias[self.index.dof] - d.qfrc_passive[self.index.dof])
        n_stance = float(contacts.sum())
        if n_stance == 0.0 or self.index.mode == "suspended":
            return tau
        share = self.supported_weight_n / n_stance
        for side in np.flatnonzero(contacts):
            sole = int(self._sole_sites[side])
            strut = d.site_xpos[int(self._hip_sites[side])] - d.site_xpos[sole]
            force = share * np.array([strut[0] / max(strut[2], _MIN_STRUT_HEIGHT_M), 1.0])
            mujoco.mj_jacSite(self.model, d, self._jacp, None, sole)
            tau = tau - (force[0] * self._jacp[0] + force[1] * self._jacp[2])[self.index.dof]
        return tau

    def exo_torques(self) -> FloatArray:
        """Torques the exoskeleton motors deliver, N·m, shape (2, 2) [side, (hip, knee)]."""
        return np.asarray(self.data.actuator_force[self.index.exo_actuator])

    def set_controls(self, exo: FloatArray, servo: FloatArray, reflex: FloatArray) -> None:
        """Writes the exo (normalised, (2, 2)), servo target ((2, 3)) and reflex ((2, 3)) ctrl."""
        ctrl = self.data.ctrl
        ctrl[self.index.exo_actuator] = exo
        ctrl[self.index.human_actuator] = servo
        ctrl[self.index.reflex_actuator] = np.clip(
            reflex,
            self.model.actuator_ctrlrange[self.index.reflex_actuator, 0],
            self.model.actuator_ctrlrange[self.index.reflex_actuator, 1],
        )

    def step(self, n_steps: int) -> str:
        """Advances ``n_steps`` physics steps; returns the name of an instability, or "".

        MuJoCo's automatic reset is disabled in the model, so a diverged state stays visible:
        a new instability warning or a non-finite state is reported, never hidden.
        """
        before = self.data.warning.number[_WARNING_IDS].copy()
        mujoco.mj_step(self.model, self.data, nstep=n_steps)
        grown = np.flatnonzero(self.data.warning.number[_WARNING_IDS] > before)
        if grown.size:
            return str(INSTABILITY_WARNINGS[int(grown[0])].name)
        if not (np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all()):
            return "non-finite state"
        return ""
