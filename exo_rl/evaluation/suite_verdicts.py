"""A policy's means over one suite condition's episodes, and its verdict against the criteria.

The criteria of a condition (:data:`CRITERIA`) are those of the generalist's issue: the
impaired leg's hip and knee RMSE each at most 0.7 times the best baseline's, the healthy leg's
each at most 1.1 times no assistance's, no sample over the design limits, no episode ended by
a fall (or any other failure). The best baseline of a joint is the baseline with the lowest
RMSE among those that finished every episode (one that falls is no reference to beat) and
that a device could run (not a privileged one). :mod:`exo_rl.evaluation.suite_report` writes
them into the suite's report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from exo_rl.config.baselines import PRIVILEGED_BASELINES
from exo_rl.evaluation.comparison import (
    NO_ASSISTANCE,  # the baseline of the healthy leg's reference
    leg_of,
)
from exo_rl.evaluation.metrics import Metrics
from exo_rl.names import MOTORISED_JOINTS

IMPAIRED_RATIO = 0.7  # impaired-leg RMSE at most this times the best baseline's
HEALTHY_RATIO = 1.1  # healthy-leg RMSE at most this times no assistance's
CRITERIA = (
    f"impaired hip and knee RMSE each <= {IMPAIRED_RATIO} x the best baseline's; healthy hip "
    f"and knee RMSE each <= {HEALTHY_RATIO} x no assistance's; 0.0 % of samples over the "
    "design limits; no episode ended by a fall or another failure"
)


@dataclass(frozen=True)
class PolicyMeans:
    """One policy's means over one condition's episodes.

    Attributes:
        rmse_deg: (role, joint) -> mean tracking RMSE over the episodes, deg (NaN: none).
        over_limit_percent: mean % of samples with a motor over its design limit.
        failures: episodes ended by a failure (fall, joint stop, instability).
        episodes: episodes.
        phase_error_percent: mean RMS error of the device's gait-phase estimate, % of a cycle.
        episode_rmse_deg: (role, joint) -> each episode's tracking RMSE in the suite's seed
            order (NaN where an episode has none), deg: what an interval of a mean, or of a
            ratio of two policies' means on the same seeds, is drawn from.
        trips: failed episodes whose failure followed a toe on the floor in mid-swing
            (``episode.tripped``; :func:`exo_rl.evaluation.clinical.tripped`).
    """

    rmse_deg: dict[tuple[str, str], float]
    over_limit_percent: float
    failures: int
    episodes: int
    phase_error_percent: float = math.nan
    episode_rmse_deg: dict[tuple[str, str], tuple[float, ...]] = field(default_factory=dict)
    trips: int = 0


def policy_means(episodes: Sequence[Metrics]) -> PolicyMeans:
    """The means of one policy's episodes of one condition (each episode's own legs)."""
    rmse: dict[tuple[str, str], float] = {}
    per_episode: dict[tuple[str, str], tuple[float, ...]] = {}
    for role in ("impaired", "healthy"):
        for joint in MOTORISED_JOINTS:
            x = np.array([float(leg_of(m, role)[joint]["tracking_rmse_deg"]) for m in episodes])
            per_episode[role, joint] = tuple(float(v) for v in x)
            x = x[np.isfinite(x)]
            rmse[role, joint] = float(np.mean(x)) if x.size else math.nan
    over = np.array([100.0 * float(m["exo"]["fraction_over_limit_any"]) for m in episodes])
    over = over[np.isfinite(over)]
    failures = sum(bool(m["episode"]["failure"] or m["episode"]["physics_error"]) for m in episodes)
    trips = sum(bool(m["episode"]["tripped"]) for m in episodes)
    phase = np.array([100.0 * float(m["episode"]["phase_error_rms"]) for m in episodes])
    phase = phase[np.isfinite(phase)]
    return PolicyMeans(
        rmse,
        float(np.mean(over)) if over.size else math.nan,
        failures,
        len(episodes),
        float(np.mean(phase)) if phase.size else math.nan,
        per_episode,
        trips,
    )


@dataclass(frozen=True)
class Verdict:
    """A policy against the criteria on one condition.

    Attributes:
        impaired_ratio: joint -> impaired RMSE / best baseline's (NaN: no baseline finished).
        healthy_ratio: joint -> healthy RMSE / no assistance's (NaN: no such baseline).
        passed: every criterion holds; None where they cannot be judged (the condition
            evaluated no baseline, or not no assistance: the ratios have no reference).
    """

    impaired_ratio: dict[str, float]
    healthy_ratio: dict[str, float]
    passed: bool | None


def verdicts(means: Mapping[str, PolicyMeans], baselines: Sequence[str]) -> dict[str, Verdict]:
    """Each policy of one condition against :data:`CRITERIA` (baselines judged too).

    The best baseline is the best of those a device could run: a privileged one
    (:data:`exo_rl.config.baselines.PRIVILEGED_BASELINES`) is judged, never the reference.
    """
    finished = [
        b
        for b in baselines
        if b in means and means[b].failures == 0 and b not in PRIVILEGED_BASELINES
    ]
    judgeable = NO_ASSISTANCE in means and any(b in means for b in baselines)
    out = {}
    for name, m in means.items():
        impaired: dict[str, float] = {}
        healthy: dict[str, float] = {}
        for joint in MOTORISED_JOINTS:
            others = [means[b].rmse_deg["impaired", joint] for b in finished if b != name]
            best = min(others, default=math.nan)
            impaired[joint] = m.rmse_deg["impaired", joint] / best if best > 0 else math.nan
            zero = means.get(NO_ASSISTANCE)
            ref = zero.rmse_deg["healthy", joint] if zero and zero.failures == 0 else math.nan
            healthy[joint] = m.rmse_deg["healthy", joint] / ref if ref > 0 else math.nan
        passed = (
            all(not r > IMPAIRED_RATIO for r in impaired.values())
            and all(not r > HEALTHY_RATIO for r in healthy.values())
            and m.over_limit_percent == 0.0
            and m.failures == 0
        )
        out[name] = Verdict(impaired, healthy, passed if judgeable else None)
    return out


def _by_role(values: Mapping[tuple[str, str], Any]) -> dict[str, dict[str, Any]]:
    """(role, joint) -> value as {role: {joint: value}}."""
    return {
        role: {joint: values[role, joint] for joint in MOTORISED_JOINTS}
        for role in ("impaired", "healthy")
    }


def means_json(m: PolicyMeans) -> dict[str, Any]:
    """A policy's means on one condition as the suite's metrics.json holds them.

    Its episodes' full aggregate is in the condition's own ``conditions/NAME/metrics.json``.
    """
    out: dict[str, Any] = {
        "tracking_rmse_deg": _by_role(m.rmse_deg),
        "over_limit_percent": m.over_limit_percent,
        "failed_episodes": m.failures,
        "tripped_episodes": m.trips,
        "episodes": m.episodes,
        "phase_error_percent": m.phase_error_percent,
    }
    if m.episode_rmse_deg:
        episodes = {key: list(values) for key, values in m.episode_rmse_deg.items()}
        out["episode_tracking_rmse_deg"] = _by_role(episodes)
    return out
