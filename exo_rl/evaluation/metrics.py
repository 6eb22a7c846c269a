"""Gait-analysis metrics of one recorded episode (pure numpy: no simulator).

The gait events and cycles they use come from :mod:`exo_rl.evaluation.cycles`; their summary
over episodes from :mod:`exo_rl.evaluation.aggregation`.

Metrics of one episode (:func:`episode_metrics`), nested dicts; ``<side>`` is "left" / "right",
``<joint>`` "hip" / "knee", ``<phase>`` "swing" / "stance", ``<segment>`` "thigh" / "shank" /
"foot". Unless said otherwise a quantity is over the samples after ``settle_s`` (the *window*),
stance and swing per sample from the cleaned contact (suspended: the reference clock)::

    episode.seed                      reset seed (int or None; not averaged by aggregate)
    episode.impaired_side             "left" / "right"
    episode.failure                   "" / "instability" / "collapse" / "joint_stop: ..."
    episode.physics_error             MuJoCo instability, "" if none
    episode.return                    Σ reward over the whole episode
    episode.reward_terms.<term>       Σ of each weighted reward term over the whole episode
    episode.steps                     recorded policy steps
    episode.duration_s                recorded time, s (steps · dt)
    episode.window_s                  analysed time after settle_s, s
    episode.fell                      failure == "collapse"
    episode.instability               physics_error != ""
    episode.joint_stop                failure starts with "joint_stop"
    episode.toe_scuff_percent         share of the steps of the legs' mid-swings (both legs,
                                      the whole episode) with the toe on the floor, %
                                      (:func:`exo_rl.evaluation.clinical.toe_scuffs`)
    episode.tripped                   the failure came within 1 s of such a scuff
    episode.phase_error_rms           RMS of the device's gait-phase estimate minus the
                                      wearer's phase (gait_time_s / period_s), wrapped to
                                      ±0.5, fraction of a cycle
    legs.<side>.impaired              bool
    legs.<side>.n_cycles              complete gait cycles after settle_s
    legs.<side>.cycle_duration_s      mean cycle duration, s
    legs.<side>.stance_percent        mean toe-off, % of the leg's cycle
    legs.<side>.com_excursion_mm.<segment>   mean over cycles of max - min of the segment's
                                             centre-of-mass height, mm
    legs.<side>.<joint>.tracking_rmse_deg    RMS of angle - reference angle, deg
    legs.<side>.<joint>.rmse_vs_healthy_deg  impaired leg only: RMS of its angle against the
                                             healthy leg's angle half a period earlier, deg
    legs.<side>.<joint>.peak_torque_nm.<phase>   max |τ_exo| over that phase's samples, N·m
    legs.<side>.<joint>.rms_torque_nm.<phase>    RMS τ_exo over that phase's samples, N·m
    legs.<side>.<joint>.fraction_over_limit  fraction of samples over the design limit (over_limit)
    legs.<side>.<joint>.positive_work_j      Σ max(P, 0) dt, P = τ_exo · q̇, J
    legs.<side>.<joint>.energy_j             Σ |P| dt, J
    legs.<side>.<joint>.positive_power_w     positive_work_j / window_s, W
    legs.<side>.<joint>.mean_abs_power_w     energy_j / window_s, W
    legs.<side>.<joint>.exo_share.<phase>    the device's share of the joint's active torque
    legs.<side>.exo_share.<phase>            the device's share of the leg's (hip and knee)
    legs.<side>.effort.*              the wearer's own effort (:mod:`exo_rl.evaluation.effort`)
    legs.<side>.clinical.*            clinical gait measures (:mod:`exo_rl.evaluation.clinical`)
    clinical.*                        their symmetry between the legs (the same module)
    exo.fraction_over_limit_any       fraction of samples with any motor over its limit
    exo.positive_work_j / energy_j / positive_power_w / mean_abs_power_w   all motors
    symmetry.<joint>.rom_left_deg / rom_right_deg   range of motion of the leg's mean cycle
    symmetry.<joint>.rom_symmetry_index   2 |ROM_L - ROM_R| / (ROM_L + ROM_R) (0: symmetric)
    symmetry.phase_lag_cycles         how far the left hip runs behind the right, fraction of
                                      the cycle in [0, 1) (a healthy gait: about 0.5), from
                                      the peak of their cross-correlation over one period

Undefined quantities are NaN: no sample in the window or in a phase (e.g. ``peak_torque_nm
.swing`` of a leg that never lifts its foot), no complete cycle (``n_cycles`` 0: cycle,
excursion and symmetry values), a window shorter than one period (``phase_lag_cycles``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.evaluation.clinical import (
    episode_clinical,
    in_mid_swing,
    leg_clinical,
    toe_scuffs,
    tripped,
)
from exo_rl.evaluation.cycles import (
    SETTLE_S,
    TIME_SLACK_S,
    BoolArray,
    LegCycles,
    LegEvents,
    clock_times,
    gait_events,
    resample_cycles,
    window_mask,
)
from exo_rl.evaluation.effort import exo_shares, leg_effort
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.reductions import mean, peak_abs, ratio, rms
from exo_rl.names import HALF_CYCLE, MOTORISED_JOINTS, SEGMENTS, SIDES, Side

FloatArray = NDArray[np.float64]
Metrics = dict[str, Any]

M_TO_MM = 1000.0

# Vertical excursions of the segments' centres of mass in the paper's loaded walking
# simulation, mm: Ning et al. 2025, "Kinematics and dynamics analysis of lower limb
# rehabilitation exoskeleton robots" (loaded walking simulation). Compare with
# legs.<side>.com_excursion_mm.
PAPER_COM_EXCURSION_MM: dict[str, float] = {"thigh": 41.1, "shank": 116.9, "foot": 213.6}


def _power_metrics(power_w: FloatArray, dt_s: float, window_s: float) -> dict[str, float]:
    positive = float(np.sum(np.maximum(power_w, 0.0))) * dt_s
    energy = float(np.sum(np.abs(power_w))) * dt_s
    return {
        "positive_work_j": positive,
        "energy_j": energy,
        "positive_power_w": ratio(positive, window_s),
        "mean_abs_power_w": ratio(energy, window_s),
    }


# A torque clipped to its design limit in float32 (the action: limit / peak, times the peak)
# comes out up to 2 ulp of float32 above it (40 N·m: 40.0000012): not over the limit.
LIMIT_ROUNDING = 1e-6  # relative


def over_limit(tau_nm: FloatArray, limit_nm: FloatArray | float) -> BoolArray:
    """Where |τ| is above the design limit by more than float32 rounding (LIMIT_ROUNDING)."""
    over: BoolArray = np.abs(tau_nm) > np.asarray(limit_nm) * (1.0 + LIMIT_ROUNDING)
    return over


def _joint_metrics(
    record: EpisodeRecord, i: int, j: int, window: BoolArray, stance: BoolArray
) -> Metrics:
    """Tracking, torque and power metrics of joint j (hip 0, knee 1) of leg i."""
    tau = record.exo_torque_nm[window, i, j]
    in_stance = stance[window]
    error = record.q[window, i, j] - record.q_ref[window, i, j]
    phases = {"swing": tau[~in_stance], "stance": tau[in_stance]}
    errors = {"swing": error[~in_stance], "stance": error[in_stance]}
    window_s = float(np.count_nonzero(window)) * record.dt_s
    over = over_limit(tau, record.design_limit_nm[j])
    return {
        "tracking_rmse_deg": math.degrees(rms(error)),
        # the signed mean error per phase (flexion positive): the part of the RMSE a constant
        # offset explains (the treadmill's stance flexion bias, README "The generalist")
        "tracking_bias_deg": {phase: math.degrees(mean(e)) for phase, e in errors.items()},
        "peak_torque_nm": {phase: peak_abs(x) for phase, x in phases.items()},
        "rms_torque_nm": {phase: rms(x) for phase, x in phases.items()},
        "fraction_over_limit": mean(over.astype(np.float64)),
        **_power_metrics(tau * record.qd[window, i, j], record.dt_s, window_s),
    }


def _rmse_vs_healthy_deg(
    record: EpisodeRecord, joint: int, window: BoolArray, t_from: float
) -> float:
    """RMS of the impaired leg's angle against the healthy leg's half a cycle earlier, deg.

    Half a cycle of the wearer's gait clock (``gait_time_s``).
    """
    impaired = SIDES.index(record.impaired_side)
    healthy = 1 - impaired
    tau = record.gait_time_s
    if not np.any(window):
        return math.nan
    earlier_tau = tau[window] - HALF_CYCLE * record.period_s
    earlier = clock_times(record, earlier_tau)
    valid = earlier >= t_from - TIME_SLACK_S
    if not np.any(valid):
        return math.nan
    healthy_then = np.interp(earlier[valid], record.time_s, record.q[:, healthy, joint])
    return math.degrees(rms(record.q[window, impaired, joint][valid] - healthy_then))


def _com_excursion_mm(record: EpisodeRecord, events: LegEvents) -> dict[str, float]:
    i = SIDES.index(events.side)
    out: dict[str, float] = {}
    for k, segment in enumerate(SEGMENTS):
        spans = []
        for start, end in zip(events.cycle_start_s, events.cycle_end_s, strict=True):
            inside = (record.time_s >= start) & (record.time_s <= end)
            if np.any(inside):
                z = record.com_height_m[inside, i, k]
                spans.append(float(np.max(z) - np.min(z)))
        out[segment] = M_TO_MM * mean(np.asarray(spans))
    return out


def phase_lag_cycles(left: FloatArray, right: FloatArray, dt_s: float, period_s: float) -> float:
    """How far ``left`` runs behind ``right`` as a fraction of the cycle, in [0, 1).

    The lag maximises the correlation (Pearson, over the overlap) of left(t) with
    right(t - lag) for lags over one period, refined between samples by a parabola through
    the peak and its neighbours. Both signals are sampled every ``dt_s`` on the same clock.

    Returns:
        The lag over ``period_s``, or NaN if the signals are shorter than one period and a few
        samples, or constant.
    """
    x, y = np.asarray(left, dtype=np.float64), np.asarray(right, dtype=np.float64)
    n_lags = round(period_s / dt_s)
    if x.size != y.size or x.size < n_lags + 3 or n_lags < 2:
        return math.nan
    lags = np.arange(-1, n_lags + 1)
    corr = np.array([_pearson(*_overlap(x, y, int(k))) for k in lags])
    if not np.all(np.isfinite(corr)):
        return math.nan
    k = 1 + int(np.argmax(corr[1:-1]))  # index into lags of the best lag in [0, n_lags)
    below, peak, above = corr[k - 1], corr[k], corr[k + 1]
    curvature = below - 2.0 * peak + above
    shift = 0.5 * (below - above) / curvature if curvature < 0.0 else 0.0
    lag = float(np.mod((lags[k] + shift) * dt_s / period_s, 1.0))
    return 0.0 if lag >= 1.0 else lag


def _overlap(x: FloatArray, y: FloatArray, k: int) -> tuple[FloatArray, FloatArray]:
    """x[i] paired with y[i - k] where both exist."""
    if k >= 0:
        return x[k:], y[: y.size - k]
    return x[: x.size + k], y[-k:]


def _pearson(a: FloatArray, b: FloatArray) -> float:
    a, b = a - np.mean(a), b - np.mean(b)
    den = math.sqrt(float(np.dot(a, a)) * float(np.dot(b, b)))
    return float(np.dot(a, b)) / den if den > 0.0 else math.nan


def _symmetry(
    cycles: Mapping[Side, LegCycles], record: EpisodeRecord, window: BoolArray
) -> Metrics:
    out: Metrics = {}
    for joint in MOTORISED_JOINTS:
        rom = {}
        for side in SIDES:
            profile = cycles[side].angle_deg[joint]
            mean_cycle = np.mean(profile, axis=0) if profile.shape[0] else np.zeros(0)
            rom[side] = float(np.ptp(mean_cycle)) if mean_cycle.size else math.nan
        total = rom["left"] + rom["right"]
        out[joint] = {
            "rom_left_deg": rom["left"],
            "rom_right_deg": rom["right"],
            "rom_symmetry_index": ratio(2.0 * abs(rom["left"] - rom["right"]), total),
        }
    hip = MOTORISED_JOINTS.index("hip")
    left, right = (record.q[window, SIDES.index(s), hip] for s in SIDES)
    out["phase_lag_cycles"] = phase_lag_cycles(left, right, record.dt_s, record.period_s)
    return out


def phase_error(record: EpisodeRecord) -> FloatArray:
    """The device's phase estimate minus the wearer's gait phase per step, in (-0.5, 0.5]."""
    truth = np.mod(record.gait_time_s / record.period_s, 1.0)
    return 0.5 - np.mod(0.5 - (record.phase_estimate - truth), 1.0)


def _episode_section(record: EpisodeRecord, window_s: float, window: BoolArray) -> Metrics:
    mid_swing = in_mid_swing(record)
    scuffs = toe_scuffs(record, mid_swing)
    return {
        "seed": record.seed,
        "impaired_side": record.impaired_side,
        "failure": record.failure,
        "physics_error": record.physics_error,
        "return": float(np.sum(record.reward)),
        "reward_terms": {name: float(np.sum(v)) for name, v in record.terms.items()},
        "steps": record.n_steps,
        "duration_s": record.n_steps * record.dt_s,
        "window_s": window_s,
        "fell": record.failure == "collapse",
        "instability": record.physics_error != "",
        "joint_stop": record.failure.startswith("joint_stop"),
        "toe_scuff_percent": 100.0 * ratio(float(np.sum(scuffs)), float(np.sum(mid_swing))),
        "tripped": tripped(record, scuffs),
        "phase_error_rms": rms(phase_error(record)[window]),
    }


def _exo_section(record: EpisodeRecord, window: BoolArray, window_s: float) -> Metrics:
    tau = record.exo_torque_nm[window]  # (n, 2, 2)
    over = np.any(over_limit(tau, record.design_limit_nm), axis=(1, 2))
    # Σ over motors of each motor's positive work is not the positive work of the summed
    # power (one motor may brake while another drives): sum the motors' own values.
    per_motor = [
        _power_metrics(tau[:, i, j] * record.qd[window, i, j], record.dt_s, window_s)
        for i in range(len(SIDES))
        for j in range(len(MOTORISED_JOINTS))
    ]
    totals = {key: float(sum(m[key] for m in per_motor)) for key in per_motor[0]}
    return {"fraction_over_limit_any": mean(over.astype(np.float64)), **totals}


def episode_metrics(record: EpisodeRecord, settle_s: float = SETTLE_S) -> Metrics:
    """Gait-analysis metrics of one episode (schema, units and NaN rules: module docstring).

    Args:
        record: the episode.
        settle_s: start-up time after the reset left out, s.

    Returns:
        Nested dicts of plain floats, ints, bools and strings.
    """
    window = window_mask(record, settle_s)
    window_s = float(np.count_nonzero(window)) * record.dt_s
    events = gait_events(record, settle_s)
    cycles = {side: resample_cycles(record, ev) for side, ev in events.items()}
    t_from = record.start_time_s + settle_s
    legs: Metrics = {}
    for i, side in enumerate(SIDES):
        ev, impaired = events[side], side == record.impaired_side
        leg: Metrics = {
            "impaired": impaired,
            "n_cycles": ev.n_cycles,
            "cycle_duration_s": mean(cycles[side].duration_s),
            "stance_percent": cycles[side].mean_toe_off_percent,
            "com_excursion_mm": _com_excursion_mm(record, ev),
            "effort": leg_effort(record, i, window),
            "clinical": leg_clinical(record, ev),
        }
        shares, leg["exo_share"] = exo_shares(record, i, window, ev.stance)
        for j, joint in enumerate(MOTORISED_JOINTS):
            leg[joint] = _joint_metrics(record, i, j, window, ev.stance)
            leg[joint]["exo_share"] = shares[joint]
            if impaired:
                leg[joint]["rmse_vs_healthy_deg"] = _rmse_vs_healthy_deg(record, j, window, t_from)
        legs[side] = leg
    return {
        "episode": _episode_section(record, window_s, window),
        "legs": legs,
        "exo": _exo_section(record, window, window_s),
        "symmetry": _symmetry(cycles, record, window),
        "clinical": episode_clinical(
            {side: legs[side]["clinical"] for side in SIDES}, record.impaired_side
        ),
    }
