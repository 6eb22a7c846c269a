"""Recording episodes of any policy: the per-step state that gait analysis needs.

A policy is anything with stable-baselines3's ``predict`` (:class:`Predictor`): a trained PPO
model, an analytic baseline, or None for no exoskeleton torque. :func:`record_episode` runs one
episode and keeps, after every step, the joint angles and velocities, the reference, the
exoskeleton's torques, the foot contacts, the segments' centre-of-mass heights and the reward
terms (:class:`EpisodeRecord`); :mod:`exo_rl.evaluation.metrics` turns records into numbers
and :mod:`exo_rl.evaluation.plots` into figures, with no simulator.

Units are SI, angles in radians, clinical signs (flexion positive), as in the environment.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.config.env import TERM_NAMES, EnvConfig, SimConfig
from exo_rl.control.predictor import Predictor
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES

FloatArray = NDArray[np.float64]
N_SIDES, N_JOINTS, N_SEGMENTS = len(SIDES), len(names.JOINTS), len(SEGMENTS)
N_MOTORS = len(MOTORISED_JOINTS)  # exo_torque_nm's last axis: (hip, knee)


@dataclass(frozen=True)
class EpisodeRecord:
    """One episode, sampled after every policy step (N steps; the reset state is not kept).

    Per-step arrays, first axis the step; ``[side]`` is ``names.SIDES`` (left, right),
    ``[joint]`` (hip, knee, ankle), ``[motor]`` (hip, knee), ``[segment]`` (thigh, shank, foot).

    Attributes:
        time_s: the gait clock after each step, s since a right heel strike of the reference
            (the episode starts at a random phase, so time_s[0] = t_reset + dt_s), shape (N,).
        q: joint angles, rad, shape (N, 2, 3) [step, side, joint].
        qd: joint velocities, rad/s, shape (N, 2, 3).
        q_ref: the reference angles at time_s, rad, shape (N, 2, 3).
        exo_torque_nm: torques the exoskeleton's motors delivered, N·m, shape (N, 2, 2)
            [step, side, motor] (zeros on the legs without motors).
        contact: 1.0 where a foot touches the floor, else 0.0, shape (N, 2) (all zeros when
            suspended).
        com_height_m: height of each segment's centre of mass above the floor's plane, m,
            shape (N, 2, 3) [step, side, segment].
        reward: reward of each step, shape (N,).
        terms: the weighted reward terms by name (:data:`exo_rl.envs.rewards.TERM_NAMES`), each
            shape (N,); they add up to ``reward``.
        seed: the reset seed.
        impaired_side: "left" or "right".
        failure: what ended the episode ("", "instability", "collapse", "joint_stop: ...").
        physics_error: the MuJoCo instability behind an "instability" failure, else "".
        terminated: True if the episode ended on a failure.
        truncated: True if it reached the time limit (or ``max_steps``, see
            :func:`record_episode`).
        dt_s: policy step, s.
        design_limit_nm: the motors' design limits (hip, knee), N·m, shape (2,).
        peak_torque_nm: their hardware peaks (hip, knee), N·m, shape (2,).
        period_s: stride time of the reference gait, s.
        toe_off_phase: the reference's toe-off, fraction of the cycle.
        mode: support mode, "suspended", "treadmill" or "overground".
    """

    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    q_ref: FloatArray
    exo_torque_nm: FloatArray
    contact: FloatArray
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
    period_s: float
    toe_off_phase: float
    mode: str

    def __post_init__(self) -> None:
        n = self.n_steps
        shapes = {
            "time_s": (n,),
            "q": (n, N_SIDES, N_JOINTS),
            "qd": (n, N_SIDES, N_JOINTS),
            "q_ref": (n, N_SIDES, N_JOINTS),
            "exo_torque_nm": (n, N_SIDES, N_MOTORS),
            "contact": (n, N_SIDES),
            "com_height_m": (n, N_SIDES, N_SEGMENTS),
            "reward": (n,),
            "design_limit_nm": (N_MOTORS,),
            "peak_torque_nm": (N_MOTORS,),
        }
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
        """The gait clock at the reset, s (time_s[0] - dt_s)."""
        if self.n_steps == 0:
            return float("nan")
        return float(self.time_s[0]) - self.dt_s

    @property
    def elapsed_s(self) -> FloatArray:
        """Time since the reset of each sample, s, shape (N,)."""
        return np.asarray(self.time_s - self.start_time_s)


def _action_of(
    policy: Predictor | None,
    obs: NDArray[np.float32],
    state: Any,
    first: bool,
    idle: NDArray[np.float32],
) -> tuple[NDArray[np.float32], Any]:
    """The policy's deterministic action for one observation, shaped like the action space."""
    if policy is None:
        return idle, None
    action, state = policy.predict(
        obs, state=state, episode_start=np.array([first]), deterministic=True
    )
    return np.asarray(action, dtype=np.float32).reshape(idle.shape), state


class _Buffers:
    """Per-step values of one episode, appended after every recorded step."""

    def __init__(self, env: ExoAssistEnv) -> None:
        self._com_bodies = np.array(
            [[env.model.body(names.body_name(s, seg)).id for seg in SEGMENTS] for s in SIDES]
        )
        self._rows: dict[str, list[Any]] = {name: [] for name in _ROW_SHAPES}
        self._terms: dict[str, list[float]] = {name: [] for name in TERM_NAMES}

    def append(self, env: ExoAssistEnv, reward: float, info: dict[str, Any]) -> None:
        t = float(info["time_s"])
        physics, rows = env.physics, self._rows
        rows["time_s"].append(t)
        rows["q"].append(physics.joint_angles().copy())
        rows["qd"].append(physics.joint_velocities().copy())
        rows["q_ref"].append(env.wearer.reference(t)[0])
        rows["exo_torque_nm"].append(np.reshape(info["exo_torque_nm"], (N_SIDES, N_MOTORS)))
        rows["contact"].append(physics.foot_contacts())
        rows["com_height_m"].append(env.data.xipos[self._com_bodies, 2].copy())
        rows["reward"].append(float(reward))
        for name in TERM_NAMES:
            self._terms[name].append(float(info[f"reward_{name}"]))

    def arrays(self) -> dict[str, Any]:
        """The per-step fields of :class:`EpisodeRecord`."""
        out: dict[str, Any] = {
            name: np.asarray(rows, dtype=np.float64).reshape(-1, *_ROW_SHAPES[name])
            for name, rows in self._rows.items()
        }
        out["terms"] = {name: np.asarray(v, dtype=np.float64) for name, v in self._terms.items()}
        return out


# Shape of one step's value of each per-step field of EpisodeRecord (terms aside).
_ROW_SHAPES: dict[str, tuple[int, ...]] = {
    "time_s": (),
    "q": (N_SIDES, N_JOINTS),
    "qd": (N_SIDES, N_JOINTS),
    "q_ref": (N_SIDES, N_JOINTS),
    "exo_torque_nm": (N_SIDES, N_MOTORS),
    "contact": (N_SIDES,),
    "com_height_m": (N_SIDES, N_SEGMENTS),
    "reward": (),
}


def _episode_constants(env: ExoAssistEnv) -> dict[str, Any]:
    """The per-episode fields of :class:`EpisodeRecord` that come from the env."""
    exo = env.cfg.exo
    return {
        "dt_s": float(env.dt),
        "design_limit_nm": np.array(exo.motor_limits_nm[:2]),  # (hip, knee)
        "peak_torque_nm": np.array(exo.motor_peaks_nm[:2]),
        "period_s": float(env.gait.period_s),
        "toe_off_phase": float(env.gait.toe_off_phase),
        "mode": str(env.physics.index.mode),
    }


def record_episode(
    env: ExoAssistEnv, policy: Predictor | None, seed: int | None, max_steps: int | None = None
) -> EpisodeRecord:
    """Runs one episode of ``policy`` on ``env`` and records the state after every step.

    The policy acts deterministically (``predict(..., deterministic=True)``); recurrent
    policies get their state back and ``episode_start`` True on the first step. A step that
    ends on a MuJoCo instability is not recorded (its state is not physical and its reward is
    0); ``failure`` and ``physics_error`` still say what happened.

    Args:
        env: the environment (reset here with ``seed``).
        policy: anything with SB3's ``predict``; None applies no exoskeleton torque.
        seed: reset seed (None: the env's generator continues).
        max_steps: stop after this many steps (``truncated`` is then True) even before the
            env's time limit; None: run until the env ends the episode.

    Returns:
        The episode's record.

    Raises:
        ValueError: if ``max_steps`` is not positive.
    """
    if max_steps is not None and max_steps < 1:
        raise ValueError(f"max_steps must be >= 1 or None, got {max_steps}")
    obs, reset_info = env.reset(seed=seed)
    idle = np.zeros(tuple(env.action_space.shape or ()), np.float32)
    buffers = _Buffers(env)
    failure, physics_error, terminated, truncated = "", "", False, False
    state: Any = None
    steps = 0
    while not (terminated or truncated):
        action, state = _action_of(policy, obs, state, steps == 0, idle)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        failure, physics_error = str(info["failure"]), str(info["physics_error"])
        if physics_error:
            break
        buffers.append(env, reward, info)
        if max_steps is not None and steps >= max_steps:
            truncated = not terminated
            break
    return EpisodeRecord(
        **buffers.arrays(),
        seed=seed,
        impaired_side=str(reset_info["impaired_side"]),
        failure=failure,
        physics_error=physics_error,
        terminated=bool(terminated),
        truncated=bool(truncated),
        **_episode_constants(env),
    )


def record_episodes(
    env_config: EnvConfig | None,
    policy: Predictor | None,
    seeds: Iterable[int],
    episode_duration_s: float | None = None,
) -> list[EpisodeRecord]:
    """Records one episode per seed on one environment built from ``env_config``.

    Args:
        env_config: the environment's config (None: the default :class:`EnvConfig`).
        policy: anything with SB3's ``predict``; None applies no exoskeleton torque.
        seeds: one reset seed per episode.
        episode_duration_s: overrides ``sim.episode_duration_s`` (the time limit), s; None
            keeps the config's.

    Returns:
        The records, in the order of ``seeds``.
    """
    cfg = env_config or EnvConfig()
    if episode_duration_s is not None:
        # A new SimConfig is validated (the time limit must be a whole number of steps).
        sim = SimConfig(**{**cfg.sim.model_dump(), "episode_duration_s": episode_duration_s})
        cfg = cfg.model_copy(update={"sim": sim})
    env = ExoAssistEnv(cfg)
    try:
        return [record_episode(env, policy, seed) for seed in seeds]
    finally:
        env.close()
