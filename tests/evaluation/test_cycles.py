"""Gait events and cycles of synthetic records (exo_rl.evaluation.cycles)."""

import numpy as np
import pytest
from synthetic_records import DT, HIP, KNEE, PERIOD, RIGHT, N, make_record, walking_contact

from exo_rl.evaluation.cycles import cycle_profiles, gait_events
from exo_rl.evaluation.metrics import episode_metrics


def test_contact_pattern_gives_cycles_toe_off_and_the_swing_stance_split():
    contact = walking_contact()
    tau = np.where(contact[:, :, None] > 0, 20.0, -5.0) * np.ones((1, 1, 2))
    record = make_record(contact=contact, exo_torque_nm=tau)
    events = gait_events(record)
    # Right heel strikes at steps 10 + 60 k, i.e. at (i + 0.5) dt: 0.21 s (before the settle
    # time), then 1.41 ... 9.81 s: 8 strikes, 7 cycles. Left: 40 + 60 k: 0.81 (before) and
    # 2.01 ... 9.21: 7 strikes, 6 cycles.
    np.testing.assert_allclose(events["right"].heel_strike_s, 1.41 + PERIOD * np.arange(8))
    assert events["right"].n_cycles == 7
    assert events["left"].n_cycles == 6
    m = episode_metrics(record)
    for side, n_cycles in (("right", 7), ("left", 6)):
        leg = m["legs"][side]
        assert leg["n_cycles"] == n_cycles
        assert leg["cycle_duration_s"] == pytest.approx(PERIOD)
        assert leg["stance_percent"] == pytest.approx(60.0)
        for joint in ("hip", "knee"):
            assert leg[joint]["peak_torque_nm"] == {"swing": 5.0, "stance": 20.0}
            assert leg[joint]["rms_torque_nm"]["swing"] == pytest.approx(5.0)
            assert leg[joint]["rms_torque_nm"]["stance"] == pytest.approx(20.0)


def test_the_tracking_bias_is_the_signed_mean_error_of_each_phase():
    contact = walking_contact()
    # every joint 2 deg more flexed than its reference in stance, 1 deg less in swing
    error = np.where(contact[:, :, None] > 0, np.radians(2.0), np.radians(-1.0))
    record = make_record(contact=contact, q=error * np.ones((1, 1, 3)))
    for side in ("left", "right"):
        for joint in ("hip", "knee"):
            m = episode_metrics(record)["legs"][side][joint]
            assert m["tracking_bias_deg"]["stance"] == pytest.approx(2.0)
            assert m["tracking_bias_deg"]["swing"] == pytest.approx(-1.0)
            # 60 % of the time at 2 deg, 40 % at 1: the RMSE holds both
            assert m["tracking_rmse_deg"] == pytest.approx(np.sqrt(0.6 * 4 + 0.4 * 1), rel=0.02)


def test_scuffs_and_heel_strike_bounces_make_no_gait_events():
    clean = walking_contact()
    noisy = clean.copy()
    for start in range(10, N, 60):  # right leg: a bounce at heel strike, a scuff mid-swing
        noisy[start + 1 : start + 2, RIGHT] = 0.0
        noisy[start + 46 : start + 49, RIGHT] = 1.0
    a = gait_events(make_record(contact=clean))["right"]
    b = gait_events(make_record(contact=noisy))["right"]
    # The same cycles; the majority vote may move an edge by at most one step.
    assert b.n_cycles == a.n_cycles == 7
    np.testing.assert_allclose(b.cycle_start_s, a.cycle_start_s, atol=DT + 1e-9)
    np.testing.assert_allclose(b.cycle_toe_off_s, a.cycle_toe_off_s, atol=DT + 1e-9)


def test_cycles_of_implausible_duration_are_dropped():
    contact = walking_contact()
    contact[280:320, RIGHT] = 1.0  # the swing after the strike at step 250 missed
    # Strikes at steps 70, 130, 190, 250, 370, 430, 490: the 250-370 cycle is dropped.
    events = gait_events(make_record(contact=contact))["right"]
    durations = events.cycle_end_s - events.cycle_start_s
    np.testing.assert_allclose(durations, PERIOD)
    assert events.n_cycles == 5


def test_suspended_records_use_the_reference_clock():
    start = 0.3
    t = start + DT * np.arange(1, N + 1)
    right_phase = np.mod(t / PERIOD, 1.0)
    tau = np.zeros((N, 2, 2))
    tau[:, RIGHT, KNEE] = np.where(right_phase < 0.6, 20.0, 5.0)
    record = make_record(start_s=start, mode="suspended", exo_torque_nm=tau)
    events = gait_events(record)
    # Settled from 1.3 s, the record ends at 10.3 s: right strikes 2.4 ... 9.6 s (6 cycles),
    # left ones half a period later: 1.8 ... 10.2 s (7 cycles).
    np.testing.assert_allclose(events["right"].heel_strike_s, 2.4 + PERIOD * np.arange(7))
    np.testing.assert_allclose(events["left"].heel_strike_s, 1.8 + PERIOD * np.arange(8))
    np.testing.assert_allclose(events["left"].cycle_toe_off_s, events["left"].cycle_start_s + 0.72)
    m = episode_metrics(record)
    assert (m["legs"]["right"]["n_cycles"], m["legs"]["left"]["n_cycles"]) == (6, 7)
    assert m["legs"]["left"]["stance_percent"] == pytest.approx(60.0)
    assert m["legs"]["right"]["knee"]["peak_torque_nm"] == {"swing": 5.0, "stance": 20.0}


def test_cycle_profiles_resample_each_leg_over_its_own_cycle():
    contact = walking_contact()
    t = DT * np.arange(1, N + 1)
    q_ref = np.zeros((N, 2, 3))
    q_ref[:, RIGHT, HIP] = 0.4 * np.sin(2 * np.pi * (t - 1.41) / PERIOD)  # 0 at right strikes
    profiles = cycle_profiles(make_record(contact=contact, q_ref=q_ref, q=q_ref), n_points=51)
    right = profiles["right"]
    assert right.angle_deg["hip"].shape == (7, 51)
    assert right.percent[0] == 0.0 and right.percent[-1] == 100.0
    expected = np.degrees(0.4 * np.sin(2 * np.pi * right.percent / 100.0))
    np.testing.assert_allclose(right.reference_deg["hip"], expected[None].repeat(7, 0), atol=0.05)
    assert right.mean_toe_off_percent == pytest.approx(60.0)
    assert profiles["left"].n_cycles == 6
