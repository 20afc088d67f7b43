"""Learned perception end to end: render and label, train a few steps, infer, plan, execute."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("pybullet")
pytest.importorskip("torch")
pytest.importorskip("torchvision")

from knotgraph import BimanualAction
from knotgraph_sim import Executor, FailureMode, GroundTruthPerception, Robot, Scene, builtin_knot
from knotgraph_sim._scene import Camera, Workspace
from knotgraph_sim.learned import (
    KEYPOINTS,
    GenerateConfig,
    LearnedPerception,
    OutOfDistributionError,
    TrainConfig,
    cable_mask,
    generate_dataset,
    in_play_mask,
    label_scene,
    load_labels,
    train,
)

pytestmark = pytest.mark.sim


def test_importing_the_simulator_does_not_import_torch() -> None:
    code = (
        "import sys, knotgraph, knotgraph_sim, knotgraph_sim.learned;"
        "assert 'torch' not in sys.modules, 'torch imported eagerly'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_missing_torch_raises_missing_dependency_error(monkeypatch: pytest.MonkeyPatch) -> None:
    from knotgraph.exceptions import MissingDependencyError
    from knotgraph_sim import learned

    monkeypatch.setitem(sys.modules, "torch", None)
    with pytest.raises(MissingDependencyError, match="perception"):
        learned.require_torch()


def test_labels_land_on_the_cables_they_name() -> None:
    scene = Scene()
    try:
        spec = builtin_knot("twist2")
        scene.lay_curves(list(spec.curves), ["red", "white"])
        config = GroundTruthPerception().observe(scene)
        labels = label_scene(scene, config)
        seg = scene.render_segmentation()
        links = {body for cb in scene.cables for body in cb.links}
        mask = cable_mask(scene.render())
        for key in ("right", "left"):
            u, v = labels["keypoints"][key]
            assert seg[round(v), round(u)] in links, key
            assert mask[round(v) - 2 : round(v) + 3, round(u) - 2 : round(u) + 3].any(), key
        right = labels["keypoints"]["right"]
        others = [
            scene.camera.workspace_to_pixel(*line[end])
            for line in scene.centrelines().values()
            for end in (0, -1)
        ]
        assert right[0] >= max(p[0] for p in others) - 1.0  # v_r is the rightmost end
        if not labels["semi_disentangled"]:
            u, v = labels["keypoints"]["hold"]
            assert seg[round(v), round(u)] in links
    finally:
        scene.close()


def _band(img: np.ndarray, camera: Camera, x0: float, x1: float, y: float, rgb: int) -> None:
    """Paint a 5 mm wide horizontal cable from x0 to x1 at height y (workspace metres)."""
    (u0, v0), (u1, v1) = (
        camera.workspace_to_pixel(x0, y + 0.0025),
        camera.workspace_to_pixel(x1, y - 0.0025),
    )
    img[round(v0) : round(v1) + 1, round(u0) : round(u1) + 1] = rgb


def test_in_play_mask_drops_an_extracted_tail_but_keeps_cables_in_play() -> None:
    camera, ws = Camera(), Workspace()
    img = np.full((480, 640, 3), 40, dtype=np.uint8)
    tail = ws.term_area.xmin + 0.1  # extracted: reaches deep into the termination area
    _band(img, camera, 0.08, tail, 0.0, 230)  # white, its tail over the right bound
    _band(img, camera, -0.05, 0.05, 0.03, 230)  # white, in play
    img_red = img.copy()
    _band(img_red, camera, 0.0, ws.term_area.xmin + 0.01, -0.04, 0)  # in play, a little past
    img_red[..., 0] = np.where(img_red[..., 1] == 0, 220, img_red[..., 0])
    mask = in_play_mask(img_red, camera, ws)
    u_in, v_in = camera.workspace_to_pixel(0.0, 0.03)
    u_tail, v_tail = camera.workspace_to_pixel(0.1, 0.0)
    u_red, v_red = camera.workspace_to_pixel(0.1, -0.04)
    assert mask[round(v_in), round(u_in)]
    assert not mask[round(v_tail), round(u_tail)]
    assert mask[round(v_red), round(u_red)]
    # Away from the extracted cable, every cable pixel inside the bounds is in play.
    everything = cable_mask(img_red)
    u1 = round(camera.workspace_to_pixel(ws.bounds.xmax, 0.0)[0])
    for y in (0.03, -0.04):
        v = round(camera.workspace_to_pixel(0.0, y)[1])
        rows = slice(v - 8, v + 9)
        assert everything[rows, :u1].sum() > 100
        assert (mask[rows, :u1] == everything[rows, :u1]).all()


@pytest.mark.parametrize("seed", range(20))
def test_separated_peaks_keep_each_moves_keypoints_apart(seed: int) -> None:
    from knotgraph_sim.learned._infer import PAIRS, separated_peaks

    rng = np.random.default_rng(seed)
    heat = rng.random((4, 36, 50)) * 0.2
    spot = rng.integers(5, 30), rng.integers(5, 45)
    heat[:, spot[0], spot[1]] = rng.random(4) * 0.5 + 0.5  # every argmax on one spot
    peaks = separated_peaks(heat, 6.0)
    for a, b in PAIRS:
        (ua, va), _ = peaks[a]
        (ub, vb), _ = peaks[b]
        assert math.hypot(ua - ub, va - vb) >= 6.0
        strong = a if heat[KEYPOINTS.index(a)][spot] >= heat[KEYPOINTS.index(b)][spot] else b
        assert peaks[strong][0] == (spot[1], spot[0])  # the stronger keeps its argmax
    apart = separated_peaks(heat, 0.0)
    assert all(apart[k][0] == (spot[1], spot[0]) for k in KEYPOINTS)  # radius 0: nothing moves


def test_snapping_keeps_a_point_nearer_a_parked_tool_than_any_cable() -> None:
    from knotgraph_sim.learned._models import GraspNet, KeypointNet

    config = {"resolution": [64, 48], "crop": 32, "roi": [8, 96, 408, 384]}
    nets = (KeypointNet("resnet18", 16), GraspNet("resnet18", 32), config)
    perception = LearnedPerception(nets=nets)
    assert perception.exclude is not None
    tool = np.argwhere(perception.exclude)
    v, u = (float(x) for x in tool[len(tool) // 2])  # a pixel on a parked tool
    cable = np.array([[v, u + 30.0], [v + 1.0, u + 30.0]])  # visible cable 30 px to its right

    def snap(point: tuple[float, float], coords: np.ndarray) -> tuple[float, float]:
        return perception._snap(point, perception._nearest_cable(point, coords))

    assert snap((u + 2.0, v), cable) == (u + 2.0, v)  # the tool is nearer
    assert snap((u + 26.0, v), cable) == (u + 30.0, v)  # the cable is nearer
    far = np.array([[v, u + 200.0]])
    assert snap((u + 100.0, v), far) == (u + 100.0, v)  # beyond SNAP_RADIUS


COMMITTED = Path(__file__).resolve().parents[2] / "models/learned-perception/resnet18-ws200x144.pt"


@pytest.mark.skipif(not COMMITTED.exists(), reason="no committed checkpoint")
def test_the_keypoint_policy_runs_a_pixels_only_episode() -> None:
    from knotgraph_sim.learned import learned_policy, run_policy_episode

    policy = learned_policy(LearnedPerception(COMMITTED))
    result = run_policy_episode("straight", policy, pixels_only=True, budget=3)
    # Its decisions came from the image alone: a read of the scene would end it with "policy".
    assert result.failure_mode in (None, str(FailureMode.BUDGET)), result.note
    assert len(result.actions) >= 2  # a Reidemeister move, then an extraction at least


@pytest.mark.skipif(not COMMITTED.exists(), reason="no committed checkpoint")
@pytest.mark.parametrize("knot", ["carrick_bend", "sheet_bend"])
def test_committed_checkpoint_finds_the_endpoints_of_a_trained_knot(knot: str) -> None:
    from knotgraph_sim._episode import resolve_knot

    perception = LearnedPerception(COMMITTED)
    scene = Scene()
    try:
        scene.lay_curves(list(resolve_knot(knot).curves), ["red", "white"])
        labels = label_scene(scene, GroundTruthPerception().observe(scene))
        pred = perception.predict(scene.render())
    finally:
        scene.close()
    for key in KEYPOINTS:  # the nominal layout: every keypoint within PCK@16
        assert math.dist(pred.keypoints[key].snapped, labels["keypoints"][key]) <= 16.0, key
    assert pred.semi_disentangled == labels["semi_disentangled"]


def test_learning_rate_warms_up_then_decays_to_five_percent() -> None:
    from knotgraph_sim.learned._train import _lr_factor

    assert _lr_factor(0, 100, 0) == pytest.approx(1.0)
    assert _lr_factor(100, 100, 0) == pytest.approx(0.05)
    warm = [_lr_factor(s, 100, 10) for s in range(100)]
    assert warm[0] == pytest.approx(0.1) and warm[9] == pytest.approx(1.0)
    assert all(a <= b for a, b in itertools.pairwise(warm[:10]))
    assert all(a >= b for a, b in itertools.pairwise(warm[10:]))
    assert warm[-1] > 0.05


def test_episode_summary_reports_every_tier_with_a_wilson_interval() -> None:
    from knotgraph_sim.learned.__main__ import _summary

    rows = [
        {"policy": "learned", "tier": 1, "success": True},
        {"policy": "learned", "tier": 1, "success": False},
        {"policy": "learned", "tier": 3, "success": True},
        {"policy": "ground-truth", "tier": 1, "success": True},
    ]
    out = _summary(rows, ["learned", "ground-truth"])
    assert out["learned"]["episodes"] == 3 and out["learned"]["successes"] == 2
    assert set(out["learned"]["tiers"]) == {"1", "3"}
    assert out["learned"]["tiers"]["1"]["success_rate"] == 0.5
    lo, hi = out["learned"]["wilson95"]
    assert 0.0 < lo < 2 / 3 < hi < 1.0
    assert out["ground-truth"]["tiers"]["1"]["wilson95"][1] == 1.0


def test_generate_train_infer_and_plan_one_step(tmp_path: Path) -> None:
    data = tmp_path / "data"
    generate_dataset(
        GenerateConfig(out=str(data), count=3, seed=5, move_fraction=0.0, progress=False)
    )
    records = load_labels(data)
    assert records, "no sample could be labelled"
    assert (data / "DATACARD.md").read_text().startswith("# Data card")
    meta = json.loads((data / "meta.json").read_text())
    assert meta["images"] == len(records)
    for rec in records:
        for size in ("640x480", "320x240", "160x120"):
            assert (data / "images" / size / f"{rec['id']}.png").exists()
        assert rec["keypoints"]["right"] is not None and rec["keypoints"]["left"] is not None
        assert rec["semi_disentangled"] == (rec["keypoints"]["hold"] is None)
        assert all((data / c["file"]).exists() for c in rec["crops"])
        assert all(
            abs(c["offset"][0]) <= 24.5 and abs(c["offset"][1]) <= 24.5 for c in rec["crops"]
        )

    out = tmp_path / "run"
    record = train(
        TrainConfig(
            data=(str(data),),
            out=str(out),
            resolution=(64, 48),
            epochs=1,
            max_steps=2,
            batch=2,
            backbone="resnet18",
            width=16,
            crop=32,
            progress=False,
            warmup_steps=1,
            keep_epochs=True,
        )
    )
    assert record["step"] >= 1
    assert all(math.isfinite(v) for v in record["train_loss"].values())
    checkpoint = out / "checkpoint.pt"
    assert checkpoint.exists()
    assert (out / "checkpoint-e1.pt").exists()

    # One DAgger round: mid-episode states reached by the learned policy, labelled by the planner.
    dagger = tmp_path / "dagger"
    generate_dataset(
        GenerateConfig(
            out=str(dagger),
            count=1,
            seed=6,
            move_fraction=1.0,
            progress=False,
            policy_checkpoint=str(checkpoint),
        )
    )
    (rec,) = load_labels(dagger)  # the first move is a Reidemeister: there is a cable left
    assert rec["moves_before"] >= 1
    assert rec["keypoints"]["right"] is not None
    assert f"the learned policy of `{checkpoint}`" in (dagger / "DATACARD.md").read_text()

    from knotgraph_sim.learned._train import _load

    both = _load((str(data),), (64, 48), 32, stale=(str(data),), stale_keys=("hold", "pull"))
    n = len(records)
    assert len(both.images) == 2 * n
    assert not both.valid[n:, :2].any()  # hold / pull ignored in the stale copy
    assert (both.valid[n:, 2:] == both.valid[:n, 2:]).all()

    perception = LearnedPerception(checkpoint)
    scene = Scene()
    try:
        scene.lay_curves(list(builtin_knot("twist2").curves), ["red", "white"])
        image = scene.render()
        pred = perception.predict(image)
        assert set(pred.keypoints) == set(KEYPOINTS)
        for kp in pred.keypoints.values():
            assert 0 <= kp.raw[0] < 640 and 0 <= kp.raw[1] < 480
            assert -math.pi / 2 < kp.theta <= math.pi / 2
        assert 0.0 <= pred.semi_probability <= 1.0
        assert pred.cable_pixels > 150
        first = perception.propose(image, reidemeister_done=False)
        assert first.kind == "reidemeister"
        assert isinstance(first.action, BimanualAction)
        assert first.action.right.grasp and first.action.left.grasp
        later = perception.propose(image, reidemeister_done=True)
        assert later.kind in ("node_deletion", "cable_extraction")
        # One planning step through the real executor (no ground-truth refinement).
        before = np.concatenate(list(scene.centrelines().values()))
        report = Executor(scene, Robot(scene)).execute(first.to_decision().plan(None))
        assert report.physics_steps > 0  # untrained weights: where it grasps is arbitrary
        after = np.concatenate(list(scene.centrelines().values()))
        assert np.isfinite(after).all() and after.shape == before.shape
        # Fewer cable pixels in play than the threshold: done. A flat frame is no scene at all:
        # an error, not a confident "done".
        assert perception.propose(image, reidemeister_done=True, min_cable_pixels=10**6).kind == (
            "done"
        )
        with pytest.raises(OutOfDistributionError, match="no cable in view"):
            perception.propose(np.zeros_like(image) + 40, reidemeister_done=True)
    finally:
        scene.close()


NO_SCENE: Any = None
"""What a learned policy is handed for the scene in these tests: it must not look at it."""
NO_ROBOT: Any = None


def _seen(image: np.ndarray, state: Any) -> Any:
    """An observation of `image` only (its scene and robot are None: a pixels-only policy)."""
    from knotgraph_sim import Observation

    return Observation(NO_SCENE, state, NO_ROBOT, image=image, pixels_only=True)


class _FakePerception:
    """h always says semi-disentangled; the pull guard says what `drag` says."""

    def __init__(self, drag: bool, same: bool = False) -> None:
        from knotgraph_sim import Camera, Workspace

        self.drag = drag
        self.same = same  # every image shows the scene unchanged
        self.allowed: list[bool] = []
        self.insets: list[int] = []
        self.exclude = None
        self.camera, self.workspace = Camera(), Workspace()

    def _xy(self, point: tuple[float, float]) -> tuple[float, float]:
        return self.camera.pixel_to_workspace(point[0], point[1])

    def predict(self, image: np.ndarray) -> object:
        from knotgraph_sim.learned._infer import Keypoint, Prediction

        point = Keypoint((10.0, 10.0), (10.0, 10.0), (11.0, 10.0), 0.0, 0.9)
        mask = np.asarray(image[..., 0] > 0)
        return Prediction(dict.fromkeys(KEYPOINTS, point), 0.99, 1000, {"total": 0.05}, mask)

    def unchanged(self, before: np.ndarray, after: np.ndarray) -> bool:
        return self.same

    def propose(self, image: np.ndarray, **kw: Any) -> object:
        from knotgraph import ArmAction
        from knotgraph_sim.learned._infer import Proposal

        self.allowed.append(bool(kw.get("allow_extraction", True)))
        self.insets.append(int(kw.get("inset_depth", 0)))
        pred = kw["prediction"]  # the policy predicts once and hands the prediction on
        assert pred is not None
        arm = ArmAction(0.0, 0.0, 0.0, 0.05, 0.0, True)
        kind = "cable_extraction" if self.allowed[-1] else "node_deletion"
        return Proposal(kind, BimanualAction(arm, arm), pred)

    def drags_other_cable(
        self, before: np.ndarray, now: np.ndarray, grasp: tuple[float, float]
    ) -> bool:
        assert grasp == (11.0, 10.0)  # the refined right endpoint, where the pull grasps
        return self.drag


@pytest.mark.parametrize("drag", [True, False])
def test_an_extraction_the_guard_stops_is_followed_by_a_node_deletion(drag: bool) -> None:
    from knotgraph import PlannerState
    from knotgraph_sim.learned import learned_policy

    fake = _FakePerception(drag)
    policy = learned_policy(fake)
    image = _two_cables(RED, WHITE)
    state = PlannerState(reidemeister_done=True)
    first = policy(_seen(image, state))
    assert first.kind == "cable_extraction" and first.pull_guard is not None
    assert first.pull_guard(image) is drag
    second = policy(_seen(image, state))
    third = policy(_seen(image, state))
    if drag:  # h is overruled once, then asked again
        assert second.kind == "node_deletion" and second.info["after_guard_stop"]
        assert fake.allowed == [True, False, True]
    else:
        assert second.kind == "cable_extraction" and "after_guard_stop" not in second.info
        assert fake.allowed == [True, True, True]
    assert third.kind == "cable_extraction"
    assert learned_policy(fake, guard=False)(_seen(image, state)).pull_guard is None


RED, WHITE = (200, 30, 30), (220, 220, 215)


def _two_cables(first: tuple[int, int, int], second: tuple[int, int, int]) -> np.ndarray:
    """A long cable (rows 290-295) above a short one (rows 330-335), clear of the tools."""
    image = np.zeros((480, 640, 3), dtype=np.uint8)
    image[290:296, 60:360] = first
    image[330:336, 150:250] = second
    return image


class _FakeTracer:
    """Two traced centrelines: one from the grasp's pixel (11, 10) along the upper cable."""

    def __init__(self) -> None:
        from knotgraph_sim import Camera

        self.camera = Camera()
        self.photographed: list[bool] = []

    def polylines(self, image: np.ndarray) -> list[np.ndarray]:
        cam = self.camera
        through = [cam.pixel_to_workspace(u, v) for u, v in ((11, 10), (60, 293), (360, 293))]
        elsewhere = [cam.pixel_to_workspace(u, v) for u, v in ((600, 400), (630, 470))]
        return [np.array(elsewhere), np.array(through)]


class _Photographed:
    """A pixels-only observation whose survey photograph is `image` too."""

    def __init__(self, image: np.ndarray, state: Any) -> None:
        self.image, self.state, self.robot = image, state, NO_ROBOT

    def photograph(self, camera: Any, *, robot: bool = True) -> np.ndarray:
        return self.image


def test_like_coloured_cables_are_guarded_only_with_a_tracer() -> None:
    from knotgraph import PlannerState
    from knotgraph_sim.learned import learned_policy

    image = _two_cables(WHITE, WHITE)  # the colour guard cannot tell them apart
    state = PlannerState(reidemeister_done=True)
    unguarded = learned_policy(_FakePerception(True))(_seen(image, state))
    assert unguarded.kind == "cable_extraction" and unguarded.pull_guard is None
    assert unguarded.info["guard"] == "off"
    seen: Any = _Photographed(image, state)
    guarded = learned_policy(_FakePerception(True), tracer=_FakeTracer())(seen)
    assert guarded.pull_guard is not None and "guard" not in guarded.info
    # It watches the cable away from the traced line through the grasp: the lower white cable
    # moved away stops the pull; the same image, or the upper (pulled) one gone, does not.
    assert guarded.pull_guard(image) is False
    pulled = image.copy()
    pulled[290:296] = 0  # three quarters of the cable in view: the other line would stop it
    assert guarded.pull_guard(pulled) is False
    moved = image.copy()
    moved[330:336] = 0
    moved[200:206, 300:380] = WHITE
    assert guarded.pull_guard(moved) is True


def _chebyshev_beyond(now: np.ndarray, before: np.ndarray, radius: int) -> int:
    """Brute force: pixels of `now` farther than `radius` (Chebyshev) from every `before` pixel."""
    a, b = np.argwhere(now), np.argwhere(before)
    if len(a) == 0:
        return 0
    d = np.abs(a[:, None, :] - b[None, :, :]).max(axis=2).min(axis=1)
    return int((d > radius).sum())


@given(
    st.integers(-30, 30),
    st.integers(-20, 20),
    st.integers(0, 40),
    st.integers(1, 12),
    st.booleans(),
)
def test_dragged_fraction_is_the_share_of_the_other_cable_beyond_the_radius(
    du: int, dv: int, red_shift: int, radius: int, grasp_red: bool
) -> None:
    from knotgraph_sim.learned import dragged_fraction

    before = np.zeros((50, 130, 3), dtype=np.uint8)
    before[8:10, 40:80] = RED
    before[30:32, 40:80] = WHITE
    now = np.zeros_like(before)
    now[8:10, 40 + red_shift // 2 : 80 + red_shift // 2] = RED
    now[30 + dv // 4 : 32 + dv // 4, 40 + du : 80 + du] = WHITE
    if not grasp_red:  # grasp the white cable instead: the red one is the other, and stayed
        now[8:10] = 0
        now[8:10, 40:80] = RED
    grasp = (41.0, 9.0) if grasp_red else (41.0, 31.0)
    share = dragged_fraction(before, now, grasp, radius=radius, min_pixels=10)
    other = (np.all(before == WHITE, axis=2), np.all(now == WHITE, axis=2))
    if not grasp_red:
        other = (np.all(before == RED, axis=2), np.all(now == RED, axis=2))
    expected = _chebyshev_beyond(other[1], other[0], radius) / int(other[1].sum())
    assert share == pytest.approx(expected)
    assert 0.0 <= share <= 1.0
    if max(abs(du), abs(dv // 4)) <= radius:
        assert share == 0.0  # a shift within the radius never counts


def test_dragged_fraction_is_zero_without_enough_of_the_other_colour() -> None:
    from knotgraph_sim.learned import dragged_fraction

    before = np.zeros((50, 90, 3), dtype=np.uint8)
    before[8:10, 20:60] = RED
    now = np.zeros_like(before)
    now[8:10, 50:90] = RED
    now[40:42, 0:5] = WHITE  # 10 white pixels appear: too few to tell
    assert dragged_fraction(before, now, (21.0, 9.0), radius=3) == 0.0
    assert dragged_fraction(before, now, (21.0, 9.0), radius=3, min_pixels=10) == 1.0
    assert dragged_fraction(np.zeros_like(before), now, (21.0, 9.0)) == 0.0  # no cable before


@given(st.integers(0, 2**31 - 1), st.integers(0, 9))
def test_mask_dilation_matches_brute_force(seed: int, radius: int) -> None:
    from knotgraph_sim.learned._render import _dilate

    mask = np.random.default_rng(seed).random((17, 23)) > 0.97
    grown = _dilate(mask, radius)
    cells = np.argwhere(np.ones_like(mask))
    if not mask.any():
        assert not grown.any()
        return
    on = np.argwhere(mask)
    d = np.abs(cells[:, None, :] - on[None, :, :]).max(axis=2).min(axis=1)
    assert (grown.reshape(-1) == (d <= radius)).all()


def test_keypoints_lie_near_cable_in_play() -> None:
    from knotgraph_sim.learned._infer import SNAP_RADIUS
    from knotgraph_sim.learned._models import GraspNet, KeypointNet

    config = {"resolution": [200, 144], "crop": 32, "roi": [8, 96, 408, 384]}
    nets = (KeypointNet("resnet18", 16), GraspNet("resnet18", 32), config)
    perception = LearnedPerception(nets=nets, exclude_tools=False)
    mask = np.zeros((480, 640), dtype=bool)
    mask[200:204, 100:180] = True  # the cable in play, in 640 x 480 pixels
    heat = np.zeros((4, 144, 200))
    heat[:, 120, 190] = 0.9  # the strongest peak, far from it (at 640 x 480: u 388, v 336)
    heat[:, 53, 60] = 0.4  # a weaker one on it (u 128, v 202)
    reach = round(SNAP_RADIUS / 2)  # SNAP_RADIUS in heatmap pixels (the input is half size)
    heat[:, 53 + reach, 60] = 0.2  # SNAP_RADIUS below the cable's last heatmap row: kept
    heat[:, 53 + reach + 2, 60] = 0.2  # 2 heatmap px (4 image px) beyond it: dropped
    near = perception._near_cable(heat, mask)
    for k in range(4):
        v, u = np.unravel_index(int(np.argmax(near[k])), near[k].shape)
        assert (int(v), int(u)) == (53, 60)
    assert near[0, 53, 60] == 0.4 and near[0, 53 + reach, 60] == 0.2
    assert near[0, 53 + reach + 2, 60] == 0.0 and near[0, 120, 190] == 0.0
    assert (perception._near_cable(heat, np.zeros_like(mask)) == heat).all()  # no cable: as is


@pytest.mark.parametrize(("gap_px", "idle"), [(2.0, {"left"}), (30.0, set())])
def test_a_reidemeister_on_one_spot_pulls_with_the_right_arm_alone(
    gap_px: float, idle: set[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from knotgraph_sim.learned._infer import SAME_SPOT, Keypoint, Prediction
    from knotgraph_sim.learned._models import GraspNet, KeypointNet

    config = {"resolution": [64, 48], "crop": 32, "roi": [8, 96, 408, 384]}
    perception = LearnedPerception(
        nets=(KeypointNet("resnet18", 16), GraspNet("resnet18", 32), config)
    )
    assert 2.0 / perception._pixels_per_metre() < SAME_SPOT < 30.0 / perception._pixels_per_metre()

    def point(u: float) -> Keypoint:
        return Keypoint((u, 240.0), (u, 240.0), (u, 240.0), 0.0, 0.9)

    keypoints = {"hold": point(150.0), "pull": point(250.0)}
    keypoints |= {"right": point(200.0 + gap_px), "left": point(200.0)}
    monkeypatch.setattr(
        perception, "predict", lambda image: Prediction(keypoints, 0.1, 5000, {"total": 0.0})
    )
    proposal = perception.propose(np.zeros((480, 640, 3), np.uint8), reidemeister_done=False)
    assert proposal.kind == "reidemeister" and set(proposal.idle) == idle


def test_the_default_backbone_is_a_resnet34_and_both_nets_run_on_it() -> None:
    import torch

    from knotgraph_sim.learned._models import GraspNet, KeypointNet

    net = KeypointNet()  # the default: ResNet-34, random initialisation
    assert [len(layer) for layer in net.layers] == [3, 4, 6, 3]  # ResNet-34's stages
    heat, logit = net.eval()(torch.zeros(2, 3, 48, 64))
    assert heat.shape == (2, 4, 48, 64) and logit.shape == (2,)
    crops = GraspNet("resnet34", 32).eval()(torch.zeros(3, 3, 32, 32))
    assert crops.shape == (3, 4)


def test_an_extraction_that_touched_nothing_is_retried_further_in_from_the_tip() -> None:
    from knotgraph import PlannerState
    from knotgraph_sim.learned import learned_policy

    image = np.zeros((480, 640, 3), dtype=np.uint8)
    state = PlannerState(reidemeister_done=True)
    fake = _FakePerception(drag=False, same=True)
    policy = learned_policy(fake)
    steps = [policy(_seen(image, state)) for _ in range(3)]
    assert fake.insets == [0, 1, 2]  # each unchanged scene: one END_INSET deeper
    assert [s.info.get("retry") for s in steps] == [None, 1, 2]
    moving = _FakePerception(drag=False, same=False)
    policy = learned_policy(moving)
    for _ in range(3):
        policy(_seen(image, state))
    assert moving.insets == [0, 0, 0]  # the scene changed: no retry


def _tiny_perception() -> LearnedPerception:
    from knotgraph_sim.learned._models import GraspNet, KeypointNet

    config = {"resolution": [64, 48], "crop": 32, "roi": [8, 96, 408, 384]}
    return LearnedPerception(nets=(KeypointNet("resnet18", 16), GraspNet("resnet18", 32), config))


def test_inset_moves_a_tip_grasp_along_the_cable_and_leaves_a_middle_one() -> None:
    from knotgraph_sim._primitives import END_INSET

    perception = _tiny_perception()
    mask = np.zeros((480, 640), dtype=bool)
    mask[238:243, 200:320] = True  # a straight cable, tip at u = 200
    step = END_INSET * perception._pixels_per_metre()
    u, v = perception.inset((200.0, 240.0), mask)
    assert abs(v - 240.0) < 0.5 and abs((u - 200.0) - step) < 1.5  # one END_INSET in
    u2, _ = perception.inset((200.0, 240.0), mask, depth=2)
    assert abs((u2 - 200.0) - 2 * step) < 1.5
    assert perception.inset((260.0, 240.0), mask) == (260.0, 240.0)  # mid-cable: stays
    assert perception.inset((500.0, 100.0), mask) == (500.0, 100.0)  # no cable near: stays


def test_unchanged_tells_a_touched_scene_from_an_untouched_one() -> None:
    perception = _tiny_perception()
    mask = np.zeros((480, 640), dtype=bool)
    mask[238:243, 200:320] = True
    nudged = np.roll(mask, 1, axis=1)  # 1 px: rendering noise
    assert perception.unchanged(mask, mask) and perception.unchanged(mask, nudged)
    moved = np.roll(mask, 30, axis=0)
    assert not perception.unchanged(mask, moved)


class _Payload:
    """Pickles as a call that writes `marker`: what a hostile checkpoint's config could hold."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, ...]:
        return (exec, (f"open({str(self.marker)!r}, 'w').write('ran')",))


def test_a_checkpoint_whose_pickle_runs_code_is_refused_without_running_it(
    tmp_path: Path,
) -> None:
    import torch

    from knotgraph.exceptions import CheckpointError, KnotGraphError
    from knotgraph_sim.learned import load_checkpoint

    marker = tmp_path / "marker"
    path = tmp_path / "hostile.pt"
    torch.save({"format": 1, "config": _Payload(marker), "keypoint": {}, "grasp": {}}, path)
    assert not marker.exists()
    with pytest.raises(CheckpointError, match="not a weights-only file") as info:
        load_checkpoint(path)
    assert isinstance(info.value, KnotGraphError) and isinstance(info.value, ValueError)
    assert str(path) in str(info.value)
    assert not marker.exists()  # nothing in the file ran


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04 cut short", b"not a checkpoint"])
def test_a_corrupt_checkpoint_is_a_checkpoint_error(tmp_path: Path, content: bytes) -> None:
    from knotgraph.exceptions import CheckpointError
    from knotgraph_sim.learned import load_checkpoint

    path = tmp_path / "corrupt.pt"
    path.write_bytes(content)
    with pytest.raises(CheckpointError, match=r"corrupt\.pt"):
        load_checkpoint(path)


def test_a_saved_checkpoint_loads_weights_only_even_with_paths_in_its_config(
    tmp_path: Path,
) -> None:
    import torch

    from knotgraph_sim.learned import GraspNet, KeypointNet, TrainConfig
    from knotgraph_sim.learned._train import _save

    cfg = TrainConfig(data=(tmp_path / "data",), out=tmp_path / "out", backbone="resnet18")  # type: ignore[arg-type]
    path = tmp_path / "checkpoint.pt"
    _save(path, KeypointNet("resnet18", 16), GraspNet("resnet18", 64), cfg, {"epoch": 0})
    blob = torch.load(path, map_location="cpu", weights_only=True)
    assert blob["train_config"]["data"] == [str(tmp_path / "data")]


@pytest.mark.skipif(not COMMITTED.exists(), reason="no committed checkpoint")
def test_the_committed_checkpoint_is_a_weights_only_file() -> None:
    import torch

    blob = torch.load(COMMITTED, map_location="cpu", weights_only=True)
    assert set(blob) >= {"config", "keypoint", "grasp"}


def test_a_tampered_copy_of_the_shipped_checkpoint_is_refused(tmp_path: Path) -> None:
    import shutil

    from knotgraph.exceptions import CheckpointError
    from knotgraph_sim.learned import load_checkpoint

    shipped = Path(__file__).parents[2] / "models" / "learned-perception"
    name = "resnet18-ws200x144.pt"
    copy = tmp_path / name
    shutil.copyfile(shipped / name, copy)
    shutil.copyfile(shipped / (name + ".sha256"), tmp_path / (name + ".sha256"))
    load_checkpoint(copy)  # the untouched copy matches its recorded hash
    data = bytearray(copy.read_bytes())
    data[len(data) // 2] ^= 0x01  # one bit in the middle of the tensors: torch would load it
    copy.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="does not match the SHA-256"):
        load_checkpoint(copy)


def test_a_keypoint_extraction_pulls_at_the_extraction_speed() -> None:
    from knotgraph import ArmAction
    from knotgraph_sim._primitives import EXTRACT_SPEED, PULL_SPEED
    from knotgraph_sim.learned._infer import Keypoint, Prediction, Proposal

    point = Keypoint((10.0, 10.0), (10.0, 10.0), (11.0, 10.0), 0.0, 0.9)
    pred = Prediction(dict.fromkeys(KEYPOINTS, point), 0.99, 1000, {"total": 0.05}, None)
    arm = ArmAction(0.0, 0.0, 0.0, 0.05, 0.0, True)
    for kind, speed in (("cable_extraction", EXTRACT_SPEED), ("node_deletion", PULL_SPEED)):
        decision = Proposal(kind, BimanualAction(arm, arm), pred).to_decision()
        assert decision.pull_speed == speed  # as Decision.from_move runs the planner's move


@pytest.mark.skipif(not COMMITTED.exists(), reason="no committed checkpoint")
def test_the_extraction_pin_goes_only_on_a_cable_of_the_other_colour() -> None:
    perception = LearnedPerception(COMMITTED)
    image = _two_cables(RED, WHITE)
    upper, lower = (200.0, 293.0), (200.0, 333.0)
    assert perception._colours_differ(image, upper, lower)
    assert not perception._colours_differ(image, upper, (100.0, 292.0))  # the same cable
    assert not perception._colours_differ(_two_cables(WHITE, WHITE), upper, lower)  # unknown


def test_the_inference_benchmark_times_every_stage_on_a_render_by_default() -> None:
    from knotgraph_sim.learned._train import inference_benchmark

    perception = _tiny_perception()
    nets = (perception.net, perception.grasp_net, perception.config)
    timings = inference_benchmark(nets=nets, repeats=2)
    assert set(timings) == {"keypoint_net", "mask_and_argmax", "grasp_net", "total"}
    assert all(v >= 0 for v in timings.values()) and timings["total"] > 0
