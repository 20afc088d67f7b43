"""Benchmark: planning latency, disentangling time and reduction against spherogram.

Diagrams: random closed knot diagrams from ``spherogram.random_link`` (one component, not
simplified) inflated with ``Link.backtrack`` (random R1 / R2 moves that add crossings), then cut
open at edge 0 (open edges 1 and n + 1) into one cable through :func:`knotgraph.from_pd`. On
each diagram:

- ``plan_next_move`` latency on a fresh configuration (classification included; least of
  repeats, each on a new copy so nothing is cached);
- ``disentangle`` total time and move counts (IRON-MAN and HULK), planning from scratch on every
  configuration (the default) and with ``incremental=True`` (one reduction kept across moves),
  and whether the two made the same moves;
- ``reduce(config, moves=("R1", "R2"))`` side by side with spherogram's
  ``Link.simplify("basic")`` (R1 / R2 only) on the same closed diagram: like for like.

Run: ``.venv/bin/python benchmarks/bench_planner.py [--sizes 10 100 1000 10000] [--cache DIR]``
(``--cache`` keeps the generated PD codes, since inflating a 10,000-crossing diagram with
``backtrack`` takes minutes).
"""

from __future__ import annotations

import argparse
import gc
import json
import random
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import spherogram

from knotgraph import (
    Configuration,
    OpenPD,
    PlannerState,
    disentangle,
    from_pd,
    plan_next_move,
    plan_next_move_hulk,
    reduce,
)


def open_pd(link: Any) -> OpenPD:
    """Cut a one-component closed PD code open at edge 0 into one cable."""
    pd = [tuple(x) for x in link.PD_code()]
    n = 2 * len(pd)
    crossings = []
    for x in pd:
        under_in, over_a, under_out, over_b = x
        over_in = over_a if (over_b - over_a) % n == 1 else over_b
        labels = []
        for position, label in enumerate(x):
            incoming = position == 0 or (position in (1, 3) and label == over_in)
            # Closed edge e becomes open edge e + 1 (open codes number from 1); closed edge 0
            # becomes open edge 1 where it enters a crossing, edge n + 1 where it leaves one:
            # the cut lies in the middle of edge 0.
            labels.append(n + 1 if label == 0 and not incoming else label + 1)
        del under_in, under_out
        crossings.append(tuple(labels))
    return OpenPD(cables=((1, n + 1),), crossings=tuple(crossings))


def make_link(crossings: int, seed: int) -> Any:
    """A one-component diagram of about `crossings` crossings: random, then backtracked."""
    random.seed(seed)
    link = spherogram.random_link(
        crossings, num_components=1, simplify=None, prime_decomposition=False
    )
    while len(link.crossings) < crossings:
        link.backtrack(steps=max(1, (crossings - len(link.crossings)) // 2))
    return link


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Least CPU time of this process (``time.process_time``) over `repeat` calls.

    CPU time rather than wall time, and the least rather than the median: the development
    machine is shared, and other processes' load (waiting for a core, cache thrashing) only ever
    adds time. Nothing here waits on I/O, so on a quiet machine the two agree.
    """
    times = []
    result = None
    for _ in range(repeat):
        result = None  # free the last result before collecting
        gc.collect()
        start = time.process_time()
        result = fn()
        times.append(time.process_time() - start)
    return min(times), result


def fresh(config: Configuration) -> Configuration:
    return Configuration.model_construct(
        cables=config.cables, planar_map=config.planar_map, geometry=None
    )


def cached_link(crossings: int, seed: int, cache: Path | None) -> Any:
    """`make_link`, its PD code kept in `cache` (a directory) when given."""
    if cache is None:
        return make_link(crossings, seed)
    path = cache / f"link-{crossings}-{seed}.json"
    if path.exists():
        return spherogram.Link([tuple(x) for x in json.loads(path.read_text())])
    link = make_link(crossings, seed)
    cache.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps([list(x) for x in link.PD_code()]))
    return link


def run(sizes: list[int], seed: int, cache: Path | None = None) -> list[dict[str, Any]]:
    rows = []
    for size in sizes:
        link = cached_link(size, seed, cache)
        repeat = 50 if size <= 100 else (9 if size <= 1000 else 3)
        rows.append(measure(link, from_pd(open_pd(link)), repeat))
        print(f"done {size}", file=sys.stderr)
    return rows


def measure(link: Any, config: Configuration, repeat: int) -> dict[str, Any]:
    """Time planning, solving and reduction on one diagram (and spherogram on its closure)."""
    state = PlannerState(reidemeister_done=True)
    t_plan, _ = timed(lambda: plan_next_move(fresh(config), state=state), repeat)
    # Keep only the moves: a from-scratch trace holds every configuration (O(n^2) objects), and
    # a heap that large slows the garbage collector in everything timed after it.
    t_inc, inc = timed(
        lambda: disentangle(fresh(config), incremental=True).moves, max(1, repeat // 3)
    )
    t_solve, moves = timed(lambda: disentangle(fresh(config)).moves, max(1, repeat // 3))
    hulk = disentangle(fresh(config), planner=plan_next_move_hulk).move_count
    t_ours, reduced = timed(lambda: reduce(fresh(config), moves=("R1", "R2")), repeat)

    def spherogram_basic() -> Any:
        copy = link.copy()
        copy.simplify("basic")
        return copy

    t_sph, simplified = timed(spherogram_basic, repeat)
    return {
        "crossings": config.crossing_count,
        "plan_ms": 1e3 * t_plan,
        "solve_ms": 1e3 * t_solve,
        "incremental_ms": 1e3 * t_inc,
        "same_moves": inc == moves,
        "moves": len(moves) - 1,  # not counting Done
        "nd": sum(m.kind == "node_deletion" for m in moves),
        "hulk_moves": hulk,
        "reduce_ms": 1e3 * t_ours,
        "spherogram_ms": 1e3 * t_sph,
        "ratio": t_sph / t_ours,
        "left_ours": reduced.crossing_count,
        "left_spherogram": len(simplified.crossings),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000, 10000])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cache", type=Path, default=None, help="directory for PD codes")
    args = parser.parse_args()
    rows = run(args.sizes, args.seed, args.cache)
    print(
        "| crossings | plan_next_move ms | disentangle ms | incremental ms (same moves) "
        "| moves (ND) | HULK moves "
        "| reduce R1/R2 ms | spherogram basic ms | spherogram / ours | left (ours / sph.) |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        same = "yes" if r["same_moves"] else "no"
        print(
            f"| {r['crossings']} | {r['plan_ms']:.3f} | {r['solve_ms']:.1f} | "
            f"{r['incremental_ms']:.1f} ({same}) | "
            f"{r['moves']} ({r['nd']}) | {r['hulk_moves']} | {r['reduce_ms']:.2f} | "
            f"{r['spherogram_ms']:.2f} | {r['ratio']:.2f} | "
            f"{r['left_ours']} / {r['left_spherogram']} |"
        )


if __name__ == "__main__":
    main()
