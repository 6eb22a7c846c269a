"""Synthetic walking records of three policies and a report context, shared by the report tests."""

import math

import numpy as np

from exo_rl.config.reward import TERM_NAMES
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.report import ReportContext

DT = 0.02
PERIOD = 1.2  # 60 steps per cycle
N = 300  # 6 s
STANCE_STEPS = 36  # 60 % stance
SIDES = ("left", "right")
HIP, KNEE = 0, 1
TITLE = "Report of <b>policies</b> & friends"
CONFIG_YAML = "env:\n  impairment:\n    side: left\n"


def make_record(
    seed,
    impaired_side="left",
    impaired_offset_deg=5.0,
    healthy_offset_deg=1.0,
    torque=False,
    failure="",
    physics_error="",
    stiff=False,
):
    """A walking record: the knee off its reference by twice the hip's offset.

    stiff: the impaired foot never leaves the floor (no swing samples, no cycle).
    """
    t = DT * np.arange(1, N + 1)
    steps = np.arange(N)
    contact = np.zeros((N, 2))
    q_ref = np.zeros((N, 2, 3))
    com = np.zeros((N, 2, 3))
    for i, lag in ((1, 0.0), (0, 0.5)):  # right, then left half a cycle later
        contact[:, i] = np.mod(steps - 10 - 30 * (i == 0), 60) < STANCE_STEPS
        wave = np.sin(2 * np.pi * (t / PERIOD - lag))
        q_ref[:, i, HIP], q_ref[:, i, KNEE] = 0.4 * wave, 0.6 * wave
        com[:, i] = 0.5 + np.array([0.02, 0.06, 0.1]) * wave[:, None]
    if stiff:
        contact[:, SIDES.index(impaired_side)] = 1.0
    q = q_ref.copy()
    for i, side in enumerate(SIDES):
        offset = math.radians(impaired_offset_deg if side == impaired_side else healthy_offset_deg)
        q[:, i, HIP] += offset
        q[:, i, KNEE] += 2.0 * offset
    tau = np.zeros((N, 2, 2))
    if torque:
        i = SIDES.index(impaired_side)
        stance = contact[:, i] > 0
        tau[:, i, HIP] = np.where(stance, 20.0, 8.0)
        tau[:, i, KNEE] = np.where(stance, 45.0, 10.0)  # over the 40 N·m limit in stance
    wearer = np.zeros((N, 2, 3))
    force = np.zeros((N, 2, 2))
    feet = np.zeros((N, 2, 2, 2))
    for i, side in enumerate(SIDES):
        strength = 0.5 if side == impaired_side else 1.0
        wearer[:, i, :2] = strength * 30.0 * q_ref[:, i, :2] - tau[:, i]
        stance = contact[:, i] > 0
        force[:, i, 1] = np.where(stance, 400.0, 0.0)
        since = np.mod(steps - 10 - 30 * (i == 0), 60) / STANCE_STEPS  # 0-1 over stance
        force[:, i, 0] = np.where(stance, 60.0 * np.sin(2 * np.pi * since) * -1.0, 0.0)
        feet[:, i, :, 0] = 0.3 * np.cos(2 * np.pi * t / PERIOD + np.pi * i)[:, None]
        swing_height = np.where(stance, 0.0, 0.05 * np.sin(np.pi * np.clip(since - 1, 0, 1)))
        feet[:, i, :, 1] = swing_height[:, None]
    reward = np.full(N, 0.5)
    terms = {name: np.zeros(N) for name in TERM_NAMES}
    terms[TERM_NAMES[0]] = reward
    return EpisodeRecord(
        time_s=t,
        gait_time_s=t,
        phase_estimate=np.mod(t / PERIOD + 0.01, 1.0),  # 1 % of a cycle ahead
        q=q,
        qd=np.gradient(q, DT, axis=0),
        q_ref=q_ref,
        exo_torque_nm=tau,
        wearer_torque_nm=wearer,
        support_torque_nm=np.zeros((N, 2, 3)),
        resistance_torque_nm=np.zeros((N, 2, 3)),
        contact=contact,
        ground_force_n=force,
        foot_point_m=feet,
        com_height_m=com,
        reward=reward,
        terms=terms,
        seed=seed,
        impaired_side=impaired_side,
        failure=failure,
        physics_error=physics_error,
        terminated=bool(failure),
        truncated=not failure,
        dt_s=DT,
        design_limit_nm=np.array([60.0, 40.0]),
        peak_torque_nm=np.array([80.0, 60.0]),
        wearer_capacity_nm=np.array([[60.0, 30.0, 30.0], [120.0, 120.0, 120.0]])
        if impaired_side == "left"
        else np.array([[120.0, 120.0, 120.0], [60.0, 30.0, 30.0]]),
        period_s=PERIOD,
        toe_off_phase=0.6,
        mode="treadmill",
    )


def synthetic_records(reverse_random=False):
    random_side = [
        make_record(0, "left", impaired_offset_deg=4.0, healthy_offset_deg=1.0),
        make_record(1, "right", impaired_offset_deg=4.0, healthy_offset_deg=1.0),
    ]
    return {
        "zero torque": [
            make_record(0, impaired_offset_deg=5.0, failure="collapse"),
            make_record(1, impaired_offset_deg=6.0, physics_error="mjWARN_BADQACC", stiff=True),
        ],
        "assist <A>": [
            make_record(0, impaired_offset_deg=2.0, torque=True),
            make_record(1, impaired_offset_deg=3.0, torque=True),
        ],
        "random side": random_side[::-1] if reverse_random else random_side,
    }


def context(title=TITLE, seeds=(0, 1)):
    return ReportContext(
        title=title,
        command="python evaluate.py runs/x --seeds 0 1",
        config_yaml=CONFIG_YAML,
        seeds=seeds,
        notes=("training took 12 min",),
    )
