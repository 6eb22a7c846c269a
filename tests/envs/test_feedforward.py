"""The residual action inside the env's step against the wrapper it replaced.

Until issue 12 a ``gym.ActionWrapper`` added the Lagrange feedforward to the policy's action in
numpy, per env per step. :func:`_wrapper_total` is that wrapper's arithmetic, kept here as the
oracle: the env with ``base_torque`` stepped with residual actions must walk exactly as the env
without one stepped with the wrapper's totals, bit for bit (with libm's ``atan2``, see
:func:`_wrapper_total`).
"""

import math
from pathlib import Path

import numpy as np
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.control.baselines import lagrange_torque
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.feedforward import (
    PhaseTorque,
    observed_phases,
    phase_torques,
    residual_actions,
    torque_actions,
)
from exo_rl.names import actuated_motors
from exo_rl.training.policy import TrainedPolicy
from exo_rl.training.residual import base_torque_for, feedforward_for, with_feedforward
from exo_rl.training.vec_env import vec_env_for

ROOT = Path(__file__).resolve().parents[2]


def _wrapper_total(action, obs, env, table):
    """The removed ResidualAction's action: residual + feedforward at ``obs``, clipped (numpy)."""
    sin, cos = env.layout.part(obs.astype(np.float64), "gait_phase_sin_cos")
    # The wrapper called np.arctan2; libm's atan2 is what it ran on machines without AVX-512
    # (there numpy may use SVML's, an ulp apart) and what the compiled step calls.
    phase = np.mod(math.atan2(sin, cos) / (2.0 * math.pi), 1.0)
    own = {"left": np.mod(phase - 0.5, 1.0), "right": phase}
    torque = np.array(
        [np.interp(own[s], table.phase, table.torque_nm[:, j]) for s in own for j in range(2)]
    )
    exo = env.cfg.exo
    limit, peak = np.array(exo.motor_limits_nm), np.array(exo.motor_peaks_nm)
    motors = list(actuated_motors(exo.actuated, env.physics.impairment.side))
    base = np.clip(np.clip(torque, -limit, limit)[motors] / peak[motors], -1.0, 1.0)
    total = np.asarray(action, dtype=np.float32) + base.astype(np.float32)
    return np.clip(total, -1.0, 1.0).astype(np.float32)


CONFIGS = {
    "default": EnvConfig(),
    "impaired motors, right, rate limit": EnvConfig(
        exo={"actuated": "impaired", "torque_rate_limit_nm_per_s": 2000.0},
        impairment={"side": "right"},
    ),
    "short episodes, overground": EnvConfig(
        support={"mode": "overground"}, sim={"episode_duration_s": 0.4}
    ),
}


@pytest.mark.parametrize("name", CONFIGS)
def test_the_step_adds_the_base_as_the_wrapper_did(name):
    cfg = CONFIGS[name]
    table = lagrange_torque(cfg, share=0.8)
    residual_env, plain_env = ExoAssistEnv(cfg, base_torque=table), ExoAssistEnv(cfg)
    rng = np.random.default_rng(7)
    obs, _ = residual_env.reset(seed=11)
    plain_obs, _ = plain_env.reset(seed=11)
    episodes = 0
    for _ in range(600):
        # Residuals up to ±0.9: sums beyond ±1 are clipped in both.
        action = rng.uniform(-0.9, 0.9, residual_env.action_space.shape).astype(np.float32)
        total = _wrapper_total(action, plain_obs, plain_env, table)
        obs, reward, terminated, truncated, info = residual_env.step(action)
        plain_obs, plain_reward, *ends, plain_info = plain_env.step(total)
        np.testing.assert_array_equal(obs, plain_obs)
        assert reward == plain_reward and [terminated, truncated] == ends
        np.testing.assert_array_equal(info["exo_torque_nm"], plain_info["exo_torque_nm"])
        applied = residual_env._state[0]["action"][: total.size]
        np.testing.assert_array_equal(applied, total)
        if terminated or truncated:
            episodes += 1
            obs, _ = residual_env.reset()
            plain_obs, _ = plain_env.reset()
    if name.startswith("short"):
        assert episodes >= 10  # the base follows resets


def test_batched_forms_are_the_wrappers_arithmetic():
    cfg = EnvConfig()
    env = ExoAssistEnv(cfg)
    table = lagrange_torque(cfg)
    rng = np.random.default_rng(0)
    angle = rng.uniform(-math.pi, math.pi, 5000)
    obs = np.zeros((angle.size, env.layout.size), np.float32)
    fitting = env.layout.slices["fitting"]
    obs[:, fitting] = env.reset(seed=0)[0][fitting]  # the device's settings of the episode
    sl = env.layout.slices["gait_phase_sin_cos"]
    obs[:, sl] = np.stack([np.sin(angle), np.cos(angle)], axis=1)
    residual = rng.uniform(-1.0, 1.0, (angle.size, 4)).astype(np.float32)
    expected = np.stack(
        [_wrapper_total(a, o, env, table) for a, o in zip(residual, obs, strict=True)]
    )
    sin_cos = obs[:, sl].astype(np.float64)
    torque = phase_torques(table.phase, table.torque_nm, observed_phases(sin_cos))
    exo = cfg.exo
    base = torque_actions(
        torque, np.arange(4), np.array(exo.motor_limits_nm), np.array(exo.motor_peaks_nm)
    )
    np.testing.assert_array_equal(residual_actions(residual, base), expected)
    # The trained policy's path in evaluation: one observation and a batch.
    feedforward = feedforward_for(RunConfig(train={"residual_base": "lagrange"}), env)
    np.testing.assert_array_equal(with_feedforward(residual, feedforward, obs), expected)
    np.testing.assert_array_equal(with_feedforward(residual[3], feedforward, obs[3]), expected[3])
    with pytest.raises(ValueError, match="actions of shape"):
        with_feedforward(residual, feedforward, obs[3])


@pytest.mark.parametrize("config", ["specialist", "generalist"])
def test_a_residual_policy_in_evaluation_acts_as_in_training(config):
    """TrainedPolicy's total action is what the training env applies for the same residual.

    For the generalist, each episode's base is the feedforward of the wearer it drew, as the
    evaluation reads it from the observed fitting.
    """
    if config == "specialist":
        run = RunConfig(train={"residual_base": "lagrange"})
    else:
        run = load_run_config(ROOT / "configs/base.yaml", ["train.residual_base=lagrange"])
    env = ExoAssistEnv(run.env, base_torque=base_torque_for(run))
    plain = ExoAssistEnv(run.env)

    class Fixed:
        """An 'agent' answering a fixed residual."""

        def predict(self, obs, state=None, episode_start=None, deterministic=False):
            return np.array([0.3, -0.2, 0.1, 0.5], np.float32), None

    policy = TrainedPolicy(Fixed(), None, feedforward_for(run, plain))  # type: ignore[arg-type]
    for seed in (2, 3, 4):
        obs, _ = env.reset(seed=seed)
        plain_obs, _ = plain.reset(seed=seed)
        assert env.episode_config == plain.episode_config
        for _ in range(30):
            total, _ = policy.predict(plain_obs)
            obs, *_ = env.step(np.array([0.3, -0.2, 0.1, 0.5], np.float32))
            plain_obs, *_ = plain.step(total)
            np.testing.assert_array_equal(obs, plain_obs)


@pytest.mark.parametrize("residual", [True, False])
def test_the_training_envs_have_a_base_with_a_residual_only(residual):
    run = RunConfig(train={"residual": residual, "residual_base": "lagrange", "vec_env": "dummy"})
    venv = vec_env_for(run, 2, 0)
    bases = venv.get_attr("_base_torque")
    venv.close()
    assert [base is not None for base in bases] == [residual, residual]
    assert (base_torque_for(run) is not None) == residual


@pytest.mark.parametrize(
    ("mirror", "authority", "base", "config"),
    [
        (False, 1.0, "lagrange_pd", "base.yaml"),
        (True, 1.0, "lagrange_pd", "base.yaml"),
        (True, 0.5, "lagrange_pd", "base.yaml"),
        (True, 1.0, "phase_profile", "sensors.yaml"),  # the device's view, its best baseline
    ],
)
def test_a_residual_on_a_baseline_adds_to_that_baseline(mirror, authority, base, config):
    """``residual_base: lagrange_pd`` (or ``phase_profile``): the envs apply the residual plus
    the baseline.

    A zero residual walks exactly as the ``lagrange_pd`` baseline of the evaluation (its own
    ``predict``, at each step's raw observation); a non-zero one as that baseline's action plus
    the residual (seen through the mirror, when on) times ``train.residual_authority``,
    clipped, in training and in evaluation alike. The envs' compiled step has no base of its
    own then.
    """
    overrides = [f"train.residual_base={base}", "train.vec_env=dummy"]
    overrides += [f"train.mirror={str(mirror).lower()}"]
    if authority != 1.0:
        overrides += [f"train.residual_authority={authority}"]
    run = load_run_config(ROOT / "configs" / config, overrides)
    assert base_torque_for(run) is None
    plain = ExoAssistEnv(run.env)
    baseline = build_baseline(base, run.env, plain.layout, run.baselines)
    walked = []

    class Fixed:
        """An 'agent' answering the residual of the loop below."""

        def predict(self, obs, state=None, episode_start=None, deterministic=False):
            return residual, None

    for residual in (np.zeros(4, np.float32), np.array([0.3, -0.2, 0.1, 0.5], np.float32)):
        venv = vec_env_for(run, 1, 7)
        assert venv.get_attr("_base_torque") == [None]
        obs = venv.reset()
        plain_obs, _ = plain.reset(seed=7)
        for _ in range(40):
            seen = venv.mirror.observations(plain_obs) if mirror else plain_obs
            np.testing.assert_array_equal(obs[0], seen)
            base, _ = baseline.predict(plain_obs)
            applied = venv.mirror.actions(residual, plain_obs) if mirror else residual
            obs, *_ = venv.step(residual[None])
            total = residual_actions(applied[None] * np.float32(authority), base[None])[0]
            mirrored = venv.mirror if mirror else None
            policy = TrainedPolicy(Fixed(), None, baseline, mirrored, authority)  # type: ignore[arg-type]
            np.testing.assert_array_equal(policy.predict(plain_obs)[0], total)  # evaluation
            plain_obs, *_ = plain.step(total)
        venv.close()
        walked.append(plain_obs)
    assert not np.array_equal(*walked)  # the residual reached the motors


def test_a_softer_base_is_the_pd_at_a_fraction_of_its_gains():
    """train.residual_pd_scale: the base (training and evaluation alike) is feedforward + PD
    with the tuned gains scaled, the same controller as that baseline built with them."""
    scale = 0.25
    run = load_run_config(ROOT / "configs/base.yaml", [f"train.residual_pd_scale={scale}"])
    env = ExoAssistEnv(run.env)
    base = feedforward_for(run, env)
    pd = run.baselines.pd
    softer = pd.model_copy(update={k: scale * v for k, v in pd.model_dump().items()})
    expected = build_baseline(
        "lagrange_pd", run.env, env.layout, run.baselines.model_copy(update={"pd": softer})
    )
    full = build_baseline("lagrange_pd", run.env, env.layout, run.baselines)
    obs, _ = env.reset(seed=3)
    moved = False
    for _ in range(30):
        np.testing.assert_array_equal(base.predict(obs)[0], expected.predict(obs)[0])
        moved |= not np.array_equal(base.predict(obs)[0], full.predict(obs)[0])
        obs, *_ = env.step(base.predict(obs)[0])
    assert moved
    with pytest.raises(ValueError, match=r"residual_pd_scale 0\.5 scales the PD"):
        RunConfig(train={"residual_base": "lagrange", "residual_pd_scale": 0.5})


def test_an_authority_needs_the_base_it_scales():
    with pytest.raises(
        ValueError,
        match=r"residual_authority 0\.5 scales a residual on lagrange_pd or phase_profile",
    ):
        RunConfig(train={"residual_base": "lagrange", "residual_authority": 0.5})
    assert RunConfig(train={"residual_base": "phase_profile", "residual_authority": 0.5})


@pytest.mark.parametrize(
    ("phase", "torque", "message"),
    [
        (np.array([0.0, 0.5]), np.zeros((2, 2)), "from 0 to 1"),
        (np.array([0.0, 0.6, 0.5, 1.0]), np.zeros((4, 2)), "from 0 to 1"),
        (np.array([0.0, 1.0]), np.zeros((3, 2)), "n >= 2"),
        (np.array([0.0, 1.0]), np.array([[1.0, 0.0], [2.0, 0.0]]), "periodic"),
        (np.array([0.0, 1.0]), np.array([[np.nan, 0.0], [np.nan, 0.0]]), "finite"),
    ],
)
def test_a_bad_table_is_refused(phase, torque, message):
    with pytest.raises(ValueError, match=message):
        PhaseTorque(phase, torque)
