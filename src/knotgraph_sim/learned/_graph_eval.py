"""How good a perceived crossing graph is, against the simulator's truth.

Per image: pairwise crossings matched within a cable diameter (precision, recall), the
over/under call at each matched crossing (and, to tell the classifier's errors from the
tracer's, at every true crossing with the true directions), whether the whole graph is right
(canonical forms equal, each perceived cable oriented like the true cable whose ends it is
nearest), and whether :func:`knotgraph.plan_next_move` plans the same move from it (same
kind, each arm's grasp within 1 cm). Grouped by tier, colour setting, and trained / unseen
knot type.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np

import knotgraph
from knotgraph.exceptions import KnotGraphError
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._scene import Workspace
from knotgraph_sim.learned._graph import MERGE_RADIUS, GraphPerception
from knotgraph_sim.learned._graph_data import GraphSample, true_crossings
from knotgraph_sim.learned._overunder import grey_image

__all__ = ["AGREE_RADIUS", "evaluate_graphs", "score_sample"]

AGREE_RADIUS = 0.01
"""Two planned moves agree when of one kind and each arm's grasp lies within this (m)."""


def _oriented(lines: Sequence[FloatArray], truth: dict[str, FloatArray]) -> list[FloatArray]:
    """Each perceived line, reversed where its ends lie nearer its nearest true cable's
    ends the other way round."""
    out = []
    for line in lines:
        best = (math.inf, False)
        for t in truth.values():
            keep = np.hypot(*(line[0] - t[0, :2])) + np.hypot(*(line[-1] - t[-1, :2]))
            flip = np.hypot(*(line[0] - t[-1, :2])) + np.hypot(*(line[-1] - t[0, :2]))
            best = min(best, (float(keep), False), (float(flip), True))
        out.append(line[::-1].copy() if best[1] else line)
    return out


def _same_move(a: Any, b: Any) -> bool:
    if a.kind != b.kind:
        return False
    if a.kind == "done" or a.action is None or b.action is None:
        return True  # the same kind, and no grasps to compare
    return all(
        math.hypot(x.x - y.x, x.y - y.y) <= AGREE_RADIUS
        for x, y in ((a.action.right, b.action.right), (a.action.left, b.action.left))
    )


def score_sample(perception: GraphPerception, sample: GraphSample) -> dict[str, Any]:
    """One image's figures (see the module docstring); ``error`` names a failure to build."""
    t0 = time.perf_counter()
    lines = _oriented(perception.polylines(sample.image), sample.centrelines)
    seconds = time.perf_counter() - t0
    truth = true_crossings(sample.centrelines)
    seen = true_crossings(
        {str(k): np.c_[line, np.zeros(len(line))] for k, line in enumerate(lines)}
    )
    matched, correct = 0, 0
    grey = grey_image(sample.image)
    used: set[int] = set()
    for tc in truth:
        best, best_d = None, MERGE_RADIUS
        for k, sc in enumerate(seen):
            d = math.hypot(tc.xy[0] - sc.xy[0], tc.xy[1] - sc.xy[1])
            if k not in used and d <= best_d:
                best, best_d = k, d
        if best is None:
            continue
        used.add(best)
        matched += 1
        sc = seen[best]
        # Which perceived strand is the true upper one: the one whose axis is nearer its axis.
        up = tc.directions[0]
        near0 = abs(math.sin(sc.directions[0] - up)) <= abs(math.sin(sc.directions[1] - up))
        a, b = sc.directions if near0 else sc.directions[::-1]
        p = perception.over_under.upper(grey, sample.camera, sc.xy, a, b)
        correct += p > 0.5
    # The classifier alone: at every true crossing, with the true directions.
    alone = sum(
        perception.over_under.upper(grey, sample.camera, tc.xy, *tc.directions) > 0.5
        for tc in truth
    )
    record: dict[str, Any] = {
        "index": sample.index,
        "knot": sample.knot,
        "tier": sample.tier,
        "colours": "white-white" if set(sample.colours) == {"white"} else "red-white",
        "cables": len(sample.centrelines),
        "traced": len(lines),
        "true_crossings": len(truth),
        "seen_crossings": len(seen),
        "matched": matched,
        "over_under_correct": correct,
        "over_under_true_correct": int(alone),
        "trace_seconds": round(seconds, 3),
    }
    try:
        true_config = GroundTruthPerception().configuration(sample.centrelines, Workspace().bounds)
        seen_config = perception.configuration(sample.image, lines)
        record["graph_right"] = knotgraph.canonical_key(seen_config) == knotgraph.canonical_key(
            true_config
        )
        record["move_agrees"] = _same_move(
            knotgraph.plan_next_move(seen_config), knotgraph.plan_next_move(true_config)
        )
    except KnotGraphError as err:
        record.update(
            graph_right=False, move_agrees=False, error=f"{type(err).__name__}: {err}"[:200]
        )
    return record


def _summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    tc = sum(r["true_crossings"] for r in rows)
    sc = sum(r["seen_crossings"] for r in rows)
    m = sum(r["matched"] for r in rows)
    ok = sum(r["over_under_correct"] for r in rows)
    return {
        "images": len(rows),
        "crossing_precision": round(m / sc, 4) if sc else None,
        "crossing_recall": round(m / tc, 4) if tc else None,
        "over_under_accuracy": round(ok / m, 4) if m else None,
        "over_under_at_true_crossings": (
            round(sum(r["over_under_true_correct"] for r in rows) / tc, 4) if tc else None
        ),
        "graph_right": round(float(np.mean([r["graph_right"] for r in rows])), 4),
        "move_agrees": round(float(np.mean([r["move_agrees"] for r in rows])), 4),
        "cables_right": round(float(np.mean([r["traced"] == r["cables"] for r in rows])), 4),
        "median_trace_seconds": round(float(np.median([r["trace_seconds"] for r in rows])), 3),
    }


def evaluate_graphs(
    checkpoint: str, samples: Sequence[GraphSample], trained: Sequence[str] | None = None
) -> dict[str, Any]:
    """Score every sample and summarise overall, per tier, per colour setting, and per
    trained / unseen type (`trained`: the knot types the networks saw; by default the
    keypoint data's ``TRAIN_KNOTS``)."""
    from knotgraph_sim.learned._dataset import TRAIN_KNOTS

    seen_types = set(TRAIN_KNOTS if trained is None else trained)
    perception = GraphPerception(checkpoint)
    rows = [score_sample(perception, s) for s in samples]
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups["all"].append(r)
        groups[f"tier {r['tier']}"].append(r)
        groups[r["colours"]].append(r)
        groups["trained types" if r["knot"] in seen_types else "unseen types"].append(r)
    return {"summary": {k: _summary(v) for k, v in sorted(groups.items())}, "images": rows}
