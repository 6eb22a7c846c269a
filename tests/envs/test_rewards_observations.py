"""The reward terms and their sum (the compiled definitions in exo_rl.envs.rewards, on named
inputs), against the numpy oracles too; the observation layout."""

import numpy as np
import oracles
import pytest

from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs import rewards
from exo_rl.envs.observations import make_layout


def _inputs(**changes):
    base = dict(
        q=np.array([0.1, 0.5, -0.1, 0.2]),
        q_ref=np.array([0.1, 0.5, -0.1, 0.2]),
        joint_weights=np.array([1.0, 1.0, 3.0, 3.0]),
        tracking_sigma_rad=np.deg2rad(10.0),
        exo_torque_nm=np.array([10.0, 5.0, -20.0, 8.0]),
        design_limit_nm=np.array([60.0, 40.0, 60.0, 40.0]),
        peak_torque_nm=np.array([80.0, 60.0, 80.0, 60.0]),
        action=np.array([0.1, 0.0, -0.2, 0.1]),
        previous_action=np.array([0.1, 0.0, -0.2, 0.1]),
        wearer_torque_nm=np.array([30.0, 10.0, -40.0, 80.0]),
        capacity_nm=np.array([60.0, 40.0, 120.0, 70.0]),
        harm_band_rad=np.deg2rad([1.6, 3.6, 1.6, 3.6]),
        healthy=np.array([0.0, 0.0, 1.0, 1.0]),
        toe_height_m=np.array([0.0, 0.03]),
        mid_swing=np.array([0.0, 1.0]),
        clearance_margin_m=0.015,
    )
    base.update(changes)
    return oracles.RewardInputs(**base)


def _terms(x):
    """Every raw term by name, from the compiled functions."""
    w = x.joint_weights
    tracking_args = (x.q, x.q_ref, w, float(np.sum(w)), x.tracking_sigma_rad**2)
    torque = x.exo_torque_nm
    return {
        "tracking_exp": rewards.tracking_exp(*tracking_args),
        "design_limit_l1": rewards.design_limit_l1(torque, x.design_limit_nm),
        "design_limit_l2": rewards.design_limit_l2(torque, x.design_limit_nm),
        "effort_l2": rewards.effort_l2(torque, x.peak_torque_nm),
        "action_rate_l2": rewards.action_rate_l2(x.action, x.previous_action),
        "unused_capacity_l1": rewards.unused_capacity_l1(
            torque, x.peak_torque_nm, x.wearer_torque_nm, x.capacity_nm
        ),
        "healthy_harm_l2": rewards.healthy_harm_l2(x.q - x.q_ref, x.harm_band_rad, x.healthy),
        "toe_clearance_l1": rewards.toe_clearance_l1(
            x.toe_height_m, x.mid_swing, x.clearance_margin_m
        ),
        "toe_clearance_l2": rewards.toe_clearance_l2(
            x.toe_height_m, x.mid_swing, x.clearance_margin_m
        ),
    }


def _combine(terms, weights):
    """The reward and its weighted terms by name, from the compiled combine."""
    raw = np.array([terms[name] for name in TERM_NAMES])
    weighted = np.empty(len(TERM_NAMES))
    total = rewards.combine(raw, np.array([weights.get(n, 0.0) for n in TERM_NAMES]), weighted)
    return total, dict(zip(TERM_NAMES, weighted.tolist(), strict=True))


def test_the_terms_are_the_configs_terms():
    assert tuple(rewards.TERMS) == TERM_NAMES == tuple(_terms(_inputs()))


def test_terms_at_rest_on_the_reference():
    terms = _terms(_inputs())
    assert terms["tracking_exp"] == 1.0
    assert terms["design_limit_l2"] == 0.0
    assert terms["action_rate_l2"] == 0.0
    assert terms["effort_l2"] > 0.0


def test_tracking_falls_to_one_over_e_at_sigma_and_weighs_the_impaired_leg():
    sigma = np.deg2rad(10.0)
    all_off = _inputs(q=np.array([0.1, 0.5, -0.1, 0.2]) + sigma)
    assert _terms(all_off)["tracking_exp"] == pytest.approx(np.exp(-1.0))
    impaired_off = _inputs(q=np.array([0.1, 0.5, -0.1 + sigma, 0.2]))
    healthy_off = _inputs(q=np.array([0.1 + sigma, 0.5, -0.1, 0.2]))
    assert _terms(impaired_off)["tracking_exp"] < _terms(healthy_off)["tracking_exp"]


def test_design_limit_penalty_starts_at_the_limit_and_grows():
    at_limit = _inputs(exo_torque_nm=np.array([60.0, -40.0, 0.0, 0.0]))
    beyond = _inputs(exo_torque_nm=np.array([72.0, -40.0, 0.0, 0.0]))
    assert _terms(at_limit)["design_limit_l2"] == 0.0
    assert _terms(beyond)["design_limit_l2"] == pytest.approx((12.0 / 60.0) ** 2)
    assert _terms(at_limit)["design_limit_l1"] == 0.0
    assert _terms(beyond)["design_limit_l1"] == pytest.approx(12.0 / 60.0)
    # Linear: just above the limit it already costs in proportion (no free margin).
    just = _inputs(exo_torque_nm=np.array([60.6, -40.0, 0.0, 0.0]))
    assert _terms(just)["design_limit_l1"] == pytest.approx(0.01)
    assert _terms(just)["design_limit_l2"] == pytest.approx(1e-4)


def test_combine_sums_exactly_and_ignores_unweighted_terms():
    terms = _terms(_inputs(q=np.zeros(4), action=np.ones(4)))
    weights = {"tracking_exp": 1.0, "effort_l2": -0.3, "action_rate_l2": -0.7}
    total, weighted = _combine(terms, weights)
    assert total == sum(weighted.values())
    assert weighted["design_limit_l2"] == 0.0
    assert weighted["effort_l2"] == -0.3 * terms["effort_l2"]


def test_layout_slices_cover_the_vector_in_order():
    layout = make_layout(n_lookahead=3, n_actions=4, velocity_clip_rad_s=20.0)
    stops = [s.stop for s in layout.slices.values()]
    starts = [s.start for s in layout.slices.values()]
    assert starts[0] == 0 and starts[1:] == stops[:-1] and stops[-1] == layout.size
    assert (
        layout.slices["reference_angle_rad"].stop - layout.slices["reference_angle_rad"].start == 16
    )
    parts = {name: np.full(s.stop - s.start, 1e3) for name, s in layout.slices.items()}
    obs = oracles.build_observation(layout, parts)
    assert obs.dtype == np.float32
    np.testing.assert_array_equal(obs, layout.high)  # clipped into the bounds
    assert layout.part(obs, "joint_velocity_rad_s").max() == pytest.approx(20.0)
    with pytest.raises(ValueError, match="missing"):
        oracles.build_observation(layout, {k: v for k, v in parts.items() if k != "foot_contact"})


def test_the_compiled_terms_equal_the_oracles():
    rng = np.random.default_rng(5)
    for k in (4, 2):
        for _ in range(200):
            x = _inputs(
                q=rng.uniform(-1.0, 1.0, 4),
                joint_weights=rng.choice([1.0, 3.0], 4),
                tracking_sigma_rad=float(rng.uniform(0.05, 0.5)),
                exo_torque_nm=rng.uniform(-90.0, 90.0, k),
                design_limit_nm=np.array([60.0, 40.0, 60.0, 40.0][:k]),
                peak_torque_nm=np.array([80.0, 60.0, 80.0, 60.0][:k]),
                action=rng.uniform(-1.0, 1.0, k),
                previous_action=rng.uniform(-1.0, 1.0, k),
                wearer_torque_nm=rng.uniform(-150.0, 150.0, k),
                capacity_nm=rng.uniform(10.0, 140.0, k),
                healthy=rng.permutation([0.0, 0.0, 1.0, 1.0]),
                toe_height_m=rng.uniform(-0.005, 0.04, 2),
                mid_swing=rng.choice([0.0, 1.0], 2),
                clearance_margin_m=float(rng.uniform(0.005, 0.03)),
            )
            expected, got = oracles.compute_terms(x), _terms(x)
            for name in TERM_NAMES:
                assert got[name] == pytest.approx(expected[name], rel=1e-13, abs=1e-15), name
            weights = dict(zip(TERM_NAMES, rng.uniform(-2.0, 2.0, len(TERM_NAMES)), strict=True))
            total, weighted = _combine(got, weights)
            assert (total, weighted) == oracles.combine(got, weights)


def test_assist_as_needed_terms_at_their_edges():
    # a wearer at its capacity: the device's help costs nothing; an idle one: all of it
    at_capacity = _terms(_inputs(wearer_torque_nm=np.array([60.0, -40.0, 120.0, 70.0])))
    assert at_capacity["unused_capacity_l1"] == 0.0
    idle = _terms(_inputs(wearer_torque_nm=np.zeros(4)))
    assert idle["unused_capacity_l1"] == pytest.approx(
        np.mean(np.abs([10, 5, 20, 8]) / [80, 60, 80, 60])
    )
    # the healthy leg within its unassisted error: no harm; beyond it, quadratic in bands
    assert _terms(_inputs())["healthy_harm_l2"] == 0.0
    off = np.array([0.1, 0.5, -0.1 + np.deg2rad(3.2), 0.2])  # healthy hip 2 bands off
    assert _terms(_inputs(q=off))["healthy_harm_l2"] == pytest.approx(0.5 * 1.0**2)
    impaired_off = np.array([0.5, 0.5, -0.1, 0.2])  # only the impaired leg off: no harm
    assert _terms(_inputs(q=impaired_off))["healthy_harm_l2"] == 0.0


def test_toe_clearance_counts_a_low_toe_in_mid_swing_only():
    # the right toe 30 mm up in mid-swing, the left on the floor in stance: nothing
    assert _terms(_inputs())["toe_clearance_l1"] == 0.0
    low = _inputs(toe_height_m=np.array([0.0, 0.006]))  # 6 mm of a 15 mm margin
    assert _terms(low)["toe_clearance_l1"] == pytest.approx(1.0 - 6.0 / 15.0)
    on_floor_in_swing = _inputs(toe_height_m=np.array([0.0, 0.0]), mid_swing=np.ones(2))
    assert _terms(on_floor_in_swing)["toe_clearance_l1"] == pytest.approx(2.0)
    pressed = _inputs(toe_height_m=np.array([0.0, -0.0015]))  # into the floor: a little more
    assert _terms(pressed)["toe_clearance_l1"] == pytest.approx(1.1)


def test_the_squared_clearance_pays_more_per_millimetre_the_lower_the_toe():
    def l2(height_mm):
        return _terms(_inputs(toe_height_m=np.array([0.0, height_mm / 1000.0])))["toe_clearance_l2"]

    assert l2(30.0) == 0.0 and l2(15.0) == 0.0  # at the margin and above: nothing
    assert l2(6.0) == pytest.approx((1.0 - 6.0 / 15.0) ** 2)
    assert l2(0.0) == pytest.approx(1.0)  # on the floor: what the linear term costs
    # per millimetre of lift, 1.5 x the squared term pays at 10 mm what the linear term pays
    # everywhere (1 / 15 per mm), and 2.2 times that at 4 mm
    linear_per_mm = 1.0 / 15.0
    assert 1.5 * (l2(9.5) - l2(10.5)) == pytest.approx(linear_per_mm, rel=1e-9)
    assert (l2(3.5) - l2(4.5)) / (l2(9.5) - l2(10.5)) == pytest.approx(11.0 / 5.0, rel=1e-9)
    in_stance = _inputs(toe_height_m=np.array([0.0, 0.006]), mid_swing=np.zeros(2))
    assert _terms(in_stance)["toe_clearance_l2"] == 0.0


def test_the_env_computes_the_toe_clearance_from_its_state():
    """raw_toe_clearance_l1 and _l2 of each step from the toes' heights and the gait clock.

    The OpenSim body's toes pass 4 mm over the floor on the reference (de Leva's 9 mm):
    unassisted its swing toes touch the floor in mid-swing, so the term is seen to count.
    """
    from exo_rl.config.env import EnvConfig
    from exo_rl.envs.exo_assist import ExoAssistEnv
    from exo_rl.names import MID_SWING

    margin_mm = 12.0
    cfg = EnvConfig(
        wearer={"table": "opensim_gait2354", "height_m": 1.72},
        reward={
            "weights": {"toe_clearance_l1": -1.0, "toe_clearance_l2": -2.0},
            "toe_clearance_margin_mm": margin_mm,
        },
    )
    env = ExoAssistEnv(cfg)
    env.reset(seed=1000)
    toe_off = env.gait.toe_off_phase
    lo, hi = (toe_off + f * (1.0 - toe_off) for f in MID_SWING)
    counted, low_toes = 0, 0
    for _ in range(150):
        _, _, terminated, _, info = env.step(np.zeros(4, np.float32))
        right = env.wearer_controller.gait_time(env._t) / env.gait.period_s % 1.0
        phases = np.array([(right - 0.5) % 1.0, right])  # the left leg half a cycle later
        toes = env.physics.foot_points()[:, 1, 1]
        x = _inputs(
            toe_height_m=toes,
            mid_swing=((phases >= lo) & (phases < hi)).astype(float),
            clearance_margin_m=margin_mm / 1000.0,
        )
        expected = oracles.toe_clearance_l1(x)
        assert info["raw_toe_clearance_l1"] == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert info["reward_toe_clearance_l1"] == -info["raw_toe_clearance_l1"]
        squared = oracles.toe_clearance_l2(x)
        assert info["raw_toe_clearance_l2"] == pytest.approx(squared, rel=1e-9, abs=1e-12)
        assert info["reward_toe_clearance_l2"] == -2.0 * info["raw_toe_clearance_l2"]
        counted += expected > 0.0
        low_toes += bool(np.any(toes < 0.001))
        if terminated:
            break
    assert counted > 5 and low_toes > counted  # stance toes on the floor cost nothing


def test_the_env_computes_the_assist_as_needed_terms_from_its_state():
    """raw_unused_capacity_l1 and raw_healthy_harm_l2 of a step, from the simulator's state."""
    from exo_rl.config.env import EnvConfig
    from exo_rl.envs.exo_assist import ExoAssistEnv
    from exo_rl.names import MOTOR_JOINT

    cfg = EnvConfig(impairment={"side": "right"}, reward={"do_no_harm_band_deg": (0.5, 1.0)})
    env = ExoAssistEnv(cfg)
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    peaks = np.array(cfg.exo.motor_peaks_nm)
    band = np.tile(np.deg2rad([0.5, 1.0]), 2)
    seen_harm = 0.0
    for _ in range(80):
        _, _, _, _, info = env.step(rng.uniform(-0.4, 0.4, 4).astype(np.float32))
        servo, _ = env.physics.wearer_torques()
        joints = list(MOTOR_JOINT)
        x = _inputs(
            q=env.physics.joint_angles().ravel()[joints],
            q_ref=env.wearer_controller.reference(env._t)[0].ravel()[joints],
            exo_torque_nm=np.asarray(info["exo_torque_nm"]),
            peak_torque_nm=peaks,
            wearer_torque_nm=servo.ravel()[joints],
            capacity_nm=env.physics.wearer_capacity_nm.ravel()[joints],
            harm_band_rad=band,
            healthy=np.array([1.0, 1.0, 0.0, 0.0]),  # the left leg is the healthy one
        )
        expected = oracles.compute_terms(x)
        for name in ("unused_capacity_l1", "healthy_harm_l2"):
            assert info[f"raw_{name}"] == pytest.approx(expected[name], rel=1e-9, abs=1e-12)
        seen_harm = max(seen_harm, info["raw_healthy_harm_l2"])
    assert seen_harm > 0.0  # random torques push the healthy leg beyond its band
