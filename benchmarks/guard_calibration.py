"""Calibrate the learned policy's extraction guard (``DRAG_SHARE`` in ``knotgraph_sim.learned``).

Runs closed-loop episodes with the learned policy, the guard watching but never stopping a
pull, and records at every check (each ``GUARD_EVERY`` = 2 cm of a Cable Extraction's pull)
the share of the other-coloured cable that has moved over ``DRAG_RADIUS`` (2 cm). Each
extraction is labelled by what the planner would have done on the ground-truth configuration
(``cable_extraction``: h was right; anything else: the cable was still entangled) and by
whether the episode then failed D. The summary gives, per threshold, how many pulls of
semi-disentangled cables it would stop (wrong stops) and how many D drops it would stop.

Usage (repository root, the ``sim`` and ``perception`` extras installed)::

    .venv/bin/python benchmarks/guard_calibration.py \\
        --checkpoint models/learned-perception/resnet18-ws200x144.pt \\
        --episodes carrick_bend:0 crown_knot:0 three_cable_carrick_bend:0 --out calib.json

About a minute per episode on one core.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

import knotgraph
from knotgraph_sim import Decision, GroundTruthPerception, Observation
from knotgraph_sim.learned import LearnedPerception, dragged_fraction, learned_policy
from knotgraph_sim.learned._infer import DRAG_RADIUS
from knotgraph_sim.learned._loop import run_policy_episode


class _Watching:
    """A LearnedPerception whose pull guard records the dragged share and never stops."""

    def __init__(self, perception: LearnedPerception) -> None:
        self.perception = perception
        self.shares: list[float] = []
        self.radius = max(1, round(DRAG_RADIUS * perception._pixels_per_metre()))

    def propose(self, image: np.ndarray, **kw: Any) -> Any:
        return self.perception.propose(image, **kw)

    def drags_other_cable(
        self, before: np.ndarray, now: np.ndarray, grasp: tuple[float, float]
    ) -> bool:
        self.shares.append(
            dragged_fraction(
                before, now, grasp, radius=self.radius, exclude=self.perception.exclude
            )
        )
        return False


def calibrate(perception: LearnedPerception, knot: str, seed: int) -> list[dict[str, Any]]:
    """One episode's extractions: the planner's label, the shares at each check, D or not."""
    watching = _Watching(perception)
    policy = learned_policy(watching)
    pulls: list[dict[str, Any]] = []

    def observed(observation: Observation) -> Decision:
        step = policy(observation)
        if step.kind == "cable_extraction":  # the benchmark reads the ground truth, not the policy
            config = GroundTruthPerception().observe(observation.scene)
            planned = knotgraph.plan_next_move(config, state=observation.state).kind
            watching.shares = []
            pull = {"knot": knot, "seed": seed, "planner": planned, "shares": watching.shares}
            pulls.append(pull)
        return step

    result = run_policy_episode(knot, observed, policy_name="learned", seed=seed)
    for k, pull in enumerate(pulls):
        pull["dropped_entangled"] = result.failure_mode == "D" and k == len(pulls) - 1
        pull["max_share"] = round(max(pull["shares"], default=0.0), 3)
        pull["shares"] = [round(s, 3) for s in pull["shares"]]
    return pulls


def summary(pulls: list[dict[str, Any]], thresholds: list[float]) -> list[dict[str, Any]]:
    """Per threshold: wrong stops (semi-disentangled pulls it stops) and D drops it stops."""
    semi = [p for p in pulls if p["planner"] == "cable_extraction"]
    drops = [p for p in pulls if p["dropped_entangled"]]
    return [
        {
            "threshold": t,
            "semi_disentangled_pulls": len(semi),
            "wrongly_stopped": sum(p["max_share"] >= t for p in semi),
            "d_drops": len(drops),
            "d_drops_stopped": sum(p["max_share"] >= t for p in drops),
        }
        for t in thresholds
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--episodes", nargs="+", required=True, help="knot:seed ...")
    ap.add_argument("--thresholds", type=float, nargs="+", default=[0.3, 0.4, 0.5, 0.6])
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    perception = LearnedPerception(args.checkpoint)
    pulls: list[dict[str, Any]] = []
    for item in args.episodes:
        knot, seed = item.rsplit(":", 1)
        for pull in calibrate(perception, knot, int(seed)):
            pulls.append(pull)
            print(json.dumps({k: v for k, v in pull.items() if k != "shares"}), flush=True)
    table = summary(pulls, args.thresholds)
    print(json.dumps(table, indent=2))
    if args.out:
        Path(args.out).write_text(json.dumps({"pulls": pulls, "summary": table}, indent=2) + "\n")


if __name__ == "__main__":
    main()
