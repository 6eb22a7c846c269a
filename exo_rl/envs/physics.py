"""The simulated wearer + exoskeleton: compiled model, data and named accessors.

This is the physics side of the environment (dm_control's split): it owns the MuJoCo model
built by :mod:`exo_rl.model`, reads its state by name through :class:`ModelIndex`, applies
controls and steps, and reports MuJoCo's instabilities. The task (observation, reward,
termination) lives in :mod:`exo_rl.envs.exo_assist`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.impairment import ImpairmentSample
from exo_rl.model import ModelIndex, build_model, reference_pose
from exo_rl.names import LEG_SITES, SIDES

FloatArray = NDArray[np.float64]
# MuJoCo warnings that mean the simulation went unstable (or lost contacts it needed).
INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)
_WARNING_NAMES = tuple((int(w), str(w.name)) for w in INSTABILITY_WARNINGS)
# Floor of the hip's height above the sole in the strut direction, m: keeps the support
# force finite if a collapsing leg folds flat.
_MIN_STRUT_HEIGHT_M = 0.2
_X, _Z = 0, 2  # components of a world position: anterior, superior (the sagittal plane)
# Attributes of Physics that are views into its MjData (see Physics._bind_data).
_DATA_VIEWS = frozenset(
    (
        "_warnings",
        "_qpos",
        "_qvel",
        "_ctrl",
        "_site_xpos",
        "_xpos",
        "_qfrc_bias",
        "_qfrc_passive",
        "_actuator_force",
    )
)


def clip(value: float, lo: float, hi: float) -> float:
    """``np.clip`` of one float (the same value; a numpy call costs about 1 µs)."""
    return lo if value < lo else hi if value > hi else value


class Physics:
    """A compiled model for one configuration and impairment, with its data.

    Two kinds of accessors: arrays shaped [side, joint] (``joint_angles``, ``support_torques``,
    ...) for analysis and tests, and flat side-major sequences of floats ([left hip, knee,
    ankle, right hip, knee, ankle]) for the environment's step (``leg_state``,
    ``contact_flags``, ``support_torque_values``, ``set_controls``). A control step handles a
    few dozen numbers, where one numpy call (about 1 µs) costs more than its arithmetic; so
    the step reads each MuJoCo array once with ``tolist`` and works on floats. Everything
    the accessors address is resolved to flat indices in ``__init__``.
    """

    def __init__(self, cfg: EnvConfig, gait: GaitReference, impairment: ImpairmentSample):
        """Builds the model (see :func:`exo_rl.model.build_model`)."""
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
        lo, hi = model.jnt_range[self._leg_joints()].T
        self.joint_range = (lo.reshape(2, 3), hi.reshape(2, 3))
        self._angles_of = operator.itemgetter(*index.qpos.ravel().tolist())
        self._rates_of = operator.itemgetter(*index.dof.ravel().tolist())
        self._sole_sites = index.site[:, LEG_SITES.index("sole")].tolist()
        self._hip_sites = index.site[:, LEG_SITES.index("hip")].tolist()
        self._sole_bodies = model.site_bodyid[self._sole_sites].tolist()
        self._contact_side = _contact_sides(index.floor_geom, index.foot_geom)
        # ctrl of the exo motors, the servos and the reflex motors, in set_controls' order.
        self._ctrl_index = np.concatenate(
            [
                index.exo_actuator.ravel(),
                index.human_actuator.ravel(),
                index.reflex_actuator.ravel(),
            ]
        )
        reflex_range = model.actuator_ctrlrange[index.reflex_actuator.ravel()]
        self._reflex_lo, self._reflex_hi = reflex_range.T.tolist()
        self._exo_gear = model.actuator_gear[index.exo_actuator, 0]
        self._qfrc = np.zeros(model.nv)  # J_soleᵀ F of the feet on the floor
        self._force, self._no_torque = np.zeros(3), np.zeros(3)
        self._bind_data()

    def _bind_data(self) -> None:
        """Binds the data arrays the step reads and writes (views into ``self.data``).

        MuJoCo's bindings return the same array objects on every access; binding them once
        saves the attribute lookups (the warning struct's costs about 1 µs).
        """
        data = self.data
        self._warnings = data.warning.number
        self._qpos, self._qvel, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._site_xpos, self._xpos = data.site_xpos, data.xpos
        self._qfrc_bias, self._qfrc_passive = data.qfrc_bias, data.qfrc_passive
        self._actuator_force = data.actuator_force

    def __getstate__(self) -> dict[str, object]:
        # Views into MjData would be copied as detached arrays: rebind them instead.
        return {k: v for k, v in self.__dict__.items() if k not in _DATA_VIEWS}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind_data()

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
        return np.asarray(self._qpos[self.index.qpos])

    def joint_velocities(self) -> FloatArray:
        """Leg joint velocities, rad/s, shape (2, 3)."""
        return np.asarray(self._qvel[self.index.dof])

    def leg_state(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Leg joint angles (rad) and velocities (rad/s), flat side-major, 6 each."""
        return self._angles_of(self._qpos.tolist()), self._rates_of(self._qvel.tolist())

    def pelvis_height(self) -> float:
        """Height of the pelvis origin above the floor, m."""
        return float(self._xpos[self.index.pelvis_body, _Z])

    def pelvis_velocity(self) -> FloatArray:
        """Pelvis velocity (anterior, superior), m/s (0 along a held direction)."""
        return np.array(self.pelvis_velocity_values())

    def pelvis_velocity_values(self) -> tuple[float, float]:
        """:meth:`pelvis_velocity` as floats."""
        tx, tz = self.index.pelvis_tx_dof, self.index.pelvis_tz_dof
        return (
            0.0 if tx is None else float(self._qvel[tx]),
            0.0 if tz is None else float(self._qvel[tz]),
        )

    def foot_contacts(self) -> FloatArray:
        """1.0 where a foot touches the floor (left, right), else 0.0."""
        return np.array(self.contact_flags())

    def contact_flags(self) -> list[float]:
        """:meth:`foot_contacts` as a list [left, right]."""
        touching = [0.0] * len(SIDES)
        if self.data.ncon:
            sides = self._contact_side
            for g1, g2 in self.data.contact.geom.tolist():
                side = sides.get((g1, g2))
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
        return np.reshape(self.support_torque_values(np.ravel(contacts).tolist()), (2, 3))

    def support_torque_values(self, contacts: Sequence[float]) -> list[float]:
        """:meth:`support_torques` as a flat side-major list of 6, from :meth:`contact_flags`."""
        bias = self._rates_of(self._qfrc_bias.tolist())
        tau = list(map(operator.sub, bias, self._rates_of(self._qfrc_passive.tolist())))
        stance = [side for side in range(len(SIDES)) if contacts[side]]
        if not stance or self.index.mode == "suspended":
            return tau
        share = self.supported_weight_n / float(len(stance))
        xpos, force, qfrc = self._site_xpos, self._force, self._qfrc
        qfrc[:] = 0.0
        for side in stance:
            sole = self._sole_sites[side]
            hip, foot = xpos[self._hip_sites[side]].tolist(), xpos[sole].tolist()
            strut_x, strut_z = hip[_X] - foot[_X], hip[_Z] - foot[_Z]
            force[_X] = share * (strut_x / max(strut_z, _MIN_STRUT_HEIGHT_M))
            force[_Z] = share
            mujoco.mj_applyFT(
                self.model,
                self.data,
                force,
                self._no_torque,
                xpos[sole],
                self._sole_bodies[side],
                qfrc,
            )
        # qfrc sums J_soleᵀ F over the feet; no leg joint moves both feet, so on each leg
        # joint the sum is one foot's term exactly.
        return list(map(operator.sub, tau, self._rates_of(qfrc.tolist())))

    def exo_torques(self) -> FloatArray:
        """Torques the exoskeleton motors deliver, N·m, shape (2, 2) [side, (hip, knee)]."""
        # A motor's actuator_force is gain · ctrl in actuator space; its joint torque is
        # gear · actuator_force (the exo motors' gear is their hardware peak, N·m).
        return np.asarray(self._actuator_force[self.index.exo_actuator] * self._exo_gear)

    def set_controls(
        self, exo: Sequence[float], servo: Sequence[float], reflex: Sequence[float]
    ) -> None:
        """Writes the ctrl of the exo motors, the wearer's servos and the reflex motors.

        Args:
            exo: normalised exo commands, flat side-major [left hip, knee, right hip, knee].
            servo: servo targets, rad, flat side-major (6).
            reflex: reflex torques, N·m, flat side-major (6), clipped into their ctrlrange.
        """
        lo, hi = self._reflex_lo, self._reflex_hi
        clipped = [clip(reflex[k], lo[k], hi[k]) for k in range(len(lo))]
        self._ctrl[self._ctrl_index] = [*exo, *servo, *clipped]

    def step(self, n_steps: int) -> str:
        """Advances ``n_steps`` physics steps; returns the name of an instability, or "".

        MuJoCo's automatic reset is disabled in the model, so a diverged state stays visible:
        a new instability warning or a non-finite state is reported, never hidden.
        """
        before = self._warnings.tolist()
        mujoco.mj_step(self.model, self.data, nstep=n_steps)
        after = self._warnings.tolist()
        if after != before:
            for warning, name in _WARNING_NAMES:
                if after[warning] > before[warning]:
                    return name
        finite = math.isfinite
        if not (all(map(finite, self._qpos.tolist())) and all(map(finite, self._qvel.tolist()))):
            return "non-finite state"
        return ""


def _contact_sides(floor: int, foot_geoms: NDArray[np.intp]) -> dict[tuple[int, int], int]:
    """Side (0 left, 1 right) of each contact pair (geom1, geom2) of a foot with the floor."""
    sides = {}
    for side, geoms in enumerate(foot_geoms.tolist()):
        for geom in geoms:
            sides[(floor, geom)] = sides[(geom, floor)] = side
    return sides
