"""Building a baseline by name: the one place that knows every analytic controller.

The controllers live in :mod:`exo_rl.control.baselines` (zero, the Lagrange feedforward, with
PD), :mod:`exo_rl.control.profile` (the phase-scheduled profile) and
:mod:`exo_rl.control.impedance` (the privileged impedance); their options in
:mod:`exo_rl.config.baselines`.
"""

from __future__ import annotations

from exo_rl.config.baselines import BASELINE_NAMES, BaselinesConfig
from exo_rl.config.env import EnvConfig
from exo_rl.control.baselines import (
    FeedforwardPD,
    LagrangeFeedforward,
    MotorMap,
    ZeroAssist,
    motors_of,
)
from exo_rl.control.estimated_phase import OnEstimatedPhase
from exo_rl.control.impedance import ImpedancePrivileged
from exo_rl.control.predictor import Predictor
from exo_rl.control.profile import PhaseProfile
from exo_rl.envs.observations import ObservationLayout


def build_baseline(
    name: str, env_cfg: EnvConfig, layout: ObservationLayout, baselines: BaselinesConfig
) -> Predictor:
    """The baseline ``name`` (:data:`exo_rl.config.baselines.BASELINE_NAMES`) for ``env_cfg``.

    Args:
        name: one of :data:`exo_rl.config.baselines.BASELINE_NAMES`.
        env_cfg: the env the baseline acts in.
        layout: that env's observation layout.
        baselines: the options (``RunConfig.baselines``).

    With ``baselines.phase: estimated`` the baseline reads the gait phase and reference a
    device estimates (:class:`exo_rl.control.estimated_phase.OnEstimatedPhase`); the sensor
    observation (``observation.mode: sensors``) holds them already.

    Raises:
        ValueError: an unknown name, or motors whose leg changes per episode (:func:`motors_of`).
    """
    controller = _build(name, env_cfg, layout, baselines)
    if baselines.phase == "estimated" and not layout.sensors:
        return OnEstimatedPhase(controller, env_cfg, layout)
    return controller


def _build(
    name: str, env_cfg: EnvConfig, layout: ObservationLayout, baselines: BaselinesConfig
) -> Predictor:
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
    if name == "phase_profile":
        return PhaseProfile(env_cfg, layout, motors, baselines.profile)
    if name == "impedance_privileged":
        return ImpedancePrivileged(env_cfg, layout, motors)
    raise ValueError(f"unknown baseline {name!r}; known: {', '.join(BASELINE_NAMES)}")
