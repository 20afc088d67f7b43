"""TEMPORARY stand-in for ``knotgraph.actions`` (``MoveKind``, ``Arm``) and
``NodeDeletion.hold_arm`` until that branch is merged; removed then."""

from __future__ import annotations

import enum
from typing import Any, Literal

Arm = Literal["right", "left"]


class MoveKind(enum.StrEnum):
    """The kinds of move."""

    REIDEMEISTER = "reidemeister"
    NODE_DELETION = "node_deletion"
    CABLE_EXTRACTION = "cable_extraction"
    DONE = "done"


def hold_arm_of(move: Any) -> Arm | None:
    """TEMPORARY: the planner's holding arm (its zero-motion grasp) until the move states it."""
    action = getattr(move, "action", None)
    if getattr(move, "kind", None) != "node_deletion" or action is None:
        return None
    return "right" if action.right.dx == 0 and action.right.dy == 0 else "left"
