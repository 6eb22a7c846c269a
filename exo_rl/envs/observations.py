"""The observation of the assist environment: named parts, one fixed layout, declared bounds.

The layout is data (:class:`ObservationLayout`): baselines and reports decode observations by
part name, never by literal index. :func:`write_observation` writes one observation in that
layout inside the environment's compiled step (:mod:`exo_rl.envs.kernels`). Values are float32
and clipped into the declared bounds (velocities by ``ObservationConfig.velocity_clip_deg_s``;
everything else lies inside its bounds by construction).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.envs.compiled import Record, compiled
from exo_rl.envs.reference import gait_time, wearer_reference
from exo_rl.names import MOTOR_JOINT, N_LEG, N_MOTOR, actuated_motors

FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]

# Bounds of the parts that need no config: angles are wrapped hinges (rad), the pelvis stays
# within a few metres of the origin (m), its speed within a sprint (m/s).
ANGLE_BOUND_RAD = math.pi
PELVIS_HEIGHT_BOUNDS_M = (-1.0, 3.0)
PELVIS_SPEED_BOUND_M_S = 10.0
ACCEL_BOUND_M_S2 = 16.0 * 9.80665  # an IMU's accelerometer range, ± 16 g
# The device's fitting settings (observation.fitting), in the order of the ``fitting`` part,
# with their bounds: what a clinician enters and the exoskeleton is adjusted to, never the
# impairment's strengths, spasticity or range, which the policy must infer from the leg's
# motion. The side is +1 for the left leg impaired, -1 for the right; overground 1, else 0.
FITTING = (
    ("stature_m", 1.2, 2.2),
    ("mass_kg", 30.0, 200.0),
    ("thigh_link_m", 0.2, 0.7),
    ("shank_link_m", 0.2, 0.7),
    ("stride_time_s", 0.5, 3.0),
    ("body_weight_support", 0.0, 1.0),
    ("impaired_side_left", -1.0, 1.0),
    ("overground", 0.0, 1.0),
)
N_FITTING = len(FITTING)
FITTING_NAMES = tuple(name for name, _, _ in FITTING)
# The parts an observation's history remembers of each past step (observation.history_steps),
# in the privileged observation and in the sensor observation.
HISTORY_PARTS = ("joint_angle_rad", "joint_velocity_rad_s", "previous_action")
SENSOR_HISTORY_PARTS = ("encoder_angle_rad", "encoder_velocity_rad_s", "previous_action")
# Units and order of each part's entries, as a device integrator needs them (an exported
# policy's interface, :mod:`exo_rl.export`); the fitting's entries are named in FITTING.
PART_UNITS: dict[str, str] = {
    "joint_angle_rad": "rad, clinical signs (flexion +); left hip, knee, ankle, right hip, "
    "knee, ankle",
    "joint_velocity_rad_s": "rad/s, the same joints",
    "pelvis_height_m": "m, above the floor",
    "pelvis_velocity_m_s": "m/s; anterior, superior",
    "gait_phase_sin_cos": "sin and cos of 2π × the right leg's gait phase",
    "reference_angle_rad": "rad; left hip, knee, right hip, knee, now then at each look-ahead",
    "foot_contact": "0 or 1; left, right",
    "previous_action": "fraction of each motor's peak torque, the last command sent",
    "fitting": "the device's settings, fixed over an episode (entries: FITTING)",
    "history": "blocks of the remembered parts (joint angles, velocities, previous_action), "
    "newest first, one control step apart",
    "encoder_angle_rad": "rad, clinical signs; left hip, knee, right hip, knee, quantised by "
    "the joint encoders",
    "encoder_velocity_rad_s": "rad/s, the same joints: the encoders' backward difference, "
    "low-pass filtered",
    "thigh_gyro_rad_s": "rad/s, each thigh IMU's sagittal angular velocity (flexion +); left, "
    "right; with noise and bias",
    "thigh_accel_m_s2": "m/s², each thigh IMU's specific force in the thigh's frame (anterior, "
    "along the thigh toward the hip); left, then right; with noise and bias",
    "insole_contact": "0 or 1: each insole's force above its threshold; left, right",
}


@dataclass(frozen=True)
class ObservationLayout:
    """Names, slices and bounds of the observation vector.

    Attributes:
        slices: part name -> slice of the flat vector, in order.
        low: lower bounds, shape (size,).
        high: upper bounds, shape (size,).
    """

    slices: dict[str, slice]
    low: Float32Array
    high: Float32Array
    history_parts: tuple[str, ...] = HISTORY_PARTS

    @property
    def sensors(self) -> bool:
        """Whether this is the sensor observation (``observation.mode: sensors``)."""
        return "encoder_angle_rad" in self.slices

    @property
    def size(self) -> int:
        """Length of the observation vector."""
        return int(self.low.size)

    def part(self, obs: NDArray[np.floating], name: str) -> NDArray[np.floating]:
        """The part ``name`` of one observation (or of a batch, last axis)."""
        return obs[..., self.slices[name]]

    def size_of(self, name: str) -> int:
        """How many entries the part ``name`` has."""
        part = self.slices[name]
        return int(part.stop - part.start)

    def motor_angles(self, obs: NDArray[np.floating]) -> NDArray[np.floating]:
        """The motorised joints' angles (left hip, knee, right hip, knee), rad, as observed."""
        if self.sensors:
            return self.part(obs, "encoder_angle_rad")
        return self.part(obs, "joint_angle_rad")[..., list(MOTOR_JOINT)]

    def motor_velocities(self, obs: NDArray[np.floating]) -> NDArray[np.floating]:
        """Their velocities, rad/s, as observed (the sensor mode's: filtered encoders)."""
        if self.sensors:
            return self.part(obs, "encoder_velocity_rad_s")
        return self.part(obs, "joint_velocity_rad_s")[..., list(MOTOR_JOINT)]


def layout_for(cfg: EnvConfig) -> ObservationLayout:
    """The layout of the observation of an env of ``cfg`` (its actions: the motors driven).

    ``observation.mode: sensors`` gives :func:`make_sensor_layout`'s, else :func:`make_layout`'s.
    """
    make = make_sensor_layout if cfg.observation.mode == "sensors" else make_layout
    return make(*_layout_sizes(cfg), cfg.observation.fitting, cfg.observation.history_steps)


def simulator_layout(cfg: EnvConfig) -> ObservationLayout:
    """The privileged layout without history: what the compiled step writes in either mode."""
    return make_layout(*_layout_sizes(cfg), cfg.observation.fitting)


def _layout_sizes(cfg: EnvConfig) -> tuple[int, int, float]:
    """The look-ahead count, the action count and the velocity clip (rad/s) of ``cfg``."""
    obs = cfg.observation
    n_actions = len(actuated_motors(cfg.exo.actuated, "left"))
    return len(obs.lookahead_s), n_actions, math.radians(obs.velocity_clip_deg_s)


def make_layout(
    n_lookahead: int,
    n_actions: int,
    velocity_clip_rad_s: float,
    fitting: bool = False,
    history: int = 0,
) -> ObservationLayout:
    """The layout for a given look-ahead count and action size, fitting and history.

    Parts, in order: ``joint_angle_rad`` (6: left hip, knee, ankle, right hip, knee, ankle,
    clinical), ``joint_velocity_rad_s`` (6), ``pelvis_height_m`` (1), ``pelvis_velocity_m_s``
    (2: anterior, superior), ``gait_phase_sin_cos`` (2), ``reference_angle_rad`` (4 per time:
    now, then each look-ahead; left hip, left knee, right hip, right knee), ``foot_contact``
    (2: left, right, 0 or 1), ``previous_action`` (n_actions: the clipped action of the step
    that led to this state, 0 after a reset), then with ``fitting`` the part ``fitting``
    (:data:`FITTING`: the device's settings, fixed over an episode), then with ``history``
    k > 0 the part ``history``: k blocks, newest first, block j the ``joint_angle_rad``,
    ``joint_velocity_rad_s`` and ``previous_action`` of the observation j + 1 steps back (a
    reset's observation fills every block with its own).
    """
    parts: list[tuple[str, int, float, float]] = [
        ("joint_angle_rad", N_LEG, -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("joint_velocity_rad_s", N_LEG, -velocity_clip_rad_s, velocity_clip_rad_s),
        ("pelvis_height_m", 1, *PELVIS_HEIGHT_BOUNDS_M),
        ("pelvis_velocity_m_s", 2, -PELVIS_SPEED_BOUND_M_S, PELVIS_SPEED_BOUND_M_S),
        ("gait_phase_sin_cos", 2, -1.0, 1.0),
        ("reference_angle_rad", N_MOTOR * (1 + n_lookahead), -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("foot_contact", 2, 0.0, 1.0),
        ("previous_action", n_actions, -1.0, 1.0),
    ]
    return _assemble(parts, fitting, history, HISTORY_PARTS)


def make_sensor_layout(
    n_lookahead: int,
    n_actions: int,
    velocity_clip_rad_s: float,
    fitting: bool = False,
    history: int = 0,
) -> ObservationLayout:
    """The layout of the sensor observation: what the device measures, estimates and is set to.

    Parts, in order: ``encoder_angle_rad`` (4: left hip, knee, right hip, knee),
    ``encoder_velocity_rad_s`` (4), ``thigh_gyro_rad_s`` (2: left, right),
    ``thigh_accel_m_s2`` (4: left anterior, along the thigh, then right's), ``insole_contact``
    (2), ``gait_phase_sin_cos`` (2: the phase the device estimates), ``reference_angle_rad``
    (4 per time: the device's reference at that phase, now and at each look-ahead),
    ``previous_action``, then ``fitting`` and ``history`` as in :func:`make_layout` (its blocks
    remember :data:`SENSOR_HISTORY_PARTS`). No simulator clock, wearer's reference or pelvis.
    """
    parts: list[tuple[str, int, float, float]] = [
        ("encoder_angle_rad", N_MOTOR, -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("encoder_velocity_rad_s", N_MOTOR, -velocity_clip_rad_s, velocity_clip_rad_s),
        ("thigh_gyro_rad_s", 2, -velocity_clip_rad_s, velocity_clip_rad_s),
        ("thigh_accel_m_s2", 4, -ACCEL_BOUND_M_S2, ACCEL_BOUND_M_S2),
        ("insole_contact", 2, 0.0, 1.0),
        ("gait_phase_sin_cos", 2, -1.0, 1.0),
        ("reference_angle_rad", N_MOTOR * (1 + n_lookahead), -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("previous_action", n_actions, -1.0, 1.0),
    ]
    return _assemble(parts, fitting, history, SENSOR_HISTORY_PARTS)


def _assemble(
    parts: list[tuple[str, int, float, float]],
    fitting: bool,
    history: int,
    remembers: tuple[str, ...],
) -> ObservationLayout:
    """The layout of ``parts`` (name, size, low, high), then the fitting and the history."""
    slices: dict[str, slice] = {}
    low: list[float] = []
    high: list[float] = []
    for name, size, lo, hi in parts:
        slices[name] = slice(len(low), len(low) + size)
        low += [lo] * size
        high += [hi] * size
    if fitting:
        slices["fitting"] = slice(len(low), len(low) + N_FITTING)
        low += [lo for _, lo, _ in FITTING]
        high += [hi for _, _, hi in FITTING]
    if history:
        remembered = [slices[name] for name in remembers]
        slices["history"] = slice(
            len(low), len(low) + history * sum(s.stop - s.start for s in remembered)
        )
        for _ in range(history):
            for part in remembered:
                low += low[part]
                high += high[part]
    return ObservationLayout(
        slices=slices,
        low=np.asarray(low, np.float32),
        high=np.asarray(high, np.float32),
        history_parts=remembers,
    )


@compiled
def _write_history(p: Record, values: FloatArray, previous: Float32Array, first: bool) -> None:
    """Fills the history blocks of ``values``: each block one step older than before.

    The newest block takes the remembered parts of ``previous`` (the previous observation),
    each older one the block before it there; ``first`` (a reset): every block those of
    ``values`` itself.
    """
    block = 2 * N_LEG + p.n_actions
    start = p.obs_history
    for k in range(N_LEG):
        angle, velocity = p.obs_angle + k, p.obs_velocity + k
        values[start + k] = values[angle] if first else previous[angle]
        values[start + N_LEG + k] = values[velocity] if first else previous[velocity]
    for i in range(p.n_actions):
        action = p.obs_action + i
        values[start + 2 * N_LEG + i] = values[action] if first else previous[action]
    for j in range(p.n_history - 1, 0, -1):
        at = start + j * block
        for i in range(block):
            values[at + i] = values[start + i] if first else previous[at - block + i]


@compiled
def write_observation(
    p: Record,
    gait: FloatArray,
    clock: FloatArray,
    lookahead: FloatArray,
    low: Float32Array,
    high: Float32Array,
    action: FloatArray,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    xpos: FloatArray,
    contacts: FloatArray,
    previous: Float32Array,
    first: bool,
    obs: Float32Array,
) -> None:
    """Writes the observation at time ``t`` into ``obs`` (float32, clipped into [low, high]).

    With a history part, ``previous``'s blocks move one step back and its remembered parts
    become the newest block (unless ``first``).

    Args:
        p: the episode's record of :data:`exo_rl.envs.records.CONSTANTS` (the model's
            addresses, where each part starts, the action count, the gait period, the
            fitting's values).
        gait: the gait's rows (:func:`exo_rl.envs.reference.gait_coefficients`).
        clock: the wearer's strides (:func:`exo_rl.envs.reference.gait_clock`): the phase
            and the reference are on its gait clock, the reference the wearer's
            (:func:`exo_rl.envs.reference.wearer_reference`).
        lookahead: the look-ahead times of the reference angles, s.
        low: the layout's lower bounds.
        high: its upper bounds.
        action: the previous action (its first ``n_actions`` entries).
        t: time, s since a right heel strike of the reference.
        qpos: MjData's qpos.
        qvel: its qvel.
        xpos: its xpos.
        contacts: the foot contacts (:func:`exo_rl.envs.physics.foot_contacts`).
        previous: the previous observation (read for the history only; not read if
            ``first``).
        first: a reset's observation: every history block is this observation's own.
        obs: receives the observation.
    """
    values = np.zeros(obs.shape[0])
    for k in range(N_LEG):
        values[p.obs_angle + k] = qpos[p.qpos[k]]
        values[p.obs_velocity + k] = qvel[p.dof[k]]
    values[p.obs_pelvis_height] = xpos[p.pelvis_body, 2]
    if p.pelvis_tx_dof >= 0:
        values[p.obs_pelvis_velocity] = qvel[p.pelvis_tx_dof]
    if p.pelvis_tz_dof >= 0:
        values[p.obs_pelvis_velocity + 1] = qvel[p.pelvis_tz_dof]
    now = gait_time(clock, p.period_s, t)
    phase = 2.0 * math.pi * ((now[0] / p.period_s) % 1.0)
    values[p.obs_phase], values[p.obs_phase + 1] = math.sin(phase), math.cos(phase)
    for i in range(lookahead.shape[0] + 1):
        at = now if i == 0 else gait_time(clock, p.period_s, t + lookahead[i - 1])
        for m in range(N_MOTOR):
            k = MOTOR_JOINT[m]
            q_ref = wearer_reference(gait, k, at, p.reference_floor[k], p.floor_width)[0]
            values[p.obs_reference + N_MOTOR * i + m] = q_ref
    values[p.obs_contact], values[p.obs_contact + 1] = contacts[0], contacts[1]
    for i in range(p.n_actions):
        values[p.obs_action + i] = action[i]
    for i in range(p.n_fitting):
        values[p.obs_fitting + i] = p.fitting[i]
    if p.n_history > 0:
        _write_history(p, values, previous, first)
    for i in range(obs.shape[0]):
        obs[i] = min(max(np.float32(values[i]), low[i]), high[i])
