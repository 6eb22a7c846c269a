"""Synthetic episode records and a constant policy, shared by the evaluation tests."""

import numpy as np

from exo_rl.config.reward import TERM_NAMES
from exo_rl.evaluation.record import EpisodeRecord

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
        "wearer_torque_nm": np.zeros((n, 2, 3)),
        "support_torque_nm": np.zeros((n, 2, 3)),
        "resistance_torque_nm": np.zeros((n, 2, 3)),
        "contact": np.zeros((n, 2)),
        "ground_force_n": np.zeros((n, 2, 2)),
        "foot_point_m": np.zeros((n, 2, 2, 2)),
        "com_height_m": np.zeros((n, 2, 3)),
        "reward": np.zeros(n),
    }
    fields.update(arrays)
    fields.setdefault("gait_time_s", fields["time_s"])  # no stride variability
    fields.setdefault("phase_estimate", np.mod(fields["gait_time_s"] / PERIOD, 1.0))  # exact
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
        wearer_capacity_nm=np.full((2, 3), 100.0),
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


class ConstantPolicy:
    """A constant normalised action, behind SB3's predict."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32)
        self.calls = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        self.calls += 1
        return self.action, state
