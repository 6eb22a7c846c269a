"""The episode record: the per-step state of one episode that gait analysis needs (plain data).

An :class:`EpisodeRecord` holds, after every policy step, the joint angles and velocities, the
reference, the exoskeleton's and the wearer's torques, the foot contacts, ground reactions and
heel and toe positions, the segments' centre-of-mass heights and the reward terms, as numpy
arrays. It imports no simulator:
:mod:`exo_rl.evaluation.rollout` fills records by running the environment;
:mod:`exo_rl.evaluation.metrics` turns them into numbers and :mod:`exo_rl.evaluation.plots`
into figures.

Units are SI, angles in radians, clinical signs (flexion positive), as in the environment.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.names import FOOT_POINTS, MOTORISED_JOINTS, SEGMENTS, SIDES

FloatArray = NDArray[np.float64]
N_SIDES, N_JOINTS, N_SEGMENTS = len(SIDES), len(names.JOINTS), len(SEGMENTS)
N_FOOT_POINTS = len(FOOT_POINTS)
ANTERIOR, SUPERIOR = 0, 1  # last axis of ground_force_n and foot_point_m
MOTORS_PER_SIDE = len(MOTORISED_JOINTS)  # exo_torque_nm's last axis: (hip, knee)

# Shape of one step's value of each per-step field of EpisodeRecord (terms aside).
STEP_SHAPES: dict[str, tuple[int, ...]] = {
    "time_s": (),
    "gait_time_s": (),
    "phase_estimate": (),
    "q": (N_SIDES, N_JOINTS),
    "qd": (N_SIDES, N_JOINTS),
    "q_ref": (N_SIDES, N_JOINTS),
    "exo_torque_nm": (N_SIDES, MOTORS_PER_SIDE),
    "wearer_torque_nm": (N_SIDES, N_JOINTS),
    "support_torque_nm": (N_SIDES, N_JOINTS),
    "resistance_torque_nm": (N_SIDES, N_JOINTS),
    "contact": (N_SIDES,),
    "ground_force_n": (N_SIDES, 2),
    "foot_point_m": (N_SIDES, N_FOOT_POINTS, 2),
    "com_height_m": (N_SIDES, N_SEGMENTS),
    "reward": (),
}


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode, sampled after every policy step (N steps; the reset state is not kept).

    Per-step arrays, first axis the step; ``[side]`` is ``names.SIDES`` (left, right),
    ``[joint]`` (hip, knee, ankle), ``[motor]`` (hip, knee), ``[segment]`` (thigh, shank, foot),
    ``[point]`` (heel, toe), ``[axis]`` (anterior, superior). Torques are sampled at the step's
    last physics step (the exoskeleton's are constant over a step; the wearer's servos vary
    within it), in clinical signs (flexion positive).

    Attributes:
        time_s: the env's clock after each step, s since a right heel strike of the reference
            (the episode starts at a random phase, so time_s[0] = t_reset + dt_s), shape (N,).
        gait_time_s: the wearer's gait clock then, s (``info["gait_time_s"]``): the
            reference's time as the wearer walks it (its heel strikes at multiples of
            ``period_s``); ``time_s`` itself without stride-to-stride variability, (N,).
        phase_estimate: the right leg's gait phase as the device estimates it from the hip
            angles and the foot contacts (:func:`exo_rl.control.estimated_phase.
            device_estimator`: set to the device's model of the episode's fitting), [0, 1), (N,).
        q: joint angles, rad, shape (N, 2, 3) [step, side, joint].
        qd: joint velocities, rad/s, shape (N, 2, 3).
        q_ref: the reference angles at time_s, rad, shape (N, 2, 3).
        exo_torque_nm: torques the exoskeleton's motors delivered, N·m, shape (N, 2, 2)
            [step, side, motor] (zeros on the legs without motors).
        wearer_torque_nm: torques the wearer's servos (its muscles) delivered, N·m, shape
            (N, 2, 3) [step, side, joint]: tracking of the reference plus the support
            feedforward, within ± ``wearer_capacity_nm``
            (:mod:`exo_rl.envs.wearer_control`).
        support_torque_nm: the support feedforward's part of them, N·m, shape (N, 2, 3):
            strength × the support synergy's torque, as commanded (before the servo's
            limit).
        resistance_torque_nm: the impaired joints' spasticity and contracture torque (the
            reflex motors'), N·m, shape (N, 2, 3) (zeros on a healthy leg).
        contact: 1.0 where a foot touches the floor, else 0.0, shape (N, 2) (all zeros when
            suspended).
        ground_force_n: the floor's force on each foot, N, shape (N, 2, 2) [step, side,
            (anterior, superior)] (zeros when suspended).
        foot_point_m: anterior position and height above the floor of each foot's heel and
            toe (the lowest point of its contact sphere), m, shape (N, 2, 2, 2) [step, side,
            point, axis].
        com_height_m: height of each segment's centre of mass above the floor's plane, m,
            shape (N, 2, 3) [step, side, segment].
        reward: reward of each step, shape (N,).
        terms: the weighted reward terms by name (:data:`exo_rl.config.env.TERM_NAMES`), each
            shape (N,); they add up to ``reward``.
        seed: the reset seed.
        impaired_side: "left" or "right".
        failure: what ended the episode ("", "instability", "collapse", "joint_stop: ...").
        physics_error: the MuJoCo instability behind an "instability" failure, else "".
        terminated: True if the episode ended on a failure.
        truncated: True if it reached the time limit (or ``max_steps``, see
            :func:`exo_rl.evaluation.rollout.record_episode`).
        dt_s: policy step, s.
        design_limit_nm: the motors' design limits (hip, knee), N·m, shape (2,).
        peak_torque_nm: their hardware peaks (hip, knee), N·m, shape (2,).
        wearer_capacity_nm: the most each of the wearer's servos can give (strength × the
            healthy peak), N·m, shape (2, 3) [side, joint].
        period_s: stride time of the reference gait, s.
        toe_off_phase: the reference's toe-off, fraction of the cycle.
        mode: support mode, "suspended", "treadmill" or "overground".
    """

    time_s: FloatArray
    gait_time_s: FloatArray
    phase_estimate: FloatArray
    q: FloatArray
    qd: FloatArray
    q_ref: FloatArray
    exo_torque_nm: FloatArray
    wearer_torque_nm: FloatArray
    support_torque_nm: FloatArray
    resistance_torque_nm: FloatArray
    contact: FloatArray
    ground_force_n: FloatArray
    foot_point_m: FloatArray
    com_height_m: FloatArray
    reward: FloatArray
    terms: Mapping[str, FloatArray] = field(repr=False)
    seed: int | None
    impaired_side: str
    failure: str
    physics_error: str
    terminated: bool
    truncated: bool
    dt_s: float
    design_limit_nm: FloatArray
    peak_torque_nm: FloatArray
    wearer_capacity_nm: FloatArray
    period_s: float
    toe_off_phase: float
    mode: str

    def __post_init__(self) -> None:
        n = self.n_steps
        shapes = {name: (n, *shape) for name, shape in STEP_SHAPES.items()}
        shapes |= {"design_limit_nm": (MOTORS_PER_SIDE,), "peak_torque_nm": (MOTORS_PER_SIDE,)}
        shapes |= {"wearer_capacity_nm": (N_SIDES, N_JOINTS)}
        for name, shape in shapes.items():
            got = np.shape(getattr(self, name))
            if got != shape:
                raise ValueError(f"EpisodeRecord.{name} must have shape {shape}, got {got}")
        for name, values in self.terms.items():
            if np.shape(values) != (n,):
                raise ValueError(f"EpisodeRecord.terms[{name!r}] must have shape {(n,)}")
        if self.impaired_side not in SIDES:
            raise ValueError(f"impaired_side must be one of {SIDES}, got {self.impaired_side!r}")
        if not (self.dt_s > 0.0 and self.period_s > 0.0 and 0.0 < self.toe_off_phase < 1.0):
            raise ValueError(
                "dt_s and period_s must be > 0 and toe_off_phase in (0, 1), got "
                f"{self.dt_s}, {self.period_s}, {self.toe_off_phase}"
            )

    @property
    def n_steps(self) -> int:
        """Number of recorded steps N."""
        return int(np.shape(self.time_s)[0])

    @property
    def start_time_s(self) -> float:
        """The env's clock at the reset, s (time_s[0] - dt_s)."""
        if self.n_steps == 0:
            return float("nan")
        return float(self.time_s[0]) - self.dt_s

    @property
    def interaction_power_w(self) -> FloatArray:
        """Power the exoskeleton's motors give the wearer's joints, τ_exo · q̇, W, (N, 2, 2).

        Positive where the device drives the joint, negative where the joint drives (or the
        device brakes) it.
        """
        return np.asarray(self.exo_torque_nm * self.qd[:, :, :MOTORS_PER_SIDE])

    @property
    def elapsed_s(self) -> FloatArray:
        """Time since the reset of each sample, s, shape (N,)."""
        return np.asarray(self.time_s - self.start_time_s)
