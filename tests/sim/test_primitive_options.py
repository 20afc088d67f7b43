"""The force-limited grasp and the paper's primitives as options (issue #14 items 3-4)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("pybullet")

from knotgraph import ArmAction, BimanualAction
from knotgraph.actions import MoveKind
from knotgraph.exceptions import InvalidActionError, InvalidArgumentError
from knotgraph_sim import (
    CABLE_RADIUS,
    Decision,
    Episode,
    ExecutionPlan,
    Executor,
    PhysicsParams,
    Robot,
    Scene,
    builtin_knot,
    ground_truth_policy,
)
from knotgraph_sim._adapt import loosened

pytestmark = pytest.mark.sim


def _pull_straight(physics: PhysicsParams, *, hold_left: bool, dx: float) -> dict[str, bool]:
    """Grasp a straight cable 8 mm in from its right end (and its left end, held still, with
    `hold_left`) and pull the right grasp by `dx`; per arm, whether its grasp slipped."""
    scene = Scene(physics=physics)
    try:
        scene.lay_curves(list(builtin_knot("straight").curves), ["red"])
        line = scene.centrelines()[scene.cables[0].name]
        right, left = sorted((line[0], line[-1]), key=lambda q: -q[0])
        pull = ArmAction(float(right[0]) - 0.008, float(right[1]), 0.0, dx, 0.0, True)
        hold = ArmAction(float(left[0]) + 0.008, float(left[1]), 0.0, 0.0, 0.0, True)
        idle = frozenset() if hold_left else frozenset({"left"})
        report = Executor(scene, Robot(scene)).execute(
            ExecutionPlan(BimanualAction(pull, hold), idle=idle)
        )
        assert report.arms["right"].grasped or report.arms["right"].slipped
        return {side: arm.slipped for side, arm in report.arms.items()}
    finally:
        scene.close()


def test_a_force_limited_grasp_slips_beyond_its_force_and_holds_below_it() -> None:
    # The load: dragging a free 15 cm cable (3 g) 2 cm over the stage at friction 0.6, about
    # 0.01-0.02 N. A grasp limited to 2 mN slips; one limited to 0.5 N holds; today's holds.
    def slipped(force: float | None) -> bool:
        physics = PhysicsParams()
        if force is not None:
            physics = replace(physics, grasp_max_force=force, grasp_slip_lag=CABLE_RADIUS)
        return _pull_straight(physics, hold_left=False, dx=0.02)["right"]

    assert slipped(0.002)
    assert not slipped(0.5)
    assert not slipped(None)


@pytest.mark.parametrize("field", ["grasp_max_force", "grasp_slip_lag"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, True])
def test_grasp_limits_must_be_positive_and_finite(field: str, value: float) -> None:
    with pytest.raises(InvalidArgumentError, match=field):
        PhysicsParams(**{field: value})


def test_loosen_pulls_by_the_hold_to_pull_distance_in_the_planned_direction() -> None:
    hold = ArmAction(0.02, 0.01, 0.3, 0.0, 0.0, True)
    pull = ArmAction(-0.01, -0.03, -0.2, -0.06, -0.08, True)
    loose = loosened(BimanualAction(hold, pull), "right", None)
    assert loose.right == hold
    assert (loose.left.x, loose.left.y, loose.left.theta) == (pull.x, pull.y, pull.theta)
    assert math.hypot(loose.left.dx, loose.left.dy) == pytest.approx(0.05, abs=1e-12)
    assert loose.left.dx * pull.dx > 0 and loose.left.dy * pull.dy > 0


def test_the_loosen_option_executes_the_short_pull() -> None:
    # A hand-made Node Deletion on the straight cable: hold at its middle, pull 2 cm left of it
    # by 10 cm (a pull-through); "loosen" executes a pull of 2 cm instead.
    hold = ArmAction(0.0, 0.0, 0.0, 0.0, 0.0, True)
    pull = ArmAction(-0.02, 0.0, 0.0, -0.10, 0.0, True)
    decision = Decision(MoveKind.NODE_DELETION, BimanualAction(hold, pull), hold_arm="right")
    executed = {}
    for option in ("pull-through", "loosen"):
        episode = Episode("straight", node_deletion=option, decision_timeout=None)
        try:
            episode.reset()
            episode.step(decision)
            executed[option] = episode.result.actions[-1]["executed"]["left"]
        finally:
            episode.close()
    assert executed["pull-through"][3] == pytest.approx(-0.10)
    assert math.hypot(*executed["loosen"][3:5]) == pytest.approx(0.02, abs=1e-4)


def test_the_soft_pin_option_pins_the_last_cables_other_end() -> None:
    modes = {}
    for option in ("park", "soft-pin"):
        episode = Episode("straight", lone_cable=option, decision_timeout=None)
        try:
            observation = episode.reset()
            while observation is not None:
                decision = ground_truth_policy(observation)
                step = episode.step(decision)
                if decision.kind == MoveKind.CABLE_EXTRACTION:
                    assert step.report is not None
                    modes[option] = step.report.arms["left"].mode
                    pin = step.report.arms["left"].target
                    ends = np.array(
                        [episode.result.actions[-1]["targets"]["right"], pin], dtype=float
                    )
                observation = step.observation
            if option == "soft-pin":
                assert episode.result.success
                assert float(np.linalg.norm(ends[0] - ends[1])) > 0.05  # the other end
        finally:
            episode.close()
    assert modes == {"park": "idle", "soft-pin": "pin"}


@pytest.mark.parametrize("option", [{"node_deletion": "tug"}, {"lone_cable": "pin"}])
def test_unknown_primitive_options_are_refused(option: dict[str, str]) -> None:
    with pytest.raises(InvalidActionError, match=next(iter(option))):
        Episode("straight", **option)  # type: ignore[arg-type]
