"""The shipped generalist (policies/generalist) reproduces the figures of its suite report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from conftest import run_script

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "policies" / "generalist"
HELDOUT = ROOT / "configs" / "eval" / "heldout.yaml"


@pytest.mark.skipif(not (SHIPPED / "heldout" / "metrics.json").is_file(), reason="not shipped")
@pytest.mark.parametrize("condition", ["centre", "overground"])
def test_the_shipped_policy_reproduces_its_report(condition, tmp_path):
    suite = yaml.safe_load(HELDOUT.read_text())
    suite["conditions"] = {condition: suite["conditions"][condition]}
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(suite))
    out = tmp_path / "report"
    done = run_script(
        "evaluate.py", "--run", str(SHIPPED), "--suite", str(path), "--no-baselines",
        "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    shipped = json.loads((SHIPPED / "heldout" / "metrics.json").read_text())
    again = json.loads((out / "metrics.json").read_text())
    name = "PPO generalist"
    want = shipped["conditions"][condition]["policies"][name]["tracking_rmse_deg"]
    got = again["conditions"][condition]["policies"][name]["tracking_rmse_deg"]
    for role in ("impaired", "healthy"):
        for joint in ("hip", "knee"):
            a, b = got[role][joint], want[role][joint]
            assert (a is None and b is None) or math.isclose(a, b, rel_tol=1e-9), (role, joint)
