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
    wrong shape or a non-finite value raises ``ValueError``. With ``base_torque`` (a residual
    policy's base, :class:`exo_rl.envs.feedforward.PhaseTorque`) the action is a residual: the
    env adds the base's action at the gait phase of the last observation, in float32, and
    clips the sum to [-1, 1]; the sum is the action the observation's ``previous_action``
    and the reward's action rate see (after an ``exo.command_noise``, added to the action).

Observation Space:
    ``Box(low, high, float32)``, laid out in :attr:`ExoAssistEnv.observation_structure`: the
    simulator's state, clock and the wearer's reference (:func:`~exo_rl.envs.observations.
    make_layout`), or with ``observation.mode: sensors`` the device's (:mod:`.sensor_observation`).

Rewards:
    Σ weight · term over :data:`exo_rl.envs.rewards.TERMS`; ``info["reward_<term>"]`` are the
    weighted terms (they add up to the reward exactly), ``info["raw_<term>"]`` the raw ones.

Info:
    Every step returns a new ``info`` dict, its arrays new too (the observation as well), so a
    vector env may hand them on without copying them.

Starting State:
    The episode's wearer (one the exoskeleton fits), support and stride time drawn from the
    config's ranges and choices (:func:`exo_rl.body.exo.draw_fitted_env`; the result is
    :attr:`ExoAssistEnv.episode_config`), then its impairment, a gait phase (uniform;
    ``options={"phase": x}``, x in [0, 1), fixes it), the wearer's strides (``stride_time_cv``,
    ``amplitude_cv``; the first one nominal) and last its actuator
    (:func:`exo_rl.config.draw.draw_actuator`). Both legs start at the reference, the pelvis
    at the height that puts the lower foot on the floor. A new wearer gets its own compiled
    model, kept for its next episodes (:class:`exo_rl.envs.wearers.WearerModels`).

Episode End:
    Terminated on physical failure only: an instability of the simulation (no NaN reaches the
    learner), a joint driven beyond its mechanical stop by more than
    ``termination.joint_stop_tolerance_deg`` (``info["failure"]`` is "joint_stop: <side>
    <joint>"), a collapse of the pelvis (treadmill, overground; "collapse"). Truncated by the
    time limit ``sim.episode_duration_s``, which the env applies itself (its config sets it; no
    ``max_episode_steps`` needed at ``make``).

    An instability ends the step with ``info["failure"] == "instability"``, no reward, the last
    finite observation, and ``info["physics_error"]`` naming it (else ""): a MuJoCo warning
    (``"mjWARN_BADQACC"``, ``"mjWARN_BADQVEL"``, ``"mjWARN_BADQPOS"``, ``"mjWARN_CONTACTFULL"``,
    ``"mjWARN_CNSTRFULL"``), ``"non-finite state"``, or ``"unstable_timestep"``: the physics step
    cannot hold the model's stiffest modes (``sim.timestep_s`` too long for ``sim.integrator``;
    MuJoCo does not warn, the state grows step after step), so every episode ends at its first
    step. ``env.physics.stability`` (:class:`exo_rl.sim.stability.StabilityAssessment`) says
    why, ``env.physics.stability.message`` in one line; the env warns once when it is built.

Rendering:
    "rgb_array" renders offscreen (EGL without a display, :mod:`exo_rl`); a backend that cannot
    start raises ``RuntimeError`` saying what to set.

Arguments:
    ``config``: :class:`exo_rl.config.env.EnvConfig`; ``render_mode``: None, "human" or
    "rgb_array"; ``base_torque``: None, the :class:`~exo_rl.envs.feedforward.PhaseTorque`
    the action adds to (a residual's base), or a function of the episode's config giving it.

Version History:
    v3: the design limits as full command; v2: the belt at the single-support speed; v1: the
    overground wearer (:data:`exo_rl.config.versions.VERSION_DEFAULTS`); v0: the first.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.utils import EzPickle
from numpy.typing import NDArray
from pydantic import ValidationError

from exo_rl.body.exo import draw_fitted_env
from exo_rl.body.impairment import ImpairmentSample, sample_impairment
from exo_rl.config.draw import centre_env, draw_actuator
from exo_rl.config.env import EnvConfig
from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs import kernels, records
from exo_rl.envs.actuation import ACTION_BOUND, CommandLatency, CommandNoise, advance
from exo_rl.envs.episode import episode_clock, fill_constants, reference_floors
from exo_rl.envs.observations import layout_for, simulator_layout
from exo_rl.envs.rendering import SideRenderer
from exo_rl.envs.sensor_observation import SensorObservation
from exo_rl.envs.wearer_control import WearerController
from exo_rl.envs.wearers import BaseTorque, WearerModels
from exo_rl.names import N_MOTOR

FloatArray = NDArray[np.float64]
RENDER_FPS = 30  # frames per second of "human" rendering and videos
# info keys of the weighted terms, then of the raw ones (kernels.observe's terms layout).
_TERM_KEYS = tuple(f"reward_{name}" for name in TERM_NAMES) + tuple(
    f"raw_{name}" for name in TERM_NAMES
)
# Every key of a step's info, in the order step() fills them.
_INFO_KEYS = (
    *_TERM_KEYS,
    *("exo_torque_nm", "physics_error", "failure", "time_s", "gait_time_s", "impaired_side"),
)
_ACTION_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
_PHYSICS_ERRORS = (kernels.WARNING, kernels.NON_FINITE)  # statuses that end with "instability"
UNSTABLE_TIMESTEP = "unstable_timestep"  # info["physics_error"] of a step too long for the model
# Views into MjData, rebound after unpickling (pickled, they would be detached copies).
_DATA_VIEWS = ("_model_and_data", "_control_data", "_observe_data", "_reset_data")


class ExoAssistEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], EzPickle):
    """Gymnasium environment ``exo_rl/ExoAssist-v<N>`` (see the module docstring).

    The arithmetic of a step (wearer, observation, reward, failure) runs compiled in
    :mod:`exo_rl.envs.kernels`, which calls the definitions of its parts (the module's table);
    this class prepares their constants per episode, checks the action, steps MuJoCo and turns
    the kernels' results into Gymnasium's return values.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}  # noqa: RUF012

    def __init__(
        self,
        config: EnvConfig | None = None,
        render_mode: str | None = None,
        base_torque: BaseTorque | None = None,
        version: int | None = None,
    ) -> None:
        """Builds the model for ``config`` (default: :class:`EnvConfig` of ``version``).

        ``version`` is the env id's (registration passes it): a config of another
        ``env.version`` raises ``ValueError``.
        """
        EzPickle.__init__(self, config, render_mode, base_torque, version)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None, 'human' or 'rgb_array', not {render_mode!r}"
            )
        if config is None:
            config = EnvConfig() if version is None else EnvConfig(version=version)
        try:  # a model_copy of a config skips its validators: its rules are checked here
            EnvConfig.model_validate(config.model_dump())
        except ValidationError as error:
            problems = "; ".join(e["msg"].removeprefix("Value error, ") for e in error.errors())
            raise ValueError(f"the env's config breaks its rules: {problems}") from None
        if version is not None and config.version != version:
            raise ValueError(
                f"exo_rl/ExoAssist-v{version} was given a config of env version "
                f"{config.version} (env.version): make exo_rl/ExoAssist-v{config.version}, "
                f"or build the config with env.version {version}"
            )
        self.cfg = config
        self.render_mode = render_mode
        self._clock = np.zeros((0, 3))  # the wearer's strides; reset() draws an episode's
        self._renderer: SideRenderer | None = None
        # called after every physics step of step() when set (the rollouts' means over a step)
        self.physics_step_hook: Callable[[], None] | None = None
        self._base_torque = base_torque
        self.wearers = WearerModels(base_torque)  # the episodes' models, built once each
        # The centre of the draws and a nominal impairment size the spaces; reset() draws
        # each episode's.
        centre = centre_env(self.cfg)
        self._use(centre, sample_impairment(self.cfg.impairment, np.random.default_rng(0)))
        self.layout = layout_for(self.cfg)
        # what the compiled step writes: the observation, or (sensor mode) the simulator's
        sensors = self.cfg.observation.mode == "sensors"
        self._written = simulator_layout(self.cfg) if sensors else self.layout
        # the device's view (observation.mode sensors: its sensors and phase), else None
        self.device = SensorObservation(self.cfg, self.layout, self._written) if sensors else None
        n_act = self.layout.size_of("previous_action")
        self.action_space = gym.spaces.Box(-ACTION_BOUND, ACTION_BOUND, (n_act,), np.float32)
        self._action_shape = (n_act,)
        self.observation_space = gym.spaces.Box(self.layout.low, self.layout.high, dtype=np.float32)
        self.observation_structure = dict(self.layout.slices)
        self._lookahead = np.asarray(self.cfg.observation.lookahead_s, dtype=np.float64)
        self._dt = self.cfg.sim.control_dt_s
        self._frame_skip = self.cfg.sim.frame_skip
        self._max_steps = self.cfg.sim.max_episode_steps
        self._constants = records.new_constants()
        self._state = records.new_state()
        self._terms = np.zeros(kernels.TERMS_SIZE)
        self._obs_size = self._written.size
        self._obs_low, self._obs_high = self._written.low, self._written.high
        self._last_obs = np.zeros(self._obs_size, np.float32)  # reset() writes the first one
        self._seen = np.zeros(self.layout.size, np.float32)  # the last observation returned
        self._start_episode()
        if not self.physics.stability.stable:
            gym.logger.warn(
                f"every episode will end at its first step: {self.physics.stability.message}"
            )

    @property
    def _detail(self) -> int:
        return int(self._state[0]["detail"])

    def support_torque_nm(self) -> NDArray[np.float64]:
        """This step's support feedforward in the servos, N·m, (2, 3) (``delivered_support``)."""
        return self.wearer_controller.delivered_support(self._state[0]["support_nm"])

    @property
    def dt(self) -> float:
        """Policy step, s."""
        return self._dt

    @property
    def action_motors(self) -> tuple[int, ...]:
        """The motor each action entry drives this episode.

        Positions among the motors [left hip, left knee, right hip, right knee]; with
        ``exo.actuated == "impaired"`` they follow the episode's impaired side.
        """
        n = int(self._constants[0]["n_actions"])
        return tuple(int(m) for m in self._constants[0]["motor_of_action"][:n])

    @property
    def episode_config(self) -> EnvConfig:
        """The config of the current episode: the wearer, support and stride it drew."""
        return self._episode_cfg

    def _use(self, episode: EnvConfig, impairment: ImpairmentSample) -> None:
        """Makes ``episode`` (one episode's config) with ``impairment`` the current model."""
        physics = self.wearers.physics(episode, impairment)
        self.gait, self._gait_rows = self.wearers.gait(episode)
        if physics is not self.__dict__.get("physics"):  # a new model: a new renderer too
            self._close_renderer()
        self.physics = physics
        self._episode_cfg = episode
        self._base = self.wearers.base_table(episode)

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model of the current episode."""
        return self.physics.model

    @property
    def data(self) -> mujoco.MjData:
        """Its data."""
        return self.physics.data

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in _DATA_VIEWS}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_data()

    def _bind_data(self) -> None:
        """Binds the MjData arrays each kernel takes, in its order (MuJoCo's views are fixed)."""
        d = self.physics.data
        self._model_and_data = (self.physics.model, d)
        warnings = d.warning.number
        self._control_data = (
            *(d.qpos, d.qvel, d.qfrc_bias, d.qfrc_passive, d.site_xpos, d.xanchor, d.xaxis),
            d.geom_xpos,
            *(d.sensordata, warnings, d.ctrl),
        )
        self._observe_data = (
            *(d.qpos, d.qvel, d.xpos, d.geom_xpos),
            *(d.sensordata, d.actuator_force, warnings),
        )
        self._reset_data = (d.qpos, d.qvel, d.xpos, d.sensordata)

    def _start_episode(self) -> None:
        """Per-episode constants of the kernels from the current physics and impairment."""
        p, cfg = self.physics, self._episode_cfg
        self.wearer_controller = WearerController(
            self.gait,
            p.impairment,
            p.quantities.servo_lead_s,
            p.quantities.servo_kp,
            self._gait_rows,
            self._clock,
            *reference_floors(cfg),
        )
        fill_constants(
            self._constants[0],
            cfg,
            p,
            self.gait,
            self.wearer_controller,
            self._written,
            has_base=self._base_torque is not None,
        )
        self._state[0] = np.zeros((), records.STATE)
        n_delay = max(int(self._constants[0]["delay_steps"]), 1)
        self._delay_line = np.zeros((n_delay, records.DELAY_WIDTH))
        self._side = p.impairment.side
        self._latency = CommandLatency.of(cfg, self._frame_skip, N_MOTOR)
        self._noise = CommandNoise.of(cfg, self.np_random, self._action_shape[0])
        self._motors = p.index.exo_actuator.ravel()
        self._unstable = not p.stability.stable
        self._bind_data()
        self._t = 0.0
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Draws the episode's impairment and starting phase; puts the wearer on the reference."""
        super().reset(seed=seed)
        rng = self.np_random
        episode = draw_fitted_env(self.cfg, rng, actuator=False)  # the actuator's come last
        impairment = sample_impairment(self.cfg.impairment, rng)
        phase = (options or {}).get("phase")
        phase = float(rng.uniform()) if phase is None else float(phase)
        if not 0.0 <= phase < 1.0:
            raise ValueError(f"options['phase'] must lie in [0, 1), got {phase}")
        period = self.wearers.gait(episode)[0].period_s
        self._clock = episode_clock(episode, period, phase * period, rng)
        self._use(draw_actuator(episode, rng), impairment)
        self._start_episode()
        self._t = phase * period
        self.physics.reset(self._t)
        obs = np.empty(self._obs_size, np.float32)
        kernels.first_observation(
            self._constants,
            self._gait_rows,
            self._clock,
            self._lookahead,
            self._obs_low,
            self._obs_high,
            self._t,
            *self._reset_data,
            obs,
        )
        return self._observed(obs, first=True), self._info_at_reset()

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Applies the exoskeleton torques for one policy step (see the module docstring)."""
        a = action if type(action) is np.ndarray else np.asarray(action, dtype=np.float64)
        if a.dtype not in _ACTION_DTYPES:
            a = a.astype(np.float64)
        if a.shape != self._action_shape:
            raise ValueError(f"action must have shape {self._action_shape}, got {a.shape}")
        if self._unstable:  # the step cannot hold the model: nothing to simulate
            if not np.all(np.isfinite(a)):
                raise ValueError(f"action must be finite, got {a.tolist()}")
            return self._failed_step(UNSTABLE_TIMESTEP)
        a = a if self._noise is None else self._noise.added_to(a)
        c, gait, clock = self._constants, self._gait_rows, self._clock
        state, last_obs = self._state, self._last_obs
        if not kernels.control(
            c,
            gait,
            clock,
            state,
            a,
            *self._base,
            last_obs,
            self._t,
            *self._control_data,
            self._delay_line,
        ):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        model, data = self._model_and_data
        advance(model, data, self._frame_skip, self._latency, self._motors, self.physics_step_hook)
        self._t += self._dt
        self._steps += 1
        obs = np.empty(self._obs_size, np.float32)
        terms = self._terms
        status = kernels.observe(
            *(c, gait, clock, self._lookahead, self._obs_low, self._obs_high, self._state),
            self._t,
            *self._observe_data,
            self._last_obs,
            obs,
            terms,
        )
        if status != kernels.OK and status in _PHYSICS_ERRORS:
            return self._failed_step(kernels.physics_error(status, self._detail))
        obs = self._observed(obs, first=False)
        values = terms.tolist()
        failure = kernels.failure(status, self._detail)
        info_values: list[Any] = values[kernels.WEIGHTED : kernels.TORQUE]
        torque, tau = terms[kernels.TORQUE : kernels.GAIT_TIME].copy(), values[kernels.GAIT_TIME]
        info_values += (torque, "", failure, self._t, tau, self._side)
        info: dict[str, Any] = dict(zip(_INFO_KEYS, info_values, strict=True))
        if self.render_mode == "human":
            self.render()
        truncated = not failure and self._steps >= self._max_steps
        return obs, values[kernels.TOTAL], bool(failure), truncated, info

    def _failed_step(
        self, error: str
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Ends the episode on an instability with the last finite observation and no reward."""
        info: dict[str, Any] = dict.fromkeys(_TERM_KEYS, 0.0)
        info.update(
            exo_torque_nm=np.zeros(N_MOTOR),
            physics_error=error,
            failure="instability",
            time_s=self._t,
            gait_time_s=self.wearer_controller.gait_time(self._t),
            impaired_side=self.physics.impairment.side,
        )
        return self._seen.copy(), 0.0, True, False, info

    def _observed(self, written: NDArray[np.float32], first: bool) -> NDArray[np.float32]:
        """What a step returns of what the compiled step wrote (sensor mode: the device's)."""
        self._last_obs = written.copy()  # the env's own: the next step's base reads it
        if self.device is None:
            self._seen = self._last_obs  # replaced each step, never written into
            return written
        if first:
            obs = self.device.start(
                self._episode_cfg, self.model, self.data, written, self.np_random
            )
        else:
            obs = self.device.next(self.data, written, self.np_random)
        phase = self._written.slices["gait_phase_sin_cos"]
        self._last_obs[phase] = obs[self.layout.slices["gait_phase_sin_cos"]]
        self._seen = obs.copy()
        return obs

    def _info_at_reset(self) -> dict[str, Any]:
        return {
            "impaired_side": self.physics.impairment.side,
            "time_s": self._t,
            "gait_time_s": self.wearer_controller.gait_time(self._t),
        }

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame ("rgb_array") or a window update ("human")."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        if self._renderer is None:
            self._renderer = SideRenderer(self.model, self.data, self.render_mode)
            first = self._renderer.first
            return None if first is None else np.asarray(first)
        return self._renderer.frame()

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def close(self) -> None:
        """Releases the renderer."""
        self._close_renderer()
