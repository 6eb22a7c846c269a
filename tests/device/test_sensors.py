"""The device's sensors against MuJoCo's own state: encoders, velocity, IMUs, insoles, noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_rl import names
from exo_rl.config.env import EnvConfig
from exo_rl.config.sensors import SensorConfig
from exo_rl.device.sensors import DeviceSensors, SensorAddresses
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import MOTOR_JOINT, SIDES
from exo_rl.robot.dynamics import STANDARD_GRAVITY

NOISELESS = {
    "gyro_noise_deg_s": 0.0,
    "gyro_bias_deg_s": 0.0,
    "accel_noise_m_s2": 0.0,
    "accel_bias_m_s2": 0.0,
    "insole_noise_fraction": 0.0,
}


def _env(sensors: dict[str, float] | None = None, **env: object) -> ExoAssistEnv:
    cfg = EnvConfig(observation={"mode": "sensors", "sensors": sensors or {}}, **env)
    return ExoAssistEnv(cfg)


def test_encoders_round_to_whole_counts_within_half_a_count():
    sensors = DeviceSensors(SensorConfig(encoder_counts_per_rev=4096), 0.02)
    q = np.random.default_rng(0).uniform(-1.0, 2.0, 1000)
    read = sensors.encoders(q)
    counts = read / (2.0 * math.pi / 4096)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.max(np.abs(read - q)) <= math.pi / 4096 + 1e-12
    assert len(np.unique(read)) < len(q)  # a coarse encoder merges nearby angles


def test_the_imus_read_the_thighs_rotation_and_specific_force_as_mujoco_moves_them():
    """Gyro = the hip's velocity (the pelvis does not pitch); accelerometer = R^T (a - g).

    a is the IMU site's acceleration, the second difference of its positions. The explicit
    integrator, whose velocity update is the forward pass's acceleration: under implicitfast
    the servos' damping acts implicitly and the realised acceleration differs from the one
    MuJoCo's accelerometer reports (by about a quarter, RMS, on a walking thigh).
    """
    env = _env(NOISELESS, sim={"integrator": "Euler"})
    env.reset(seed=3)
    model, data = env.model, env.data
    where = SensorAddresses.from_model(model)
    sensors = DeviceSensors(env.cfg.observation.sensors, env.dt)
    rng = np.random.default_rng(0)
    sites = [model.site(names.thigh_imu_site_name(s)).id for s in SIDES]
    position, frame, specific_force, gyro, hip_velocity = [], [], [], [], []

    def sample() -> None:
        position.append(data.site_xpos[sites].copy())
        frame.append(data.site_xmat[sites].reshape(-1, 3, 3).copy())
        readings = sensors.read(where, data, rng)
        gyro.append(readings.gyro_rad_s)
        specific_force.append(readings.accel_m_s2)
        hip_velocity.append(data.qvel[env.physics.index.dof[:, 0]].copy())

    sensors.reset(where, data, rng)
    env.physics_step_hook = sample
    for _ in range(50):
        env.step(np.zeros(4, np.float32))
    # MuJoCo computes sensors in a step's forward pass, before it integrates: what a step
    # leaves in sensordata (and site_xpos, site_xmat) is of the state one physics step earlier
    np.testing.assert_allclose(np.array(gyro)[1:], np.array(hip_velocity)[:-1], atol=1e-9)
    h = env.cfg.sim.timestep_s
    p = np.array(position)
    accel = (p[2:] - 2.0 * p[1:-1] + p[:-2]) / h**2 + np.array([0.0, 0.0, STANDARD_GRAVITY])
    local = np.einsum("tsji,tsj->tsi", np.array(frame)[1:-1], accel)[..., [0, 2]]  # R^T f
    measured = np.array(specific_force)[1:-1]
    error = np.sqrt(np.mean((measured - local) ** 2))
    assert error < 0.03 * np.sqrt(np.mean(local**2))  # the difference's own error: ~1 %
    assert np.mean(measured[..., 1]) > 0.5 * STANDARD_GRAVITY  # gravity along the thigh


def test_the_insoles_carry_the_weight_the_harness_leaves():
    """Over whole strides the feet's mean vertical force is (1 - support) x the weight."""
    support = 0.3
    env = _env(NOISELESS, support={"mode": "treadmill", "body_weight_support": support})
    env.reset(seed=1, options={"phase": 0.0})
    where = SensorAddresses.from_model(env.model)
    forces = []
    env.physics_step_hook = lambda: forces.append(
        [-env.data.sensordata[a + 2] for a in where.insole]
    )
    steps = round(3 * env.gait.period_s / env.dt)  # three strides
    for _ in range(steps):
        env.step(np.zeros(4, np.float32))
    mean = np.sum(np.mean(forces, axis=0))
    assert mean == pytest.approx((1.0 - support) * where.weight_n, rel=0.05)
    total_mass = float(np.sum(env.model.body_mass))
    assert where.weight_n == pytest.approx(total_mass * STANDARD_GRAVITY)


def test_the_insoles_contact_is_their_force_above_the_threshold():
    env = _env(NOISELESS)
    env.reset(seed=2)
    where = SensorAddresses.from_model(env.model)
    sensors = DeviceSensors(env.cfg.observation.sensors, env.dt)
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(100):
        env.step(np.zeros(4, np.float32))
        force = np.array([-env.data.sensordata[a + 2] for a in where.insole]) / where.weight_n
        contact = sensors.read(where, env.data, rng).contact
        np.testing.assert_array_equal(contact, (force > 0.05).astype(float))
        seen.append(contact)
    assert 0.0 < np.mean(seen) < 1.0  # both on and off the floor during the walk


def test_the_encoders_velocity_follows_the_joints_with_the_filters_lag():
    env = _env({"velocity_cutoff_hz": 20.0})
    obs, _ = env.reset(seed=4)
    layout = env.layout
    assert np.all(layout.part(obs, "encoder_velocity_rad_s") == 0.0)  # no reading before
    estimated, true = [], []
    for _ in range(150):
        obs = env.step(np.zeros(4, np.float32))[0]
        estimated.append(layout.part(obs, "encoder_velocity_rad_s"))
        true.append(env.data.qvel[env.physics.index.dof.ravel()[list(MOTOR_JOINT)]].copy())
    estimated, true = np.array(estimated)[10:], np.array(true)[10:]
    # a backward difference over 20 ms and a 20 Hz low-pass: about 18 ms late
    late = np.vstack([true[:1], true[:-1]])
    assert np.sqrt(np.mean((estimated - late) ** 2)) < 0.3 * np.sqrt(np.mean(true**2))
    assert np.corrcoef(estimated.ravel(), true.ravel())[0, 1] > 0.9


def test_noise_and_bias_have_the_configured_size_and_the_bias_holds_over_an_episode():
    bias_deg_s, noise_deg_s = 3.0, 0.5
    env = _env({"gyro_bias_deg_s": bias_deg_s, "gyro_noise_deg_s": noise_deg_s})
    biases = []
    velocities: list[np.ndarray] = []  # the hips' after each physics step
    env.physics_step_hook = lambda: velocities.append(env.data.qvel[hips].copy())
    hips = env.physics.index.dof[:, 0]
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        errors = []
        for _ in range(200):
            obs = env.step(np.zeros(4, np.float32))[0]
            read_at = velocities[-2]  # sensordata: one physics step before the step's end
            errors.append(env.layout.part(obs, "thigh_gyro_rad_s") - read_at)
        errors = np.array(errors)
        biases.append(errors.mean(axis=0))
        assert np.all(np.abs(errors.mean(axis=0)) <= math.radians(bias_deg_s) * 1.05)
        std = errors.std(axis=0)
        np.testing.assert_allclose(std, math.radians(noise_deg_s), rtol=0.2)
    assert len({round(float(b), 6) for b in np.array(biases)[:, 0]}) == 4  # drawn per episode


def test_a_model_without_the_device_sensors_is_refused_by_name():
    model = ExoAssistEnv(EnvConfig()).model
    with pytest.raises(KeyError, match="left_thigh_gyro"):
        SensorAddresses.from_model(model)
