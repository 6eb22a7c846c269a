"""Wearers drawn per episode: the draws, their resolution, and the checks over every draw."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from exo_rl.config.draw import RESOLUTION, centre_env, draw_env, drawn_keys, require_fixed
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.sim.checks import check_env, corner_envs

ROOT = Path(__file__).resolve().parents[2]
DRAWN = EnvConfig(
    wearer={"height_m": (1.6, 1.7), "mass_kg": None, "bmi_kg_m2": (20.0, 26.0)},
    support={"mode": ("treadmill", "overground"), "body_weight_support": (0.2, 0.4)},
    gait={"stride_time_s": (1.1, 1.6)},
)


def test_a_fixed_config_draws_nothing_and_is_its_own_episode():
    rng = np.random.default_rng(3)
    state = rng.bit_generator.state
    cfg = EnvConfig()
    assert draw_env(cfg, rng) is cfg and centre_env(cfg) is cfg
    assert rng.bit_generator.state == state  # a fixed config's episodes are as before
    assert drawn_keys(cfg) == ()


def test_draws_lie_in_their_ranges_on_their_resolution():
    rng = np.random.default_rng(0)
    episodes = [draw_env(DRAWN, rng) for _ in range(300)]
    heights = np.array([e.wearer.height_m for e in episodes])
    masses = np.array([e.wearer.mass_kg for e in episodes])
    assert heights.min() >= 1.6 and heights.max() <= 1.7 and np.ptp(heights) > 0.08
    np.testing.assert_allclose(heights / RESOLUTION["height_m"], np.round(heights / 1e-3))
    bmi = masses / heights**2
    assert bmi.min() >= 20.0 - 0.05 and bmi.max() <= 26.0 + 0.05  # mass rounded to 100 g
    assert {e.support.mode for e in episodes} == {"treadmill", "overground"}
    strides = [e.gait.stride_time_s for e in episodes]
    assert min(strides) >= 1.1 and max(strides) <= 1.6
    for e in episodes:
        require_fixed(e, "a test")
        assert e.wearer.bmi_kg_m2 is None


def test_the_centre_is_the_midpoints_and_first_choices():
    centre = centre_env(DRAWN)
    assert centre.wearer.height_m == pytest.approx(1.65)
    assert centre.wearer.mass_kg == pytest.approx(23.0 * 1.65**2, abs=0.05)
    assert centre.support.mode == "treadmill"
    assert centre.gait.stride_time_s == pytest.approx(1.35)


def test_what_needs_one_episode_refuses_a_drawing_config():
    with pytest.raises(ValueError, match=r"wearer\.height_m.*draw_env"):
        require_fixed(DRAWN, "the model")
    with pytest.raises(ValueError, match=r"wearer\.height_m"):
        from exo_rl.body.anthropometry import wearer_body

        wearer_body(DRAWN.wearer)


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        (
            "env.wearer.height_m=[1.6, 1.8]",
            "env.wearer.height_m: got [1.6, 1.8]; with env.wearer.table 'de_leva_1996'",
        ),
        (
            "env.wearer.sex=[male, female]",
            "env.wearer.sex: got 'female'; with env.wearer.table 'de_leva_1996'",
        ),
        ("env.wearer.height_m=[1.8, 1.6]", "env.wearer.height_m: got [1.8, 1.6]; expected"),
        ("env.wearer.bmi_kg_m2=25", "set one of mass_kg and bmi_kg_m2"),
        ("env.support.mode=[treadmill, treadmill]", "must be non-empty and distinct"),
    ],
)
def test_every_draw_must_fit_and_the_error_names_the_key(override, expected):
    with pytest.raises(ConfigError) as error:
        run = load_run_config(ROOT / "configs" / "base.yaml", [override])
        check_env(run.env, "base.yaml")
    assert expected in str(error.value)


def test_the_corners_cover_every_end_and_choice():
    base = load_run_config(ROOT / "configs" / "base.yaml").env
    corners = corner_envs(base)
    # stature, mass, support and stride: 2 ends each; 2 tables, 1 sex, 2 modes
    assert len(corners) == 2**4 * 2 * 1 * 2
    assert {c.wearer.height_m for c in corners} == {1.6, 1.74}
    assert {c.support.mode for c in corners} == {"treadmill", "overground"}


def test_a_range_of_motion_bound_may_be_drawn():
    from exo_rl.body.impairment import sample_impairment
    from exo_rl.config.impairment import ImpairmentConfig

    cfg = ImpairmentConfig(knee={"rom_deg": (0.0, (30.0, 50.0))})
    rng = np.random.default_rng(0)
    his = [np.degrees(sample_impairment(cfg, rng).knee.rom_rad[1]) for _ in range(200)]
    assert min(his) >= 30.0 and max(his) <= 50.0 and np.ptp(his) > 15.0
    assert {np.degrees(sample_impairment(cfg, rng).knee.rom_rad[0]) for _ in range(5)} == {0.0}
    assert "impairment.knee.rom_deg" in drawn_keys(EnvConfig(impairment=cfg))
    with pytest.raises(ValueError, match="every lower bound drawn must lie below"):
        ImpairmentConfig(knee={"rom_deg": ((0.0, 40.0), (30.0, 50.0))})
