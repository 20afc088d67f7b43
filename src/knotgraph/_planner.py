"""The IRON-MAN planner (and the HULK baseline): the next bilateral move for a configuration.

IRON-MAN (DESIGN §4): one Reidemeister move first; then, until no cable is left, a Cable
Extraction when the cable of the rightmost endpoint v_r is semi-disentangled, else a Node
Deletion at the first non-trivial pass met walking that cable in from v_r (never a top pass).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

from pydantic import BaseModel, ConfigDict

from knotgraph._model import Configuration, PassRef, Point
from knotgraph._moves import (
    ArmAction,
    BimanualAction,
    CableExtraction,
    Done,
    EndRef,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._reduce import classify

__all__ = [
    "Planner",
    "PlannerState",
    "leftmost_endpoint",
    "plan_next_move",
    "plan_next_move_hulk",
    "rightmost_endpoint",
]

AnyMove = Reidemeister | NodeDeletion | CableExtraction | Done

#: How far (metres) along the pull segment the pulling arm grasps, at most.
PULL_GRASP_DISTANCE = 0.02
#: How far (metres) a Node Deletion pulls, away from the hold point.
PULL_DISTANCE = 0.05
#: Margin (metres) kept from the workspace bounds when a Reidemeister move pulls the ends apart.
BOUND_MARGIN = 0.01


class PlannerState(BaseModel):
    """What a closed loop carries between planning calls (immutable).

    Parameters
    ----------
    reidemeister_done : bool
        Whether the opening Reidemeister move has been made.
    moves : int
        Moves made so far (``Done`` not counted).
    node_deletions, extractions : int
        Counts of those moves.
    termination_point : (x, y) or None
        Where Cable Extraction pulls a cable to; by default 5 cm right of the workspace bounds,
        level with their centre.

    Examples
    --------
    >>> from knotgraph import PlannerState, Done
    >>> PlannerState().advance(Done()).moves
    0
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    reidemeister_done: bool = False
    moves: int = 0
    node_deletions: int = 0
    extractions: int = 0
    termination_point: Point | None = None

    def advance(self, move: AnyMove) -> PlannerState:
        """The state after `move` has been made."""
        if isinstance(move, Done):
            return self
        return self.model_copy(
            update={
                "reidemeister_done": self.reidemeister_done or isinstance(move, Reidemeister),
                "moves": self.moves + 1,
                "node_deletions": self.node_deletions + isinstance(move, NodeDeletion),
                "extractions": self.extractions + isinstance(move, CableExtraction),
            }
        )


Planner = Callable[..., AnyMove]
"""A planner: ``planner(config, *, state=None) -> move``."""


# -- endpoints --------------------------------------------------------------------------------


def rightmost_endpoint(config: Configuration) -> EndRef:
    """The endpoint v_r: largest x when positions are known, else end 1 of the last cable.

    Ties in x go to the smaller y, then to cable order and end 0 before end 1, so the choice is
    deterministic.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences, rightmost_endpoint
    >>> config = from_pass_sequences(
    ...     {"a": [], "b": []}, end_positions={"a": ((0, 0), (0.3, 0)), "b": ((0.1, 0), (0.2, 0))}
    ... )
    >>> rightmost_endpoint(config)
    EndRef(cable='a', end=1)
    """
    _require_cables(config)
    if config.geometry is None:
        return EndRef(config.cables[-1].name, 1)
    return min(_ends(config), key=lambda item: (-item[1][0], item[1][1], item[2]))[0]


def leftmost_endpoint(config: Configuration, *, besides: str | None = None) -> EndRef:
    """The endpoint v_l: smallest x on a cable other than `besides`.

    With `besides` the only cable, its other end than the rightmost; without positions, end 0
    of the first cable other than `besides`.
    """
    _require_cables(config)
    others = [c.name for c in config.cables if c.name != besides]
    if not others:
        assert besides is not None
        right = rightmost_endpoint(config)
        return EndRef(besides, 1 - right.end)
    if config.geometry is None:
        return EndRef(others[0], 0)
    allowed = set(others)
    candidates = [item for item in _ends(config) if item[0].cable in allowed]
    return min(candidates, key=lambda item: (item[1][0], item[1][1], item[2]))[0]


def _ends(config: Configuration) -> list[tuple[EndRef, Point, int]]:
    assert config.geometry is not None
    out = []
    for position, (cable, ends) in enumerate(zip(config.cables, config.geometry.ends, strict=True)):
        for end in (0, 1):
            out.append((EndRef(cable.name, end), ends[end], 2 * position + end))
    return out


def _require_cables(config: Configuration) -> None:
    if not config.cables:
        from knotgraph.exceptions import IllegalMoveError

        raise IllegalMoveError("the configuration has no cables: the scene is done")


# -- planners ---------------------------------------------------------------------------------


def plan_next_move(config: Configuration, *, state: PlannerState | None = None) -> AnyMove:
    """Plan the next IRON-MAN move for `config`.

    Parameters
    ----------
    config : Configuration
        The current configuration (from perception, or from :func:`~knotgraph.apply_move`).
    state : PlannerState, optional
        The closed loop's state; ``None`` means no move has been made yet.

    Returns
    -------
    Reidemeister, NodeDeletion, CableExtraction or Done
        The move, naming its graph targets, and with ``action`` filled when the configuration
        has the positions it needs (bounds too, for Reidemeister and Cable Extraction).

    Notes
    -----
    The Node Deletion target is the first pass met walking the cable of v_r in from v_r that
    the reduction keeps; that is the first non-trivial pass, and it is never a top pass (a top
    pass there would have been lifted). Classification is O(P k) (see :func:`reduce`) and is
    cached on the configuration, so planning and then applying a move classifies once.

    References
    ----------
    .. [1] Viswanath, V., et al. "Learning to Efficiently Plan Robust Frame-to-Frame Disentangling
       of Multiple Cables" (IRON-MAN), 2022.

    Examples
    --------
    >>> from knotgraph import PlannerState, from_pass_sequences, plan_next_move
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> plan_next_move(overhand).kind
    'reidemeister'
    >>> move = plan_next_move(overhand, state=PlannerState(reidemeister_done=True))
    >>> move.kind, move.crossing, move.target
    ('node_deletion', 'c3', PassRef(cable='rope', index=5))
    """
    return _plan(config, state or PlannerState(), _iron_man_target)


def plan_next_move_hulk(config: Configuration, *, state: PlannerState | None = None) -> AnyMove:
    """Plan the next move of the HULK baseline: no triviality, first undercrossing from v_r.

    HULK makes the same opening Reidemeister move, then a Node Deletion at the first pass of
    v_r's cable, walking in from v_r, that is not on top; a cable with no such pass lies over
    everything and is extracted.

    Examples
    --------
    >>> from knotgraph import PlannerState, from_pass_sequences, plan_next_move_hulk
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> plan_next_move_hulk(twist, state=PlannerState(reidemeister_done=True)).target
    PassRef(cable='b', index=0)
    """
    return _plan(config, state or PlannerState(), _hulk_target)


def _iron_man_target(config: Configuration, right: EndRef) -> PassRef | None:
    return classify(config).first_nontrivial_pass(right.cable, right.end)


def _hulk_target(config: Configuration, right: EndRef) -> PassRef | None:
    passes = config.cable(right.cable).passes
    order = range(len(passes)) if right.end == 0 else range(len(passes) - 1, -1, -1)
    for index in order:
        if passes[index].depth > 0:
            return PassRef(right.cable, index)
    return None


def _plan(
    config: Configuration,
    state: PlannerState,
    target_of: Callable[[Configuration, EndRef], PassRef | None],
) -> AnyMove:
    if not config.cables:
        return Done()
    right = rightmost_endpoint(config)
    if not state.reidemeister_done:
        left = leftmost_endpoint(config, besides=right.cable)
        return Reidemeister(
            right=right, left=left, action=_reidemeister_action(config, right, left)
        )
    target = target_of(config, right)
    if target is None:
        pin = leftmost_endpoint(config, besides=right.cable)
        return CableExtraction(
            cable=right.cable,
            grasp_end=right,
            pin_end=pin,
            action=_extraction_action(config, right, pin, state.termination_point),
        )
    crossing = config.pass_at(target).crossing
    hold = config.stack(crossing)[0]
    pull_segment = target.index if right.end == 1 else target.index + 1
    return NodeDeletion(
        cable=right.cable,
        end=right,
        crossing=crossing,
        target=target,
        hold=hold,
        pull_segment=pull_segment,
        action=_node_deletion_action(config, crossing, hold, target, pull_segment),
    )


# -- action tuples ----------------------------------------------------------------------------


def _jaw_angle(direction: Point) -> float:
    """Jaw angle perpendicular to a cable running along `direction`, in (-pi/2, pi/2]."""
    theta = math.atan2(direction[1], direction[0]) + math.pi / 2
    while theta > math.pi / 2:
        theta -= math.pi
    while theta <= -math.pi / 2:
        theta += math.pi
    return theta


def _sub(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1])


def _segment_points(config: Configuration, cable: str, segment: int) -> list[Point] | None:
    """The polyline of a segment, or the straight line between its known vertices."""
    geometry = config.geometry
    assert geometry is not None
    position = config.cable_position(cable)
    if geometry.edges is not None and (line := geometry.edges[position][segment]) is not None:
        return list(line)
    passes = config.cables[position].passes
    ends = geometry.ends[position]
    tail = ends[0] if segment == 0 else geometry.crossings.get(passes[segment - 1].crossing)
    head = ends[1] if segment == len(passes) else geometry.crossings.get(passes[segment].crossing)
    if tail is None or head is None:
        return None
    return [tail, head]


def _end_direction(config: Configuration, end: EndRef) -> Point:
    """Direction of the cable at `end`, pointing into the cable (unit-free)."""
    passes = config.cable(end.cable).passes
    line = _segment_points(config, end.cable, 0 if end.end == 0 else len(passes))
    if line is None or len(line) < 2:
        return (1.0, 0.0)
    return _sub(line[1], line[0]) if end.end == 0 else _sub(line[-2], line[-1])


def _reidemeister_action(
    config: Configuration, right: EndRef, left: EndRef
) -> BimanualAction | None:
    geometry = config.geometry
    if geometry is None or geometry.bounds is None:
        return None
    b = geometry.bounds
    r = config.end_position(right.cable, right.end)
    lft = config.end_position(left.cable, left.end)
    assert r is not None and lft is not None
    return BimanualAction(
        right=ArmAction(
            r[0],
            r[1],
            _jaw_angle(_end_direction(config, right)),
            b.xmax - BOUND_MARGIN - r[0],
            0.0,
            True,
        ),
        left=ArmAction(
            lft[0],
            lft[1],
            _jaw_angle(_end_direction(config, left)),
            b.xmin + BOUND_MARGIN - lft[0],
            0.0,
            True,
        ),
    )


def _extraction_action(
    config: Configuration, right: EndRef, pin: EndRef, termination: Point | None
) -> BimanualAction | None:
    geometry = config.geometry
    if geometry is None:
        return None
    if termination is None:
        if geometry.bounds is None:
            return None
        b = geometry.bounds
        termination = (b.xmax + 0.05, (b.ymin + b.ymax) / 2)
    r = config.end_position(right.cable, right.end)
    p = config.end_position(pin.cable, pin.end)
    assert r is not None and p is not None
    grasp = ArmAction(
        r[0],
        r[1],
        _jaw_angle(_end_direction(config, right)),
        termination[0] - r[0],
        termination[1] - r[1],
        True,
    )
    soft_pin = ArmAction(p[0], p[1], _jaw_angle(_end_direction(config, pin)), 0.0, 0.0, False)
    return BimanualAction(right=grasp, left=soft_pin)


def _node_deletion_action(
    config: Configuration, crossing: str, hold: PassRef, target: PassRef, pull_segment: int
) -> BimanualAction | None:
    geometry = config.geometry
    if geometry is None or (centre := geometry.crossings.get(crossing)) is None:
        return None
    hold_line = _segment_points(config, hold.cable, hold.index + 1)
    pull_line = _segment_points(config, target.cable, pull_segment)
    if hold_line is None or pull_line is None:
        return None
    # The pull segment starts at the crossing when it lies after the target, else ends there.
    if pull_segment == target.index:
        pull_line = pull_line[::-1]
    grasp_point, grasp_dir = _point_along(pull_line, PULL_GRASP_DISTANCE)
    away = _sub(grasp_point, centre)
    norm = math.hypot(*away) or 1.0
    hold_action = ArmAction(
        centre[0], centre[1], _jaw_angle(_sub(hold_line[1], hold_line[0])), 0.0, 0.0, True
    )
    pull_action = ArmAction(
        grasp_point[0],
        grasp_point[1],
        _jaw_angle(grasp_dir),
        PULL_DISTANCE * away[0] / norm,
        PULL_DISTANCE * away[1] / norm,
        True,
    )
    # Arms by side: the action further right goes to the right arm.
    if pull_action.x >= hold_action.x:
        return BimanualAction(right=pull_action, left=hold_action)
    return BimanualAction(right=hold_action, left=pull_action)


def _point_along(line: list[Point], distance: float) -> tuple[Point, Point]:
    """The point `distance` along `line` (or its midpoint, if shorter) and the local direction."""
    lengths = [math.dist(a, b) for a, b in itertools.pairwise(line)]
    total = sum(lengths)
    want = min(distance, total / 2)
    for (a, b), length in zip(itertools.pairwise(line), lengths, strict=True):
        if length > 0 and want <= length:
            t = want / length
            return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), _sub(b, a)
        want -= length
    return line[-1], _sub(line[-1], line[0])
