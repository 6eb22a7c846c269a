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

import functools
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig
from exo_rl.device.fitting import FITTING_DECIMALS, Fitting, device_env, episode_fitting
from exo_rl.envs.feedforward import (
    PhaseTorque,
    observed_phases,
    phase_torques,
    torque_actions,
)
from exo_rl.envs.observations import FITTING_NAMES, ObservationLayout
from exo_rl.names import N_MOTOR, SIDES, actuated_motors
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


def phase_of(layout: ObservationLayout, obs: FloatArray) -> FloatArray:
    """The right leg's gait phase in [0, 1) of each observation of a batch (n, size)."""
    sin_cos = np.ascontiguousarray(layout.part(obs, "gait_phase_sin_cos"), dtype=np.float64)
    return observed_phases(sin_cos)


def check_options(share: float, phases: str) -> None:
    """Raises ValueError for a share outside [0, 1] or phases other than all and swing."""
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"share must lie in [0, 1], got {share}")
    if phases not in ("all", "swing"):
        raise ValueError(f"phases must be 'all' or 'swing', got {phases!r}")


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
    check_options(share, phases)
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


def observed_fittings(layout: ObservationLayout, obs: FloatArray) -> list[Fitting | None]:
    """The fitting (stature, mass, stride time) each observation of a batch shows, or None."""
    if "fitting" not in layout.slices:
        return [None] * obs.shape[0]
    part = np.round(layout.part(obs, "fitting").astype(np.float64), FITTING_DECIMALS)
    columns = [FITTING_NAMES.index(name) for name in ("stature_m", "mass_kg", "stride_time_s")]
    return [(float(r[columns[0]]), float(r[columns[1]]), float(r[columns[2]])) for r in part]


@functools.lru_cache(maxsize=512)
def device_feedforward(
    env_cfg: EnvConfig,
    fitting: Fitting | None,
    equations: Equations = "corrected",
    share: float = 1.0,
    phases: Phases = "all",
) -> PhaseTorque:
    """The feedforward table of the device's model of a fitting (:func:`device_env`), kept.

    :func:`lagrange_torque` of that wearer; computed once per config, fitting and options
    (a few ms), as every episode of a wearer reads it.
    """
    return lagrange_torque(device_env(env_cfg, fitting), equations, share, phases)


@functools.lru_cache(maxsize=512)
def device_reference_velocity(env_cfg: EnvConfig, fitting: Fitting | None) -> FloatArray:
    """The reference velocity of each motor's joint over the right leg's phase, rad/s.

    At the phases of the feedforward's table (:data:`TABLE_SAMPLES` + 1, 0 to 1), shape
    (n, 4) in motor order, for the device's model of a fitting; kept.
    """
    gait = reference_gait(device_env(env_cfg, fitting))
    qd = np.concatenate([gait.cycle_state(TABLE_SAMPLES, side).qd for side in SIDES], axis=1)
    return np.vstack([qd, qd[:1]])  # periodic: phase 1 is phase 0


def episode_base_torque(
    env_cfg: EnvConfig, options: tuple[Equations, float, Phases], episode: EnvConfig
) -> PhaseTorque:
    """A residual's base for one episode of ``env_cfg``: the feedforward of its fitting.

    What :class:`LagrangeFeedforward` reads for that episode's observations (the env's
    ``base_torque`` as a function of the episode's config).
    """
    return device_feedforward(env_cfg, episode_fitting(episode), *options)


class LagrangeFeedforward(Controller):
    """The Lagrange feedforward of the reference gait (see the module docstring).

    The torque of the right leg over one cycle is tabulated (:func:`lagrange_torque`) from
    :func:`exo_rl.robot.dynamics.gait_torques` for the combined leg of
    :func:`exo_rl.robot.legs.combined_leg` (the wearer's segments plus the exoskeleton's
    links, as the model builds them); the left leg reads it half a cycle later. With a
    fitting in the observation, one table per fitting observed (the device's model of that
    wearer, :func:`device_env`), computed when first seen and kept; without one, the table of
    the fixed config. :meth:`table_for` is also the base of a residual policy's action in the
    env's step.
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
        """Prepares the feedforward.

        Args:
            env_cfg: the environment's config (wearer, exoskeleton, gait).
            layout: its observation layout.
            motors: its motor map.
            equations: as :func:`lagrange_torque`.
            share: as :func:`lagrange_torque`.
            phases: as :func:`lagrange_torque`.

        Raises:
            ValueError: a share outside [0, 1], unknown phases, or a config that draws its
                wearer with no fitting in the observation.
        """
        super().__init__(layout, motors)
        check_options(share, phases)
        self.env_cfg = env_cfg
        self._options: tuple[Equations, float, Phases] = (equations, share, phases)
        if "fitting" not in layout.slices:
            self.table_for(None)

    def table_for(self, fitting: Fitting | None) -> PhaseTorque:
        """The table of a fitting (None: of the fixed config) (:func:`device_feedforward`)."""
        return device_feedforward(self.env_cfg, fitting, *self._options)

    def torque_nm(self, phase: FloatArray, fitting: Fitting | None = None) -> FloatArray:
        """Feedforward torque of every motor at the right leg's gait phase, N·m, (..., 4).

        Not clipped to the design limits (:meth:`MotorMap.action` clips).
        """
        table = self.table_for(fitting)
        p = np.asarray(phase, dtype=np.float64)
        torque = phase_torques(table.phase, table.torque_nm, p.ravel())
        return torque.reshape(*p.shape, N_MOTOR)

    def _commanded(self, obs: FloatArray, fitting: Fitting | None) -> FloatArray:
        """Motor torques for observations of one fitting before clipping, N·m, (n, 4)."""
        return self.torque_nm(phase_of(self.layout, obs), fitting)

    def commanded_torque_nm(self, obs: FloatArray) -> FloatArray:
        """Motor torques for a batch of observations before clipping, N·m, (n, 4)."""
        out = np.empty((obs.shape[0], N_MOTOR))
        for fitting, rows in rows_by_fitting(self.layout, obs).items():
            out[rows] = self._commanded(obs[rows], fitting)
        return out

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

    def _commanded(self, obs: FloatArray, fitting: Fitting | None) -> FloatArray:
        """Feedforward plus feedback, N·m, (n, 4), before clipping."""
        error, rate_error = tracking_errors(self.env_cfg, self.layout, obs, fitting)
        feedback = self.kp * error + self.kd * rate_error
        return self.torque_nm(phase_of(self.layout, obs), fitting) + feedback


def tracking_errors(
    env_cfg: EnvConfig, layout: ObservationLayout, obs: FloatArray, fitting: Fitting | None
) -> tuple[FloatArray, FloatArray]:
    """q_ref - q and q̇_ref - q̇ of every motor's joint for observations of one fitting, (n, 4).

    q_ref is the observation's reference now, q̇_ref the reference gait's velocity at the
    observed phase (of the device's model of the fitting, :func:`device_reference_velocity`).
    """
    qd_table = device_reference_velocity(env_cfg, fitting)
    phase = phase_of(layout, obs)
    table_phase = device_feedforward(env_cfg, fitting).phase  # the velocity's phases
    q, qd = layout.motor_angles(obs), layout.motor_velocities(obs)
    q_ref = layout.part(obs, "reference_angle_rad")[..., :N_MOTOR]
    qd_ref = np.stack(
        [np.interp(phase, table_phase, qd_table[:, m]) for m in range(N_MOTOR)], axis=-1
    )
    return q_ref - q, qd_ref - qd


def rows_by_fitting(
    layout: ObservationLayout, obs: FloatArray
) -> dict[Fitting | None, NDArray[np.intp]]:
    """The rows of a batch grouped by the fitting they show."""
    groups: dict[Fitting | None, list[int]] = {}
    for row, fitting in enumerate(observed_fittings(layout, obs)):
        groups.setdefault(fitting, []).append(row)
    return {k: np.asarray(v, dtype=np.intp) for k, v in groups.items()}
