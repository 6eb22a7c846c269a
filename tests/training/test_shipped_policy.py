"""The shipped policies (policies/*) reproduce their reports."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from conftest import run_script

ROOT = Path(__file__).resolve().parents[2]
HELDOUT = ROOT / "configs" / "eval" / "heldout.yaml"
SHIPPED = [
    ("generalist", "centre"),
    ("generalist", "overground"),
    ("sensors", "centre_right"),  # the device's view: its own config's sensors and actuator
    ("sensors", "overground"),
    ("privileged_actuator", "fast_stride"),  # the device's actuator, the simulator's view
    ("teacher", "overground"),  # the teacher sharpened (train.init_from; its final agent)
    ("distill", "fast_stride"),  # its student on the device's view (DAgger)
]


@pytest.mark.parametrize(("policy", "condition"), SHIPPED)
def test_the_shipped_policy_reproduces_its_report(policy, condition, tmp_path):
    shipped_dir = ROOT / "policies" / policy
    if not (shipped_dir / "heldout" / "metrics.json").is_file():
        pytest.skip(f"{shipped_dir} has no suite report")
    suite = yaml.safe_load(HELDOUT.read_text())
    suite["conditions"] = {condition: suite["conditions"][condition]}
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(suite))
    out = tmp_path / "report"
    done = run_script(
        "evaluate.py", "--run", str(shipped_dir), "--suite", str(path), "--no-baselines",
        "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    shipped = json.loads((shipped_dir / "heldout" / "metrics.json").read_text())
    again = json.loads((out / "metrics.json").read_text())
    # a folder shipped with its final agent only is named so ("PPO teacher (final)")
    final_only = not (shipped_dir / "best_model.zip").is_file()
    name = f"PPO {policy}{' (final)' if final_only else ''}"
    want = shipped["conditions"][condition]["policies"][name]["tracking_rmse_deg"]
    got = again["conditions"][condition]["policies"][name]["tracking_rmse_deg"]
    for role in ("impaired", "healthy"):
        for joint in ("hip", "knee"):
            a, b = got[role][joint], want[role][joint]
            assert (a is None and b is None) or math.isclose(a, b, rel_tol=1e-9), (role, joint)
