"""Real recordings: the rollouts fill records from the environment (exo_rl.evaluation.rollout)."""

import json

import numpy as np
import pytest
from synthetic_records import DT, KNEE, LEFT, REAL_SECONDS, RIGHT, ConstantPolicy

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.aggregation import aggregate, to_jsonable
from exo_rl.evaluation.cycles import gait_events
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.evaluation.rollout import record_episode, record_episodes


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


@pytest.mark.parametrize("stride_time_cv", [0.0, 0.05])
def test_real_suspended_recording(stride_time_cv):
    """Suspended, the cycles are the reference clock's: the stance is the reference's, to
    the stride variability (the left leg's stance spans two of the clock's strides)."""
    gait = {"stride_time_cv": stride_time_cv, "amplitude_cv": 0.0}
    cfg = EnvConfig(support={"mode": "suspended"}, gait=gait)
    (record,) = record_episodes(cfg, None, [2], episode_duration_s=REAL_SECONDS)
    assert record.mode == "suspended" and not record.contact.any()
    assert record.n_steps == round(REAL_SECONDS / DT)
    m = episode_metrics(record)
    rel = 1e-6 if stride_time_cv == 0.0 else 0.1
    for side in ("left", "right"):
        assert m["legs"][side]["n_cycles"] >= 2
        stance = m["legs"][side]["stance_percent"]
        assert stance == pytest.approx(100 * record.toe_off_phase, rel=rel)
        assert np.isfinite(m["legs"][side]["hip"]["peak_torque_nm"]["swing"])
    if stride_time_cv:
        period = record.period_s
        strides = np.diff(record.time_s[1:][np.diff(np.mod(record.gait_time_s, period)) < 0])
        assert np.std(strides) > 0.01  # the strides vary


def test_record_episode_passes_observations_to_the_policy_and_stops_at_max_steps():
    env = ExoAssistEnv(EnvConfig(exo={"actuated": "impaired"}))
    policy = ConstantPolicy([0.0, 0.2])
    record = record_episode(env, policy, seed=4, max_steps=25)
    env.close()
    assert record.n_steps == 25 == policy.calls and record.truncated and not record.terminated
    # The impaired (left) knee's motor delivers 0.2 of its 40 N·m peak; the right leg has none.
    assert record.exo_torque_nm[-1, LEFT, KNEE] == pytest.approx(8.0, rel=1e-3)
    assert np.all(record.exo_torque_nm[:, RIGHT] == 0.0)
    with pytest.raises(ValueError, match="max_steps"):
        record_episode(env, policy, seed=4, max_steps=0)


def test_the_evaluation_runs_on_the_wearers_gait_clock():
    """With stride variability, the reference cycles start at the clock's own strides, and the
    healthy leg half a cycle earlier is half a cycle of that clock (a healthy wearer's legs
    then match; on the env's raw clock they would drift apart)."""
    healthy = {"hip": {}, "knee": {}, "ankle": {}}
    gait = {"stride_time_cv": 0.05, "amplitude_cv": 0.0}
    cfg = EnvConfig(support={"mode": "suspended"}, gait=gait, impairment=healthy)
    env = ExoAssistEnv(cfg)
    record = record_episode(env, None, seed=3)
    starts = env.wearer_controller.clock[:, 0]
    events = gait_events(record, cycles="reference")["right"]
    inside = starts[(starts >= events.cycle_start_s[0]) & (starts <= events.cycle_end_s[-1])]
    # to the record's sampling: a stride's kink of the clock falls between two samples
    np.testing.assert_allclose(events.cycle_start_s, inside[:-1], atol=1e-3)
    assert np.std(np.diff(inside)) > 0.02  # the strides do vary
    m = episode_metrics(record)
    for joint in ("hip", "knee"):
        assert m["legs"]["left"][joint]["rmse_vs_healthy_deg"] < 1.0
