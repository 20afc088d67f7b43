"""Benchmark of checking a :class:`~knotgraph.Configuration`'s rules: numpy against one by one.

Run from the repository root::

    .venv/bin/python benchmarks/bench_validation.py [--repeat 3] [--points 100000]

On the dense random input of ``bench_polylines.py --suite crowding`` (about 1.75 crossings per
point), it times in the same run, best of `--repeat`:

* the one-by-one checks (``_model._check_configuration`` without ``typed``), the reference that
  names a broken rule, as every configuration was checked before the numpy check existed;
* the numpy check of the same rules (``_model._valid_fast``), edge polylines included;
* ``Configuration.model_validate`` of the configuration's ``model_dump()`` (pydantic's type
  checks, then the numpy check), which is what loading a configuration costs.

It prints a markdown row per run with each time and the one-by-one time over the numpy time.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_polylines import dense_random
from knotgraph import Configuration, from_polylines
from knotgraph._model import _check_configuration, _valid_fast


def best_of(repeat: int, run: Callable[[], Any]) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--points", type=int, default=100_000)
    args = parser.parse_args()
    config = from_polylines(dense_random(args.points), merge_radius=0)
    dump = config.model_dump()
    assert _valid_fast(config)
    one_by_one = best_of(args.repeat, lambda: _check_configuration(config))
    numpy_check = best_of(args.repeat, lambda: _valid_fast(config))
    validate = best_of(args.repeat, lambda: Configuration.model_validate(dump))
    print("| points | crossings | passes | one by one s | numpy s (x) | model_validate s |")
    print("|---:|---:|---:|---:|---:|---:|")
    print(
        f"| {args.points:,} | {config.crossing_count:,} | {config.pass_count:,} "
        f"| {one_by_one:.3f} | {numpy_check:.3f} ({one_by_one / numpy_check:.1f}x) "
        f"| {validate:.3f} |"
    )


if __name__ == "__main__":
    main()
