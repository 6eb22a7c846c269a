"""scripts/compare_suites.py: the ratio of two suites' RMSE per condition, and its summary."""

from __future__ import annotations

import json
import subprocess
import sys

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
