import json
import math

import numpy as np
import pytest

from exo_rl.config.env import TERM_NAMES, EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.metrics import (
    aggregate,
    cycle_profiles,
    episode_metrics,
    gait_events,
    phase_lag_cycles,
    to_jsonable,
)
from exo_rl.evaluation.plots import plot_gait_cycles
from exo_rl.evaluation.record import EpisodeRecord, record_episode, record_episodes

DT = 0.02
PERIOD = 1.2  # 60 steps per cycle
N = 500  # 10 s
STANCE_STEPS = 36  # 60 % stance
LEFT, RIGHT = 0, 1
HIP, KNEE = 0, 1
REAL_SECONDS = 5.0  # 4 s after settling: at least 3 heel strikes (>= 2 cycles) per leg


def make_record(n=N, start_s=0.0, mode="treadmill", impaired_side="left", **arrays):
    """A synthetic record: zeros everywhere unless given; time_s[i] = start_s + (i + 1) dt."""
    fields = {
        "time_s": start_s + DT * np.arange(1, n + 1),
        "q": np.zeros((n, 2, 3)),
        "qd": np.zeros((n, 2, 3)),
        "q_ref": np.zeros((n, 2, 3)),
        "exo_torque_nm": np.zeros((n, 2, 2)),
        "contact": np.zeros((n, 2)),
        "com_height_m": np.zeros((n, 2, 3)),
        "reward": np.zeros(n),
    }
    fields.update(arrays)
    terms = {name: np.zeros(n) for name in TERM_NAMES}
    terms[TERM_NAMES[0]] = np.asarray(fields["reward"], dtype=float)
    return EpisodeRecord(
        **fields,
        terms=terms,
        seed=0,
        impaired_side=impaired_side,
        failure="",
        physics_error="",
        terminated=False,
        truncated=True,
        dt_s=DT,
        design_limit_nm=np.array([60.0, 40.0]),
        peak_torque_nm=np.array([80.0, 60.0]),
        period_s=PERIOD,
        toe_off_phase=0.6,
        mode=mode,
    )


def walking_contact(n=N, right_offset=10):
    """Clean contact: right heel strikes at steps right_offset + 60 k, left half a cycle later."""
    steps = np.arange(n)
    contact = np.zeros((n, 2))
    steps_per_cycle = round(PERIOD / DT)
    for side, offset in ((RIGHT, right_offset), (LEFT, right_offset + steps_per_cycle // 2)):
        contact[:, side] = np.mod(steps - offset, steps_per_cycle) < STANCE_STEPS
    return contact


# --- metrics on synthetic records ---------------------------------------------------------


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


def test_to_jsonable_gives_plain_python():
    tree = {
        "a": np.float32(1.5),
        "b": np.int64(3),
        "c": np.bool_(True),
        "d": np.arange(3.0),
        "e": (np.float64("nan"), "x", None),
        "f": {"g": [np.array([[1, 2]])]},
    }
    out = to_jsonable(tree)
    assert out == {"a": 1.5, "b": 3, "c": True, "d": [0.0, 1.0, 2.0], "e": out["e"], "f": out["f"]}
    assert type(out["a"]) is float and type(out["b"]) is int and type(out["c"]) is bool
    assert math.isnan(out["e"][0]) and out["e"][1:] == ["x", None]
    assert out["f"] == {"g": [[[1, 2]]]}
    json.dumps(out)
    assert json.loads(json.dumps(to_jsonable(tree, strict=True), allow_nan=False))["e"][0] is None
    m = episode_metrics(make_record(contact=walking_contact()))
    json.dumps(to_jsonable(m), allow_nan=True)
    json.dumps(to_jsonable(aggregate([m, m]), strict=True), allow_nan=False)


def test_aggregate_mean_sd_counts_and_missing_leaves():
    episodes = [
        {"x": 1.0, "n": 2, "ok": True, "side": "left", "seed": 3, "nested": {"y": 2.0, "z": 1.0}},
        {"x": 3.0, "n": 4, "ok": False, "side": "left", "seed": 4, "nested": {"y": float("nan")}},
        {"x": 5.0, "n": 6, "ok": True, "side": "right", "seed": 5, "nested": {"y": 4.0}},
    ]
    agg = aggregate(episodes)
    assert agg["n_episodes"] == 3
    assert agg["x"] == {"mean": 3.0, "sd": pytest.approx(2.0), "n": 3}
    assert agg["n"]["mean"] == 4.0
    assert agg["ok"] == {"count": 2, "n": 3, "fraction": pytest.approx(2 / 3)}
    assert agg["side"] == {"counts": {"left": 2, "right": 1}}
    assert agg["seed"] == {"values": [3, 4, 5]}
    assert agg["nested"]["y"] == {"mean": 3.0, "sd": pytest.approx(math.sqrt(2.0)), "n": 2}
    assert agg["nested"]["z"]["n"] == 1 and math.isnan(agg["nested"]["z"]["sd"])
    with pytest.raises(ValueError, match="at least one"):
        aggregate([])


def test_records_check_their_shapes():
    with pytest.raises(ValueError, match="q must have shape"):
        make_record(q=np.zeros((N, 2, 2)))


# --- real recordings ------------------------------------------------------------------------


class ConstantPolicy:
    """A constant normalised action, behind SB3's predict."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32)
        self.calls = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        self.calls += 1
        return self.action, state


@pytest.fixture(scope="module")
def zero_records():
    cfg = EnvConfig(sim={"episode_duration_s": REAL_SECONDS})
    return record_episodes(cfg, None, [0, 1])


def test_real_unassisted_recording(zero_records):
    record = zero_records[0]
    assert record.n_steps == round(REAL_SECONDS / DT) and record.truncated
    assert record.mode == "treadmill" and record.impaired_side == "left"
    np.testing.assert_allclose(np.diff(record.time_s), record.dt_s)
    np.testing.assert_allclose(sum(record.terms.values()), record.reward, atol=1e-9)
    assert np.all(record.exo_torque_nm == 0.0)
    m = episode_metrics(record)
    for side in ("left", "right"):
        assert m["legs"][side]["n_cycles"] >= 2
        for joint in ("hip", "knee"):
            assert np.isfinite(m["legs"][side][joint]["tracking_rmse_deg"])
    left, right = m["legs"]["left"], m["legs"]["right"]
    assert left["knee"]["tracking_rmse_deg"] > right["knee"]["tracking_rmse_deg"]
    assert np.isfinite(left["knee"]["rmse_vs_healthy_deg"])
    assert m["symmetry"]["phase_lag_cycles"] == pytest.approx(0.5, abs=0.05)
    assert 40.0 < left["stance_percent"] < 80.0
    assert m["episode"]["return"] == pytest.approx(float(np.sum(record.reward)))
    assert not (m["episode"]["fell"] or m["episode"]["instability"] or m["episode"]["joint_stop"])
    json.dumps(to_jsonable(aggregate([episode_metrics(r) for r in zero_records])))


def test_real_suspended_recording():
    cfg = EnvConfig(support={"mode": "suspended"})
    (record,) = record_episodes(cfg, None, [2], episode_duration_s=REAL_SECONDS)
    assert record.mode == "suspended" and not record.contact.any()
    assert record.n_steps == round(REAL_SECONDS / DT)
    m = episode_metrics(record)
    for side in ("left", "right"):
        assert m["legs"][side]["n_cycles"] >= 2
        assert m["legs"][side]["stance_percent"] == pytest.approx(100 * record.toe_off_phase)
        assert np.isfinite(m["legs"][side]["hip"]["peak_torque_nm"]["swing"])


def test_record_episode_passes_observations_to_the_policy_and_stops_at_max_steps():
    env = ExoAssistEnv(EnvConfig(exo={"actuated": "impaired"}))
    policy = ConstantPolicy([0.0, 0.2])
    record = record_episode(env, policy, seed=4, max_steps=25)
    env.close()
    assert record.n_steps == 25 == policy.calls and record.truncated and not record.terminated
    # The impaired (left) knee's motor delivers 0.2 of its 60 N·m peak; the right leg has none.
    assert record.exo_torque_nm[-1, LEFT, KNEE] == pytest.approx(12.0, rel=1e-3)
    assert np.all(record.exo_torque_nm[:, RIGHT] == 0.0)
    with pytest.raises(ValueError, match="max_steps"):
        record_episode(env, policy, seed=4, max_steps=0)


def test_plot_gait_cycles_writes_a_png(zero_records, tmp_path):
    cfg = EnvConfig(sim={"episode_duration_s": REAL_SECONDS})
    assisted = record_episodes(cfg, ConstantPolicy([0.1, 0.0, 0.1, 0.0]), [0])
    path = plot_gait_cycles(
        {"zero torque": zero_records, "constant hip 0.1": assisted},
        tmp_path / "figures" / "cycles.png",
        title="test",
    )
    assert path.exists() and path.stat().st_size > 20_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
