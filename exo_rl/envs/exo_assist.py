"""The assist environment: an exoskeleton policy helps a wearer with one impaired leg walk.

Description:
    A sagittal-plane wearer with a hip-and-knee exoskeleton walks (treadmill by default,
    suspended or overground by config). The wearer's own servos track the reference gait;
    one leg is impaired (weak, optionally spastic or range-limited) and fails to follow it
    without help. The policy commands the exoskeleton's hip and knee motors.

Action Space:
    ``Box(-1, 1, (k,), float32)``: normalised exoskeleton torques, scaled by each motor's
    hardware peak; k = 4 (left hip, left knee, right hip, right knee) with motors on both legs,
    k = 2 (hip, knee of the impaired leg) otherwise. Out-of-range actions are clipped; a
    wrong shape or a non-finite value raises ``ValueError``.

Observation Space:
    ``Box(low, high, float32)``; the layout is :attr:`ExoAssistEnv.observation_structure`
    (named slices, see :func:`exo_rl.observations.make_layout`).

Rewards:
    Σ weight · term over :mod:`exo_rl.rewards` (tracking_exp, design_limit_l2, effort_l2,
    action_rate_l2); ``info["reward_<term>"]`` are the weighted terms (they add up to the
    reward exactly) and ``info["raw_<term>"]`` the raw ones.

Starting State:
    Both legs at the reference at a gait phase drawn uniformly from the env's generator
    (``options={"phase": x}`` fixes it), the pelvis at the height that puts the lower foot on
    the floor, the impairment drawn for the episode.

Episode End:
    Terminated on physical failure only: a MuJoCo instability (``info["physics_error"]``
    names it; no NaN reaches the learner), a joint driven beyond its mechanical stop by more
    than ``termination.joint_stop_tolerance_deg``, a collapse of the pelvis (treadmill,
    overground). Truncated by the time limit ``sim.episode_duration_s``, which the env applies
    itself (its config sets it; no ``max_episode_steps`` needed at ``make``).

Arguments:
    ``config``: :class:`exo_rl.config.EnvConfig`; ``render_mode``: None, "human" or
    "rgb_array".

Version History:
    v0: first version.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from exo_rl.config import EnvConfig
from exo_rl.envs.physics import Physics
from exo_rl.impairment import sample_impairment
from exo_rl.model_parts import reference_gait
from exo_rl.names import JOINTS, SIDE_CAMERA, SIDES
from exo_rl.observations import make_layout
from exo_rl.rewards import TERM_NAMES, RewardInputs, combine, compute_terms
from exo_rl.wearer import Wearer

RENDER_WIDTH, RENDER_HEIGHT = 640, 480  # pixels of rendered frames
FloatArray = NDArray[np.float64]
RENDER_FPS = 30  # frames per second of "human" rendering and videos
_HIP_KNEE = slice(0, 2)


class ExoAssistEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], EzPickle):
    """Gymnasium environment ``exo_rl/ExoAssist-v0`` (see the module docstring)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}  # noqa: RUF012

    def __init__(self, config: EnvConfig | None = None, render_mode: str | None = None) -> None:
        """Builds the model for ``config`` (default :class:`EnvConfig`)."""
        EzPickle.__init__(self, config, render_mode)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None, 'human' or 'rgb_array', not {render_mode!r}"
            )
        self.cfg = config or EnvConfig()
        self.render_mode = render_mode
        self.gait = reference_gait(self.cfg)
        # A nominal draw sizes the spaces; reset() draws each episode's impairment.
        self.physics = Physics(
            self.cfg, self.gait, sample_impairment(self.cfg.impairment, np.random.default_rng(0))
        )
        n_act = 4 if self.cfg.exo.actuated == "both" else 2
        self.action_space = gym.spaces.Box(-1.0, 1.0, (n_act,), np.float32)
        clip = math.radians(self.cfg.observation.velocity_clip_deg_s)
        self.layout = make_layout(len(self.cfg.observation.lookahead_s), n_act, clip)
        self.observation_space = gym.spaces.Box(self.layout.low, self.layout.high, dtype=np.float32)
        self.observation_structure = dict(self.layout.slices)
        exo = self.cfg.exo
        self._peak = np.array([[exo.hip_peak_torque_nm, exo.knee_peak_torque_nm]] * 2)
        self._limit = np.array([[exo.hip_design_limit_nm, exo.knee_design_limit_nm]] * 2)
        self._max_delta = (
            np.inf
            if exo.torque_rate_limit_nm_per_s is None
            else exo.torque_rate_limit_nm_per_s * self.cfg.sim.control_dt_s / self._peak
        )
        self._lookahead = np.asarray(self.cfg.observation.lookahead_s)
        self._start_episode()
        self._renderer: Any = None

    @property
    def dt(self) -> float:
        """Policy step, s."""
        return self.cfg.sim.control_dt_s

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model of the current episode."""
        return self.physics.model

    @property
    def data(self) -> mujoco.MjData:
        """Its data."""
        return self.physics.data

    def _start_episode(self) -> None:
        """Per-episode state from the current physics' impairment."""
        p = self.physics
        self.wearer = Wearer(self.gait, p.impairment, p.index.servo_lead_s, p.servo_kp)
        sides = (0, 1) if self.cfg.exo.actuated == "both" else (SIDES.index(p.impairment.side),)
        self._sides = np.array(sides)
        self._exo_cmd = np.zeros((2, 2))
        self._prev_action = np.zeros(2 * len(sides))
        weights = np.ones((2, 2))
        weights[SIDES.index(p.impairment.side)] = self.cfg.reward.impaired_leg_weight
        self._joint_weights = weights.ravel()
        self._t = 0.0
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Draws the episode's impairment and starting phase; puts the wearer on the reference."""
        super().reset(seed=seed)
        impairment = sample_impairment(self.cfg.impairment, self.np_random)
        if impairment != self.physics.impairment:
            self.physics = Physics(self.cfg, self.gait, impairment)
            self._close_renderer()
        self._start_episode()
        phase = (options or {}).get("phase")
        phase = float(self.np_random.uniform()) if phase is None else float(phase)
        self._t = phase * self.gait.period_s
        self.physics.reset(self._t)
        return self._observation(), self._info_at_reset()

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Applies the exoskeleton torques for one policy step (see the module docstring)."""
        a = self._checked_action(action)
        p = self.physics
        q, qd = p.joint_angles(), p.joint_velocities()
        support = p.support_torques(p.foot_contacts())
        command = self.wearer.command(self._t + self.dt / 2, q, qd, support)
        target = np.zeros((2, 2))
        target[self._sides] = a.reshape(len(self._sides), 2)
        self._exo_cmd = self._exo_cmd + np.clip(
            target - self._exo_cmd, -self._max_delta, self._max_delta
        )
        p.set_controls(self._exo_cmd, command.servo_target, command.reflex_torque_nm)
        error = p.step(self.cfg.sim.frame_skip)
        self._t += self.dt
        self._steps += 1
        if error:
            return self._failed_step(error)
        obs = self._observation()
        reward, info = self._reward(a)
        failure = self._failure()
        self._prev_action = a
        info.update(
            physics_error="", failure=failure, time_s=self._t, impaired_side=p.impairment.side
        )
        if self.render_mode == "human":
            self.render()
        truncated = not failure and self._steps >= self.cfg.sim.max_episode_steps
        return obs, reward, bool(failure), truncated, info

    def _checked_action(self, action: NDArray[np.float32]) -> FloatArray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        return np.clip(a, -1.0, 1.0)

    def _reference_parts(self) -> FloatArray:
        times = (self._t, *(self._t + self._lookahead))
        return np.concatenate([self.wearer.table.at(t)[0][:, _HIP_KNEE].ravel() for t in times])

    def _observation(self) -> NDArray[np.float32]:
        p = self.physics
        phase = 2.0 * math.pi * float(self.gait.phase(self._t))
        obs = self.layout.build(
            {
                "joint_angle_rad": p.joint_angles().ravel(),
                "joint_velocity_rad_s": p.joint_velocities().ravel(),
                "pelvis_height_m": np.array([p.pelvis_height()]),
                "pelvis_velocity_m_s": p.pelvis_velocity(),
                "gait_phase_sin_cos": np.array([math.sin(phase), math.cos(phase)]),
                "reference_angle_rad": self._reference_parts(),
                "foot_contact": p.foot_contacts(),
                "previous_action": self._prev_action,
            }
        )
        self._last_obs = obs
        return obs

    def _reward(self, action: FloatArray) -> tuple[float, dict[str, Any]]:
        p = self.physics
        torque = p.exo_torques()
        inputs = RewardInputs(
            q=p.joint_angles()[:, _HIP_KNEE].ravel(),
            q_ref=self.wearer.table.at(self._t)[0][:, _HIP_KNEE].ravel(),
            joint_weights=self._joint_weights,
            tracking_sigma_rad=self.cfg.reward.tracking_sigma_rad,
            exo_torque_nm=torque[self._sides].ravel(),
            design_limit_nm=self._limit[self._sides].ravel(),
            peak_torque_nm=self._peak[self._sides].ravel(),
            action=action,
            previous_action=self._prev_action,
        )
        raw = compute_terms(inputs)
        total, weighted = combine(raw, self.cfg.reward.weights)
        info: dict[str, Any] = {f"reward_{k}": v for k, v in weighted.items()}
        info.update({f"raw_{k}": v for k, v in raw.items()})
        info["exo_torque_nm"] = torque.ravel().copy()
        return total, info

    def _failure(self) -> str:
        """What failed (a joint beyond its stop, a collapse), or an empty string."""
        p = self.physics
        q = p.joint_angles()
        tol = self.cfg.termination.joint_stop_tolerance_rad
        lo, hi = p.joint_range
        beyond = (q < lo - tol) | (q > hi + tol)
        if beyond.any():
            side, joint = np.argwhere(beyond)[0]
            return f"joint_stop: {SIDES[side]} {JOINTS[joint]}"
        if p.index.mode != "suspended":
            floor = self.cfg.termination.collapse_height_fraction * p.index.standing_hip_height_m
            if p.pelvis_height() < floor:
                return "collapse"
        return ""

    def _failed_step(
        self, error: str
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Ends the episode on an instability with the last finite observation and no reward."""
        info: dict[str, Any] = {f"reward_{k}": 0.0 for k in TERM_NAMES}
        info.update({f"raw_{k}": 0.0 for k in TERM_NAMES})
        info.update(
            exo_torque_nm=np.zeros(4),
            physics_error=error,
            failure="instability",
            time_s=self._t,
            impaired_side=self.physics.impairment.side,
        )
        return self._last_obs.copy(), 0.0, True, False, info

    def _info_at_reset(self) -> dict[str, Any]:
        return {"impaired_side": self.physics.impairment.side, "time_s": self._t}

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame ("rgb_array") or a window update ("human")."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        if self._renderer is None:
            self._renderer = MujocoRenderer(
                self.model,
                self.data,
                camera_name=SIDE_CAMERA,
                width=RENDER_WIDTH,
                height=RENDER_HEIGHT,
            )
        frame = self._renderer.render(self.render_mode)
        return None if frame is None else np.asarray(frame)

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def close(self) -> None:
        """Releases the renderer."""
        self._close_renderer()
