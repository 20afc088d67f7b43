"""The paper's primitives as options: Node Deletion ``"pull-through"`` vs ``"loosen"``, the last
cable's extraction with the left arm parked vs soft-pinning its other end (issue #14 item 4).

Usage::

    PYTHONPATH=src nice .venv/bin/python benchmarks/sim_primitives.py [--json OUT]

A small comparison, not the tier benchmark: a few catalogue knots x seeds, the ground-truth
planner (:func:`knotgraph_sim.ground_truth_policy`), each setting of
:class:`~knotgraph_sim.Episode`'s ``node_deletion`` / ``lone_cable``; per setting the successes,
the median disentangling and total actions, Node Deletions, pass-throughs (episodes with any),
failure modes and the largest stretch. A markdown table goes to stdout.
"""

from __future__ import annotations

import argparse
import collections
import json
import statistics
import sys
import time

from knotgraph_sim import Episode, ground_truth_policy

SETTINGS: dict[str, dict[str, str]] = {
    "default (pull-through, park)": {},
    "loosen": {"node_deletion": "loosen"},
    "soft-pin": {"lone_cable": "soft-pin"},
    "loosen + soft-pin": {"node_deletion": "loosen", "lone_cable": "soft-pin"},
}
KNOTS = ("figure_eight", "sheet_bend", "square_knot")
SEEDS = (0, 1)


def run() -> list[dict]:
    rows = []
    for name, options in SETTINGS.items():
        for knot in KNOTS:
            for seed in SEEDS:
                t0 = time.perf_counter()
                result = Episode(knot, seed=seed, **options).run(ground_truth_policy)  # type: ignore[arg-type]
                kinds = collections.Counter(a["kind"] for a in result.actions)
                row = {
                    "setting": name,
                    "knot": knot,
                    "seed": seed,
                    "success": result.success,
                    "failure_mode": result.failure_mode,
                    "disentangling": result.disentangling_actions,
                    "total": result.total_actions,
                    "node_deletions": kinds["node_deletion"],
                    "pass_throughs": result.pass_throughs,
                    "max_stretch": max(result.max_stretch.values(), default=1.0),
                    "seconds": time.perf_counter() - t0,
                }
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
    return rows


def table(rows: list[dict]) -> str:
    out = [
        "| setting | success | median disentangling / total actions | Node Deletions "
        "| pass-throughs (episodes) | failures | max stretch |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in SETTINGS:
        group = [r for r in rows if r["setting"] == name]
        modes = collections.Counter(r["failure_mode"] for r in group if r["failure_mode"])
        out.append(
            f"| {name} | {sum(r['success'] for r in group)}/{len(group)} "
            f"| {statistics.median(r['disentangling'] for r in group):g} / "
            f"{statistics.median(r['total'] for r in group):g} "
            f"| {sum(r['node_deletions'] for r in group)} "
            f"| {sum(r['pass_throughs'] for r in group)} "
            f"({sum(1 for r in group if r['pass_throughs'])}) "
            f"| {', '.join(f'{m} {n}' for m, n in sorted(modes.items())) or '-'} "
            f"| {max(r['max_stretch'] for r in group):.2f} |"
        )
    return "\n".join(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="write every row here")
    args = parser.parse_args()
    rows = run()
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
    print(table(rows))


if __name__ == "__main__":
    main()
