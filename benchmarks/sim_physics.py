"""Cable physics candidates under the opening Reidemeister pull: pass-throughs, clearance,
stretch and cost, measured by the topology referee (issue #14).

Usage::

    PYTHONPATH=src nice .venv/bin/python benchmarks/sim_physics.py [--quick | --grasp] [--json OUT]

For each candidate :class:`~knotgraph_sim.PhysicsParams` (today's default, more solver
iterations, 480 Hz, more links per cable, stronger joints, stiffer bending; with ``--grasp`` the
force-limited grasps of :data:`GRASP_CANDIDATES`) and each case (the
figure-eight and the sheet bend, loose seed 0 and dense / other seeds): lay the knot as an
episode does, check that the laid knot kept the catalogue's invariants (``laid``: a stiffer
cable may straighten the knot while it settles), execute the planner's opening pull
(:func:`knotgraph_sim._tug.opening_pull`) and print the pass-through events, the smallest
clearance (diameters), the largest stretch (length over rest length), the seconds of the
pulled action and the referee's share of them. A markdown table goes to stdout.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, replace
from typing import Any

from knotgraph import catalog
from knotgraph_sim import CABLE_RADIUS, PhysicsParams
from knotgraph_sim._knots import resolve_knot
from knotgraph_sim._topology import closure_invariants
from knotgraph_sim._tug import opening_pull

BASE = PhysicsParams()
CANDIDATES: dict[str, PhysicsParams] = {
    "default": BASE,
    "iterations 50": replace(BASE, solver_iterations=50),
    "iterations 150": replace(BASE, solver_iterations=150),
    "480 Hz": replace(BASE, time_step=1.0 / 480.0),
    "45 links": replace(BASE, links_per_cable=45),
    "joint force 100 N": replace(BASE, joint_max_force=100.0),
    "joint force 100 N, 480 Hz, 50 it": replace(
        BASE, joint_max_force=100.0, time_step=1.0 / 480.0, solver_iterations=50
    ),
    "bending 3e-5": replace(BASE, bending_stiffness=3e-5, twisting_stiffness=2e-5),
    "bending 1e-4": replace(BASE, bending_stiffness=1e-4, twisting_stiffness=0.67e-4),
    "bending 3e-4": replace(BASE, bending_stiffness=3e-4, twisting_stiffness=2e-4),
}
GRASP_CANDIDATES: dict[str, PhysicsParams] = {
    "default": BASE,
    "45 links": replace(BASE, links_per_cable=45),
    **{
        f"grasp {force:g} N, slip {CABLE_RADIUS * 1e3:g} mm": replace(
            BASE, grasp_max_force=force, grasp_slip_lag=CABLE_RADIUS
        )
        for force in (0.5, 1.0, 2.0)
    },
    **{
        f"45 links, grasp {force:g} N, slip {CABLE_RADIUS * 1e3:g} mm": replace(
            BASE, links_per_cable=45, grasp_max_force=force, grasp_slip_lag=CABLE_RADIUS
        )
        for force in (0.5, 1.0, 2.0)
    },
    "grasp 0.05 N, slip 2.5 mm": replace(BASE, grasp_max_force=0.05, grasp_slip_lag=CABLE_RADIUS),
}
"""The force-limited grasp (``--grasp``): limits of 0.5-2 N with a slip lag of one cable radius,
alone and with 45 links, and one limit (0.05 N) near the cable's own friction drag."""
CASES = [
    ("figure_eight", "loose", 0),
    ("figure_eight", "loose", 1),
    ("sheet_bend", "dense", 0),
    ("sheet_bend", "loose", 0),
]


def _laid_ok(knot: str, variant: str, seed: int, before: dict[str, Any] | None) -> bool:
    """Whether the laid (settled) knot has the catalogue curves' invariants."""
    spec = resolve_knot(knot, seed, variant=variant)  # type: ignore[arg-type]
    return before is not None and before == closure_invariants(list(spec.curves))


def run(candidates: dict[str, PhysicsParams], cases: list[tuple[str, str, int]]) -> list[dict]:
    rows = []
    for name, physics in candidates.items():
        for knot, variant, seed in cases:
            t0 = time.perf_counter()
            tug = opening_pull(knot, variant=variant, seed=seed, physics=physics)  # type: ignore[arg-type]
            ref = tug.referee
            row = {
                "candidate": name,
                "case": f"{knot} {variant} {seed}",
                "laid": _laid_ok(knot, variant, seed, tug.before),
                "unchanged": tug.unchanged,
                "slipped": list(tug.slipped),
                "pass_throughs": ref["pass_throughs"],
                "min_clearance": ref["min_clearance"],
                "max_stretch": max(ref["max_stretch"].values()),
                "action_s": tug.action_seconds,
                "total_s": time.perf_counter() - t0,
                "referee_s": ref["referee_seconds"],
                "referee_samples": ref["referee_samples"],
                "physics": asdict(physics),
            }
            rows.append(row)
            print(
                f"{name:34s} {row['case']:22s} laid={row['laid']!s:5s} "
                f"unchanged={row['unchanged']!s:5s} slipped={row['slipped']} "
                f"pt={row['pass_throughs']} "
                f"clr={row['min_clearance']:.3f} stretch={row['max_stretch']:.2f} "
                f"action={row['action_s']:.2f}s referee={row['referee_s']:.3f}s "
                f"({row['referee_samples']} samples)",
                file=sys.stderr,
                flush=True,
            )
    return rows


def table(rows: list[dict]) -> str:
    out = [
        "| candidate | laid ok | pass-throughs (cases with any) | min clearance | max stretch "
        "| s per pull (median) | referee share | pulls with a slip |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in dict.fromkeys(r["candidate"] for r in rows):
        group = [r for r in rows if r["candidate"] == name]
        hit = sum(1 for r in group if r["pass_throughs"])
        share = sum(r["referee_s"] for r in group) / sum(r["action_s"] for r in group)
        out.append(
            f"| {name} | {sum(r['laid'] for r in group)}/{len(group)} "
            f"| {sum(r['pass_throughs'] for r in group)} ({hit}/{len(group)}) "
            f"| {min(r['min_clearance'] for r in group):.2f} "
            f"| {max(r['max_stretch'] for r in group):.2f} "
            f"| {statistics.median(r['action_s'] for r in group):.2f} | {share:.1%} "
            f"| {sum(1 for r in group if r['slipped'])}/{len(group)} |"
        )
    return "\n".join(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="default physics, two cases")
    parser.add_argument(
        "--grasp", action="store_true", help="the force-limited grasp candidates only"
    )
    parser.add_argument("--json", help="write every row here")
    args = parser.parse_args()
    assert "figure_eight" in catalog.list_knots()
    candidates = {"default": BASE} if args.quick else GRASP_CANDIDATES if args.grasp else CANDIDATES
    rows = run(candidates, CASES[:2] if args.quick else CASES)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
    print(table(rows))


if __name__ == "__main__":
    main()
