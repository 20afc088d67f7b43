"""knotgraph.actions: each move's bimanual action from plain geometry, and the planner using it.

The hand-worked examples' numbers come from the builders' definitions (pull to the bounds less
``BOUND_MARGIN``, straight away from the hold, shortened per axis), not read back from the code.
"""

from __future__ import annotations

import itertools
import json
import math
import typing

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import _actions_golden
import knotgraph
from knotgraph import (
    ArmAction,
    Bounds,
    CableExtraction,
    Done,
    NodeDeletion,
    Reidemeister,
    move_from_json,
)
from knotgraph import _geometry as geometry
from knotgraph.actions import (
    BOUND_MARGIN,
    Grip,
    MoveKind,
    NodeDeletionAction,
    cable_extraction_action,
    node_deletion_action,
    reidemeister_action,
)
from knotgraph.exceptions import GeometryError, InvalidActionError

HALF_PI = math.pi / 2
BOX = Bounds(-0.2, -0.1, 0.3, 0.1)
EPS = 1e-12


# -- hand-worked examples ---------------------------------------------------------------------


def test_grip_across_closes_the_jaws_perpendicular_to_the_tangent() -> None:
    assert Grip.across((0.1, 0.2), (1.0, 0.0)) == (0.1, 0.2, HALF_PI)  # cable along x
    assert Grip.across((0.1, 0.2), (0.0, 1.0)).theta == 0.0  # cable along y: jaws along x
    assert Grip.across((0.0, 0.0), (0.0, -5.0)).theta == 0.0  # either sense, any length
    assert Grip.across((0.0, 0.0), (1.0, 1.0)).theta == pytest.approx(-math.pi / 4)
    assert Grip.across((0.0, 0.0), (-1.0, -1.0)).theta == pytest.approx(-math.pi / 4)


def test_reidemeister_pulls_the_ends_to_the_bounds_less_the_margin() -> None:
    action = reidemeister_action(Grip(0.1, 0.02, 0.3), Grip(-0.05, -0.01, -0.2), BOX)
    # Right: 0.3 - 0.01 - 0.1 = 0.19; left: -0.2 + 0.01 + 0.05 = -0.14; no motion in y.
    assert action.right[:3] == (0.1, 0.02, 0.3) and action.right.grasp
    assert (action.right.dx, action.right.dy) == pytest.approx((0.19, 0.0), abs=EPS)
    assert action.left[:3] == (-0.05, -0.01, -0.2) and action.left.grasp
    assert (action.left.dx, action.left.dy) == pytest.approx((-0.14, 0.0), abs=EPS)


def test_node_deletion_pulls_straight_away_from_the_hold_and_the_hold_stays() -> None:
    # Pull 3-4-5 from the hold, length 0.1: (0.06, 0.08); the pull lies right: right arm.
    nd = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(0.03, 0.04, 0.5), 0.1)
    assert nd.hold_arm == "left" and nd.pull_arm == "right"
    assert nd.action.left == ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True)
    assert nd.action.right[:3] == (0.03, 0.04, 0.5) and nd.action.right.grasp
    assert (nd.action.right.dx, nd.action.right.dy) == pytest.approx((0.06, 0.08), abs=EPS)


def test_node_deletion_gives_the_arms_by_side() -> None:
    # The pull left of the hold: the right arm holds.
    nd = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(-0.03, 0.0, 0.0), 0.05)
    assert nd.hold_arm == "right"
    assert nd.action.right == ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True)
    assert (nd.action.left.dx, nd.action.left.dy) == (-0.05, 0.0)
    # A tie in x goes to the pull: it is the right arm's.
    tie = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(0.0, -0.03, 0.0), 0.05)
    assert tie.hold_arm == "left" and (tie.action.right.dx, tie.action.right.dy) == (0.0, -0.05)


def test_node_deletion_is_shortened_per_axis_inside_the_bounds() -> None:
    # Pull from (0.03, 0.04) by (0.06, 0.08); bounds x <= 0.05 - 0.01: dx = 0.04 - 0.03 = 0.01;
    # y untouched (0.12 < 0.19).
    bounds = Bounds(-1.0, -1.0, 0.05, 0.2)
    nd = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(0.03, 0.04, 0.0), 0.1, bounds=bounds)
    assert (nd.action.right.dx, nd.action.right.dy) == pytest.approx((0.01, 0.08), abs=EPS)
    # A pull that starts outside the shrunken bounds does not move further out.
    out = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(0.045, 0.0, 0.0), 0.1, bounds=bounds)
    assert (out.action.right.dx, out.action.right.dy) == (0.0, 0.0)


def test_node_deletion_of_coinciding_points_needs_a_fallback_direction() -> None:
    hold = Grip(0.01, 0.02, 0.0)
    with pytest.raises(InvalidActionError, match=r"coincide.*fallback"):
        node_deletion_action(hold, Grip(0.01, 0.02, 0.4), 0.05)
    nd = node_deletion_action(hold, Grip(0.01, 0.02, 0.4), 0.05, fallback=(0.0, -2.0))
    assert nd.hold_arm == "left"  # tie in x: the pull is the right arm's
    assert (nd.action.right.dx, nd.action.right.dy) == (0.0, -0.05)
    # Apart by more than a nanometre: the fallback is not used.
    apart = node_deletion_action(hold, Grip(0.01, 0.02 + 1e-6, 0.0), 0.05, fallback=(1.0, 0))
    assert (apart.action.right.dx, apart.action.right.dy) == pytest.approx((0.0, 0.05))


def test_cable_extraction_pulls_to_the_termination_and_soft_pins_or_rests() -> None:
    pinned = cable_extraction_action(Grip(0.1, 0.0, 0.2), (0.35, 0.05), Grip(-0.1, 0.03, -0.4))
    assert pinned.right[:3] == (0.1, 0.0, 0.2) and pinned.right.grasp
    assert (pinned.right.dx, pinned.right.dy) == pytest.approx((0.25, 0.05), abs=EPS)
    assert pinned.left == ArmAction(-0.1, 0.03, -0.4, 0.0, 0.0, False)
    rest = cable_extraction_action(Grip(0.1, 0.0, 0.2), (0.35, 0.05), rest=(-0.19, 0.0))
    assert rest.right == pinned.right
    assert rest.left == ArmAction(-0.19, 0.0, 0.0, 0.0, 0.0, False)


def test_move_kinds_are_the_moves_kind_strings() -> None:
    kinds = {cls.model_fields["kind"].default for cls in (Reidemeister, NodeDeletion)}
    kinds |= {cls.model_fields["kind"].default for cls in (CableExtraction, Done)}
    assert kinds == {kind.value for kind in MoveKind}
    assert Done().kind == MoveKind.DONE and MoveKind("reidemeister") is MoveKind.REIDEMEISTER


def test_actions_is_a_public_module_of_knotgraph() -> None:
    assert knotgraph.actions.Grip is Grip
    assert typing.get_args(knotgraph.actions.Arm) == ("right", "left")
    # The simulator imports the constants from the planner: they are the same objects.
    from knotgraph import _planner

    for name in ("PULL_GRASP_DISTANCE", "MIN_GRASP_SPACING", "PULL_MARGIN", "END_KEEP"):
        assert getattr(_planner, name) == getattr(knotgraph.actions, name)
    assert _planner.PULL_DISTANCE == knotgraph.actions.PULL_DISTANCE
    assert _planner.BOUND_MARGIN == BOUND_MARGIN


# -- bad arguments ----------------------------------------------------------------------------

G = Grip(0.0, 0.0, 0.0)
P = Grip(0.02, 0.0, 0.0)
NAN = math.nan


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: reidemeister_action(Grip(NAN, 0.0, 0.0), G, BOX), r"right at \(nan"),
        (lambda: reidemeister_action(G, Grip(0.0, 0.0, 2.0), BOX), r"left\.theta = 2\.0"),
        (lambda: reidemeister_action(G, G, Bounds(0.1, 0.0, 0.1, 1.0)), "empty or inverted"),
        (lambda: reidemeister_action(G, G, Bounds(0.0, 0.0, math.inf, 1.0)), "non-finite"),
        (lambda: reidemeister_action(G, G, (0.0, 1.0)), "must be Bounds"),  # type: ignore[arg-type]
        (lambda: node_deletion_action(G, P, -0.01), r"length .* got -0\.01"),
        (lambda: node_deletion_action(G, P, NAN), "length must be a finite number"),
        (lambda: node_deletion_action(G, P, True), "length must be a finite"),
        (lambda: node_deletion_action(G, P, "1"), "length must be a finite"),  # type: ignore[arg-type]
        (lambda: node_deletion_action(Grip(0, 0, -HALF_PI), P, 0.1), r"hold\.theta"),
        (lambda: node_deletion_action(G, Grip(0, 0, NAN), 0.1), r"pull\.theta = nan"),
        (lambda: node_deletion_action(G, P, 0.1, bounds=Bounds(1, 1, 0, 0)), "inverted"),
        (lambda: node_deletion_action(G, G, 0.1), "coincide"),
        (lambda: node_deletion_action(G, G, 0.1, fallback=(0.0, 0.0)), "fallback .* no direction"),
        (lambda: node_deletion_action(G, G, 0.1, fallback=(NAN, 1.0)), "fallback .* non-finite"),
        (lambda: node_deletion_action(G, G, 0.1, fallback=(1.0,)), "fallback must be a pair"),
        (lambda: cable_extraction_action(G, (math.inf, 0.0), rest=(0, 0)), "termination"),
        (lambda: cable_extraction_action(G, (0.3, 0.0)), "needs rest"),
        (lambda: cable_extraction_action(G, (0.3, 0.0), P, rest=(0, 0)), "both pin"),
        (lambda: cable_extraction_action(G, (0.3, 0.0), rest=(NAN, 0)), r"rest \(nan"),
        (lambda: cable_extraction_action(G, (0.3, 0.0), Grip(0, 0, 9.0)), r"pin\.theta = 9"),
        (lambda: cable_extraction_action((0, 0), (0.3, 0.0), P), "grasp must be a Grip"),  # type: ignore[arg-type]
        (lambda: Grip.across((0.0, 0.0), (0.0, 0.0)), "tangent .* no direction"),
        (lambda: Grip.across((0.0, NAN), (1.0, 0.0)), r"point \(0\.0, nan\)"),
    ],
)
def test_bad_arguments_raise_naming_the_argument(
    call: typing.Callable[[], object], match: str
) -> None:
    with pytest.raises(InvalidActionError, match=match) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, knotgraph.KnotGraphError)


def test_geometry_refuses_what_has_no_value() -> None:
    with pytest.raises(GeometryError, match="not finite"):
        geometry.wrap_jaw(math.inf)
    with pytest.raises(GeometryError, match="non-finite"):
        geometry.jaw_angle((NAN, 1.0))
    with pytest.raises(GeometryError, match="at least two points"):
        geometry.CableArc.through([(0.0, 0.0)])
    with pytest.raises(GeometryError, match="point 1"):
        geometry.CableArc.through([(0.0, 0.0), (NAN, 0.0)])
    with pytest.raises(GeometryError, match="NaN"):
        geometry.CableArc.through([(0.0, 0.0), (1.0, 0.0)]).point_at(NAN)


def test_node_deletion_json_round_trips_and_old_json_still_loads() -> None:
    nd = node_deletion_action(Grip(0.0, 0.0, 0.0), Grip(-0.03, 0.0, 0.0), 0.05)
    fields = {
        "cable": "a",
        "end": ("a", 1),
        "crossing": "x",
        "target": ("a", 0),
        "hold": ("b", 0),
        "pull_segment": 0,
    }
    move = NodeDeletion(**fields, action=nd.action, hold_arm=nd.hold_arm)  # type: ignore[arg-type]
    assert "(right arm holds)" in repr(move)
    assert move_from_json(move.model_dump_json()) == move
    old = json.loads(move.model_dump_json())
    del old["hold_arm"]
    assert move_from_json(json.dumps(old)).hold_arm is None
    # Naming as holding the arm that moves is refused.
    with pytest.raises(ValueError, match="holding arm stays still"):
        NodeDeletion(**fields, action=nd.action, hold_arm="left")  # type: ignore[arg-type]


# -- properties -------------------------------------------------------------------------------

coordinates = st.floats(-0.5, 0.5, allow_nan=False)
angles = st.floats(-HALF_PI, HALF_PI, allow_nan=False, exclude_min=True)
grips = st.builds(Grip, coordinates, coordinates, angles)


@st.composite
def bounds_strategy(draw: st.DrawFn) -> Bounds:
    xs = sorted(draw(st.lists(coordinates, min_size=2, max_size=2, unique=True)))
    ys = sorted(draw(st.lists(coordinates, min_size=2, max_size=2, unique=True)))
    return Bounds(xs[0], ys[0], xs[1], ys[1])


def _in_range(theta: float) -> bool:
    return -HALF_PI < theta <= HALF_PI


@given(grips, grips, st.floats(0.0, 1.0), st.none() | bounds_strategy())
def test_node_deletion_holds_still_and_pulls_away_inside_the_bounds(
    hold: Grip, pull: Grip, length: float, bounds: Bounds | None
) -> None:
    assume(math.dist(hold[:2], pull[:2]) >= 1e-9)
    nd = node_deletion_action(hold, pull, length, bounds=bounds)
    assert isinstance(nd, NodeDeletionAction)
    held, pulled = getattr(nd.action, nd.hold_arm), getattr(nd.action, nd.pull_arm)
    # The hold never moves; the pull starts at the pull grip; both close the jaws.
    assert held == ArmAction(*hold, 0.0, 0.0, True)
    assert pulled[:3] == pull and pulled.grasp
    assert nd.action.right.x >= nd.action.left.x  # arms by side
    assert all(_in_range(a.theta) for a in nd.action)
    # Away from the hold: each axis keeps the sign of the straight pull (or stops), so never
    # towards it, and never longer than asked (to rounding: clip_motion returns (x + d) - x).
    away = (pull.x - hold.x, pull.y - hold.y)
    norm = math.hypot(*away)
    straight = (length * away[0] / norm, length * away[1] / norm)
    for d, full in zip((pulled.dx, pulled.dy), straight, strict=True):
        assert d * full >= 0 and abs(d) <= abs(full) + EPS
    assert away[0] * pulled.dx + away[1] * pulled.dy >= 0
    if bounds is not None:
        lo = (bounds.xmin + BOUND_MARGIN, bounds.ymin + BOUND_MARGIN)
        hi = (bounds.xmax - BOUND_MARGIN, bounds.ymax - BOUND_MARGIN)
        for k, d in enumerate((pulled.dx, pulled.dy)):
            start, end = pulled[k], pulled[k] + d
            if lo[k] <= start <= hi[k]:
                assert lo[k] - EPS <= end <= hi[k] + EPS  # inside stays inside
            else:  # outside: never further out
                gap = max(lo[k] - start, start - hi[k])
                assert max(lo[k] - end, end - hi[k]) <= gap + EPS


@given(grips, st.floats(0.0, 1.0), st.tuples(coordinates, coordinates).filter(any))
def test_coinciding_points_pull_along_the_fallback(
    hold: Grip, length: float, fallback: tuple[float, float]
) -> None:
    nd = node_deletion_action(hold, hold, length, fallback=fallback)
    pulled = getattr(nd.action, nd.pull_arm)
    assert getattr(nd.action, nd.hold_arm)[3:5] == (0.0, 0.0)
    assert pulled.dx * fallback[0] + pulled.dy * fallback[1] >= 0
    assert math.hypot(pulled.dx, pulled.dy) == pytest.approx(length, abs=EPS)


@given(grips, grips, bounds_strategy())
def test_reidemeister_ends_at_the_bounds_less_the_margin(
    right: Grip, left: Grip, bounds: Bounds
) -> None:
    action = reidemeister_action(right, left, bounds)
    assert action.right[:3] == right and action.left[:3] == left
    assert action.right.x + action.right.dx == pytest.approx(bounds.xmax - BOUND_MARGIN, abs=EPS)
    assert action.left.x + action.left.dx == pytest.approx(bounds.xmin + BOUND_MARGIN, abs=EPS)
    assert action.right.dy == action.left.dy == 0.0 and action.right.grasp and action.left.grasp


@given(grips, st.tuples(coordinates, coordinates), st.none() | grips)
def test_extraction_pulls_the_right_arm_and_leaves_the_left_still(
    grasp: Grip, termination: tuple[float, float], pin: Grip | None
) -> None:
    rest = (-0.4, 0.0) if pin is None else None
    action = cable_extraction_action(grasp, termination, pin, rest=rest)
    end = (action.right.x + action.right.dx, action.right.y + action.right.dy)
    assert end == pytest.approx(termination, abs=EPS) and action.right.grasp
    assert action.left.dx == action.left.dy == 0.0 and not action.left.grasp
    assert all(_in_range(a.theta) for a in action)


finite = st.floats(-1e300, 1e300, allow_nan=False)


@given(st.tuples(finite, finite))
def test_jaw_angles_lie_in_the_half_open_range(direction: tuple[float, float]) -> None:
    assert _in_range(geometry.jaw_angle(direction))


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_jaw_lies_in_range_and_differs_by_half_turns(theta: float) -> None:
    wrapped = geometry.wrap_jaw(theta)
    assert _in_range(wrapped)
    turns = (theta - wrapped) / math.pi
    assert turns == pytest.approx(round(turns), abs=1e-6)


@given(st.tuples(coordinates, coordinates).filter(any))
def test_grip_across_is_the_same_for_either_sense_of_the_tangent(t: tuple[float, float]) -> None:
    a = Grip.across((0.0, 0.0), t).theta
    b = Grip.across((0.0, 0.0), (-t[0], -t[1])).theta
    assert _in_range(a) and _in_range(b)
    gap = abs(a - b) % math.pi  # the same jaw angle, up to rounding across the wrap
    assert min(gap, math.pi - gap) < 1e-12


@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(0.0, 1.0))
def test_clip_motion_shortens_and_never_reverses(x: float, d: float, lo: float, width: float):  # type: ignore[no-untyped-def]
    hi = lo + width
    c = geometry.clip_motion(x, d, lo, hi)
    assert c * d >= 0 and abs(c) <= abs(d) + EPS
    if lo <= x <= hi:
        assert lo - EPS <= x + c <= hi + EPS


@given(st.lists(st.tuples(coordinates, coordinates), min_size=2, max_size=8), st.floats(-1, 2))
def test_cable_arc_points_lie_on_the_polyline(points: list[tuple[float, float]], t: float) -> None:
    line = geometry.CableArc.through(points)
    assert line.arc == geometry.arc_lengths(points) and line.arc == sorted(line.arc)
    # Clamped to the ends (the last one as a + (b - a): to rounding).
    assert line.point_at(-1.0) == points[0]
    assert line.point_at(line.total + 1.0) == pytest.approx(points[-1], abs=EPS)
    p = line.point_at(t * line.total)
    # On some segment: the triangle inequality is tight there.
    assert any(
        math.dist(a, p) + math.dist(p, b) <= math.dist(a, b) + 1e-9
        for a, b in itertools.pairwise(points)
    )
    assert math.hypot(*line.tangent_at(t * line.total)) > 0


# -- the planner ------------------------------------------------------------------------------


def test_the_planner_still_plans_the_golden_actions() -> None:
    """Every move of the catalogue subset of ``tests/_actions_golden.py``, byte for byte."""
    golden = _actions_golden.load()
    now = _actions_golden.compute()
    assert now.keys() == golden.keys()
    for key, moves in golden.items():
        assert len(now[key]) == len(moves), key
        for step, (new, old) in enumerate(zip(now[key], moves, strict=True)):
            assert new == old, f"{key} move {step}"
    # The subset exercises every builder, with and without bounds.
    kinds = {
        (json.loads(m)["kind"], json.loads(m).get("action") is not None)
        for moves in golden.values()
        for m in moves
    }
    assert {("reidemeister", True), ("node_deletion", True), ("cable_extraction", True)} <= kinds


def test_planned_node_deletions_name_the_holding_arm() -> None:
    for moves in _actions_golden.load().values():
        for text in moves:
            move = move_from_json(text)
            if isinstance(move, NodeDeletion):
                assert move.action is not None and move.hold_arm is not None
                held = getattr(move.action, move.hold_arm)
                assert (held.dx, held.dy) == (0.0, 0.0)
