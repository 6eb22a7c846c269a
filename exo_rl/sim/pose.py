"""The state on the reference gait: both legs on it, the lower foot on the floor (resets)."""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.names import SIDES
from exo_rl.sim.index import ModelIndex

FloatArray = NDArray[np.float64]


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


def cycle_poses(
    model: mujoco.MjModel, index: ModelIndex, gait: GaitReference, count: int
) -> list[FloatArray]:
    """Joint poses at ``count`` evenly spaced times of one gait cycle, from right heel strike.

    Both legs on the reference (:func:`reference_angles`); the pelvis stays at ``qpos0``, as the
    mass matrix does not depend on where the pelvis is (for poses in which only that matters,
    such as :func:`exo_rl.sim.stability.assess_stability`; a reset uses :func:`reference_pose`).

    Returns:
        qpos vectors, shape (nq,) each.
    """
    times = np.arange(count) * gait.period_s / count
    q = np.zeros((count, len(SIDES), 3))  # the angles of reference_angles, at every time
    for i, side in enumerate(SIDES):
        q[:, i, :2] = gait.state(times, side).q
        q[:, i, 2] = gait.ankle_state(times, side)[0]
    poses = []
    for k in range(count):
        qpos = model.qpos0.copy()
        qpos[index.qpos.ravel()] = q[k].ravel()
        poses.append(qpos)
    return poses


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

    Both legs at the reference (the left half a cycle later; the ankles on the gait's ankle curve,
    or neutral without one). In treadmill and overground mode the pelvis is lowered until the lowest
    foot point touches the floor (z = 0), and its velocity is set so that this point is at rest
    vertically (and, in overground mode, fore-aft): the stance foot neither sinks nor slides at the
    start. Suspended: the pelvis is fixed (no pelvis joints). The treadmill's belt is the floor's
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
