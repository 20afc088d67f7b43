"""Graph perception's parts: true crossings, visible links, the tracer, crops, the checkpoint."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("skimage")

from hypothesis import given, settings
from hypothesis import strategies as st

from knotgraph_sim._scene import Camera
from knotgraph_sim.learned._graph_data import GRAPH_CAMERA, true_crossings, visible_links
from knotgraph_sim.learned._trace import TraceSettings, chain_links

pytestmark = pytest.mark.sim


def _line(a: tuple[float, float, float], b: tuple[float, float, float], n: int = 11) -> np.ndarray:
    return np.linspace(a, b, n)


def test_a_hand_worked_crossing_names_the_higher_strand_first() -> None:
    # a runs along x at z = 2.5 mm, b along y at z = 7.5 mm: b lies on top at the origin.
    lines = {
        "a": _line((-0.05, 0.0, 0.0025), (0.05, 0.0, 0.0025)),
        "b": _line((0.0, -0.05, 0.0075), (0.0, 0.05, 0.0075)),
    }
    (c,) = true_crossings(lines)
    assert c.cables == ("b", "a")
    assert c.xy == pytest.approx((0.0, 0.0), abs=1e-12)
    assert c.directions == pytest.approx((math.pi / 2, 0.0))
    assert c.arcs == pytest.approx((0.05, 0.05))


def test_segments_sharing_a_joint_are_no_crossing() -> None:
    bent = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.001, 0.0]])
    assert true_crossings({"a": bent}) == []


@given(
    st.floats(-0.04, 0.04),
    st.floats(-0.04, 0.04),
    st.floats(0.2, math.pi - 0.2),
)
@settings(max_examples=60, deadline=None)
def test_two_straight_strands_cross_once_where_they_meet(x: float, y: float, turn: float) -> None:
    d = np.array([math.cos(turn), math.sin(turn)])
    lines = {
        "a": _line((x - 0.06, y, 0.0), (x + 0.06, y, 0.0), n=13),
        "b": _line(
            (x - 0.06 * d[0], y - 0.06 * d[1], 0.005),
            (x + 0.06 * d[0], y + 0.06 * d[1], 0.005),
            n=9,
        ),
    }
    found = true_crossings(lines)
    assert len(found) == 1
    assert found[0].xy == pytest.approx((x, y), abs=1e-9)
    assert found[0].cables == ("b", "a")


def test_a_link_under_another_is_not_visible() -> None:
    cam = Camera(width=200, height=200, centre=(0.0, 0.0), view_height=0.06)
    lines = {
        "a": _line((-0.025, 0.0, 0.0025), (0.025, 0.0, 0.0025)),
        "b": _line((0.0, -0.025, 0.0075), (0.0, 0.025, 0.0075)),
    }
    pts, angles = visible_links(lines, cam)
    assert len(pts) == 21  # a's middle link (under b's middle link) is hidden
    centre = cam.workspace_to_pixel(0.0, 0.0, 0.0075)
    at_centre = np.hypot(*(pts - np.array(centre)).T) < 2
    assert at_centre.sum() == 1  # ... so only b's shows there, running along y
    assert abs(angles[at_centre][0]) == pytest.approx(math.pi / 2)
    # a along x: angle 0 in the image; b along y (up in the workspace, down in v): +-pi/2.
    assert sorted(np.round(np.abs(angles), 6))[0] == 0.0
    assert np.isclose(np.abs(angles), math.pi / 2).sum() == 11


def _two_strands(gap: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Links of a horizontal strand and a vertical one crossing under it (pixels, axes)."""
    s = 17.0
    h = np.array([[200.0 + k * s, 300.0] for k in range(-6, 7)])
    v = np.array([[200.0, 300.0 + k * s] for k in range(-6, 7) if not (gap and k == 0)])
    if not gap:
        v = v[np.hypot(*(v - [200.0, 300.0]).T) > 1]
    links = np.concatenate([h, v])
    axes = np.concatenate([np.zeros(len(h)), np.full(len(v), math.pi / 2)])
    mask = np.zeros((600, 600), dtype=bool)
    mask[292:309, 80:321] = True
    mask[180:421, 192:209] = True
    return links, axes, mask


def test_two_crossing_strands_trace_as_two_cables_tip_to_tip() -> None:
    links, axes, mask = _two_strands(gap=True)
    traced = chain_links(links, axes, mask, TraceSettings())
    assert len(traced.paths) == 2
    ends = sorted(tuple(sorted([tuple(p[0]), tuple(p[-1])])) for p in traced.paths)
    assert ends == [((98.0, 300.0), (302.0, 300.0)), ((200.0, 198.0), (200.0, 402.0))]
    # The vertical strand jumped the horizontal one: one gap step, over cable pixels.
    assert sorted(len(g) for g in traced.gaps) == [0, 1]
    assert traced.unchained == 0


def test_a_gap_over_bare_stage_is_not_jumped() -> None:
    links, axes, mask = _two_strands(gap=True)
    mask[292:309, :] = False  # no cable under the vertical strand's gap
    traced = chain_links(links, axes, mask, TraceSettings())
    assert len(traced.paths) == 3  # the vertical strand stays in two pieces


def _hidden_stretch(turn: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A strand whose links are hidden for 5 spacings (under a wide band of other cable, all
    cable pixels), turning by `turn` degrees there."""
    s = 17.0
    first = np.array([[100.0 + k * s, 300.0] for k in range(8)])
    corner = first[-1] + [4 * s, 0.0]
    d = np.array([math.cos(math.radians(turn)), math.sin(math.radians(turn))])
    second = np.array([corner + d * s * (k + 1) for k in range(8)])
    links = np.concatenate([first, second])
    axes = np.concatenate([np.zeros(8), np.full(8, math.radians(turn))])
    mask = np.zeros((600, 700), dtype=bool)
    mask[200:400, 200:420] = True  # the band hiding the strand
    for u, v in links:
        mask[int(v) - 8 : int(v) + 9, int(u) - 8 : int(u) + 9] = True
    return links, axes, mask


@pytest.mark.parametrize("turn", [0.0, 50.0])
def test_chain_ends_that_are_no_tips_are_joined_over_a_long_hidden_stretch(turn: float) -> None:
    links, axes, mask = _hidden_stretch(turn)
    off = chain_links(links, axes, mask, TraceSettings(join_cone=0.0))
    assert len(off.paths) == 2  # longer than a gap joint reaches: two pieces without the pass
    traced = chain_links(links, axes, mask, TraceSettings())
    assert len(traced.paths) == 1 and len(traced.paths[0]) == 16
    assert traced.gaps == [[7]]  # joined between the last link before and the first after
    ends = sorted([tuple(traced.paths[0][0]), tuple(traced.paths[0][-1])])
    assert ends[0] == (100.0, 300.0)


@given(st.integers(2, 40), st.integers(0, 2**32 - 1))
def test_joining_open_ends_keeps_every_link_once_and_makes_no_ring(count: int, seed: int) -> None:
    from knotgraph_sim.learned._trace import _Linker, join_open_ends

    rng = np.random.default_rng(seed)
    links = rng.uniform(0, 200, size=(count, 2))
    axes = rng.uniform(-math.pi, math.pi, size=count)
    mask = rng.random((220, 220)) < (0.8 if seed % 2 else 1.01)  # or all cable: gap joints
    linker = _Linker(links, axes, mask, TraceSettings())
    if linker.spacing == 0:
        return
    chains, gaps = linker.chains()

    def steps(cs: list[list[int]], gs: list[set[int]]) -> dict[frozenset[int], bool]:
        """Every step between consecutive links: whether it is a gap step."""
        return {
            frozenset(c[g : g + 2]): g in gap
            for c, gap in zip(cs, gs, strict=True)
            for g in range(len(c) - 1)
        }

    before = steps(chains, gaps)
    join_open_ends(linker, chains, gaps)
    flat = [k for chain in chains for k in chain]
    assert sorted(flat) == list(range(count))  # each link in exactly one chain
    after = steps(chains, gaps)
    assert all(0 <= g < len(c) - 1 for c, gap in zip(chains, gaps, strict=True) for g in gap)
    for pair, gap in after.items():  # old steps keep their kind; every new one is a gap step
        assert gap == before.get(pair, True)
    assert set(before) <= set(after)


def test_cable_tips_facing_each_other_stay_apart() -> None:
    links, axes, mask = _hidden_stretch(0.0)
    mask[:, 240:380] = False  # bare stage between: both ends are tips
    assert len(chain_links(links, axes, mask, TraceSettings()).paths) == 2


def test_the_graph_camera_sees_the_workspace_at_three_tenths_of_a_millimetre() -> None:
    assert GRAPH_CAMERA.metres_per_pixel == pytest.approx(0.0003)
    u0, v0 = GRAPH_CAMERA.workspace_to_pixel(-0.12, 0.08)
    u1, v1 = GRAPH_CAMERA.workspace_to_pixel(0.12, -0.08)
    assert 0 < u0 < u1 < GRAPH_CAMERA.width and 0 < v0 < v1 < GRAPH_CAMERA.height


def test_the_canonical_crop_of_a_mirrored_image_is_the_same_crop() -> None:
    from knotgraph_sim.learned._overunder import crossing_crop, grey_image

    rng = np.random.default_rng(7)
    image = rng.integers(0, 255, size=(GRAPH_CAMERA.height, GRAPH_CAMERA.width, 3), dtype=np.uint8)
    mirrored = image[::-1].copy()  # v -> H - 1 - v: the workspace's y -> -y (camera at y = 0)
    xy, da, db = (0.01, 0.02), 0.3, 1.4
    crop = crossing_crop(grey_image(image), GRAPH_CAMERA, xy, da, db)
    again = crossing_crop(grey_image(mirrored), GRAPH_CAMERA, (xy[0], -xy[1]), -da, -db)
    np.testing.assert_allclose(crop, again, atol=1e-4)
    # b on the other side of a, in the same image, mirrors the crop across a's axis.
    other = crossing_crop(grey_image(image), GRAPH_CAMERA, xy, da, 2 * da - db)
    np.testing.assert_allclose(crop, other[::-1], atol=1e-4)
    assert crop.shape == (40, 40)
    assert abs(float(crop.mean())) < 1e-4


def test_training_crops_are_moved_and_turned_as_far_as_asked() -> None:
    from knotgraph_sim.learned._graph_data import GraphSample
    from knotgraph_sim.learned._overunder import crossing_crop, crossing_examples, grey_image

    t = np.linspace(-0.03, 0.03, 13)
    lines = {"a": np.c_[t, 0.2 * t, np.full_like(t, 0.008)], "b": np.c_[0.1 * t, t, 0 * t]}
    rng = np.random.default_rng(0)
    image = rng.integers(0, 255, size=(GRAPH_CAMERA.height, GRAPH_CAMERA.width, 3), dtype=np.uint8)
    sample = GraphSample(0, "hand-laid", 1, ("white", "white"), image, GRAPH_CAMERA, lines)
    (crossing,) = sample.crossings
    crops, labels = crossing_examples(sample, np.random.default_rng(1), 3, shift=0.0, turn=0.0)
    assert labels.tolist() == [1, 1, 1, 0, 0, 0]
    grey = grey_image(image)
    da, db = crossing.directions
    exact = [crossing_crop(grey, GRAPH_CAMERA, crossing.xy, da, db, turn=h) for h in (False, True)]
    assert all(any(np.array_equal(c, e) for e in exact) for c in crops[:3])
    far, _ = crossing_examples(sample, np.random.default_rng(1), 3, shift=12.0, turn=20.0)
    assert not any(np.array_equal(c, e) for c in far for e in exact)


def test_cable_line_is_the_cables_centreline_end_to_end() -> None:
    import knotgraph
    from knotgraph.exceptions import InvalidArgumentError
    from knotgraph_sim.learned._graph import cable_line

    t = np.linspace(-0.05, 0.05, 11)
    a = np.c_[t, 0 * t, np.full_like(t, 0.008)]
    b = np.c_[0 * t + 0.003, t + 0.004, 0 * t]  # no vertex on the other cable
    config = knotgraph.from_polylines([a, b], names=["a", "b"])
    line = cable_line(config, "b")
    assert line.shape[1] == 2
    assert np.allclose(line[0], b[0, :2]) and np.allclose(line[-1], b[-1, :2])
    assert np.allclose(line[:, 0], 0.003)  # only b's points, through the crossing
    with pytest.raises(InvalidArgumentError, match="no centreline for cable 'c'"):
        cable_line(config, "c")


def test_loop_results_are_summarised_with_wilson_intervals(tmp_path: Any) -> None:
    import json

    from _scripts import load_benchmark

    rows = [
        {"knot": "overhand", "colours": "red-white", "success": True, "failure_mode": None},
        {"knot": "overhand", "colours": "white-white", "success": False, "failure_mode": "C"},
        {"knot": "carrick_bend", "colours": "white-white", "success": False, "failure_mode": "D"},
    ]
    path = tmp_path / "loop.json"
    path.write_text(json.dumps(rows), encoding="utf-8")
    table = load_benchmark("graph_perception").summarise([str(path)])[str(path)]
    assert table["all"]["successes"] == 1 and table["all"]["episodes"] == 3
    assert table["white-white"]["failures"] == {"C": 1, "D": 1}
    assert table["tier 0"]["rate"] == 0.5 and table["tier 1"]["rate"] == 0.0
    lo, hi = table["all"]["wilson95"]
    assert 0.0 < lo < 1 / 3 < hi < 1.0
