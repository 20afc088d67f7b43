"""Benchmark: planning and classifying many interchangeable cables (issue #19).

Three families of ``n`` interchangeable cables, for ``n`` in 5, 10, 17, 25, 35, 50:

- ``kinked``: each cable has one kink of its own (``from_pass_sequences``, no planar map);
- ``empty``: cables with no passes at all;
- ``straight``: parallel straight cables from ``from_polylines`` (planar map and geometry).

And (``--parts``, for ``k`` in 2, 5, 10, 15, 20, 30) ``k`` separate, equal two-cable tangles
(``clasps``: ``a: p0 q1``, ``b: p1 q0``; ``2 k`` cables), timing ``canonical_form`` and
``plan_next_move``. Before the part-wise search keys (#19) these raised ``SizeLimitError`` from
``canonical_form`` from 10 tangles on and fell back to colour refinement in the planner.

For each, the time of ``classify`` and of ``plan_next_move`` after the Reidemeister move (the
first call that classifies), each on a freshly built configuration so nothing is cached (least
of ``--repeats``), and the growth exponent fitted to them (least-squares slope of log time on
log n). Before #19 the cable-order search grew about 2.2x per cable (17 cables: 20-26 s); a
polynomial seeding gives a bounded slope.

Run: ``.venv/bin/python benchmarks/bench_symmetric_cables.py [--sizes 5 10 17 25 35 50]
[--parts 2 5 10 15 20 30]``
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from collections.abc import Callable

from knotgraph import (
    Configuration,
    PlannerState,
    canonical_form,
    classify,
    from_pass_sequences,
    from_polylines,
    plan_next_move,
)


def kinked(n: int) -> Configuration:
    return from_pass_sequences({f"c{i}": [(f"k{i}", 0), (f"k{i}", 1)] for i in range(n)})


def empty(n: int) -> Configuration:
    return from_pass_sequences({f"c{i}": [] for i in range(n)})


def straight(n: int) -> Configuration:
    lines = [[(0.0, 0.01 * i, 0.002), (0.1, 0.01 * i, 0.002)] for i in range(n)]
    return from_polylines(lines, bounds=(-0.05, -0.05, 0.15, 0.01 * n + 0.05))


def clasps(k: int) -> Configuration:
    """`k` separate, equal two-cable tangles (2 k cables)."""
    sequences: dict[str, list[tuple[str, int]]] = {}
    for i in range(k):
        sequences[f"a{i}"] = [(f"p{i}", 0), (f"q{i}", 1)]
        sequences[f"b{i}"] = [(f"p{i}", 1), (f"q{i}", 0)]
    return from_pass_sequences(sequences)


FAMILIES: dict[str, Callable[[int], Configuration]] = {
    "kinked": kinked,
    "empty": empty,
    "straight": straight,
}


def best_time(
    build: Callable[[], Configuration], run: Callable[[Configuration], object], repeats: int
) -> float:
    best = math.inf
    for _ in range(repeats):
        config = build()  # fresh: classify caches its result on the configuration
        start = time.perf_counter()
        run(config)
        best = min(best, time.perf_counter() - start)
    return best


def slope(sizes: list[int], times: list[float]) -> float:
    xs = [math.log(n) for n in sizes]
    ys = [math.log(max(t, 1e-9)) for t in times]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum(
        (x - mx) ** 2 for x in xs
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 17, 25, 35, 50])
    parser.add_argument("--parts", type=int, nargs="+", default=[2, 5, 10, 15, 20, 30])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    state = PlannerState(reidemeister_done=True)
    print("| family | call | " + " | ".join(f"n={n} s" for n in args.sizes) + " | slope |")
    print("|---|---|" + "---:|" * (len(args.sizes) + 1))
    for family, build in FAMILIES.items():
        for call, run in (
            ("classify", classify),
            ("plan_next_move", lambda c: plan_next_move(c, state=state)),
        ):
            times = [best_time(functools.partial(build, n), run, args.repeats) for n in args.sizes]
            cells = " | ".join(f"{t:.4f}" for t in times)
            print(f"| {family} | {call} | {cells} | {slope(args.sizes, times):.2f} |")
    print()
    print("| family | call | " + " | ".join(f"k={k} s" for k in args.parts) + " | slope |")
    print("|---|---|" + "---:|" * (len(args.parts) + 1))
    for call, run in (
        ("canonical_form", canonical_form),
        ("plan_next_move", lambda c: plan_next_move(c, state=state)),
    ):
        times = [best_time(functools.partial(clasps, k), run, args.repeats) for k in args.parts]
        cells = " | ".join(f"{t:.4f}" for t in times)
        print(f"| clasps | {call} | {cells} | {slope(args.parts, times):.2f} |")


if __name__ == "__main__":
    main()
