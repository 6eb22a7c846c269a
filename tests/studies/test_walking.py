"""The recorded walk of the wearer model (exo_rl.studies.walking): the report's contact run."""

from __future__ import annotations

import numpy as np
import pytest

from exo_rl.config.env import EnvConfig, SupportConfig, TerminationConfig
from exo_rl.sim.plan import reference_gait
from exo_rl.studies.walking import UNCAPPED_PEAK_NM_PER_KG, WalkError, record_walk, walking_config


@pytest.fixture(scope="module")
def overground() -> tuple[EnvConfig, object]:
    cfg = EnvConfig(support=SupportConfig(mode="overground", body_weight_support=0.0))
    period = reference_gait(cfg).period_s
    return cfg, record_walk(cfg, 0.5 * period, 2.0 * period)


def test_the_walk_config_is_healthy_uncapped_and_sampled_every_physics_step() -> None:
    cfg = walking_config(EnvConfig(), 1.0)
    assert cfg.sim.control_dt_s == cfg.sim.timestep_s
    assert cfg.sim.episode_duration_s >= 1.0
    assert cfg.neural.knee_peak_nm_per_kg == UNCAPPED_PEAK_NM_PER_KG
    assert cfg.impairment.knee.strength == (1.0, 1.0)
    assert cfg.impairment.knee.spasticity_nm_s_per_rad == (0.0, 0.0)


def test_the_walk_follows_the_reference_with_the_legs_half_a_cycle_apart(overground) -> None:
    cfg, run = overground
    dt = cfg.sim.timestep_s
    np.testing.assert_allclose(np.diff(run.time_s), dt, rtol=1e-9)
    gait = reference_gait(cfg)
    raw = gait.state(run.time_s, "right").q  # (hip, knee)
    np.testing.assert_allclose(run.q_ref[:, 1, 0], raw[:, 0], atol=1e-12)
    # the knee as the wearer aims at it: the gait's, bent onto its floor near full extension
    floor, width = cfg.neural.knee_floor_rad, np.radians(cfg.neural.knee_floor_width_deg)
    assert floor is not None and np.all(run.q_ref[:, 1, 1] > floor)
    high = raw[:, 1] > floor + 8 * width
    np.testing.assert_allclose(run.q_ref[high, 1, 1], raw[high, 1], atol=1e-3)
    err = np.rad2deg(np.sqrt(np.mean((run.q - run.q_ref)[:, :, :2] ** 2, axis=(0, 1))))
    assert np.all(err < 5.0)
    # both feet take turns on the floor, each about as long as the reference's stance
    stance = run.in_contact.mean(axis=0)
    assert np.all((stance > 0.45) & (stance < 0.85))
    assert run.pelvis_m[-1, 0] - run.pelvis_m[0, 0] > 1.0  # it walks forward


def test_each_sample_pairs_its_state_with_its_own_forward_quantities(overground) -> None:
    """The COM positions of sample k are those of its own joint angles and pelvis position
    (a one-step shift between state and recorded quantities would show here)."""
    import mujoco

    from exo_rl import names
    from exo_rl.body.impairment import healthy
    from exo_rl.sim.builder import build_model
    from exo_rl.sim.index import ModelIndex

    cfg, run = overground
    model = build_model(walking_config(cfg, 1.0), healthy())
    index, data = ModelIndex.from_model(model), mujoco.MjData(model)
    base_z = model.body_pos[index.pelvis_body, 2]
    thigh = model.body(names.body_name("right", "thigh")).id
    foot = model.body(names.body_name("left", "foot")).id
    for k in range(0, run.time_s.size, 97):
        data.qpos[index.qpos] = run.q[k]
        data.qpos[index.pelvis_tx_qpos] = run.pelvis_m[k, 0]
        data.qpos[index.pelvis_tz_qpos] = run.pelvis_m[k, 1] - base_z
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(run.com_m[k, 1, 0], data.xipos[thigh, [0, 2]], atol=1e-9)
        np.testing.assert_allclose(run.com_m[k, 0, 2], data.xipos[foot, [0, 2]], atol=1e-9)


def test_the_clock_runs_on_past_a_period() -> None:
    cfg = EnvConfig()
    period = reference_gait(cfg).period_s
    run = record_walk(cfg, 1.5 * period, 0.1)
    np.testing.assert_allclose(run.time_s - run.time_s[0], cfg.sim.timestep_s * np.arange(50))
    assert run.time_s[0] == pytest.approx(1.5 * period)


def test_the_walk_torque_carries_the_body(overground) -> None:
    """The knees work hardest in stance: the body weight passes through them."""
    _, run = overground
    for side in range(2):
        on, off = run.in_contact[:, side], ~run.in_contact[:, side]
        stance_rms = np.sqrt(np.mean(run.torque_nm[on, side, 1] ** 2))
        swing_rms = np.sqrt(np.mean(run.torque_nm[off, side, 1] ** 2))
        assert stance_rms > swing_rms


def test_a_failed_walk_names_the_setting() -> None:
    cfg = EnvConfig(termination=TerminationConfig(collapse_height_fraction=0.999))
    with pytest.raises(WalkError, match=r"1\.7 m / 70\.0 kg wearer \(treadmill.*collapse"):
        record_walk(cfg, 0.0, 1.0)
