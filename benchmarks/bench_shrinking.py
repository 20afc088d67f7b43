"""How fast a failing property shrinks on each strategy, to what, and how often draws are rejected.

The property is deliberately false: "no configuration has more than 3 crossings". For each
strategy and seed it times the whole run (generation to the failure, then shrinking) and the
shrink phase alone, and prints the example hypothesis reports (its size and repr). A passing
property over the same strategy counts rejected draws (``gave_up`` test cases, from
hypothesis's observability callbacks) in the generate phase.

Run: ``PYTHONPATH=src python benchmarks/bench_shrinking.py [--seeds 3] [--examples 300]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import Counter
from typing import Any

from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st
from hypothesis.internal.observability import (  # counting rejections only
    add_observability_callback,
    remove_observability_callback,
)

from knotgraph import Configuration
from knotgraph.strategies import geometric_configurations, pass_sequence_configurations

STRATEGIES: dict[str, Any] = {
    "pass_sequence_configurations()": lambda: pass_sequence_configurations(),
    "geometric_configurations()": lambda: geometric_configurations(),
    "st.from_type(Configuration)": lambda: st.from_type(Configuration),
}
QUIET = settings(
    database=None, deadline=None, suppress_health_check=list(HealthCheck), print_blob=False
)


def _size(c: Configuration) -> str:
    points = 0
    if c.geometry is not None and c.geometry.edges is not None:
        points = sum(len(e) for cable in c.geometry.edges for e in cable if e is not None)
    cables = f"{len(c.cables)} cable" + ("" if len(c.cables) == 1 else "s")
    return f"{cables}, {c.crossing_count} crossings, {points} polyline points"


def shrink(strategy: Any, run_seed: int) -> tuple[float, float, Configuration]:
    """Whole run and shrink phase (from the first failing call), without observability on."""
    marks: dict[str, float] = {}
    last: list[Configuration] = []

    @seed(run_seed)
    @settings(QUIET, max_examples=1000)
    @given(strategy)
    def prop(c: Configuration) -> None:
        last.append(c)
        if c.crossing_count > 3:
            marks.setdefault("first_failure", time.perf_counter())
            raise AssertionError(f"{c.crossing_count} crossings")

    start = time.perf_counter()
    try:
        prop()
    except AssertionError:
        pass
    else:
        raise RuntimeError("the property did not fail")
    end = time.perf_counter()
    return end - start, end - marks.get("first_failure", start), last[-1]


def rejection(strategy: Any, examples: int) -> tuple[int, int]:
    statuses: Counter[str] = Counter()

    def observe(obs: Any) -> None:
        if getattr(obs, "type", None) == "test_case":
            statuses[obs.status] += 1

    @seed(0)
    @settings(QUIET, max_examples=examples)
    @given(strategy)
    def prop(c: Configuration) -> None:
        pass

    add_observability_callback(observe)
    try:
        prop()
    finally:
        remove_observability_callback(observe)
    return statuses["gave_up"], sum(statuses.values())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--examples", type=int, default=300)
    parser.add_argument("--only", default=None, help="run the strategies whose name has this")
    args = parser.parse_args()
    print(f"python {sys.version.split()[0]}; property: crossing_count <= 3 (fails)")
    for name, make in STRATEGIES.items():
        if args.only and args.only not in name:
            continue
        rejected, total = rejection(make(), args.examples)
        print(f"{name}: rejected {rejected} / {total} draws ({100 * rejected / total:.0f} %)")
        totals, shrinks = [], []
        for s in range(args.seeds):
            whole, shrinking, final = shrink(make(), s)
            totals.append(whole)
            shrinks.append(shrinking)
            print(
                f"  seed {s}: {whole:6.1f} s in all, {shrinking:6.1f} s shrinking -> {_size(final)}"
            )
            print(f"    {final!r}")
        print(
            f"  median: {statistics.median(totals):.1f} s in all, "
            f"{statistics.median(shrinks):.1f} s shrinking"
        )


if __name__ == "__main__":
    main()
