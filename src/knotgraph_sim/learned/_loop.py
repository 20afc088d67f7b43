"""A closed loop driven by learned perception, on the simulator's Scene, Robot and Executor.

:func:`knotgraph_sim.run_episode` asks its perception for a :class:`knotgraph.Configuration`;
the learned perception predicts keypoints and a flag instead (see
:mod:`knotgraph_sim.learned._infer`), so this module has its own loop around the same scene,
robot, executor and recovery primitives. A *policy* maps the rendered image (and, for the
ground-truth policy only, the scene) to a move kind and an action; both policies run through the
same loop, so their success rates compare like for like.

The referee (failure modes A-D, success) reads the simulator's ground truth, as in
:func:`~knotgraph_sim.run_episode`; so do the recovery triggers (wedge, re-posing), which the
paper senses analytically.

A cleaner hook in ``knotgraph_sim`` would be a ``policy`` argument to ``run_episode`` (``(scene,
state) -> move``, the default wrapping ``Perception`` + planner) and a pluggable grasp refiner
in ``Executor.execute`` (today ``refine=True`` means LOKI on the ground-truth centrelines).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import knotgraph
from knotgraph import BimanualAction, KnotGraphError, NodeDeletion, PlannerState, plan_next_move
from knotgraph_sim._episode import resolve_knot
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._primitives import Executor
from knotgraph_sim._robot import Robot
from knotgraph_sim._scene import Scene

__all__ = ["LoopResult", "Step", "ground_truth_policy", "learned_policy", "run_policy_episode"]

BUDGETS = {0: 20, 1: 20, 2: 30, 3: 30}
"""Tier -> action budget (the paper's: 20 for Tier 1, 30 for Tiers 2 and 3)."""
ESCAPE_MARGIN = 0.03
REPOSE_CENTROID = 0.05
REPOSE_OUTSIDE = 0.012


@dataclass(frozen=True)
class Step:
    """What a policy decided: the move kind, its action, and how to execute it."""

    kind: str
    action: BimanualAction | None
    refine: bool = False
    """Apply the executor's (ground-truth) LOKI refinement; only the ground-truth policy does."""
    hold_top: tuple[bool, bool] = (False, False)
    idle: frozenset[str] = frozenset()
    """Arms that stay parked."""
    info: dict[str, Any] = field(default_factory=dict)


Policy = Callable[[Scene, FloatArray, PlannerState], Step]
"""``policy(scene, image, state) -> Step``; a learned policy must only look at `image`."""


def ground_truth_policy(scene: Scene, image: FloatArray, state: PlannerState) -> Step:
    """GroundTruthPerception + :func:`knotgraph.plan_next_move` + LOKI on the true centrelines."""
    del image
    config = GroundTruthPerception().observe(scene)
    move = plan_next_move(config, state=state)
    hold_top = (False, False)
    if isinstance(move, NodeDeletion) and move.action is not None:
        hold_top = (
            move.action.right.dx == 0 and move.action.right.dy == 0,
            move.action.left.dx == 0 and move.action.left.dy == 0,
        )
    return Step(move.kind, getattr(move, "action", None), refine=True, hold_top=hold_top)


def learned_policy(perception: Any) -> Policy:
    """A policy from a :class:`~knotgraph_sim.learned.LearnedPerception` (pixels only)."""

    def policy(scene: Scene, image: FloatArray, state: PlannerState) -> Step:
        del scene
        proposal = perception.propose(
            image,
            reidemeister_done=state.reidemeister_done,
            termination_point=state.termination_point,
        )
        pred = proposal.prediction
        return Step(
            proposal.kind,
            proposal.action,
            idle=proposal.idle,
            info={
                "semi_probability": round(pred.semi_probability, 3),
                "ms": round(1000 * pred.timings["total"], 1),
            },
        )

    return policy


@dataclass
class LoopResult:
    """The outcome of one episode of :func:`run_policy_episode`."""

    knot: str
    seed: int
    policy: str
    success: bool
    failure_mode: str | None
    moves: int = 0
    recoveries: int = 0
    wall_time: float = 0.0
    kinds: list[str] = field(default_factory=list)
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)


def _jitter(curves: list[FloatArray], rng: np.random.Generator) -> list[FloatArray]:
    angle = float(rng.uniform(-0.3, 0.3))
    shift = rng.uniform(-0.01, 0.01, size=2)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return [np.asarray(cv, dtype=float) @ rot.T + np.array([*shift, 0.0]) for cv in curves]


def _outside(scene: Scene, margin: float) -> bool:
    ws = scene.workspace
    return any(ws.escaped(line[:, :2], margin) for line in scene.centrelines().values())


def _needs_repose(scene: Scene) -> bool:
    lines = list(scene.centrelines().values())
    if not lines:
        return False
    pts = np.concatenate(lines)[:, :2]
    cx, cy = scene.workspace.w_c
    far = float(np.hypot(*(pts.mean(axis=0) - np.array([cx, cy])))) > REPOSE_CENTROID
    return far or _outside(scene, REPOSE_OUTSIDE)


def _referee_extractions(scene: Scene) -> bool:
    """Mark cables lying in the termination area extracted; True if one was dropped entangled
    (failure D: it still crosses itself or a cable in play, or dragged one along)."""
    ws = scene.workspace
    failed = False
    for cb in scene.cables:
        if cb.extracted:
            continue
        line = scene.centreline(cb)
        if ws.in_bounds(line[:, :2], area=ws.term_area, margin=0.01).mean() < 0.7:
            continue
        cb.extracted = True
        try:
            own = knotgraph.from_polylines([line], merge_radius=0.0)
            if knotgraph.reduce(own).crossing_count > 0:
                failed = True
        except KnotGraphError:
            failed = True
        for other in scene.cables:
            if other.extracted or other is cb:
                continue
            oline = scene.centreline(other)
            if ws.in_bounds(oline[:, :2], area=ws.term_area, margin=0.0).mean() > 0.3:
                failed = True
            if _crosses(line, oline):
                failed = True
    return failed


def _crosses(a: FloatArray, b: FloatArray) -> bool:
    """Whether two planar polylines properly cross."""
    p, r = a[:-1, None, :2], (a[1:] - a[:-1])[:, None, :2]
    q, s = b[None, :-1, :2], (b[1:] - b[:-1])[None, :, :2]
    rxs = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / rxs
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / rxs
    hit = (np.abs(rxs) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return bool(hit.any())


def run_policy_episode(
    knot: str,
    policy: Policy,
    *,
    policy_name: str = "policy",
    seed: int = 0,
    budget: int | None = None,
    colours: tuple[str, ...] = ("red", "white"),
    max_recoveries: int = 6,
) -> LoopResult:
    """Run one closed-loop episode with `policy` choosing every move from the rendered image.

    Parameters
    ----------
    knot : str
        A ``knotgraph.catalog`` knot name or a built-in scene (see ``resolve_knot``).
    policy : callable
        :func:`ground_truth_policy` or :func:`learned_policy(perception) <learned_policy>`.
    policy_name : str
        Stored in the result.
    seed : int
        Seeds the catalogue variant and the layout's random rotation and shift.
    budget : int, optional
        Largest number of planner moves (default by tier: 20 for Tier 0-1, 30 above).
    colours : tuple of str
        Per-cable colours, cycled.
    max_recoveries : int
        Stop (failure C) after this many recovery actions.

    Returns
    -------
    LoopResult
        Success means every cable reached the termination area disentangled and the policy then
        said ``done``.
    """
    t0 = time.perf_counter()
    spec = resolve_knot(knot, seed)
    rng = np.random.default_rng(seed)
    limit = budget if budget is not None else BUDGETS.get(spec.tier, 30)
    cols = [colours[k % len(colours)] for k in range(len(spec.curves))]
    result = LoopResult(spec.name, seed, policy_name, False, None)
    scene = Scene()
    try:
        scene.lay_curves(_jitter(list(spec.curves), rng), cols)
        robot = Robot(scene)
        executor = Executor(scene, robot)
        state = PlannerState(termination_point=scene.workspace.p_term)
        reposed = False
        while True:
            if _outside(scene, ESCAPE_MARGIN):
                result.failure_mode = "A"
                break
            for side in executor.wedged_arms:
                rep = executor.wedge_recovery(side)
                result.recoveries += 1
                if rep.jaw_collision:
                    result.failure_mode = "B"
            if result.failure_mode is not None:
                break
            if result.recoveries > max_recoveries:
                result.failure_mode = "C"
                result.note = "recovery limit"
                break
            if state.reidemeister_done and not reposed and _needs_repose(scene):
                rep = executor.repose()
                reposed = True
                result.recoveries += 1
                if rep.jaw_collision:
                    result.failure_mode = "B"
                    break
                continue
            image = scene.render()
            try:
                step = policy(scene, image, state)
            except KnotGraphError as err:
                result.failure_mode = "perception"
                result.note = str(err)[:200]
                break
            if step.kind == "done":
                in_play = [cb for cb in scene.cables if not cb.extracted]
                result.success = not in_play
                if in_play:
                    result.failure_mode = "early-done"
                break
            if result.moves >= limit:
                result.failure_mode = "C"
                break
            if step.action is None:
                result.failure_mode = "perception"
                result.note = f"{step.kind} without an action"
                break
            rep = executor.execute(
                step.action, refine=step.refine, hold_top=step.hold_top, idle=step.idle
            )
            result.moves += 1
            result.kinds.append(step.kind)
            reposed = False
            if step.kind == "reidemeister":
                state = state.model_copy(update={"reidemeister_done": True})
            if rep.jaw_collision:
                result.failure_mode = "B"
                break
            if _referee_extractions(scene):
                result.failure_mode = "D"
                break
    finally:
        scene.close()
    result.wall_time = round(time.perf_counter() - t0, 2)
    return result
