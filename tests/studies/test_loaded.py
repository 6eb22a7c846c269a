"""The loaded legs' torques (exo_rl.studies.loaded): MuJoCo inverse dynamics with the ground
reaction, checked against exo_rl.robot.dynamics and the D-H kinematics computed in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig, GaitConfig, SupportConfig, WearerConfig
from exo_rl.names import SIDES
from exo_rl.robot.dynamics import inverse_dynamics
from exo_rl.robot.kinematics import clinical_from_dh, dh_from_clinical, joint_positions
from exo_rl.robot.legs import combined_leg
from exo_rl.sim.plan import foot_geometry, reference_gait
from exo_rl.studies.loaded import LoadedCycle, loaded_cycle, weight_share

RIGHT = SIDES.index("right")
PAPER_WEARER_CONFIG = WearerConfig(height_m=1.80, mass_kg=75.16, table="opensim_gait2354")


def _cfg(preset: str = "paper", bws: float = 0.0, **wearer: float) -> EnvConfig:
    w = PAPER_WEARER_CONFIG.model_copy(update=wearer)
    return EnvConfig(
        wearer=w,
        support=SupportConfig(mode="overground", body_weight_support=bws),
        gait=GaitConfig(preset=preset),
    )


@pytest.fixture(scope="module")
def paper_cycle() -> tuple[EnvConfig, LoadedCycle]:
    cfg = _cfg("paper")  # no ankle curve: the ankle stays neutral, shank + foot one link
    return cfg, loaded_cycle(cfg, n_samples=200)


def test_weight_shares_add_up_and_follow_the_phases() -> None:
    toe_off = 0.64
    phase = np.linspace(0.0, 1.0, 1001)
    right, left = weight_share(phase, toe_off), weight_share(phase - 0.5, toe_off)
    np.testing.assert_allclose(right + left, 1.0, atol=1e-12)
    assert np.all(right[(phase > 0.14 + 1e-9) & (phase < 0.5)] == 1.0)  # single stance
    assert np.all(right[phase > toe_off] == 0.0)  # swing
    assert np.max(np.abs(np.diff(right))) < 0.01  # no jumps
    with pytest.raises(ValueError, match="toe_off_phase must lie in"):
        weight_share(phase, 0.4)


def _dh_state(cycle: LoadedCycle) -> tuple[np.ndarray, ...]:
    q, qd = cycle.q[:, RIGHT], cycle.qd[:, RIGHT]
    gait = reference_gait(_cfg("paper"))
    qdd = gait.state(cycle.time_s, "right").qdd
    return tuple(dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (q[:, :2], qd[:, :2], qdd))


def test_swing_torques_equal_the_two_link_lagrange_torques(
    paper_cycle: tuple[EnvConfig, LoadedCycle],
) -> None:
    cfg, cycle = paper_cycle
    leg = combined_leg(wearer_body(cfg.wearer), exo_links(cfg.exo))
    lagrange = clinical_from_dh(inverse_dynamics(leg, *_dh_state(cycle)))
    swing = ~cycle.stance[:, RIGHT]
    assert swing.sum() > 50
    np.testing.assert_allclose(cycle.torque_nm[swing, RIGHT, :2], lagrange[swing], atol=1e-9)


def test_stance_torques_equal_lagrange_less_the_ground_reaction_moment(
    paper_cycle: tuple[EnvConfig, LoadedCycle],
) -> None:
    """The same ground-reaction model computed in numpy in the D-H plane (a centre of pressure
    rolling from heel to toe, pointing at the hip, vertical part = share x supported weight):
    checks MuJoCo's frames, mj_applyFT and the sign of the subtraction, not the model itself."""
    cfg, cycle = paper_cycle
    wearer = wearer_body(cfg.wearer)
    seg = anth.segment_parameters(wearer)
    feet = foot_geometry(seg, wearer.height_m)
    gait = reference_gait(cfg)
    q_dh, qd_dh, qdd_dh = _dh_state(cycle)
    lengths = (seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m)
    theta = np.concatenate([q_dh, np.zeros((q_dh.shape[0], 1))], axis=1)
    points = joint_positions(theta, lengths)  # hip, knee, ankle, sole (x0 down, y0 forward)
    phase = gait.phase(cycle.time_s)
    along = feet.heel_x_m + (feet.toe_x_m - feet.heel_x_m) * phase / gait.toe_off_phase
    c = theta.sum(axis=1)
    down, forward = np.stack([np.cos(c), np.sin(c)], -1), np.stack([-np.sin(c), np.cos(c)], -1)
    cop = points[:, 2] + seg.ankle_height_m * down + along[:, None] * forward
    vertical = weight_share(phase, gait.toe_off_phase) * cycle.supported_weight_n
    to_hip = points[:, 0] - cop
    force = vertical[:, None] * to_hip / -to_hip[:, :1]  # up (-x0) component = vertical
    arms = [cop - points[:, j] for j in (0, 1)]  # from hip and from knee
    moments = np.stack([r[:, 0] * force[:, 1] - r[:, 1] * force[:, 0] for r in arms], axis=-1)
    leg = combined_leg(wearer, exo_links(cfg.exo))
    expected = clinical_from_dh(inverse_dynamics(leg, q_dh, qd_dh, qdd_dh) - moments)
    stance = cycle.stance[:, RIGHT]
    np.testing.assert_allclose(cycle.torque_nm[stance, RIGHT, :2], expected[stance], atol=1e-8)
    grf = cycle.grf_n[stance, RIGHT]
    np.testing.assert_allclose(grf[:, 1], vertical[stance], rtol=1e-12)
    assert np.abs(moments[stance]).max() > 50.0  # the ground reaction matters in stance


def test_more_support_lowers_stance_torque_and_leaves_swing_alone() -> None:
    low, high = (loaded_cycle(_cfg("opensim_refit", bws), n_samples=120) for bws in (0.0, 0.4))
    for side in range(2):
        st = low.stance[:, side]
        swing_low = np.abs(low.torque_nm[~st, side, :2]).max(axis=0)
        swing_high = np.abs(high.torque_nm[~st, side, :2]).max(axis=0)
        np.testing.assert_allclose(swing_low, swing_high, rtol=1e-12)
        knee_ankle_low = np.abs(low.torque_nm[st, side, 1:]).max(axis=0)
        knee_ankle_high = np.abs(high.torque_nm[st, side, 1:]).max(axis=0)
        assert np.all(knee_ankle_high < knee_ankle_low)
    assert high.supported_weight_n == pytest.approx(0.6 * low.supported_weight_n)


def test_a_heavier_wearer_needs_more_torque() -> None:
    light, heavy = (
        loaded_cycle(_cfg("opensim_refit", mass_kg=m), n_samples=120) for m in (60.0, 95.0)
    )
    for part in (light, heavy):
        assert part.torque_nm.shape == (120, 2, 3)
    for stance in (True, False):
        mask = light.stance[:, RIGHT] == stance
        peak_light = np.abs(light.torque_nm[mask, RIGHT, :2]).max(axis=0)
        peak_heavy = np.abs(heavy.torque_nm[mask, RIGHT, :2]).max(axis=0)
        assert np.all(peak_heavy > peak_light)
