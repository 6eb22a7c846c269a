"""The training benchmark runs end to end and prints every figure it promises (slow)."""

import re

import pytest
from conftest import run_script


@pytest.mark.slow
def test_train_speed_prints_its_tables():
    result = run_script(
        "benchmarks/train_speed.py",
        *("--blocks", "1", "--block-steps", "5", "--ppo-steps", "8192"),
        *("--ttt", "--ttt-every", "8192", "--ttt-max", "8192", "--settings", "new", "--gradient"),
    )
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout
    for name in ("dummy", "threads", "threads, 1 thread", "subproc", "mj_step alone, 2 threads"):
        assert re.search(rf"^\| {re.escape(name)} \| [\d,]+ \|$", out, re.M), name
    for line in (
        "threads / dummy: ",
        "pipeline / bare SB3, old settings: ",
        "pipeline new / old: ",
    ):
        assert re.search(rf"^{re.escape(line)}\d+\.\d\d", out, re.M), line
    assert re.search(r"\(lagrange_pd, seeds 1000\.\.\)", out)
    assert re.search(r"^\| new \| 0 \| (not by )?8,192 \| [\d.]+ \|", out, re.M)


@pytest.mark.slow
def test_export_inference_prints_its_table():
    result = run_script("benchmarks/export_inference.py", "--calls", "100")
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout
    for name in ("ONNX Runtime", "PyTorch, the exported graph"):
        assert re.search(rf"^\| {re.escape(name)} \| [\d,.]+ \|$", out, re.M), name
    assert re.search(r"^PyTorch, the exported graph / ONNX Runtime: \d+\.\d\d$", out, re.M)
    assert re.search(r"^parity: max \|ONNX - PyTorch\| \d\.\d\de-\d\d", out, re.M)
