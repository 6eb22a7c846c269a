"""Analytic assist controllers behind stable-baselines3's ``predict`` protocol.

Every controller here answers ``predict(observation, state=None, episode_start=None,
deterministic=False) -> (action, None)`` like an SB3 policy, for one observation or a batch
(leading axis), so that one evaluation path serves trained policies and baselines alike:

- :class:`ZeroAssist`: no exoskeleton torque (the unassisted impaired wearer).
- :class:`LagrangeFeedforward`: the paper's approach: the joint torques that the two-link
  Lagrange model (:mod:`exo_rl.robot.dynamics`) of the combined wearer-plus-exoskeleton leg needs
  along the reference gait, read at the observed gait phase, times the share the exoskeleton
  supplies, clipped to the design limits (60 / 40 N·m by default).
- :class:`FeedforwardPD`: the same plus PD feedback on the observed tracking error
  (computed-torque style), clipped to the design limits as well.

The controllers read the observation by part name
(:class:`exo_rl.envs.observations.ObservationLayout`), never by literal index. Torques are
clinical (flexion positive), N·m; actions are torques over the motor's hardware peak, as the
environment scales them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig
from exo_rl.config.run import BASELINE_NAMES, BaselinesConfig
from exo_rl.control.predictor import Predictor
from exo_rl.envs.feedforward import (
    PhaseTorque,
    observed_phases,
    phase_torques,
    torque_actions,
)
from exo_rl.envs.observations import ObservationLayout
from exo_rl.gait.reference import GaitReference
from exo_rl.names import MOTOR_JOINT, N_MOTOR, SIDES, actuated_motors
from exo_rl.robot.dynamics import Equations, gait_torques
from exo_rl.robot.legs import combined_leg
from exo_rl.sim.plan import reference_gait

FloatArray = NDArray[np.float64]
Phases = Literal["all", "swing"]
TABLE_SAMPLES = 2000  # samples of the feedforward over one gait cycle (linear interpolation)


@dataclass(frozen=True)
class MotorMap:
    """How actions map to the exoskeleton's motors [left hip, left knee, right hip, right knee].

    Attributes:
        motors: the motor each action entry drives.
        peak_nm: hardware peak of each motor, N·m, shape (4,) (the action scale).
        limit_nm: design limit of each motor, N·m, shape (4,).
    """

    motors: tuple[int, ...]
    peak_nm: FloatArray
    limit_nm: FloatArray

    @classmethod
    def for_config(cls, env: EnvConfig, motors: tuple[int, ...]) -> MotorMap:
        """The map for an env config and the motors its actions drive."""
        exo = env.exo
        return cls(motors, np.array(exo.motor_peaks_nm), np.array(exo.motor_limits_nm))

    def action(self, torque_nm: FloatArray) -> NDArray[np.float32]:
        """Actions for motor torques (n, 4), N·m: clipped to the design limits, over the peak.

        :func:`exo_rl.envs.feedforward.torque_actions`, as the env's step computes a residual
        policy's base.
        """
        torque = np.ascontiguousarray(torque_nm, dtype=np.float64)
        motors = np.array(self.motors, dtype=np.int64)
        return torque_actions(torque, motors, self.limit_nm, self.peak_nm)


def motors_of(env_cfg: EnvConfig) -> tuple[int, ...]:
    """The motors the actions drive under ``env_cfg`` (fixed for every episode).

    Raises:
        ValueError: if they change per episode (motors on the impaired leg only, and a random
            impaired side), which a controller cannot tell from the observation.
    """
    side = env_cfg.impairment.side
    if env_cfg.exo.actuated == "impaired" and side == "random":
        raise ValueError(
            "exo.actuated = 'impaired' with impairment.side = 'random': the motors change leg "
            "from episode to episode and the observation does not say which; fix the side"
        )
    return actuated_motors(env_cfg.exo.actuated, "left" if side == "random" else side)


def _phase(layout: ObservationLayout, obs: FloatArray) -> FloatArray:
    """The right leg's gait phase in [0, 1) of each observation of a batch (n, size)."""
    sin_cos = np.ascontiguousarray(layout.part(obs, "gait_phase_sin_cos"), dtype=np.float64)
    return observed_phases(sin_cos)


def lagrange_torque(
    env_cfg: EnvConfig,
    equations: Equations = "corrected",
    share: float = 1.0,
    phases: Phases = "all",
) -> PhaseTorque:
    """The Lagrange feedforward's torque table for an env of ``env_cfg`` (see the module doc).

    Args:
        env_cfg: the environment's config (wearer, exoskeleton, gait).
        equations: ``"corrected"`` (exo_rl's derivation, centres of mass off the link axes)
            or ``"paper"`` (eqs. 19-20 as printed, centres of mass on the axes).
        share: fraction of the Lagrange torque the exoskeleton supplies, 0-1.
        phases: ``"all"`` (the whole cycle) or ``"swing"`` (zero while the leg is in
            stance, where the free-leg model does not hold).

    Raises:
        ValueError: a share outside [0, 1] or unknown phases.
    """
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"share must lie in [0, 1], got {share}")
    if phases not in ("all", "swing"):
        raise ValueError(f"phases must be 'all' or 'swing', got {phases!r}")
    leg = combined_leg(
        wearer_body(env_cfg.wearer),
        exo_links(env_cfg.exo),
        com_offsets=equations == "corrected",
    )
    torques = gait_torques(leg, reference_gait(env_cfg), TABLE_SAMPLES, equations)
    tau = share * torques.tau_nm  # (n, 2) clinical hip, knee flexor torque
    if phases == "swing":
        tau = np.where(torques.stance[:, None], 0.0, tau)
    # Periodic table: the first sample repeated at phase 1.
    return PhaseTorque(np.append(torques.phase, 1.0), np.vstack([tau, tau[:1]]))


def _batched(obs: NDArray[Any], size: int) -> tuple[FloatArray, bool]:
    """(observations as a float64 batch, whether the input was a single observation)."""
    arr = np.asarray(obs, dtype=np.float64)
    if arr.shape[-1:] != (size,) or arr.ndim not in (1, 2):
        raise ValueError(f"observation must have shape ({size},) or (n, {size}), got {arr.shape}")
    return np.atleast_2d(arr), arr.ndim == 1


class Controller:
    """Base of the controllers: SB3's ``predict`` over :meth:`actions` of a batch."""

    def __init__(self, layout: ObservationLayout, motors: MotorMap) -> None:
        """Args: the env's observation layout and motor map."""
        self.layout, self.motors = layout, motors

    def actions(self, obs: FloatArray) -> NDArray[np.float32]:
        """Actions for a batch of observations (n, size) -> (n, number of actions)."""
        raise NotImplementedError

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[NDArray[np.float32], Any]:
        """The action for one observation or a batch (leading axis); no recurrent state."""
        obs, single = _batched(observation, self.layout.size)
        action = self.actions(obs)
        return (action[0] if single else action), None


class ZeroAssist(Controller):
    """No exoskeleton torque."""

    def actions(self, obs: FloatArray) -> NDArray[np.float32]:
        """Zeros of the action's shape."""
        return np.zeros((obs.shape[0], len(self.motors.motors)), np.float32)


class LagrangeFeedforward(Controller):
    """The Lagrange feedforward of the reference gait (see the module docstring).

    The torque of the right leg over one cycle is tabulated once (:func:`lagrange_torque`)
    from :func:`exo_rl.robot.dynamics.gait_torques` for the combined leg of
    :func:`exo_rl.robot.legs.combined_leg` (the wearer's segments plus the exoskeleton's
    links, as the model builds them); the left leg reads it half a cycle later. The table,
    :attr:`table`, is also the base of a residual policy's action in the env's step.
    """

    def __init__(
        self,
        env_cfg: EnvConfig,
        layout: ObservationLayout,
        motors: MotorMap,
        equations: Equations = "corrected",
        share: float = 1.0,
        phases: Phases = "all",
    ) -> None:
        """Tabulates the feedforward.

        Args:
            env_cfg: the environment's config (wearer, exoskeleton, gait).
            layout: its observation layout.
            motors: its motor map.
            equations: as :func:`lagrange_torque`.
            share: as :func:`lagrange_torque`.
            phases: as :func:`lagrange_torque`.
        """
        super().__init__(layout, motors)
        self.gait: GaitReference = reference_gait(env_cfg)
        self.table = lagrange_torque(env_cfg, equations, share, phases)

    def torque_nm(self, phase: FloatArray) -> FloatArray:
        """Feedforward torque of every motor at the right leg's gait phase, N·m, (..., 4).

        Not clipped to the design limits (:meth:`MotorMap.action` clips).
        """
        p = np.asarray(phase, dtype=np.float64)
        torque = phase_torques(self.table.phase, self.table.torque_nm, p.ravel())
        return torque.reshape(*p.shape, N_MOTOR)

    def commanded_torque_nm(self, obs: FloatArray) -> FloatArray:
        """Motor torques for a batch of observations before clipping, N·m, (n, 4)."""
        return self.torque_nm(_phase(self.layout, obs))

    def actions(self, obs: FloatArray) -> NDArray[np.float32]:
        """The commanded torques clipped to the design limits, over the hardware peak."""
        return self.motors.action(self.commanded_torque_nm(obs))


class FeedforwardPD(LagrangeFeedforward):
    """:class:`LagrangeFeedforward` plus PD feedback on the observed tracking error.

    τ = τ_ff + kp (q_ref - q) + kd (q̇_ref - q̇) per motor, with q_ref the observation's
    reference now and q̇_ref the reference gait's velocity at the observed phase.
    """

    def __init__(
        self,
        env_cfg: EnvConfig,
        layout: ObservationLayout,
        motors: MotorMap,
        kp_nm_per_rad: tuple[float, float],
        kd_nm_s_per_rad: tuple[float, float],
        equations: Equations = "corrected",
        share: float = 1.0,
        phases: Phases = "all",
    ) -> None:
        """Args as :class:`LagrangeFeedforward`, plus the (hip, knee) gains of both legs."""
        super().__init__(env_cfg, layout, motors, equations, share, phases)
        if min(*kp_nm_per_rad, *kd_nm_s_per_rad) < 0.0:
            raise ValueError(f"PD gains must be >= 0, got {kp_nm_per_rad}, {kd_nm_s_per_rad}")
        self.kp = np.tile(np.asarray(kp_nm_per_rad, dtype=np.float64), len(SIDES))
        self.kd = np.tile(np.asarray(kd_nm_s_per_rad, dtype=np.float64), len(SIDES))
        # Reference velocity of each motor's joint over the right leg's phase (periodic table).
        t = self.table.phase * self.gait.period_s
        qd = [self.gait.state(t, side).qd for side in SIDES]  # each (n, 2) hip, knee
        self._qd_ref = np.concatenate(qd, axis=1)  # (n, 4) in motor order

    def commanded_torque_nm(self, obs: FloatArray) -> FloatArray:
        """Feedforward plus feedback, N·m, (n, 4), before clipping."""
        phase = _phase(self.layout, obs)
        q = self.layout.part(obs, "joint_angle_rad")[..., list(MOTOR_JOINT)]
        qd = self.layout.part(obs, "joint_velocity_rad_s")[..., list(MOTOR_JOINT)]
        q_ref = self.layout.part(obs, "reference_angle_rad")[..., :N_MOTOR]
        qd_ref = np.stack(
            [np.interp(phase, self.table.phase, self._qd_ref[:, m]) for m in range(N_MOTOR)],
            axis=-1,
        )
        feedback = self.kp * (q_ref - q) + self.kd * (qd_ref - qd)
        return self.torque_nm(phase) + feedback


def build_baseline(
    name: str, env_cfg: EnvConfig, layout: ObservationLayout, baselines: BaselinesConfig
) -> Predictor:
    """The baseline ``name`` ("zero", "lagrange", "lagrange_pd") for an env of ``env_cfg``.

    Args:
        name: one of :data:`exo_rl.config.run.BASELINE_NAMES`.
        env_cfg: the env the baseline acts in.
        layout: that env's observation layout.
        baselines: the options (``RunConfig.baselines``).

    Raises:
        ValueError: an unknown name, or motors whose leg changes per episode (:func:`motors_of`).
    """
    motors = MotorMap.for_config(env_cfg, motors_of(env_cfg))
    lag, pd = baselines.lagrange, baselines.pd
    if name == "zero":
        return ZeroAssist(layout, motors)
    if name == "lagrange":
        return LagrangeFeedforward(env_cfg, layout, motors, lag.equations, lag.share, lag.phases)
    if name == "lagrange_pd":
        return FeedforwardPD(
            env_cfg,
            layout,
            motors,
            (pd.hip_kp_nm_per_rad, pd.knee_kp_nm_per_rad),
            (pd.hip_kd_nm_s_per_rad, pd.knee_kd_nm_s_per_rad),
            lag.equations,
            lag.share,
            lag.phases,
        )
    raise ValueError(f"unknown baseline {name!r}; known: {', '.join(BASELINE_NAMES)}")
