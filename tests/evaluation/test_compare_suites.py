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
