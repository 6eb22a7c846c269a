"""Baselines on the gait phase a device estimates: what the wrapped controller is shown, and
that it still walks the wearer."""

import math

import numpy as np
import pytest
from conftest import ROOT

from exo_rl.config.loader import load_run_config
from exo_rl.control.baselines import FeedforwardPD
from exo_rl.control.estimated_phase import OnEstimatedPhase
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.evaluation.rollout import record_episode
from exo_rl.training.residual import feedforward_for

SPECIALIST = ROOT / "configs" / "specialist.yaml"


def test_the_controller_sees_the_estimated_phase_and_the_devices_reference():
    run = load_run_config(SPECIALIST)
    env = ExoAssistEnv(run.env)
    pd = build_baseline("lagrange_pd", run.env, env.layout, run.baselines)
    device = OnEstimatedPhase(pd, run.env, env.layout)
    layout, phase_errors, reference_errors = env.layout, [], []
    replaced = ("gait_phase_sin_cos", "reference_angle_rad")
    obs, _ = env.reset(seed=3)
    for step in range(300):  # the PD walks on the simulator's phase; the device's view beside
        seen = device.seen(obs, start=step == 0)
        for name in (n for n in layout.slices if n not in replaced):
            np.testing.assert_array_equal(layout.part(seen, name), layout.part(obs, name))
        if step * env.dt >= 2.0:
            true_phase = math.atan2(*layout.part(obs, "gait_phase_sin_cos")) / (2 * math.pi)
            sin, cos = layout.part(seen, "gait_phase_sin_cos")
            error = (math.atan2(sin, cos) / (2 * math.pi) - true_phase + 0.5) % 1.0 - 0.5
            phase_errors.append(error)
            reference_errors.append(
                layout.part(seen, "reference_angle_rad") - layout.part(obs, "reference_angle_rad")
            )
        action, _ = pd.predict(obs[None])
        obs, _, terminated, _, _ = env.step(action[0])
        assert not terminated
    assert np.sqrt(np.mean(np.square(phase_errors))) < 0.02  # measured 0.9 %
    assert np.degrees(np.sqrt(np.mean(np.square(reference_errors)))) < 3.0  # measured 1.6°


def test_the_phase_profile_walks_as_well_on_the_estimated_phase():
    results = {}
    for phase in ("simulator", "estimated"):
        run = load_run_config(SPECIALIST, [f"baselines.phase={phase}"])
        env = ExoAssistEnv(run.env)
        controller = build_baseline("phase_profile", run.env, env.layout, run.baselines)
        assert isinstance(controller, OnEstimatedPhase) == (phase == "estimated")
        record = record_episode(env, controller, seed=0)
        m = episode_metrics(record)
        assert not m["episode"]["failure"], phase
        leg = m["legs"][record.impaired_side]
        results[phase] = np.array([leg[j]["tracking_rmse_deg"] for j in ("hip", "knee")])
    # measured 1.69 / 6.84 deg against 1.75 / 7.27 deg on the simulator's phase
    assert np.all(results["estimated"] <= 1.2 * results["simulator"])


def test_one_observation_at_a_time_and_the_residual_base_keeps_the_observations_phase():
    run = load_run_config(SPECIALIST, ["baselines.phase=estimated"])
    env = ExoAssistEnv(run.env)
    controller = build_baseline("lagrange_pd", run.env, env.layout, run.baselines)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="one observation at a time"):
        controller.predict(np.stack([obs, obs]))
    assert isinstance(feedforward_for(run, env), FeedforwardPD)
