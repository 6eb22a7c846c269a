"""The config rules that need the body's or the model's numbers (exo_rl.sim.checks)."""

from __future__ import annotations

import pytest

from exo_rl.body.exo import fitting_height_range
from exo_rl.config.env import EnvConfig, SimConfig, WearerConfig
from exo_rl.config.loader import ConfigError
from exo_rl.sim.checks import check_env, env_problems, fit_problems, stability_problems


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
