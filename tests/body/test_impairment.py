import math

import numpy as np
import pytest

from exo_rl.body.impairment import (
    ROM_STIFFNESS_NM_PER_RAD,
    JointImpairment,
    healthy,
    sample_impairment,
)
from exo_rl.config.impairment import ImpairmentConfig, JointImpairmentConfig
from exo_rl.envs.wearer_control import resistance_torque


def resistance_torques(impairment, q, qd):
    """The compiled resistance torque (what the env's step runs) of one joint's impairment."""
    lo, hi = (-math.inf, math.inf) if impairment.rom_rad is None else impairment.rom_rad
    return resistance_torque(
        q,
        qd,
        impairment.spasticity_nm_s_per_rad,
        impairment.spasticity_threshold_rad_s,
        float(impairment.spasticity_direction),
        lo,
        hi,
        ROM_STIFFNESS_NM_PER_RAD,
    )


def test_fixed_config_samples_its_values_on_the_configured_side():
    cfg = ImpairmentConfig(side="right")
    sample = sample_impairment(cfg, np.random.default_rng(0))
    assert sample.side == "right"
    assert sample.strength("right", "knee") == cfg.knee.strength[0]
    assert sample.strength("left", "knee") == 1.0  # the other leg is healthy


def test_ranges_and_random_side_are_drawn_from_the_generator():
    cfg = ImpairmentConfig(
        side="random", knee=JointImpairmentConfig(strength=(0.2, 0.6)), hip=JointImpairmentConfig()
    )
    draws = [sample_impairment(cfg, np.random.default_rng(s)) for s in range(200)]
    strengths = np.array([d.knee.strength for d in draws])
    assert 0.2 <= strengths.min() < 0.25 and 0.55 < strengths.max() <= 0.6
    assert {d.side for d in draws} == {"left", "right"}
    again = [sample_impairment(cfg, np.random.default_rng(s)) for s in range(200)]
    assert again == draws  # same seed, same episode


def test_spasticity_resists_fast_motion_only():
    joint = JointImpairment(spasticity_nm_s_per_rad=2.0, spasticity_threshold_rad_s=1.0)
    assert resistance_torques(joint, 0.3, 0.5) == 0.0
    assert resistance_torques(joint, 0.3, 3.0) == pytest.approx(-4.0)
    assert resistance_torques(joint, 0.3, -3.0) == pytest.approx(4.0)


def test_reduced_range_pushes_back_beyond_its_bounds():
    joint = JointImpairment(rom_rad=(0.0, math.radians(30.0)))
    assert resistance_torques(joint, math.radians(20.0), 0.0) == 0.0
    beyond = math.radians(35.0)
    expected = -ROM_STIFFNESS_NM_PER_RAD * (beyond - math.radians(30.0))
    assert resistance_torques(joint, beyond, 0.0) == pytest.approx(expected)
    assert resistance_torques(joint, -0.1, 0.0) == pytest.approx(ROM_STIFFNESS_NM_PER_RAD * 0.1)


def test_healthy_has_full_strength_everywhere():
    h = healthy()
    for side in ("left", "right"):
        for joint in ("hip", "knee", "ankle"):
            assert h.strength(side, joint) == 1.0
            assert resistance_torques(h.joint(side, joint), 1.0, 50.0) == 0.0


def test_spasticity_can_resist_one_direction_only():
    quadriceps = JointImpairment(
        spasticity_nm_s_per_rad=2.0, spasticity_threshold_rad_s=1.0, spasticity_direction=1
    )
    assert resistance_torques(quadriceps, 0.3, 3.0) == pytest.approx(-4.0)  # flexing: resisted
    assert resistance_torques(quadriceps, 0.3, -3.0) == 0.0  # extending: free
    cfg = ImpairmentConfig(knee=JointImpairmentConfig(spasticity_direction="extension"))
    assert sample_impairment(cfg, np.random.default_rng(0)).knee.spasticity_direction == -1
