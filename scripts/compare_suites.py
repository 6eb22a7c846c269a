"""Compare two suite evaluations condition by condition (a script: prints a Markdown table).

For the same suite run twice, e.g. on the privileged and on the sensor observation (the same
seeds walk the same wearers: the actuator is drawn last), each condition's impaired hip and
knee RMSE of a policy of each, their ratio, and the failed episodes; then the worst ratio, the
conditions within ``--within``, and the sums.

    python scripts/compare_suites.py A/metrics.json "PPO generalist" B/metrics.json \
        "PPO sensors" [--within 1.3]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any


def _policy(metrics: dict[str, Any], condition: str, name: str, path: str) -> dict[str, Any]:
    policies = metrics["conditions"][condition]["policies"]
    if name not in policies:
        sys.exit(f"{path}: condition {condition!r} has no policy {name!r} ({', '.join(policies)})")
    return dict(policies[name])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("a", help="the first suite's metrics.json")
    parser.add_argument("a_policy", help="its policy, as the report names it")
    parser.add_argument("b", help="the second suite's metrics.json")
    parser.add_argument("b_policy", help="its policy")
    parser.add_argument("--within", type=float, default=1.3, help="ratio goal, b over a")
    args = parser.parse_args(argv)
    a, b = (json.loads(Path(p).read_text()) for p in (args.a, args.b))
    common = [c for c in a["conditions"] if c in b["conditions"]]
    if not common:
        sys.exit(f"{args.a} and {args.b} share no condition")
    print(
        f"| condition | {args.a_policy} hip / knee (deg) | {args.b_policy} hip / knee (deg) "
        "| ratio hip / knee | failed episodes |"
    )
    print("|---|---|---|---|---|")
    worst, within, failed = 0.0, 0, [0, 0]
    for condition in common:
        pa = _policy(a, condition, args.a_policy, args.a)
        pb = _policy(b, condition, args.b_policy, args.b)
        ra, rb = pa["tracking_rmse_deg"]["impaired"], pb["tracking_rmse_deg"]["impaired"]
        ratio = {j: rb[j] / ra[j] for j in ("hip", "knee")}
        worst = max(worst, *ratio.values())
        within += all(r <= args.within for r in ratio.values())
        failed[0] += pa["failed_episodes"]
        failed[1] += pb["failed_episodes"]
        print(
            f"| {condition} | {ra['hip']:.2f} / {ra['knee']:.2f} | {rb['hip']:.2f} / "
            f"{rb['knee']:.2f} | {ratio['hip']:.2f} / {ratio['knee']:.2f} | "
            f"{pa['failed_episodes']} / {pb['failed_episodes']} of {pb['episodes']} |"
        )
    print(
        f"\nWorst ratio {worst:.2f}; {within} of {len(common)} conditions within "
        f"{args.within} x at both joints; failed episodes {failed[0]} ({args.a_policy}) and "
        f"{failed[1]} ({args.b_policy})."
    )


if __name__ == "__main__":
    main()
