"""Ground reactions of the wearer's own walk beside the OpenSim trial's (issue 13's measure).

A person walks with a double-humped vertical ground reaction (loading, then push-off, each
about 1.1-1.2 body weights) and an anterior one that brakes in early stance and propels in
late stance. This module measures how far the env's wearer is from that:

- **The trial** (``subject01_walk1_grf.mot``): each foot's force-plate reaction, its gait
  cycles from its own heel strikes (:func:`exo_rl.gait.events.detect_gait_events`), each
  resampled on :data:`N_PHASE` points of the cycle and normalised to body weight. The body
  weight is the trial's own: the mean of the two feet's vertical forces over the complete
  stride of the right foot (over a whole stride of steady walking the vertical impulse is the
  weight's: the centre of mass returns to its height and vertical speed).
- **The walk**: the env's wearer (:func:`exo_rl.studies.walking.walking_config`: healthy,
  uncapped, one sample per physics step) with no exoskeleton torque, its foot reactions the
  sum of the forces of each foot's contact spheres with the floor (``mj_contactForce``, in the
  world frame: x anterior, z up), cycles from the same threshold, normalised to the model's
  weight (wearer and exoskeleton: what the floor carries). The first :data:`SETTLE_S` are
  left out (the start from the reference pose).

OpenSim's ground frame has x anterior and y up; MuJoCo's world here x anterior and z up.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig, SupportConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.gait.events import DEFAULT_THRESHOLD_N, detect_gait_events
from exo_rl.gait.refit import GRF_FILE
from exo_rl.gait.storage import read_storage
from exo_rl.names import SIDES
from exo_rl.studies.walking import WalkError, walking_config

FloatArray = NDArray[np.float64]
G = 9.81  # m/s², as the model's gravity
N_PHASE = 101  # samples of a gait cycle, 0-100 %
SETTLE_S = 2.0  # start of the walk left out, s
# The trial's columns of each foot: (anterior, vertical) force, N (gait.events: unprefixed is
# the right foot, "1_" the left).
TRIAL_COLUMNS = {
    "left": ("1_ground_force_vx", "1_ground_force_vy"),
    "right": ("ground_force_vx", "ground_force_vy"),
}


@dataclass(frozen=True)
class FootCycles:
    """One foot's ground reaction over its gait cycles, in body weights.

    Attributes:
        anterior: (cycles, N_PHASE) anterior force (propulsive +) over each cycle, BW.
        vertical: (cycles, N_PHASE) vertical force over each cycle, BW.
        stance_fraction: the fraction of each cycle in stance, (cycles,).
    """

    anterior: FloatArray
    vertical: FloatArray
    stance_fraction: FloatArray


@dataclass(frozen=True)
class Reactions:
    """Both feet's reactions over their cycles, and the pelvis's forward speed.

    Attributes:
        feet: side -> its :class:`FootCycles`.
        weight_n: the body weight they are normalised to, N.
        pelvis_speed: (cycles, N_PHASE) forward pelvis speed over the right foot's cycles,
            m/s (None where it was not measured).
    """

    feet: dict[str, FootCycles]
    weight_n: float
    pelvis_speed: FloatArray | None


def _cycles(time: FloatArray, force: FloatArray, weight_n: float) -> tuple[FootCycles, FloatArray]:
    """The cycles of one foot from its (anterior, vertical) force (n, 2), N; and their starts."""
    events = detect_gait_events(time, force[:, 1], DEFAULT_THRESHOLD_N)
    strikes = events.heel_strikes_s
    phase = np.linspace(0.0, 1.0, N_PHASE)
    curves = np.empty((strikes.size - 1, N_PHASE, 2))
    stance = np.empty(strikes.size - 1)
    for k, (start, end) in enumerate(itertools.pairwise(strikes)):
        at = start + phase * (end - start)
        for axis in range(2):
            curves[k, :, axis] = np.interp(at, time, force[:, axis]) / weight_n
        offs = events.toe_offs_s[(events.toe_offs_s > start) & (events.toe_offs_s < end)]
        stance[k] = (offs[0] - start) / (end - start) if offs.size else math.nan
    return FootCycles(curves[..., 0], curves[..., 1], stance), strikes


def trial_reactions(data_dir: Path) -> Reactions:
    """The OpenSim trial's reactions (see the module docstring).

    Raises:
        FileNotFoundError: no ``subject01_walk1_grf.mot`` in ``data_dir``.
    """
    grf = read_storage(Path(data_dir) / GRF_FILE)
    forces = {
        side: np.stack([grf.column(c) for c in TRIAL_COLUMNS[side]], axis=1) for side in SIDES
    }
    right = detect_gait_events(grf.time, forces["right"][:, 1]).heel_strikes_s
    stride = (grf.time >= right[0]) & (grf.time <= right[1])
    total = forces["left"][:, 1] + forces["right"][:, 1]
    weight = float(np.trapezoid(total[stride], grf.time[stride]) / (right[1] - right[0]))
    feet: dict[str, FootCycles] = {
        side: _cycles(grf.time, forces[side], weight)[0] for side in SIDES
    }
    return Reactions(feet, weight, None)


@dataclass(frozen=True)
class WalkSamples:
    """The walk's samples, one per physics step.

    Attributes:
        time_s: (n,) time, s.
        force_n: (n, 2, 2) each foot's (anterior, vertical) reaction, N, [left, right].
        pelvis_speed_m_s: (n,) forward speed of the pelvis, m/s.
        weight_n: the model's weight, N.
    """

    time_s: FloatArray
    force_n: FloatArray
    pelvis_speed_m_s: FloatArray
    weight_n: float


def healthy_overground(cfg: EnvConfig | None = None) -> EnvConfig:
    """``cfg`` (default: the default env) walking overground with no harness."""
    base = cfg or EnvConfig()
    support = SupportConfig(**{**base.support.model_dump(), "mode": "overground"})
    support = support.model_copy(update={"body_weight_support": 0.0})
    return base.model_copy(update={"support": support})


def foot_forces(model: mujoco.MjModel, data: mujoco.MjData, env: ExoAssistEnv) -> FloatArray:
    """Each foot's (anterior, vertical) force from the floor, N, (2, 2) [left, right].

    The sum over the contacts between the foot's spheres and the floor of
    ``mj_contactForce``, rotated to the world frame, the floor's push on the foot.
    """
    index = env.physics.index
    side_of = {int(g): i for i in range(len(SIDES)) for g in index.foot_geom[i]}
    out = np.zeros((len(SIDES), 2))
    wrench = np.empty(6)
    for c in range(data.ncon):
        contact = data.contact[c]
        pair = (int(contact.geom1), int(contact.geom2))
        if index.floor_geom not in pair:
            continue
        foot = pair[1] if pair[0] == index.floor_geom else pair[0]
        if foot not in side_of:
            continue
        mujoco.mj_contactForce(model, data, c, wrench)
        # In the contact frame (rows of frame: normal, tangents), the force geom1 exerts on
        # geom2; the floor's force on the foot is minus that when the foot is geom1.
        force = contact.frame.reshape(3, 3).T @ wrench[:3]
        if pair[0] == foot:
            force = -force
        out[side_of[foot]] += force[0], force[2]
    return out


def record_walk(cfg: EnvConfig, duration_s: float) -> WalkSamples:
    """The wearer of ``cfg`` (:func:`walking_config`) walks ``duration_s``; its reactions.

    Raises:
        WalkError: the walk ends early (a fall, a joint beyond its stop, an instability).
    """
    walk = walking_config(cfg, duration_s)
    env = ExoAssistEnv(walk)
    try:
        env.reset(seed=0, options={"phase": 0.0})
        model, data, index = env.model, env.data, env.physics.index
        n = walk.sim.max_episode_steps
        force, speed = np.empty((n, 2, 2)), np.empty(n)
        idle = np.zeros(env.action_space.shape or (), np.float32)
        for k in range(n):
            _, _, terminated, _, info = env.step(idle)
            if terminated:
                raise WalkError(f"the walk failed at step {k}: {info['failure']}")
            # After mj_step, data's contacts are the step's start state's, and the forces
            # the ones the step applied.
            force[k] = foot_forces(model, data, env)
            tx = index.pelvis_tx_dof
            speed[k] = math.nan if tx is None else data.qvel[tx]
        weight = float(np.sum(model.body_mass)) * -float(model.opt.gravity[2])
        time = np.arange(n, dtype=np.float64) * walk.sim.timestep_s
        return WalkSamples(time, force, speed, weight)
    finally:
        env.close()


def walk_reactions(samples: WalkSamples, settle_s: float = SETTLE_S) -> Reactions:
    """The walk's cycles after ``settle_s`` (see the module docstring)."""
    keep = samples.time_s >= settle_s
    t, f = samples.time_s[keep], samples.force_n[keep]
    feet: dict[str, FootCycles] = {}
    strikes: dict[str, FloatArray] = {}
    for i, side in enumerate(SIDES):
        feet[side], strikes[side] = _cycles(t, f[:, i], samples.weight_n)
    phase = np.linspace(0.0, 1.0, N_PHASE)
    right = strikes["right"]
    speed = np.stack(
        [
            np.interp(a + phase * (b - a), t, samples.pelvis_speed_m_s[keep])
            for a, b in itertools.pairwise(right)
        ]
    )
    return Reactions(feet, samples.weight_n, speed)


def comparison(walk: Reactions, trial: Reactions) -> dict[str, float]:
    """The figures issue 13 sets goals on, by name.

    Per foot: the RMS difference of the mean vertical curves over the cycle (BW), the walk's
    peak vertical force (BW), its anterior braking and propulsion peaks (BW); the pelvis's
    forward speed, half its range over a stride against its mean (fraction).
    """
    out: dict[str, float] = {}
    for side in SIDES:
        w, tr = walk.feet[side], trial.feet[side]
        diff = np.mean(w.vertical, axis=0) - np.mean(tr.vertical, axis=0)
        out[f"{side}_vertical_rms_bw"] = float(np.sqrt(np.mean(diff**2)))
        out[f"{side}_vertical_peak_bw"] = float(np.max(w.vertical))
        out[f"{side}_braking_peak_bw"] = float(np.min(w.anterior))
        out[f"{side}_propulsion_peak_bw"] = float(np.max(w.anterior))
    if walk.pelvis_speed is not None:
        per_stride = [(np.max(s) - np.min(s)) / 2.0 / np.mean(s) for s in walk.pelvis_speed]
        out["pelvis_speed_variation"] = float(np.mean(per_stride))
    return out
