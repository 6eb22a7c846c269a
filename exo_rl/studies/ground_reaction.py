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
  world frame: x anterior, z up), cycles from the reference gait's heel strikes (the walk
  starts at the right foot's), normalised to the model's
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
from exo_rl.names import HALF_CYCLE, SIDES
from exo_rl.studies.walking import WalkError, walking_config
from exo_rl.studies.walking import record_walk as record_walk_torques

FloatArray = NDArray[np.float64]
N_PHASE = 101  # samples of a gait cycle, 0-100 %
SETTLE_S = 2.0  # start of the walk left out, s
BASE_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "base.yaml"
ID_FILE = "subject01_walk1_inverse_dynamics.sto"
# The trial's inverse-dynamics moment of each side's hip and knee, N·m (flexion +, as OpenSim's
# hip_flexion and knee_angle coordinates; knee_angle is flexion-negative in gait2354, so its
# peak is taken in magnitude).
TRIAL_MOMENTS = {
    "left": ("hip_flexion_l_moment", "knee_angle_l_moment"),
    "right": ("hip_flexion_r_moment", "knee_angle_r_moment"),
}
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
        peak_vertical: the largest vertical force of each cycle's samples, BW, (cycles,)
            (a landing spike lasts a few ms: the resampled curve can miss its top).
    """

    anterior: FloatArray
    vertical: FloatArray
    stance_fraction: FloatArray
    peak_vertical: FloatArray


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


def _cycles(time: FloatArray, force: FloatArray, starts: FloatArray, weight_n: float) -> FootCycles:
    """One foot's cycles from its (anterior, vertical) force (n, 2), N.

    Each from a start to the next (``starts`` ascending, s), resampled on :data:`N_PHASE`
    points, in body weights.
    """
    phase = np.linspace(0.0, 1.0, N_PHASE)
    n = starts.size - 1
    curves, stance, peak = np.empty((n, N_PHASE, 2)), np.empty(n), np.empty(n)
    for k, (start, end) in enumerate(itertools.pairwise(starts)):
        at = start + phase * (end - start)
        for axis in range(2):
            curves[k, :, axis] = np.interp(at, time, force[:, axis]) / weight_n
        inside = (time >= start) & (time < end)
        stance[k] = float(np.mean(force[inside, 1] >= DEFAULT_THRESHOLD_N))
        peak[k] = float(np.max(force[inside, 1])) / weight_n
    return FootCycles(curves[..., 0], curves[..., 1], stance, peak)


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
    feet: dict[str, FootCycles] = {}
    for side in SIDES:
        strikes = detect_gait_events(grf.time, forces[side][:, 1]).heel_strikes_s
        feet[side] = _cycles(grf.time, forces[side], strikes, weight)
    return Reactions(feet, weight, None)


@dataclass(frozen=True)
class WalkSamples:
    """The walk's samples, one per physics step.

    Attributes:
        time_s: (n,) time, s.
        force_n: (n, 2, 2) each foot's (anterior, vertical) reaction, N, [left, right].
        pelvis_speed_m_s: (n,) forward speed of the pelvis, m/s.
        penetration_m: (n,) deepest penetration of a foot sphere into the floor, m (0 off it).
        weight_n: the model's weight, N.
        period_s: the reference gait's period, s (the right foot's reference heel strikes
            fall at its multiples, the left foot's half a period later).
    """

    time_s: FloatArray
    force_n: FloatArray
    pelvis_speed_m_s: FloatArray
    penetration_m: FloatArray
    weight_n: float
    period_s: float


def healthy_overground(cfg: EnvConfig | None = None) -> EnvConfig:
    """``cfg`` (default: the default env) walking overground with no harness."""
    base = cfg or EnvConfig()
    support = {**base.support.model_dump(), "mode": "overground", "body_weight_support": 0.0}
    return base.model_copy(update={"support": SupportConfig(**support)})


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


def record_walk(cfg: EnvConfig, duration_s: float, *, env_control: bool = False) -> WalkSamples:
    """The wearer of ``cfg`` (:func:`walking_config`) walks ``duration_s``; its reactions.

    Sampled at every physics step, the wearer's controller running at each; with
    ``env_control``, at the env's control step (the controller's rate in training, the
    forces those of the last physics step of each control step).

    Raises:
        WalkError: the walk ends early (a fall, a joint beyond its stop, an instability).
    """
    walk = walking_config(cfg, duration_s, env_control=env_control)
    env = ExoAssistEnv(walk)
    try:
        env.reset(seed=0, options={"phase": 0.0})
        model, data, index = env.model, env.data, env.physics.index
        n = walk.sim.max_episode_steps
        force, speed, depth = np.empty((n, 2, 2)), np.empty(n), np.zeros(n)
        idle = np.zeros(env.action_space.shape or (), np.float32)
        for k in range(n):
            _, _, terminated, _, info = env.step(idle)
            if terminated:
                raise WalkError(f"the walk failed at step {k}: {info['failure']}")
            # After mj_step, data's contacts are the step's start state's, and the forces
            # the ones the step applied.
            force[k] = foot_forces(model, data, env)
            if data.ncon:
                depth[k] = max(0.0, -min(data.contact[c].dist for c in range(data.ncon)))
            tx = index.pelvis_tx_dof
            speed[k] = math.nan if tx is None else data.qvel[tx]
        weight = float(np.sum(model.body_mass)) * -float(model.opt.gravity[2])
        # a sample is the last physics step of its control step (the forces it applied)
        time = (np.arange(n, dtype=np.float64) + 1.0) * walk.sim.control_dt_s - walk.sim.timestep_s
        return WalkSamples(time, force, speed, depth, weight, env.gait.period_s)
    finally:
        env.close()


def walk_reactions(samples: WalkSamples, settle_s: float = SETTLE_S) -> Reactions:
    """The walk's whole cycles after ``settle_s``, each from a reference heel strike.

    The reference's, not the force's: a foot's contact force may cross the threshold
    several times as it lands (a bouncing contact), and each crossing would start a cycle.
    """
    t, f, period = samples.time_s, samples.force_n, samples.period_s
    feet: dict[str, FootCycles] = {}
    strikes: dict[str, FloatArray] = {}
    for i, side in enumerate(SIDES):
        lag = HALF_CYCLE if side == "left" else 0.0
        first, last = math.ceil(settle_s / period - lag), math.floor(t[-1] / period - lag)
        strikes[side] = (np.arange(first, last + 1) + lag) * period
        feet[side] = _cycles(t, f[:, i], strikes[side], samples.weight_n)
    phase = np.linspace(0.0, 1.0, N_PHASE)
    right = strikes["right"]
    speed = np.stack(
        [
            np.interp(a + phase * (b - a), t, samples.pelvis_speed_m_s)
            for a, b in itertools.pairwise(right)
        ]
    )
    return Reactions(feet, samples.weight_n, speed)


def trial_peak_torques(data_dir: Path) -> FloatArray:
    """The trial's peak |moment| of each side's hip and knee, N·m, (2, 2) [side, joint]."""
    moments = read_storage(Path(data_dir) / ID_FILE)
    return np.array(
        [[np.max(np.abs(moments.column(c))) for c in TRIAL_MOMENTS[side]] for side in SIDES]
    )


def walk_peak_torques(cfg: EnvConfig, duration_s: float, settle_s: float = SETTLE_S) -> FloatArray:
    """The contact walk's peak |joint torque| of each side's hip and knee, N·m, (2, 2).

    After ``settle_s``; :func:`exo_rl.studies.walking.record_walk`'s torque, the wearer's whole
    joint torque.
    """
    run = record_walk_torques(cfg, 0.0, duration_s)
    keep = run.time_s >= settle_s
    return np.asarray(np.max(np.abs(run.torque_nm[keep]), axis=0))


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
        out[f"{side}_vertical_peak_bw"] = float(np.max(w.peak_vertical))
        out[f"{side}_braking_peak_bw"] = float(np.min(w.anterior))
        out[f"{side}_propulsion_peak_bw"] = float(np.max(w.anterior))
    if walk.pelvis_speed is not None:
        per_stride = [(np.max(s) - np.min(s)) / 2.0 / np.mean(s) for s in walk.pelvis_speed]
        out["pelvis_speed_variation"] = float(np.mean(per_stride))
    return out


@dataclass(frozen=True)
class Measured:
    """The healthy overground walk of a config beside the trial (:func:`measure`).

    Attributes:
        figures: :func:`comparison`'s, the deepest foot penetration after settling
            (``max_penetration_mm``), and the contact walk's peak hip and knee torques, the
            trial's and their ratios (``hip_peak_torque_nm``, ``trial_hip_peak_torque_nm``,
            ``hip_peak_torque_ratio``, the same for the knee).
        walk: the walk's reactions.
        trial: the trial's.
    """

    figures: dict[str, float]
    walk: Reactions
    trial: Reactions


def measure(
    cfg: EnvConfig, data_dir: Path, duration_s: float, *, env_control: bool = False
) -> Measured:
    """Walks ``cfg``'s wearer healthy overground (:func:`healthy_overground`), measured.

    Args:
        cfg: the env config.
        data_dir: the OpenSim trial's folder.
        duration_s: simulated walk, s (the first :data:`SETTLE_S` left out).
        env_control: the wearer's controller at the env's control step (:func:`record_walk`)
            for the reactions; the peak torques are the contact walk's at every physics step
            either way (:func:`walk_peak_torques`: a 20 ms sample would miss the spikes).
    """
    trial = trial_reactions(data_dir)
    walk_cfg = healthy_overground(cfg)
    samples = record_walk(walk_cfg, duration_s, env_control=env_control)
    walk = walk_reactions(samples)
    figures = comparison(walk, trial)
    settled = samples.time_s >= SETTLE_S
    figures["max_penetration_mm"] = 1000.0 * float(np.max(samples.penetration_m[settled]))
    walked, inverse = walk_peak_torques(walk_cfg, duration_s), trial_peak_torques(data_dir)
    for j, joint in enumerate(("hip", "knee")):
        figures[f"{joint}_peak_torque_nm"] = float(np.max(walked[:, j]))
        figures[f"trial_{joint}_peak_torque_nm"] = float(np.max(inverse[:, j]))
        figures[f"{joint}_peak_torque_ratio"] = float(np.max(walked[:, j]) / np.max(inverse[:, j]))
    return Measured(figures, walk, trial)


def plot_reactions(walk: Reactions, trial: Reactions, path: Path) -> None:
    """Writes the figure of the reactions to ``path`` (PNG).

    The walk's (mean ± SD over its cycles) beside the trial's, per foot and axis, and the
    walk's pelvis speed over the right foot's cycle.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    percent = np.linspace(0.0, 100.0, N_PHASE)
    fig, axes = plt.subplots(3, 2, figsize=(10, 9), sharex=True, constrained_layout=True)
    for col, side in enumerate(SIDES):
        for row, (axis, label) in enumerate((("vertical", "vertical"), ("anterior", "anterior"))):
            ax = axes[row, col]
            curves = getattr(walk.feet[side], axis)
            mean, sd = np.mean(curves, axis=0), np.std(curves, axis=0)
            ax.plot(percent, mean, color="C0", label=f"wearer ({curves.shape[0]} cycles)")
            ax.fill_between(percent, mean - sd, mean + sd, color="C0", alpha=0.25)
            for k, cycle in enumerate(getattr(trial.feet[side], axis)):
                ax.plot(percent, cycle, "k--", label="OpenSim trial" if k == 0 else None)
            ax.set_ylabel(f"{label} force (body weights)")
            ax.set_title(f"{side} foot")
            ax.grid(alpha=0.3)
        axes[0, col].legend(loc="upper right", fontsize=8)
    ax = axes[2, 0]
    if walk.pelvis_speed is not None:
        mean = np.mean(walk.pelvis_speed, axis=0)
        ax.plot(percent, mean, color="C0")
        sd = np.std(walk.pelvis_speed, axis=0)
        ax.fill_between(percent, mean - sd, mean + sd, color="C0", alpha=0.25)
    ax.set_ylabel("pelvis forward speed (m/s)")
    ax.set_title("pelvis, over the right foot's cycle")
    ax.grid(alpha=0.3)
    axes[2, 1].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("gait cycle (%, 0 = heel strike)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """The command: walks the wearer and compares its ground reactions with the trial's.

    ``python -m exo_rl.studies.ground_reaction [--config F] [--set k=v] [--data DIR]
    [--seconds 8] [--out DIR]``. Walks the config's wearer (default ``configs/base.yaml``),
    healthy, overground without a harness and no exoskeleton torque; prints the figures of
    :func:`comparison`, the contact walk's peak hip and knee torques against the trial's
    inverse dynamics (:func:`walk_peak_torques`, :func:`trial_peak_torques`), and writes
    ``ground_reactions.png``.
    """
    import argparse
    import sys

    from exo_rl.config.loader import ConfigError, load_run_config
    from exo_rl.gait.refit import find_trial_dir

    parser = argparse.ArgumentParser(prog="python -m exo_rl.studies.ground_reaction")
    parser.add_argument("--config", default=str(BASE_CONFIG), help="YAML run config")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--data", default=None, help="the OpenSim trial's folder")
    parser.add_argument("--seconds", type=float, default=8.0, help="simulated walk, s (> 4)")
    parser.add_argument("--out", default="reports/ground_reaction", help="output folder")
    parser.add_argument(
        "--env-control",
        action="store_true",
        help="run the wearer's controller at the env's control step (as in training), "
        "sampling the reactions there, instead of at every physics step",
    )
    args = parser.parse_args(argv)
    prog = parser.prog
    try:
        run = load_run_config(args.config, args.set)
    except ConfigError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    data = find_trial_dir(args.data)
    if data is None:
        print(f"{prog}: error: no OpenSim trial found (give --data DIR)", file=sys.stderr)
        return 2
    if not args.seconds > SETTLE_S + 2.0:
        print(f"{prog}: error: --seconds must be > {SETTLE_S + 2.0:g}", file=sys.stderr)
        return 2
    try:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f"{prog}: error: --out {args.out}: {error}", file=sys.stderr)
        return 2
    measured = measure(run.env, data, args.seconds, env_control=args.env_control)
    for name, value in measured.figures.items():
        print(f"{name:28s} {value:8.3f}")
    plot_reactions(measured.walk, measured.trial, out / "ground_reactions.png")
    print(f"wrote {out / 'ground_reactions.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
