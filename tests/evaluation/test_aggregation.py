"""Summaries over episodes and plain trees for JSON (exo_rl.evaluation.aggregation)."""

import json
import math

import numpy as np
import pytest
from synthetic_records import make_record, walking_contact

from exo_rl.evaluation.aggregation import aggregate, to_jsonable
from exo_rl.evaluation.metrics import episode_metrics


def test_to_jsonable_gives_plain_python():
    tree = {
        "a": np.float32(1.5),
        "b": np.int64(3),
        "c": np.bool_(True),
        "d": np.arange(3.0),
        "e": (np.float64("nan"), "x", None),
        "f": {"g": [np.array([[1, 2]])]},
    }
    out = to_jsonable(tree)
    assert out == {"a": 1.5, "b": 3, "c": True, "d": [0.0, 1.0, 2.0], "e": out["e"], "f": out["f"]}
    assert type(out["a"]) is float and type(out["b"]) is int and type(out["c"]) is bool
    assert math.isnan(out["e"][0]) and out["e"][1:] == ["x", None]
    assert out["f"] == {"g": [[[1, 2]]]}
    json.dumps(out)
    assert json.loads(json.dumps(to_jsonable(tree, strict=True), allow_nan=False))["e"][0] is None
    m = episode_metrics(make_record(contact=walking_contact()))
    json.dumps(to_jsonable(m), allow_nan=True)
    json.dumps(to_jsonable(aggregate([m, m]), strict=True), allow_nan=False)


def test_aggregate_mean_sd_counts_and_missing_leaves():
    episodes = [
        {"x": 1.0, "n": 2, "ok": True, "side": "left", "seed": 3, "nested": {"y": 2.0, "z": 1.0}},
        {"x": 3.0, "n": 4, "ok": False, "side": "left", "seed": 4, "nested": {"y": float("nan")}},
        {"x": 5.0, "n": 6, "ok": True, "side": "right", "seed": 5, "nested": {"y": 4.0}},
    ]
    agg = aggregate(episodes)
    assert agg["n_episodes"] == 3
    assert agg["x"] == {"mean": 3.0, "sd": pytest.approx(2.0), "n": 3}
    assert agg["n"]["mean"] == 4.0
    assert agg["ok"] == {"count": 2, "n": 3, "fraction": pytest.approx(2 / 3)}
    assert agg["side"] == {"counts": {"left": 2, "right": 1}}
    assert agg["seed"] == {"values": [3, 4, 5]}
    assert agg["nested"]["y"] == {"mean": 3.0, "sd": pytest.approx(math.sqrt(2.0)), "n": 2}
    assert agg["nested"]["z"]["n"] == 1 and math.isnan(agg["nested"]["z"]["sd"])
    with pytest.raises(ValueError, match="at least one"):
        aggregate([])
