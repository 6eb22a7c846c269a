import pytest
from pydantic import ValidationError

from exo_rl.config.env import EnvConfig, SimConfig
from exo_rl.config.exo import ExoConfig
from exo_rl.config.impairment import ImpairmentConfig
from exo_rl.config.reward import RewardConfig


def test_defaults_are_valid_and_derive_timing():
    cfg = EnvConfig()
    assert cfg.sim.frame_skip == round(cfg.sim.control_dt_s / cfg.sim.timestep_s)
    assert cfg.sim.max_episode_steps == round(cfg.sim.episode_duration_s / cfg.sim.control_dt_s)
    assert cfg.exo.hip_design_limit_nm == 60.0 and cfg.exo.knee_design_limit_nm == 40.0


def test_unknown_key_is_rejected_with_its_path():
    with pytest.raises(ValidationError, match=r"sim\.timestep"):
        EnvConfig.model_validate({"sim": {"timestep": 0.001}})


def test_strings_are_coerced_to_declared_types():
    # PyYAML reads 1e-3 as a string; the typed config turns it into a float.
    assert SimConfig.model_validate({"timestep_s": "1e-3"}).timestep_s == 0.001


def test_timing_must_be_integral():
    with pytest.raises(ValidationError, match=r"whole multiple of sim\.timestep_s"):
        SimConfig(timestep_s=0.002, control_dt_s=0.003)
    with pytest.raises(ValidationError, match=r"whole multiple of sim\.control_dt_s"):
        SimConfig(control_dt_s=0.01, episode_duration_s=0.015)
    with pytest.raises(ValidationError, match=r"feedback_delay_s \(0.03\) must be 0 or a whole"):
        EnvConfig(neural={"feedback_delay_s": 0.03})
    assert EnvConfig(neural={"feedback_delay_s": 0.04}).neural.feedback_delay_s == 0.04


def test_design_limit_must_not_exceed_the_hardware_peak():
    with pytest.raises(ValidationError, match="hip_design_limit_nm"):
        ExoConfig(hip_peak_torque_nm=50.0)


def test_reward_weights_must_name_known_terms():
    with pytest.raises(ValidationError, match="did you mean 'tracking_exp'"):
        RewardConfig(weights={"trackng_exp": 1.0})


def test_ranges_are_checked():
    with pytest.raises(ValidationError, match="strength"):
        ImpairmentConfig.model_validate({"knee": {"strength": (0.5, 1.5)}})
    with pytest.raises(ValidationError, match="body_weight_support"):
        EnvConfig.model_validate({"support": {"body_weight_support": 1.2}})


def test_config_is_frozen():
    cfg = EnvConfig()
    with pytest.raises(ValidationError):
        cfg.sim.timestep_s = 0.001  # type: ignore[misc]


def test_round_trip_through_a_dict():
    cfg = EnvConfig.model_validate({"support": {"mode": "suspended"}, "wearer": {"height_m": 1.6}})
    assert EnvConfig.model_validate(cfg.model_dump()) == cfg


def test_resumed_sessions_get_seeds_of_their_own():
    from exo_rl.config.run import RunConfig

    run = RunConfig.model_validate(
        {"train": {"n_envs": 3, "checkpoint_every_steps": 512, "total_timesteps": 4096}}
    )
    t = run.train
    # Checkpoints fall at the first step count past each multiple of 512 (3 envs: 513, 1026...).
    steps = [((k * 512 + 2) // 3) * 3 for k in range(1, 9)] + [4098]
    starts = [t.session_seed(s) for s in steps[:-1]]
    assert len(set(starts)) == len(starts)
    blocks = [set(range(s, s + t.n_envs)) for s in starts]
    assert all(not (a & b) for i, a in enumerate(blocks) for b in blocks[i + 1 :])
    (lo, hi, _), (eval_seed, _, _), (r_lo, r_hi, _) = run.seed_ranges()
    assert (lo, hi, eval_seed) == (0, 2, 10_000)
    assert all(r_lo <= t.session_seed(s) and t.session_seed(s) + 2 <= r_hi for s in steps)
