"""The tools of issue #14 item 3: jaws that are collision bodies and grasps that close on what
is between them.

Closed jaws swept through a cable push it aside (the former tools, which touch nothing, pass
through it, which the first test is seen to reject); a grasp centred on a cable takes it, one
beside it misses; jaws that go for a cable under another close on both (a wedge); two arms sent
to one point end the episode with failure B.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("pybullet")

from knotgraph import ArmAction, BimanualAction
from knotgraph_sim import (
    CableBody,
    Decision,
    FailureMode,
    PhysicsParams,
    Robot,
    Scene,
    run_episode,
)
from knotgraph_sim._geometry import planar_feet, segment_distances, segments_enter_box
from knotgraph_sim._primitives import JAW_REACH, ExecutionPlan, Executor
from knotgraph_sim._scene import CABLE_RADIUS, FORMER_PHYSICS

pytestmark = pytest.mark.sim

STRAIGHT = np.array([[-0.075, 0.0, CABLE_RADIUS], [0.075, 0.0, CABLE_RADIUS]])


def _sweep_closed_jaws_across(physics: PhysicsParams) -> float:
    """Sweep the right arm's closed jaws 2 cm across a straight cable lying along x; how far
    (m) the cable's middle moved along the sweep."""
    scene = Scene(physics=physics)
    try:
        cable = scene.add_cable("a", STRAIGHT)
        scene.settle(max_time=0.5)
        robot = Robot(scene)
        mid = len(cable.links) // 2
        before = scene.link_frames(cable)[0][mid]
        robot.arm("right").set_jaw(0.0)
        start = np.array([before[0], -0.01, CABLE_RADIUS])
        for k in range(61):  # 2 cm at 6 cm/s, one control tick (4 steps) at a time
            robot.command("right", start + np.array([0.0, 0.02 * k / 60, 0.0]), 0.0)
            scene.step(4)
        return float(scene.link_frames(cable)[0][mid][1] - before[1])
    finally:
        scene.close()


def test_closed_jaws_swept_across_a_cable_push_it_along() -> None:
    assert _sweep_closed_jaws_across(PhysicsParams()) > 0.005


def test_the_former_tools_pass_through_the_cable() -> None:
    assert abs(_sweep_closed_jaws_across(FORMER_PHYSICS)) < 0.001


def _grasp(scene: Scene, x: float, y: float, cable: str | None = None) -> tuple[bool, bool, str]:
    """Close the right arm's jaws at (x, y) (no refinement, the left arm idle): whether it
    grasped, whether it wedged, and the grasped cable's name."""
    executor = Executor(scene, Robot(scene))
    action = BimanualAction(
        right=ArmAction(x, y, np.pi / 2, 0.0, 0.0, True),
        left=ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True),
    )
    plan = ExecutionPlan(action, refiner=None, idle=frozenset({"left"}), cables=(cable, None))
    report = executor.execute(plan).arms["right"]
    return report.grasped, report.wedged, report.grasped_cable or ""


@pytest.mark.parametrize(("offset", "grasped"), [(0.0, True), (0.002, True), (0.008, False)])
def test_a_grasp_takes_the_cable_between_the_jaws_and_misses_one_beside_them(
    offset: float, grasped: bool
) -> None:
    scene = Scene()
    try:
        scene.add_cable("a", STRAIGHT)
        scene.settle(max_time=0.5)
        # theta = pi / 2: the jaws close along y, across the cable.
        assert _grasp(scene, 0.01, offset)[0] is grasped
    finally:
        scene.close()


def test_jaws_going_for_a_cable_under_another_close_on_both() -> None:
    scene = Scene()
    try:
        scene.add_cable("a", STRAIGHT)
        over = np.array([[0.0, -0.07, 3 * CABLE_RADIUS], [0.0, 0.07, 3 * CABLE_RADIUS]])
        scene.add_cable("b", over, colour="white")
        scene.settle(max_time=0.5)
        # Across a (along y): cable b, lying over a at the origin, runs between the jaws too.
        grasped, wedged, name = _grasp(scene, 0.0, 0.0, cable="a")
        assert grasped and wedged and name == "a"
    finally:
        scene.close()


def test_two_arms_sent_to_one_point_are_failure_b() -> None:
    here = ArmAction(0.01, 0.0, 0.0, 0.0, 0.0, True)
    result = run_episode(
        "straight",
        budget=2,
        policy=lambda observation: Decision("node_deletion", BimanualAction(here, here)),
    )
    assert result.failure_mode == FailureMode.JAW_COLLISION


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.floats(-2.0, 2.0), min_size=6, max_size=6),
    st.lists(st.floats(0.05, 1.0), min_size=3, max_size=3),
)
def test_segments_enter_box_agrees_with_dense_sampling(
    ends: list[float], size: list[float]
) -> None:
    a, b = np.array([ends[:3]]), np.array([ends[3:]])
    lo, hi = -np.array(size), np.array(size)
    hit = bool(segments_enter_box(a, b, lo, hi)[0])
    points = a + np.linspace(0.0, 1.0, 20001)[:, None] * (b - a)  # spacing below 4e-4
    margin = 1e-3
    if np.all((points >= lo + margin) & (points <= hi - margin), axis=1).any():
        assert hit
    if not np.all((points >= lo - margin) & (points <= hi + margin), axis=1).any():
        assert not hit


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_planar_feet_are_the_nearest_points_of_the_segments(xs: list[float]) -> None:
    # One helper serves the grasp height and LOKI's refinement: check it against sampling.
    point, start, direction = np.array(xs[:2]), np.array(xs[2:4]), np.array(xs[4:])
    t = float(planar_feet(point, start[None], direction[None])[0])
    assert 0.0 <= t <= 1.0
    samples = start + np.linspace(0.0, 1.0, 4001)[:, None] * direction
    nearest = float(np.linalg.norm(samples - point, axis=1).min())
    assert np.linalg.norm(start + t * direction - point) <= nearest + 1e-9


def test_jaw_collisions_must_be_a_bool() -> None:
    from knotgraph.exceptions import InvalidArgumentError

    with pytest.raises(InvalidArgumentError, match="jaw_collisions"):
        PhysicsParams(jaw_collisions=1)  # type: ignore[arg-type]


def test_held_links_are_exempt_from_the_holding_jaws_until_they_are_lifted_away() -> None:
    scene = Scene()
    try:
        cable = scene.add_cable("a", STRAIGHT)
        scene.settle(max_time=0.5)
        robot = Robot(scene)
        mid = cable.links[15]
        robot.hold_off("right", [mid])
        assert robot.exempt["right"] == set(cable.links[14:17])
        robot.let_go("right")
        assert robot.exempt["right"] == set()
        arm = robot.arm("right")
        # Jaws and cable links are in colliding groups: nothing else keeps them apart.
        info = p.getCollisionShapeData(arm.body, arm.jaw_links[0], physicsClientId=scene.client)
        assert info, "the jaws have collision shapes"
    finally:
        scene.close()


def _axis_gap(scene: Scene, a: CableBody, b: CableBody) -> float:
    """The smallest distance (m) between a link axis of cable `a` and one of cable `b`."""
    a0, a1 = scene.link_segments(a)
    b0, b1 = scene.link_segments(b)
    n, m = len(a0), len(b0)
    d = segment_distances(
        np.repeat(a0, m, axis=0), np.repeat(a1, m, axis=0), np.tile(b0, (n, 1)), np.tile(b1, (n, 1))
    )
    return float(d.min())


def _press_a_strand_against_a_fixed_one(physics: PhysicsParams) -> float:
    """Sweep closed jaws across cable a towards cable b, lying beside a and fixed in place; the
    smallest distance between the two cables' axes, in diameters, during the sweep."""
    scene = Scene(physics=physics)
    try:
        a = scene.add_cable("a", STRAIGHT)
        b = scene.add_cable("b", STRAIGHT + np.array([0.0, 0.0055, 0.0]), colour="white")
        c = scene.client
        for link in b.links:  # cable b is immovable: cable a is trapped between it and a jaw
            pos = p.getBasePositionAndOrientation(link, physicsClientId=c)[0]
            p.createConstraint(
                link, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos, physicsClientId=c
            )
        scene.settle(max_time=0.3)
        robot = Robot(scene)
        robot.arm("right").set_jaw(0.0)
        start = np.array([0.0, -0.008, CABLE_RADIUS])
        closest = np.inf
        for k in range(61):  # 2 cm at 6 cm/s: far past where cable a can go
            robot.command("right", start + np.array([0.0, 0.02 * k / 60, 0.0]), np.pi / 2)
            scene.step(4)
            closest = min(closest, _axis_gap(scene, a, b))
        return closest / (2 * CABLE_RADIUS)
    finally:
        scene.close()


def test_compliant_jaws_do_not_press_a_trapped_strand_through_another() -> None:
    assert _press_a_strand_against_a_fixed_one(PhysicsParams()) > 0.6


def test_rigid_jaws_press_a_trapped_strand_through_another() -> None:
    assert _press_a_strand_against_a_fixed_one(PhysicsParams(jaw_stiffness=None)) < 0.5


def test_a_wedged_strand_slips_out_instead_of_stretching_its_anchored_cable() -> None:
    """Jaws closing on cable a under cable b pinch b (a wedge) and carry it home on their
    retreat; with b's end 1 fixed to the stage, the pinch lets b go once its tension passes the
    grasp's force, instead of stretching it the whole way home."""
    scene = Scene()
    try:
        scene.add_cable("a", STRAIGHT)
        over = np.array([[0.0, -0.07, 3 * CABLE_RADIUS], [0.0, 0.07, 3 * CABLE_RADIUS]])
        b = scene.add_cable("b", over, colour="white")
        scene.settle(max_time=0.5)
        c = scene.client
        end = b.links[-1]
        pos = p.getBasePositionAndOrientation(end, physicsClientId=c)[0]
        p.createConstraint(
            end, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], pos, physicsClientId=c
        )
        strains = [0.0]
        executor = Executor(
            scene, Robot(scene), on_tick=lambda: strains.append(scene.strain(b)), tick_every=1
        )
        action = BimanualAction(
            right=ArmAction(0.0, 0.0, np.pi / 2, 0.0, 0.0, True),
            left=ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True),
        )
        plan = ExecutionPlan(action, refiner=None, idle=frozenset({"left"}), cables=("a", None))
        right = executor.execute(plan).arms["right"]
        assert right.wedged and right.wedge_slipped
        assert executor.wedged_arms == []
        # Slipped near 1 N over EA = 20 N (5 %), plus a tick's overshoot at the travel speed.
        assert max(strains) < 0.1, max(strains)
    finally:
        scene.close()


@pytest.mark.parametrize("former", [False, True])
def test_a_grasp_takes_the_named_cables_strand_nearest_the_jaws_centre(former: bool) -> None:
    """Of the named cable's links between the jaws, the one whose axis passes nearest the jaws'
    centre in the plane is grasped first, not the highest (at a self-crossing the cable's upper
    strand crosses the jaws' box: overhand seed 1107 repeated its Node Deletion 19 times with
    both arms on the upper strand's link); a link the other arm holds comes last. The former
    tools, kept to compare against, take the highest of the named cable's links."""
    scene = Scene(physics=FORMER_PHYSICS if former else PhysicsParams())
    try:
        cable = scene.add_cable("a", STRAIGHT)
        b = scene.add_cable("b", STRAIGHT + np.array([0.0, 0.02, 0.0]), colour="white")
        scene.settle(max_time=0.3)
        robot = Robot(scene)
        executor = Executor(scene, robot)
        centres = scene.link_frames(cable)[0]
        near, far = cable.links[5], cable.links[8]
        robot.tips["left"].place(centres[5] + np.array([0.0, 0.0, 0.003]), (0.0, 0.0, 0.0, 1.0))
        # Given highest first, as the jaws report them: far (raised) above near, b's on top.
        touched = [(0.009, b.links[5]), (0.0075, far), (0.0025, near)]
        first = [far, near] if former else [near, far]
        assert [t[1] for t in executor._aimed("left", touched, "a")] == [*first, b.links[5]]
        robot.tips["right"].attach(near, 1.0)
        assert [t[1] for t in executor._aimed("left", touched, "a")] == [far, near, b.links[5]]
    finally:
        scene.close()


def _put_a_strand_down_on_another(executor_cls: type[Executor] = Executor) -> float:
    """Carry cable a by its middle (lying along x at y = 3 cm) onto cable b (along x at y = 0)
    and put it down there; the smallest distance between the two cables' axes during the
    action, in diameters."""
    scene = Scene()
    try:
        a = scene.add_cable("a", STRAIGHT + np.array([0.0, 0.03, 0.0]))
        b = scene.add_cable("b", STRAIGHT, colour="white")
        scene.settle(max_time=0.3)
        closest = [np.inf]

        def watch() -> None:
            closest[0] = min(closest[0], _axis_gap(scene, a, b))

        executor = executor_cls(scene, Robot(scene), on_tick=watch, tick_every=1)
        action = BimanualAction(
            right=ArmAction(0.0, 0.03, np.pi / 2, 0.0, -0.03, True),
            left=ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True),
        )
        plan = ExecutionPlan(action, refiner=None, idle=frozenset({"left"}), cables=("a", None))
        assert executor.execute(plan).arms["right"].grasped
        return closest[0] / (2 * CABLE_RADIUS)
    finally:
        scene.close()


def test_a_strand_put_down_over_another_cable_lands_on_it() -> None:
    assert _put_a_strand_down_on_another() > 0.75


class _LowerToTheGraspHeight(Executor):
    """The former release: the tool goes down to the height it grasped at, wherever it is."""

    def _put_down_height(self, side: str, height: float) -> float:
        return height


def test_a_strand_lowered_to_its_grasp_height_is_pressed_into_the_cable_under_it() -> None:
    assert _put_a_strand_down_on_another(_LowerToTheGraspHeight) < 0.75


TENT = np.array(
    [
        [-0.075, 0.0, CABLE_RADIUS],
        [-0.02, 0.0, CABLE_RADIUS],
        [0.0, 0.0, 0.0145],
        [0.02, 0.0, CABLE_RADIUS],
        [0.075, 0.0, CABLE_RADIUS],
    ]
)
"""Cable a held up at its middle, 14.5 mm above the stage, its strands hanging to the stage
within 2 cm either side (as a lifted cable hangs from the jaws)."""


def _held_up_over_another(executor_cls: type[Executor]) -> tuple[Scene, Executor, int, int]:
    """`TENT` held by the right tool at its highest link, over cable b lying across it two
    links from the jaws: beside them, not under them. Returns the scene, an executor, and the
    held link's and the link over b's index in cable a."""
    scene = Scene()
    a = scene.add_cable("a", TENT)
    centres = scene.link_frames(a)[0]
    held = int(np.argmax(centres[:, 2]))
    over = held + 2
    x = centres[over, 0]
    scene.add_cable("b", np.array([[x, -0.075, CABLE_RADIUS], [x, 0.075, CABLE_RADIUS]]))
    executor = executor_cls(scene, Robot(scene))
    tip = executor.robot.tips["right"]
    tip.place(centres[held], (0.0, 0.0, 0.0, 1.0))
    tip.attach(a.links[held], 1.0)
    return scene, executor, held, over


class _StopOverWhatIsUnderTheJaws(Executor):
    """The former put-down: on the highest other strand within :data:`JAW_REACH` of the jaws."""

    def _put_down_height(self, side: str, height: float) -> float:
        grasp = self.robot.tips[side].grasp
        assert grasp is not None
        cable = self.scene.owner(grasp[1])
        i = cable.links.index(grasp[1])
        strand = set(cable.links[max(0, i - 3) : i + 4])
        here = self.robot.tips[side].pose()[0]
        under = [z for z, b in self.robot.links_near(here, JAW_REACH, here[2]) if b not in strand]
        return max(height, under[0] + 2 * CABLE_RADIUS) if under else height


@pytest.mark.parametrize("executor_cls", [Executor, _StopOverWhatIsUnderTheJaws])
def test_a_strand_put_down_beside_the_jaws_stays_a_diameter_above_the_cable_under_it(
    executor_cls: type[Executor],
) -> None:
    """Put down where the strand hangs from the tool, the link two from the grasp (over
    cable b, which is not under the jaws) ends at least a diameter above b's axis. Stopping on
    what lies under the jaws alone pressed such a link through its own cable's strand (HULK's
    three-cable carrick bend seed 5, a close of 0.40 of a diameter)."""
    scene, executor, held, over = _held_up_over_another(executor_cls)
    try:
        centres = scene.link_frames(scene.cable("a"))[0]
        assert centres[over, 2] > 0.007  # the strand hangs: the link over b is well up
        floor = executor._put_down_height("right", CABLE_RADIUS)
        put_down = centres[over, 2] - (centres[held, 2] - floor)
        enough = put_down >= CABLE_RADIUS + 2 * CABLE_RADIUS - 1e-9
        assert enough == (executor_cls is Executor), (floor, put_down)
    finally:
        scene.close()
