"""Gait events (heel strikes, toe-offs) from a vertical ground reaction force.

A foot is in stance while its vertical force is at or above a threshold: a heel strike is an
upward crossing of the threshold, a toe-off a downward one. Crossing times are interpolated
linearly between the two samples around the crossing.

Sides in OpenSim's ``subject01_walk1_grf.mot``: the unprefixed set (``ground_force_vy``, ...)
is the right foot and the ``1_`` set the left one. Evidence in the data: the unprefixed centre
of pressure lies at z ≈ +0.12 m during its stance and the ``1_`` one at z ≈ -0.07 m (OpenSim's
ground frame has z pointing to the subject's right), and each set's heel strike follows, by a few
hundredths of a second, the peak knee extension of the same side in the IK trial (right: knee
peak 0.583 s, heel strike 0.618 s; left: 1.217 s, 1.245 s).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# Columns of the right and left vertical ground reaction force (N) in OpenSim's GRF files.
RIGHT_VERTICAL_FORCE = "ground_force_vy"
LEFT_VERTICAL_FORCE = "1_ground_force_vy"
# Default contact threshold, N: well above the force-plate noise of an unloaded plate and far
# below body weight, the usual choice for event detection from force plates.
DEFAULT_THRESHOLD_N = 20.0


@dataclass(frozen=True)
class GaitEvents:
    """Heel strikes and toe-offs of one foot.

    Attributes:
        heel_strikes_s: upward threshold crossings, shape (k,), s, ascending.
        toe_offs_s: downward threshold crossings, shape (m,), s, ascending.
    """

    heel_strikes_s: FloatArray
    toe_offs_s: FloatArray

    @property
    def stride_s(self) -> float:
        """Mean interval between consecutive heel strikes, s."""
        return float(np.mean(np.diff(self.heel_strikes_s)))

    @property
    def stance_fractions(self) -> FloatArray:
        """Stance time over stride time of each stride that holds a toe-off, shape (j,), 1.

        A stride runs from one heel strike to the next; its stance ends at the first toe-off
        inside it. Strides cut by the start or end of the record are not counted.
        """
        hs, to = self.heel_strikes_s, self.toe_offs_s
        fractions = []
        for start, stop in itertools.pairwise(hs):
            inside = to[(to > start) & (to < stop)]
            if inside.size:
                fractions.append((inside[0] - start) / (stop - start))
        return np.asarray(fractions, dtype=np.float64)

    @property
    def stance_fraction(self) -> float:
        """Mean of :attr:`stance_fractions`, 1.

        Raises:
            ValueError: no stride of the record holds a toe-off.
        """
        fractions = self.stance_fractions
        if fractions.size == 0:
            raise ValueError("no complete stride with a toe-off in the record")
        return float(np.mean(fractions))


def detect_gait_events(
    time: ArrayLike, vertical_force: ArrayLike, threshold_n: float = DEFAULT_THRESHOLD_N
) -> GaitEvents:
    """Detects heel strikes and toe-offs as threshold crossings of the vertical force.

    Args:
        time: sample times, shape (n,), s, strictly increasing.
        vertical_force: vertical ground reaction force of one foot, shape (n,), N.
        threshold_n: contact threshold, N.

    Returns:
        The events; a record that starts or ends in stance has no event at its edge.

    Raises:
        ValueError: mismatched shapes, non-finite values, time not strictly increasing, or
            fewer than two heel strikes (no full stride).
    """
    t = np.asarray(time, dtype=np.float64)
    f = np.asarray(vertical_force, dtype=np.float64)
    if t.ndim != 1 or f.shape != t.shape:
        raise ValueError(f"time and force must be 1-D of equal shape, got {t.shape}, {f.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f)) and np.isfinite(threshold_n)):
        raise ValueError("time, force and threshold must be finite")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("time must be strictly increasing")
    above = f >= threshold_n
    up = np.flatnonzero(~above[:-1] & above[1:])
    down = np.flatnonzero(above[:-1] & ~above[1:])
    events = GaitEvents(_crossings(t, f, up, threshold_n), _crossings(t, f, down, threshold_n))
    if events.heel_strikes_s.size < 2:
        raise ValueError(
            f"found {events.heel_strikes_s.size} heel strike(s) at {threshold_n} N; a stride "
            "needs two (is this the vertical force of one foot, in N?)"
        )
    return events


def _crossings(t: FloatArray, f: FloatArray, before: NDArray[np.intp], level: float) -> FloatArray:
    """Interpolated times where f crosses ``level`` between samples ``before`` and ``before+1``."""
    t0, t1, f0, f1 = t[before], t[before + 1], f[before], f[before + 1]
    return np.asarray(t0 + (level - f0) * (t1 - t0) / (f1 - f0), dtype=np.float64)
