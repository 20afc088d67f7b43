"""``knotgraph-sim``: the simulator's command line (``bench``, ``demo``).

``knotgraph-sim bench`` runs N trials per (tier, colour setting, planner) row with ground-truth
perception and writes ``bench.json``, ``bench.md`` (a table in the paper's layout) and
``bench.png`` (success rates with Wilson 95% intervals); every finished episode is also appended
to ``episodes.jsonl`` at once, and ``knotgraph-sim report DIR`` rebuilds the outputs from it (for
a run cut short).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from knotgraph import plan_next_move, plan_next_move_hulk

__all__ = ["bench", "main", "summarise", "wilson_interval", "write_outputs"]

PLANNERS = {"iron-man": plan_next_move, "hulk": plan_next_move_hulk}
COLOURS = ("red-white", "white-white")
#: Seed offset between colour rows (row r, trial k runs seed k + r * SEED_STRIDE).
SEED_STRIDE = 1000


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95% by default).

    Examples
    --------
    >>> lo, hi = wilson_interval(12, 12)
    >>> round(lo, 3), hi
    (0.757, 1.0)
    """
    if trials == 0:
        return (0.0, 1.0)
    phat = successes / trials
    denom = 1 + z * z / trials
    centre = (phat + z * z / (2 * trials)) / denom
    half = z * math.sqrt(phat * (1 - phat) / trials + z * z / (4 * trials * trials)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _tier_knots(tier: int) -> list[str]:
    try:
        from knotgraph import catalog  # type: ignore[attr-defined,unused-ignore]
    except ImportError:
        return ["twist2"] if tier == 1 else []
    return [k for k in catalog.list_knots() if catalog.get(k).tier == tier]


def _trial(job: tuple[str, int, str, str, int]) -> dict[str, Any]:
    from knotgraph_sim._episode import run_episode

    knot, seed, colours, planner, tier = job
    try:
        result = run_episode(knot, seed=seed, colours=colours, planner=PLANNERS[planner])
        out = result.to_dict()
        # Keep a compact per-action trace: kind, wall time and where it went.
        out["actions"] = [
            {
                k: a[k]
                for k in (
                    "kind",
                    "wall_time",
                    "cpu_time",
                    "physics_steps",
                    "timings",
                    "crossings_before",
                )
                if k in a
            }
            for a in out.get("actions", [])
        ]
    except Exception as err:  # a crash is a failed trial, reported, not a dead benchmark
        out = {
            "knot": knot,
            "seed": seed,
            "success": False,
            "failure_mode": "error",
            "note": repr(err)[:300],
            "disentangling_actions": 0,
            "recovery_actions": 0,
            "total_actions": 0,
            "wall_time": 0.0,
        }
    out.update({"tier": tier, "colour_setting": colours, "planner_name": planner})
    return out


def _median(values: list[int]) -> float | None:
    return float(statistics.median(values)) if values else None


def _median_float(values: list[float]) -> float | None:
    return round(float(statistics.median(values)), 2) if values else None


def _jobs(
    trials: int, tiers: tuple[int, ...], planners: tuple[str, ...]
) -> list[tuple[str, int, str, str, int]]:
    """The benchmark's episodes: (knot, seed, colours, planner, tier), in run order."""
    jobs: list[tuple[str, int, str, str, int]] = []
    for planner in planners:
        for tier in tiers:
            knots = _tier_knots(tier)
            for row, colours in enumerate(COLOURS):
                for k in range(trials if knots else 0):
                    # Each colour row gets its own seeds: ground-truth perception ignores
                    # colour, so shared seeds would replay the same episodes.
                    seed = k + SEED_STRIDE * row
                    jobs.append((knots[k % len(knots)], seed, colours, planner, tier))
    return jobs


def bench(
    *,
    trials: int = 12,
    tiers: tuple[int, ...] = (1, 2, 3),
    planners: tuple[str, ...] = ("iron-man", "hulk"),
    workers: int = 1,
    output: str = "bench-output",
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run the benchmark and write JSON, markdown and a plot into `output`; return the rows."""
    jobs = _jobs(trials, tiers, planners)
    results: list[dict[str, Any]] = []
    bar: Any = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc="episodes")
    os.makedirs(output, exist_ok=True)
    # Every finished episode is appended here at once, so a run cut short keeps what it did.
    partial = open(os.path.join(output, "episodes.jsonl"), "w", encoding="utf-8")  # noqa: SIM115

    def done(res: dict[str, Any]) -> None:
        results.append(res)
        partial.write(json.dumps(res) + "\n")
        partial.flush()
        if bar is not None:
            bar.update(1)

    with partial:
        if workers > 1:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                for res in pool.map(_trial, jobs):
                    done(res)
        else:
            for job in jobs:
                done(_trial(job))
    if bar is not None:
        bar.close()
    return write_outputs(results, output, tiers=tiers, planners=planners)


def summarise(
    results: list[dict[str, Any]], tiers: tuple[int, ...], planners: tuple[str, ...]
) -> list[dict[str, Any]]:
    """The table's rows (one per planner, tier and colour setting) from episode results."""
    rows: list[dict[str, Any]] = []
    for planner in planners:
        for tier in tiers:
            for colours in COLOURS:
                group = [
                    r
                    for r in results
                    if r["planner_name"] == planner
                    and r["tier"] == tier
                    and r["colour_setting"] == colours
                ]
                if not group:
                    continue
                wins = [r for r in group if r["success"]]
                lo, hi = wilson_interval(len(wins), len(group))
                rows.append(
                    {
                        "planner": planner,
                        "tier": tier,
                        "colours": colours,
                        "trials": len(group),
                        "successes": len(wins),
                        "success_rate": len(wins) / len(group),
                        "wilson_95": [lo, hi],
                        "median_disentangling": _median([r["disentangling_actions"] for r in wins]),
                        "median_recovery": _median([r["recovery_actions"] for r in wins]),
                        "median_total": _median([r["total_actions"] for r in wins]),
                        "failure_modes": dict(
                            Counter(r["failure_mode"] for r in group if not r["success"])
                        ),
                        "median_wall_s": _median([int(r["wall_time"]) for r in group]),
                        "median_wall_per_action_s": _median_float(
                            [
                                r["wall_time"] / r["total_actions"]
                                for r in group
                                if r["total_actions"]
                            ]
                        ),
                    }
                )
    return rows


def write_outputs(
    results: list[dict[str, Any]],
    output: str,
    *,
    tiers: tuple[int, ...] = (1, 2, 3),
    planners: tuple[str, ...] = ("iron-man", "hulk"),
) -> list[dict[str, Any]]:
    """Write ``bench.json``, ``bench.md`` and ``bench.png`` for `results` into `output`.

    Also serves a run cut short: ``knotgraph-sim report DIR`` reads ``DIR/episodes.jsonl``.
    """
    rows = summarise(results, tiers, planners)
    os.makedirs(output, exist_ok=True)
    with open(os.path.join(output, "bench.json"), "w", encoding="utf-8") as fh:
        json.dump({"rows": rows, "episodes": results}, fh, indent=1)
    lines = [
        "| planner | tier | colours | success | Wilson 95% | disentangling | recovery | total "
        "| s/action | failure modes |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = r["wilson_95"]
        modes = ", ".join(f"{k}: {v}" for k, v in sorted(r["failure_modes"].items())) or "-"
        lines.append(
            f"| {r['planner']} | {r['tier']} | {r['colours']} | {r['successes']}/{r['trials']} "
            f"| {lo:.2f}-{hi:.2f} | {r['median_disentangling']} | {r['median_recovery']} "
            f"| {r['median_total']} | {r['median_wall_per_action_s']} | {modes} |"
        )
    with open(os.path.join(output, "bench.md"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    _plot(rows, os.path.join(output, "bench.png"))
    return rows


def _plot(rows: list[dict[str, Any]], path: str) -> None:
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(4, len(rows) * 0.9), 3.2))
    labels = [f"{r['planner']}\nT{r['tier']} {r['colours']}" for r in rows]
    rates = [r["success_rate"] for r in rows]
    err = [
        [r["success_rate"] - r["wilson_95"][0] for r in rows],
        [r["wilson_95"][1] - r["success_rate"] for r in rows],
    ]
    ax.bar(range(len(rows)), rates, yerr=err, capsize=3, color="#4c72b0")
    ax.set_xticks(range(len(rows)), labels, fontsize=6)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success (Wilson 95%)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``knotgraph-sim`` console script."""
    parser = argparse.ArgumentParser(prog="knotgraph-sim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bench", help="success rates and action counts per tier and colours")
    b.add_argument("--trials", type=int, default=12, help="trials per row (default 12)")
    b.add_argument("--tiers", type=int, nargs="+", default=[1, 2, 3])
    b.add_argument("--planner", choices=["iron-man", "hulk", "both"], default="both")
    b.add_argument("--workers", type=int, default=1, help="parallel processes")
    b.add_argument("--output", default="bench-output")
    b.add_argument("--no-progress", action="store_true")
    r = sub.add_parser(
        "report", help="bench.json / .md / .png from a bench output's episodes.jsonl"
    )
    r.add_argument("output", help="a bench output folder (its episodes.jsonl is read)")
    d = sub.add_parser("demo", help="one recorded episode (GIF + PNG strip)")
    d.add_argument("--output", default="demo-output")
    d.add_argument("--knot", default=None)
    args = parser.parse_args(argv)
    if args.command == "bench":
        planners = ("iron-man", "hulk") if args.planner == "both" else (args.planner,)
        rows = bench(
            trials=args.trials,
            tiers=tuple(args.tiers),
            planners=planners,
            workers=args.workers,
            output=args.output,
            progress=not args.no_progress,
        )
        with open(os.path.join(args.output, "bench.md"), encoding="utf-8") as fh:
            print(fh.read())
        return 0 if rows else 1
    if args.command == "report":
        with open(os.path.join(args.output, "episodes.jsonl"), encoding="utf-8") as fh:
            results = [json.loads(line) for line in fh if line.strip()]
        found = {(r["planner_name"], r["tier"]) for r in results}
        rows = write_outputs(
            results,
            args.output,
            tiers=tuple(sorted({t for _, t in found})),
            planners=tuple(p for p in PLANNERS if any(p == q for q, _ in found)),
        )
        with open(os.path.join(args.output, "bench.md"), encoding="utf-8") as fh:
            print(fh.read())
        return 0 if rows else 1
    from knotgraph_sim._episode import demo_episode

    print(demo_episode(args.output, knot=args.knot))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
