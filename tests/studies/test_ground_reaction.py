"""The ground-reaction measure: the trial's body weight and the walk's momentum balance."""

import re

import numpy as np
import pytest
from conftest import run_module

from exo_rl.config.env import EnvConfig
from exo_rl.studies.ground_reaction import (
    N_PHASE,
    SETTLE_S,
    comparison,
    healthy_overground,
    record_walk,
    trial_peak_torques,
    trial_reactions,
    walk_peak_torques,
    walk_reactions,
)


def _osim_mass_kg(opensim_dir):
    text = (opensim_dir / "gait2354_simbody.osim").read_text()
    return sum(float(m) for m in re.findall(r"<mass>\s*([-\d.eE+]+)\s*</mass>", text))


def test_the_trials_weight_from_its_stride_is_its_models_mass(opensim_dir):
    """The stride's mean vertical force (the weight, by momentum) against the .osim's masses."""
    trial = trial_reactions(opensim_dir)
    assert trial.weight_n == pytest.approx(_osim_mass_kg(opensim_dir) * 9.81, rel=0.05)
    for feet in trial.feet.values():
        assert feet.vertical.shape[1] == N_PHASE and feet.vertical.shape[0] >= 1
        # A person: two humps near 1.1 BW, braking then propulsion of about 0.15-0.2 BW.
        assert 1.0 < np.max(feet.vertical) <= feet.peak_vertical[0] < 1.3
        assert np.min(feet.anterior) < -0.1 and np.max(feet.anterior) > 0.1
        assert np.argmin(feet.anterior[0]) < np.argmax(feet.anterior[0])
        assert 0.55 < feet.stance_fraction[0] < 0.7


@pytest.fixture(scope="module")
def walk():
    return record_walk(healthy_overground(), 8.0)


def test_the_walks_feet_carry_its_weight_over_whole_strides(walk):
    """Momentum balance: the vertical impulse of the contact forces is the weight's."""
    keep = walk.time_s >= SETTLE_S
    total = walk.force_n[keep][:, :, 1].sum(axis=1)
    assert np.mean(total) == pytest.approx(walk.weight_n, rel=0.03)
    assert np.all(walk.force_n[..., 1] >= -1e-6)  # the floor pushes, never pulls


def test_the_walks_cycles_start_at_the_reference_heel_strikes(walk):
    reactions = walk_reactions(walk)
    span = walk.time_s[-1] - SETTLE_S
    for feet in reactions.feet.values():
        whole = int(span / walk.period_s)  # whole cycles in the window, one fewer with a lag
        assert feet.vertical.shape[1] == N_PHASE and feet.vertical.shape[0] in (whole - 1, whole)
        assert feet.vertical[:, 0].max() < feet.peak_vertical.max()
        assert np.all((feet.stance_fraction > 0.4) & (feet.stance_fraction < 0.8))
    assert reactions.pelvis_speed is not None and np.all(reactions.pelvis_speed > 0.0)


def test_the_comparison_reports_every_figure(walk, opensim_dir):
    figures = comparison(walk_reactions(walk), trial_reactions(opensim_dir))
    for side in ("left", "right"):
        for name in (
            "vertical_rms_bw",
            "vertical_peak_bw",
            "braking_peak_bw",
            "propulsion_peak_bw",
        ):
            assert np.isfinite(figures[f"{side}_{name}"])
    assert 0.0 < figures["pelvis_speed_variation"] < 1.0


def test_the_command_prints_the_figures_and_writes_the_plot(tmp_path, opensim_dir):
    result = run_module(
        "exo_rl.studies.ground_reaction", "--data", str(opensim_dir), "--out", str(tmp_path)
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert "left_vertical_rms_bw" in result.stdout and "pelvis_speed_variation" in result.stdout
    assert (tmp_path / "ground_reactions.png").stat().st_size > 10_000
    short = run_module("exo_rl.studies.ground_reaction", "--seconds", "3", "--out", str(tmp_path))
    assert short.returncode == 2 and "--seconds must be" in short.stderr


def test_each_change_of_v0_brings_the_walk_closer_to_the_trial(opensim_dir):
    """v0's walk, then its support synergy's rolling centre of pressure, then phase shares."""
    trial = trial_reactions(opensim_dir)
    cfg = healthy_overground(EnvConfig(version=0))
    rolling = cfg.model_copy(
        update={"support": cfg.support.model_copy(update={"centre_of_pressure": "rolling"})}
    )
    sole = comparison(walk_reactions(record_walk(cfg, 8.0)), trial)
    rolled = comparison(walk_reactions(record_walk(rolling, 8.0)), trial)
    for side in ("left", "right"):
        assert rolled[f"{side}_vertical_rms_bw"] < sole[f"{side}_vertical_rms_bw"] - 0.1
        assert rolled[f"{side}_vertical_peak_bw"] < sole[f"{side}_vertical_peak_bw"] / 1.5
    assert rolled["pelvis_speed_variation"] < 0.1 < sole["pelvis_speed_variation"]
    # The weight passed from foot to foot with the phase as well (support.weight_share).
    phased = rolling.model_copy(
        update={"support": rolling.support.model_copy(update={"weight_share": "phase"})}
    )
    both = comparison(walk_reactions(record_walk(phased, 8.0)), trial)
    for side in ("left", "right"):
        assert both[f"{side}_vertical_rms_bw"] < rolled[f"{side}_vertical_rms_bw"] - 0.05


def test_v1s_walk_meets_issue_13s_goals(walk, opensim_dir):
    """The healthy wearer overground against the trial: the vertical reaction within 0.15 BW
    RMS, its peak at most 1.3 BW, braking then propulsion, the pelvis's forward speed within
    ±10 % over a stride, the contact walk's peak hip torque at most 1.5x the trial's."""
    figures = comparison(walk_reactions(walk), trial_reactions(opensim_dir))
    for side in ("left", "right"):
        assert figures[f"{side}_vertical_rms_bw"] <= 0.15
        assert figures[f"{side}_vertical_peak_bw"] <= 1.3
        assert figures[f"{side}_braking_peak_bw"] < -0.1
        assert figures[f"{side}_propulsion_peak_bw"] > 0.1
    assert figures["pelvis_speed_variation"] <= 0.10
    hip_knee = walk_peak_torques(healthy_overground(), 8.0)
    assert np.max(hip_knee[:, 0]) <= 1.5 * np.max(trial_peak_torques(opensim_dir)[:, 0])


def test_peak_joint_torques_of_the_trial_and_of_the_walk(opensim_dir):
    """The trial's inverse dynamics: adult walking peaks of about 0.7-1.2 N·m/kg at hip and
    knee (Winter, Biomechanics and Motor Control of Human Movement, 4th ed., ch. 5)."""
    trial = trial_peak_torques(opensim_dir)
    mass = trial_reactions(opensim_dir).weight_n / 9.81
    assert np.all((trial / mass > 0.5) & (trial / mass < 1.5))
    walk = walk_peak_torques(healthy_overground(), 6.0)
    assert walk.shape == (2, 2) and np.all(np.isfinite(walk)) and np.all(walk > 10.0)


def test_the_walk_at_the_envs_control_step_samples_each_control_step():
    samples = record_walk(healthy_overground(), 3.0, env_control=True)
    cfg = EnvConfig()
    n = round(3.0 / cfg.sim.control_dt_s)
    assert samples.time_s.shape == (n,) and samples.force_n.shape == (n, 2, 2)
    # each sample is its control step's last physics step
    expected = (np.arange(n) + 1) * cfg.sim.control_dt_s - cfg.sim.timestep_s
    np.testing.assert_allclose(samples.time_s, expected, rtol=0, atol=1e-12)
    assert np.all(samples.force_n[..., 1] >= -1e-6) and samples.force_n[..., 1].max() > 100.0
