"""Names resolved to ids and addresses once per compiled model (no physical values).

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
