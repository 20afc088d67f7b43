"""Work done by ``disentangle(..., incremental=True)``: worklist checks and pass removals per pass.

Time on the shared 2-core machine is noisy and grows with the heap (cache misses, the garbage
collector); these counts show whether the algorithm itself does linear work. Diagrams as in
``bench_planner.py``.

Run: ``.venv/bin/python benchmarks/work_counts.py [--sizes 1000 3000 10000] [--cache DIR]``.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
from typing import Any

from bench_planner import cached_link, open_pd
from knotgraph import disentangle, from_pd
from knotgraph._diagram import _Diagram
from knotgraph._reduce import _Reducer


def counted(cls: Any, name: str, tally: Counter[str]) -> Any:
    """Wrap method `name` of `cls` so that each call adds one to ``tally[name]``."""
    original = getattr(cls, name)

    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        tally[name] += 1
        return original(self, *args, **kwargs)

    setattr(cls, name, wrapper)
    return original


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 3000, 10000])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cache", type=Path, default=None)
    args = parser.parse_args()
    print(
        "| crossings | passes | moves | crossing checks / pass | end checks / pass | "
        "pass removals / pass |"
    )
    print("|---:|---:|---:|---:|---:|---:|")
    for size in args.sizes:
        config = from_pd(open_pd(cached_link(size, args.seed, args.cache)))
        tally: Counter[str] = Counter()
        saved = [
            (cls, name, counted(cls, name, tally))
            for cls, name in (
                (_Reducer, "check_crossing"),
                (_Reducer, "check_end"),
                (_Diagram, "_unlink"),
            )
        ]
        moves = disentangle(config, incremental=True).move_count
        for cls, name, original in saved:
            setattr(cls, name, original)
        p = config.pass_count
        print(
            f"| {config.crossing_count} | {p} | {moves} | {tally['check_crossing'] / p:.2f} | "
            f"{tally['check_end'] / p:.2f} | {tally['_unlink'] / p:.2f} |"
        )


if __name__ == "__main__":
    main()
