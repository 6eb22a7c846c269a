"""Clinical gait measures of a recorded episode, as gait labs report them (pure numpy).

Per leg, means over the leg's complete cycles after the settle time
(:func:`exo_rl.evaluation.cycles.gait_events`: heel strike to heel strike, toe-off between)::

    legs.<side>.clinical.peak_knee_flexion_swing_deg   max knee flexion from toe-off to the next
                                                       heel strike, deg (stiff-knee gait: low)
    legs.<side>.clinical.knee_flexion_range_swing_deg  that peak less the flexion at toe-off, deg
    legs.<side>.clinical.stance_time_s                 heel strike to toe-off, s
    legs.<side>.clinical.swing_time_s                  toe-off to the next heel strike, s
    legs.<side>.clinical.step_length_m                 at each of the leg's heel strikes, how far
                                                       its heel is ahead of the other's, m
    legs.<side>.clinical.toe_clearance_m               the lowest toe height in mid-swing (the
                                                       middle half of the swing time), m
    legs.<side>.clinical.propulsive_impulse_n_s        ∫ max(F_anterior, 0) dt over stance, N·s
    legs.<side>.clinical.braking_impulse_n_s           ∫ min(F_anterior, 0) dt over stance, N·s

and per episode, the impaired leg against the healthy one::

    clinical.stance_time_ratio          impaired / healthy stance time (1: symmetric)
    clinical.swing_time_ratio           impaired / healthy swing time
    clinical.step_length_ratio          impaired / healthy step length
    clinical.impaired_propulsion_share  impaired propulsive impulse / both legs' (0.5: symmetric)

Sources. Peak knee flexion in swing and the knee's range over swing are the measures of
stiff-knee gait after stroke (Kerrigan D.C., Gronley J., Perry J., Am. J. Phys. Med. Rehabil.
70(6): 294-300, 1991; Goldberg S.R., Õunpuu S., Delp S.L., J. Biomech. 36(8): 1111-1116,
2003). Stance, swing and step-length symmetry as ratios of the two legs (Patterson K.K. et al.,
Gait Posture 31(2): 241-246, 2010, who put the larger value on top; here the impaired leg is,
so that the ratio also says which leg is longer). The paretic leg's share of the anterior
ground-reaction impulse (Bowden M.G., Balasubramanian C.K., Neptune R.R., Kautz S.A., Stroke
37(3): 872-876, 2006; 0.5 is symmetric, hemiparetic walkers mostly below). Minimum toe clearance
in mid-swing, the measure of tripping risk (Begg R. et al., Gait Posture 25(2): 191-198, 2007).

On the treadmill the pelvis is held fore and aft (the harness), so the anterior impulses need
not balance there; overground they propel the body. Suspended (no floor): the feet and ground
reactions have no meaning, and step length, toe clearance and the impulses are NaN.
"""

from __future__ import annotations

import math

import numpy as np

from exo_rl.evaluation.cycles import LegEvents
from exo_rl.evaluation.record import ANTERIOR, SUPERIOR, EpisodeRecord
from exo_rl.evaluation.reductions import mean, ratio
from exo_rl.names import FOOT_POINTS, HALF_CYCLE, JOINTS, MID_SWING, SIDES, mid_swing_phases

HEEL, TOE = FOOT_POINTS.index("heel"), FOOT_POINTS.index("toe")
KNEE = JOINTS.index("knee")
# A toe this low over the floor's plane touches it (the soft contacts yield a millimetre or
# two under a loaded foot), m.
SCUFF_HEIGHT_M = 0.001
# A failure this soon after a toe touched the floor in mid-swing counts as a trip, s (the
# wearers of the held-out suite fall 0.5-1.0 s after their toes catch).
TRIP_WINDOW_S = 1.0


def _between(record: EpisodeRecord, start: float, end: float) -> np.ndarray:
    return np.asarray((record.time_s >= start) & (record.time_s < end))


def _knee_in_swing(record: EpisodeRecord, i: int, events: LegEvents) -> tuple[float, float]:
    """Mean over cycles of the peak knee flexion in swing and its rise from toe-off, deg."""
    peaks, ranges = [], []
    knee = record.q[:, i, KNEE]
    for toe_off, end in zip(events.cycle_toe_off_s, events.cycle_end_s, strict=True):
        swing = _between(record, toe_off, end)
        if np.any(swing):
            peak = float(np.max(knee[swing]))
            peaks.append(peak)
            ranges.append(peak - float(np.interp(toe_off, record.time_s, knee)))
    return math.degrees(mean(np.asarray(peaks))), math.degrees(mean(np.asarray(ranges)))


def _toe_clearance_m(record: EpisodeRecord, i: int, events: LegEvents) -> float:
    lows = []
    toe = record.foot_point_m[:, i, TOE, SUPERIOR]
    lo, hi = MID_SWING
    for toe_off, end in zip(events.cycle_toe_off_s, events.cycle_end_s, strict=True):
        swing = end - toe_off
        mid = _between(record, toe_off + lo * swing, toe_off + hi * swing)
        if np.any(mid):
            lows.append(float(np.min(toe[mid])))
    return mean(np.asarray(lows))


def in_mid_swing(record: EpisodeRecord) -> np.ndarray:
    """Per step and leg, the leg in the middle of its swing, bool (N, 2) [step, side].

    The swing is the reference's, by the wearer's gait clock (the left leg half a cycle after
    the right): :data:`exo_rl.names.MID_SWING` of the time from its toe-off to its heel
    strike, the window the reward's ``toe_clearance_l1`` counts.
    """
    right = np.mod(record.gait_time_s / record.period_s, 1.0)
    phase = np.stack([np.mod(right - HALF_CYCLE, 1.0), right], axis=1)  # [left, right]
    lo, hi = mid_swing_phases(record.toe_off_phase)
    mid: np.ndarray = (phase >= lo) & (phase < hi)
    return mid


def toe_scuffs(record: EpisodeRecord, mid_swing: np.ndarray) -> np.ndarray:
    """Per step and leg, its toe on the floor (below :data:`SCUFF_HEIGHT_M`) in ``mid_swing``.

    ``mid_swing`` is :func:`in_mid_swing`'s; a suspended wearer never scuffs.
    """
    if record.mode == "suspended":
        return np.zeros_like(mid_swing)
    scuffs: np.ndarray = mid_swing & (record.foot_point_m[:, :, TOE, SUPERIOR] < SCUFF_HEIGHT_M)
    return scuffs


def tripped(record: EpisodeRecord, scuffs: np.ndarray) -> bool:
    """The episode failed within :data:`TRIP_WINDOW_S` of a toe scuff (``toe_scuffs``)."""
    if not record.failure:
        return False
    recent = record.time_s > record.time_s[-1] - TRIP_WINDOW_S
    return bool(np.any(scuffs[recent]))


def _step_length_m(record: EpisodeRecord, i: int, events: LegEvents) -> float:
    """Mean over the leg's heel strikes (those of its cycles) of its heel ahead of the other's."""
    strikes = events.cycle_start_s
    if strikes.size == 0:
        return math.nan
    heel = record.foot_point_m[:, :, HEEL, ANTERIOR]
    own = np.interp(strikes, record.time_s, heel[:, i])
    other = np.interp(strikes, record.time_s, heel[:, 1 - i])
    return mean(own - other)


def _impulses_n_s(record: EpisodeRecord, i: int, events: LegEvents) -> tuple[float, float]:
    """Mean over cycles of the propulsive and braking impulses of the leg's stance, N·s."""
    propulsive, braking = [], []
    anterior = record.ground_force_n[:, i, ANTERIOR]
    for start, toe_off in zip(events.cycle_start_s, events.cycle_toe_off_s, strict=True):
        force = anterior[_between(record, start, toe_off)]
        propulsive.append(float(np.sum(np.maximum(force, 0.0))) * record.dt_s)
        braking.append(float(np.sum(np.minimum(force, 0.0))) * record.dt_s)
    return mean(np.asarray(propulsive)), mean(np.asarray(braking))


def leg_clinical(record: EpisodeRecord, events: LegEvents) -> dict[str, float]:
    """``legs.<side>.clinical`` of the leg of ``events`` (module docstring)."""
    i = SIDES.index(events.side)
    peak, rise = _knee_in_swing(record, i, events)
    stance = events.cycle_toe_off_s - events.cycle_start_s
    swing = events.cycle_end_s - events.cycle_toe_off_s
    on_floor = record.mode != "suspended"
    propulsive, braking = _impulses_n_s(record, i, events) if on_floor else (math.nan,) * 2
    return {
        "peak_knee_flexion_swing_deg": peak,
        "knee_flexion_range_swing_deg": rise,
        "stance_time_s": mean(stance),
        "swing_time_s": mean(swing),
        "step_length_m": _step_length_m(record, i, events) if on_floor else math.nan,
        "toe_clearance_m": _toe_clearance_m(record, i, events) if on_floor else math.nan,
        "propulsive_impulse_n_s": propulsive,
        "braking_impulse_n_s": braking,
    }


def episode_clinical(legs: dict[str, dict[str, float]], impaired_side: str) -> dict[str, float]:
    """``clinical`` of an episode from its legs' :func:`leg_clinical` (module docstring)."""
    impaired = legs[impaired_side]
    healthy = legs[next(s for s in SIDES if s != impaired_side)]

    def of(key: str) -> float:
        return ratio(impaired[key], healthy[key])

    total = impaired["propulsive_impulse_n_s"] + healthy["propulsive_impulse_n_s"]
    return {
        "stance_time_ratio": of("stance_time_s"),
        "swing_time_ratio": of("swing_time_s"),
        "step_length_ratio": of("step_length_m"),
        "impaired_propulsion_share": ratio(impaired["propulsive_impulse_n_s"], total),
    }
