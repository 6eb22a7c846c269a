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
import operator
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from exo_rl.config import EnvConfig
from exo_rl.envs.physics import Physics, clip
from exo_rl.gait.reference import GaitTable
from exo_rl.impairment import sample_impairment
from exo_rl.model_parts import reference_gait
from exo_rl.names import JOINTS, MOTORISED_JOINTS, SIDE_CAMERA, SIDES
from exo_rl.observations import make_layout
from exo_rl.rewards import TERM_NAMES, RewardFastPath
from exo_rl.wearer import Wearer

RENDER_WIDTH, RENDER_HEIGHT = 640, 480  # pixels of rendered frames
FloatArray = NDArray[np.float64]
RENDER_FPS = 30  # frames per second of "human" rendering and videos
ACTION_BOUND = 1.0  # actions are normalised to [-1, 1]
# info keys of the weighted terms, then of the raw ones.
_TERM_KEYS = tuple(f"reward_{name}" for name in TERM_NAMES) + tuple(
    f"raw_{name}" for name in TERM_NAMES
)
# Positions in the flat side-major rows of the step (see Physics and GaitTable.sample): the
# hip and knee angles among [left hip, knee, ankle, right ...], then angles and velocities.
_N_LEG = len(SIDES) * len(JOINTS)
_HIP_KNEE = tuple(
    len(JOINTS) * s + JOINTS.index(j) for s in range(len(SIDES)) for j in MOTORISED_JOINTS
)
_ANGLES_AND_RATES = tuple(range(2 * _N_LEG))
_hip_knee_of = operator.itemgetter(*_HIP_KNEE)


class ExoAssistEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], EzPickle):
    """Gymnasium environment ``exo_rl/ExoAssist-v0`` (see the module docstring).

    The step works on flat lists of floats (see :class:`exo_rl.envs.physics.Physics`): its
    vectors have 2 to 16 entries, for which a numpy call costs more than the arithmetic.
    """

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
        self._table = GaitTable(self.gait)
        # A nominal draw sizes the spaces; reset() draws each episode's impairment.
        self.physics = Physics(
            self.cfg, self.gait, sample_impairment(self.cfg.impairment, np.random.default_rng(0))
        )
        n_legs = len(SIDES) if self.cfg.exo.actuated == "both" else 1
        n_act = n_legs * len(MOTORISED_JOINTS)
        self.action_space = gym.spaces.Box(-ACTION_BOUND, ACTION_BOUND, (n_act,), np.float32)
        self._action_shape = (n_act,)
        velocity_clip = math.radians(self.cfg.observation.velocity_clip_deg_s)
        self.layout = make_layout(len(self.cfg.observation.lookahead_s), n_act, velocity_clip)
        self.observation_space = gym.spaces.Box(self.layout.low, self.layout.high, dtype=np.float32)
        self.observation_structure = dict(self.layout.slices)
        exo = self.cfg.exo
        self._peak = np.array([[exo.hip_peak_torque_nm, exo.knee_peak_torque_nm]] * 2)
        self._limit = np.array([[exo.hip_design_limit_nm, exo.knee_design_limit_nm]] * 2)
        self._max_delta = (
            None
            if exo.torque_rate_limit_nm_per_s is None
            else (exo.torque_rate_limit_nm_per_s * self.cfg.sim.control_dt_s / self._peak)
            .ravel()
            .tolist()
        )
        self._lookahead = tuple(float(t) for t in self.cfg.observation.lookahead_s)
        self._dt = self.cfg.sim.control_dt_s
        self._frame_skip = self.cfg.sim.frame_skip
        self._max_steps = self.cfg.sim.max_episode_steps
        self._start_episode()
        self._renderer: Any = None

    @property
    def dt(self) -> float:
        """Policy step, s."""
        return self._dt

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
        self.wearer = Wearer(
            self.gait, p.impairment, p.index.servo_lead_s, p.servo_kp, table=self._table
        )
        sides = (0, 1) if self.cfg.exo.actuated == "both" else (SIDES.index(p.impairment.side),)
        n_motors = len(MOTORISED_JOINTS)
        # Position of each action entry among the motors [left hip, knee, right hip, knee].
        self._motor_of_action = [n_motors * s + j for s in sides for j in range(n_motors)]
        self._exo_cmd = [0.0] * (len(SIDES) * n_motors)
        self._prev_action = [0.0] * len(self._motor_of_action)
        weights = np.ones((2, 2))
        weights[SIDES.index(p.impairment.side)] = self.cfg.reward.impaired_leg_weight
        self._reward_terms = RewardFastPath(
            joint_weights=weights.ravel(),
            tracking_sigma_rad=self.cfg.reward.tracking_sigma_rad,
            design_limit_nm=self._limit[list(sides)].ravel(),
            peak_torque_nm=self._peak[list(sides)].ravel(),
            weights=self.cfg.reward.weights,
        )
        tol = self.cfg.termination.joint_stop_tolerance_rad
        lo, hi = p.joint_range
        self._stop_bounds = list(
            zip((lo - tol).ravel().tolist(), (hi + tol).ravel().tolist(), strict=True)
        )
        self._collapse_height_m = (
            None
            if p.index.mode == "suspended"
            else self.cfg.termination.collapse_height_fraction * p.index.standing_hip_height_m
        )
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
        q, qd = self.physics.leg_state()
        return self._observation(q, qd, self._reference_angles()), self._info_at_reset()

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Applies the exoskeleton torques for one policy step (see the module docstring)."""
        a = self._checked_action(action)
        p = self.physics
        ref = self._table.sample((self._t + self._dt / 2,), _ANGLES_AND_RATES)
        q, qd = p.leg_state()
        support = p.support_torque_values(p.contact_flags())
        servo, reflex = self.wearer.controls(ref[:_N_LEG], ref[_N_LEG:], q, qd, support)
        p.set_controls(self._slew_exo(a), servo, reflex)
        error = p.step(self._frame_skip)
        self._t += self._dt
        self._steps += 1
        if error:
            return self._failed_step(error)
        q, qd = p.leg_state()
        q_ref = self._reference_angles()
        obs = self._observation(q, qd, q_ref)
        reward, info = self._reward(a, q, q_ref[: len(_HIP_KNEE)])
        failure = self._failure(q)
        self._prev_action = a
        info.update(
            physics_error="", failure=failure, time_s=self._t, impaired_side=p.impairment.side
        )
        if self.render_mode == "human":
            self.render()
        truncated = not failure and self._steps >= self._max_steps
        return obs, reward, bool(failure), truncated, info

    def _checked_action(self, action: NDArray[np.float32]) -> list[float]:
        """The action as floats clipped into [-1, 1]; ValueError on a wrong shape or a NaN."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self._action_shape:
            raise ValueError(f"action must have shape {self._action_shape}, got {a.shape}")
        values = a.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action must be finite, got {values}")
        return [clip(v, -ACTION_BOUND, ACTION_BOUND) for v in values]

    def _slew_exo(self, action: list[float]) -> list[float]:
        """The exo command after one step towards the action (rate-limited if configured)."""
        target = [0.0] * len(self._exo_cmd)
        for k, motor in enumerate(self._motor_of_action):
            target[motor] = action[k]
        delta = list(map(operator.sub, target, self._exo_cmd))
        if self._max_delta is not None:
            delta = [clip(d, -m, m) for d, m in zip(delta, self._max_delta, strict=True)]
        self._exo_cmd = list(map(operator.add, self._exo_cmd, delta))
        return self._exo_cmd

    def _reference_angles(self) -> list[float]:
        """Reference hip and knee angles now, then at each look-ahead time, rad (4 per time)."""
        t = self._t
        return self._table.sample((t, *[t + ahead for ahead in self._lookahead]), _HIP_KNEE)

    def _observation(
        self, q: Sequence[float], qd: Sequence[float], q_ref: list[float]
    ) -> NDArray[np.float32]:
        """The observation of the current state.

        Args:
            q: leg joint angles, rad, flat side-major (:meth:`Physics.leg_state`).
            qd: their velocities, rad/s.
            q_ref: the reference hip and knee angles now and ahead (:meth:`_reference_angles`).
        """
        p = self.physics
        phase = 2.0 * math.pi * self._table.phase(self._t)
        obs = self.layout.pack(
            {
                "joint_angle_rad": q,
                "joint_velocity_rad_s": qd,
                "pelvis_height_m": (p.pelvis_height(),),
                "pelvis_velocity_m_s": p.pelvis_velocity_values(),
                "gait_phase_sin_cos": (math.sin(phase), math.cos(phase)),
                "reference_angle_rad": q_ref,
                "foot_contact": p.contact_flags(),
                "previous_action": self._prev_action,
            }
        )
        self._last_obs = obs
        return obs

    def _reward(
        self, action: list[float], q: Sequence[float], q_ref: list[float]
    ) -> tuple[float, dict[str, Any]]:
        """The reward and its info entries.

        Args:
            action: the clipped action of this step.
            q: leg joint angles, rad, flat side-major (:meth:`Physics.leg_state`).
            q_ref: the reference hip and knee angles now, rad (4).
        """
        torque = self.physics.exo_torques().ravel()
        motor_torque = torque.tolist()
        total, raw, weighted = self._reward_terms(
            _hip_knee_of(q),
            q_ref,
            [motor_torque[k] for k in self._motor_of_action],
            action,
            self._prev_action,
        )
        info: dict[str, Any] = dict(zip(_TERM_KEYS, weighted + raw, strict=True))
        info["exo_torque_nm"] = torque
        return total, info

    def _failure(self, q: Sequence[float]) -> str:
        """What failed (a joint beyond its stop, a collapse), or an empty string."""
        for k, (lo, hi) in enumerate(self._stop_bounds):
            if q[k] < lo or q[k] > hi:
                side, joint = divmod(k, len(JOINTS))
                return f"joint_stop: {SIDES[side]} {JOINTS[joint]}"
        if self._collapse_height_m is not None:
            if self.physics.pelvis_height() < self._collapse_height_m:
                return "collapse"
        return ""

    def _failed_step(
        self, error: str
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Ends the episode on an instability with the last finite observation and no reward."""
        info: dict[str, Any] = dict.fromkeys(_TERM_KEYS, 0.0)
        info.update(
            exo_torque_nm=np.zeros(len(self._exo_cmd)),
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
