"""The phase-scheduled profile and the privileged impedance baselines, against the env's truth.

Both read the observation (phase, angles, fitting) as every baseline does; the checks compute
what they should give from the simulator's own state instead: the wearer's gait clock for the
phase, the episode's servo gains and the reference the wearer aims at.
"""

import math

import numpy as np
import pytest

from exo_rl.config.baselines import BASELINE_NAMES, PRIVILEGED_BASELINES, ProfileConfig
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import load_run_config
from exo_rl.control.profile import bump, profile_nm_per_kg
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.rollout import record_episode
from exo_rl.evaluation.suite_verdicts import PolicyMeans, verdicts
from exo_rl.names import MOTOR_JOINT

GENERALIST = "configs/base.yaml"


def test_a_bump_is_a_periodic_raised_cosine():
    phase = np.array([0.02, 0.07, 0.12, 0.95, 0.5])
    values = bump(phase, peak_percent=2.0, width_percent=20.0)
    np.testing.assert_allclose(values[0], 1.0)
    np.testing.assert_allclose(values[1], 0.5 * (1 + math.cos(math.pi * 0.05 / 0.1)))
    assert values[2] == 0.0 and values[4] == 0.0
    np.testing.assert_allclose(values[3], 0.5 * (1 + math.cos(math.pi * 0.07 / 0.1)))


def test_the_profile_is_flexion_less_extension_per_kg():
    profile = ProfileConfig(
        hip_flexion_peak_percent=60.0,
        hip_extension_peak_percent=10.0,
        knee_flexion_peak_percent=90.0,
        knee_flexion_width_percent=20.0,
        knee_extension_peak_percent=40.0,
        knee_extension_width_percent=20.0,
    )
    at = np.array([0.60, 0.10, 0.90, 0.40])
    torque = profile_nm_per_kg(profile, at)
    assert torque[0, 0] == pytest.approx(profile.hip_flexion_nm_per_kg)
    assert torque[1, 0] == pytest.approx(-profile.hip_extension_nm_per_kg)
    assert torque[2, 1] == pytest.approx(profile.knee_flexion_nm_per_kg)
    assert torque[3, 1] == pytest.approx(-profile.knee_extension_nm_per_kg)


@pytest.mark.parametrize("seed", [1000, 1001, 1002, 1003])
def test_the_profile_acts_on_the_fitted_impaired_leg_at_its_phase(seed):
    """The generalist's wearers: side and mass from the fitting, phase from the wearer's clock."""
    run = load_run_config(GENERALIST)
    env = ExoAssistEnv(run.env)
    policy = build_baseline("phase_profile", run.env, env.layout, run.baselines)
    obs, info = env.reset(seed=seed)
    impaired = 0 if info["impaired_side"] == "left" else 1
    mass = env.physics.cfg.wearer.mass_kg  # the episode's drawn body (the fitting's truth)
    for _ in range(40):
        action, _ = policy.predict(obs)
        torque = np.asarray(action, dtype=np.float64) * np.array(env.cfg.exo.motor_peaks_nm)
        t = env._t
        right = (env.wearer_controller.gait_time(t) / env.gait.period_s) % 1.0
        phase = (right - 0.5) % 1.0 if impaired == 0 else right
        expected = profile_nm_per_kg(run.baselines.profile, np.array([phase]))[0] * mass
        limits = np.array(env.cfg.exo.motor_limits_nm[:2])
        expected = np.clip(expected, -limits, limits)
        np.testing.assert_allclose(torque[2 * impaired : 2 * impaired + 2], expected, atol=0.02)
        assert np.all(torque[2 * (1 - impaired) : 2 * (1 - impaired) + 2] == 0.0)
        obs, *_ = env.step(action)


def _impedance_torque(env):
    """(k_p,h - k_p)(q_ref - q) + (k_v,h - k_v)(q̇_ref - q̇) from the env's truth, (4,)."""
    wearer = env.wearer_controller
    missing = wearer.healthy_kp - wearer.servo_kp
    q_ref, qd_ref = wearer.reference(env._t)
    q, qd = env.physics.joint_angles(), env.physics.joint_velocities()
    torque = missing * (q_ref - q) + missing * wearer.servo_lead_s * (qd_ref - qd)
    return torque.ravel()[list(MOTOR_JOINT)]


def test_the_privileged_impedance_gives_back_the_missing_servo_impedance():
    # the wearer aims at the device's reference: no stride variability, no knee floor
    cfg = EnvConfig(
        gait={"stride_time_cv": 0.0, "amplitude_cv": 0.0}, neural={"knee_floor_deg": None}
    )
    env = ExoAssistEnv(cfg)
    run = load_run_config("configs/specialist.yaml")
    policy = build_baseline("impedance_privileged", cfg, env.layout, run.baselines)
    obs, _ = env.reset(seed=3)
    assert np.all(env.wearer_controller.reference_floor == -np.inf)
    with pytest.raises(RuntimeError, match="begin_episode"):
        policy.predict(obs)
    policy.begin_episode(env)
    peaks, limits = np.array(cfg.exo.motor_peaks_nm), np.array(cfg.exo.motor_limits_nm)
    for _ in range(60):
        action, _ = policy.predict(obs)
        expected = np.clip(_impedance_torque(env), -limits, limits)
        # the observation's float32 angles, the reference velocity tabulated at 2,000 phases
        np.testing.assert_allclose(np.asarray(action) * peaks, expected, atol=0.05)
        assert np.all(np.asarray(action)[2:] == 0.0)  # the healthy (right) leg: nothing missing
        obs, *_ = env.step(action)


def test_the_privileged_impedance_does_nothing_for_a_healthy_wearer():
    run = load_run_config("configs/healthy.yaml")
    env = ExoAssistEnv(run.env)
    policy = build_baseline("impedance_privileged", run.env, env.layout, run.baselines)
    record = record_episode(env, policy, seed=0, max_steps=50)  # the rollout tells it
    assert np.all(record.exo_torque_nm == 0.0)


def test_a_privileged_baseline_is_never_the_best_baseline():
    assert PRIVILEGED_BASELINES <= set(BASELINE_NAMES)

    def means(hip, knee):
        joints = (("hip", hip), ("knee", knee))
        rmse = {(role, j): x for role in ("impaired", "healthy") for j, x in joints}
        return PolicyMeans(rmse_deg=rmse, over_limit_percent=0.0, failures=0, episodes=8)

    table = {
        "zero": means(2.0, 6.0),
        "lagrange_pd": means(1.0, 2.0),
        "impedance_privileged": means(0.1, 0.1),
        "policy": means(0.6, 1.2),
    }
    judged = verdicts(table, ["zero", "lagrange_pd", "impedance_privileged"])
    assert judged["policy"].impaired_ratio["hip"] == pytest.approx(0.6)
    assert judged["policy"].passed
    assert judged["impedance_privileged"].impaired_ratio["knee"] == pytest.approx(0.05)
