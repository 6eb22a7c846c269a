"""Summaries of per-episode metrics over episodes, and plain-Python trees for JSON.

:func:`aggregate` summarises episodes (:func:`exo_rl.evaluation.metrics.episode_metrics`):
``{"mean", "sd", "n"}`` for every numeric leaf (over its finite values; sd with ddof 1, NaN
below two), ``{"count", "n", "fraction"}`` for booleans, ``{"counts": {value: n}}`` for
strings, ``{"values": [...]}`` for ``seed``; plus ``n_episodes``. :func:`to_jsonable` turns
either into plain Python for ``json.dump``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from exo_rl.evaluation.metrics import Metrics
from exo_rl.evaluation.reductions import mean

# Keys that identify an episode rather than measure it: aggregate lists them.
_IDENTIFIERS = frozenset({"seed"})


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
        return {"mean": mean(x), "sd": sd, "n": int(x.size)}
    return {"counts": dict(Counter(str(v) for v in values))}


def aggregate(per_episode: Sequence[Mapping[str, Any]]) -> Metrics:
    """Mean and SD over episodes of every numeric leaf of their metrics.

    The trees are :func:`~exo_rl.evaluation.metrics.episode_metrics`' dicts. Booleans become
    counts, strings counts by value, ``seed`` the list of seeds (module docstring). A leaf
    missing from some episodes (``rmse_vs_healthy_deg`` when the impaired side varies) is
    summarised over those that have it.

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
