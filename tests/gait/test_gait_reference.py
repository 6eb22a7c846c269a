import numpy as np
import pytest

from exo_rl.gait.reference import (
    PAPER_HIP_DEG,
    PAPER_KNEE_DEG,
    GaitReference,
    load_gait,
    load_refit_data,
)
from exo_rl.gait.series import FourierSeries

SERIES = FourierSeries(a0=0.3, a=(1.0, -0.5, 0.2), b=(0.1, 0.4, -0.3), omega=5.1)


def test_series_matches_its_formula():
    t = np.linspace(-1.0, 3.0, 57)
    expected = 0.3 + sum(
        a * np.cos(n * 5.1 * t) + b * np.sin(n * 5.1 * t)
        for n, (a, b) in enumerate(zip(SERIES.a, SERIES.b, strict=True), start=1)
    )
    np.testing.assert_allclose(SERIES(t), expected, atol=1e-13)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_series_derivatives_match_finite_differences(order):
    t = np.linspace(0.0, 2.0, 101)
    h = 1e-4
    lower = SERIES.derivative(t - h, order - 1)
    upper = SERIES.derivative(t + h, order - 1)
    central = (upper - lower) / (2 * h)
    scale = np.abs(SERIES.derivative(t, order)).max()
    np.testing.assert_allclose(SERIES.derivative(t, order), central, atol=1e-6 * scale)


def test_series_shift_and_time_scale_are_exact():
    t = np.linspace(0.0, 1.5, 40)
    np.testing.assert_allclose(SERIES.shifted(0.37)(t), SERIES(t + 0.37), atol=1e-13)
    np.testing.assert_allclose(SERIES.time_scaled(1.3)(t), SERIES(1.3 * t), atol=1e-13)
    assert SERIES(np.zeros((2, 3))).shape == (2, 3)


def test_series_rejects_bad_input():
    with pytest.raises(ValueError, match="as many"):
        FourierSeries(a0=0.0, a=(1.0,), b=(), omega=1.0)
    with pytest.raises(ValueError, match="omega"):
        FourierSeries(a0=0.0, a=(1.0,), b=(1.0,), omega=-1.0)
    with pytest.raises(ValueError, match="non-finite"):
        SERIES(np.array([0.0, np.nan]))


@pytest.fixture(scope="module", params=["opensim_refit", "paper"])
def gait(request) -> GaitReference:
    return load_gait(request.param)


def test_state_derivatives_match_finite_differences(gait):
    t = np.linspace(0.0, gait.period_s, 200)
    h = 1e-5
    s, lo, hi = gait.state(t), gait.state(t - h), gait.state(t + h)
    np.testing.assert_allclose(s.qd, (hi.q - lo.q) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(s.qdd, (hi.qd - lo.qd) / (2 * h), atol=1e-3)


def test_left_leg_is_half_a_cycle_later(gait):
    t = np.linspace(0.0, 2.0, 50)
    left = gait.state(t, side="left")
    right_earlier = gait.state(t - gait.period_s / 2)
    np.testing.assert_allclose(left.q, right_earlier.q, atol=1e-12)
    np.testing.assert_allclose(gait.state_at_phase(0.5, "left").q, gait.state(0.0).q, atol=1e-12)


def test_cadence_scaling_keeps_shape_and_scales_rates(gait):
    slow = gait.with_stride_time(2.0 * gait.period_s)
    phase = np.linspace(0.0, 1.0, 30)
    a, b = gait.state_at_phase(phase), slow.state_at_phase(phase)
    np.testing.assert_allclose(b.q, a.q, atol=1e-12)
    np.testing.assert_allclose(b.qd, a.qd / 2, atol=1e-12)
    np.testing.assert_allclose(b.qdd, a.qdd / 4, atol=1e-12)
    fast = gait.with_cadence(120.0)
    assert fast.period_s == pytest.approx(1.0)
    assert fast.cadence_steps_per_min == pytest.approx(120.0)
    with pytest.raises(ValueError, match="positive"):
        gait.with_stride_time(0.0)


def test_refit_is_periodic_to_second_derivative():
    gait = load_gait()
    start, end = gait.state_at_phase(0.0), gait.state_at_phase(1.0)
    for a, b in ((start.q, end.q), (start.qd, end.qd), (start.qdd, end.qdd)):
        np.testing.assert_allclose(a, b, atol=1e-9)


def test_stance_is_heel_strike_to_toe_off():
    gait = load_gait()
    phase = np.array([0.0, gait.toe_off_phase - 1e-9, gait.toe_off_phase, 0.99, 1.0, 1.3])
    np.testing.assert_array_equal(gait.in_stance(phase), [True, True, False, False, True, True])


def test_shipped_refit_statistics_meet_table4_quality():
    """Holds without the trial folder: the statistics ship with the coefficients."""
    stats = load_refit_data()["fit"]
    for column in ("hip_flexion_r", "knee_angle_r"):
        assert stats[column]["adjusted_r2"] >= 0.9999
        assert stats[column]["rmse_deg"] <= 0.15


def test_refit_is_default_and_shares_one_period():
    gait = load_gait()
    assert gait.name == "opensim_refit"
    assert gait.shares_period
    # The trial's measured stride (right heel strikes in the GRF) is about 1.235 s.
    assert gait.period_s == pytest.approx(1.235, abs=0.01)
    q = np.rad2deg(gait.state_at_phase(np.linspace(0, 1, 500)).q)
    # Clinical signs; the trial spans hip -21.7..21.7° and knee flexion -1.1..69.7°.
    assert -23 < q[:, 0].min() < -20 and 20 < q[:, 0].max() < 23
    assert -3 < q[:, 1].min() < 1 and 68 < q[:, 1].max() < 72
    # Heel strike: hip flexed, knee nearly straight; swing peak knee flexion after toe-off.
    assert q[0, 0] > 15 and q[0, 1] < 10
    assert np.argmax(q[:, 1]) / 500 > gait.toe_off_phase


def test_paper_preset_is_the_published_curves():
    gait = load_gait("paper")
    assert not gait.shares_period
    t_strike = load_refit_data()["gait_events"]["right_heel_strike_s"]
    t = np.linspace(0.0, 1.2, 13)
    np.testing.assert_allclose(np.rad2deg(gait.state(t).q[:, 0]), PAPER_HIP_DEG(t + t_strike))
    np.testing.assert_allclose(np.rad2deg(gait.state(t).q[:, 1]), -PAPER_KNEE_DEG(t + t_strike))
    assert 2 * np.pi / gait.knee.omega == pytest.approx(1.268, abs=1e-3)


def test_unknown_preset_and_side():
    with pytest.raises(ValueError, match="opensim_refit"):
        load_gait("normal")
    with pytest.raises(ValueError, match="side"):
        load_gait().state(0.0, side="middle")  # type: ignore[arg-type]


def test_refit_has_an_ankle_and_the_paper_preset_has_none():
    refit, paper = load_gait(), load_gait("paper")
    ankle = np.rad2deg(refit.ankle_state(np.linspace(0, refit.period_s, 200))[0])
    assert -10 < ankle.min() < -5 and 12 < ankle.max() < 18  # the trial: -7.9..15.0°
    assert paper.ankle is None
    np.testing.assert_array_equal(paper.ankle_state(np.array([0.1, 0.2])), np.zeros((2, 2)))
    slow = refit.with_stride_time(2 * refit.period_s)
    assert slow.ankle_state(1.0)[0] == pytest.approx(refit.ankle_state(0.5)[0])


def test_upright_pelvis_folds_the_trial_tilt_into_the_hip():
    gait = load_gait()
    upright = gait.with_upright_pelvis()
    t = np.linspace(0.0, 1.2, 25)
    tilt = gait.pelvis_tilt(t)
    assert 3.0 < np.rad2deg(tilt).min() and np.rad2deg(tilt).max() < 8.0  # trial: 3.7..6.7°
    np.testing.assert_allclose(upright.state(t).q[:, 0], gait.state(t).q[:, 0] + tilt, atol=1e-12)
    np.testing.assert_array_equal(upright.state(t).q[:, 1], gait.state(t).q[:, 1])
    assert upright.pelvis_tilt is None and upright.with_upright_pelvis() == upright
    assert load_gait("paper").with_upright_pelvis() == load_gait("paper")
