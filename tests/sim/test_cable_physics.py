"""The cable and grasp model of issue #14: bounded stretch, a tension the jaws feel, slipping.

A straight cable on the stage, end 0 held by the left jaws, end 1 pulled away by the right: a
cable that behaves like an elastic hair-tie (``EA`` = 20 N) held by jaws that give at 1 N
stretches by at most a few per cent, the pulling arm stops for tension, and past the grasp's
force the grasp slips. The former physics (one PyBullet step per step, the lag rule) stretches
the same cable by a quarter, which the first test is seen to reject.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pybullet as p
import pytest

pytest.importorskip("pybullet")

from knotgraph import ArmAction, BimanualAction
from knotgraph.exceptions import InvalidActionError, InvalidArgumentError
from knotgraph_sim import Episode, PhysicsParams, Robot, Scene, ToolTip
from knotgraph_sim._geometry import joint_bends
from knotgraph_sim._primitives import ActionReport, ExecutionPlan, Executor
from knotgraph_sim._scene import FORMER_PHYSICS

pytestmark = pytest.mark.sim


def _pull_held_cable(physics: PhysicsParams, pull: float = 0.04) -> tuple[ActionReport, float]:
    """Hold a straight cable's end 0, pull end 1 away by `pull` (m); the report and the largest
    strain the cable reached."""
    scene = Scene(physics=physics)
    try:
        cable = scene.add_cable("a", np.array([[-0.06, 0.0, 0.0025], [0.09, 0.0, 0.0025]]))
        scene.settle(max_time=1.0)
        centre = scene.link_frames(cable)[0]
        hold, grab = centre[1], centre[-2]
        worst = [0.0]
        executor = Executor(
            scene, Robot(scene), on_tick=lambda: worst.append(scene.strain(cable)), tick_every=1
        )
        action = BimanualAction(
            right=ArmAction(float(grab[0]), float(grab[1]), np.pi / 2, pull, 0.0, True),
            left=ArmAction(float(hold[0]), float(hold[1]), np.pi / 2, 0.0, 0.0, True),
        )
        report = executor.execute(ExecutionPlan(action))
        return report, max(worst)
    finally:
        scene.close()


def test_a_pulled_cable_held_at_its_other_end_stops_for_tension_before_it_stretches() -> None:
    report, strain = _pull_held_cable(PhysicsParams())
    right = report.arms["right"]
    assert right.grasped and report.arms["left"].grasped
    assert right.tension_stop
    assert PhysicsParams().tension_stop is not None
    # Stopped near 0.3 N (1.5 %); a tick's overshoot at the pull speed is about 1 %.
    assert 0.3 <= right.max_tension <= PhysicsParams().grasp_max_force
    assert strain < 0.04


def test_a_hold_that_feels_the_tension_stop_stops_the_pull(monkeypatch: pytest.MonkeyPatch) -> None:
    # The pulling arm made blind to its own tension: as where it pulls another cable that drags
    # the held one through a knot. The hold's tension alone must stop the pull before the hold
    # slips (a hold letting go of a stretched chain at once whips it through other strands).
    feels = Executor._tension
    monkeypatch.setattr(
        Executor, "_tension", lambda self, side: 0.0 if side == "right" else feels(self, side)
    )
    report, strain = _pull_held_cable(PhysicsParams())
    right, left = report.arms["right"], report.arms["left"]
    assert left.tension_stop and not left.slipped and left.grasped
    assert not right.tension_stop
    assert strain < 0.04


def test_the_former_physics_stretches_the_held_cable() -> None:
    _, strain = _pull_held_cable(FORMER_PHYSICS)
    assert strain > 0.15


def test_a_grasp_slips_past_its_force_instead_of_stretching_the_cable() -> None:
    # A stop above the grasp's force: the arm keeps pulling, the jaws let go at 1 N.
    report, strain = _pull_held_cable(PhysicsParams(tension_stop=5.0))
    slipped = [s for s, arm in report.arms.items() if arm.slipped]
    assert slipped, report.arms
    assert strain < 0.1


def test_a_free_cable_dragged_at_the_pull_speed_stays_near_its_rest_length() -> None:
    scene = Scene()
    try:
        cable = scene.add_cable("a", np.array([[-0.075, 0.0, 0.0025], [0.075, 0.0, 0.0025]]))
        scene.settle(max_time=1.0)
        tip = Robot(scene).tips["right"]
        c = scene.client
        pos = np.array(p.getBasePositionAndOrientation(cable.links[-1], physicsClientId=c)[0])
        tip.place(pos, (0.0, 0.0, 0.0, 1.0))
        tip.attach(cable.links[-1], 1.0)
        strains = []
        for _ in range(40):  # 4 cm at 9 cm/s, one control tick at a time
            pos = pos + np.array([0.09 * 4 / 240, 0.0, 0.0])
            tip.place(pos, (0.0, 0.0, 0.0, 1.0))
            scene.step(4)
            strains.append(scene.strain(cable))
        # Friction drag over 20 N of EA: about 0.1 % for a real hair-tie; 8.6 % at one sub-step.
        assert max(strains[20:]) < 0.01
        assert PhysicsParams().axial_stiffness * max(strains[20:]) < PhysicsParams().tension_stop
    finally:
        scene.close()


def test_strain_of_a_link_range() -> None:
    scene = Scene()
    try:
        cable = scene.add_cable("a", np.array([[-0.075, 0.0, 0.0025], [0.075, 0.0, 0.0025]]))
        assert scene.strain(cable) == pytest.approx(0.0, abs=1e-9)
        # Pull the last link 3 mm off its joint: only ranges that contain that joint see it.
        last = cable.links[-1]
        pos, orn = p.getBasePositionAndOrientation(last, physicsClientId=scene.client)
        p.resetBasePositionAndOrientation(
            last, [pos[0] + 0.003, pos[1], pos[2]], orn, physicsClientId=scene.client
        )
        n = len(cable.links)
        assert scene.strain(cable) == pytest.approx(0.003 / (n * cable.segment_length), rel=1e-6)
        assert scene.strain(cable, 0, n - 1) == pytest.approx(0.0, abs=1e-9)
        assert scene.strain(cable, n - 2) == pytest.approx(0.003 / (2 * cable.segment_length))
        assert scene.strain(cable, n - 1) == 0.0
    finally:
        scene.close()


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("sub_steps", 0),
        ("sub_steps", 17),
        ("sub_steps", 2.0),
        ("sub_steps", True),
        ("axial_stiffness", 0.0),
        ("axial_stiffness", float("nan")),
        ("tension_stop", -1.0),
        ("tension_stop", float("inf")),
    ],
)
def test_physics_params_reject_bad_values(field: str, value: object) -> None:
    with pytest.raises(InvalidArgumentError, match=field):
        PhysicsParams(**{field: value})  # type: ignore[arg-type]


def test_episode_takes_physics_params_only() -> None:
    with pytest.raises(InvalidActionError, match="physics must be a PhysicsParams"):
        Episode("straight", physics={"sub_steps": 2})  # type: ignore[arg-type]
    episode = Episode("straight", physics=PhysicsParams(sub_steps=2))
    try:
        episode.reset()
        assert episode.scene is not None and episode.scene.physics.sub_steps == 2
    finally:
        episode.close()


def _fold_after_a_second(
    physics: PhysicsParams, fold: float = 160.0, *, grasped: bool = False
) -> float:
    """A two-link cable (1.5 g a link) laid folded by `fold` degrees at its joint, its second
    link held by closed jaws where `grasped`: the fold (degrees) after a second on the stage."""
    scene = Scene(physics=replace(physics, links_per_cable=2))
    try:
        turn, h = np.radians(180.0 - fold), 0.0026
        corner = [
            [0.0, 0.0, h],
            [0.02, 0.0, h],
            [0.02 - 0.02 * np.cos(turn), 0.02 * np.sin(turn), h],
        ]
        cable = scene.add_cable("a", np.array(corner))
        if grasped:
            jaws = ToolTip(scene)
            position, orientation = p.getBasePositionAndOrientation(cable.links[1])
            jaws.place(np.array(position), orientation)
            jaws.attach(cable.links[1], PhysicsParams().grasp_max_force)
            assert scene.clamped == {cable.links[1]}
        for _ in range(20):
            scene.step(12)
            assert scene.check_stability().ok
        (bend,) = joint_bends(scene.centreline(cable))
        return float(np.degrees(bend))
    finally:
        scene.close()


def test_a_joint_folded_past_the_bend_limit_opens() -> None:
    # The table's friction holds a 160 degree fold against the plain bending spring (1e-5 N m /
    # rad); the limit's stiffening spring opens it (HULK carrick_bend 1008 folded 180 degrees).
    limit = PhysicsParams().bend_limit
    assert limit is not None
    assert _fold_after_a_second(PhysicsParams(bend_limit=None)) > 140.0
    assert _fold_after_a_second(PhysicsParams()) < np.degrees(limit)


def test_a_joint_next_to_a_grasp_keeps_the_bend_the_jaws_hold() -> None:
    # Closed jaws set the bend at their edge; against them the limit's spring jittered and
    # folded the cable at the jaws (figure-eight 1006's opening pull, a referee event).
    assert _fold_after_a_second(PhysicsParams(), grasped=True) > 140.0


def test_the_bend_limit_is_an_angle_below_a_half_turn() -> None:
    for bad in (0.0, -1.0, np.pi, 4.0, True, "1"):
        with pytest.raises(InvalidArgumentError, match="bend_limit"):
            PhysicsParams(bend_limit=bad)  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="bend_limit_stiffness"):
        PhysicsParams(bend_limit_stiffness=0.0)
