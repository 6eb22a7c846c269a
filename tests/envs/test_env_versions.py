"""Env versions: each id builds its version's dynamics, and a config says which it is."""

import os
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from pydantic import ValidationError

import exo_rl.envs  # noqa: F401  (registers the ids)
from exo_rl.config.env import EnvConfig, NeuralConfig
from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.config.versions import LATEST_VERSION, VERSION_DEFAULTS
from exo_rl.control.registry import build_baseline
from exo_rl.envs import ENV_ID, env_id
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.observations import layout_for
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.evaluation.rollout import record_episodes
from exo_rl.training.run_folder import CONFIG_FILE, saved_config

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
# v0's observations over 150 random-action steps in two support modes, recorded at the commit
# before v1 (5572fc4; the same before and after to the bit). Regenerate only on purpose:
# EXO_RL_WRITE_V0_GOLDEN=1 pytest tests/envs/test_env_versions.py
V0_GOLDEN = Path(__file__).with_name("data") / "v0_trajectories.npz"
V0_CASES = {"treadmill": {}, "overground": {"support": {"mode": "overground"}}}


def _v0_rollout(case: dict[str, object]) -> np.ndarray:
    env = ExoAssistEnv(EnvConfig(version=0, **case))  # type: ignore[arg-type]
    obs, _ = env.reset(seed=21)
    actions = np.random.default_rng(21).uniform(-1.0, 1.0, (150, 4)).astype(np.float32)
    return np.array([obs] + [env.step(a)[0] for a in actions])


def _value(cfg: EnvConfig, section: str, key: str) -> object:
    return getattr(getattr(cfg, section), key)


def test_every_version_is_registered_and_builds_its_own_dynamics():
    assert env_id(LATEST_VERSION) == ENV_ID == "exo_rl/ExoAssist-v3"
    latest = EnvConfig()
    for version, table in VERSION_DEFAULTS.items():
        env = gym.make(env_id(version)).unwrapped
        assert env.cfg.version == version
        for (section, key), value in table.items():
            assert _value(env.cfg, section, key) == value
            assert _value(latest, section, key) != value  # a key that differs, differs
        env.close()
    # the latest's dynamics are the fields' defaults (the older tables are what differs)
    assert latest.support.centre_of_pressure == "rolling"
    assert latest.neural.feedback_delay_s == pytest.approx(0.04)
    assert latest.support.implied_speed == "single_support"


def test_an_id_refuses_a_config_of_another_version():
    with pytest.raises(ValueError, match=r"ExoAssist-v0 was given a config of env version 3"):
        gym.make("exo_rl/ExoAssist-v0", config=EnvConfig())
    with pytest.raises(ValueError, match=r"make exo_rl/ExoAssist-v0"):
        gym.make(ENV_ID, config=EnvConfig(version=0))


def test_an_older_version_fixes_only_what_it_lacked():
    cfg = EnvConfig(version=0, support={"centre_of_pressure": "rolling"})  # v0 had it
    assert cfg.support.centre_of_pressure == "rolling"
    assert cfg.support.weight_share == "equal"  # v0's default, not set
    assert cfg.sim.contact_time_constant_s == pytest.approx(0.005)
    with pytest.raises(ValidationError, match=r"neural.feedback_delay_s is 0.04, but env.versi"):
        EnvConfig(version=0, neural=NeuralConfig(feedback_delay_s=0.04))
    with pytest.raises(ValidationError, match=r"gait.stride_time_cv is 0.01, .* \(fixed at 0.0\)"):
        EnvConfig(version=0, gait={"stride_time_cv": 0.01})
    assert EnvConfig(version=0, gait={"stride_time_cv": "0e0"}).gait.stride_time_cv == 0.0
    # the latest chooses freely
    assert EnvConfig(support={"centre_of_pressure": "sole"}).support.centre_of_pressure == "sole"


def test_a_copied_config_that_breaks_its_version_is_refused_by_the_env():
    v0 = EnvConfig(version=0)
    bad = v0.model_copy(update={"neural": NeuralConfig()})  # v1's delay, labelled v0
    with pytest.raises(ValueError, match=r"breaks its rules: .*feedback_delay_s"):
        ExoAssistEnv(bad)
    fine = v0.model_copy(update={"support": v0.support.model_copy(update={"mode": "overground"})})
    assert ExoAssistEnv(fine).cfg.support.mode == "overground"


def test_the_v0_config_file_is_v0_and_base_is_the_latest():
    v0 = load_run_config(CONFIGS / "v0.yaml").env
    assert v0 == EnvConfig(version=0, **{k: getattr(v0, k) for k in ("wearer", "exo", "reward")})
    assert load_run_config(CONFIGS / "specialist.yaml").env == EnvConfig()
    with pytest.raises(ConfigError, match=r"but env.version 0 has no such setting"):
        load_run_config(CONFIGS / "base.yaml", ["env.version=0"])


def test_a_version_is_its_table_of_keys():
    """v0 by version and v1 with v0's keys set are the same env, step for step."""
    by_version = EnvConfig(version=0, support={"mode": "overground"})
    sections: dict[str, dict[str, object]] = {"support": {"mode": "overground"}}
    for (section, key), value in VERSION_DEFAULTS[0].items():
        sections.setdefault(section, {})[key] = value
    by_keys = EnvConfig(version=1, **sections)  # type: ignore[arg-type]
    rng = np.random.default_rng(2)
    actions = rng.uniform(-1.0, 1.0, (150, 4)).astype(np.float32)
    runs = []
    for cfg in (by_version, by_keys):
        env = ExoAssistEnv(cfg)
        obs, _ = env.reset(seed=2)
        runs.append([obs] + [env.step(a)[0] for a in actions])
    np.testing.assert_array_equal(np.array(runs[0]), np.array(runs[1]))
    v1 = ExoAssistEnv(EnvConfig(support={"mode": "overground"}))
    obs, _ = v1.reset(seed=2)
    stepped = [obs] + [v1.step(a)[0] for a in actions]
    assert not np.array_equal(np.array(stepped), np.array(runs[0]))  # v1 is another env


def test_a_run_saved_before_versions_is_read_as_v0(tmp_path):
    """A run folder of before versions: its config.yaml has no env.version and none of the
    keys v1 added; it may have chosen the options v0 had (here rolling, phase, a 20 ms
    contact)."""
    options = {
        "support": {"centre_of_pressure": "rolling", "weight_share": "phase"},
        "sim": {"contact_time_constant_s": 0.02},
    }
    text = dump_run_config(RunConfig(env=EnvConfig(version=0, **options)))
    new_keys = ("version", "feedback_delay_s", "knee_floor_deg", "knee_floor_width_deg")
    new_keys += ("stride_time_cv", "amplitude_cv", "heel_time_constant_s", "implied_speed")
    lines = [line for line in text.splitlines() if line.strip().split(":")[0] not in new_keys]
    assert len(lines) == len(text.splitlines()) - len(new_keys)
    (tmp_path / CONFIG_FILE).write_text("\n".join(lines) + "\n")
    old = saved_config(tmp_path)
    assert old.env == EnvConfig(version=0, **options)
    assert old.env.neural.feedback_delay_s == 0.0 and old.env.gait.stride_time_cv == 0.0
    (tmp_path / CONFIG_FILE).write_text(dump_run_config(RunConfig()))
    assert saved_config(tmp_path).env.version == LATEST_VERSION


def test_v0_walks_as_it_always_did():
    """Against v0's recorded trajectories: a kernel change that alters v0 fails here."""
    got = {name: _v0_rollout(case) for name, case in V0_CASES.items()}
    if os.environ.get("EXO_RL_WRITE_V0_GOLDEN"):
        V0_GOLDEN.parent.mkdir(exist_ok=True)
        np.savez_compressed(V0_GOLDEN, **got)
    stored = np.load(V0_GOLDEN)
    for name, trajectory in got.items():
        # float32 observations; a few ulp of drift over 150 steps of MuJoCo is allowed
        np.testing.assert_allclose(trajectory, stored[name], rtol=0, atol=1e-5)


def test_a_v1_run_saved_before_the_soft_heel_keeps_its_single_contact(tmp_path):
    """v1 gained sim.heel_time_constant_s while issue 13 was open: a v1 run folder without
    the key ran with one contact for heel and toes, and is read so."""
    sim = {"contact_time_constant_s": 0.02, "contact_damping_ratio": 2.0}
    text = dump_run_config(RunConfig(env=EnvConfig(version=1, sim=sim)))
    lines = [line for line in text.splitlines() if "heel_time_constant_s" not in line]
    assert len(lines) == len(text.splitlines()) - 1
    (tmp_path / CONFIG_FILE).write_text("\n".join(lines) + "\n")
    old = saved_config(tmp_path).env
    assert old.version == 1 and old.sim.heel_time_constant_s is None
    assert old.sim.contact_time_constant_s == 0.02
    (tmp_path / CONFIG_FILE).write_text(dump_run_config(RunConfig()))
    assert saved_config(tmp_path).env.sim.heel_time_constant_s == 0.05


def test_a_run_saved_before_the_residual_base_keeps_its_feedforward(tmp_path):
    """train.residual_base came with issue 15's residual on feedforward + PD: a run folder
    without the key was trained on the feedforward alone, and is read so."""
    text = dump_run_config(RunConfig())
    lines = [line for line in text.splitlines() if "residual_base" not in line]
    assert len(lines) == len(text.splitlines()) - 1
    (tmp_path / CONFIG_FILE).write_text("\n".join(lines) + "\n")
    assert RunConfig().train.residual_base == "lagrange_pd"
    assert saved_config(tmp_path).train.residual_base == "lagrange"
    (tmp_path / CONFIG_FILE).write_text(dump_run_config(RunConfig()))
    assert saved_config(tmp_path).train.residual_base == "lagrange_pd"


def test_v2_changes_only_the_treadmill_s_belt():
    """v2 is v1 with the belt at the single-support speed: overground the two walk alike,
    step for step; on the treadmill v1 is v2 with v1's table, and the belts differ."""
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1.0, 1.0, (60, 4)).astype(np.float32)

    def rollout(cfg: EnvConfig) -> np.ndarray:
        env = ExoAssistEnv(cfg)
        obs, _ = env.reset(seed=5)
        return np.array([obs] + [env.step(a)[0] for a in actions])

    ground = {"mode": "overground"}
    np.testing.assert_array_equal(
        rollout(EnvConfig(version=1, support=ground)),
        rollout(EnvConfig(version=2, support=ground)),
    )
    v1 = rollout(EnvConfig(version=1))
    v1_keys = {"implied_speed": "heel_strike_to_toe_off"}
    np.testing.assert_array_equal(v1, rollout(EnvConfig(version=2, support=v1_keys)))
    assert not np.array_equal(v1, rollout(EnvConfig(version=2)))


def test_v3_changes_only_the_motors_full_command():
    """v3 is v2 with the motors' peaks at the design limits: v2 given those peaks walks as v3
    step for step, v2's own peaks scale the same actions to more torque, and v3 never goes
    over the limits at full command."""
    actions = np.random.default_rng(6).uniform(-1.0, 1.0, (60, 4)).astype(np.float32)
    actions[::3] = np.sign(actions[::3])  # full command every third step

    def rollout(cfg: EnvConfig) -> tuple[np.ndarray, np.ndarray]:
        env = ExoAssistEnv(cfg)
        obs, _ = env.reset(seed=6)
        steps = [env.step(a) for a in actions]
        return np.array([obs] + [s[0] for s in steps]), np.array(
            [s[4]["exo_torque_nm"] for s in steps]
        )

    at_limits = {"hip_peak_torque_nm": 60.0, "knee_peak_torque_nm": 40.0}
    v3, torque = rollout(EnvConfig())
    np.testing.assert_array_equal(v3, rollout(EnvConfig(version=2, exo=at_limits))[0])
    assert EnvConfig(version=2).exo.hip_peak_torque_nm == 80.0
    assert not np.array_equal(v3, rollout(EnvConfig(version=2))[0])
    limits = np.array([60.0, 40.0, 60.0, 40.0])
    assert np.all(np.abs(torque) <= limits * (1 + 1e-6))
    assert np.any(np.isclose(np.abs(torque), limits, rtol=1e-6))  # it reached them


def test_v2_s_belt_cuts_the_stance_bias_a_tracking_controller_keeps():
    """Why v2: a belt slower than the planted foot's reference (v1's) holds the stance foot
    ahead of it, so feedforward + PD walks its stances with the hip flexed and the knee
    extended on both legs (about +2.1 / -2.3 deg impaired, +2.5 / -3.0 deg healthy in 6 s of
    the specialist wearer); at v2's single-support speed each of the four is under 0.7 of it."""
    biases = []
    v1 = ["env.version=1", "env.support.implied_speed=heel_strike_to_toe_off"]
    for overrides in (v1, []):
        run = load_run_config(
            CONFIGS / "specialist.yaml", ["env.sim.episode_duration_s=6", *overrides]
        )
        policy = build_baseline("lagrange_pd", run.env, layout_for(run.env), run.baselines)
        record = record_episodes(run.env, policy, [3])[0]
        assert not record.failure
        legs = episode_metrics(record)["legs"]
        joints = [legs[side][joint] for side in ("left", "right") for joint in ("hip", "knee")]
        biases.append([joint["tracking_bias_deg"]["stance"] for joint in joints])
    slow, single = np.array(biases)
    assert np.all(slow[0::2] > 1.5) and np.all(slow[1::2] < -1.5)  # hips flexed, knees extended
    assert np.all(np.abs(single) < 0.7 * np.abs(slow))
