"""Rollouts: running any policy in the environment and recording its episodes.

A policy is anything with stable-baselines3's ``predict`` (:class:`Predictor`): a trained PPO
agent, an analytic baseline, or None for no exoskeleton torque. :func:`record_episode` runs one
episode and fills an :class:`~exo_rl.evaluation.record.EpisodeRecord` after every step;
:func:`record_episodes` runs one episode per seed on an environment built from a config.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.config.env import EnvConfig, SimConfig
from exo_rl.config.reward import TERM_NAMES
from exo_rl.control.estimated_phase import device_estimator
from exo_rl.control.predictor import Predictor
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.physics import Physics
from exo_rl.evaluation.record import (
    MOTORS_PER_SIDE,
    N_JOINTS,
    N_SIDES,
    STEP_SHAPES,
    EpisodeRecord,
    FloatArray,
)
from exo_rl.names import SEGMENTS, SIDES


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


class _StepMeans:
    """Means over a control step's physics steps of what varies within one (the env's hook).

    The wearer's servos and the contacts change at every physics step: a sample at the
    step's end aliases them (the stance's mean vertical ground reaction came out 3.7 % below
    the weight the floor carries, the mean over physics steps matches it to 1e-5).
    """

    def __init__(self, physics: Physics) -> None:
        self._physics = physics
        self._sums = [np.zeros((N_SIDES, N_JOINTS)), np.zeros((N_SIDES, N_JOINTS))]
        self._sums.append(np.zeros((N_SIDES, 2)))
        self._n = 0

    def __call__(self) -> None:
        servo, resistance = self._physics.wearer_torques()
        values = (servo, resistance, self._physics.ground_forces())
        for total, value in zip(self._sums, values, strict=True):
            total += value
        self._n += 1

    def take(self) -> list[FloatArray]:
        """The means since the last take (servo, resistance torques, ground forces)."""
        if self._n == 0:
            raise RuntimeError("no physics step since the last sample: is the hook set?")
        means = [total / self._n for total in self._sums]
        for total in self._sums:
            total[:] = 0.0
        self._n = 0
        return means


class _Buffers:
    """Per-step values of one episode, appended after every recorded step."""

    def __init__(self, env: ExoAssistEnv, first_obs: NDArray[np.floating[Any]]) -> None:
        self.step_means = _StepMeans(env.physics)
        self._com_bodies = np.array(
            [[env.model.body(names.body_name(s, seg)).id for seg in SEGMENTS] for s in SIDES]
        )
        self._rows: dict[str, list[Any]] = {name: [] for name in STEP_SHAPES}
        self._terms: dict[str, list[float]] = {name: [] for name in TERM_NAMES}
        # the device's estimate: the sensor observation's own, else one run on the true angles
        # and contacts (an ideal device's sensors)
        self._phase = (
            None if env.device else device_estimator(env.cfg, env.layout, first_obs, env.dt)
        )

    def append(self, env: ExoAssistEnv, reward: float, info: dict[str, Any]) -> None:
        t = float(info["time_s"])
        physics, rows = env.physics, self._rows
        rows["time_s"].append(t)
        rows["gait_time_s"].append(float(info["gait_time_s"]))
        q, contact = physics.joint_angles().copy(), physics.foot_contacts()
        if self._phase is None:
            assert env.device is not None
            rows["phase_estimate"].append(env.device.phase)
        else:
            rows["phase_estimate"].append(self._phase.update(q[:, 0], contact))
        rows["q"].append(q)
        rows["qd"].append(physics.joint_velocities().copy())
        rows["q_ref"].append(env.wearer_controller.reference(t)[0])
        rows["exo_torque_nm"].append(np.reshape(info["exo_torque_nm"], (N_SIDES, MOTORS_PER_SIDE)))
        servo, resistance, ground = self.step_means.take()
        rows["wearer_torque_nm"].append(servo)
        rows["support_torque_nm"].append(env.support_torque_nm())
        rows["resistance_torque_nm"].append(resistance)
        rows["contact"].append(contact)
        rows["ground_force_n"].append(ground)
        rows["foot_point_m"].append(physics.foot_points())
        rows["com_height_m"].append(env.data.xipos[self._com_bodies, 2].copy())
        rows["reward"].append(float(reward))
        for name in TERM_NAMES:
            self._terms[name].append(float(info[f"reward_{name}"]))

    def arrays(self) -> dict[str, Any]:
        """The per-step fields of :class:`EpisodeRecord`."""
        out: dict[str, Any] = {
            name: np.asarray(rows, dtype=np.float64).reshape(-1, *STEP_SHAPES[name])
            for name, rows in self._rows.items()
        }
        out["terms"] = {name: np.asarray(v, dtype=np.float64) for name, v in self._terms.items()}
        return out


def _episode_constants(env: ExoAssistEnv) -> dict[str, Any]:
    """The per-episode fields of :class:`EpisodeRecord` that come from the env."""
    exo = env.cfg.exo
    return {
        "dt_s": float(env.dt),
        "design_limit_nm": np.array(exo.motor_limits_nm[:2]),  # (hip, knee)
        "peak_torque_nm": np.array(exo.motor_peaks_nm[:2]),
        "wearer_capacity_nm": env.physics.wearer_capacity_nm.copy(),
        "period_s": float(env.gait.period_s),
        "toe_off_phase": float(env.gait.toe_off_phase),
        "mode": str(env.physics.index.mode),
    }


def record_episode(
    env: ExoAssistEnv, policy: Predictor | None, seed: int | None, max_steps: int | None = None
) -> EpisodeRecord:
    """Runs one episode of ``policy`` on ``env`` and records the state after every step.

    The policy acts deterministically (``predict(..., deterministic=True)``); recurrent
    policies get their state back and ``episode_start`` True on the first step; a policy
    with a ``begin_episode(env)`` method (a privileged baseline,
    :mod:`exo_rl.control.impedance`) gets the env after each reset. A step that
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
    begin_episode = getattr(policy, "begin_episode", None)
    if begin_episode is not None:  # a privileged controller, told the episode's wearer
        begin_episode(env)
    idle = np.zeros(tuple(env.action_space.shape or ()), np.float32)
    buffers = _Buffers(env, obs)
    failure, physics_error, terminated, truncated = "", "", False, False
    state: Any = None
    steps = 0
    env.physics_step_hook = buffers.step_means
    try:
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
    finally:
        env.physics_step_hook = None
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
