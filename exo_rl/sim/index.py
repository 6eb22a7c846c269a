"""Names resolved to indices once per compiled model, and the reference reset state.

:class:`ModelIndex` is everything the environment needs to address the model without a literal
integer (STYLE.md A6): qpos/dof addresses of every leg joint, actuator ids of the exoskeleton's
motors, the wearer's servos and the impairment motors, site and contact-geom ids, and the
pelvis's joints (None where the support mode has none). Arrays are indexed
``[names.SIDES.index(side), names.JOINTS.index(joint)]`` (sides ``("left", "right")``, joints
``("hip", "knee", "ankle")``) and are read-only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from exo_rl import names
from exo_rl.config.env import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.names import FOOT_POINTS, JOINTS, LEG_SITES, MOTORISED_JOINTS, SIDES, Side

IntArray = NDArray[np.intp]
FloatArray = NDArray[np.float64]
SupportMode = Literal["suspended", "treadmill", "overground"]


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = int(mujoco.mj_name2id(model, kind, name))
    if index < 0:
        raise KeyError(f"the model has no {kind.name.removeprefix('mjOBJ_').lower()} {name!r}")
    return index


def _table(model: mujoco.MjModel, kind: mujoco.mjtObj, rows: list[list[str]]) -> IntArray:
    out = np.array([[_id(model, kind, n) for n in row] for row in rows], dtype=np.intp)
    out.flags.writeable = False
    return out


def _grid(
    model: mujoco.MjModel,
    kind: mujoco.mjtObj,
    namer: Callable[[Side, Any], str],
    items: Sequence[Any],
) -> IntArray:
    """Ids of ``namer(side, item)`` for every side and item, shape (2, len(items))."""
    return _table(model, kind, [[namer(side, item) for item in items] for side in SIDES])


def _optional_joint(model: mujoco.MjModel, name: str) -> tuple[int | None, int | None]:
    index = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name))
    if index < 0:
        return None, None
    return int(model.jnt_qposadr[index]), int(model.jnt_dofadr[index])


@dataclass(frozen=True)
class ModelIndex:
    """Addresses and ids of a compiled model, looked up by name (:mod:`exo_rl.names`).

    Attributes:
        mode: the support mode the model was built for (read off its pelvis joints).
        qpos: qpos address of each leg joint, shape (2, 3) [side, joint].
        dof: dof (qvel, qacc, qfrc) address of each leg joint, shape (2, 3).
        exo_actuator: exoskeleton motor ids, shape (2, 2) [side, (hip, knee)].
        human_actuator: the wearer's servo ids, shape (2, 3).
        reflex_actuator: impairment-torque motor ids, shape (2, 3).
        site: leg site ids, shape (2, 6) [side, names.LEG_SITES].
        foot_geom: contact sphere ids, shape (2, 2) [side, (heel, toe)].
        foot_body: foot body ids, shape (2,).
        floor_geom: the floor (in treadmill mode, the belt) geom id.
        foot_floor_sensor: sensordata address of each foot's floor-contact count, shape (2,).
        pelvis_body: pelvis body id.
        pelvis_tx_qpos: qpos address of the fore-aft slide (overground), else None.
        pelvis_tx_dof: its dof address, else None.
        pelvis_tz_qpos: qpos address of the vertical slide (treadmill, overground), else None.
        pelvis_tz_dof: its dof address, else None.
        servo_lead_s: kv / kp of each servo, s, shape (2, 3): ctrl = q_ref + lead · qd_ref.
        belt_speed_m_s: speed of the belt (backward), m/s; 0 unless treadmill.
        standing_hip_height_m: height of the hip joint centres with the pelvis slides at 0:
            standing (sole on the floor, neutral posture), or the fixed height when suspended, m.
    """

    mode: SupportMode
    qpos: IntArray
    dof: IntArray
    exo_actuator: IntArray
    human_actuator: IntArray
    reflex_actuator: IntArray
    site: IntArray
    foot_geom: IntArray
    foot_body: IntArray
    floor_geom: int
    foot_floor_sensor: IntArray
    pelvis_body: int
    pelvis_tx_qpos: int | None
    pelvis_tx_dof: int | None
    pelvis_tz_qpos: int | None
    pelvis_tz_dof: int | None
    servo_lead_s: FloatArray
    belt_speed_m_s: float
    standing_hip_height_m: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> ModelIndex:
        """Looks every name up once.

        Raises:
            KeyError: if the model lacks a named element.
            ValueError: if a foot contact geom is not a sphere.
        """
        obj = mujoco.mjtObj
        joints = _grid(model, obj.mjOBJ_JOINT, names.joint_name, JOINTS)
        human = _grid(model, obj.mjOBJ_ACTUATOR, names.human_actuator_name, JOINTS)
        foot_geom = _grid(model, obj.mjOBJ_GEOM, names.foot_contact_geom_name, FOOT_POINTS)
        if np.any(model.geom_type[foot_geom] != mujoco.mjtGeom.mjGEOM_SPHERE):
            raise ValueError("foot contact geoms must be spheres (reference_pose assumes so)")
        tx_qpos, tx_dof = _optional_joint(model, names.PELVIS_TX)
        tz_qpos, tz_dof = _optional_joint(model, names.PELVIS_TZ)
        floor = _id(model, obj.mjOBJ_GEOM, names.FLOOR)
        floor_sensors = [
            _id(model, obj.mjOBJ_SENSOR, names.foot_floor_sensor_name(side)) for side in SIDES
        ]
        pelvis = _id(model, obj.mjOBJ_BODY, names.PELVIS)
        lead = -model.actuator_biasprm[human, 2] / model.actuator_gainprm[human, 0]
        lead.flags.writeable = False
        return cls(
            mode=_support_mode(tx_qpos is not None, tz_qpos is not None),
            qpos=_readonly(model.jnt_qposadr[joints]),
            dof=_readonly(model.jnt_dofadr[joints]),
            exo_actuator=_grid(
                model, obj.mjOBJ_ACTUATOR, names.exo_actuator_name, MOTORISED_JOINTS
            ),
            human_actuator=human,
            reflex_actuator=_grid(model, obj.mjOBJ_ACTUATOR, names.reflex_actuator_name, JOINTS),
            site=_grid(model, obj.mjOBJ_SITE, names.site_name, LEG_SITES),
            foot_geom=foot_geom,
            foot_body=_grid(model, obj.mjOBJ_BODY, names.body_name, ("foot",))[:, 0],
            floor_geom=floor,
            foot_floor_sensor=_readonly(model.sensor_adr[floor_sensors]),
            pelvis_body=pelvis,
            pelvis_tx_qpos=tx_qpos,
            pelvis_tx_dof=tx_dof,
            pelvis_tz_qpos=tz_qpos,
            pelvis_tz_dof=tz_dof,
            servo_lead_s=lead,
            belt_speed_m_s=float(-model.geom_surfacevel[floor, 0]),
            standing_hip_height_m=float(model.body_pos[pelvis, 2]),
        )


def _support_mode(has_tx: bool, has_tz: bool) -> SupportMode:
    """The support mode a model was built for, read off its pelvis slides."""
    if not has_tz:
        return "suspended"
    return "overground" if has_tx else "treadmill"


def _readonly(values: ArrayLike) -> IntArray:
    out = np.array(values, dtype=np.intp)
    out.flags.writeable = False
    return out


def servo_ctrl(index: ModelIndex, q_ref: ArrayLike, qd_ref: ArrayLike) -> FloatArray:
    """Set points of the wearer's servos that track a reference angle and velocity.

    A position servo with damping gives kp (ctrl - q) - kv q̇; with ctrl = q_ref + (kv/kp) qd_ref
    it gives kp (q_ref - q) + kv (qd_ref - q̇).

    Args:
        index: the model's index.
        q_ref: reference angles, rad, shape (2, 3) [side, joint] (clinical).
        qd_ref: reference velocities, rad/s, shape (2, 3).

    Returns:
        ctrl values for ``index.human_actuator``, rad, shape (2, 3).
    """
    q, qd = np.asarray(q_ref, dtype=np.float64), np.asarray(qd_ref, dtype=np.float64)
    return np.asarray(q + index.servo_lead_s * qd, dtype=np.float64)


def reference_angles(gait: GaitReference, t: float) -> tuple[FloatArray, FloatArray]:
    """Reference (q, qd) of both legs at time ``t`` (s since right heel strike).

    The ankle follows the gait's ankle series, or stays neutral where the gait has none.

    Returns:
        Angles (rad) and velocities (rad/s), each shape (2, 3) [side, joint].
    """
    q, qd = np.zeros((2, 3)), np.zeros((2, 3))
    for i, side in enumerate(SIDES):
        state = gait.state(t, side)
        q[i, :2], qd[i, :2] = state.q, state.qd
        q[i, 2], qd[i, 2] = gait.ankle_state(t, side)
    return q, qd


def lowest_foot_point(
    model: mujoco.MjModel, data: mujoco.MjData, index: ModelIndex
) -> tuple[float, int]:
    """Height of the lowest point of any foot contact sphere (m) and that geom's id.

    Needs ``data`` after at least ``mj_kinematics``.
    """
    geoms = index.foot_geom.ravel()
    bottoms = data.geom_xpos[geoms, 2] - model.geom_size[geoms, 0]
    k = int(np.argmin(bottoms))
    return float(bottoms[k]), int(geoms[k])


def reference_pose(
    model: mujoco.MjModel,
    index: ModelIndex,
    cfg: EnvConfig,
    gait: GaitReference,
    t: float,
    scratch: mujoco.MjData | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The state on the reference gait at time ``t`` (s since right heel strike).

    Both legs at the reference (the left half a cycle later), ankles neutral and still. In
    treadmill and overground mode the pelvis is lowered until the lowest foot point touches the
    floor (z = 0), and its velocity is set so that this point is at rest vertically (and, in
    overground mode, fore-aft): the stance foot neither sinks nor slides at the start.
    Suspended: the pelvis is fixed (no pelvis joints). The treadmill's belt is the floor's
    surface velocity, a model constant, so there is no belt state to set.

    Args:
        model: the compiled model.
        index: its index.
        cfg: the config the model was built from (its support mode is checked).
        gait: the reference gait.
        t: time since right heel strike, s.
        scratch: optional MjData of ``model`` to compute in (its state is overwritten).

    Returns:
        (qpos, qvel), shapes (nq,) and (nv,).

    Raises:
        ValueError: if the model was built for another support mode.
    """
    if cfg.support.mode != index.mode:
        raise ValueError(
            f"the model was built for {index.mode!r}, the config says {cfg.support.mode!r}"
        )
    qpos, qvel = model.qpos0.copy(), np.zeros(model.nv)
    q, qd = reference_angles(gait, t)
    qpos[index.qpos.ravel()], qvel[index.dof.ravel()] = q.ravel(), qd.ravel()
    if index.pelvis_tz_qpos is None or index.pelvis_tz_dof is None:
        return qpos, qvel
    data = scratch if scratch is not None else mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_kinematics(model, data)
    bottom, geom = lowest_foot_point(model, data, index)
    qpos[index.pelvis_tz_qpos] -= bottom
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    point = data.geom_xpos[geom] - np.array([0.0, 0.0, model.geom_size[geom, 0]])
    jacp = np.zeros((3, model.nv))
    mujoco.mj_jac(model, data, jacp, None, point, int(model.geom_bodyid[geom]))
    velocity = jacp @ qvel
    qvel[index.pelvis_tz_dof] = -velocity[2]
    if index.pelvis_tx_dof is not None:
        qvel[index.pelvis_tx_dof] = -velocity[0]
    return qpos, qvel
