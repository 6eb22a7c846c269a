"""Gait-analysis metrics of recorded episodes (pure numpy: no simulator).

Gait events and cycles (:func:`gait_events`, the one owner of the cycle segmentation; the
metrics and :mod:`exo_rl.evaluation.plots` both use it):

- With foot contact (treadmill, overground), per leg: heel strike = contact onset (0 -> 1),
  toe-off = contact end (1 -> 0), each placed half a step before the first sample that shows it.
  The contact signal is first cleaned by a running majority over ±:data:`DEBOUNCE_S`, so that
  a scuff of the swing foot or a bounce at heel strike shorter than that makes no event (such
  noise within DEBOUNCE_S of a real event can move that event by up to DEBOUNCE_S).
- Suspended (no contact), per leg from the reference clock: the right leg's phase is
  ``(t / period_s) % 1``, the left leg's half a cycle later; heel strike at phase 0, stance
  where phase < ``toe_off_phase``.
- A gait cycle of a leg runs from one of its heel strikes to the next. The first ``settle_s``
  after the reset are ignored (no event before, no sample in the metrics), and so are partial
  cycles at either end, and cycles whose duration differs from the reference's ``period_s`` by
  more than :data:`CYCLE_DURATION_TOLERANCE` (events the debouncing could not clean).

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
    legs.<side>.<joint>.fraction_over_limit  fraction of samples with |τ| > design limit
    legs.<side>.<joint>.positive_work_j      Σ max(P, 0) dt, P = τ_exo · q̇, J
    legs.<side>.<joint>.energy_j             Σ |P| dt, J
    legs.<side>.<joint>.positive_power_w     positive_work_j / window_s, W
    legs.<side>.<joint>.mean_abs_power_w     energy_j / window_s, W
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

:func:`aggregate` summarises episodes: ``{"mean", "sd", "n"}`` for every numeric leaf (over its
finite values; sd with ddof 1, NaN below two), ``{"count", "n", "fraction"}`` for booleans,
``{"counts": {value: n}}`` for strings, ``{"values": [...]}`` for ``seed``; plus ``n_episodes``.
:func:`to_jsonable` turns either into plain Python for ``json.dump``.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES, Side

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Metrics = dict[str, Any]

SETTLE_S = 1.0  # default start-up time left out of every metric, s
Clock = Literal["contact", "reference"]  # what delimits gait cycles (gait_events)
DEBOUNCE_S = 0.08  # contact runs and gaps up to about this long make no gait event, s
CYCLE_DURATION_TOLERANCE = 0.3  # cycles off period_s by more than this fraction are dropped
N_POINTS = 101  # samples of a resampled cycle: 0, 1, ..., 100 %
HALF_CYCLE = 0.5  # the left leg runs half a cycle after the right
CONTACT_THRESHOLD = 0.5  # EpisodeRecord.contact is 1.0 / 0.0
M_TO_MM = 1000.0
PERCENT = 100.0
_EPS_S = 1e-9  # slack on time comparisons, s

# Vertical excursions of the segments' centres of mass in the paper's loaded walking
# simulation, mm: Ning et al. 2025, "Kinematics and dynamics analysis of lower limb
# rehabilitation exoskeleton robots" (loaded walking simulation). Compare with
# legs.<side>.com_excursion_mm.
PAPER_COM_EXCURSION_MM: dict[str, float] = {"thigh": 41.1, "shank": 116.9, "foot": 213.6}

# Keys that identify an episode rather than measure it: aggregate lists them.
_IDENTIFIERS = frozenset({"seed"})


@dataclass(frozen=True)
class LegEvents:
    """Gait events of one leg after the settle time (times on the record's clock, s).

    Attributes:
        side: "left" or "right".
        heel_strike_s: every heel strike after the settle time, shape (k,).
        toe_off_s: every toe-off after the settle time, shape (m,).
        cycle_start_s: start (heel strike) of each complete cycle kept, shape (n_cycles,).
        cycle_end_s: its end (the next heel strike), shape (n_cycles,).
        cycle_toe_off_s: its toe-off, shape (n_cycles,).
        stance: True where the leg is in stance at each sample, shape (N,).
    """

    side: Side
    heel_strike_s: FloatArray
    toe_off_s: FloatArray
    cycle_start_s: FloatArray
    cycle_end_s: FloatArray
    cycle_toe_off_s: FloatArray
    stance: BoolArray

    @property
    def n_cycles(self) -> int:
        """Number of complete cycles."""
        return int(self.cycle_start_s.size)


@dataclass(frozen=True)
class LegCycles:
    """One leg's cycles resampled over 0-100 % of each of its own cycles.

    Arrays by joint ("hip", "knee") have shape (n_cycles, n_points).

    Attributes:
        side: "left" or "right".
        percent: the sample points, % of the cycle, shape (n_points,).
        angle_deg: joint angle, deg.
        reference_deg: reference angle, deg.
        torque_nm: exoskeleton torque, N·m.
        toe_off_percent: toe-off of each cycle, %, shape (n_cycles,).
        start_s: start of each cycle, s, shape (n_cycles,).
        duration_s: duration of each cycle, s, shape (n_cycles,).
    """

    side: Side
    percent: FloatArray
    angle_deg: dict[str, FloatArray]
    reference_deg: dict[str, FloatArray]
    torque_nm: dict[str, FloatArray]
    toe_off_percent: FloatArray
    start_s: FloatArray
    duration_s: FloatArray

    @property
    def n_cycles(self) -> int:
        """Number of cycles."""
        return int(self.start_s.size)

    @property
    def mean_toe_off_percent(self) -> float:
        """Mean toe-off, % of the cycle (NaN without cycles)."""
        return _mean(self.toe_off_percent)


# --- small NaN-safe reductions (no RuntimeWarning on empty input) -------------------------


def _mean(x: FloatArray) -> float:
    return float(np.mean(x)) if np.size(x) else math.nan


def _rms(x: FloatArray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else math.nan


def _peak_abs(x: FloatArray) -> float:
    return float(np.max(np.abs(x))) if np.size(x) else math.nan


def _ratio(num: float, den: float) -> float:
    return num / den if den > 0.0 and math.isfinite(den) else math.nan


# --- gait events ---------------------------------------------------------------------------


def window_mask(record: EpisodeRecord, settle_s: float = SETTLE_S) -> BoolArray:
    """True for the samples at least ``settle_s`` after the reset, shape (N,)."""
    return np.asarray(record.elapsed_s >= settle_s - _EPS_S)


def debounced_contact(contact: FloatArray, half_width: int) -> BoolArray:
    """Contact cleaned by a running majority over 2 half_width + 1 samples (edges held)."""
    on = np.asarray(contact) > CONTACT_THRESHOLD
    if half_width < 1 or on.size == 0:
        return on
    padded = np.pad(on.astype(np.int64), half_width, mode="edge")
    counts = np.convolve(padded, np.ones(2 * half_width + 1, np.int64), mode="valid")
    return np.asarray(counts > half_width)


def contact_edges(on: BoolArray, time_s: FloatArray, dt_s: float) -> tuple[FloatArray, FloatArray]:
    """Times of the onsets (False -> True) and ends (True -> False), half a step early."""
    change = np.diff(on.astype(np.int8))
    onsets = np.flatnonzero(change > 0) + 1
    ends = np.flatnonzero(change < 0) + 1
    half = 0.5 * dt_s
    return time_s[onsets] - half, time_s[ends] - half


def _clock_events(
    record: EpisodeRecord, side: Side, t_from: float
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """Heel strikes, toe-offs and stance of one leg from the reference clock."""
    period, lag = record.period_s, HALF_CYCLE if side == "left" else 0.0
    if record.n_steps == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.bool_)
    t_end = float(record.time_s[-1])
    first = math.ceil((t_from - _EPS_S) / period - lag)
    last = math.floor((t_end + _EPS_S) / period - lag)
    strikes = (np.arange(first, last + 1, dtype=np.float64) + lag) * period
    toe_offs = strikes + record.toe_off_phase * period
    phase = np.mod(record.time_s / period - lag, 1.0)
    return strikes, toe_offs[toe_offs <= t_end + _EPS_S], np.asarray(phase < record.toe_off_phase)


def gait_events(
    record: EpisodeRecord, settle_s: float = SETTLE_S, cycles: Clock = "contact"
) -> dict[Side, LegEvents]:
    """Heel strikes, toe-offs, complete cycles and stance of each leg (module docstring).

    Args:
        record: the episode.
        settle_s: start-up time after the reset without events, s.
        cycles: ``"contact"``: cycles run between the leg's detected heel strikes (gait
            analysis' convention; the reference clock when suspended); ``"reference"``: between
            the heel strikes of the leg's reference (phase 0 of its own reference clock), so
            that every policy's cycles are the same stretches of time and line up with the
            reference, as the tracking error measures it. Toe-offs and stance come from the
            foot contact either way (the reference clock when suspended).

    Returns:
        The events of each leg, keyed by side.
    """
    t_from = record.start_time_s + settle_s
    half_width = round(DEBOUNCE_S / record.dt_s)
    out: dict[Side, LegEvents] = {}
    for i, side in enumerate(SIDES):
        if record.mode == "suspended":
            strikes, toe_offs, stance = _clock_events(record, side, t_from)
        else:
            stance = debounced_contact(record.contact[:, i], half_width)
            strikes, toe_offs = contact_edges(stance, record.time_s, record.dt_s)
        if cycles == "reference":
            strikes = _clock_events(record, side, t_from)[0]
        strikes = strikes[strikes >= t_from - _EPS_S]
        toe_offs = toe_offs[toe_offs >= t_from - _EPS_S]
        starts, ends, cycle_toe_offs = [], [], []
        for start, end in itertools.pairwise(strikes):
            inside = toe_offs[(toe_offs > start) & (toe_offs < end)]
            plausible = abs(end - start - record.period_s) <= (
                CYCLE_DURATION_TOLERANCE * record.period_s
            )
            if inside.size and plausible:
                starts.append(start)
                ends.append(end)
                cycle_toe_offs.append(inside[0])
        out[side] = LegEvents(
            side=side,
            heel_strike_s=strikes,
            toe_off_s=toe_offs,
            cycle_start_s=np.asarray(starts, dtype=np.float64),
            cycle_end_s=np.asarray(ends, dtype=np.float64),
            cycle_toe_off_s=np.asarray(cycle_toe_offs, dtype=np.float64),
            stance=stance,
        )
    return out


# --- cycle profiles ------------------------------------------------------------------------


def _resampled(
    record: EpisodeRecord, events: LegEvents, fraction: FloatArray, series: FloatArray
) -> FloatArray:
    """``series`` (N,) at ``fraction`` (n_points,) of each cycle, shape (n_cycles, n_points)."""
    duration = events.cycle_end_s - events.cycle_start_s
    times = events.cycle_start_s[:, None] + fraction[None, :] * duration[:, None]
    if times.size == 0:
        return np.zeros(times.shape)
    return np.asarray(np.interp(times, record.time_s, series)).reshape(times.shape)


def _profiles(record: EpisodeRecord, events: LegEvents, n_points: int) -> LegCycles:
    i = SIDES.index(events.side)
    fraction = np.linspace(0.0, 1.0, n_points)
    angle: dict[str, FloatArray] = {}
    reference: dict[str, FloatArray] = {}
    torque: dict[str, FloatArray] = {}
    for j, joint in enumerate(MOTORISED_JOINTS):
        angle[joint] = np.degrees(_resampled(record, events, fraction, record.q[:, i, j]))
        reference[joint] = np.degrees(_resampled(record, events, fraction, record.q_ref[:, i, j]))
        torque[joint] = _resampled(record, events, fraction, record.exo_torque_nm[:, i, j])
    duration = events.cycle_end_s - events.cycle_start_s
    return LegCycles(
        side=events.side,
        percent=PERCENT * fraction,
        angle_deg=angle,
        reference_deg=reference,
        torque_nm=torque,
        toe_off_percent=PERCENT * (events.cycle_toe_off_s - events.cycle_start_s) / duration,
        start_s=events.cycle_start_s,
        duration_s=duration,
    )


def cycle_profiles(
    record: EpisodeRecord,
    settle_s: float = SETTLE_S,
    n_points: int = N_POINTS,
    cycles: Clock = "contact",
) -> dict[Side, LegCycles]:
    """Each leg's hip and knee angle, reference and exo torque over 0-100 % of its own cycles.

    Args:
        record: the episode.
        settle_s: start-up time without cycles, s.
        n_points: samples per cycle (101: every 1 %).
        cycles: which heel strikes delimit the cycles (:func:`gait_events`).

    Returns:
        The resampled cycles of each leg, keyed by side (linear interpolation between steps).

    Raises:
        ValueError: if ``n_points`` < 2.
    """
    if n_points < 2:
        raise ValueError(f"n_points must be >= 2, got {n_points}")
    return {
        side: _profiles(record, ev, n_points)
        for side, ev in gait_events(record, settle_s, cycles).items()
    }


# --- metrics -------------------------------------------------------------------------------


def _power_metrics(power_w: FloatArray, dt_s: float, window_s: float) -> dict[str, float]:
    positive = float(np.sum(np.maximum(power_w, 0.0))) * dt_s
    energy = float(np.sum(np.abs(power_w))) * dt_s
    return {
        "positive_work_j": positive,
        "energy_j": energy,
        "positive_power_w": _ratio(positive, window_s),
        "mean_abs_power_w": _ratio(energy, window_s),
    }


def _joint_metrics(
    record: EpisodeRecord, i: int, j: int, window: BoolArray, stance: BoolArray
) -> Metrics:
    """Tracking, torque and power metrics of joint j (hip 0, knee 1) of leg i."""
    tau = record.exo_torque_nm[window, i, j]
    in_stance = stance[window]
    error = record.q[window, i, j] - record.q_ref[window, i, j]
    phases = {"swing": tau[~in_stance], "stance": tau[in_stance]}
    window_s = float(np.count_nonzero(window)) * record.dt_s
    over = np.abs(tau) > record.design_limit_nm[j]
    return {
        "tracking_rmse_deg": math.degrees(_rms(error)),
        "peak_torque_nm": {phase: _peak_abs(x) for phase, x in phases.items()},
        "rms_torque_nm": {phase: _rms(x) for phase, x in phases.items()},
        "fraction_over_limit": _mean(over.astype(np.float64)),
        **_power_metrics(tau * record.qd[window, i, j], record.dt_s, window_s),
    }


def _rmse_vs_healthy_deg(
    record: EpisodeRecord, joint: int, window: BoolArray, t_from: float
) -> float:
    """RMS of the impaired leg's angle against the healthy leg's half a period earlier, deg."""
    impaired = SIDES.index(record.impaired_side)
    healthy = 1 - impaired
    t = record.time_s[window]
    earlier = t - HALF_CYCLE * record.period_s
    valid = earlier >= t_from - _EPS_S
    if not np.any(valid):
        return math.nan
    healthy_then = np.interp(earlier[valid], record.time_s, record.q[:, healthy, joint])
    return math.degrees(_rms(record.q[window, impaired, joint][valid] - healthy_then))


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
        out[segment] = M_TO_MM * _mean(np.asarray(spans))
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
            "rom_symmetry_index": _ratio(2.0 * abs(rom["left"] - rom["right"]), total),
        }
    hip = MOTORISED_JOINTS.index("hip")
    left, right = (record.q[window, SIDES.index(s), hip] for s in SIDES)
    out["phase_lag_cycles"] = phase_lag_cycles(left, right, record.dt_s, record.period_s)
    return out


def _episode_section(record: EpisodeRecord, window_s: float) -> Metrics:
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
    }


def _exo_section(record: EpisodeRecord, window: BoolArray, window_s: float) -> Metrics:
    tau = record.exo_torque_nm[window]  # (n, 2, 2)
    over = np.any(np.abs(tau) > record.design_limit_nm, axis=(1, 2))
    # Σ over motors of each motor's positive work is not the positive work of the summed
    # power (one motor may brake while another drives): sum the motors' own values.
    per_motor = [
        _power_metrics(tau[:, i, j] * record.qd[window, i, j], record.dt_s, window_s)
        for i in range(len(SIDES))
        for j in range(len(MOTORISED_JOINTS))
    ]
    totals = {key: float(sum(m[key] for m in per_motor)) for key in per_motor[0]}
    return {"fraction_over_limit_any": _mean(over.astype(np.float64)), **totals}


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
    cycles = {side: _profiles(record, ev, N_POINTS) for side, ev in events.items()}
    t_from = record.start_time_s + settle_s
    legs: Metrics = {}
    for i, side in enumerate(SIDES):
        ev, impaired = events[side], side == record.impaired_side
        leg: Metrics = {
            "impaired": impaired,
            "n_cycles": ev.n_cycles,
            "cycle_duration_s": _mean(cycles[side].duration_s),
            "stance_percent": cycles[side].mean_toe_off_percent,
            "com_excursion_mm": _com_excursion_mm(record, ev),
        }
        for j, joint in enumerate(MOTORISED_JOINTS):
            leg[joint] = _joint_metrics(record, i, j, window, ev.stance)
            if impaired:
                leg[joint]["rmse_vs_healthy_deg"] = _rmse_vs_healthy_deg(record, j, window, t_from)
        legs[side] = leg
    return {
        "episode": _episode_section(record, window_s),
        "legs": legs,
        "exo": _exo_section(record, window, window_s),
        "symmetry": _symmetry(cycles, record, window),
    }


# --- aggregation and JSON ------------------------------------------------------------------


def _is_bool(x: Any) -> bool:
    return isinstance(x, bool | np.bool_)


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float | np.integer | np.floating) and not _is_bool(x)


def _summary(values: Sequence[Any]) -> Any:
    """Summary of one leaf (or recursion into a dict) over the episodes that have it."""
    if all(isinstance(v, Mapping) for v in values):
        keys = list(dict.fromkeys(k for v in values for k in v))
        return {k: _summary([v[k] for v in values if k in v]) for k in keys}
    if all(_is_bool(v) for v in values):
        count = sum(bool(v) for v in values)
        return {"count": count, "n": len(values), "fraction": count / len(values)}
    if all(_is_number(v) for v in values):
        x = np.asarray(values, dtype=np.float64)
        x = x[np.isfinite(x)]
        sd = float(np.std(x, ddof=1)) if x.size >= 2 else math.nan
        return {"mean": _mean(x), "sd": sd, "n": int(x.size)}
    return {"counts": dict(Counter(str(v) for v in values))}


def aggregate(per_episode: Sequence[Mapping[str, Any]]) -> Metrics:
    """Mean and SD over episodes of every numeric leaf of :func:`episode_metrics`' dicts.

    Booleans become counts, strings counts by value, ``seed`` the list of seeds (module
    docstring). A leaf missing from some episodes (``rmse_vs_healthy_deg`` when the impaired
    side varies) is summarised over those that have it.

    Args:
        per_episode: one metrics dict per episode.

    Returns:
        The same tree with a summary at every leaf, plus ``n_episodes``.

    Raises:
        ValueError: if ``per_episode`` is empty.
    """
    if not per_episode:
        raise ValueError("aggregate needs at least one episode's metrics")
    return {"n_episodes": len(per_episode), **_aggregate_tree(per_episode)}


def _aggregate_tree(values: Sequence[Mapping[str, Any]]) -> Metrics:
    keys = list(dict.fromkeys(k for v in values for k in v))
    out: Metrics = {}
    for key in keys:
        present = [v[key] for v in values if key in v]
        if key in _IDENTIFIERS:
            out[key] = {"values": [to_jsonable(v) for v in present]}
        elif all(isinstance(v, Mapping) for v in present):
            out[key] = _aggregate_tree(present)
        else:
            out[key] = _summary(present)
    return out


def to_jsonable(d: Any, strict: bool = False) -> Any:
    """``d`` with numpy scalars and arrays as plain Python numbers and lists (for ``json``).

    Args:
        d: a metrics tree (dicts, lists, tuples, numpy values, plain values).
        strict: if True, NaN and infinities become None (strict JSON has no NaN); otherwise
            they stay floats, which ``json.dumps`` writes as ``NaN`` / ``Infinity``.

    Returns:
        Dicts (string keys), lists, floats, ints, bools, strings and None only.
    """
    if isinstance(d, Mapping):
        return {str(k): to_jsonable(v, strict) for k, v in d.items()}
    if isinstance(d, np.ndarray):
        return to_jsonable(d.tolist(), strict)
    if isinstance(d, list | tuple):
        return [to_jsonable(v, strict) for v in d]
    if isinstance(d, np.generic):
        d = d.item()
    if isinstance(d, float) and strict and not math.isfinite(d):
        return None
    return d
