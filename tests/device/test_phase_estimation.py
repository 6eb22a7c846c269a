"""The device's gait-phase estimator against the truth: the reference gait it was set to, a
wearer walking faster than that, and the env's own clock while a controller assists."""

import math

import numpy as np
import pytest
from conftest import ROOT

from exo_rl.config.env import SimConfig
from exo_rl.config.loader import load_run_config
from exo_rl.control.estimated_phase import device_estimator
from exo_rl.control.registry import build_baseline
from exo_rl.device.phase_estimation import PhasePortrait
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, SIDES
from exo_rl.sim.plan import reference_gait

DT = SimConfig().control_dt_s
HIPS = [len(JOINTS) * s + JOINTS.index("hip") for s in range(len(SIDES))]  # in joint_angle_rad


def _error(estimate: float, truth: float) -> float:
    return (estimate - truth + 0.5) % 1.0 - 0.5


def _ideal_walk(device: GaitReference, walker: GaitReference, seconds: float, start: float):
    """Errors of an estimator set to ``device`` while ``walker``'s reference is walked."""
    estimator, errors = PhasePortrait(device, DT), []
    for k in range(int(seconds / DT)):
        phase = (start + k * DT / walker.period_s) % 1.0
        q = np.array([walker.state_at_phase(phase, side).q[0] for side in SIDES])
        contact = np.array([walker.in_stance((phase - 0.5) % 1.0), walker.in_stance(phase)])
        errors.append(_error(estimator.update(q, contact.astype(float)), phase))
    return np.asarray(errors), estimator


def test_on_the_reference_itself_the_phase_is_found_within_half_a_percent():
    gait = reference_gait(load_run_config(ROOT / "configs" / "specialist.yaml").env)
    for start in (0.0, 0.3, 0.77):
        errors, estimator = _ideal_walk(gait, gait, 20.0, start)
        assert np.sqrt(np.mean(errors[-500:] ** 2)) < 0.005, start
        # every heel strike seen, no bounce counted: the strikes in 20 s from this start
        walked = start + np.arange(int(20.0 / DT)) * DT / gait.period_s
        expected = [int(np.sum(np.diff(np.floor(walked - offset)) > 0)) for offset in (0.5, 0.0)]
        assert estimator.strikes.tolist() == expected, start


def test_a_wearer_faster_than_the_device_was_set_to_is_followed():
    env = load_run_config(ROOT / "configs" / "specialist.yaml").env
    device = reference_gait(env)
    faster = reference_gait(
        env.model_copy(update={"gait": env.gait.model_copy(update={"stride_time_s": 1.05})})
    )
    assert faster.period_s == pytest.approx(1.05)
    errors, _ = _ideal_walk(device, faster, 20.0, 0.4)
    assert np.sqrt(np.mean(errors[-500:] ** 2)) < 0.01
    # a clock at the set stride would drift by (1.235 / 1.05 - 1) of a cycle every stride


def test_a_contact_that_flickers_at_toe_off_is_no_heel_strike():
    gait = reference_gait(load_run_config(ROOT / "configs" / "specialist.yaml").env)
    estimator = PhasePortrait(gait, DT)
    q = np.array([gait.state_at_phase(0.0, side).q[0] for side in SIDES])
    pattern = [1.0] * 20 + [0.0] * 2 + [1.0] * 3 + [0.0] * 40 + [1.0] * 5  # flicker, swing, strike
    for c in pattern:
        estimator.update(q, np.array([1.0, c]))
    assert estimator.strikes.tolist() == [0, 1]


@pytest.mark.parametrize("config", ["specialist.yaml", "base.yaml"])
def test_in_the_env_assisted_the_estimate_follows_the_wearers_clock(config):
    run = load_run_config(ROOT / "configs" / config)
    env = ExoAssistEnv(run.env)
    controller = build_baseline("lagrange_pd", run.env, env.layout, run.baselines)
    layout, rms = env.layout, []
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        estimator = device_estimator(run.env, layout, obs, env.dt)
        errors = []
        for step in range(400):
            q = layout.part(obs, "joint_angle_rad")[HIPS]  # the thighs
            estimate = estimator.update(q, layout.part(obs, "foot_contact"))
            sin, cos = layout.part(obs, "gait_phase_sin_cos")
            if step * env.dt >= 2.0:  # after a stride
                errors.append(_error(estimate, (math.atan2(sin, cos) / (2 * math.pi)) % 1.0))
            action, _ = controller.predict(obs[None])
            obs, _, terminated, _, _ = env.step(action[0])
            assert not terminated
        rms.append(float(np.sqrt(np.mean(np.square(errors)))))
    assert max(rms) < 0.02, rms  # measured: 0.6-1.8 % of a cycle
