"""Fitting planned moves to the simulated robot: which cable each arm is meant for, and which
arm stays parked.

The planner's action tuples are executed as planned (Node Deletion grasp spacing and pull length,
the extraction's pin spacing are the planner's: see :mod:`knotgraph._planner`). What is
specific to the simulator is only this: the executor's grasp refinement and closing jaws keep to
the cable the move names for each arm (at a crossing the nearest centreline is often the other
cable's), and an extraction without a pin (``pin_end is None``, one cable left) leaves the left
arm parked instead of sending it to the planner's rest point.
"""

from __future__ import annotations

from typing import Any

from knotgraph import CableExtraction, NodeDeletion, Reidemeister

__all__ = ["arm_cables", "idle_arms"]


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
