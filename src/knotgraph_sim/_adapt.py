"""Fitting planned moves to the simulated robot: which cable each arm is meant for, and which
arm stays parked.

The planner's action tuples are executed as planned (Node Deletion grasp spacing and pull length,
the extraction's pin spacing are the planner's: see :mod:`knotgraph._planner`). What is
specific to the simulator is only this: the executor's grasp refinement and closing jaws keep to
the cable the move names for each arm (at a crossing the nearest centreline is often the other
cable's), and an extraction without a pin (``pin_end is None``, one cable left) leaves the left
arm parked instead of sending it to the planner's rest point.

Two of the paper's primitives are options of :class:`~knotgraph_sim.Episode` built here (the
defaults keep the planner's): ``node_deletion="loosen"`` (:func:`loosened`, the paper's short
loosening pull instead of pulling the free end through) and ``lone_cable="soft-pin"``
(:func:`soft_pinned`, the last cable's other end soft-pinned while it is dragged out).
"""

from __future__ import annotations

import math
from typing import Any

from knotgraph import (
    BimanualAction,
    Bounds,
    CableExtraction,
    Configuration,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._planner import _extraction_action
from knotgraph.actions import Arm, Grip, node_deletion_action

__all__ = [
    "LONE_CABLES",
    "NODE_DELETIONS",
    "arm_cables",
    "idle_arms",
    "loosened",
    "soft_pinned",
]

SIDES = ("right", "left")


def idle_arms(move: Any) -> frozenset[str]:
    """The arms (``"right"``, ``"left"``) that stay parked for `move`.

    Parameters
    ----------
    move : Reidemeister, NodeDeletion or CableExtraction
        The planned move.

    Returns
    -------
    frozenset of str
        ``{"left"}`` for a Cable Extraction without a pin, else empty.
    """
    if isinstance(move, CableExtraction) and move.pin_end is None:
        return frozenset({"left"})
    return frozenset()


def arm_cables(move: Any, hold_arm: str | None = None) -> tuple[str | None, str | None]:
    """Per arm (right, left): the cable the move means that arm to grasp or pin.

    Parameters
    ----------
    move : Reidemeister, NodeDeletion or CableExtraction
        The planned move.
    hold_arm : {"right", "left"} or None
        For a Node Deletion, the arm that holds the top pass (the move's ``hold_arm``); the
        other pulls the move's cable.

    Returns
    -------
    (str or None, str or None)
        The right and left arms' cables; ``None`` where the arm has no cable to keep to.
    """
    if isinstance(move, Reidemeister):
        return (move.right.cable, move.left.cable)
    if isinstance(move, CableExtraction):
        return (move.cable, move.pin_end.cable if move.pin_end is not None else None)
    if isinstance(move, NodeDeletion):
        if hold_arm == "right":
            return (move.hold.cable, move.cable)
        if hold_arm == "left":
            return (move.cable, move.hold.cable)
    return (None, None)


NODE_DELETIONS = ("pull-through", "loosen")
"""The Node Deletion primitives an :class:`~knotgraph_sim.Episode` offers (``node_deletion``)."""
LONE_CABLES = ("park", "soft-pin")
"""What the left arm does in a Cable Extraction of the last cable (``lone_cable``)."""


def loosened(action: BimanualAction, hold_arm: Arm, bounds: Bounds | None) -> BimanualAction:
    """The paper's Node Deletion: hold at p_hold, pull by ``p_pull - p_hold``.

    The planner's Node Deletion pulls the free end through the crossing (the arc length to the
    free end plus a margin); the paper's [1]_ is a short loosening pull, as long as the hold and
    pull grasps are apart, in the same direction (from the hold to the pull grasp). Built by
    :func:`knotgraph.actions.node_deletion_action` from the planned grasps, shortened to stay
    inside `bounds` as the planner's pull is; where the two grasps coincide the planned pull's
    direction is kept.

    Parameters
    ----------
    action : BimanualAction
        The planned Node Deletion (both arms grasping, the `hold_arm`'s without motion).
    hold_arm : {"right", "left"}
        The arm that holds.
    bounds : Bounds or None
        The workspace bounds the planner kept the pull inside, if any.

    Returns
    -------
    BimanualAction
        The same grasps; the pull arm's motion ``p_pull - p_hold`` (shortened to the bounds).

    References
    ----------
    .. [1] V. Viswanath et al., "Disentangling Dense Multi-Cable Knots", IROS 2021,
       §IV-C (Node Deletion and Cable Extraction moves).

    Examples
    --------
    >>> from knotgraph import ArmAction, BimanualAction
    >>> hold = ArmAction(0.02, 0.0, 0.0, 0.0, 0.0, True)
    >>> pull = ArmAction(-0.01, 0.0, 0.0, -0.09, 0.0, True)
    >>> loosened(BimanualAction(hold, pull), "right", None).left.dx
    -0.03
    """
    hold, pull = getattr(action, hold_arm), action[1 - SIDES.index(hold_arm)]
    fallback = (pull.dx, pull.dy) if (pull.dx, pull.dy) != (0.0, 0.0) else None
    nd = node_deletion_action(
        Grip(hold.x, hold.y, hold.theta),
        Grip(pull.x, pull.y, pull.theta),
        math.hypot(pull.x - hold.x, pull.y - hold.y),
        bounds=bounds,
        fallback=fallback,
    )
    return nd.action


def soft_pinned(move: CableExtraction, config: Configuration) -> BimanualAction | None:
    """The paper's extraction of the last cable: soft-pin its other end while dragging.

    With one cable left the planner leaves the left arm parked (``pin_end is None``); the
    paper [1]_ soft-pins v_l, which is then the same cable's other end, so that the slack slips
    through the open jaws while the right arm drags the cable to the termination point. The
    pin goes where the planner puts any extraction's pin (on that end, or inward along the
    cable until it is ``MIN_GRASP_SPACING`` from the grasp).

    Returns
    -------
    BimanualAction or None
        The planned drag with the left arm's soft pin; ``None`` where the move has a pin
        already, no action, or `config` no geometry.
    """
    if move.pin_end is not None or move.action is None:
        return None
    right = move.action.right
    pin = move.grasp_end.other()
    termination = (right.x + right.dx, right.y + right.dy)
    pinned = _extraction_action(config, move.grasp_end, pin, termination)
    return None if pinned is None else BimanualAction(right, pinned.left)
