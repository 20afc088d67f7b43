"""Simulator checks: physics stability, camera, arms, primitives and one closed-loop episode."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pybullet")

import knotgraph
from knotgraph import (
    ArmAction,
    BimanualAction,
    CableExtraction,
    NodeDeletion,
    PlannerState,
    plan_next_move,
)
from knotgraph_sim import (
    Executor,
    GroundTruthPerception,
    Robot,
    Scene,
    builtin_knot,
    run_episode,
)
from knotgraph_sim._episode import _check_extraction

pytestmark = pytest.mark.sim


def _scene(knot: str) -> Scene:
    scene = Scene()
    spec = builtin_knot(knot)
    scene.lay_curves(list(spec.curves), ["red", "white"])
    return scene


def test_two_cables_stay_apart_while_one_is_dragged_over_the_other() -> None:
    scene = _scene("twist2")
    try:
        assert scene.check_stability().ok
        robot = Robot(scene)
        worst: list[float] = []
        bad: list[object] = []

        def check() -> None:
            report = scene.check_stability()
            worst.append(report.min_clearance)
            if not report.ok:
                bad.append(report)

        executor = Executor(scene, robot, on_tick=check, tick_every=1)
        end = scene.centreline(scene.cable("b"))[-1]
        # Grasp b's end, lift it and drag it 6 cm across a, the other arm soft-pins a's end.
        a0 = scene.centreline(scene.cable("a"))[0]
        action = BimanualAction(
            right=ArmAction(float(end[0]), float(end[1]), 0.0, -0.02, -0.06, True),
            left=ArmAction(float(a0[0]), float(a0[1]), 0.0, 0.0, 0.0, False),
        )
        report = executor.execute(action)
        assert report.arms["right"].grasped
        assert not bad, bad[:3]
        assert min(worst) >= scene.clearance_tolerance
    finally:
        scene.close()


def test_camera_maps_workspace_points_to_the_pixels_that_see_them() -> None:
    scene = _scene("straight")
    try:
        seg = scene.render_segmentation()
        centres, _ = scene.link_frames(scene.cables[0])
        for k in (0, 10, 29):
            u, v = scene.camera.workspace_to_pixel(*centres[k])
            assert seg[round(v), round(u)] == scene.cables[0].links[k]
            x, y = scene.camera.pixel_to_workspace(u, v, centres[k][2])
            assert math.isclose(x, centres[k][0], abs_tol=1e-9)
            assert math.isclose(y, centres[k][1], abs_tol=1e-9)
        img = scene.render()
        assert img.shape == (480, 640, 3)
    finally:
        scene.close()


def test_arms_reach_the_workspace_corners_within_joint_limits() -> None:
    scene = Scene()
    try:
        robot = Robot(scene)
        b = scene.workspace.bounds
        for x, y in ((b.xmin, b.ymin), (b.xmax, b.ymax), (b.xmin, b.ymax), (0.0, 0.0)):
            for side in ("right", "left"):
                err = robot.command(side, np.array([x, y, 0.0025]), 0.7)
                assert err < 1e-3, (side, x, y, err)
        assert robot.command("right", np.array([*scene.workspace.p_term, 0.01]), 0.0) < 1e-3
    finally:
        scene.close()


def test_extraction_moves_a_lone_cable_into_the_termination_area() -> None:
    scene = _scene("straight")
    try:
        executor = Executor(scene, Robot(scene))
        config = GroundTruthPerception().observe(scene)
        state = PlannerState(reidemeister_done=True, termination_point=scene.workspace.p_term)
        move = plan_next_move(config, state=state)
        assert isinstance(move, CableExtraction) and move.action is not None
        executor.execute(move.action)
        assert not _check_extraction(scene, move.cable)
        assert scene.cable(move.cable).extracted
        assert GroundTruthPerception().observe(scene).cables == ()
    finally:
        scene.close()


def test_node_deletion_on_an_overhand_removes_a_crossing() -> None:
    scene = Scene()
    try:
        scene.lay_curves(list(builtin_knot("overhand").curves), ["red"])
        executor = Executor(scene, Robot(scene))
        perception = GroundTruthPerception()
        before = perception.observe(scene)
        state = PlannerState(reidemeister_done=True, termination_point=scene.workspace.p_term)
        move = plan_next_move(before, state=state)
        assert isinstance(move, NodeDeletion) and move.action is not None
        a = move.action
        executor.execute(
            a, hold_top=(a.right.dx == 0 and a.right.dy == 0, a.left.dx == 0 and a.left.dy == 0)
        )
        after = perception.observe(scene)
        assert after.crossing_count < before.crossing_count
        assert knotgraph.reduce(after).crossing_count < knotgraph.reduce(before).crossing_count
        assert scene.check_stability().ok
    finally:
        scene.close()


def test_closed_loop_episode_on_a_two_cable_twist(tmp_path: object) -> None:
    result = run_episode("twist2", seed=0, budget=8, record=str(tmp_path))
    assert result.success, result
    assert result.failure_mode is None
    assert result.total_actions >= 2
    assert result.gif is not None and result.strip is not None


def test_closed_loop_episode_on_a_catalogue_knot() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    names = [k for k in catalog.list_knots() if catalog.get(k).tier == 1]
    if not names:
        pytest.skip("the catalogue has no Tier 1 knot")
    result = run_episode(names[0], seed=0, budget=6)
    # The episode must end cleanly: a success or one of the paper's failure modes.
    assert result.success or result.failure_mode in {"A", "B", "C", "D"}, result
    assert result.total_actions >= 1


def test_import_without_pybullet_raises_a_clear_install_hint() -> None:
    code = (
        "import sys; sys.modules['pybullet'] = None\n"
        "from knotgraph.exceptions import MissingDependencyError\n"
        "try:\n    import knotgraph_sim\nexcept MissingDependencyError as e:\n"
        "    print('OK', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("OK") and "knotgraph[sim]" in out.stdout
