"""Benchmark: the exported policy's inference time per call, beside the PyTorch paths.

Exports a run (default the shipped generalist, on the centre wearer) to a temporary folder,
records observations of it walking, and times one observation per call, median over
``--calls`` calls after a warm-up, each measured side by side in one run:
- ONNX Runtime (CPU, one thread): ``InferenceSession.run`` on the exported file;
- the same graph in PyTorch (:class:`exo_rl.export.graph.PolicyGraph`, no grad, one thread);
- the training stack's path (:meth:`exo_rl.training.policy.TrainedPolicy.policy_action`: the
  mirror and normalisation in numpy, SB3's ``predict``);
and prints their ratios. The control period is the budget a device has per step.

Usage: ``python benchmarks/export_inference.py [--run policies/generalist] [--calls 2000]``.
Run it on a quiet machine: a second CPU-heavy process on 2 cores distorts the figures.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from exo_rl.config.loader import load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.export.exporter import export_run, record_observations
from exo_rl.export.graph import PolicyGraph
from exo_rl.export.runtime import OnnxPolicy
from exo_rl.training.policy import load_policy

ROOT = Path(__file__).resolve().parents[1]


def per_call_us(call: Callable[[Any], Any], observations: np.ndarray, calls: int) -> float:
    """Median wall time of ``call(obs)`` over ``calls`` single observations, µs."""
    for obs in observations[:50]:  # warm-up
        call(obs)
    times = []
    for k in range(calls):
        obs = observations[k % len(observations)]
        start = time.perf_counter()
        call(obs)
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def main() -> None:
    """Prints the table of per-call times and their ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", default=str(ROOT / "policies" / "generalist"))
    parser.add_argument("--wearer", default=str(ROOT / "configs" / "specialist.yaml"))
    parser.add_argument("--calls", type=int, default=2000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    wearer = load_run_config(Path(args.wearer)).env
    with tempfile.TemporaryDirectory() as folder:
        done = export_run(Path(args.run), Path(folder) / "policy.onnx", "best", wearer)
        onnx = OnnxPolicy(done.interface)
        policy = load_policy(Path(args.run), "best", wearer).policy
        observations = record_observations(policy, ExoAssistEnv(wearer), 2, 200)
        graph = PolicyGraph.of(policy)

        def with_torch(obs: np.ndarray) -> np.ndarray:
            with torch.no_grad():
                return graph(torch.as_tensor(obs[None])).numpy()

        rows = {
            "ONNX Runtime": per_call_us(onnx.action, observations, args.calls),
            "PyTorch, the exported graph": per_call_us(with_torch, observations, args.calls),
            "PyTorch, TrainedPolicy.policy_action": per_call_us(
                lambda obs: policy.policy_action(obs, deterministic=True), observations, args.calls
            ),
        }
    print(f"parity: max |ONNX - PyTorch| {done.max_abs_difference:.2e} on {done.observations} obs")
    print(f"one observation per call, median of {args.calls} calls, one thread:\n")
    print("| path | µs per call |")
    print("| --- | ---: |")
    for name, us in rows.items():
        print(f"| {name} | {us:,.1f} |")
    onnx_us = rows["ONNX Runtime"]
    print()
    for name in ("PyTorch, the exported graph", "PyTorch, TrainedPolicy.policy_action"):
        print(f"{name} / ONNX Runtime: {rows[name] / onnx_us:.2f}")
    control_us = 1e6 * wearer.sim.control_dt_s
    print(
        f"ONNX Runtime / the control period ({control_us / 1e3:.0f} ms): {onnx_us / control_us:.5f}"
    )


if __name__ == "__main__":
    main()
