"""The IRON-MAN planner (and the HULK baseline): the next bilateral move for a configuration.

IRON-MAN (DESIGN §4): one Reidemeister move first; then, until no cable is left, a Cable
Extraction when the cable of the rightmost endpoint v_r is semi-disentangled, else a Node
Deletion at the first non-trivial pass met walking that cable in from v_r (never a top pass).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from typing import NamedTuple, Protocol

from pydantic import BaseModel, ConfigDict

from knotgraph._geometry import CableArc
from knotgraph._model import Configuration, PassRef, Point
from knotgraph._moves import (
    BimanualAction,
    CableExtraction,
    Done,
    EndRef,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._reduce import classify
from knotgraph.actions import (
    BOUND_MARGIN,
    END_KEEP,
    MIN_GRASP_SPACING,
    PULL_DISTANCE,
    PULL_GRASP_DISTANCE,
    PULL_MARGIN,
    Grip,
    MoveKind,
    NodeDeletionAction,
    cable_extraction_action,
    node_deletion_action,
    reidemeister_action,
)
from knotgraph.exceptions import InvalidArgumentError

_log = logging.getLogger(__name__)

__all__ = [
    # The action constants live in knotgraph.actions; they stay importable from here.
    "BOUND_MARGIN",
    "END_KEEP",
    "MIN_GRASP_SPACING",
    "PULL_DISTANCE",
    "PULL_GRASP_DISTANCE",
    "PULL_MARGIN",
    "Planner",
    "PlannerState",
    "leftmost_endpoint",
    "plan_next_move",
    "plan_next_move_hulk",
    "rightmost_endpoint",
]

AnyMove = Reidemeister | NodeDeletion | CableExtraction | Done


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

    def advance(self, move: AnyMove | MoveKind) -> PlannerState:
        """The state after `move` has been made.

        Only the move's kind counts, so a caller that knows the kind but has no graph move (a
        pixels-only policy) passes the :class:`~knotgraph.actions.MoveKind`.

        Examples
        --------
        >>> from knotgraph import PlannerState
        >>> from knotgraph.actions import MoveKind
        >>> state = PlannerState().advance(MoveKind.REIDEMEISTER).advance(MoveKind.NODE_DELETION)
        >>> state.reidemeister_done, state.moves, state.node_deletions
        (True, 2, 1)
        """
        kind = _kind_of(move)
        if kind is MoveKind.DONE:
            return self
        return self.model_copy(
            update={
                "reidemeister_done": self.reidemeister_done or kind is MoveKind.REIDEMEISTER,
                "moves": self.moves + 1,
                "node_deletions": self.node_deletions + (kind is MoveKind.NODE_DELETION),
                "extractions": self.extractions + (kind is MoveKind.CABLE_EXTRACTION),
            }
        )


def _kind_of(move: object) -> MoveKind:
    """The kind of a move, or of a :class:`MoveKind` itself."""
    if isinstance(move, MoveKind):
        return move
    if isinstance(move, Reidemeister | NodeDeletion | CableExtraction | Done):
        return MoveKind(move.kind)
    raise InvalidArgumentError(
        f"PlannerState.advance takes a knotgraph move or a MoveKind, not {move!r:.100}"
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
    return _right_end(config.cable_names, config)


def leftmost_endpoint(config: Configuration, *, besides: str | None = None) -> EndRef:
    """The endpoint v_l: smallest x on a cable other than `besides`.

    With `besides` the only cable, its other end than the rightmost; without positions, end 0
    of the first cable other than `besides`.
    """
    _require_cables(config)
    return _left_end(config.cable_names, config, besides)


def _right_end(names: Sequence[str], config: Configuration | None) -> EndRef:
    """v_r among the cables `names`; positions come from `config` when it has geometry."""
    if config is None or config.geometry is None:
        return EndRef(names[-1], 1)
    return min(_ends(config), key=lambda item: (-item[1][0], item[1][1], item[2]))[0]


def _left_end(names: Sequence[str], config: Configuration | None, besides: str | None) -> EndRef:
    others = [name for name in names if name != besides]
    if not others:
        assert besides is not None
        return _right_end(names, config).other()
    if config is None or config.geometry is None:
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
    .. [1] V. Viswanath et al., "Disentangling Dense Multi-Cable Knots", IROS 2021 (IRON-MAN).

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


class _Scene(Protocol):
    """What the planner reads of a scene besides geometry.

    A configuration (:class:`_ConfigScene`) or the incremental state of
    :func:`~knotgraph.disentangle` (``knotgraph._incremental``): one decision procedure,
    :func:`_decide`, serves both, so the fast path cannot plan differently.
    """

    @property
    def cable_names(self) -> Sequence[str]: ...

    def target(self, right: EndRef) -> PassRef | None:
        """The Node Deletion target walking in from `right`, or ``None``: extract the cable."""
        ...

    def crossing_of(self, ref: PassRef) -> str: ...

    def top_pass(self, crossing: str) -> PassRef: ...


class _ConfigScene:
    def __init__(
        self,
        config: Configuration,
        target_of: Callable[[Configuration, EndRef], PassRef | None],
    ) -> None:
        self.config = config
        self.target_of = target_of

    @property
    def cable_names(self) -> Sequence[str]:
        return self.config.cable_names

    def target(self, right: EndRef) -> PassRef | None:
        return self.target_of(self.config, right)

    def crossing_of(self, ref: PassRef) -> str:
        return self.config.pass_at(ref).crossing

    def top_pass(self, crossing: str) -> PassRef:
        if "_stacks" in self.config.__dict__:
            return self.config.stack(crossing)[0]
        # One scan is cheaper than building every stack of a fresh configuration.
        for cable in self.config.cables:
            for index, (name, depth) in enumerate(cable.passes):
                if depth == 0 and name == crossing:
                    return PassRef(cable.name, index)
        return self.config.stack(crossing)[0]  # raises: no such crossing


def _plan(
    config: Configuration,
    state: PlannerState,
    target_of: Callable[[Configuration, EndRef], PassRef | None],
) -> AnyMove:
    return _decide(_ConfigScene(config, target_of), config, state)


def _decide(scene: _Scene, config: Configuration | None, state: PlannerState) -> AnyMove:
    """The next move on `scene`; action tuples (and end positions) come from `config`."""
    names = scene.cable_names
    if not names:
        _log.debug("no cable left: done")
        return Done()
    right = _right_end(names, config)
    if not state.reidemeister_done:
        left = _left_end(names, config, right.cable)
        action = None if config is None else _reidemeister_action(config, right, left)
        _log.debug(
            "Reidemeister first: v_r %s:%d, v_l %s:%d (action %s)",
            *right,
            *left,
            "computed" if action is not None else "none: no geometry or bounds",
        )
        return Reidemeister(right=right, left=left, action=action)
    target = scene.target(right)
    _log.debug(
        "v_r %s:%d; first pass to undo from it: %s",
        *right,
        "none (the cable is free)" if target is None else f"{target.cable} pass {target.index}",
    )
    if target is None:
        # With one cable left nothing else needs holding back: no pin (not its own other end).
        lone = all(name == right.cable for name in names)
        pin = None if lone else _left_end(names, config, right.cable)
        action = (
            None
            if config is None
            else _extraction_action(config, right, pin, state.termination_point)
        )
        return CableExtraction(cable=right.cable, grasp_end=right, pin_end=pin, action=action)
    crossing = scene.crossing_of(target)
    hold = scene.top_pass(crossing)
    end, nd = (
        (right, None)
        if config is None
        else _node_deletion_action(config, crossing, hold, target, right)
    )
    return NodeDeletion(
        cable=right.cable,
        end=end,
        crossing=crossing,
        target=target,
        hold=hold,
        pull_segment=target.index if end.end == 1 else target.index + 1,
        action=None if nd is None else nd.action,
        hold_arm=None if nd is None else nd.hold_arm,
    )


# -- action tuples ----------------------------------------------------------------------------
# The planner turns the configuration into plain geometry (grips with jaw angles, pull length,
# bounds) and the builders of knotgraph.actions make the tuples.


def _sub(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1])


def _direction(tail: Point, head: Point) -> Point:
    """From `tail` to `head`; along x where they coincide (the jaw angle a zero direction
    always had: ``atan2(0, 0) = 0``)."""
    d = _sub(head, tail)
    return d if d != (0.0, 0.0) else (1.0, 0.0)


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
    """Direction of the cable at `end`, pointing into the cable (unit-free, never zero)."""
    passes = config.cable(end.cable).passes
    line = _segment_points(config, end.cable, 0 if end.end == 0 else len(passes))
    if line is None or len(line) < 2:
        return (1.0, 0.0)
    return _direction(line[0], line[1]) if end.end == 0 else _direction(line[-1], line[-2])


def _end_grip(config: Configuration, end: EndRef) -> Grip:
    """A grasp on the endpoint `end`, jaws across the cable there."""
    point = config.end_position(end.cable, end.end)
    assert point is not None
    return Grip.across(point, _end_direction(config, end))


def _reidemeister_action(
    config: Configuration, right: EndRef, left: EndRef
) -> BimanualAction | None:
    geometry = config.geometry
    if geometry is None or geometry.bounds is None:
        return None
    return reidemeister_action(_end_grip(config, right), _end_grip(config, left), geometry.bounds)


def _extraction_action(
    config: Configuration, right: EndRef, pin: EndRef | None, termination: Point | None
) -> BimanualAction | None:
    """Grasp v_r and pull it to `termination`; soft-pin `pin` (jaws open, no motion).

    The pin goes on `pin`'s end, or, where that lies closer than :data:`MIN_GRASP_SPACING` to
    the grasp, inward along its cable until it is that far away (at most halfway along). With
    no pin (one cable left: pinning the cable being dragged would hold nothing else back, and
    its other end may lie right beside the grasp), the left arm's tuple is a rest pose: open
    jaws and no motion at the workspace's left point ``(xmin + BOUND_MARGIN, centre y)``, or,
    without bounds, 5 cm left of the cable's leftmost point; executors may just leave that arm
    parked (``pin_end is None``).
    """
    geometry = config.geometry
    if geometry is None:
        return None
    if termination is None:
        if geometry.bounds is None:
            return None
        b = geometry.bounds
        termination = (b.xmax + 0.05, (b.ymin + b.ymax) / 2)
    grasp = _end_grip(config, right)
    r = (grasp.x, grasp.y)
    if pin is None:
        if geometry.bounds is not None:
            b = geometry.bounds
            rest = (b.xmin + BOUND_MARGIN, (b.ymin + b.ymax) / 2)
        else:
            ends = geometry.ends[config.cable_position(right.cable)]
            rest = (min(ends[0][0], ends[1][0]) - 0.05, r[1])
        return cable_extraction_action(grasp, termination, rest=rest)
    soft_pin = _end_grip(config, pin)
    if math.dist(r, soft_pin[:2]) < MIN_GRASP_SPACING and (path := _cable_path(config, pin.cable)):
        line = path.line
        p = soft_pin[:2]
        sign = 1.0 if pin.end == 0 else -1.0
        s = 0.0 if pin.end == 0 else line.total
        half = line.total / 2
        while (
            math.dist(r, p) < MIN_GRASP_SPACING
            and abs(s - (0.0 if sign > 0 else line.total)) < half
        ):
            s += sign * 0.001
            p = line.point_at(s)
        soft_pin = Grip.across(p, line.tangent_at(s))
    return cable_extraction_action(grasp, termination, soft_pin)


class _CablePath(NamedTuple):
    """A cable's whole polyline (end 0 to end 1) and where its passes' vertices lie on it."""

    line: CableArc
    at_pass: list[float]
    """Arc length at each pass's vertex."""


def _cable_path(config: Configuration, cable: str) -> _CablePath | None:
    """The cable's polyline from its segments' (straight lines where only vertices are known)."""
    passes = config.cable(cable).passes
    points: list[Point] = []
    vertices: list[int] = []
    for segment in range(len(passes) + 1):
        line = _segment_points(config, cable, segment)
        if not line:
            return None
        if segment > 0:
            vertices.append(len(points) - 1)
            line = line[1:]
        points.extend(line)
    if len(points) < 2:
        return None
    arc = CableArc.through(points)
    return _CablePath(arc, [arc.arc[k] for k in vertices])


def _spaced_grasp(line: CableArc, centre: Point, s_cross: float, sign: float) -> tuple[float, bool]:
    """Arc position of a pull grasp walking from the crossing (at `s_cross`) in direction `sign`.

    It starts :data:`PULL_GRASP_DISTANCE` along the cable and walks on (past further vertices)
    until it is :data:`MIN_GRASP_SPACING` from `centre` in the plane, staying :data:`END_KEEP`
    in from the cable's end. The flag says whether it got there, at least
    ``MIN_GRASP_SPACING`` along the cable too.
    """
    lo, hi = END_KEEP, line.total - END_KEEP
    if hi < lo:
        lo = hi = line.total / 2
    s = min(hi, max(lo, s_cross + sign * PULL_GRASP_DISTANCE))
    while math.dist(line.point_at(s), centre) < MIN_GRASP_SPACING:
        step = min(hi, max(lo, s + sign * 0.001))
        if step == s:
            break
        s = step
    ok = (
        sign * (s - s_cross) >= MIN_GRASP_SPACING - 1e-12
        and math.dist(line.point_at(s), centre) >= MIN_GRASP_SPACING - 1e-12
    )
    return s, ok


def _pull_grasp(
    line: CableArc, centre: Point, s_cross: float, sign: float, s_hold: float | None
) -> tuple[float, bool]:
    """:func:`_spaced_grasp`, short of the hold where the hold is a pass of the same cable (at
    `s_hold`) that the walk reaches: within the jaw spacing of it, or past it, a grasp pulls
    against the hold and only tightens the loop between the two jaws; the grasp goes on that
    loop instead, at its point farthest from the crossing (:func:`_loop_apex`)."""
    s, ok = _spaced_grasp(line, centre, s_cross, sign)
    if (
        s_hold is not None
        and sign * (s_hold - s_cross) > 0
        and sign * (s - s_hold) > -MIN_GRASP_SPACING
    ):
        return _loop_apex(line, centre, s_cross, s_hold), True
    return s, ok


def _loop_apex(line: CableArc, centre: Point, s_a: float, s_b: float) -> float:
    """Arc position, strictly between `s_a` and `s_b`, of the loop's point farthest from
    `centre` in the plane.

    Distance from a point is convex along each straight piece of the polyline, so the farthest
    point is one of the polyline's vertices inside the interval; the interval's middle where
    none lies inside it. The first of equally far vertices wins.
    """
    lo, hi = min(s_a, s_b), max(s_a, s_b)
    best, best_d = (lo + hi) / 2, -1.0
    for s, point in zip(line.arc, line.points, strict=True):
        if lo < s < hi and (d := math.dist(point, centre)) > best_d:
            best, best_d = s, d
    return best


def _node_deletion_action(
    config: Configuration, crossing: str, hold: PassRef, target: PassRef, end: EndRef
) -> tuple[EndRef, NodeDeletionAction | None]:
    """The hold and pull of a Node Deletion, and the free end the pull draws through.

    The hold is at the crossing, jaws across the top pass. The pull grasp lies on the target
    cable, on the side of the crossing away from the free end `end`, at least
    :data:`MIN_GRASP_SPACING` from the hold both along the cable and in the plane (see
    :func:`_spaced_grasp`); it pulls straight away from the hold by the arc length from the grasp
    to the free end plus :data:`PULL_MARGIN` (:func:`~knotgraph.actions.node_deletion_action`
    shortens it to stay ``BOUND_MARGIN`` inside the workspace bounds, when known, and gives the
    arms by side), so the free end is drawn back through the crossing.

    Where the target is the cable's last pass on the pull side and the cable ends too soon there
    for the second jaw, the pull goes on the free end's side instead and draws the short tail out
    through the crossing: the returned end is then the cable's other end (the move's graph effect
    is then the removal of the target pass alone). Where neither side has room, the grasp lies as
    far along the pull side as the cable allows. Where the hold is a pass of the target cable
    itself and the walk reaches it (within the jaw spacing of it, or past it), the grasp goes on
    the loop between the target and the hold, at its point farthest from the crossing
    (:func:`_pull_grasp`): past the hold, the pull would only tighten the loop between the jaws
    (a tight overhand then took the same Node Deletion until the budget was spent).
    """
    geometry = config.geometry
    if geometry is None or (centre := geometry.crossings.get(crossing)) is None:
        return end, None
    hold_line = _segment_points(config, hold.cable, hold.index + 1)
    path = _cable_path(config, target.cable)
    if hold_line is None or path is None:
        return end, None
    line = path.line
    s_cross = path.at_pass[target.index]
    # Walk away from the free end: towards end 0 when the free end is end 1, and vice versa.
    sign = -1.0 if end.end == 1 else 1.0
    s_hold = path.at_pass[hold.index] if hold.cable == target.cable else None
    s_grasp, ok = _pull_grasp(line, centre, s_cross, sign, s_hold)
    last_on_pull_side = target.index == (0 if sign < 0 else len(path.at_pass) - 1)
    if not ok and last_on_pull_side:
        s_other, ok_other = _pull_grasp(line, centre, s_cross, -sign, s_hold)
        if ok_other:
            end, sign, s_grasp = end.other(), -sign, s_other
    tangent = line.tangent_at(s_grasp)
    length = abs(s_grasp - (0.0 if end.end == 0 else line.total)) + PULL_MARGIN
    return end, node_deletion_action(
        Grip.across(centre, _direction(hold_line[0], hold_line[1])),
        Grip.across(line.point_at(s_grasp), tangent),
        length,
        bounds=geometry.bounds,
        # Hold and grasp on one spot: pull along the cable, away from the free end.
        fallback=(sign * tangent[0], sign * tangent[1]),
    )
