"""Graph perception with the committed checkpoint: an image to a configuration and a plan."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("skimage")
pytest.importorskip("torch")

import knotgraph
from knotgraph.exceptions import CheckpointError, InvalidArgumentError
from knotgraph_sim import FailureMode, Scene
from knotgraph_sim._robot import Robot
from knotgraph_sim.learned import GraphPerception
from knotgraph_sim.learned._graph_data import GRAPH_CAMERA, GraphSample
from knotgraph_sim.learned._render import RenderStyle, render_styled

pytestmark = pytest.mark.sim

MODELS = Path(__file__).resolve().parents[2] / "models"
CHECKPOINT = MODELS / "graph-perception/graph-perception.pt"


@pytest.fixture(scope="module")
def perception() -> GraphPerception:
    return GraphPerception(CHECKPOINT)


def _photograph(curves: list[np.ndarray], colours: list[str]) -> GraphSample:
    scene = Scene()
    try:
        if curves:
            scene.lay_curves(curves, colours)
        Robot(scene)
        image = render_styled(scene, RenderStyle(camera=GRAPH_CAMERA), robot=False)
        return GraphSample(
            index=0,
            knot="hand-laid",
            tier=1,
            colours=tuple(colours),
            image=image,
            camera=GRAPH_CAMERA,
            centrelines=scene.centrelines(),
        )
    finally:
        scene.close()


@pytest.mark.parametrize("colours", [["white", "white"], ["red", "white"]])
@pytest.mark.parametrize("upper", [0, 1])
def test_two_cables_crossing_once_are_seen_as_one_crossing_with_the_right_cable_on_top(
    perception: GraphPerception, colours: list[str], upper: int
) -> None:
    t = np.linspace(-0.06, 0.06, 25)
    low, high = 0.0, 0.01
    a = np.c_[t, 0.3 * t, np.full_like(t, high if upper == 0 else low)]
    b = np.c_[0.2 * t, t, np.full_like(t, high if upper == 1 else low)]
    sample = _photograph([a, b], colours)
    config = perception.observe(sample.image)
    assert len(config.cables) == 2
    (crossing,) = config.crossing_names
    # The perceived cable lying along x (a) is on top exactly when a was laid on top.
    top = config.stack(crossing)[0]
    assert config.geometry is not None
    names = list(config.cable_names)
    along_x = [
        name
        for name, ((x0, y0), (x1, y1)) in zip(names, config.geometry.ends, strict=True)
        if abs(x1 - x0) > abs(y1 - y0)
    ]
    assert len(along_x) == 1
    assert (top.cable == along_x[0]) == (upper == 0)


def test_the_planner_plans_from_pixels(perception: GraphPerception) -> None:
    t = np.linspace(-0.06, 0.06, 25)
    a = np.c_[t, 0.3 * t, np.full_like(t, 0.01)]
    b = np.c_[0.2 * t, t, np.zeros_like(t)]
    sample = _photograph([a, b], ["red", "white"])
    move = knotgraph.plan_next_move(perception.observe(sample.image))
    assert move.kind in {"reidemeister", "node_deletion", "cable_extraction"}
    assert move.action is not None


def test_an_image_of_the_wrong_size_is_refused_by_name(perception: GraphPerception) -> None:
    with pytest.raises(InvalidArgumentError, match=r"shape \(576, 864, 3\)"):
        perception.observe(np.zeros((480, 640, 3), dtype=np.uint8))


def test_a_keypoint_checkpoint_is_not_a_graph_checkpoint() -> None:
    with pytest.raises(CheckpointError, match="not a graph-perception checkpoint"):
        GraphPerception(MODELS / "learned-perception/resnet18-ws200x144.pt")


def test_a_bare_stage_has_no_cables(perception: GraphPerception) -> None:
    sample = _photograph([], [])
    assert perception.observe(sample.image).cables == ()


def test_the_checkpoint_is_small() -> None:
    assert CHECKPOINT.stat().st_size < 2_000_000


def test_the_graph_policy_reads_the_survey_photograph_only(perception: GraphPerception) -> None:
    from knotgraph import PlannerState
    from knotgraph_sim import Observation
    from knotgraph_sim.learned import graph_policy

    t = np.linspace(-0.06, 0.06, 25)
    a = np.c_[t, 0.3 * t, np.full_like(t, 0.01)]
    b = np.c_[0.2 * t, t, np.zeros_like(t)]
    sample = _photograph([a, b], ["white", "white"])
    no_scene: Any = None  # reading the scene (or the robot) would raise AttributeError
    observation = Observation(
        no_scene,
        PlannerState(),
        no_scene,
        photographs={(GRAPH_CAMERA, False): sample.image},
    )
    decision = graph_policy(perception)(observation)
    assert decision.kind == "reidemeister"  # a fresh episode's first move
    assert decision.action is not None and decision.config is not None
    assert not decision.refine and decision.cables == (None, None)


def test_the_graph_policy_runs_a_pixels_only_episode(perception: GraphPerception) -> None:
    from knotgraph_sim.learned import graph_policy, run_policy_episode

    policy = graph_policy(perception)
    result = run_policy_episode("straight", policy, pixels_only=True, budget=3)
    # Its decisions came from the photographs alone: a read of the scene would end it "policy".
    assert result.failure_mode in (None, str(FailureMode.BUDGET)), result.note
    assert len(result.actions) >= 2  # a Reidemeister move, then an extraction at least


def test_graph_quality_is_scored_against_the_truth(perception: GraphPerception) -> None:
    from knotgraph_sim.learned._graph_eval import score_sample

    t = np.linspace(-0.06, 0.06, 25)
    a = np.c_[t, 0.3 * t, np.full_like(t, 0.01)]
    b = np.c_[0.2 * t, t, np.zeros_like(t)]
    row = score_sample(perception, _photograph([a, b], ["red", "white"]))
    assert row["cables"] == row["traced"] == 2
    assert row["true_crossings"] == row["seen_crossings"] == row["matched"] == 1
    assert row["over_under_correct"] == row["over_under_true_correct"] == 1
    assert row["graph_right"] and row["move_agrees"]
    # The same image against a truth with the other cable on top: the call is wrong, and so
    # is the graph.
    sample = _photograph([a, b], ["red", "white"])
    lines = {k: v.copy() for k, v in sample.centrelines.items()}
    low = min(lines, key=lambda k: float(lines[k][:, 2].mean()))
    lines[low][:, 2] += 0.02
    swapped = dataclasses.replace(sample, centrelines=lines)
    row = score_sample(perception, swapped)
    assert row["matched"] == 1
    assert row["over_under_correct"] == row["over_under_true_correct"] == 0
    assert not row["graph_right"]


def _made_up(image: np.ndarray) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(3)
    noisy = np.clip(image + rng.normal(0, 40, image.shape), 0, 255).astype(np.uint8)
    return {
        "uniform noise": rng.integers(0, 256, image.shape, dtype=np.uint8),
        "noise sigma 40": noisy,
        "channels swapped": image[..., ::-1].copy(),
        "black": np.zeros_like(image),
        "grey": np.full_like(image, 128),
    }


def test_images_unlike_the_survey_photographs_are_refused(perception: GraphPerception) -> None:
    from knotgraph_sim.learned import OutOfDistributionError

    t = np.linspace(-0.06, 0.06, 25)
    a = np.c_[t, 0.3 * t, np.full_like(t, 0.01)]
    b = np.c_[0.2 * t, t, np.zeros_like(t)]
    image = _photograph([a, b], ["red", "white"]).image
    accepted = []
    for name, bad in _made_up(image).items():
        try:
            perception.observe(bad)
        except OutOfDistributionError as err:
            assert "unlike the training images" in str(err)
        else:
            accepted.append(name)
    assert accepted == []
    # The photograph itself, and a bare stage (every cable extracted), are accepted.
    assert len(perception.observe(image).cables) == 2
    assert perception.observe(_photograph([], []).image).cables == ()
