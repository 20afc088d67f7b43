"""Action-tuple geometry of Node Deletion and Cable Extraction, on hand-worked layouts (DESIGN §4).

Every expected number below is worked out by hand from the polylines, not read back from the
planner: arc lengths of straight pieces, the jaw spacing and the pull margin.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given

from knotgraph import (
    CableExtraction,
    Configuration,
    NodeDeletion,
    PlannerState,
    apply_move,
    from_polylines,
    plan_next_move,
    plan_next_move_hulk,
)
from knotgraph._geometry import CableArc
from knotgraph._moves import ArmAction
from knotgraph._planner import BOUND_MARGIN, MIN_GRASP_SPACING, PULL_MARGIN, _cable_path
from knotgraph.strategies import geometric_configurations

WIDE = (-0.3, -0.3, 0.3, 0.3)
AFTER_REIDEMEISTER = PlannerState(reidemeister_done=True)
# A straight cable on top, along the y axis through the origin.
TOP = np.array([[0.0, -0.07, 0.01], [0.0, 0.07, 0.01]])


def _two(low: list[list[float]], bounds: tuple[float, ...] = WIDE) -> Configuration:
    return from_polylines(
        [TOP, np.array(low, dtype=float)],
        names=["top", "low"],
        bounds=bounds,  # type: ignore[arg-type]
    )


def _hold_and_pull(move: NodeDeletion) -> tuple[ArmAction, ArmAction]:
    assert move.action is not None
    right, left = move.action
    if right.dx == 0 and right.dy == 0:
        return right, left
    return left, right


def test_pull_length_is_the_arc_to_the_free_end_plus_the_margin() -> None:
    # "low" runs under "top" along the x axis from x = -0.03 to x = 0.12; its end 1 is v_r.
    config = _two([[-0.03, 0.0, 0.0], [0.12, 0.0, 0.0]])
    move = plan_next_move_hulk(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, NodeDeletion)
    assert move.end.end == 1 and move.pull_segment == 0
    hold, pull = _hold_and_pull(move)
    assert (hold.x, hold.y, hold.dx, hold.dy, hold.grasp) == (0.0, 0.0, 0.0, 0.0, True)
    assert hold.theta == pytest.approx(0.0)  # jaws across the top cable (along y)
    # Grasp 2 cm from the crossing, on the side away from v_r: (-0.02, 0).
    assert (pull.x, pull.y) == pytest.approx((-0.02, 0.0))
    assert pull.theta == pytest.approx(math.pi / 2)
    # Arc from the grasp to the free end: 0.02 back to the crossing + 0.12 on to the end.
    assert (pull.dx, pull.dy) == pytest.approx((-(0.14 + PULL_MARGIN), 0.0))
    assert move.action is not None and move.action.left == pull  # the pull is left of the hold


def test_pull_grasp_walks_past_a_bend_until_it_is_the_jaw_spacing_from_the_hold() -> None:
    # From the crossing the pull side runs 10 mm left, 12 mm up, 5 mm right and 40 mm up to
    # end 0: 2 cm along, at (-0.01, 0.01), it is only 14.1 mm from the hold in the plane.
    config = _two(
        [
            [-0.005, 0.052, 0.0],
            [-0.005, 0.012, 0.0],
            [-0.01, 0.012, 0.0],
            [-0.01, 0.0, 0.0],
            [0.12, 0.0, 0.0],
        ]
    )
    move = plan_next_move_hulk(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, NodeDeletion) and move.end.end == 1
    hold, pull = _hold_and_pull(move)
    spacing = math.hypot(pull.x - hold.x, pull.y - hold.y)
    assert spacing >= MIN_GRASP_SPACING
    # The first point far enough out on the 12 mm leg is at y = 0.0112 (15 mm from the origin);
    # the walk goes in 1 mm steps, so it stops between there and 1 mm further.
    assert pull.x == pytest.approx(-0.01)
    assert 0.0112 <= pull.y <= 0.0123
    along = 0.01 + pull.y  # arc from the crossing to the grasp
    assert along >= MIN_GRASP_SPACING
    # Pull straight away from the hold, by the arc to end 1 (along + 0.12) plus the margin.
    length = math.hypot(pull.dx, pull.dy)
    assert length == pytest.approx(along + 0.12 + PULL_MARGIN)
    unit = np.array([pull.x - hold.x, pull.y - hold.y]) / spacing
    assert np.array([pull.dx, pull.dy]) / length == pytest.approx(unit)


def test_a_pull_grasp_never_walks_past_the_hold_on_its_own_cable() -> None:
    # One cable, end 1 (v_r) at x = 0.12: it runs left under the origin to (-0.01, 0), up
    # 10 mm, right 10 mm, and down over the origin to end 0 at (0, -0.07): a 4 cm loop whose
    # crossing HULK undoes. Walking from the crossing towards end 0 the 1.5 cm jaw spacing is
    # first reached past the hold's own pass, at (0, -0.015): a pull there would only tighten
    # the loop between the jaws. The grasp goes on the loop's farthest point, (-0.01, 0.01).
    cable = np.array(
        [
            [0.0, -0.07, 0.01],
            [0.0, 0.01, 0.01],
            [-0.01, 0.01, 0.005],
            [-0.01, 0.0, 0.0],
            [0.12, 0.0, 0.0],
        ]
    )
    config = from_polylines([cable], names=["loop"], bounds=WIDE)
    move = plan_next_move_hulk(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, NodeDeletion) and move.end.end == 1
    assert move.hold.cable == move.target.cable == "loop"
    hold, pull = _hold_and_pull(move)
    assert (hold.x, hold.y) == pytest.approx((0.0, 0.0))
    assert (pull.x, pull.y) == pytest.approx((-0.01, 0.01))
    # Straight away from the hold, by the arc to end 1 (0.01 down, 0.13 right) plus the margin.
    length = math.hypot(pull.dx, pull.dy)
    assert length == pytest.approx(0.14 + PULL_MARGIN)
    assert np.array([pull.dx, pull.dy]) / length == pytest.approx(np.array([-1.0, 1.0]) / 2**0.5)


def test_too_short_a_tail_is_pulled_out_from_the_free_ends_side() -> None:
    # The pull side (towards end 0) is 8 mm left and 10 mm up: too short for a second jaw.
    config = _two([[-0.008, 0.01, 0.0], [-0.008, 0.0, 0.0], [0.12, 0.0, 0.0]])
    move = plan_next_move_hulk(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, NodeDeletion)
    # The grasp goes on v_r's side and draws the short tail (end 0) out through the crossing.
    assert move.end.end == 0 and move.pull_segment == 1
    _, pull = _hold_and_pull(move)
    assert (pull.x, pull.y) == pytest.approx((0.02, 0.0))
    # Arc from the grasp to end 0: 0.02 + 0.008 + 0.01.
    assert (pull.dx, pull.dy) == pytest.approx((0.038 + PULL_MARGIN, 0.0))
    assert move.action is not None and move.action.right == pull
    after = apply_move(config, move)
    assert after.cable("low").passes == ()


def test_pull_is_shortened_inside_the_bounds_but_never_turned_back() -> None:
    # Bounds 5 cm left of the crossing: the pull towards -x stops BOUND_MARGIN inside them.
    config = _two([[-0.03, 0.0, 0.0], [0.12, 0.0, 0.0]], bounds=(-0.05, -0.1, 0.2, 0.1))
    move = plan_next_move_hulk(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, NodeDeletion)
    _, pull = _hold_and_pull(move)
    assert pull.x + pull.dx == pytest.approx(-0.05 + BOUND_MARGIN)
    assert pull.dx < 0 and pull.dy == 0.0


def _planned_node_deletions(config: Configuration) -> list[NodeDeletion]:
    """The Node Deletions with an action that IRON-MAN and HULK plan after the Reidemeister
    move (none where a planner plans something else)."""
    moves = [p(config, state=AFTER_REIDEMEISTER) for p in (plan_next_move, plan_next_move_hulk)]
    return [m for m in moves if isinstance(m, NodeDeletion) and m.action is not None]


def _arcs_at(line: CableArc, point: tuple[float, float]) -> list[float]:
    """Every arc position at which `line` passes through `point` (within 1e-9 m)."""
    out = []
    for k in range(1, len(line.points)):
        a, b = np.array(line.points[k - 1]), np.array(line.points[k])
        d = b - a
        t = float(np.clip(np.dot(np.array(point) - a, d) / max(float(np.dot(d, d)), 1e-24), 0, 1))
        if float(np.linalg.norm(a + t * d - np.array(point))) < 1e-9:
            out.append(line.arc[k - 1] + t * (line.arc[k] - line.arc[k - 1]))
    return out


@given(geometric_configurations(cables=(1, 2)))
def test_a_pull_grasp_on_the_holds_own_cable_lies_between_the_target_and_the_hold(
    config: Configuration,
) -> None:
    for move in _planned_node_deletions(config):
        assert move.action is not None
        if move.hold.cable != move.target.cable:
            continue
        path = _cable_path(config, move.target.cable)
        assert path is not None
        s_cross, s_hold = path.at_pass[move.target.index], path.at_pass[move.hold.index]
        sign = -1.0 if move.end.end == 1 else 1.0  # the pull side: away from the free end
        if sign * (s_hold - s_cross) <= 0:
            continue  # the hold's pass is on the free end's side: no loop to stay inside
        pull = move.action.left if move.hold_arm == "right" else move.action.right
        arcs = _arcs_at(path.line, (pull.x, pull.y))
        assert arcs, "the pull grasp lies on its cable"
        assert any(sign * (s - s_cross) > 0 and sign * (s_hold - s) > 0 for s in arcs)


@given(geometric_configurations(cables=(1, 3)))
def test_node_deletion_holds_at_the_crossing_and_pulls_away_inside_the_bounds(
    config: Configuration,
) -> None:
    for move in _planned_node_deletions(config):
        assert config.geometry is not None and config.geometry.bounds is not None
        b = config.geometry.bounds
        hold, pull = _hold_and_pull(move)
        assert (hold.x, hold.y) == config.geometry.crossings[move.crossing]
        assert move.pull_segment == (
            move.target.index if move.end.end == 1 else move.target.index + 1
        )
        # Away from the hold (or not at all where the grasp is already at the bounds).
        assert (pull.x - hold.x) * pull.dx + (pull.y - hold.y) * pull.dy >= 0
        gx, gy = pull.x + pull.dx, pull.y + pull.dy
        eps = 1e-9
        assert pull.dx == 0 or b.xmin + BOUND_MARGIN - eps <= gx <= b.xmax - BOUND_MARGIN + eps
        assert pull.dy == 0 or b.ymin + BOUND_MARGIN - eps <= gy <= b.ymax - BOUND_MARGIN + eps
        # Never longer than the cable plus the margin.
        assert config.geometry.edges is not None
        length = 0.0
        for line in config.geometry.edges[config.cable_position(move.cable)]:
            assert line is not None
            length += sum(math.dist(p, q) for p, q in itertools.pairwise(line))
        assert math.hypot(pull.dx, pull.dy) <= length + PULL_MARGIN + 1e-9


def test_extraction_of_the_last_cable_pins_nothing() -> None:
    # One cable in a U, its ends 6 mm apart: pinning its own other end would meet the grasp.
    u = np.array(
        [[0.0, 0.003, 0], [-0.05, 0.003, 0], [-0.053, 0.0, 0], [-0.05, -0.003, 0], [0, -0.003, 0]]
    )
    config = from_polylines([u], bounds=(-0.15, -0.1, 0.15, 0.1))
    move = plan_next_move(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, CableExtraction) and move.action is not None
    assert move.pin_end is None
    rest = move.action.left
    assert (rest.x, rest.y) == pytest.approx((-0.15 + BOUND_MARGIN, 0.0))
    assert (rest.dx, rest.dy, rest.grasp) == (0.0, 0.0, False)
    assert move.action.right.grasp


def test_extraction_pin_keeps_the_jaw_spacing_from_the_grasp() -> None:
    bounds = (-0.15, -0.1, 0.15, 0.1)
    # Cable b's free end lies 8 mm from cable a's grasped end (0.05, 0): the pin moves along b.
    a = np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.0]])
    b = np.array([[0.05, 0.008, 0.0], [0.05, 0.08, 0.0]])
    config = from_polylines([a, b], names=["a", "b"], bounds=bounds)
    move = plan_next_move(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, CableExtraction) and move.action is not None
    assert move.cable == "a" and move.pin_end is not None and move.pin_end.cable == "b"
    grasp, pin = move.action
    assert (grasp.x, grasp.y) == (0.05, 0.0)
    # On b, the first point 15 mm from the grasp: (0.05, 0.015), within the 1 mm walk step.
    assert pin.x == pytest.approx(0.05)
    assert 0.015 <= pin.y <= 0.016 + 1e-9
    assert not pin.grasp and (pin.dx, pin.dy) == (0.0, 0.0)
    # A pin already far enough away stays on the end.
    far = np.array([[-0.12, 0.05, 0.0], [-0.06, 0.08, 0.0]])
    config = from_polylines([a, far], names=["a", "b"], bounds=bounds)
    move = plan_next_move(config, state=AFTER_REIDEMEISTER)
    assert isinstance(move, CableExtraction) and move.action is not None
    assert move.action.left[:2] == (-0.12, 0.05)
