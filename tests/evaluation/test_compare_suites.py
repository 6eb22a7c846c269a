"""scripts/compare_suites.py: the ratio of two suites' RMSE per condition, and its summary."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
from conftest import ROOT


def _suite(path, name, rmse, failed):
    conditions = {
        c: {
            "policies": {
                name: {
                    "tracking_rmse_deg": {"impaired": {"hip": h, "knee": k}},
                    "failed_episodes": f,
                    "episodes": 8,
                }
            }
        }
        for c, (h, k), f in zip(("a", "b"), rmse, failed, strict=True)
    }
    path.write_text(json.dumps({"conditions": conditions}))
    return str(path)


def test_the_ratios_worst_case_and_failures_are_the_suites(tmp_path):
    first = _suite(tmp_path / "p.json", "P", [(1.0, 2.0), (0.5, 1.0)], [0, 1])
    second = _suite(tmp_path / "s.json", "S", [(1.2, 2.8), (0.5, 1.1)], [2, 0])
    script = ROOT / "scripts" / "compare_suites.py"
    done = subprocess.run(
        [sys.executable, str(script), first, "P", second, "S", "--within", "1.3"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "| a | 1.00 / 2.00 | 1.20 / 2.80 | 1.20 / 1.40 | 0 / 2 of 8 |" in done.stdout
    assert "| b | 0.50 / 1.00 | 0.50 / 1.10 | 1.00 / 1.10 | 1 / 0 of 8 |" in done.stdout
    assert "Worst ratio 1.40; 1 of 2 conditions within 1.3 x" in done.stdout
    assert "failed episodes 1 (P) and 2 (S)" in done.stdout
    missing = subprocess.run(
        [sys.executable, str(script), first, "Q", second, "S"], capture_output=True, text=True
    )
    assert missing.returncode != 0 and "no policy 'Q'" in missing.stderr


def _policy(hip, knee, failed=0, over=0.0):
    return {
        "tracking_rmse_deg": {"impaired": {"hip": hip, "knee": knee}},
        "failed_episodes": failed,
        "episodes": 8,
        "over_limit_percent": over,
    }


def test_the_goal_is_judged_against_the_best_complete_baseline_or_all_of_them(tmp_path):
    teacher = {c: {"policies": {"PPO P": _policy(1.0, 1.0)}} for c in "abcdef"}
    student = {
        # 0.7 x the best complete baseline at both joints (the PD's hip, zero's knee): met
        "a": {"PPO S": _policy(1.0, 1.2), "zero": _policy(2.0, 1.72), "pd": _policy(1.43, 3.0)},
        # the better baseline fell: judged against the other, 1.0 / 0.9: not met
        "b": {"PPO S": _policy(1.0, 1.2), "zero": _policy(1.0, 4.0), "pd": _policy(1.2, 1.2, 1)},
        # no baseline finished: below every one at both joints, met; then not (the knee)
        "c": {"PPO S": _policy(1.0, 1.2), "zero": _policy(3.0, 9.0, 2), "pd": _policy(1.1, 1.3, 1)},
        "d": {"PPO S": _policy(1.0, 1.2), "zero": _policy(3.0, 9.0, 2), "pd": _policy(1.1, 1.1, 1)},
        # beyond 1.3 x the teacher; a fall; time over the limits
        "e": {"PPO S": _policy(1.4, 1.0), "zero": _policy(9.0, 9.0)},
        "f": {"PPO S": _policy(0.5, 0.5, 1), "zero": _policy(9.0, 9.0)},
    }
    student["g"] = {"PPO S": _policy(0.5, 0.5, over=0.1), "zero": _policy(9.0, 9.0)}
    teacher["g"] = {"policies": {"PPO P": _policy(1.0, 1.0)}}
    first, second = tmp_path / "p.json", tmp_path / "s.json"
    first.write_text(json.dumps({"conditions": teacher}))
    second.write_text(json.dumps({"conditions": {c: {"policies": p} for c, p in student.items()}}))
    script = ROOT / "scripts" / "compare_suites.py"
    done = subprocess.run(
        [sys.executable, str(script), str(first), "PPO P", str(second), "PPO S", "--goal"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = {line.split(" | ")[0][2:]: line for line in done.stdout.splitlines()[2:9]}
    assert "met: 0.70 / 0.70 x the best baseline" in rows["a"]
    assert "not met: 1.00 / 0.30 x the best baseline" in rows["b"]
    assert "met: below every baseline" in rows["c"]
    assert "not met: not below every baseline" in rows["d"]
    assert "not met: not within 1.3 x" in rows["e"]
    assert "not met: 1 failed" in rows["f"]
    assert "not met: 0.1 % over the limits" in rows["g"]
    assert "The goal met in 2 of 7 conditions: a, c." in done.stdout
    # the student's own suite without baselines, judged by another run of the same suite's
    alone = tmp_path / "alone.json"
    alone.write_text(
        json.dumps(
            {"conditions": {c: {"policies": {"PPO S": p["PPO S"]}} for c, p in student.items()}}
        )
    )
    args = [sys.executable, str(script), str(first), "PPO P", str(alone), "PPO S", "--goal"]
    judged = subprocess.run(
        [*args, "--baselines-from", str(second)], capture_output=True, text=True, check=True
    )
    assert "The goal met in 2 of 7 conditions: a, c." in judged.stdout
    unjudged = subprocess.run(args, capture_output=True, text=True)
    assert unjudged.returncode != 0 and "no baseline to judge against" in unjudged.stderr
    other_seeds = tmp_path / "other.json"
    other_seeds.write_text(json.dumps({"seeds": [7], "conditions": {}}))
    mismatched = subprocess.run(
        [*args, "--baselines-from", str(other_seeds)], capture_output=True, text=True
    )
    assert mismatched.returncode != 0 and "differ from" in mismatched.stderr


def _episodes(hips, knees):
    return {"impaired": {"hip": hips, "knee": knees}}


def test_with_each_episode_the_ratio_has_its_interval_and_the_summary_counts_the_decided(
    tmp_path,
):
    steady = [0.6, 0.62, 0.58, 0.61, 0.64, 0.59, 0.6, 0.63]
    teacher = {c: _policy(float(np.mean(steady)), float(np.mean(steady))) for c in "abc"}
    for p in teacher.values():
        p["episode_tracking_rmse_deg"] = _episodes(steady, steady)
    near = [v * 1.01 for v in steady]
    stumble = [7.0, *near[1:]]  # one episode stumbles
    far = [v * 2.0 for v in steady]
    student = {}
    for c, (hips, knees) in {"a": (near, near), "b": (stumble, near), "c": (far, near)}.items():
        student[c] = _policy(float(np.mean(hips)), float(np.mean(knees)))
        student[c]["episode_tracking_rmse_deg"] = _episodes(hips, [None, *knees[1:]])
    first, second = tmp_path / "p.json", tmp_path / "s.json"
    first.write_text(
        json.dumps({"conditions": {c: {"policies": {"P": p}} for c, p in teacher.items()}})
    )
    second.write_text(
        json.dumps({"conditions": {c: {"policies": {"S": p}} for c, p in student.items()}})
    )
    script = ROOT / "scripts" / "compare_suites.py"
    done = subprocess.run(
        [sys.executable, str(script), str(first), "P", str(second), "S"],
        capture_output=True,
        text=True,
        check=True,
    )
    cells = [[c.strip() for c in line.strip("|").split("|")] for line in done.stdout.splitlines()]
    rows = {row[0]: row for row in cells[2:5]}
    assert rows["a"][5] == "1.01-1.01 / 1.01-1.01"  # every pair at 1.01 (the knee's first left out)
    low, high = (float(v) for v in rows["b"][5].split(" / ")[0].split("-"))
    assert low < 1.3 < high
    assert float(rows["c"][5].split("-")[0]) > 1.3
    assert "within 1.3 x at both joints in 1, beyond it at a joint in 1; the other 1" in done.stdout
