"""Shipping a trained policy: a small folder that evaluates as the run itself."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import run_script

from exo_rl.config.loader import load_run_config
from exo_rl.training.ship import main as ship_main
from exo_rl.training.trainer import train

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"


def test_a_shipped_policy_evaluates_as_its_run(tmp_path, capsys):
    run = load_run_config(SMOKE, ["train.total_timesteps=1024"])
    run_dir = train(run, tmp_path / "run", argv=["test"]).run_dir
    shipped = tmp_path / "policies" / "smoke"
    assert ship_main([str(run_dir), "--out", str(shipped)]) == 0
    names = sorted(p.name for p in shipped.iterdir())
    agent = ["best_model.zip", "best_vecnormalize.pkl"]
    assert names == sorted([*agent, "command.txt", "config.yaml", "training.json", "versions.json"])
    assert sum(p.stat().st_size for p in shipped.iterdir()) < 2_000_000
    reports = {}
    for name, folder in (("run", run_dir), ("shipped", shipped)):
        out = tmp_path / f"report_{name}"
        done = run_script("evaluate.py", "--run", str(folder), "--baselines", "zero",
                          "--episodes", "1", "--out", str(out))  # fmt: skip
        assert done.returncode == 0, done.stderr
        metrics = json.loads((out / "metrics.json").read_text())
        reports[name] = next(p for n, p in metrics["policies"].items() if n.startswith("PPO"))
    assert reports["run"]["episodes"] == reports["shipped"]["episodes"]  # the same episodes
    # a folder that is not a finished run is refused with one line
    assert ship_main([str(tmp_path / "nothing"), "--out", str(tmp_path / "x")]) == 2
    assert "not a finished run" in capsys.readouterr().err
