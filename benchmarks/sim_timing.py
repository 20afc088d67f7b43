"""Per-action timing of a ``knotgraph-sim bench`` run, from its ``bench.json`` files.

Usage::

    .venv/bin/python benchmarks/sim_timing.py bench-ironman/bench.json [bench-hulk/bench.json]

Prints, per planner and action kind and over all actions: the count, median, 90th percentile and
largest wall time per action, the fraction of actions over 5 s, the median CPU time of the
process (where the bench recorded it: wall minus waiting for the shared machine's cores), the
median physics steps and the median of each phase (approach, pull, release, retreat, settle).
"""

from __future__ import annotations

import json
import statistics
import sys
from collections import defaultdict
from typing import Any

PHASES = ("approach", "pull", "release", "retreat", "settle")


def _quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def summarise(actions: list[dict[str, Any]]) -> dict[str, Any]:
    """Timing figures of a list of per-action records (``bench.json`` episodes' ``actions``)."""
    wall = [float(a["wall_time"]) for a in actions]
    cpu = [float(a["cpu_time"]) for a in actions if "cpu_time" in a]
    out: dict[str, Any] = {
        "n": len(wall),
        "median": statistics.median(wall),
        "p90": _quantile(wall, 0.9),
        "max": max(wall),
        "over_5s": sum(w > 5.0 for w in wall) / len(wall),
        "cpu_median": statistics.median(cpu) if cpu else None,
        "steps": round(statistics.median(int(a.get("physics_steps", 0)) for a in actions)),
    }
    for phase in PHASES:
        values = [a["timings"][phase] for a in actions if phase in a.get("timings", {})]
        out[phase] = statistics.median(values) if values else None
    return out


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.2f}"
    return str(value)


def main(paths: list[str]) -> int:
    """Print the timing table of the bench runs at `paths`."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
        for episode in data["episodes"]:
            planner = str(episode.get("planner_name", "?"))
            for action in episode.get("actions", []):
                groups[(planner, str(action["kind"]))].append(action)
                groups[(planner, "all")].append(action)
    print(
        "| planner | action | n | median s | p90 s | max s | > 5 s | CPU median s | steps "
        "| " + " | ".join(PHASES) + " |"
    )
    print("|---" * (9 + len(PHASES)) + "|")
    for (planner, kind), actions in sorted(groups.items()):
        s = summarise(actions)
        cells = [planner, kind, s["n"], s["median"], s["p90"], s["max"]]
        cells += [f"{100 * s['over_5s']:.1f}%", s["cpu_median"], s["steps"]]
        cells += [s[phase] for phase in PHASES]
        print("| " + " | ".join(_fmt(c) for c in cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
