"""The paper's Adams runs in MuJoCo: the legs made to follow the gait, the torque it takes measured.

Ning et al. 2025 drive the joints of their Adams model along the OpenSim angle curves
("joint motions") and read off the torque each motion needs (section 3.2). exo_rl does the same
with the MuJoCo model of :mod:`exo_rl.sim.builder`:

* **The drive.** The wearer's position servos become stiff joint drives, a PD law
  ``τ = k_p (q_ref - q) + k_v (q̇_ref - q̇)`` (:class:`DriveSettings`), run inside MuJoCo at every
  physics step with no torque limit and with the joint stops off (they are the device's safety,
  not part of a prescribed motion). The torque a joint needs is the drive's force. A motion
  constraint in Adams is the limit of infinite stiffness; at finite stiffness the joint lags the
  reference (:attr:`DrivenRun.tracking_error_deg`), and the torque error falls as 1/k_p.
  Measured on the unloaded run of the paper's wearer (``tests/test_driven.py``): lag under
  0.004°, torque within 0.02 N·m RMS and 0.06 N·m at worst of the exact torque from 0.3 s on.
  The drive starts on the reference at rest in its error, so it needs a few milliseconds to
  build the torque: a start-up spike (33 N·m at t = 0 on the published curves, like the
  paper's own spike at the start) that falls under 1 N·m within 50 ms.
* **The exact torque.** Where the reference prescribes every coordinate (a suspended pelvis,
  locked ankles: the unloaded run), MuJoCo's inverse dynamics (``mj_inverse``) along the
  reference gives the torque with no drive in the loop (:func:`inverse_along_reference`); it
  equals :func:`exo_rl.robot.dynamics.inverse_dynamics` of the same links to 1e-13 N·m.
* **The controls are open loop** (the PD law is the actuator's own), so every run is one call of
  MuJoCo's multithreaded :func:`mujoco.rollout.rollout`, and many runs share one call.
* **The ankle** is passive (the exoskeleton's spring-damper, :class:`exo_rl.config.env.AnkleConfig`)
  as in the paper's device, locked at neutral by a stiff drive (the two-link model's rigid
  shank + foot), or driven along the gait's ankle curve. The wearer's own muscles are off: a
  driven joint's torque is the whole torque the motion needs, wearer's and exoskeleton's.
* **The load** is the wearer with the exoskeleton (the loaded run), or the exoskeleton's links
  alone (the unloaded run, the paper's Fig. 12), and :attr:`DriveSettings.fixed_side` holds one
  leg at its neutral pose (the paper's unloaded run fixes the left leg).

Times are on the gait's clock: seconds since the right heel strike of the reference.

**Known limit: loaded walking.** Driving both legs of the floating model (pelvis free, feet on
the floor) is kinematically over-constrained in double support: the two legs' prescribed
angles put the pelvis in two places, and a stiff drive against a stiff foot-floor contact turns
the mismatch into forces that grow with the drive's stiffness instead of converging. Measured
for the paper's wearer overground along the refit gait, the ankle following the gait (damping
200 N·m·s/rad, 2.5 s from left heel strike): right stance hip -361..411, -526..671 and
-1832..2273 N·m and swing peaks 113, 261 and 1003 N·m at 3·10⁴, 10⁵ and 10⁶ N·m/rad, against
the free leg's 57 N·m; with a passive ankle the model hops (pelvis up to 1.4-1.7 m). Loaded runs
therefore need a compliant method; this module's loaded runs are for study, not for sizing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np
from mujoco import rollout
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.body.impairment import healthy
from exo_rl.config.env import EnvConfig
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, MOTORISED_JOINTS, SEGMENTS, SIDES, Side
from exo_rl.sim.builder import INSTABILITY_WARNINGS, build_spec, compile_spec
from exo_rl.sim.index import ModelIndex, reference_pose
from exo_rl.sim.plan import ZERO_STRENGTH_FORCE_NM, exo_leg_bodies, reference_gait

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Load = Literal["human+exo", "exo"]
AnkleMode = Literal["gait", "passive", "locked"]

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
# Default drive, chosen on the unloaded run (exo links of the paper's wearer, both gaits, 0.25
# ms step): the torque error falls as 1/k_p, 0.55 N·m at worst at 10⁵ N·m/rad, 0.18 at 3·10⁵,
# 0.06 at 10⁶ (damping 100-200 N·m·s/rad; 20 rings, 8 N·m). The damping is integrated
# implicitly (implicitfast), so a stiff, well-damped drive is stable at this step.
DRIVE_STIFFNESS_NM_PER_RAD = 1e6
DRIVE_DAMPING_NM_S_PER_RAD = 200.0
DRIVE_TIMESTEP_S = 2.5e-4


@dataclass(frozen=True)
class DriveSettings:
    """How a driven run is set up.

    Attributes:
        stiffness_nm_per_rad: k_p of every joint drive, N·m/rad.
        damping_nm_s_per_rad: k_v of every joint drive, N·m·s/rad.
        timestep_s: physics step, s (replaces ``sim.timestep_s``).
        load: ``"human+exo"`` (the loaded run) or ``"exo"`` (exoskeleton links only).
        ankle: ``"passive"`` (spring-damper only), ``"locked"`` (driven at neutral) or
            ``"gait"`` (driven along the gait's ankle curve; neutral for a gait without one).
        fixed_side: a leg held at its neutral pose (hip, knee, ankle at 0), or None.
    """

    stiffness_nm_per_rad: float = DRIVE_STIFFNESS_NM_PER_RAD
    damping_nm_s_per_rad: float = DRIVE_DAMPING_NM_S_PER_RAD
    timestep_s: float = DRIVE_TIMESTEP_S
    load: Load = "human+exo"
    ankle: AnkleMode = "passive"
    fixed_side: Side | None = None

    def __post_init__(self) -> None:
        for name in ("stiffness_nm_per_rad", "damping_nm_s_per_rad", "timestep_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"DriveSettings.{name} must be a positive number, got {value}")
        if self.load not in ("human+exo", "exo"):
            raise ValueError(f"DriveSettings.load must be 'human+exo' or 'exo', got {self.load!r}")
        if self.ankle not in ("gait", "passive", "locked"):
            raise ValueError(
                f"DriveSettings.ankle must be 'gait', 'passive' or 'locked', got {self.ankle!r}"
            )
        if self.fixed_side not in (None, *SIDES):
            raise ValueError("DriveSettings.fixed_side must be None, 'left' or 'right'")


def _is_driven(side: Side, joint: str, drive: DriveSettings) -> bool:
    return joint != "ankle" or drive.ankle != "passive" or side == drive.fixed_side


def _exo_only(spec: mujoco.MjSpec, cfg: EnvConfig) -> None:
    """Replaces each leg body's inertial by the exoskeleton's parts alone."""
    seg = anth.segment_parameters(wearer_body(cfg.wearer))
    bodies = exo_leg_bodies(seg, exo_links(cfg.exo))
    for side in SIDES:
        for segment, planar in zip(SEGMENTS, bodies, strict=True):
            body = spec.body(names.body_name(side, segment))
            body.mass = planar.mass_kg
            body.ipos = (planar.y_m, 0.0, -planar.x_m)
            body.inertia = (planar.inertia_com_kgm2,) * 3


def _add_sensors(spec: mujoco.MjSpec) -> None:
    """Drive forces and segment centres of mass, recorded by the rollout."""
    for side in SIDES:
        for joint in JOINTS:
            spec.add_sensor(
                name=names.drive_sensor_name(side, joint),
                type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
                objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
                objname=names.human_actuator_name(side, joint),
            )
    for side in SIDES:
        for segment in SEGMENTS:
            spec.add_sensor(
                name=names.com_sensor_name(side, segment),
                type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                objtype=mujoco.mjtObj.mjOBJ_BODY,  # the body's centre of mass (xipos)
                objname=names.body_name(side, segment),
            )


def build_driven_model(cfg: EnvConfig, drive: DriveSettings) -> mujoco.MjModel:
    """The model of ``cfg`` with joint drives in place of the wearer's muscles.

    The wearer's servos become the drives (no torque limit) where a joint is driven, and are
    switched off (a force range of ~0) where it is passive; the exoskeleton's motors and the
    impairment motors stay at zero.

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1.
        ModelBuildError: if MuJoCo rejects the model.
    """
    spec = build_spec(cfg, healthy())
    spec.option.timestep = drive.timestep_s
    if drive.load == "exo":
        _exo_only(spec, cfg)
    for side in SIDES:
        for joint in JOINTS:
            actuator = spec.actuator(names.human_actuator_name(side, joint))
            if _is_driven(side, joint, drive):
                actuator.set_to_position(
                    kp=drive.stiffness_nm_per_rad, kv=drive.damping_nm_s_per_rad
                )
                actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
            else:
                actuator.forcerange = (-ZERO_STRENGTH_FORCE_NM, ZERO_STRENGTH_FORCE_NM)
    for side in SIDES:
        for joint in JOINTS:
            # the stops are the device's safety, not part of a prescribed motion: a drive that
            # follows the reference to its end of range would otherwise push against them
            spec.joint(names.joint_name(side, joint)).limited = mujoco.mjtLimited.mjLIMITED_FALSE
    _add_sensors(spec)
    return compile_spec(spec, cfg)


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
    drive: DriveSettings = DriveSettings()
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
    lead = index.servo_lead_s
    ctrl[:, index.human_actuator.ravel()] = (q_ref[:-1] + lead * qd_ref[:-1]).reshape(nstep, -1)
    return model, state, ctrl, q_ref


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
        in_contact=np.asarray(sensors[:, index.foot_floor_sensor] > 0.0),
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
        groups.setdefault((case.cfg.support.mode, ctrl.shape[0]), []).append(k)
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
