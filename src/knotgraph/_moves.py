"""Typed, immutable robot moves of the IRON-MAN method and their bilateral action tuples.

Every move names its graph targets (cable, endpoints, crossing, passes, segments) relative to the
configuration it was planned on and, when that configuration has geometry, the action of each
arm as the tuple ``(x, y, theta, dx, dy, grasp)``: go to (x, y) with jaw angle theta (radians,
perpendicular to the cable there), close the jaws if `grasp`, move by (dx, dy), release.
"""

from __future__ import annotations

from typing import Annotated, Literal, NamedTuple

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from knotgraph._model import PassRef

__all__ = [
    "ArmAction",
    "BimanualAction",
    "CableExtraction",
    "Done",
    "EndRef",
    "Move",
    "NodeDeletion",
    "Reidemeister",
    "move_from_json",
]


class EndRef(NamedTuple):
    """A cable endpoint: the cable's name and which end (0 or 1)."""

    cable: str
    end: int


class ArmAction(NamedTuple):
    """One arm's action: go to (x, y) with jaw angle `theta`, close if `grasp`, move by (dx, dy).

    ``grasp=False`` with a non-zero motion is a soft pin: jaws open, pressing down.
    """

    x: float
    y: float
    theta: float
    dx: float
    dy: float
    grasp: bool


class BimanualAction(NamedTuple):
    """The two arms' actions, executed at the same time."""

    right: ArmAction
    left: ArmAction


_FROZEN = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Reidemeister(BaseModel):
    """Grasp `right` (v_r) and `left` (v_l) and pull them to the workspace's right and left bounds.

    Graph effect: R1 / R2 reduction (tension removes slack); the two endpoints then lie at the
    bounds.
    """

    model_config = _FROZEN
    kind: Literal["reidemeister"] = "reidemeister"
    right: EndRef
    left: EndRef
    action: BimanualAction | None = None

    def __repr__(self) -> str:
        """One line; ``str()`` and ``model_dump()`` give the action's numbers."""
        return f"<Reidemeister: right {_end(self.right)}, left {_end(self.left)}{_act(self)}>"


class NodeDeletion(BaseModel):
    """Draw cable `cable`'s free end `end` back through `crossing`, undoing pass `target`.

    The right arm grasps the pull segment (the cable's segment leaving `crossing` away from
    `end`) and pulls away from the hold point; the left arm holds the top pass `hold` there.
    Graph effect: every pass of the cable from `end` up to and including `target` goes.
    """

    model_config = _FROZEN
    kind: Literal["node_deletion"] = "node_deletion"
    cable: str
    end: EndRef
    crossing: str
    target: PassRef
    hold: PassRef
    pull_segment: int
    action: BimanualAction | None = None

    def __repr__(self) -> str:
        """One line; ``str()`` and ``model_dump()`` give the action's numbers."""
        return (
            f"<NodeDeletion: {_end(self.end)} back through {self.crossing!r}, undoing "
            f"{_ref(self.target)}, holding {_ref(self.hold)}{_act(self)}>"
        )


class CableExtraction(BaseModel):
    """Grasp `grasp_end` (v_r), soft-pin `pin_end` (v_l), pull the cable to the termination point.

    Graph effect: the cable leaves the scene.
    """

    model_config = _FROZEN
    kind: Literal["cable_extraction"] = "cable_extraction"
    cable: str
    grasp_end: EndRef
    pin_end: EndRef | None = None
    action: BimanualAction | None = None

    def __repr__(self) -> str:
        """One line; ``str()`` and ``model_dump()`` give the action's numbers."""
        pin = "" if self.pin_end is None else f", pin {_end(self.pin_end)}"
        return f"<CableExtraction: {self.cable!r}, grasp {_end(self.grasp_end)}{pin}{_act(self)}>"


class Done(BaseModel):
    """Nothing left to do: no cable is left in the workspace."""

    model_config = _FROZEN
    kind: Literal["done"] = "done"

    def __repr__(self) -> str:
        return "<Done>"


def _end(end: EndRef) -> str:
    return f"{end.cable!r} end {end.end}"


def _ref(ref: PassRef) -> str:
    return f"{ref.cable!r}[{ref.index}]"


def _act(move: Reidemeister | NodeDeletion | CableExtraction) -> str:
    return "" if move.action is None else ", with arm actions"


Move = Annotated[Reidemeister | NodeDeletion | CableExtraction | Done, Field(discriminator="kind")]
"""Any planned move; the ``kind`` field tells which."""

_MOVE_ADAPTER: TypeAdapter[Reidemeister | NodeDeletion | CableExtraction | Done] = TypeAdapter(Move)


def move_from_json(text: str | bytes) -> Reidemeister | NodeDeletion | CableExtraction | Done:
    """Read a move back from its JSON form (``move.model_dump_json()``).

    Examples
    --------
    >>> from knotgraph import Done, move_from_json
    >>> move_from_json(Done().model_dump_json())
    <Done>
    """
    return _MOVE_ADAPTER.validate_json(text)
