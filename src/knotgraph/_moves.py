"""Typed, immutable robot moves of the IRON-MAN method and their bilateral action tuples.

Every move names its graph targets (cable, endpoints, crossing, passes, segments) relative to the
configuration it was planned on and, when that configuration has geometry, the action of each
arm as the tuple ``(x, y, theta, dx, dy, grasp)``: go to (x, y) with jaw angle theta (radians,
perpendicular to the cable there), close the jaws if `grasp`, move by (dx, dy), release.
"""

from __future__ import annotations

from typing import Annotated, Literal, NamedTuple

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, model_validator

from knotgraph._model import PassRef

__all__ = [
    "Arm",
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


Arm = Literal["right", "left"]
"""One of the robot's two arms."""


class EndRef(NamedTuple):
    """A cable endpoint: the cable's name and which end (0 or 1).

    The one type of an endpoint: a move's reference to it and, as
    :data:`knotgraph.EndpointNode`, a vertex of the graph view.
    """

    cable: str
    end: Literal[0, 1]

    def other(self) -> EndRef:
        """The cable's other end."""
        return EndRef(self.cable, 1 if self.end == 0 else 0)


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

    One arm holds the top pass `hold` at `crossing` (jaws across it, no motion); the other
    grasps the pull segment (`pull_segment`: the cable's segment leaving `crossing` away from
    `end`) and pulls straight away from the hold point. Arms go by side: whichever of the two
    grasps lies further right (larger x; the pull on a tie) is the right arm's, and `hold_arm`
    states which arm holds. (The paper [1]_ fixes the roles, the right arm holding and the left
    pulling; choosing by side keeps the arms from crossing.) `hold_arm` is ``None`` exactly when
    `action` is (no geometry), or in JSON written before the field existed.
    Graph effect: every pass of the cable from `end` up to and including `target` goes.

    References
    ----------
    .. [1] V. Viswanath et al., "Disentangling Dense Multi-Cable Knots", IROS 2021,
       §IV-C (Motion Primitives: Node Deletion moves).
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
    hold_arm: Arm | None = None

    @model_validator(mode="after")
    def _hold_arm_holds(self) -> NodeDeletion:
        """The arm named as holding must not move."""
        if self.hold_arm is not None and self.action is not None:
            held = getattr(self.action, self.hold_arm)
            if held.dx != 0.0 or held.dy != 0.0:
                raise ValueError(
                    f"hold_arm is {self.hold_arm!r}, but that arm's action moves by "
                    f"({held.dx!r}, {held.dy!r}): the holding arm stays still"
                )
        return self

    def __repr__(self) -> str:
        """One line; ``str()`` and ``model_dump()`` give the action's numbers."""
        holds = "" if self.hold_arm is None else f" ({self.hold_arm} arm holds)"
        return (
            f"<NodeDeletion: {_end(self.end)} back through {self.crossing!r}, undoing "
            f"{_ref(self.target)}, holding {_ref(self.hold)}{_act(self)}{holds}>"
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
