"""Pixels only at run time (issue #15 item 2) and the colour-free drag guard (item 3).

A pixels-only episode hands its policy observations whose scene cannot be read, senses the
re-posing from the camera image (:class:`ImageSensing`) and refines no grasp on the simulator's
centrelines; the referee alone reads the simulator. The image sensing is checked against the
simulator's own on real renders, both colour settings; the drag guard on real renders of
like-coloured cables.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("scipy")

from knotgraph import PlannerState
from knotgraph.exceptions import (
    InvalidActionError,
    InvalidArgumentError,
    PrivilegedAccessError,
)
from knotgraph_sim import (
    Decision,
    Episode,
    Observation,
    Robot,
    RobotState,
    Scene,
    SceneSensing,
    loki_refine,
)
from knotgraph_sim.learned import DragGuard, ImageSensing, drag_share


def _straight(centre: tuple[float, float], angle: float = 0.0, length: float = 0.12) -> Any:
    t = np.linspace(-length / 2, length / 2, 30)
    c, s = math.cos(angle), math.sin(angle)
    return np.c_[centre[0] + c * t, centre[1] + s * t, np.full_like(t, 0.003)]


def _scene(lines: list[Any], colours: list[str]) -> tuple[Scene, Robot]:
    scene = Scene()
    for k, (line, colour) in enumerate(zip(lines, colours, strict=True)):
        scene.add_cable("ab"[k], line, colour=colour)
    scene.settle(max_time=0.5)
    return scene, Robot(scene)  # the tools parked at home, as between moves


def _seen(scene: Scene, robot: Robot) -> Observation:
    return Observation(scene, PlannerState(), RobotState.of(robot), pixels_only=True)


# -- the observation ----------------------------------------------------------------------------


def test_a_pixels_only_observation_renders_but_hides_its_scene() -> None:
    scene, robot = _scene([_straight((0.0, 0.0))], ["white"])
    try:
        seen = _seen(scene, robot)
        with pytest.raises(PrivilegedAccessError, match="pixels-only"):
            _ = seen.scene
        assert isinstance(PrivilegedAccessError("x"), PermissionError)
        assert seen.image.shape == (480, 640, 3) and seen.image.dtype == np.uint8
        assert "pixels_only=True" in repr(seen)
        full = Observation(scene, PlannerState(), RobotState.of(robot))
        assert full.scene is scene
        assert np.array_equal(full.image, seen.image)
    finally:
        scene.close()


# -- the episode's arguments --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pixels_only": True}, "needs a sensing that reads images"),
        ({"pixels_only": True, "sensing": SceneSensing()}, "needs a sensing that reads images"),
        ({"pixels_only": 1, "sensing": ImageSensing()}, "pixels_only must be a bool"),
        ({"sensing": object()}, "needs_repose and repose_grasp"),
        (
            {
                "pixels_only": True,
                "sensing": ImageSensing(),
                "refiner": lambda scene, action, **kw: action,
            },
            "refine no grasp",
        ),
    ],
)
def test_an_episode_refuses_sensing_that_would_read_the_scene(
    kwargs: dict[str, Any], match: str
) -> None:
    with pytest.raises(InvalidActionError, match=match):
        Episode("straight", **kwargs)


def test_a_pixels_only_episode_refines_nothing() -> None:
    assert Episode("straight").refiner is loki_refine
    assert Episode("straight", pixels_only=True, sensing=ImageSensing()).refiner is None


def test_a_policy_reading_the_scene_fails_a_pixels_only_episode() -> None:
    def cheat(observation: Observation) -> Decision:
        observation.scene.centrelines()
        return Decision("done")

    result = Episode("straight", pixels_only=True, sensing=ImageSensing()).run(cheat)
    assert result.failure_mode == "policy"
    assert result.note is not None and "PrivilegedAccessError" in result.note
    # The same policy in an ordinary episode reads the scene and says done too early.
    assert Episode("straight").run(cheat).failure_mode == "early-done"


def test_a_pixels_only_episode_runs_a_policy_of_images() -> None:
    seen: list[Observation] = []

    def looks(observation: Observation) -> Decision:
        assert observation.image.shape == (480, 640, 3)
        seen.append(observation)
        return Decision("done")

    result = Episode("straight", pixels_only=True, sensing=ImageSensing()).run(looks)
    assert result.failure_mode == "early-done"  # the policy decided, from pixels
    assert seen and all(o.pixels_only for o in seen)


# -- the re-posing trigger, from the image and from the simulator --------------------------------


@pytest.mark.parametrize("colours", [["white", "white"], ["red", "white"]])
@pytest.mark.parametrize(
    ("centre", "expected"),
    [
        ((0.0, 0.0), False),  # the mass at w_c
        ((0.015, -0.01), False),  # 1.8 cm off: well inside REPOSE_CENTROID (5 cm)
        ((0.08, 0.0), True),  # 8 cm off: the centroid rule
        ((-0.075, 0.045), True),  # 8.7 cm off, a cable's end 1.6 cm past the top bound
    ],
)
def test_the_image_senses_the_re_posing_as_the_simulator_does(
    colours: list[str], centre: tuple[float, float], expected: bool
) -> None:
    x, y = centre
    lines = [_straight((x, y + 0.012), 0.15), _straight((x, y - 0.012), -0.1)]
    scene, robot = _scene(lines, colours)
    try:
        seen = _seen(scene, robot)
        truth = Observation(scene, PlannerState(), RobotState.of(robot))
        assert SceneSensing().needs_repose(truth) is expected
        assert ImageSensing().needs_repose(seen) is expected
    finally:
        scene.close()


@pytest.mark.parametrize("colours", [["white", "white"], ["red", "white"]])
def test_the_image_repose_grasp_lies_on_a_cable_across_it(colours: list[str]) -> None:
    lines = [_straight((0.06, 0.015), 0.15), _straight((0.07, -0.015), -0.1)]
    scene, robot = _scene(lines, colours)
    try:
        grab = ImageSensing().repose_grasp(_seen(scene, robot))
        assert grab is not None and grab.grasp
        centroid = np.concatenate(list(scene.centrelines().values()))[:, :2].mean(axis=0)
        assert math.dist((grab.x, grab.y), centroid) < 0.02
        # On a cable: within 2 mm of a centreline (a cable is 5 mm wide), jaws across it.
        best: tuple[float, Any] | None = None
        for line in scene.centrelines().values():
            a, d = line[:-1, :2], np.diff(line[:, :2], axis=0)
            t = np.clip(((np.array([grab.x, grab.y]) - a) * d).sum(1) / (d * d).sum(1), 0, 1)
            gap = np.hypot(*(a + t[:, None] * d - [grab.x, grab.y]).T)
            k = int(np.argmin(gap))
            if best is None or gap[k] < best[0]:
                best = (float(gap[k]), d[k])
        assert best is not None and best[0] < 0.002
        along = math.atan2(best[1][1], best[1][0])
        across = abs(math.remainder(grab.theta - along, math.pi))
        assert abs(across - math.pi / 2) < math.radians(20)
    finally:
        scene.close()


def test_no_cable_in_view_is_no_re_posing() -> None:
    scene, robot = _scene([], [])
    try:
        seen = _seen(scene, robot)
        assert not ImageSensing().needs_repose(seen)
        assert ImageSensing().repose_grasp(seen) is None
    finally:
        scene.close()


# -- the colour-free drag guard -----------------------------------------------------------------


def test_drag_share_of_masks() -> None:
    before = np.zeros((80, 120), bool)
    before[10:14, 5:60] = True  # the pulled cable
    before[50:54, 5:60] = True  # another
    trace = np.zeros_like(before)
    trace[11, 5:60] = True
    assert drag_share(before, before, trace, radius=4, min_pixels=10) == 0.0
    moved = before.copy()
    moved[50:54] = False
    moved[50:54, 70:120] = True
    assert drag_share(before, moved, trace, radius=4, min_pixels=10) == 1.0
    half = before.copy()
    half[50:54, 5:32] = False
    share = drag_share(before, half, trace, radius=4, min_pixels=10)
    assert 0.4 < share < 0.6
    # Nothing away from the trace: nothing to watch.
    assert drag_share(before, moved, before, radius=4, min_pixels=10) == 0.0
    with pytest.raises(InvalidArgumentError, match="now must be a 2-D mask"):
        drag_share(before, moved[:10], trace, radius=4)


def test_the_drag_guard_tells_a_free_pull_from_a_drag_on_like_coloured_cables() -> None:
    pulled, other = _straight((-0.03, 0.03)), _straight((-0.03, -0.03))
    scenes = []
    try:
        for lines in (
            [pulled, other],  # before the pull
            [_straight((0.05, 0.035)), other],  # the pulled cable went, the other stayed
            [_straight((0.05, 0.035)), _straight((0.09, -0.02))],  # both went (12 cm)
        ):
            scenes.append(_scene(lines, ["white", "white"]))
        images = [_seen(s, r).image for s, r in scenes]
        sensing = ImageSensing()
        guard = sensing.drag_guard(images[0], pulled[:, :2])
        assert isinstance(guard, DragGuard)
        assert guard(images[1]) is False
        assert guard(images[2]) is True
        assert guard.shares[0] < 0.2 < 0.8 < guard.shares[1]
    finally:
        for s, _ in scenes:
            s.close()


# -- the graph policy's retry of an extraction that touched nothing ------------------------------


class _Seen:
    """A pixels-only observation: the same overhead image and survey photograph each time."""

    def __init__(self, image: np.ndarray, state: Any) -> None:
        self.image, self.state, self.robot = image, state, None

    def photograph(self, camera: Any, *, robot: bool = True) -> np.ndarray:
        return self.image


class _OneCable:
    """A perception that always sees one straight cable (and no crossing)."""

    def __init__(self) -> None:
        from knotgraph_sim import Camera

        self.camera = Camera()

    def observe(self, image: np.ndarray) -> Any:
        import knotgraph

        t = np.linspace(-0.06, 0.06, 13)
        line = np.c_[t, 0.01 + 0 * t, 0 * t]
        return knotgraph.from_polylines([line], names=["0"], bounds=(-0.12, -0.08, 0.12, 0.08))


def test_the_graph_policy_retries_an_extraction_that_touched_nothing_further_in() -> None:
    from knotgraph_sim.learned import graph_policy

    scene, robot = _scene([_straight((0.0, 0.01))], ["white"])
    try:
        image = _seen(scene, robot).image
    finally:
        scene.close()
    state = PlannerState(reidemeister_done=True)
    policy = graph_policy(_OneCable())  # type: ignore[arg-type]
    decisions = [policy(_Seen(image, state)) for _ in range(3)]  # type: ignore[arg-type]
    assert [d.kind for d in decisions] == ["cable_extraction"] * 3
    grasps = [d.action.right for d in decisions if d.action is not None]
    assert "retry" not in decisions[0].info
    assert [d.info.get("retry") for d in decisions[1:]] == [1, 2]
    first = grasps[0]
    for k, grasp in enumerate(grasps[1:], start=1):  # 5 mm further along the cable per retry
        assert math.dist((grasp.x, grasp.y), (first.x, first.y)) == pytest.approx(0.005 * k)
        assert grasp.x + grasp.dx == pytest.approx(first.x + first.dx)  # the same pull's end
    # Once the image changes (the extraction moved something), the count starts again.
    moved = np.roll(image, 40, axis=0)
    assert "retry" not in policy(_Seen(moved, state)).info  # type: ignore[arg-type]
