"""Fitting planned moves to the simulated robot: which cable each arm is meant for, and Node
Deletion geometry (grasp spacing, pull length) scaled to what the cable needs.

The planner's Node Deletion grasps the pull segment at most
:data:`knotgraph._planner.PULL_GRASP_DISTANCE` from the crossing (half the segment when shorter)
and pulls :data:`knotgraph._planner.PULL_DISTANCE` (5 cm). In dense knots the pull segment is
often a few millimetres long, so both jaws would close on the same spot (a jaw collision), and a
5 cm pull draws the free end back through the crossing only when it lies within 5 cm of it. The
adapter keeps the planner's targets and pull direction rule (away from the hold point) and
changes only distances: the pull grasp moves along the same cable to at least
:data:`MIN_GRASP_SPACING` from the hold, and the pull becomes as long as the cable between the
crossing and its free end, plus :data:`PULL_MARGIN` (between ``PULL_DISTANCE`` and
:data:`MAX_PULL`), clipped to the workspace. Where the cable ends too close past the crossing
for a second jaw (the target pass is the cable's last), the grasp goes on the free end's side
instead and pulls the short tail out through the crossing.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from knotgraph import (
    ArmAction,
    BimanualAction,
    CableExtraction,
    Configuration,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._planner import PULL_DISTANCE, PULL_GRASP_DISTANCE
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Workspace

__all__ = [
    "MAX_PULL",
    "MIN_GRASP_SPACING",
    "PULL_MARGIN",
    "adapt_extraction",
    "adapt_node_deletion",
    "arm_cables",
    "cable_arc",
]

MIN_GRASP_SPACING = 0.015
"""Smallest distance (m) between the hold and the pull grasp of a Node Deletion."""
PULL_MARGIN = 0.02
"""How much further (m) than the free end's distance from the crossing a Node Deletion pulls."""
MAX_PULL = 0.11
"""Longest Node Deletion pull (m)."""
END_KEEP = 0.006
"""A pull grasp stays this far (m) in from the cable's far end."""
BOUND_KEEP = 0.005
"""A pull's goal stays this far (m) inside the workspace bounds."""


def cable_arc(config: Configuration, cable: str) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The cable's full polyline from its segment polylines, with arc lengths.

    Returns
    -------
    points : (M, 2) array
    arc : (M,) array
        Arc length at each point.
    at_pass : (P,) array
        Arc length of each pass of the cable (the vertex between segments k and k + 1).
    """
    geometry = config.geometry
    assert geometry is not None and geometry.edges is not None
    position = config.cable_position(cable)
    pieces: list[FloatArray] = []
    at_pass: list[float] = []
    total = 0.0
    for k, line in enumerate(geometry.edges[position]):
        assert line is not None
        pts = np.asarray(line, dtype=float)
        if pieces:
            pts = pts[1:]
            prev = pieces[-1][-1]
            steps = np.linalg.norm(np.diff(np.vstack([prev[None], pts]), axis=0), axis=1)
        else:
            steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if k > 0:
            at_pass.append(total)
        total += float(steps.sum())
        pieces.append(pts)
    points = np.concatenate(pieces)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return points, arc, np.asarray(at_pass, dtype=float)


def _point_at(points: FloatArray, arc: FloatArray, s: float) -> FloatArray:
    return np.array([np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])])


def _jaw_angle(direction: FloatArray) -> float:
    theta = math.atan2(float(direction[1]), float(direction[0])) + math.pi / 2
    while theta > math.pi / 2:
        theta -= math.pi
    while theta <= -math.pi / 2:
        theta += math.pi
    return theta


def _spaced_grasp(
    points: FloatArray, arc: FloatArray, centre: FloatArray, s_cross: float, sign: float
) -> float:
    """Arc position of a pull grasp walking from the crossing in direction `sign`: at least
    ``PULL_GRASP_DISTANCE`` along the cable and :data:`MIN_GRASP_SPACING` (in the plane) from
    `centre`, or as far as the cable goes (``END_KEEP`` in from its end)."""
    lo, hi = END_KEEP, float(arc[-1]) - END_KEEP
    s_grasp = min(hi, max(lo, s_cross + sign * PULL_GRASP_DISTANCE))
    step = 0.002
    while (
        float(np.linalg.norm(_point_at(points, arc, s_grasp) - centre)) < MIN_GRASP_SPACING
        and lo < s_grasp < hi
    ):
        s_grasp = min(hi, max(lo, s_grasp + sign * step))
    return s_grasp


def adapt_node_deletion(
    config: Configuration, move: NodeDeletion, workspace: Workspace
) -> BimanualAction:
    """The Node Deletion's action with the pull grasp spaced from the hold and a long-enough pull.

    Parameters
    ----------
    config : Configuration
        The configuration the move was planned on (with edge polylines).
    move : NodeDeletion
        The planned move (its action must be set).
    workspace : Workspace
        Bounds the pull goal is kept inside.

    Returns
    -------
    BimanualAction
        The hold (zero motion, at the crossing as planned) and the pull, on the arms the
        planner's rule gives (the action further right goes to the right arm).
    """
    assert move.action is not None and config.geometry is not None
    planned = move.action
    hold_is_right = planned.right.dx == 0 and planned.right.dy == 0
    hold = planned.right if hold_is_right else planned.left
    points, arc, at_pass = cable_arc(config, move.cable)
    s_cross = float(at_pass[move.target.index])
    length = float(arc[-1])
    centre = np.array([hold.x, hold.y])
    # Walk away from the free end: towards end 0 when the free end is end 1, and vice versa.
    sign = -1.0 if move.end.end == 1 else 1.0
    free = length - s_cross if move.end.end == 1 else s_cross
    s_grasp = _spaced_grasp(points, arc, centre, s_cross, sign)
    grasp = _point_at(points, arc, s_grasp)
    if float(np.linalg.norm(grasp - centre)) < MIN_GRASP_SPACING:
        # The cable ends just past the crossing: too little of it there for a second jaw.
        # Grasp it on the free end's side instead and pull that way: the short tail slides
        # out through the crossing (only this pass goes; the loop re-plans from there).
        tail = s_cross if move.end.end == 1 else length - s_cross
        sign = -sign
        free = tail
        s_grasp = _spaced_grasp(points, arc, centre, s_cross, sign)
        grasp = _point_at(points, arc, s_grasp)
    lo, hi = END_KEEP, length - END_KEEP
    ahead = _point_at(points, arc, min(hi, max(lo, s_grasp + sign * 0.003)))
    tangent = ahead - grasp
    away = grasp - centre
    norm = float(np.linalg.norm(away))
    if norm < 1e-4:
        away, norm = tangent, float(np.linalg.norm(tangent)) or 1.0
    unit = away / norm
    distance = min(MAX_PULL, max(PULL_DISTANCE, free + PULL_MARGIN))
    goal = grasp + distance * unit
    b = workspace.bounds
    goal = np.array(
        [
            min(b.xmax - BOUND_KEEP, max(b.xmin + BOUND_KEEP, float(goal[0]))),
            min(b.ymax - BOUND_KEEP, max(b.ymin + BOUND_KEEP, float(goal[1]))),
        ]
    )
    pull = ArmAction(
        float(grasp[0]),
        float(grasp[1]),
        _jaw_angle(tangent),
        float(goal[0] - grasp[0]),
        float(goal[1] - grasp[1]),
        True,
    )
    if pull.x >= hold.x:
        return BimanualAction(right=pull, left=hold)
    return BimanualAction(right=hold, left=pull)


def adapt_extraction(
    config: Configuration, move: CableExtraction
) -> tuple[BimanualAction, frozenset[str]]:
    """The Cable Extraction's action with the soft pin clear of the grasp, and the idle arms.

    With one cable left the planner pins that cable's own other end: pinning the cable being
    dragged holds nothing else back, and where its two ends lie close together (a cable lying
    in a U) the two jaws would collide, so the pinning arm stays parked. A pin on another
    cable closer than :data:`MIN_GRASP_SPACING` to the grasp moves inward along that cable
    until it is that far away (or halfway along it).

    Returns
    -------
    (BimanualAction, frozenset of str)
        The action and the arms (``"left"``) to leave parked.
    """
    assert move.action is not None
    action = move.action
    grasp, pin = action.right, action.left
    if move.pin_end is None or move.pin_end.cable == move.cable:
        return action, frozenset({"left"})
    if math.dist((grasp.x, grasp.y), (pin.x, pin.y)) >= MIN_GRASP_SPACING:
        return action, frozenset()
    points, arc, _ = cable_arc(config, move.pin_end.cable)
    length = float(arc[-1])
    sign = 1.0 if move.pin_end.end == 0 else -1.0
    s_pin = END_KEEP if move.pin_end.end == 0 else length - END_KEEP
    where = np.array([grasp.x, grasp.y])
    point = _point_at(points, arc, s_pin)
    while (
        float(np.linalg.norm(point - where)) < MIN_GRASP_SPACING
        and abs(s_pin - (0.0 if sign > 0 else length)) < length / 2
    ):
        s_pin += sign * 0.002
        point = _point_at(points, arc, s_pin)
    tangent = _point_at(points, arc, s_pin + 0.002) - _point_at(points, arc, s_pin - 0.002)
    moved = pin._replace(x=float(point[0]), y=float(point[1]), theta=_jaw_angle(tangent))
    return action._replace(left=moved), frozenset()


def arm_cables(move: Any, action: BimanualAction) -> tuple[str | None, str | None]:
    """Per arm (right, left): the cable the move means that arm to grasp or pin."""
    if isinstance(move, Reidemeister):
        return (move.right.cable, move.left.cable)
    if isinstance(move, CableExtraction):
        return (move.cable, move.pin_end.cable if move.pin_end is not None else None)
    if isinstance(move, NodeDeletion):
        right_holds = action.right.dx == 0 and action.right.dy == 0
        if right_holds:
            return (move.hold.cable, move.cable)
        return (move.cable, move.hold.cable)
    return (None, None)
