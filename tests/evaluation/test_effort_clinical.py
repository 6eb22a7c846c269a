"""The wearer's effort and the clinical gait measures on synthetic walks with known answers."""

import dataclasses
import math

import numpy as np
import pytest
from synthetic_records import DT, KNEE, LEFT, RIGHT, STANCE_STEPS, N, make_record, walking_contact

from exo_rl.evaluation.effort import share
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.names import MID_SWING

STEPS_PER_CYCLE = 60
STRIKE = {RIGHT: 10, LEFT: 40}  # first heel strike's step of each leg (walking_contact)
SWING_STEPS = STEPS_PER_CYCLE - STANCE_STEPS


def _cycle_fraction(side):
    """Per step: (in stance, fraction of the stance or swing done), from the leg's events."""
    since = np.mod(np.arange(N) - STRIKE[side], STEPS_PER_CYCLE)
    stance = since < STANCE_STEPS
    fraction = np.where(stance, since / STANCE_STEPS, (since - STANCE_STEPS) / SWING_STEPS)
    return stance, fraction


def _walk(heel_reach, push_n, toe_low_m, knee_peak_rad):
    """A walk with each leg's heel reach (m), late-stance push (N), lowest toe, knee peak."""
    q = np.zeros((N, 2, 3))
    force = np.zeros((N, 2, 2))
    feet = np.zeros((N, 2, 2, 2))
    for side in (LEFT, RIGHT):
        stance, f = _cycle_fraction(side)
        reach = heel_reach[side]
        # the heel: reach ahead at heel strike, back by the same at toe-off, forward in swing
        feet[:, side, :, 0] = np.where(stance, reach * (1 - 2 * f), reach * (2 * f - 1))[:, None]
        toe = np.where(stance, 0.0, toe_low_m[side] + 0.05 * np.abs(np.cos(np.pi * f)))
        feet[:, side, 1, 1] = toe
        feet[:, side, 0, 1] = np.where(stance, 0.0, 0.06)
        force[:, side, 1] = np.where(stance, 400.0, 0.0)
        force[:, side, 0] = np.where(stance, np.where(f < 0.5, -50.0, push_n[side]), 0.0)
        q[:, side, KNEE] = 0.3 + np.where(
            stance, 0.0, (knee_peak_rad[side] - 0.3) * np.sin(np.pi * f)
        )
    return make_record(
        contact=walking_contact(),
        q=q,
        ground_force_n=force,
        foot_point_m=feet,
    )


def test_clinical_measures_of_a_known_walk():
    record = _walk(
        heel_reach={LEFT: 0.2, RIGHT: 0.3},
        push_n={LEFT: 50.0, RIGHT: 100.0},
        toe_low_m={LEFT: 0.004, RIGHT: 0.012},
        knee_peak_rad={LEFT: 0.8, RIGHT: 1.1},
    )
    m = episode_metrics(record)
    left, right = m["legs"]["left"]["clinical"], m["legs"]["right"]["clinical"]
    assert m["legs"]["left"]["n_cycles"] >= 2
    assert left["stance_time_s"] == pytest.approx(STANCE_STEPS * DT)
    assert left["swing_time_s"] == pytest.approx(SWING_STEPS * DT)
    # the knee: 0.3 rad at toe-off up to its peak (the sine's peak falls on a sample)
    assert left["peak_knee_flexion_swing_deg"] == pytest.approx(math.degrees(0.8), abs=0.01)
    assert right["knee_flexion_range_swing_deg"] == pytest.approx(math.degrees(0.8), abs=0.5)

    # a heel strike is placed half a step before the first sample in contact: the leg's heel
    # is then between its last swing sample and its reach, the other heel 29.5 of its 36
    # stance steps back
    def step_length(reach, other_reach):
        own = 0.5 * (reach + reach * (2 * (SWING_STEPS - 1) / SWING_STEPS - 1))
        return own - other_reach * (1 - 2 * 29.5 / STANCE_STEPS)

    assert left["step_length_m"] == pytest.approx(step_length(0.2, 0.3))
    assert right["step_length_m"] == pytest.approx(step_length(0.3, 0.2))
    assert m["clinical"]["step_length_ratio"] == pytest.approx(
        step_length(0.2, 0.3) / step_length(0.3, 0.2)
    )
    # the impulses: 18 steps of braking, 18 of push per stance
    assert left["propulsive_impulse_n_s"] == pytest.approx(50.0 * 18 * DT)
    assert right["braking_impulse_n_s"] == pytest.approx(-50.0 * 18 * DT)
    assert m["clinical"]["impaired_propulsion_share"] == pytest.approx(1 / 3)
    assert m["clinical"]["stance_time_ratio"] == pytest.approx(1.0)
    # the toe's lowest point in mid-swing (a sample lands within 1/48 of the swing of it)
    slack = 0.05 * math.sin(math.pi / (2 * SWING_STEPS))
    assert 0.004 <= left["toe_clearance_m"] <= 0.004 + slack
    assert 0.012 <= right["toe_clearance_m"] <= 0.012 + slack
    assert MID_SWING[0] < 0.5 < MID_SWING[1]


def _scuffed(n, scuff_step, toe_low_m=0.0, side=RIGHT, failure="collapse"):
    """Toes 50 mm up throughout but one step's of ``side`` at ``toe_low_m``; ends in ``failure``."""
    feet = np.zeros((n, 2, 2, 2))
    feet[:, :, 1, 1] = 0.05
    feet[scuff_step, side, 1, 1] = toe_low_m
    record = make_record(n=n, foot_point_m=feet)
    return dataclasses.replace(record, failure=failure, terminated=bool(failure))


def test_a_toe_on_the_floor_in_mid_swing_and_the_fall_after_it():
    # toe-off at 0.6 of a 1.2 s cycle: the right leg's mid-swing is its phase 0.7-0.9, gait
    # time 0.84-1.08 s of each cycle; step i ends at (i + 1) 0.02 s
    scuff = round((3 * 1.2 + 0.96) / DT) - 1  # phase 0.8 of the fourth cycle
    m = episode_metrics(_scuffed(scuff + 25, scuff))["episode"]  # the fall 0.5 s later
    right = np.mod(DT * np.arange(1, scuff + 26) / 1.2, 1.0)
    in_mid = [((ph >= 0.7) & (ph < 0.9)).sum() for ph in (right, np.mod(right - 0.5, 1.0))]
    assert m["toe_scuff_percent"] == pytest.approx(100.0 / sum(in_mid))
    assert m["tripped"] is True
    late = episode_metrics(_scuffed(scuff + 55, scuff))["episode"]  # 1.1 s later: not a trip
    assert late["tripped"] is False and late["toe_scuff_percent"] > 0.0
    walked = episode_metrics(_scuffed(scuff + 25, scuff, failure=""))["episode"]
    assert walked["tripped"] is False
    # a toe 2 mm up clears; the left toe is in stance at that time (its phase 0.3)
    for clear in (_scuffed(scuff + 25, scuff, 0.002), _scuffed(scuff + 25, scuff, side=LEFT)):
        m = episode_metrics(clear)["episode"]
        assert m["toe_scuff_percent"] == 0.0 and m["tripped"] is False


def test_suspended_walks_have_no_floor_measures():
    record = make_record(mode="suspended")
    clinical = episode_metrics(record)["legs"]["left"]["clinical"]
    for key in ("step_length_m", "toe_clearance_m", "propulsive_impulse_n_s"):
        assert math.isnan(clinical[key])
    assert clinical["stance_time_s"] == pytest.approx(0.6 * 1.2, rel=0.05)


def test_the_wearer_effort_and_the_device_share():
    wearer = np.zeros((N, 2, 3))
    exo = np.zeros((N, 2, 2))
    qd = np.zeros((N, 2, 3))
    wearer[:, LEFT, KNEE], exo[:, LEFT, KNEE], qd[:, LEFT, KNEE] = 10.0, 30.0, 1.0
    wearer[:, RIGHT, 0] = np.where(np.arange(N) % 2 == 0, 40.0, -40.0)  # healthy hip, ±40
    record = make_record(
        contact=walking_contact(), wearer_torque_nm=wearer, exo_torque_nm=exo, qd=qd
    )
    m = episode_metrics(record)
    left = m["legs"]["left"]
    assert left["effort"]["knee"]["rms_torque_nm"] == pytest.approx(10.0)
    assert left["effort"]["knee"]["capacity_used"] == pytest.approx(0.1)  # of 100 N·m
    assert left["effort"]["knee"]["peak_capacity_used"] == pytest.approx(0.1)
    assert left["effort"]["knee"]["positive_power_w"] == pytest.approx(10.0)
    window_s = np.count_nonzero(record.elapsed_s >= 1.0 - 1e-9) * DT
    assert left["effort"]["knee"]["positive_work_j"] == pytest.approx(10.0 * window_s)
    assert left["effort"]["rms_torque_nm"] == pytest.approx(10.0)
    for phase in ("all", "stance", "swing"):
        assert left["knee"]["exo_share"][phase] == pytest.approx(0.75)
    assert math.isnan(left["hip"]["exo_share"]["all"])  # no torque at all
    assert left["exo_share"]["all"] == pytest.approx(0.75)  # the knee's: the hip has none
    right = m["legs"]["right"]["effort"]
    assert right["hip"]["rms_torque_nm"] == pytest.approx(40.0)
    assert right["hip"]["positive_power_w"] == 0.0  # the joint does not move
    assert share(np.array([1.0, -1.0]), np.array([-3.0, 3.0])) == pytest.approx(0.25)


def test_the_legs_share_sums_both_motorised_joints_before_dividing():
    wearer = np.zeros((N, 2, 3))
    exo = np.zeros((N, 2, 2))
    wearer[:, LEFT, 0], exo[:, LEFT, 0] = 30.0, -10.0  # hip: 10 / 40
    wearer[:, LEFT, KNEE], exo[:, LEFT, KNEE] = 5.0, 15.0  # knee: 15 / 20
    wearer[:, LEFT, 2] = 100.0  # the ankle has no motor: not in the leg's share
    record = make_record(contact=walking_contact(), wearer_torque_nm=wearer, exo_torque_nm=exo)
    left = episode_metrics(record)["legs"]["left"]
    assert left["hip"]["exo_share"]["all"] == pytest.approx(0.25)
    assert left["knee"]["exo_share"]["all"] == pytest.approx(0.75)
    assert left["exo_share"]["all"] == pytest.approx(25.0 / 60.0)  # not the joints' mean, 0.5
