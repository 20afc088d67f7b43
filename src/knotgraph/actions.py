"""Each move's bimanual action, built from plain geometry.

The IRON-MAN moves (:doc:`moves`) are executed by two arms at once, each arm's action the tuple
``(x, y, theta, dx, dy, grasp)`` (:class:`~knotgraph.ArmAction`). The builders here make those
two tuples (a :class:`~knotgraph.BimanualAction`) from where the jaws close
(:class:`Grip`: a point and a jaw angle), how far to pull and the workspace bounds, so that the
planner (from a :class:`~knotgraph.Configuration`) and a perception pipeline (from pixels) make
the same action from the same geometry. Nothing here reads a configuration.

- :func:`reidemeister_action`: the right arm grasps v_r and pulls it to the right bound, the
  left arm grasps v_l and pulls it to the left bound;
- :func:`node_deletion_action`: one arm holds (no motion), the other pulls away from it; the
  arm further right is the right arm, and :attr:`NodeDeletionAction.hold_arm` says which holds;
- :func:`cable_extraction_action`: the right arm grasps v_r and pulls it to the termination
  point, the left arm soft-pins v_l (open jaws, no motion) or rests.

Every builder checks its arguments and raises :class:`~knotgraph.exceptions.InvalidActionError`
naming the argument and its value: every number finite, jaw angles in (-pi/2, pi/2], bounds
with ``xmin < xmax`` and ``ymin < ymax``, lengths at least 0.

Examples
--------
>>> from knotgraph import Bounds
>>> from knotgraph.actions import Grip, node_deletion_action
>>> hold = Grip.across((0.0, 0.0), (0.0, 1.0))  # a cable along y: jaws along x
>>> pull = Grip(0.02, 0.0, 0.0)
>>> nd = node_deletion_action(hold, pull, 0.05, bounds=Bounds(-0.1, -0.1, 0.05, 0.1))
>>> nd.hold_arm, nd.action.right.dx, nd.action.left.dx
('left', 0.02, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import StrEnum
from typing import NamedTuple

from knotgraph import _geometry
from knotgraph._model import Bounds
from knotgraph._moves import Arm, ArmAction, BimanualAction
from knotgraph.exceptions import InvalidActionError

__all__ = [
    "BOUND_MARGIN",
    "END_KEEP",
    "MIN_GRASP_SPACING",
    "PULL_DISTANCE",
    "PULL_GRASP_DISTANCE",
    "PULL_MARGIN",
    "Arm",
    "Grip",
    "MoveKind",
    "NodeDeletionAction",
    "cable_extraction_action",
    "node_deletion_action",
    "reidemeister_action",
]

#: How far (metres, along the cable) from the crossing a Node Deletion's pull grasp goes first;
#: it walks further (past further vertices) until it is :data:`MIN_GRASP_SPACING` from the hold.
PULL_GRASP_DISTANCE = 0.02
#: Smallest distance (metres) between a Node Deletion's pull grasp and its hold, both along the
#: cable and in the plane (the two jaws' spacing); also between an extraction's grasp and pin.
MIN_GRASP_SPACING = 0.015
#: How much further (metres) than the arc length from the pull grasp to the free end a Node
#: Deletion pulls, so that the free end clears the crossing.
PULL_MARGIN = 0.02
#: A grasp or pin on a cable stays this far (metres, along the cable) in from its ends.
END_KEEP = 0.006
#: Default Node Deletion pull length (metres) for callers that do not know the cable's arc
#: length (the planner itself pulls the arc length to the free end plus :data:`PULL_MARGIN`).
PULL_DISTANCE = 0.05
#: Margin (metres) kept from the workspace bounds: a Reidemeister move pulls the ends to this far
#: inside the bounds, a Node Deletion's pull is shortened to stay this far inside them.
BOUND_MARGIN = 0.01

#: Hold and pull closer than this (metres) coincide: the pull has no direction of its own.
_COINCIDENT = 1e-9


class MoveKind(StrEnum):
    """The kinds of move, equal to the moves' ``kind`` strings (``move.kind == MoveKind.DONE``).

    Examples
    --------
    >>> from knotgraph import Done
    >>> from knotgraph.actions import MoveKind
    >>> Done().kind == MoveKind.DONE, MoveKind("node_deletion")
    (True, <MoveKind.NODE_DELETION: 'node_deletion'>)
    """

    REIDEMEISTER = "reidemeister"
    NODE_DELETION = "node_deletion"
    CABLE_EXTRACTION = "cable_extraction"
    DONE = "done"


class Grip(NamedTuple):
    """Where one arm's jaws close: the point ``(x, y)`` (metres) and the jaw angle `theta`.

    `theta` (radians, in (-pi/2, pi/2]) is the direction the jaws close along, perpendicular to
    the cable there; :meth:`across` computes it from the cable's tangent.

    Examples
    --------
    >>> from knotgraph.actions import Grip
    >>> Grip.across((0.1, 0.2), (0.0, -3.0))
    Grip(x=0.1, y=0.2, theta=0.0)
    """

    x: float
    y: float
    theta: float

    @classmethod
    def across(cls, point: Sequence[float], tangent: Sequence[float]) -> Grip:
        """A grip at `point` with the jaws across a cable running along `tangent`.

        Parameters
        ----------
        point : (x, y)
            Where the jaws close, in metres.
        tangent : (dx, dy)
            The cable's direction there, any non-zero length, either sense.

        Raises
        ------
        InvalidActionError
            If a coordinate is not finite or `tangent` is zero.
        """
        x, y = _finite_pair(point, "point")
        tx, ty = _finite_pair(tangent, "tangent")
        if tx == 0.0 and ty == 0.0:
            raise InvalidActionError(
                "tangent (0.0, 0.0) has no direction: the jaw angle is undefined"
            )
        return cls(x, y, _geometry.jaw_angle((tx, ty)))


class NodeDeletionAction(NamedTuple):
    """A Node Deletion's two arm actions and which arm holds (the other pulls)."""

    action: BimanualAction
    hold_arm: Arm

    @property
    def pull_arm(self) -> Arm:
        """The arm that pulls: the other one."""
        return "left" if self.hold_arm == "right" else "right"


def reidemeister_action(right: Grip, left: Grip, bounds: Bounds) -> BimanualAction:
    """Grasp v_r and v_l and pull them apart, to ``BOUND_MARGIN`` inside the x bounds.

    The right arm grasps at `right` and moves along x to ``bounds.xmax - BOUND_MARGIN``; the
    left arm grasps at `left` and moves to ``bounds.xmin + BOUND_MARGIN``; neither moves in y.

    Parameters
    ----------
    right, left : Grip
        The grasps on v_r and on v_l.
    bounds : Bounds
        The workspace bounds.

    Returns
    -------
    BimanualAction
        Both arms grasping (``grasp=True``).

    Raises
    ------
    InvalidActionError
        If a number is not finite, a jaw angle is outside (-pi/2, pi/2] or the bounds are empty
        or inverted.

    Examples
    --------
    >>> from knotgraph import Bounds
    >>> from knotgraph.actions import Grip, reidemeister_action
    >>> a = reidemeister_action(Grip(0.1, 0.0, 0.0), Grip(-0.1, 0.0, 0.0), Bounds(-1, -1, 1, 1))
    >>> a.right.dx, a.left.dx
    (0.89, -0.89)
    """
    r = _grip(right, "right")
    lft = _grip(left, "left")
    b = _bounds(bounds, "bounds")
    return BimanualAction(
        right=ArmAction(r.x, r.y, r.theta, b.xmax - BOUND_MARGIN - r.x, 0.0, True),
        left=ArmAction(lft.x, lft.y, lft.theta, b.xmin + BOUND_MARGIN - lft.x, 0.0, True),
    )


def node_deletion_action(
    hold: Grip,
    pull: Grip,
    length: float,
    *,
    bounds: Bounds | None = None,
    fallback: Sequence[float] | None = None,
) -> NodeDeletionAction:
    """Hold at `hold` and pull from `pull` straight away from the hold by `length`.

    The hold arm does not move. The pull arm moves by `length` in the direction from the hold
    point to the pull point; with `bounds`, each axis of that motion is shortened (never
    reversed, see Notes) so that the pull stays ``BOUND_MARGIN`` inside the bounds. Arms go by
    side: the action further right (larger x; the pull on a tie) is the right arm's.

    Parameters
    ----------
    hold : Grip
        Where the hold closes: at the crossing, across the top pass.
    pull : Grip
        Where the pull grasp closes: on the target cable, away from its free end.
    length : float
        How far to pull (metres, at least 0).
    bounds : Bounds, optional
        The workspace bounds; without them the motion is not shortened.
    fallback : (dx, dy), optional
        The pull's direction where `hold` and `pull` coincide (closer than 1e-9 m), any
        non-zero length; the planner passes the cable's tangent there, pointing away from the
        free end.

    Returns
    -------
    NodeDeletionAction
        ``action`` (both arms grasping) and ``hold_arm``, the arm whose action has no motion.

    Raises
    ------
    InvalidActionError
        If a number is not finite, a jaw angle is outside (-pi/2, pi/2], `length` is negative,
        the bounds are empty or inverted, or `hold` and `pull` coincide and no usable
        `fallback` is given.

    Notes
    -----
    Shortening per axis keeps each component's sign, so the pull never moves towards the hold,
    and a pull that starts inside the shrunken bounds ends inside them; one that starts outside
    moves no further out on that axis. (This is the paper's Node Deletion [1]_, where the pull
    moves along ``p_pull - p_hold``, with the length set by the planner rather than by that
    difference.)

    References
    ----------
    .. [1] V. Viswanath et al., "Disentangling Dense Multi-Cable Knots", IROS 2021,
       §IV-C (Motion Primitives: Node Deletion moves).

    Examples
    --------
    >>> from knotgraph.actions import Grip, node_deletion_action
    >>> nd = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(-0.03, 0.0, 0.0), 0.05)
    >>> nd.hold_arm, nd.action.left
    ('right', ArmAction(x=-0.03, y=0.0, theta=0.0, dx=-0.05, dy=0.0, grasp=True))
    """
    h = _grip(hold, "hold")
    p = _grip(pull, "pull")
    length = _check_length(length)
    b = None if bounds is None else _bounds(bounds, "bounds")
    away = (p.x - h.x, p.y - h.y)
    if math.hypot(*away) < _COINCIDENT:
        if fallback is None:
            raise InvalidActionError(
                f"hold ({h.x!r}, {h.y!r}) and pull ({p.x!r}, {p.y!r}) coincide (closer than "
                f"{_COINCIDENT:g} m): the pull has no direction; pass fallback=(dx, dy)"
            )
        away = _finite_pair(fallback, "fallback")
        if math.hypot(*away) == 0.0:
            raise InvalidActionError("fallback (0.0, 0.0) has no direction")
    norm = math.hypot(*away)
    dx, dy = length * away[0] / norm, length * away[1] / norm
    if b is not None:
        dx = _geometry.clip_motion(p.x, dx, b.xmin + BOUND_MARGIN, b.xmax - BOUND_MARGIN)
        dy = _geometry.clip_motion(p.y, dy, b.ymin + BOUND_MARGIN, b.ymax - BOUND_MARGIN)
    hold_action = ArmAction(h.x, h.y, h.theta, 0.0, 0.0, True)
    pull_action = ArmAction(p.x, p.y, p.theta, dx, dy, True)
    if pull_action.x >= hold_action.x:
        return NodeDeletionAction(BimanualAction(right=pull_action, left=hold_action), "left")
    return NodeDeletionAction(BimanualAction(right=hold_action, left=pull_action), "right")


def cable_extraction_action(
    grasp: Grip,
    termination: Sequence[float],
    pin: Grip | None = None,
    *,
    rest: Sequence[float] | None = None,
) -> BimanualAction:
    """Grasp at `grasp` and pull to `termination`; soft-pin at `pin` or rest at `rest`.

    The right arm grasps v_r and moves to the termination point. The left arm either soft-pins
    (open jaws pressing down, ``grasp=False``, no motion) at `pin`, or, with no pin (one cable
    left: nothing else to hold back), stands at `rest` with open jaws, jaw angle 0 and no
    motion; an executor may leave it parked.

    Parameters
    ----------
    grasp : Grip
        The grasp on v_r.
    termination : (x, y)
        Where the cable is pulled to (metres).
    pin : Grip, optional
        The soft pin on v_l.
    rest : (x, y), optional
        The left arm's rest point; required without `pin`, refused with it.

    Returns
    -------
    BimanualAction

    Raises
    ------
    InvalidActionError
        If a number is not finite, a jaw angle is outside (-pi/2, pi/2], or not exactly one of
        `pin` and `rest` is given.

    Examples
    --------
    >>> from knotgraph.actions import Grip, cable_extraction_action
    >>> a = cable_extraction_action(Grip(0.1, 0.0, 0.0), (0.5, 0.0), rest=(-0.3, 0.0))
    >>> a.right.dx, a.left
    (0.4, ArmAction(x=-0.3, y=0.0, theta=0.0, dx=0.0, dy=0.0, grasp=False))
    """
    g = _grip(grasp, "grasp")
    tx, ty = _finite_pair(termination, "termination")
    grasp_action = ArmAction(g.x, g.y, g.theta, tx - g.x, ty - g.y, True)
    if pin is None:
        if rest is None:
            raise InvalidActionError(
                "cable extraction without a pin needs rest=(x, y): the left arm's rest point"
            )
        rx, ry = _finite_pair(rest, "rest")
        return BimanualAction(right=grasp_action, left=ArmAction(rx, ry, 0.0, 0.0, 0.0, False))
    if rest is not None:
        raise InvalidActionError(
            f"cable extraction got both pin {tuple(pin)} and rest {tuple(rest)}: the left arm "
            "either soft-pins or rests"
        )
    p = _grip(pin, "pin")
    return BimanualAction(right=grasp_action, left=ArmAction(p.x, p.y, p.theta, 0.0, 0.0, False))


# -- argument checks --------------------------------------------------------------------------


def _finite_pair(value: Sequence[float], name: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidActionError(
            f"{name} must be a pair of numbers (x, y), got {value!r}"
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidActionError(f"{name} ({x!r}, {y!r}) has a non-finite coordinate")
    return x, y


def _grip(value: Grip, name: str) -> Grip:
    try:
        x, y, theta = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidActionError(
            f"{name} must be a Grip (x, y, theta) of numbers, got {value!r}"
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidActionError(f"{name} at ({x!r}, {y!r}) has a non-finite coordinate")
    if not -math.pi / 2 < theta <= math.pi / 2:  # also refuses NaN
        raise InvalidActionError(
            f"{name}.theta = {theta!r} is outside (-pi/2, pi/2]: jaws are the same after a half "
            "turn, so state the angle in that range (Grip.across does)"
        )
    return Grip(x, y, theta)


def _bounds(value: Bounds, name: str) -> Bounds:
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidActionError(
            f"{name} must be Bounds (xmin, ymin, xmax, ymax) of numbers, got {value!r}"
        ) from None
    b = Bounds(xmin, ymin, xmax, ymax)
    if not all(math.isfinite(v) for v in b):
        raise InvalidActionError(f"{name} {tuple(b)} has a non-finite coordinate")
    if not (xmin < xmax and ymin < ymax):
        raise InvalidActionError(
            f"{name} {tuple(b)} are empty or inverted: need xmin < xmax and ymin < ymax"
        )
    return b


def _check_length(length: float) -> float:
    try:
        value = float(length)
    except (TypeError, ValueError):
        value = math.nan
    if isinstance(length, bool) or not (math.isfinite(value) and value >= 0):
        raise InvalidActionError(f"length must be a finite number >= 0 (metres), got {length!r}")
    return value
