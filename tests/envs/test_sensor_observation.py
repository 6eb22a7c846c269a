"""The sensor observation: only what the device has, its phase and reference, its history."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.observations import make_layout
from exo_rl.training.mirror import Mirror

SENSORS = {"mode": "sensors", "history_steps": 2}


def _walk(env: ExoAssistEnv, seed: int, steps: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    seen = [obs]
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(np.zeros(4, np.float32))
        seen.append(obs)
        if terminated or truncated:
            break
    return seen


def test_nothing_of_the_simulators_clock_reference_or_pelvis_is_observed():
    layout = ExoAssistEnv(EnvConfig(observation=SENSORS)).layout
    privileged = make_layout(3, 4, 1.0, fitting=True)
    simulator_only = {"joint_angle_rad", "joint_velocity_rad_s", "pelvis_height_m"}
    simulator_only |= {"pelvis_velocity_m_s", "foot_contact"}
    assert simulator_only <= set(privileged.slices)
    assert not simulator_only & set(layout.slices)
    assert layout.sensors and not privileged.sensors


def test_the_phase_and_reference_are_the_devices_estimate_and_its_gait_there():
    env = ExoAssistEnv(EnvConfig(observation=SENSORS))
    seen = _walk(env, seed=1, steps=250)
    layout, device = env.layout, env.device
    assert device is not None and device.estimator is not None
    obs = seen[-1]
    sin, cos = layout.part(obs, "gait_phase_sin_cos")
    phase = (math.atan2(sin, cos) / (2.0 * math.pi)) % 1.0
    assert phase == pytest.approx(device.phase, abs=1e-6)
    reference = device.estimator.reference.at(device.phase, env.cfg.observation.lookahead_s)
    np.testing.assert_allclose(layout.part(obs, "reference_angle_rad"), reference, atol=1e-6)
    # and the estimate follows the wearer's own phase (the healthy leg's strides)
    true = (env.wearer_controller.gait_time(env._t) / env.gait.period_s) % 1.0
    error = (device.phase - true + 0.5) % 1.0 - 0.5
    assert abs(error) < 0.05


def test_the_history_holds_the_past_steps_encoders_and_commands():
    env = ExoAssistEnv(EnvConfig(observation=SENSORS))
    seen = _walk(env, seed=2, steps=20)
    layout = env.layout
    remembered = np.concatenate(
        [layout.part(np.stack(seen), name) for name in layout.history_parts], axis=1
    )
    block = remembered.shape[1]
    for k in range(3, len(seen)):
        history = layout.part(seen[k], "history")
        np.testing.assert_array_equal(history[:block], remembered[k - 1])
        np.testing.assert_array_equal(history[block:], remembered[k - 2])
    first = layout.part(seen[0], "history")
    np.testing.assert_array_equal(first, np.tile(remembered[0], 2))


def test_an_episode_is_reproducible_from_its_seed_noise_included():
    cfg = EnvConfig(observation=SENSORS, exo={"latency_s": (0.005, 0.02)})
    a = _walk(ExoAssistEnv(cfg), seed=5, steps=30)
    b = _walk(ExoAssistEnv(cfg), seed=5, steps=30)
    c = _walk(ExoAssistEnv(cfg), seed=6, steps=30)
    np.testing.assert_array_equal(np.stack(a), np.stack(b))
    assert not np.array_equal(np.stack(a), np.stack(c))


def test_the_mirror_swaps_the_legs_sensors():
    env = ExoAssistEnv(EnvConfig(observation=SENSORS, impairment={"side": "left"}))
    mirror, layout = Mirror.for_layout(env.layout), env.layout
    obs = _walk(env, seed=3, steps=5)[-1]
    seen = mirror.observations(obs)
    for name in ("encoder_angle_rad", "thigh_gyro_rad_s", "thigh_accel_m_s2", "insole_contact"):
        part, view = layout.part(obs, name), layout.part(seen, name)
        half = part.size // 2
        np.testing.assert_array_equal(view[:half], part[half:])
        np.testing.assert_array_equal(view[half:], part[:half])
    np.testing.assert_array_equal(
        layout.part(seen, "gait_phase_sin_cos"), -layout.part(obs, "gait_phase_sin_cos")
    )
    np.testing.assert_array_equal(mirror.permutation[mirror.permutation], np.arange(obs.size))


def test_the_baselines_act_on_the_sensor_observation_as_it_is():
    run = load_run_config("configs/sensors.yaml")
    env = ExoAssistEnv(run.env)
    obs, _ = env.reset(seed=0)
    pd = build_baseline("lagrange_pd", run.env, env.layout, run.baselines)
    assert type(pd).__name__ == "FeedforwardPD"  # not wrapped: the phase is the device's
    action, _ = pd.predict(obs)
    assert action.shape == (4,) and np.all(np.abs(action) <= 1.0)


def test_a_sensor_config_must_compare_the_baselines_on_the_estimated_phase(tmp_path):
    path = tmp_path / "sensors.yaml"
    path.write_text("env:\n  observation:\n    mode: sensors\n")
    with pytest.raises(ConfigError, match=r"baselines\.phase: estimated"):
        load_run_config(path)
