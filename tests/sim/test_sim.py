"""Simulator checks: physics stability, camera, arms, primitives and one closed-loop episode."""

from __future__ import annotations

import itertools
import logging
import math
import re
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
from knotgraph.actions import BOUND_MARGIN, MIN_GRASP_SPACING, PULL_MARGIN
from knotgraph.exceptions import InvalidActionError
from knotgraph_sim import (
    CABLE_LENGTH,
    CABLE_RADIUS,
    Decision,
    ExecutionPlan,
    Executor,
    GroundTruthPerception,
    PhysicsParams,
    Robot,
    Scene,
    Workspace,
    builtin_knot,
    loki_refine,
    run_episode,
)
from knotgraph_sim._adapt import arm_cables, idle_arms
from knotgraph_sim._knots import resolve_knot
from knotgraph_sim._referee import referee_extractions
from knotgraph_sim._robot import JAW_RADIUS
from knotgraph_sim._scene import _height_scale
from knotgraph_sim.cli import _jobs, bench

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
        report = executor.execute(ExecutionPlan(action))
        assert report.arms["right"].grasped
        assert not bad, bad[:3]
        assert min(worst) >= scene.clearance_tolerance
    finally:
        scene.close()


def _tail_angle(line: np.ndarray) -> float:
    """Angle (degrees) between a centreline's first and last five segments."""
    a, b = line[5, :2] - line[0, :2], line[-1, :2] - line[-6, :2]
    return math.degrees(math.acos(float(a @ b) / float(np.linalg.norm(a) * np.linalg.norm(b))))


@pytest.mark.parametrize(("stiffness", "low", "high"), [(0.0, 89.0, 91.0), (1e-5, 0.0, 45.0)])
def test_bending_stiffness_unbends_a_cable_stably(
    stiffness: float, low: float, high: float
) -> None:
    # An L-shaped cable on a frictionless stage: only the joint springs can open it.
    params = PhysicsParams(
        bending_stiffness=stiffness,
        twisting_stiffness=0.67 * stiffness,
        table_friction=0.0,
        cable_friction=0.0,
        rolling_friction=0.0,
    )
    scene = Scene(physics=params)
    try:
        corner = np.array([[-0.075, 0.0, 0.0026], [0.0, 0.0, 0.0026], [0.0, 0.075, 0.0026]])
        cable = scene.add_cable("a", corner)
        for _ in range(60):
            scene.step(4)
            assert scene.check_stability().ok
        assert low <= _tail_angle(scene.centreline(cable)) <= high
    finally:
        scene.close()


def test_a_laid_knot_keeps_its_crossings_with_the_default_stiffness() -> None:
    assert PhysicsParams().bending_stiffness > 0
    spec = resolve_knot("square_knot", 0)
    scene = Scene()
    try:
        scene.lay_curves(list(spec.curves), ["red", "white"])
        laid = knotgraph.reduce(GroundTruthPerception().observe(scene)).crossing_count
        assert laid == 4
        for _ in range(60):
            scene.step(8)
            assert scene.check_stability().ok
        assert knotgraph.reduce(GroundTruthPerception().observe(scene)).crossing_count == laid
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


def _lone_extraction(scene: Scene) -> tuple[Executor, CableExtraction, BimanualAction]:
    """The executor and the planned Cable Extraction of a scene's one straight cable."""
    executor = Executor(scene, Robot(scene))
    config = GroundTruthPerception().observe(scene)
    state = PlannerState(reidemeister_done=True, termination_point=scene.workspace.p_term)
    move = plan_next_move(config, state=state)
    assert isinstance(move, CableExtraction) and move.action is not None
    return executor, move, move.action


def test_extraction_moves_a_lone_cable_into_the_termination_area() -> None:
    scene = _scene("straight")
    try:
        executor, move, action = _lone_extraction(scene)
        executor.execute(ExecutionPlan(action))
        assert not referee_extractions(scene)
        assert scene.cable(move.cable).extracted
        assert GroundTruthPerception().observe(scene).cables == ()
    finally:
        scene.close()


@pytest.mark.parametrize("stop_at", [2, None])
def test_a_pull_guard_stops_the_pull_where_it_says_so(stop_at: int | None) -> None:
    from knotgraph_sim._primitives import GUARD_EVERY

    scene = _scene("straight")
    try:
        executor, move, action = _lone_extraction(scene)
        calls: list[int] = []

        def guard() -> bool:
            calls.append(1)
            return len(calls) == stop_at

        grip = np.array([action.right.x, action.right.y])
        rep = executor.execute(ExecutionPlan(action, pull_guard=guard))
        pulled = math.hypot(action.right.dx, action.right.dy)
        if stop_at is None:  # never stopped: called every GUARD_EVERY metres, and extracted
            assert not rep.guard_stop
            assert abs(len(calls) - pulled / GUARD_EVERY) <= 1.0
            assert not referee_extractions(scene)
            assert scene.cable(move.cable).extracted
        else:  # stopped after two checks: the end moved about 4 cm of the pull, not all of it
            assert rep.guard_stop and len(calls) == stop_at
            line = scene.centreline(scene.cable(move.cable))
            moved = min(float(np.linalg.norm(end[:2] - grip)) for end in (line[0], line[-1]))
            assert moved < pulled - 0.05
            assert not referee_extractions(scene) and not scene.cable(move.cable).extracted
    finally:
        scene.close()


def test_extraction_soft_pin_holds_only_the_pinned_cable() -> None:
    # Cable a is extracted; cable b's end, which the other arm soft-pins, lies 4 mm beside a.
    scene = Scene()
    try:
        pinned: list[int] = []
        scene.add_cable("a", np.array([[-0.07, 0.0, 0.0026], [0.07, 0.0, 0.0026]]))
        scene.add_cable(
            "b", np.array([[-0.03, 0.004, 0.0026], [-0.10, 0.07, 0.0026]]), colour="white"
        )
        scene.settle(max_time=0.3)
        robot = Robot(scene)
        executor = Executor(
            scene, robot, on_tick=lambda: pinned.append(len(robot.tips["left"].pins))
        )
        ws = scene.workspace
        a1 = scene.centreline(scene.cable("a"))[-1]
        b0 = scene.centreline(scene.cable("b"))[0]
        action = BimanualAction(
            right=ArmAction(
                float(a1[0]), float(a1[1]), 0.0, ws.p_term[0] - a1[0], ws.p_term[1] - a1[1], True
            ),
            left=ArmAction(float(b0[0]), float(b0[1]), 0.0, 0.0, 0.0, False),
        )
        executor.execute(ExecutionPlan(action, cables=("a", "b")))
        line = scene.centreline(scene.cable("a"))
        length = float(np.linalg.norm(np.diff(line, axis=0), axis=1).sum())
        assert length < 0.16, length  # pinned along with b, a was torn to about 35 cm
        assert not referee_extractions(scene)
        assert scene.cable("a").extracted
        # The pin held b's end through the pull: pinned on the way down, each link slipped
        # from the travelling tool at once and was never pinned again (untouched crown_knot
        # 1200: a dragged 94 % of b into the termination area, failure D).
        assert max(pinned) >= 1 and sum(n >= 1 for n in pinned) > len(pinned) // 2, pinned
    finally:
        scene.close()


def test_crossed_arm_targets_are_approached_one_arm_at_a_time() -> None:
    # The right arm works left of the left arm: moving both at once, the jaws meet midway.
    scene = Scene()
    try:
        executor = Executor(scene, Robot(scene))
        action = BimanualAction(
            right=ArmAction(-0.09, 0.0, 0.0, 0.0, 0.0, False),
            left=ArmAction(0.09, 0.0, 0.0, 0.0, 0.0, False),
        )
        report = executor.execute(ExecutionPlan(action, refiner=None))
        assert not report.jaw_collision
        assert report.min_jaw_clearance > 0.0
        # Side by side on one spot there is no way round: a jaw collision (failure B).
        same = BimanualAction(
            right=ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, False),
            left=ArmAction(0.002, 0.0, 0.0, 0.0, 0.0, False),
        )
        assert executor.execute(ExecutionPlan(same, refiner=None)).jaw_collision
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
        executor.execute(Decision.from_move(move, before).plan(loki_refine))
        after = perception.observe(scene)
        assert after.crossing_count < before.crossing_count
        assert knotgraph.reduce(after).crossing_count < knotgraph.reduce(before).crossing_count
        assert scene.check_stability().ok
    finally:
        scene.close()


def test_closed_loop_episode_on_a_two_cable_twist(
    tmp_path: object, caplog: pytest.LogCaptureFixture
) -> None:
    with caplog.at_level(logging.INFO, logger="knotgraph_sim._episode"):
        result = run_episode("twist2", seed=0, budget=8, record=str(tmp_path))
    assert result.success, result
    assert result.failure_mode is None
    assert result.total_actions >= 2
    assert result.gif is not None and result.strip is not None
    # Each action's progress line counts the cables its own extraction took out.
    progress = [r.getMessage() for r in caplog.records if "cables extracted" in r.getMessage()]
    assert len(progress) == result.total_actions
    assert progress[-1].endswith("2 of 2 cables extracted"), progress


def test_closed_loop_episode_on_a_catalogue_knot() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    names = [k for k in catalog.list_knots() if catalog.get(k).tier == 1]
    if not names:
        pytest.skip("the catalogue has no Tier 1 knot")
    name = "square_knot" if "square_knot" in names else names[0]
    result = run_episode(name, seed=0, budget=8)
    # Progress, not just a clean end: the knot is undone and every cable extracted.
    assert result.success, (result.failure_mode, result.note, result.actions)
    moves = [a for a in result.actions if "crossings_before" in a]
    assert moves[0]["crossings_before"] > 0
    assert result.disentangling_actions >= len(catalog.get(name).curves(variant="loose"))


def test_height_scale_counts_crossing_strands_not_side_by_side_ones() -> None:
    t = np.linspace(-0.05, 0.05, 21)
    flat = np.zeros_like(t)
    # Two parallel strands 3 mm apart at the same height: they never cross.
    a = np.stack([t, flat, flat + 0.003], axis=1)
    b = np.stack([t, flat + 0.003, flat + 0.003], axis=1)
    assert _height_scale([a, b], 2 * CABLE_RADIUS * 1.15) == 1.0
    # A strand crossing `a` 2 mm above it: scaled so the crossing is 5.75 mm apart.
    c = np.stack([flat, t, flat + 0.005], axis=1)
    scale = _height_scale([a, c], 2 * CABLE_RADIUS * 1.15)
    assert math.isclose(scale, 2 * CABLE_RADIUS * 1.15 / 0.002, rel_tol=1e-6)


def test_catalogue_cables_are_laid_fifteen_centimetres_long() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    names = [k for k in catalog.list_knots() if len(catalog.get(k).curves(variant="loose")) > 1]
    if not names:
        pytest.skip("the catalogue has no multi-cable knot")
    spec = resolve_knot(names[0], seed=0)
    planar = [float(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1).sum()) for c in spec.curves]
    assert max(planar) == pytest.approx(CABLE_LENGTH, rel=1e-6)
    scene = Scene()
    try:
        scene.lay_curves(list(spec.curves), ["red", "white"], settle_time=0.2)
        for name, line in scene.centrelines().items():
            length = float(np.linalg.norm(np.diff(line, axis=0), axis=1).sum())
            assert length < 1.1 * CABLE_LENGTH, (name, length)
    finally:
        scene.close()


def _arc_positions(config: knotgraph.Configuration, cable: str) -> tuple[float, list[float]]:
    """A cable's length and the arc length at each of its passes, from its edge polylines."""
    assert config.geometry is not None and config.geometry.edges is not None
    total, at_pass = 0.0, []
    for k, line in enumerate(config.geometry.edges[config.cable_position(cable)]):
        assert line is not None
        if k > 0:
            at_pass.append(total)
        total += sum(math.dist(p, q) for p, q in itertools.pairwise(line))
    return total, at_pass


def test_planned_node_deletions_on_dense_knots_space_the_grasps_and_pull_the_end_through() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    ws = Workspace()
    b = ws.bounds
    checked = 0
    for name in catalog.list_knots():
        curves = catalog.get(name).curves(variant="dense", seed=1)
        config = knotgraph.from_polylines(
            [np.asarray(c) for c in curves], bounds=(b.xmin, b.ymin, b.xmax, b.ymax)
        )
        state = PlannerState(reidemeister_done=True, termination_point=ws.p_term)
        move = plan_next_move(config, state=state)
        if not isinstance(move, NodeDeletion):
            continue
        action = move.action
        assert action is not None
        hold, pull = (
            (action.right, action.left)
            if action.right.dx == 0 and action.right.dy == 0
            else (action.left, action.right)
        )
        assert (hold.x, hold.y) == config.geometry.crossings[move.crossing]  # type: ignore[union-attr]
        total, at_pass = _arc_positions(config, move.cable)
        s_cross = at_pass[move.target.index]
        # The jaw spacing, except on a loop whose hold is a pass of the pulled cable itself on
        # the grasp's side of the crossing (away from the free end: the planner's _pull_grasp
        # walks towards it; the grasp goes on the loop, however small, apart from the hold by
        # more than the two tools' widths).
        away = 1.0 if move.end.end == 0 else -1.0
        small_loop = (
            move.hold.cable == move.cable and away * (at_pass[move.hold.index] - s_cross) > 0
        )
        least = 2 * JAW_RADIUS if small_loop else MIN_GRASP_SPACING
        assert math.dist((hold.x, hold.y), (pull.x, pull.y)) >= least - 1e-9
        # At least the free end's arc from the crossing plus the margin (the grasp lies further
        # out), unless the bounds shortened it.
        free = s_cross if move.end.end == 0 else total - s_cross
        goal = (pull.x + pull.dx, pull.y + pull.dy)
        margin = BOUND_MARGIN + 1e-6
        clipped = not (b.xmin + margin < goal[0] < b.xmax - margin) or not (
            b.ymin + margin < goal[1] < b.ymax - margin
        )
        pulled = math.hypot(pull.dx, pull.dy)
        assert clipped or pulled >= free + MIN_GRASP_SPACING + PULL_MARGIN - 1e-9
        # The pull points away from the hold.
        assert (pull.x - hold.x) * pull.dx + (pull.y - hold.y) * pull.dy > 0
        checked += 1
    assert checked > 0


def test_extraction_without_a_pin_parks_the_left_arm() -> None:
    ws = Workspace()
    b = ws.bounds
    state = PlannerState(reidemeister_done=True, termination_point=ws.p_term)
    # One cable lying in a U, its ends 6 mm apart: no pin, and the left arm stays parked.
    u = np.array(
        [[0.0, 0.003, 0], [-0.05, 0.003, 0], [-0.053, 0.0, 0], [-0.05, -0.003, 0], [0, -0.003, 0]]
    )
    config = knotgraph.from_polylines([u], bounds=(b.xmin, b.ymin, b.xmax, b.ymax))
    move = plan_next_move(config, state=state)
    assert isinstance(move, CableExtraction) and move.pin_end is None
    assert idle_arms(move) == frozenset({"left"})
    assert move.action is not None and arm_cables(move) == (move.cable, None)
    decision = Decision.from_move(move, config)
    assert decision.idle == frozenset({"left"}) and decision.cables == (move.cable, None)


def test_targeted_refinement_keeps_to_the_named_cable() -> None:
    scene = _scene("twist2")
    try:
        config = GroundTruthPerception().observe(scene)
        assert config.geometry is not None and config.geometry.crossings
        x, y = next(iter(config.geometry.crossings.values()))
        for name in ("a", "b"):
            refined = loki_refine(scene, ArmAction(x, y, 0.0, 0.0, 0.0, True), cable=name)
            line = scene.centreline(scene.cable(name))[:, :2]
            other = scene.centreline(scene.cable("b" if name == "a" else "a"))[:, :2]
            here = np.array([refined.x, refined.y])
            mine = float(np.min(np.linalg.norm(line - here, axis=1)))
            assert mine < 0.003
            # Away from the crossing itself, it is not simply the nearest centreline.
            assert mine <= float(np.min(np.linalg.norm(other - here, axis=1))) + 0.003
    finally:
        scene.close()


def test_bench_gives_each_colour_row_its_own_seeds() -> None:
    jobs = _jobs(3, (1,), ("iron-man",))
    seeds = [(knot, seed) for knot, seed, *_ in jobs]
    assert len(set(seeds)) == len(seeds)


def test_bench_first_seed_shifts_every_rows_seeds() -> None:
    table = {(knot, seed - 100) for knot, seed, *_ in _jobs(3, (1,), ("iron-man",), 100)}
    assert table == {(knot, seed) for knot, seed, *_ in _jobs(3, (1,), ("iron-man",))}
    with pytest.raises(InvalidActionError, match="first_seed must lie in"):
        bench(trials=3, tiers=(1,), first_seed=998, output="unused")


def test_import_without_pybullet_raises_a_clear_install_hint() -> None:
    code = (
        "import sys; sys.modules['pybullet'] = None\n"
        "from knotgraph.exceptions import MissingDependencyError\n"
        "try:\n    import knotgraph_sim\nexcept MissingDependencyError as e:\n"
        "    print('OK', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("OK") and "knotgraph[sim]" in out.stdout


def test_one_loop_serves_planner_and_policy_episodes() -> None:
    from knotgraph_sim import ground_truth_policy as sim_ground_truth
    from knotgraph_sim.learned._loop import ground_truth_policy, run_policy_episode

    cables: list[str | None] = []

    def refiner(
        scene: Scene, action: ArmAction, *, prefer_top: bool = False, cable: str | None = None
    ) -> ArmAction:
        cables.append(cable)
        return loki_refine(scene, action, prefer_top=prefer_top, cable=cable)

    res = run_episode("straight", refiner=refiner, budget=4)
    assert res.success, res
    assert [a["kind"] for a in res.actions] == ["reidemeister", "cable_extraction"]
    assert cables and set(cables) <= {"a", None}  # the pluggable refiner refined every grasp
    assert ground_truth_policy is sim_ground_truth  # one ground-truth policy for both loops
    loop = run_policy_episode("straight", ground_truth_policy, policy_name="gt", budget=4)
    summary = loop.summary()
    assert loop.success and summary["policy"] == "gt"
    assert summary["kinds"] == ["reidemeister", "cable_extraction"] and summary["moves"] == 2
    # The learned loop's ground truth executes as the simulator's planner: same arms, cables.
    assert [a["executed"] for a in loop.actions] == [a["executed"] for a in res.actions]
    # A policy that stops with a cable still in play fails.
    early = run_episode("straight", policy=lambda observation: Decision("done"))
    assert not early.success and early.failure_mode == "early-done"


def test_bench_keeps_every_finished_episode_and_report_rebuilds_the_table(
    tmp_path: object, monkeypatch: pytest.MonkeyPatch
) -> None:
    import json
    from pathlib import Path

    from knotgraph_sim import cli

    def fake_trial(job: tuple[str, int, str, str, int]) -> dict[str, object]:
        knot, seed, colours, planner, tier = job
        return {
            "knot": knot,
            "seed": seed,
            "success": seed % 2 == 0,
            "failure_mode": None if seed % 2 == 0 else "C",
            "disentangling_actions": 3,
            "recovery_actions": 1,
            "total_actions": 5,
            "wall_time": 10.0,
            "tier": tier,
            "colour_setting": colours,
            "planner_name": planner,
        }

    monkeypatch.setattr(cli, "_trial", fake_trial)
    out = Path(str(tmp_path)) / "run"
    rows = cli.bench(trials=2, tiers=(1,), planners=("hulk",), output=str(out), progress=False)
    lines = (out / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 4 and json.loads(lines[0])["planner_name"] == "hulk"
    # Rows red-white (seeds 0, 1) and white-white (1000, 1001): even seeds succeed.
    assert [(r["successes"], r["trials"]) for r in rows] == [(1, 2), (1, 2)]
    table = (out / "bench.md").read_text()
    (out / "bench.md").unlink()
    assert cli.main(["report", str(out)]) == 0
    assert (out / "bench.md").read_text() == table


def test_a_bench_record_is_found_by_its_job_whatever_budget_it_states() -> None:
    from knotgraph_sim.cli import _job_key, _job_record

    job = ("carrick_bend", 0, "red-white", "iron-man", 1)
    # An episode run with the tier's budget records it (20); the job asked for none.
    ran = {**_job_record(job), "budget": 20}
    assert _job_key(ran) == _job_key(_job_record(job))
    assert _job_key({**_job_record(job), "budget": 7}) == _job_key(_job_record(job, 7))
    assert _job_key({**_job_record(job), "budget": 7}) != _job_key(_job_record(job))


@pytest.mark.parametrize(
    ("b_line", "reason"),
    [
        (None, None),
        (((0.11, -0.06), (0.11, 0.06)), "cable a was dropped across cable b"),
        (
            ((0.085, -0.03), (0.185, 0.03)),
            "cable a pulled 5[0-9]% of cable b into the termination area",
        ),
    ],
)
def test_a_dropped_cable_says_why_it_fails_d(
    b_line: tuple[tuple[float, float], tuple[float, float]] | None, reason: str | None
) -> None:
    """Cable a lies 83 % in the termination area (x from 0.135) along y = 0; cable b, if any,
    crosses it just outside the area, or runs half into it."""
    from knotgraph_sim import dropped_entangled

    scene = Scene()
    try:
        scene.add_cable("a", np.array([[0.10, 0.0, 0.0026], [0.245, 0.0, 0.0026]]))
        if b_line is not None:
            line = [[x, y, 0.0081] for x, y in b_line]
            scene.add_cable("b", np.array(line), colour="white")
        got = dropped_entangled(scene)
        assert scene.cable("a").extracted
        if reason is None:
            assert got is None
        else:
            assert got is not None and re.fullmatch(reason, got), got
    finally:
        scene.close()


def test_a_knot_dropped_in_the_termination_area_is_named() -> None:
    from knotgraph_sim import dropped_entangled

    (curve,) = resolve_knot("overhand", 0).curves
    curve = np.asarray(curve, dtype=float)
    centre = (curve.min(axis=0) + curve.max(axis=0)) / 2
    scene = Scene()
    try:
        scene.add_cable("a", curve + np.array([0.21 - centre[0], -centre[1], 0.004]))
        assert dropped_entangled(scene) == "cable a was dropped holding a knot"
    finally:
        scene.close()
