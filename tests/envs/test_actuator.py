"""The actuator as it is: latency in physics steps, the torque lag, friction, per-episode draws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from exo_rl.config.draw import draw_env
from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import SIDES

SUSPENDED = {"mode": "suspended"}


def _hip_force(env: ExoAssistEnv, command_at: int, steps: int) -> np.ndarray:
    """The left hip motor's force after each physics step; command 0.5 from step command_at."""
    motors = env.physics.index.exo_actuator.ravel()
    forces: list[float] = []
    env.physics_step_hook = lambda: forces.append(float(env.data.actuator_force[motors[0]]))
    for k in range(steps):
        action = np.zeros(4, np.float32)
        action[0] = 0.5 if k >= command_at else 0.0
        env.step(action)
    return np.array(forces)


@pytest.mark.parametrize("latency_steps", [0, 3, 10, 13])
def test_a_command_reaches_the_motor_its_latency_in_physics_steps_later(latency_steps):
    h = 0.002
    env = ExoAssistEnv(EnvConfig(support=SUSPENDED, exo={"latency_s": latency_steps * h}))
    env.reset(seed=0)
    force = _hip_force(env, command_at=2, steps=5)
    first = 2 * env.cfg.sim.frame_skip + latency_steps  # the physics step it acts from
    assert np.all(force[:first] == 0.0)
    np.testing.assert_allclose(force[first:], 0.5)


def test_the_torque_follows_its_command_through_the_first_order_lag():
    tau, h, latency = 0.01, 0.002, 3
    env = ExoAssistEnv(
        EnvConfig(support=SUSPENDED, exo={"motor_time_constant_s": tau, "latency_s": latency * h})
    )
    env.reset(seed=0)
    force = _hip_force(env, command_at=2, steps=5)
    first = 2 * env.cfg.sim.frame_skip + latency
    j = np.arange(force.size - first)
    # the filter's state is the force: it moves after the step that sees the new command
    np.testing.assert_allclose(force[first:], 0.5 * (1.0 - np.exp(-j * h / tau)), atol=1e-12)
    assert np.all(force[:first] == 0.0)


def test_the_drives_friction_is_the_motorised_joints_frictionloss():
    env = ExoAssistEnv(EnvConfig(exo={"joint_friction_nm": 0.7}))
    dofs = env.physics.index.dof
    for s in range(len(SIDES)):
        hip, knee, ankle = dofs[s]
        assert env.model.dof_frictionloss[hip] == pytest.approx(0.7)
        assert env.model.dof_frictionloss[knee] == pytest.approx(0.7)
        assert env.model.dof_frictionloss[ankle] == 0.0  # the passive ankle has its own damper


def test_each_episode_draws_its_actuator_within_the_ranges():
    ranges = {
        "latency_s": (0.005, 0.025),
        "motor_time_constant_s": (0.005, 0.016),
        "joint_friction_nm": (0.0, 1.0),
        "torque_rate_limit_nm_per_s": (2000.0, 4000.0),
    }
    env = ExoAssistEnv(EnvConfig(exo=ranges))
    drawn = []
    for seed in range(6):
        env.reset(seed=seed)
        exo = env.episode_config.exo
        values = [getattr(exo, key) for key in ranges]
        for value, (lo, hi) in zip(values, ranges.values(), strict=True):
            assert lo <= value <= hi
        tau = env.model.actuator_dynprm[env.physics.index.exo_actuator.ravel(), 0]
        np.testing.assert_allclose(tau, exo.motor_time_constant_s)
        hip = env.physics.index.dof[0, 0]
        assert env.model.dof_frictionloss[hip] == pytest.approx(exo.joint_friction_nm)
        delta = env._constants[0]["max_delta"]
        peaks = np.array(exo.motor_peaks_nm)
        np.testing.assert_allclose(
            delta, exo.torque_rate_limit_nm_per_s * env.dt / peaks, rtol=1e-12
        )
        drawn.append(values)
    assert len({tuple(v) for v in drawn}) == 6


def test_drawing_the_actuator_leaves_the_episodes_wearer_impairment_phase_and_strides():
    """The actuator is drawn last: the same seeds walk the same wearers either way."""
    base = EnvConfig(
        wearer={"height_m": (1.6, 1.74), "mass_kg": (55.0, 85.0)},
        gait={"stride_time_s": (1.1, 1.6)},
    )
    drawn = base.model_copy(update={"exo": base.exo.model_copy(update={"latency_s": (0.01, 0.02)})})
    ideal, real = ExoAssistEnv(base), ExoAssistEnv(drawn)
    for seed in range(4):
        _, info_ideal = ideal.reset(seed=seed)
        _, info_real = real.reset(seed=seed)
        assert ideal.episode_config.wearer == real.episode_config.wearer
        assert ideal.episode_config.gait == real.episode_config.gait
        assert ideal.physics.impairment == real.physics.impairment
        assert info_ideal["time_s"] == info_real["time_s"]  # the starting phase
        np.testing.assert_array_equal(ideal._clock, real._clock)
        assert real.episode_config.exo.latency_s != 0.0
    rng = np.random.default_rng(0)
    assert draw_env(drawn, rng).exo.latency_s == pytest.approx(
        draw_env(drawn, np.random.default_rng(0)).exo.latency_s
    )
    assert math.isfinite(draw_env(drawn, rng, actuator=False).wearer.mass_kg)
    assert draw_env(drawn, rng, actuator=False).exo.latency_s == (0.01, 0.02)


def _command_errors(cfg: EnvConfig, seeds: range, steps: int) -> np.ndarray:
    """Each motor's torque / peak under a zero command, over episodes: the command error."""
    env = ExoAssistEnv(cfg)
    peaks = np.array(cfg.exo.motor_peaks_nm)
    episodes = []
    for seed in seeds:
        env.reset(seed=seed)
        errors = []
        for _ in range(steps):
            *_, terminated, truncated, info = env.step(np.zeros(4, np.float32))
            errors.append(info["exo_torque_nm"] / peaks)
            if terminated or truncated:
                break
        episodes.append(np.array(errors))
    return np.concatenate([e[None] for e in episodes if len(e) == steps])


@pytest.mark.parametrize("time_s", [0.0, 0.05])
def test_the_command_error_has_its_deviation_and_correlation_time(time_s):
    """An ideal motor (no latency, lag or friction) shows the error the command got."""
    std = 0.05
    cfg = EnvConfig(support=SUSPENDED, exo={"command_noise": std, "command_noise_time_s": time_s})
    errors = _command_errors(cfg, range(4), steps=300)  # (episodes, steps, motors)
    assert errors.shape[0] == 4
    assert np.std(errors) == pytest.approx(std, rel=0.1)
    assert abs(np.mean(errors)) < 0.1 * std
    keep = math.exp(-cfg.sim.control_dt_s / time_s) if time_s else 0.0  # 0.67 at 50 ms
    lag_one = np.mean(errors[:, 1:] * errors[:, :-1]) / np.mean(errors**2)
    assert lag_one == pytest.approx(keep, abs=0.06)
    again = _command_errors(cfg, range(4), steps=300)
    np.testing.assert_array_equal(errors, again)  # the episode repeats from its seed
    assert not np.array_equal(errors[0], errors[1])  # and each episode has its own
    none = _command_errors(EnvConfig(support=SUSPENDED), range(1), steps=50)
    assert np.all(none == 0.0)  # off by default: the motors get the command


def test_the_command_error_is_drawn_per_episode_after_the_wearer():
    base = EnvConfig(wearer={"height_m": (1.6, 1.74)}, exo={"latency_s": (0.01, 0.02)})
    noisy = base.model_copy(
        update={"exo": base.exo.model_copy(update={"command_noise": (0.02, 0.08)})}
    )
    plain_env, noisy_env = ExoAssistEnv(base), ExoAssistEnv(noisy)
    drawn = set()
    for seed in range(4):
        plain_env.reset(seed=seed)
        noisy_env.reset(seed=seed)
        assert plain_env.episode_config.wearer == noisy_env.episode_config.wearer
        assert plain_env.episode_config.exo.latency_s == noisy_env.episode_config.exo.latency_s
        value = noisy_env.episode_config.exo.command_noise
        assert 0.02 <= value <= 0.08
        drawn.add(value)
    assert len(drawn) == 4


def test_a_command_error_beyond_half_the_peak_is_refused():
    with pytest.raises(ValidationError, match="command_noise"):
        EnvConfig(exo={"command_noise": 0.6})
    with pytest.raises(ValidationError, match="command_noise_time_s"):
        EnvConfig(exo={"command_noise_time_s": -0.1})
