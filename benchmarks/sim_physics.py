"""Cable physics candidates: the tug (pass-throughs, clearance, stretch, cost), the stretch of a
dragged cable, and the bending stiffness a laid knot survives (issue #14).

Usage::

    PYTHONPATH=src .venv/bin/python benchmarks/sim_physics.py [--quick|--all|--grasp] [--json F]
    PYTHONPATH=src .venv/bin/python benchmarks/sim_physics.py --drag
    PYTHONPATH=src .venv/bin/python benchmarks/sim_physics.py --bending

The tug: for each candidate :class:`~knotgraph_sim.PhysicsParams` (today's default, the physics
before issue #14, fewer sub-steps or iterations, another tension stop, stiffer bending; with
``--grasp`` the former force-limited grasp candidates) and each case (four by default,
``--all`` the tug test's 26 of :data:`~knotgraph_sim._tug.TUG_CASES`): lay the knot as an
episode does, check that the laid knot kept the catalogue's invariants (``laid``: a stiffer
cable may straighten the knot while it settles), execute the planner's opening pull
(:func:`knotgraph_sim._tug.opening_pull`) and print the pass-through events, the smallest
clearance (diameters), the largest stretch (length over rest length), whether the arc between a
cable's two grasps kept its invariants, the seconds of the pulled action and the referee's
share of them. A markdown table goes to stdout.

``--drag``: a straight cable on the stage dragged by one end at the pull speed for 4 cm, its
largest strain over the last 2 cm, and the wall time of a second of a two-cable scene, per
sub-steps / iterations setting.

``--bending``: per bending stiffness, whether a frictionless L-shaped cable unbends without
the scene's stability check failing, and how many of six laid knots keep their invariants
through a 2 s settle.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from knotgraph import catalog
from knotgraph_sim import CABLE_RADIUS, PhysicsParams, Robot, Scene
from knotgraph_sim._geometry import joint_bends
from knotgraph_sim._knots import colours_for, jitter, resolve_knot
from knotgraph_sim._primitives import PULL_SPEED, TICK_STEPS
from knotgraph_sim._scene import FORMER_PHYSICS
from knotgraph_sim._topology import closure_invariants
from knotgraph_sim._tug import TUG_CASES, opening_pull

BASE = PhysicsParams()
CANDIDATES: dict[str, PhysicsParams] = {
    "default": BASE,
    "former (before #14)": FORMER_PHYSICS,
    "former + tension stop": replace(FORMER_PHYSICS, tension_stop=0.3, grasp_max_force=1.0),
    "no tension stop": replace(BASE, tension_stop=None, grasp_max_force=4.0),
    "20 iterations": replace(BASE, solver_iterations=20),
    "20 iterations, stop 0.5 N": replace(BASE, solver_iterations=20, tension_stop=0.5),
    "2 sub-steps": replace(BASE, sub_steps=2),
    "bending 1e-4": replace(BASE, bending_stiffness=1e-4, twisting_stiffness=0.67e-4),
}
FORMER_GRASP = replace(FORMER_PHYSICS, grasp_max_force=4.0)
GRASP_CANDIDATES: dict[str, PhysicsParams] = {
    "former": FORMER_GRASP,
    "former, 45 links": replace(FORMER_GRASP, links_per_cable=45),
    **{
        f"former, grasp {force:g} N, slip {CABLE_RADIUS * 1e3:g} mm": replace(
            FORMER_GRASP, grasp_max_force=force, grasp_slip_lag=CABLE_RADIUS
        )
        for force in (0.5, 1.0, 2.0)
    },
}
"""The force-limited grasp on the former physics (``--grasp``, the measurements that led to the
tension model): limits of 0.5-2 N with a slip lag of one cable radius, and 45 links."""
CASES: list[tuple[str, str, int]] = [
    ("figure_eight", "loose", 0),
    ("figure_eight", "loose", 1),
    ("sheet_bend", "dense", 0),
    ("sheet_bend", "loose", 0),
]
DRAG_SETTINGS: dict[str, PhysicsParams] = {
    **{
        f"{n} sub-step{'s' * (n > 1)}, 20 it": replace(BASE, sub_steps=n, solver_iterations=20)
        for n in (1, 2, 3, 4)
    },
    "4 sub-steps, 40 it (default)": BASE,
    "4 sub-steps, 10 it": replace(BASE, solver_iterations=10),
    "8 sub-steps, 5 it": replace(BASE, sub_steps=8, solver_iterations=5),
}
BENDING = (1e-5, 1e-4, 1e-3, 1e-2)
LAID = [
    ("figure_eight", "loose", 0),
    ("figure_eight", "loose", 1),
    ("sheet_bend", "dense", 0),
    ("sheet_bend", "loose", 0),
    ("overhand", "loose", 0),
    ("square_knot", "loose", 1),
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
                "held_arcs_kept": tug.held_before == tug.held_after,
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
                f"unchanged={row['unchanged']!s:5s} arcs={row['held_arcs_kept']!s:5s} "
                f"slipped={row['slipped']} "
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
        "| candidate | laid ok | pass-throughs (cases with any) | held arc changed "
        "| min clearance | max stretch | s per pull (median) | referee share | pulls with a slip |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in dict.fromkeys(r["candidate"] for r in rows):
        group = [r for r in rows if r["candidate"] == name]
        hit = sum(1 for r in group if r["pass_throughs"])
        share = sum(r["referee_s"] for r in group) / sum(r["action_s"] for r in group)
        out.append(
            f"| {name} | {sum(r['laid'] for r in group)}/{len(group)} "
            f"| {sum(r['pass_throughs'] for r in group)} ({hit}/{len(group)}) "
            f"| {sum(1 for r in group if not r['held_arcs_kept'])} "
            f"| {min(r['min_clearance'] for r in group):.2f} "
            f"| {max(r['max_stretch'] for r in group):.2f} "
            f"| {statistics.median(r['action_s'] for r in group):.2f} | {share:.1%} "
            f"| {sum(1 for r in group if r['slipped'])}/{len(group)} |"
        )
    return "\n".join(out)


def drag_strain(physics: PhysicsParams, pull: float = 0.04) -> float:
    """Largest strain of a straight cable over the second half of a `pull` (m) of one end at
    :data:`~knotgraph_sim._primitives.PULL_SPEED`, one control tick at a time."""
    scene = Scene(physics=physics)
    try:
        line = np.array([[-0.075, 0.0, 0.0025], [0.075, 0.0, 0.0025]])
        cable = scene.add_cable("a", line)
        scene.settle(max_time=1.0)
        tip = Robot(scene).tips["right"]
        pos = scene.link_frames(cable)[0][-1]
        tip.place(pos, (0.0, 0.0, 0.0, 1.0))
        tip.attach(cable.links[-1], physics.grasp_max_force)
        step = PULL_SPEED * TICK_STEPS * physics.time_step
        ticks = round(pull / step)
        strains = []
        for _ in range(ticks):
            pos = pos + np.array([step, 0.0, 0.0])
            tip.place(pos, (0.0, 0.0, 0.0, 1.0))
            scene.step(TICK_STEPS)
            strains.append(scene.strain(cable))
        return max(strains[ticks // 2 :])
    finally:
        scene.close()


def step_cost(physics: PhysicsParams, knot: str = "sheet_bend", seconds: float = 1.0) -> float:
    """Wall seconds of `seconds` of simulated time of `knot` (seed 0) laid on the stage."""
    scene = Scene(physics=physics)
    try:
        spec = resolve_knot(knot, 0)
        scene.lay_curves(list(spec.curves), list(colours_for("red-white", len(spec.curves))))
        t0 = time.perf_counter()
        scene.step(round(seconds / physics.time_step))
        return time.perf_counter() - t0
    finally:
        scene.close()


def drag_table() -> str:
    out = [
        "| setting | dragged cable's strain | sensed tension (N) | s per simulated s |",
        "|---|---|---|---|",
    ]
    for name, physics in DRAG_SETTINGS.items():
        strain = drag_strain(physics)
        out.append(
            f"| {name} | {strain:.2%} | {physics.axial_stiffness * strain:.3f} "
            f"| {step_cost(physics):.2f} |"
        )
        print(out[-1], file=sys.stderr, flush=True)
    return "\n".join(out)


def _unbends_stably(physics: PhysicsParams) -> bool:
    free = replace(physics, table_friction=0.0, cable_friction=0.0, rolling_friction=0.0)
    scene = Scene(physics=free)
    try:
        corner = np.array([[-0.075, 0.0, 0.0026], [0.0, 0.0, 0.0026], [0.0, 0.075, 0.0026]])
        scene.add_cable("a", corner)
        ok = True
        for _ in range(60):
            scene.step(4)
            ok = ok and scene.check_stability().ok
        return ok
    finally:
        scene.close()


def _laid_keeps(physics: PhysicsParams, knot: str, variant: str, seed: int) -> bool:
    spec = resolve_knot(knot, seed, variant=variant)  # type: ignore[arg-type]
    scene = Scene(physics=physics)
    try:
        colours = list(colours_for("red-white", len(spec.curves)))
        scene.lay_curves(jitter(spec.curves, np.random.default_rng(seed)), colours)
        scene.settle(max_time=2.0)
        laid = closure_invariants(list(scene.centrelines().values()))
        return bool(laid == closure_invariants(list(spec.curves)))
    finally:
        scene.close()


def bending_table() -> str:
    out = [
        "| bending stiffness (N m / rad) | sub-steps | L-shape unbends stably | laid knots kept |",
        "|---|---|---|---|",
    ]
    for sub in (1, BASE.sub_steps):
        for k in BENDING:
            physics = replace(BASE, sub_steps=sub, bending_stiffness=k, twisting_stiffness=0.67 * k)
            stable = _unbends_stably(physics)
            kept = (
                sum(_laid_keeps(physics, *case) for case in LAID) if sub == BASE.sub_steps else None
            )
            shown = "-" if kept is None else f"{kept}/{len(LAID)}"
            out.append(f"| {k:g} | {sub} | {stable} | {shown} |")
            print(out[-1], file=sys.stderr, flush=True)
    return "\n".join(out)


def bends_table() -> str:
    out = ["| knot | variant | seed | largest joint bend (deg) | 99th percentile (deg) |"]
    out.append("|---|---|---|---|---|")
    for knot, variant, seed in TUG_CASES:
        spec = resolve_knot(knot, seed, variant=variant)
        scene = Scene()
        try:
            colours = list(colours_for("red-white", len(spec.curves)))
            scene.lay_curves(jitter(spec.curves, np.random.default_rng(seed)), colours)
            lines = scene.centrelines().values()
            bends = np.degrees(np.concatenate([joint_bends(line) for line in lines]))
        finally:
            scene.close()
        top, q99 = float(bends.max()), float(np.quantile(bends, 0.99))
        out.append(f"| {knot} | {variant} | {seed} | {top:.1f} | {q99:.1f} |")
        print(out[-1], file=sys.stderr, flush=True)
    return "\n".join(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="default physics, two cases")
    parser.add_argument(
        "--grasp", action="store_true", help="the force-limited grasp candidates only"
    )
    parser.add_argument("--all", action="store_true", help="the tug test's 26 cases")
    parser.add_argument("--drag", action="store_true", help="the dragged cable's strain")
    parser.add_argument("--bending", action="store_true", help="the bending stiffness table")
    parser.add_argument("--bends", action="store_true", help="the laid knots' joint bends")
    parser.add_argument("--json", help="write every row here")
    args = parser.parse_args()
    assert "figure_eight" in catalog.list_knots()
    if args.drag or args.bending or args.bends:
        print(drag_table() if args.drag else bending_table() if args.bending else bends_table())
        return
    candidates = {"default": BASE} if args.quick else GRASP_CANDIDATES if args.grasp else CANDIDATES
    cases: list[tuple[str, str, int]] = (
        CASES[:2] if args.quick else list(TUG_CASES) if args.all else CASES
    )
    rows = run(candidates, cases)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
    print(table(rows))


if __name__ == "__main__":
    main()
