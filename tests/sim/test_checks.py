"""The config rules that need the body's or the model's numbers (exo_rl.sim.checks)."""

from __future__ import annotations

import pytest

from exo_rl.body.exo import fitting_height_range
from exo_rl.config.env import EnvConfig, SimConfig, WearerConfig
from exo_rl.config.loader import ConfigError
from exo_rl.sim.checks import (
    check_env,
    corner_envs,
    env_problems,
    fit_problems,
    stability_problems,
)


def test_the_default_env_breaks_no_rule():
    assert env_problems(EnvConfig()) == []
    check_env(EnvConfig(), "x.yaml")


def test_a_wearer_who_does_not_fit_is_named_with_the_statures_that_do():
    low, high = fitting_height_range()
    (line,) = fit_problems(EnvConfig(wearer=WearerConfig(height_m=high + 0.02)))
    assert line.startswith(f"env.wearer.height_m: got {high + 0.02}")
    assert f"{low:.3f}-{high:.3f} m" in line and "shank length" in line
    assert fit_problems(EnvConfig(wearer=WearerConfig(height_m=high))) == []
    assert fit_problems(EnvConfig(wearer=WearerConfig(height_m=low))) == []


def test_a_table_and_sex_no_stature_fits_is_named_by_the_sex():
    (line,) = fit_problems(EnvConfig(wearer=WearerConfig(sex="female")), at="evaluation.env")
    assert line.startswith("evaluation.env.wearer.sex: got 'female'; with evaluation.env.wearer")


@pytest.mark.parametrize(
    ("integrator", "timestep_s", "holds"),
    [("Euler", 0.02, False), ("RK4", 0.02, False), ("implicitfast", 0.02, False),
     ("implicitfast", 0.002, True), ("Euler", 0.002, True), ("RK4", 0.004, True)],
)  # fmt: skip
def test_a_step_that_cannot_hold_the_model_is_named(integrator, timestep_s, holds):
    env = EnvConfig(sim=SimConfig(integrator=integrator, timestep_s=timestep_s))
    problems = stability_problems(env)
    assert (problems == []) == holds
    if not holds:
        assert problems[0].startswith(f"env.sim.timestep_s: {timestep_s:g} s with env.sim")


def test_check_env_raises_every_problem_naming_the_source():
    env = EnvConfig(sim=SimConfig(integrator="Euler", timestep_s=0.02))
    with pytest.raises(ConfigError, match=r"^mine\.yaml: env\.sim\.timestep_s"):
        check_env(env, "mine.yaml")


def _drawing(thigh, shank=(1.0, 1.0), height=(1.60, 1.74)):
    return EnvConfig(
        wearer=WearerConfig(height_m=height, thigh_length_scale=thigh, shank_length_scale=shank)
    )


def test_drawn_proportions_need_half_of_the_draws_to_fit():
    assert fit_problems(_drawing((0.88, 1.04), (0.94, 1.04))) == []  # 63 % fit
    (line,) = fit_problems(_drawing((0.80, 0.95)))
    assert line.startswith("env.wearer.thigh_length_scale: got [0.8, 0.95], shank_length_scale")
    # a thigh of 0.2425 H x s fits from 0.375 m: H s >= 1.546 m, 17 % of the box
    assert "'de_leva_1996' (male) the exoskeleton fits 17% of the wearers drawn" in line
    assert "at least 50% must fit" in line


def test_fixed_proportions_must_fit_at_every_stature():
    low, _ = fitting_height_range("de_leva_1996", "male", 0.95, 1.0)
    (line,) = fit_problems(_drawing((0.95, 0.95)))
    assert line.startswith("env.wearer.height_m: got [1.6, 1.74]; with env.wearer.table")
    assert f"fits statures {low:.3f}-" in line and "thigh length" in line
    assert fit_problems(_drawing((0.95, 0.95), height=(low + 0.001, 1.74))) == []


def test_the_stability_corners_are_the_wearers_the_exoskeleton_fits():
    env = _drawing((0.88, 1.04), (0.94, 1.04))
    corners = corner_envs(env)
    # of the 8 ends of stature x thigh x shank, the thigh (0.2425 H s) is too short at 0.88 and
    # the shank (0.2493 H s) too long at 1.74 m x 1.04
    scales = {(c.wearer.height_m, c.wearer.thigh_length_scale, c.wearer.shank_length_scale)
              for c in corners}  # fmt: skip
    assert scales == {(1.6, 1.04, 0.94), (1.6, 1.04, 1.04), (1.74, 1.04, 0.94)}
    assert stability_problems(env) == []
