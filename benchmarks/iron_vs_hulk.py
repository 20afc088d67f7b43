"""IRON-MAN against HULK: move counts on the same configurations (symbolic execution).

Configurations: every catalogue knot (loose and dense) and a fixed-seed sample of the public
strategies (pass sequences with stacks up to 4, and random geometric ones). For each, both
planners run to done with :func:`knotgraph.disentangle`; the script prints the catalogue table
and the distribution of ``HULK moves - IRON-MAN moves`` on the random sample.

Run: ``.venv/bin/python benchmarks/iron_vs_hulk.py [--samples 2000]``.
"""

from __future__ import annotations

import argparse
import collections
import statistics

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotgraph import Configuration, catalog, disentangle, plan_next_move_hulk
from knotgraph.strategies import geometric_configurations, pass_sequence_configurations


def counts(config: Configuration) -> tuple[int, int, int, int]:
    iron = disentangle(config)
    hulk = disentangle(config, planner=plan_next_move_hulk)
    return (
        iron.move_count,
        iron.count("node_deletion"),
        hulk.move_count,
        hulk.count("node_deletion"),
    )


def catalogue_table() -> None:
    print("| knot | variant | tier | crossings | IRON-MAN moves (ND) | HULK moves (ND) |")
    print("|---|---|---:|---:|---:|---:|")
    for name in catalog.list_knots():
        entry = catalog.get(name)
        for variant in ("loose", "dense"):
            config = entry.configuration(variant=variant)
            im, ind, hm, hnd = counts(config)
            print(
                f"| {name} | {variant} | {entry.tier} | {config.crossing_count} | "
                f"{im} ({ind}) | {hm} ({hnd}) |"
            )


def random_distribution(samples: int) -> None:
    results: list[tuple[int, int, int, int]] = []
    strategy = st.one_of(
        pass_sequence_configurations(cables=(1, 4), crossings=(0, 12), max_stack=4),
        geometric_configurations(cables=(1, 3), points=(3, 12)),
    )

    @settings(
        max_examples=samples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(strategy)
    def collect(config: Configuration) -> None:
        results.append(counts(config))

    collect()
    diff = collections.Counter(h - i for i, _, h, _ in results)
    nd_diff = [hnd - ind for _, ind, _, hnd in results]
    worse = sum(1 for i, _, h, _ in results if i > h)
    print(f"\nrandom configurations: {len(results)}")
    print(f"IRON-MAN more moves than HULK: {worse}")
    print(
        f"mean moves IRON-MAN {statistics.mean(r[0] for r in results):.2f}, "
        f"HULK {statistics.mean(r[2] for r in results):.2f}"
    )
    print(
        f"mean node deletions IRON-MAN {statistics.mean(r[1] for r in results):.2f}, "
        f"HULK {statistics.mean(r[3] for r in results):.2f}; "
        f"max saving {max(nd_diff)}"
    )
    print("HULK - IRON-MAN moves: " + ", ".join(f"{k}: {diff[k]}" for k in sorted(diff)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    args = parser.parse_args()
    catalogue_table()
    random_distribution(args.samples)


if __name__ == "__main__":
    main()
