"""Gait events and cycles of recorded episodes (pure numpy: no simulator).

:func:`gait_events` is the one owner of the cycle segmentation; the metrics
(:mod:`exo_rl.evaluation.metrics`) and the figures (:mod:`exo_rl.evaluation.plots`) both use it:

- With foot contact (treadmill, overground), per leg: heel strike = contact onset (0 -> 1),
  toe-off = contact end (1 -> 0), each placed half a step before the first sample that shows it.
  The contact signal is first cleaned by a running majority over ±:data:`DEBOUNCE_S`, so that
  a scuff of the swing foot or a bounce at heel strike shorter than that makes no event (such
  noise within DEBOUNCE_S of a real event can move that event by up to DEBOUNCE_S).
- Suspended (no contact), per leg from the reference clock as the wearer walks it (its gait
  time ``gait_time_s``, :func:`clock_times`): the right leg's phase is ``(τ / period_s) % 1``,
  the left leg's half a cycle later; heel strike at phase 0, stance where phase <
  ``toe_off_phase``.
- A gait cycle of a leg runs from one of its heel strikes to the next. The first ``settle_s``
  after the reset are ignored (no event before, no sample in the metrics), and so are partial
  cycles at either end, and cycles whose duration differs from the reference's ``period_s`` by
  more than :data:`CYCLE_DURATION_TOLERANCE` (events the debouncing could not clean).

:func:`cycle_profiles` resamples each leg's angles, reference and exoskeleton torques over
0-100 % of each of its cycles.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.reductions import mean
from exo_rl.names import HALF_CYCLE, MOTORISED_JOINTS, SIDES, Side

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

SETTLE_S = 1.0  # default start-up time left out of every metric, s
Clock = Literal["contact", "reference"]  # what delimits gait cycles (gait_events)
DEBOUNCE_S = 0.08  # contact runs and gaps up to about this long make no gait event, s
CYCLE_DURATION_TOLERANCE = 0.3  # cycles off period_s by more than this fraction are dropped
N_POINTS = 101  # samples of a resampled cycle: 0, 1, ..., 100 %
CONTACT_THRESHOLD = 0.5  # EpisodeRecord.contact is 1.0 / 0.0
PERCENT = 100.0
TIME_SLACK_S = 1e-9  # slack on time comparisons, s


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
        return mean(self.toe_off_percent)


# --- gait events ---------------------------------------------------------------------------


def window_mask(record: EpisodeRecord, settle_s: float = SETTLE_S) -> BoolArray:
    """True for the samples at least ``settle_s`` after the reset, shape (N,)."""
    return np.asarray(record.elapsed_s >= settle_s - TIME_SLACK_S)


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


def clock_times(record: EpisodeRecord, gait_time: FloatArray) -> FloatArray:
    """The env times at which the wearer's gait clock shows ``gait_time`` (s).

    By linear interpolation over the record's samples (beyond its ends, at the nominal rate).
    """
    tau = record.gait_time_s
    return np.asarray(gait_time + np.interp(gait_time, tau, record.time_s - tau))


def _clock_events(
    record: EpisodeRecord, side: Side, t_from: float
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """Heel strikes, toe-offs and stance of one leg from the reference clock.

    The reference's events on the wearer's gait clock (``gait_time_s``), at the times the
    wearer reaches them.
    """
    period, lag = record.period_s, HALF_CYCLE if side == "left" else 0.0
    if record.n_steps == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.bool_)
    t_end = float(record.time_s[-1])
    tau, t = record.gait_time_s, record.time_s

    def at(gait_time: FloatArray) -> FloatArray:
        return clock_times(record, gait_time)

    tau_from, tau_end = float(np.interp(t_from, t, tau)), float(tau[-1])
    first = math.ceil((tau_from - TIME_SLACK_S) / period - lag)
    last = math.floor((tau_end + TIME_SLACK_S) / period - lag)
    strikes_tau = (np.arange(first, last + 1, dtype=np.float64) + lag) * period
    strikes, toe_offs = at(strikes_tau), at(strikes_tau + record.toe_off_phase * period)
    phase = np.mod(tau / period - lag, 1.0)
    return (
        strikes,
        toe_offs[toe_offs <= t_end + TIME_SLACK_S],
        np.asarray(phase < record.toe_off_phase),
    )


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
        strikes = strikes[strikes >= t_from - TIME_SLACK_S]
        toe_offs = toe_offs[toe_offs >= t_from - TIME_SLACK_S]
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


def resample_cycles(
    record: EpisodeRecord, events: LegEvents, n_points: int = N_POINTS
) -> LegCycles:
    """One leg's cycles of ``events``, each resampled at ``n_points`` over 0-100 %."""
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
        side: resample_cycles(record, ev, n_points)
        for side, ev in gait_events(record, settle_s, cycles).items()
    }
