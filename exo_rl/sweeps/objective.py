"""A trial's objective and constraints, read from its evaluation's ``metrics.json``.

A sweep names its objective and constraints by dotted keys of the episode metrics
(:func:`exo_rl.evaluation.metrics.episode_metrics`, e.g. ``legs.left.knee.tracking_rmse_deg``,
``exo.fraction_over_limit_any``, ``episode.fell``). Under ``legs``, a side may also be named by
its role, ``impaired`` or ``healthy``: each episode's own legs (``episode.impaired_side``), as
the report's columns read them. A key's value for a trial is its mean over the trial's
evaluation episodes (a boolean's: the fraction of episodes where it holds); NaN values (a
quantity an episode does not define) are left out, and a key no episode defines is NaN.

The keys a sweep may name are those :func:`metric_keys` finds in the metrics of a synthetic
episode, so that the schema a config is checked against is the one the evaluation writes.
"""

from __future__ import annotations

import difflib
import functools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from exo_rl.config.reward import TERM_NAMES
from exo_rl.evaluation.cycles import SETTLE_S
from exo_rl.evaluation.metrics import Metrics, episode_metrics
from exo_rl.evaluation.record import EpisodeRecord, FloatArray
from exo_rl.names import JOINTS, SEGMENTS, SIDES

ROLES = ("impaired", "healthy")

# The synthetic episode metric_keys() reads the schema from: 6 s of a 1 s stride at 50 Hz.
_DT_S, _PERIOD_S, _STEPS = 0.02, 1.0, 300


@functools.cache
def metric_keys() -> frozenset[str]:
    """Every numeric or boolean leaf a sweep may name, sides by name and by role."""
    metrics = episode_metrics(_synthetic_record(), SETTLE_S)
    keys = set(_leaves(metrics, ""))
    impaired = str(metrics["episode"]["impaired_side"])
    healthy = next(s for s in SIDES if s != impaired)
    for role, side in (("impaired", impaired), ("healthy", healthy)):
        prefix = f"legs.{side}."
        keys |= {f"legs.{role}.{k[len(prefix) :]}" for k in list(keys) if k.startswith(prefix)}
    return frozenset(keys)


def _leaves(tree: Mapping[str, Any], prefix: str) -> list[str]:
    out = []
    for key, value in tree.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out += _leaves(value, dotted + ".")
        elif isinstance(value, bool | int | float) and key != "seed":
            out.append(dotted)
    return out


def _synthetic_record() -> EpisodeRecord:
    """A walk of sinusoids with alternating foot contacts: every quantity of the schema."""
    t: FloatArray = np.arange(1, _STEPS + 1, dtype=np.float64) * _DT_S
    n = len(t)
    phase = 2 * np.pi * t / _PERIOD_S
    q = np.zeros((n, len(SIDES), len(JOINTS)))
    for s, shift in enumerate((0.0, np.pi)):
        q[:, s, :] = 0.3 * np.sin(phase + shift)[:, None]
    contact = np.stack([np.sin(phase) > 0, np.sin(phase + np.pi) > 0], axis=1).astype(float)
    com = 0.5 + 0.01 * np.sin(phase)[:, None, None] * np.ones((1, len(SIDES), len(SEGMENTS)))
    torque = 10.0 * np.sin(phase)[:, None, None] * np.ones((1, len(SIDES), 2))
    feet = np.zeros((n, len(SIDES), 2, 2))  # heel and toe: forward and back, lifted in swing
    for s, shift in enumerate((0.0, np.pi)):
        feet[:, s, :, 0] = 0.3 * np.cos(phase + shift)[:, None]
        feet[:, s, :, 1] = (0.05 * np.abs(np.sin(phase + shift)) * (1.0 - contact[:, s]))[:, None]
    return EpisodeRecord(
        time_s=t,
        gait_time_s=t,
        phase_estimate=np.mod(t / _PERIOD_S + 0.02, 1.0),
        q=q,
        qd=np.diff(q, axis=0, prepend=q[:1]) / _DT_S,
        q_ref=q * 0.9,
        exo_torque_nm=torque,
        wearer_torque_nm=3.0 * np.concatenate([torque, torque[:, :, :1]], axis=2),
        support_torque_nm=np.zeros_like(q),
        resistance_torque_nm=np.zeros_like(q),
        contact=contact,
        ground_force_n=np.stack([-50.0 * np.cos(phase)[:, None] * contact, 400.0 * contact], -1),
        foot_point_m=feet,
        com_height_m=com,
        reward=np.zeros(n),
        terms={name: np.zeros(n) for name in TERM_NAMES},
        seed=0,
        impaired_side=SIDES[0],
        failure="",
        physics_error="",
        terminated=False,
        truncated=True,
        dt_s=_DT_S,
        design_limit_nm=np.array([60.0, 40.0]),
        peak_torque_nm=np.array([80.0, 60.0]),
        wearer_capacity_nm=np.full((len(SIDES), len(JOINTS)), 100.0),
        period_s=_PERIOD_S,
        toe_off_phase=0.6,
        mode="treadmill",
    )


def unknown_keys(keys: Sequence[str]) -> list[str]:
    """The keys among ``keys`` that the metrics do not have, each with the nearest known."""
    known = metric_keys()
    problems = []
    for key in keys:
        if key not in known:
            close = difflib.get_close_matches(key, sorted(known), n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            problems.append(f"{key!r} is not a metric of the evaluation{hint}")
    return problems


def episode_value(episode: Metrics, key: str) -> float:
    """One episode's value of a dotted key (roles resolved; booleans as 0 / 1; absent: NaN)."""
    parts = key.split(".")
    if len(parts) > 1 and parts[0] == "legs" and parts[1] in ROLES:
        impaired = str(episode["episode"]["impaired_side"])
        healthy = next(s for s in SIDES if s != impaired)
        parts[1] = impaired if parts[1] == "impaired" else healthy
    node: Any = episode
    for part in parts:
        if not isinstance(node, Mapping) or part not in node:
            return math.nan
        node = node[part]
    if node is None or isinstance(node, str | Mapping):
        return math.nan  # JSON's null: NaN as metrics.json writes it
    return float(node)


def mean_value(episodes: Sequence[Metrics], key: str) -> float:
    """The mean of a key over episodes, NaN values left out (NaN if none has one)."""
    values = [v for v in (episode_value(m, key) for m in episodes) if not math.isnan(v)]
    return float(np.mean(values)) if values else math.nan


def policy_episodes(metrics: Mapping[str, Any], policy: str) -> list[Metrics]:
    """The episodes of one policy in a metrics.json document.

    Raises:
        KeyError: the document has no such policy (the message lists those it has).
    """
    policies = metrics["policies"]
    if policy not in policies:
        raise KeyError(f"metrics.json has no policy {policy!r}; it has {', '.join(policies)}")
    episodes: list[Metrics] = policies[policy]["episodes"]
    return episodes
