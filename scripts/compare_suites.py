"""Compare two suite evaluations condition by condition (a script: prints a Markdown table).

For the same suite run twice, e.g. on the privileged and on the sensor observation (the same
seeds walk the same wearers: the actuator is drawn last), each condition's impaired hip and
knee RMSE of a policy of each, their ratio, and the failed episodes; then the worst ratio, the
conditions within ``--within``, and the sums.

With ``--goal``, each condition is also judged on issue 17's goal for the second policy: within
``--within`` of the first at both joints, at most ``--below`` x the best baseline of the second
file, or of ``--baselines-from`` (every policy not named "PPO ..." that a device could run, as
the suite report's best baseline; the same suite and seeds),
that finished all its episodes, joint by joint (where
none did: below every baseline's RMSE at both joints), no failed episode and 0.0 % of the time
over the design limits.

Where both suites hold each episode's RMSE (suites written since they do), each ratio comes
with its 95 % paired bootstrap interval over the episodes (the same seeds:
``exo_rl.evaluation.intervals.ratio_interval``), and the summary counts the conditions within
``--within`` at both joints with that confidence (the upper bounds) and beyond it (a lower
bound above): the rest are not decided by these episodes.

    python scripts/compare_suites.py A/metrics.json "PPO generalist" B/metrics.json \
        "PPO sensors" [--within 1.3] [--goal [--below 0.7] [--baselines-from C/metrics.json]]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from exo_rl.config.baselines import PRIVILEGED_BASELINES
from exo_rl.evaluation.intervals import ratio_interval


def _policy(metrics: dict[str, Any], condition: str, name: str, path: str) -> dict[str, Any]:
    policies = metrics["conditions"][condition]["policies"]
    if name not in policies:
        sys.exit(f"{path}: condition {condition!r} has no policy {name!r} ({', '.join(policies)})")
    return dict(policies[name])


JOINTS = ("hip", "knee")


def _rmse(policy: dict[str, Any]) -> dict[str, float]:
    return {j: float(policy["tracking_rmse_deg"]["impaired"][j]) for j in JOINTS}


def _intervals(a: dict[str, Any], b: dict[str, Any]) -> dict[str, tuple[float, float]] | None:
    """Per joint, the (low, high) interval of b's ratio to a over their episodes, or None."""
    key = "episode_tracking_rmse_deg"
    if key not in a or key not in b:
        return None
    out = {}
    for j in JOINTS:
        ea, eb = a[key]["impaired"][j], b[key]["impaired"][j]
        values = [[math.nan if v is None else float(v) for v in e] for e in (ea, eb)]
        _, low, high = ratio_interval(values[1], values[0])
        out[j] = (low, high)
    return out


def _interval_text(intervals: dict[str, tuple[float, float]] | None) -> str:
    if intervals is None:
        return "–"
    return " / ".join(f"{lo:.2f}-{hi:.2f}" for lo, hi in intervals.values())


def _goal(
    condition: dict[str, Any], policy: dict[str, Any], ratio: dict[str, float], args: Any
) -> tuple[bool, str]:
    """Whether ``policy`` meets the goal in ``condition`` (module docstring), and the reason."""
    baselines = [
        p
        for n, p in condition["policies"].items()
        if not n.startswith("PPO") and n not in PRIVILEGED_BASELINES
    ]
    if not baselines:
        sys.exit(f"{args.baselines_from or args.b}: a condition has no baseline to judge against")
    rmse = _rmse(policy)
    complete = [p for p in baselines if p["failed_episodes"] == 0]
    if complete:
        best = {j: min(_rmse(p)[j] for p in complete) for j in JOINTS}
        to_best = {j: rmse[j] / best[j] for j in JOINTS}
        beats = all(r <= args.below for r in to_best.values())
        against = f"{to_best['hip']:.2f} / {to_best['knee']:.2f} x the best baseline"
    else:
        beats = all(rmse[j] < min(_rmse(p)[j] for p in baselines) for j in JOINTS)
        against = f"{'below' if beats else 'not below'} every baseline (none finished all)"
    if not all(r <= args.within for r in ratio.values()):
        return False, f"not within {args.within} x; {against}"
    if not beats:
        return False, against
    if policy["failed_episodes"]:
        return False, f"{policy['failed_episodes']} failed; {against}"
    if policy["over_limit_percent"] > 0.0:
        return False, f"{policy['over_limit_percent']:.2g} % over the limits; {against}"
    return True, against


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("a", help="the first suite's metrics.json")
    parser.add_argument("a_policy", help="its policy, as the report names it")
    parser.add_argument("b", help="the second suite's metrics.json")
    parser.add_argument("b_policy", help="its policy")
    parser.add_argument("--within", type=float, default=1.3, help="ratio goal, b over a")
    parser.add_argument("--goal", action="store_true", help="judge issue 17's goal for b")
    parser.add_argument(
        "--below", type=float, default=0.7, help="with --goal: b over the best baseline, at most"
    )
    parser.add_argument(
        "--baselines-from", help="with --goal: the suite whose baselines judge b (default: b's)"
    )
    args = parser.parse_args(argv)
    a, b = (json.loads(Path(p).read_text()) for p in (args.a, args.b))
    judges = b if args.baselines_from is None else json.loads(Path(args.baselines_from).read_text())
    for other, path in ((b, args.b), (judges, args.baselines_from)):
        if path is not None and other.get("seeds") != a.get("seeds"):
            sys.exit(f"{path}: seeds {other.get('seeds')} differ from {args.a}'s {a.get('seeds')}")
    common = [c for c in a["conditions"] if c in b["conditions"]]
    if not common:
        sys.exit(f"{args.a} and {args.b} share no condition")
    goal = " goal |" if args.goal else ""
    print(
        f"| condition | {args.a_policy} hip / knee (deg) | {args.b_policy} hip / knee (deg) "
        f"| ratio hip / knee | failed episodes | ratio's 95 % interval hip / knee |{goal}"
    )
    print("|---|---|---|---|---|---|" + ("---|" if args.goal else ""))
    worst, within, failed, met = 0.0, 0, [0, 0], []
    sure_within, sure_beyond, judged = 0, 0, 0
    for condition in common:
        pa = _policy(a, condition, args.a_policy, args.a)
        pb = _policy(b, condition, args.b_policy, args.b)
        ra, rb = _rmse(pa), _rmse(pb)
        ratio = {j: rb[j] / ra[j] for j in JOINTS}
        worst = max(worst, *ratio.values())
        within += all(r <= args.within for r in ratio.values())
        failed[0] += pa["failed_episodes"]
        failed[1] += pb["failed_episodes"]
        intervals = _intervals(pa, pb)
        if intervals is not None:
            judged += 1
            sure_within += all(hi <= args.within for _, hi in intervals.values())
            sure_beyond += any(lo > args.within for lo, _ in intervals.values())
        verdict = ""
        if args.goal:
            if condition not in judges["conditions"]:
                sys.exit(f"{args.baselines_from}: no condition {condition!r}")
            ok, why = _goal(judges["conditions"][condition], pb, ratio, args)
            met += [condition] if ok else []
            verdict = f" {'met' if ok else 'not met'}: {why} |"
        print(
            f"| {condition} | {ra['hip']:.2f} / {ra['knee']:.2f} | {rb['hip']:.2f} / "
            f"{rb['knee']:.2f} | {ratio['hip']:.2f} / {ratio['knee']:.2f} | "
            f"{pa['failed_episodes']} / {pb['failed_episodes']} of {pb['episodes']} | "
            f"{_interval_text(intervals)} |{verdict}"
        )
    print(
        f"\nWorst ratio {worst:.2f}; {within} of {len(common)} conditions within "
        f"{args.within} x at both joints; failed episodes {failed[0]} ({args.a_policy}) and "
        f"{failed[1]} ({args.b_policy})."
    )
    if judged:
        print(
            f"By each joint's 95 % interval (the paired bootstrap over the episodes, in {judged} "
            f"conditions): within {args.within} x at both joints in {sure_within}, beyond it at "
            f"a joint in {sure_beyond}; the other {judged - sure_within - sure_beyond} are not "
            "decided by these episodes."
        )
    if args.goal:
        print(f"The goal met in {len(met)} of {len(common)} conditions: {', '.join(met)}.")


if __name__ == "__main__":
    main()
