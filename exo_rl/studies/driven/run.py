"""Driven runs: a case (config, drive, time span) run along its reference, and what it records.

:func:`drive_many` runs cases (:class:`DrivenCase`) in batches, each batch one call of MuJoCo's
multithreaded :func:`mujoco.rollout.rollout` on the models of
:func:`~exo_rl.studies.driven.model.build_driven_model`, and returns each run as a
:class:`DrivenRun` sampled at every physics step, its torque the one that acted over the step
(:func:`applied_torque`). :func:`inverse_along_reference` is the exact torque of a fully
prescribed case, with no drive in the loop. The method and its accuracy:
:mod:`exo_rl.studies.driven`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_choice
from exo_rl.envs.physics import foot_contacts
from exo_rl.gait.reference import GaitReference
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES
from exo_rl.sim.builder import INSTABILITY_WARNINGS
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import reference_gait
from exo_rl.sim.pose import reference_pose
from exo_rl.sim.quantities import ModelQuantities, servo_ctrl
from exo_rl.studies.driven.model import DriveSettings, build_driven_model

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True)
class DrivenRun:
    """One driven run, sampled at every physics step (arrays indexed [sample, side, ...]).

    Sides are ``("left", "right")``, joints ``("hip", "knee", "ankle")``, segments
    ``("thigh", "shank", "foot")``; angles clinical (flexion positive), torques the clinical
    flexor torques.

    Attributes:
        time_s: time on the gait clock, s, (N,).
        q: joint angles, rad, (N, 2, 3).
        qd: joint velocities, rad/s, (N, 2, 3).
        qdd: joint accelerations of the simulated motion, rad/s², (N, 2, 3).
        q_ref: the angles the drives follow, rad, (N, 2, 3).
        torque_nm: drive torque at hip and knee, N·m, (N, 2, 2).
        in_contact: foot on the floor, (N, 2).
        com_m: centres of mass of thigh, shank and foot, (anterior, vertical), m, (N, 2, 3, 2).
        pelvis_m: pelvis (anterior, vertical) position, m, (N, 2).
        period_s: the gait's stride time, s.
        toe_off_phase: the gait's toe-off, fraction of the cycle.
        mass_kg: the model's mass, kg.
    """

    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    q_ref: FloatArray
    torque_nm: FloatArray
    in_contact: BoolArray
    com_m: FloatArray
    pelvis_m: FloatArray
    period_s: float
    toe_off_phase: float
    mass_kg: float

    @property
    def tracking_error_deg(self) -> FloatArray:
        """Largest |q - q_ref| of hip and knee of each leg, deg, (2, 2)."""
        err = np.abs(self.q[:, :, :2] - self.q_ref[:, :, :2]).max(axis=0)
        return np.asarray(np.rad2deg(err), np.float64)

    def window(self, start_s: float, end_s: float | None = None) -> BoolArray:
        """Samples with ``start_s <= t < end_s`` (to the end if None)."""
        end = np.inf if end_s is None else end_s
        return np.asarray((self.time_s >= start_s) & (self.time_s < end))


@dataclass(frozen=True)
class DrivenCase:
    """One run to make: a configuration, its gait, the drive and the time span.

    Attributes:
        cfg: the environment config (wearer, exo, ankle, support, sim.floor_friction ...).
        drive: how the joints are driven.
        start_s: gait-clock time at which the run starts on the reference, s.
        duration_s: simulated time, s.
        gait: the reference; None: the config's (:func:`exo_rl.sim.plan.reference_gait`).
    """

    cfg: EnvConfig
    drive: DriveSettings = field(default_factory=DriveSettings)
    start_s: float = 0.0
    duration_s: float = 2.5
    gait: GaitReference | None = None

    def reference(self) -> GaitReference:
        """The gait the drives follow."""
        return self.gait if self.gait is not None else reference_gait(self.cfg)


def _targets(case: DrivenCase, index: ModelIndex, times: FloatArray) -> tuple[FloatArray, ...]:
    """Reference angles and velocities of every leg joint at ``times``, (N, 2, 3) each."""
    gait = case.reference()
    q = np.zeros((times.size, 2, 3))
    qd = np.zeros_like(q)
    for i, side in enumerate(SIDES):
        if side == case.drive.fixed_side:
            continue  # held at the neutral pose
        state = gait.state(times, side)
        q[:, i, :2], qd[:, i, :2] = state.q, state.qd
        if case.drive.ankle == "gait":  # a locked ankle is held at 0
            q[:, i, 2], qd[:, i, 2] = gait.ankle_state(times, side)
    return q, qd


def _prepare(case: DrivenCase) -> tuple[mujoco.MjModel, FloatArray, FloatArray, FloatArray]:
    """Model, initial state, controls (nstep, nu) and reference angles of one case."""
    model = build_driven_model(case.cfg, case.drive)
    index = ModelIndex.from_model(model)
    nstep = round(case.duration_s / model.opt.timestep)
    times = case.start_s + model.opt.timestep * np.arange(nstep + 1)
    q_ref, qd_ref = _targets(case, index, times)
    data = mujoco.MjData(model)
    qpos, qvel = reference_pose(model, index, case.cfg, case.reference(), case.start_s, data)
    if case.drive.fixed_side is not None:
        fixed = SIDES.index(case.drive.fixed_side)
        qpos[index.qpos[fixed]], qvel[index.dof[fixed]] = 0.0, 0.0
    if case.drive.ankle == "locked":  # start where the drive holds it, not on the gait's ankle
        ankles = names.JOINTS.index("ankle")
        qpos[index.qpos[:, ankles]], qvel[index.dof[:, ankles]] = 0.0, 0.0
    mujoco.mj_resetData(model, data)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    ctrl = np.zeros((nstep, model.nu))
    quantities = ModelQuantities.from_model(model, index)
    servo = servo_ctrl(quantities, q_ref[:-1], qd_ref[:-1])
    ctrl[:, index.human_actuator.ravel()] = servo.reshape(nstep, -1)
    return model, state, ctrl, q_ref


def _foot_contacts(sensordata: FloatArray, index: ModelIndex) -> NDArray[np.bool_]:
    """Each foot on the floor at each sample of a rollout's sensordata, shape (n, 2)."""
    contacts = np.zeros((len(sensordata), len(SIDES)))
    for row, out in zip(sensordata, contacts, strict=True):
        foot_contacts(row, index.foot_floor_sensor, out)
    return contacts > 0.0


def _sensor_columns(model: mujoco.MjModel, sensor_names: list[str], width: int) -> list[int]:
    cols = []
    for name in sensor_names:
        adr = int(model.sensor_adr[model.sensor(name).id])
        cols += list(range(adr, adr + width))
    return cols


def applied_torque(
    model: mujoco.MjModel, index: ModelIndex, force: FloatArray, qvel: FloatArray
) -> FloatArray:
    """The hip and knee torque that acted over each physics step, (n, 2, 2).

    Args:
        model: the model (its position servos ``human_*`` carry the damping k_v); its
            integrator must be implicit or implicitfast.
        index: its index.
        force: actuator torque at hip and knee at the state before each step, (n, 2, 2).
        qvel: the velocities before the first step and after each step, (n + 1, nv).

    A position servo gives k_p e + k_v (q̇_ref - q̇_k) at the state before the step, but the
    implicit integrators apply its damping at the velocity after it, q̇_(k+1): the torque that
    moved the joint is the force less k_v (q̇_(k+1) - q̇_k). Without this correction the
    unloaded run's knee is off by up to k_v q̈ dt (1.3 N·m at a 0.25 ms step). A servo held at
    its force limit has no damping derivative, and gets no correction.

    Raises:
        ValueError: for the Euler or RK4 integrator (the force is then what acted).
    """
    implicit = (mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    if model.opt.integrator not in implicit:
        raise ValueError(
            "applied_torque corrects the implicit integrators' damping; this model uses "
            f"{mujoco.mjtIntegrator(model.opt.integrator).name}"
        )
    n, n_joints = force.shape[0], len(MOTORISED_JOINTS)
    actuators = index.human_actuator[:, :n_joints]
    kv = -model.actuator_biasprm[actuators, 2]  # position actuator: bias = -kp q - kv q̇
    limited = model.actuator_forcelimited[actuators].astype(bool)
    high = model.actuator_forcerange[actuators, 1]
    clamped = limited & (np.abs(force.reshape(n, 2, n_joints)) >= high * (1.0 - 1e-12))
    dv = np.diff(qvel, axis=0)[:, index.dof[:, :n_joints]]
    correction = np.where(clamped, 0.0, kv * dv)
    return np.asarray(force.reshape(n, 2, n_joints) - correction, np.float64)


def _unpack(
    case: DrivenCase,
    model: mujoco.MjModel,
    states: FloatArray,
    sensors: FloatArray,
    q_ref: FloatArray,
) -> DrivenRun:
    """Turns one rollout into a run.

    Args:
        case: the case.
        model: its model.
        states: the initial state and the state after each step, (nstep + 1, nstate).
        sensors: the sensors of each step, computed at the state before it, (nstep, nsensor).
        q_ref: the reference angles at the states' times, (nstep + 1, 2, 3).
    """
    index = ModelIndex.from_model(model)
    nq, nv, n = model.nq, model.nv, sensors.shape[0]
    qpos = states[:, 1 : 1 + nq]
    qvel = states[:, 1 + nq : 1 + nq + nv]
    qacc = np.diff(qvel, axis=0) / model.opt.timestep  # the discrete motion's, over each step
    drive_cols = _sensor_columns(
        model, [names.drive_sensor_name(s, j) for s in SIDES for j in MOTORISED_JOINTS], 1
    )
    com_cols = _sensor_columns(
        model, [names.com_sensor_name(s, g) for s in SIDES for g in SEGMENTS], 3
    )
    com = sensors[:, com_cols].reshape(n, 2, 3, 3)[..., [0, 2]]
    pelvis = np.zeros((n, 2))
    pelvis[:, 1] = model.body_pos[index.pelvis_body, 2]
    if index.pelvis_tx_qpos is not None:
        pelvis[:, 0] += qpos[:-1, index.pelvis_tx_qpos]
    if index.pelvis_tz_qpos is not None:
        pelvis[:, 1] += qpos[:-1, index.pelvis_tz_qpos]
    return DrivenRun(
        time_s=np.asarray(states[:-1, 0] + case.start_s, np.float64),
        q=qpos[:-1][:, index.qpos],
        qd=qvel[:-1][:, index.dof],
        qdd=qacc[:, index.dof],
        q_ref=q_ref[:-1],
        torque_nm=applied_torque(model, index, sensors[:, drive_cols], qvel),
        in_contact=_foot_contacts(sensors, index),
        com_m=np.asarray(com, np.float64),
        pelvis_m=pelvis,
        period_s=case.reference().period_s,
        toe_off_phase=case.reference().toe_off_phase,
        mass_kg=float(np.sum(model.body_mass)),
    )


def drive_many(
    cases: Sequence[DrivenCase],
    n_threads: int = 1,
    on_done: Callable[[int], None] | None = None,
    batch_size: int = 16,
) -> list[DrivenRun]:
    """Runs many cases, ``batch_size`` at a time, each batch in one multithreaded rollout.

    Cases of one batch must share their model's size (every config of exo_rl does, except that
    the support mode changes the pelvis joints) and their number of steps; the batch is split
    by both automatically.

    Args:
        cases: the runs.
        n_threads: rollout threads.
        on_done: called with the number of runs just finished (for a progress bar).
        batch_size: cases per rollout call.

    Returns:
        The runs, in the order of ``cases``.

    Raises:
        ExoskeletonFitError, ModelBuildError: as :func:`build_driven_model`.
        RuntimeError: if MuJoCo reported a warning in a run (the message names the case).
    """
    results: list[DrivenRun | None] = [None] * len(cases)
    groups: dict[tuple[str, int], list[int]] = {}
    prepared = {}
    for k, case in enumerate(cases):
        model, state, ctrl, q_ref = _prepare(case)
        prepared[k] = (model, state, ctrl, q_ref)
        groups.setdefault(
            (fixed_choice(case.cfg.support.mode, "support.mode"), ctrl.shape[0]), []
        ).append(k)
    for members in groups.values():
        for lo in range(0, len(members), batch_size):
            batch = members[lo : lo + batch_size]
            models = [prepared[k][0] for k in batch]
            datas = [mujoco.MjData(models[0]) for _ in range(max(1, min(n_threads, len(batch))))]
            states, sensors = rollout.rollout(
                models,
                datas,
                np.stack([prepared[k][1] for k in batch]),
                np.stack([prepared[k][2] for k in batch]),
            )
            _check_warnings(datas, [cases[k] for k in batch])
            for j, k in enumerate(batch):
                model, state, _, q_ref = prepared[k]
                full = np.concatenate([state[None], states[j]], axis=0)
                results[k] = _unpack(cases[k], model, full, sensors[j], q_ref)
            if on_done is not None:
                on_done(len(batch))
    return [r for r in results if r is not None]


def _check_warnings(datas: list[mujoco.MjData], cases: list[DrivenCase]) -> None:
    counts = {w.name: sum(int(d.warning[w].number) for d in datas) for w in INSTABILITY_WARNINGS}
    bad = {name: n for name, n in counts.items() if n}
    if bad:
        who = "; ".join(f"{c.cfg.wearer.height_m} m / {c.cfg.wearer.mass_kg} kg" for c in cases)
        raise RuntimeError(f"MuJoCo warned {bad} in the driven runs of {who}")


def drive(case: DrivenCase) -> DrivenRun:
    """Runs one case (see :func:`drive_many`)."""
    return drive_many([case])[0]


def inverse_along_reference(case: DrivenCase, times_s: FloatArray) -> FloatArray:
    """MuJoCo's inverse dynamics (``mj_inverse``) of the case's model along its reference.

    Defined where the reference prescribes every coordinate: a suspended pelvis and locked
    ankles. It is then the exact torque of the prescribed motion, with no drive in the loop:
    the unloaded run's independent check.

    Args:
        case: a suspended case with ``drive.ankle == "locked"``.
        times_s: gait-clock times, s, (N,).

    Returns:
        Hip and knee torque of each leg, N·m, (N, 2, 2) [sample, side, (hip, knee)].

    Raises:
        ValueError: if the case leaves a coordinate free.
    """
    if case.cfg.support.mode != "suspended" or case.drive.ankle != "locked":
        raise ValueError(
            "inverse_along_reference needs every coordinate prescribed: support.mode "
            f"'suspended' and drive.ankle 'locked', got {case.cfg.support.mode!r} "
            f"and {case.drive.ankle!r}"
        )
    model = build_driven_model(case.cfg, case.drive)
    index = ModelIndex.from_model(model)
    times = np.asarray(times_s, np.float64)
    q, qd = _targets(case, index, times)
    qdd = np.zeros_like(q)
    gait = case.reference()
    for i, side in enumerate(SIDES):
        if side == case.drive.fixed_side:
            continue
        qdd[:, i, :2] = gait.state(times, side).qdd
    data = mujoco.MjData(model)
    out = np.empty((times.size, 2, len(MOTORISED_JOINTS)))
    hip_knee = index.dof[:, : len(MOTORISED_JOINTS)]
    for k in range(times.size):
        data.qpos[index.qpos.ravel()] = q[k].ravel()
        data.qvel[index.dof.ravel()] = qd[k].ravel()
        data.qacc[index.dof.ravel()] = qdd[k].ravel()
        mujoco.mj_inverse(model, data)
        out[k] = data.qfrc_inverse[hip_knee]
    return out
