"""Two planners on the same episodes: the paired difference of their disentangling actions.

Usage::

    .venv/bin/python benchmarks/sim_paired.py bench-hulk/bench.json bench-ironman/bench.json
    .venv/bin/python benchmarks/sim_paired.py bench/bench.json#hulk bench/bench.json#iron-man

Pairs the episodes of two ``knotgraph-sim bench`` runs by (knot, seed, colour setting): the
same laid scene for both planners. ``PATH#PLANNER`` takes one planner's episodes of a run
that holds several (``--planner both``); a run of several planners must be given so. Over
the pairs both runs solved, prints per tier and overall the mean of ``first - second``
disentangling actions with a 95 % percentile bootstrap interval (10,000 resamples of the
pairs, a fixed seed, so the interval is the same on every run), and how many pairs the first
needs more, as many and fewer actions in.
"""

from __future__ import annotations

import json
import random
import statistics
import sys
from typing import Any

RESAMPLES = 10_000
SEED = 20261217


def _episodes(spec: str) -> dict[tuple[str, int, str], dict[str, Any]]:
    """The episodes of the run `spec` (``PATH`` or ``PATH#PLANNER``) by pairing key."""
    path, _, planner = spec.partition("#")
    with open(path, encoding="utf-8") as handle:
        data = json.load(handle)
    episodes = data["episodes"]
    names = sorted({str(e["planner_name"]) for e in episodes})
    if planner:
        if planner not in names:
            raise SystemExit(f"{path} has no episodes of planner {planner!r} (it has {names})")
        episodes = [e for e in episodes if e["planner_name"] == planner]
    elif len(names) > 1:
        raise SystemExit(f"{path} holds planners {names}: name one as {path}#PLANNER")
    return {(e["knot"], int(e["seed"]), e["colour_setting"]): e for e in episodes}


def bootstrap_mean(values: list[int], resamples: int = RESAMPLES) -> tuple[float, float, float]:
    """The mean of `values` and its 95 % percentile bootstrap interval (fixed seed)."""
    rng = random.Random(SEED)
    n = len(values)
    means = sorted(sum(rng.choices(values, k=n)) / n for _ in range(resamples))
    return statistics.fmean(values), means[int(0.025 * resamples)], means[int(0.975 * resamples)]


def paired(first: str, second: str) -> list[dict[str, Any]]:
    """Per tier and overall: pairs, mean difference, its interval, more / same / fewer."""
    a, b = _episodes(first), _episodes(second)
    both = [k for k in sorted(a) if k in b and a[k]["success"] and b[k]["success"]]
    by_tier: dict[str, list[int]] = {}
    for key in both:
        diff = int(a[key]["disentangling_actions"]) - int(b[key]["disentangling_actions"])
        by_tier.setdefault(str(a[key]["tier"]), []).append(diff)
        by_tier.setdefault("all", []).append(diff)
    rows = []
    for tier in sorted(by_tier, key=lambda t: (t == "all", t)):
        diffs = by_tier[tier]
        mean, lo, hi = bootstrap_mean(diffs)
        more, same = sum(d > 0 for d in diffs), sum(d == 0 for d in diffs)
        rows.append(
            {
                "tier": tier,
                "pairs": len(diffs),
                "mean": mean,
                "low": lo,
                "high": hi,
                "more": more,
                "same": same,
                "fewer": len(diffs) - more - same,
            }
        )
    return rows


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__)
        return 2
    print("| tier | pairs (both solved) | mean difference | bootstrap 95 % | more / same / fewer |")
    print("|---|---|---|---|---|")
    for r in paired(argv[0], argv[1]):
        print(
            f"| {r['tier']} | {r['pairs']} | {r['mean']:+.2f} | {r['low']:.2f}-{r['high']:.2f} "
            f"| {r['more']} / {r['same']} / {r['fewer']} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
