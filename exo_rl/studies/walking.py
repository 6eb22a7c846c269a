"""Loaded walking: the wearer model walks the gait, and the joint torque it takes is recorded.

The paper's loaded Adams run drives every joint of the wearer + exoskeleton along the gait with the
waist held upright and the feet on the floor. Driving a floating model's two legs kinematically is
over-constrained in double support (:mod:`exo_rl.studies.driven` measures torques that do not
converge as the drive stiffens), so exo_rl's loaded run lets the environment's wearer walk
instead: its servos track the reference at every physics step with the support synergy that carries
the body weight (:mod:`exo_rl.envs.wearer_control`), with the strength of a healthy wearer and no
torque cap, and the exoskeleton's motors off. The hip and knee torque that this takes is the whole
joint torque of the walk, which wearer and exoskeleton share (:mod:`exo_rl.studies.sizing`). The
motion is the simulated one, within the servos' tracking error of the reference
(:attr:`DrivenRun.tracking_error_deg` reports it).

Sampling is at every physics step: the environment runs with its policy step equal to the
physics step. The torque of a sample is the one that acted over its step: the servos' force
at the state before the step, less the damping the implicit integrator applies at the velocity
after it (:func:`exo_rl.studies.driven.run.applied_torque`).
"""

from __future__ import annotations

import math

import numpy as np

from exo_rl import names
from exo_rl.config.env import EnvConfig, NeuralConfig, SimConfig
from exo_rl.config.impairment import ImpairmentConfig, JointImpairmentConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES
from exo_rl.studies.driven.run import DrivenRun, applied_torque

# The wearer's healthy peaks are lifted to this (N·m per kg) so that no servo saturates: the
# walk asks for the torque the motion needs, not for what a given wearer can give.
UNCAPPED_PEAK_NM_PER_KG = 100.0
_HEALTHY = JointImpairmentConfig(strength=(1.0, 1.0))


class WalkError(RuntimeError):
    """The walk failed (a fall, a joint beyond its stop, an instability); names the setting."""


def walking_config(cfg: EnvConfig, duration_s: float, *, env_control: bool = False) -> EnvConfig:
    """``cfg`` for a recorded walk: healthy and uncapped wearer, one physics step per sample.

    Keeps the wearer, exoskeleton, ankle, support, gait, servo gains and contact settings;
    the walk is of the mean gait (no stride-to-stride variability). With ``env_control``,
    one sample per control step of ``cfg`` instead (the wearer's controller then runs at the
    env's rate, as in training).
    """
    neural = cfg.neural.model_copy(
        update={f"{j}_peak_nm_per_kg": UNCAPPED_PEAK_NM_PER_KG for j in names.JOINTS}
    )
    dt = cfg.sim.control_dt_s if env_control else cfg.sim.timestep_s
    steps = math.ceil(duration_s / dt - 1e-9)
    sim = SimConfig(
        **{**cfg.sim.model_dump(), "control_dt_s": dt, "episode_duration_s": steps * dt}
    )
    impairment = ImpairmentConfig(side="left", hip=_HEALTHY, knee=_HEALTHY, ankle=_HEALTHY)
    gait = cfg.gait.model_copy(update={"stride_time_cv": 0.0, "amplitude_cv": 0.0})
    return cfg.model_copy(
        update={
            "neural": NeuralConfig(**neural.model_dump()),
            "sim": sim,
            "impairment": impairment,
            "gait": gait,
        }
    )


def record_walk(cfg: EnvConfig, start_s: float, duration_s: float) -> DrivenRun:
    """The wearer of ``cfg`` walks the gait from ``start_s`` for ``duration_s``, recorded.

    Args:
        cfg: the environment config (see :func:`walking_config` for what is changed).
        start_s: gait-clock time of the start, s (the reset is on the reference there).
        duration_s: simulated time, s.

    Returns:
        The walk, sampled at every physics step.

    Raises:
        WalkError: if the episode ends early, naming the wearer, the setting and the failure.
    """
    walk_cfg = walking_config(cfg, duration_s)
    env = ExoAssistEnv(walk_cfg)
    try:
        period = env.gait.period_s
        env.reset(seed=0, options={"phase": (start_s / period) % 1.0})
        return _record(env, walk_cfg, start_s)
    finally:
        env.close()


def _record(env: ExoAssistEnv, cfg: EnvConfig, start_s: float) -> DrivenRun:
    model, data, index = env.model, env.data, env.physics.index
    n = cfg.sim.max_episode_steps
    n_motor = len(MOTORISED_JOINTS)
    com_bodies = np.array(
        [[model.body(names.body_name(s, seg)).id for seg in SEGMENTS] for s in SIDES]
    )
    hip_knee = index.dof[:, :n_motor]
    qvel = np.empty((n + 1, model.nv))
    force = np.empty((n, 2, n_motor))
    rows: dict[str, np.ndarray] = {
        "q": np.empty((n, 2, 3)),
        "q_ref": np.empty((n, 2, 3)),
        "contact": np.empty((n, 2), bool),
        "com": np.empty((n, 2, 3, 2)),
        "pelvis": np.empty((n, 2)),
        "time": np.empty(n),
    }
    idle = np.zeros(env.action_space.shape or (), np.float32)
    qvel[0] = data.qvel
    t = start_s
    for k in range(n):
        rows["q"][k] = data.qpos[index.qpos]
        rows["q_ref"][k] = env.wearer_controller.reference(t)[0]
        rows["time"][k] = t
        pelvis_z = model.body_pos[index.pelvis_body, 2]
        rows["pelvis"][k] = (
            0.0 if index.pelvis_tx_qpos is None else data.qpos[index.pelvis_tx_qpos],
            pelvis_z + (0.0 if index.pelvis_tz_qpos is None else data.qpos[index.pelvis_tz_qpos]),
        )
        _, _, terminated, truncated, info = env.step(idle)
        if terminated:
            w = cfg.wearer
            raise WalkError(
                f"the walk of a {w.height_m} m / {w.mass_kg} kg wearer ({cfg.support.mode}, "
                f"body_weight_support {cfg.support.body_weight_support}, stride "
                f"{env.gait.period_s:.3f} s) failed at t = {t:.3f} s: "
                f"{info['failure']} {info['physics_error']}".strip()
            )
        # mj_step leaves the forward quantities of the state before the step in data
        force[k] = data.qfrc_actuator[hip_knee]
        rows["contact"][k] = env.physics.foot_contacts() > 0.0
        rows["com"][k] = data.xipos[com_bodies][..., [0, 2]]
        qvel[k + 1] = data.qvel
        t = start_s + (k + 1) * cfg.sim.timestep_s  # the env's own clock wraps at a period
        if truncated and k < n - 1:
            raise WalkError(f"the walk was truncated after {k + 1} of {n} steps")
    dt = cfg.sim.timestep_s
    return DrivenRun(
        time_s=rows["time"],
        q=rows["q"],
        qd=qvel[:-1][:, index.dof],
        qdd=np.diff(qvel, axis=0)[:, index.dof] / dt,
        q_ref=rows["q_ref"],
        torque_nm=applied_torque(model, index, force, qvel),
        in_contact=rows["contact"],
        com_m=rows["com"],
        pelvis_m=rows["pelvis"],
        period_s=env.gait.period_s,
        toe_off_phase=env.gait.toe_off_phase,
        mass_kg=float(np.sum(model.body_mass)),
    )
