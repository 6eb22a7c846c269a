"""Per-episode metrics of synthetic records (exo_rl.evaluation.metrics)."""

import math

import numpy as np
import pytest
from synthetic_records import (
    DT,
    HIP,
    KNEE,
    LEFT,
    PERIOD,
    RIGHT,
    N,
    make_record,
    walking_contact,
)

from exo_rl.envs.feedforward import torque_action
from exo_rl.evaluation.metrics import episode_metrics, phase_lag_cycles


def test_constant_angle_offset_gives_that_tracking_rmse():
    rng = np.random.default_rng(0)
    q_ref = rng.uniform(-0.5, 0.5, (N, 2, 3))
    m = episode_metrics(make_record(q=q_ref + math.radians(5.0), q_ref=q_ref))
    for side in ("left", "right"):
        for joint in ("hip", "knee"):
            assert m["legs"][side][joint]["tracking_rmse_deg"] == pytest.approx(5.0)


def test_half_period_shift_gives_phase_lag_of_half_a_cycle():
    t = DT * np.arange(1, N + 1)
    q = np.zeros((N, 2, 3))
    q[:, LEFT, HIP] = np.sin(2 * np.pi * t / PERIOD)
    q[:, RIGHT, HIP] = np.sin(2 * np.pi * (t - PERIOD / 2) / PERIOD)
    m = episode_metrics(make_record(q=q))
    assert m["symmetry"]["phase_lag_cycles"] == pytest.approx(0.5, abs=1e-3)


@pytest.mark.parametrize("lag", [0.0, 0.1, 0.3, 0.77, 0.995])
def test_phase_lag_between_samples_and_across_the_wrap(lag):
    period = 1.235  # not a whole number of steps
    t = DT * np.arange(400)
    right = np.sin(2 * np.pi * t / period) + 0.3 * np.sin(4 * np.pi * t / period)
    left = np.sin(2 * np.pi * (t / period - lag)) + 0.3 * np.sin(4 * np.pi * (t / period - lag))
    got = phase_lag_cycles(left, right, DT, period)
    assert min(abs(got - lag), 1 - abs(got - lag)) < 0.01


def test_phase_lag_is_nan_when_undefined():
    assert math.isnan(phase_lag_cycles(np.zeros(200), np.zeros(200), DT, PERIOD))
    assert math.isnan(phase_lag_cycles(np.ones(30), np.arange(30.0), DT, PERIOD))


def test_known_torque_and_velocity_give_work_and_energy():
    qd = np.zeros((N, 2, 3))
    tau = np.zeros((N, 2, 2))
    record = make_record()
    window = record.elapsed_s >= 1.0 - 1e-9
    n_window = int(np.count_nonzero(window))
    first_half = np.flatnonzero(window)[: n_window // 2]
    qd[window, LEFT, KNEE] = -1.0
    qd[first_half, LEFT, KNEE] = 1.0  # +1 rad/s for half the window, -1 for the rest
    tau[:, LEFT, KNEE] = 10.0
    m = episode_metrics(make_record(qd=qd, exo_torque_nm=tau))
    knee = m["legs"]["left"]["knee"]
    window_s = n_window * DT
    assert m["episode"]["window_s"] == pytest.approx(window_s)
    positive_s = (n_window // 2) * DT  # time with q̇ > 0
    assert knee["positive_work_j"] == pytest.approx(10.0 * positive_s)
    assert knee["energy_j"] == pytest.approx(10.0 * window_s)
    assert knee["positive_power_w"] == pytest.approx(10.0 * positive_s / window_s)
    assert knee["mean_abs_power_w"] == pytest.approx(10.0)
    assert m["exo"]["energy_j"] == pytest.approx(10.0 * window_s)
    assert m["legs"]["left"]["hip"]["energy_j"] == 0.0


def test_torque_over_the_limit_a_quarter_of_the_time():
    record = make_record()
    idx = np.flatnonzero(record.elapsed_s >= 1.0 - 1e-9)
    quarter = idx.size // 4
    idx = idx[: 4 * quarter]  # a window of 4 k samples: the quarters are exact
    record = make_record(n=idx[-1] + 1)
    tau = np.zeros((record.n_steps, 2, 2))
    tau[idx[:quarter], RIGHT, HIP] = 70.0  # > 60 N·m
    tau[idx[quarter : 2 * quarter], LEFT, KNEE] = -45.0  # |τ| > 40 N·m
    tau[idx[2 * quarter :], LEFT, KNEE] = 39.0  # within the limit
    m = episode_metrics(make_record(n=record.n_steps, exo_torque_nm=tau))
    assert m["legs"]["right"]["hip"]["fraction_over_limit"] == pytest.approx(0.25)
    assert m["legs"]["left"]["knee"]["fraction_over_limit"] == pytest.approx(0.25)
    assert m["legs"]["left"]["hip"]["fraction_over_limit"] == 0.0
    assert m["exo"]["fraction_over_limit_any"] == pytest.approx(0.5)


def test_a_torque_clipped_to_the_limit_is_not_over_it():
    # The baselines clip to the design limit; the action is float32 (limit / peak), so the
    # torque the motor gives is a hair above it: 40.0000012 N·m.
    knee = float(torque_action(100.0, 40.0, 60.0)) * 60.0
    assert knee > 40.0
    tau = np.zeros((N, 2, 2))
    tau[:, LEFT, KNEE] = knee
    m = episode_metrics(make_record(exo_torque_nm=tau))
    assert m["legs"]["left"]["knee"]["fraction_over_limit"] == 0.0
    tau[:, LEFT, KNEE] = 40.001  # a millinewton-metre over is over
    m = episode_metrics(make_record(exo_torque_nm=tau))
    assert m["legs"]["left"]["knee"]["fraction_over_limit"] == 1.0


def test_impaired_leg_against_the_healthy_leg_half_a_period_earlier():
    t = DT * np.arange(1, N + 1)
    q = np.zeros((N, 2, 3))
    for j, amplitude in ((HIP, 0.4), (KNEE, 0.6)):
        q[:, RIGHT, j] = amplitude * np.sin(2 * np.pi * t / PERIOD)
        q[:, LEFT, j] = amplitude * np.sin(2 * np.pi * (t - PERIOD / 2) / PERIOD)
    q[:, LEFT, KNEE] += math.radians(3.0)
    m = episode_metrics(make_record(q=q, impaired_side="left"))
    assert m["legs"]["left"]["hip"]["rmse_vs_healthy_deg"] == pytest.approx(0.0, abs=1e-9)
    assert m["legs"]["left"]["knee"]["rmse_vs_healthy_deg"] == pytest.approx(3.0)
    assert "rmse_vs_healthy_deg" not in m["legs"]["right"]["knee"]
    m = episode_metrics(make_record(q=q, impaired_side="right"))
    assert m["legs"]["right"]["knee"]["rmse_vs_healthy_deg"] == pytest.approx(3.0)


def test_rom_symmetry_and_centre_of_mass_excursion_from_the_cycles():
    contact = walking_contact()
    t = DT * np.arange(1, N + 1)
    wave = np.sin(2 * np.pi * t / PERIOD)
    q = np.zeros((N, 2, 3))
    q[:, LEFT, HIP], q[:, RIGHT, HIP] = np.radians(20.0) * wave, np.radians(30.0) * wave
    q[:, :, KNEE] = np.radians(25.0) * wave[:, None]
    com = 0.5 + 0.02 * np.cos(2 * np.pi * t / PERIOD)[:, None, None] * np.ones((1, 2, 3))
    m = episode_metrics(make_record(q=q, contact=contact, com_height_m=com))
    hip = m["symmetry"]["hip"]
    assert hip["rom_left_deg"] == pytest.approx(40.0, rel=2e-3)
    assert hip["rom_right_deg"] == pytest.approx(60.0, rel=2e-3)
    assert hip["rom_symmetry_index"] == pytest.approx(0.4, rel=1e-2)
    assert m["symmetry"]["knee"]["rom_symmetry_index"] == pytest.approx(0.0, abs=1e-9)
    for segment in ("thigh", "shank", "foot"):
        assert m["legs"]["left"]["com_excursion_mm"][segment] == pytest.approx(40.0, rel=2e-3)


def test_undefined_quantities_are_nan_without_warnings():
    contact = np.ones((N, 2))  # the feet never lift: no swing, no cycle
    m = episode_metrics(make_record(contact=contact))
    leg = m["legs"]["left"]
    assert leg["n_cycles"] == 0
    assert math.isnan(leg["stance_percent"]) and math.isnan(leg["cycle_duration_s"])
    assert math.isnan(leg["hip"]["peak_torque_nm"]["swing"])
    assert leg["hip"]["peak_torque_nm"]["stance"] == 0.0
    assert math.isnan(leg["com_excursion_mm"]["foot"])
    assert math.isnan(m["symmetry"]["hip"]["rom_symmetry_index"])
    short = episode_metrics(make_record(n=40))  # shorter than the settle time: empty window
    assert short["episode"]["window_s"] == 0.0
    assert math.isnan(short["legs"]["right"]["knee"]["tracking_rmse_deg"])
    assert math.isnan(short["symmetry"]["phase_lag_cycles"])
    for mode in ("treadmill", "suspended"):  # nothing recorded (an instability at step 1)
        empty = episode_metrics(make_record(n=0, mode=mode))
        assert empty["episode"]["steps"] == 0 and empty["legs"]["left"]["n_cycles"] == 0
        assert math.isnan(empty["legs"]["left"]["hip"]["tracking_rmse_deg"])


def test_the_phase_error_is_the_estimate_against_the_wearers_clock_wrapped():
    n = 200
    t = DT * np.arange(1, n + 1)
    truth = np.mod(t / PERIOD, 1.0)
    estimate = np.mod(truth - 0.03, 1.0)  # 3 % behind, across every wrap of the phase
    record = make_record(n, gait_time_s=t, phase_estimate=estimate)
    assert episode_metrics(record)["episode"]["phase_error_rms"] == pytest.approx(0.03)
    spread = np.mod(truth + np.where(np.arange(n) % 2 == 0, 0.02, -0.04), 1.0)
    record = make_record(n, gait_time_s=t, phase_estimate=spread)
    window = t >= 1.0 - 1e-9
    expected = np.sqrt(np.mean(np.where(np.arange(n) % 2 == 0, 0.02, -0.04)[window] ** 2))
    assert episode_metrics(record)["episode"]["phase_error_rms"] == pytest.approx(expected)
