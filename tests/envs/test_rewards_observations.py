import numpy as np
import pytest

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
    )
    base.update(changes)
    return rewards.RewardInputs(**base)


def test_terms_at_rest_on_the_reference():
    terms = rewards.compute_terms(_inputs())
    assert terms["tracking_exp"] == 1.0
    assert terms["design_limit_l2"] == 0.0
    assert terms["action_rate_l2"] == 0.0
    assert terms["effort_l2"] > 0.0


def test_tracking_falls_to_one_over_e_at_sigma_and_weighs_the_impaired_leg():
    sigma = np.deg2rad(10.0)
    all_off = _inputs(q=np.array([0.1, 0.5, -0.1, 0.2]) + sigma)
    assert rewards.tracking_exp(all_off) == pytest.approx(np.exp(-1.0))
    impaired_off = _inputs(q=np.array([0.1, 0.5, -0.1 + sigma, 0.2]))
    healthy_off = _inputs(q=np.array([0.1 + sigma, 0.5, -0.1, 0.2]))
    assert rewards.tracking_exp(impaired_off) < rewards.tracking_exp(healthy_off)


def test_design_limit_penalty_starts_at_the_limit_and_grows():
    at_limit = _inputs(exo_torque_nm=np.array([60.0, -40.0, 0.0, 0.0]))
    beyond = _inputs(exo_torque_nm=np.array([72.0, -40.0, 0.0, 0.0]))
    assert rewards.design_limit_l2(at_limit) == 0.0
    assert rewards.design_limit_l2(beyond) == pytest.approx((12.0 / 60.0) ** 2)
    assert rewards.design_limit_l1(at_limit) == 0.0
    assert rewards.design_limit_l1(beyond) == pytest.approx(12.0 / 60.0)
    # Linear: just above the limit it already costs in proportion (no free margin).
    just = _inputs(exo_torque_nm=np.array([60.6, -40.0, 0.0, 0.0]))
    assert rewards.design_limit_l1(just) == pytest.approx(0.01)
    assert rewards.design_limit_l2(just) == pytest.approx(1e-4)


def test_combine_sums_exactly_and_ignores_unweighted_terms():
    terms = rewards.compute_terms(_inputs(q=np.zeros(4), action=np.ones(4)))
    weights = {"tracking_exp": 1.0, "effort_l2": -0.3, "action_rate_l2": -0.7}
    total, weighted = rewards.combine(terms, weights)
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
    obs = layout.build(parts)
    assert obs.dtype == np.float32
    np.testing.assert_array_equal(obs, layout.high)  # clipped into the bounds
    assert layout.part(obs, "joint_velocity_rad_s").max() == pytest.approx(20.0)
    with pytest.raises(ValueError, match="missing"):
        layout.build({k: v for k, v in parts.items() if k != "foot_contact"})
