"""Benchmark: how often :func:`knotgraph.interop.identify` names a table knot or link right.

Every KnotInfo knot up to ``--knots`` crossings (default 10) and every LinkInfo link up to
``--links`` crossings (default 8) is cut open at a random edge per component (seeded by its
name), built into a configuration, reduced where it is one cable (:func:`knotgraph.reduce`
keeps a knot's closure; for links ``identify`` names the unreduced ``"cable"`` closure, which
lifts do not keep) and identified. Counts:

- **right**: the answer is exactly the table name;
- **ambiguous**: the table name is in the answer, with others (never a guess);
- **wrong**: the table name is missing (an error of the identification).

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_identify.py`` (needs the ``knots``
extra).
"""

from __future__ import annotations

import argparse
import ast
import random
import time
from collections import Counter

import database_knotinfo

from knotgraph import reduce
from knotgraph.interop import _orient, cut_open, identify


def _pd(row: dict[str, str], key: str) -> list[tuple[int, ...]]:
    text = row[key].replace("{", "[").replace("}", "]")
    return [tuple(c) for c in ast.literal_eval(text)]


def sweep(rows: list[dict[str, str]], key: str) -> tuple[Counter[str], list[str], float]:
    counts: Counter[str] = Counter()
    wrong: list[str] = []
    start = time.perf_counter()
    for row in rows:
        pd = _pd(row, key)
        rng = random.Random(row["name"])
        cut = [rng.choice(comp) for comp in _orient(pd).components]
        config = cut_open(pd, cut)  # type: ignore[arg-type]
        if len(config.cables) == 1:
            config = reduce(config)
        names = identify(config)
        if names == [row["name"]]:
            counts["right"] += 1
        elif row["name"] in names:
            counts["ambiguous"] += 1
        else:
            counts["wrong"] += 1
            wrong.append(f"{row['name']} -> {names}")
    return counts, wrong, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--knots", type=int, default=10, help="largest knot crossing number")
    parser.add_argument("--links", type=int, default=8, help="largest link crossing number")
    args = parser.parse_args()
    knots = [
        r for r in database_knotinfo.link_list()[2:] if int(r["crossing_number"]) <= args.knots
    ]
    links = [
        r
        for r in database_knotinfo.link_list(proper_links=True)[1:]
        if int(r["crossing_number"]) <= args.links
    ]
    for label, rows, key in (
        ("knots", knots, "pd_notation"),
        ("links", links, "pd_notation_vector"),
    ):
        counts, wrong, seconds = sweep(rows, key)
        n = len(rows)
        print(
            f"{label}: {n} tried, right {counts['right']} ({100 * counts['right'] / n:.1f} %), "
            f"ambiguous {counts['ambiguous']} ({100 * counts['ambiguous'] / n:.1f} %), "
            f"wrong {counts['wrong']}; named (right or in the list) "
            f"{100 * (counts['right'] + counts['ambiguous']) / n:.1f} %; {seconds:.1f} s"
        )
        for line in wrong:
            print("  wrong:", line)


if __name__ == "__main__":
    main()
