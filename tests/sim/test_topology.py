"""The topology referee: hand-made capsule chains first, then on a scene and in an episode."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("pybullet")

from knotgraph.exceptions import InvalidArgumentError
from knotgraph_sim import CABLE_RADIUS, Scene, run_episode
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._referee import FailureMode
from knotgraph_sim._topology import (
    CLOSE_FRACTION,
    PairTable,
    TopologyReferee,
    chain_stretch,
    closure_invariants,
)

pytestmark = pytest.mark.sim

D = 2.0 * CABLE_RADIUS
Chain = tuple[str, FloatArray, FloatArray]


def _chain(name: str, points: FloatArray) -> Chain:
    """A capsule chain along a polyline: one link per segment, no gaps."""
    pts = np.asarray(points, dtype=float)
    return (name, pts[:-1], pts[1:])


def _line(start: tuple[float, float, float], direction: tuple[float, float], links: int = 10):
    """`links` 5 mm links from `start` along the planar `direction`."""
    d = np.array([*direction, 0.0]) / np.hypot(*direction)
    return np.array(start) + np.outer(np.arange(links + 1) * 0.005, d)


def _crossing(over_z: float, under_z: float, slide: float = 0.0) -> list[Chain]:
    """Cable a along x at height `over_z`, cable b along y at `under_z`, crossing mid-link
    (link 5 of each), b shifted by `slide` along x (the crossing slides along a)."""
    a = _line((-0.025, 0.0025, over_z), (1.0, 0.0))
    b = _line((0.0025 + slide, -0.025, under_z), (0.0, 1.0))
    return [_chain("a", a), _chain("b", b)]


def test_pair_table_skips_adjacent_links_within_a_cable_only() -> None:
    table = PairTable.of([4, 2])
    pairs = {(int(i), int(j)) for i, j in zip(table.i, table.j, strict=True)}
    # Within cable 0 (links 0-3): only links at least 2 apart; across: every pair.
    assert pairs == {(0, 2), (0, 3), (1, 3)} | {(i, j) for i in range(4) for j in (4, 5)}


def test_a_synthetic_over_under_flip_is_one_pass_through_event() -> None:
    ref = TopologyReferee()
    ref.observe(_crossing(over_z=D, under_z=0.0), step=0)
    ref.observe(_crossing(over_z=D, under_z=2 * D), step=8)  # b jumped through a
    assert len(ref.events) == 1
    event = ref.events[0]
    assert (event.step, event.kind, event.cables) == (8, "flip", ("a", "b"))
    assert event.links == (5, 5)  # the links that cross (mid-link on both)
    assert ref.summary()["pass_throughs"] == 1


def test_a_clean_crossing_sliding_along_the_cable_is_no_event() -> None:
    ref = TopologyReferee()
    # b slides 12 mm along a (over two joints), always under it, touching.
    for k, slide in enumerate(np.linspace(-0.006, 0.006, 7)):
        ref.observe(_crossing(over_z=D, under_z=0.0, slide=float(slide)), step=8 * k)
    assert ref.events == []
    assert ref.min_clearance == pytest.approx(1.0)
    assert ref.max_stretch == {"a": pytest.approx(1.0), "b": pytest.approx(1.0)}


def test_axes_closer_than_half_a_diameter_are_one_event_until_they_part() -> None:
    ref = TopologyReferee()
    a = _line((-0.025, 0.0, 0.0), (1.0, 0.0))
    for k, gap in enumerate([1.0, 0.4, 0.3, 0.45, 0.6, 1.2, 0.3]):
        b = a + np.array([0.0, gap * D, 0.0])  # side by side, no projected crossing
        ref.observe([_chain("a", a), _chain("b", b)], step=8 * k)
    # Close at 0.4 (one event while it stays under 0.75), parted at 1.2, close again at 0.3.
    assert [(e.kind, e.step) for e in ref.events] == [("close", 8), ("close", 48)]
    assert ref.events[0].clearance == pytest.approx(0.4)
    assert ref.min_clearance == pytest.approx(0.3)


def test_a_cable_passing_through_itself_is_seen() -> None:
    # One cable: along x, then back along y over its own first part, then pushed under it.
    def cable(z: float) -> list[Chain]:
        first = _line((-0.025, 0.0, 0.0), (1.0, 0.0), 10)
        turn = first[-1] + np.array([0.0, 0.02, 0.0])
        back = _line((0.0, 0.02, z), (0.0, -1.0), 10)
        return [_chain("a", np.concatenate([first, [turn], back]))]

    ref = TopologyReferee()
    ref.observe(cable(D), step=0)
    ref.observe(cable(-D), step=8)
    assert [(e.kind, e.cables) for e in ref.events] == [("flip", ("a", "a"))]


def test_a_strand_through_a_stretched_joint_gap_is_seen() -> None:
    # Cable a's links 4 and 5 are pulled 8 mm apart: b passes through the gap, never near a
    # link's own axis. The referee follows the centreline through the gap.
    a = _line((-0.025, 0.0, 0.0), (1.0, 0.0))
    a0, a1 = a[:-1].copy(), a[1:].copy()
    a0[5:] += [0.008, 0.0, 0.0]
    a1[5:] += [0.008, 0.0, 0.0]
    b = _line((0.004, -0.025, 0.0), (0.0, 1.0))
    ref = TopologyReferee()
    for k, z in enumerate([D, -D]):
        ref.observe([("a", a0, a1), _chain("b", b + np.array([0.0, 0.0, z]))], step=8 * k)
    assert [e.kind for e in ref.events] == ["flip"]
    assert ref.max_stretch["a"] == pytest.approx(1.0 + 0.008 / 0.05)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.2, 3.0),
    st.floats(-0.01, 0.01),
    st.floats(-0.3, 0.3),
)
def test_a_crossing_that_keeps_its_order_is_never_an_event(
    height: float, slide: float, turn: float
) -> None:
    # b under a by `height` diameters (at least 1: touching or apart), moved and turned freely.
    ref = TopologyReferee()
    a = _line((-0.025, 0.0, max(height, 1.0) * D), (1.0, 0.0))
    for k, (s, t) in enumerate([(0.0, 0.0), (slide, turn)]):
        b = _line((s - 0.025 * np.sin(t), -0.025 * np.cos(t), 0.0), (np.sin(t), np.cos(t)))
        ref.observe([_chain("a", a), _chain("b", b)], step=8 * k)
    assert ref.events == []


def _hook_path() -> tuple[FloatArray, FloatArray]:
    """A path hooked round cable a's link 5 (a along x at y = 2.5 mm, height D): over a going
    +y at x = 1 mm, round a turn beyond a, back under a going -y at x = 4 mm. The path's
    points and their arc lengths."""
    turn = np.linspace(0.0, np.pi, 9)
    out = np.stack([np.full(8, 0.001), np.linspace(-0.04, 0.006, 8), np.full(8, 2 * D)], 1)
    round_ = np.stack(
        [0.0025 - 0.0015 * np.cos(turn), 0.008 + 0.002 * np.sin(turn), D + D * np.cos(turn)], 1
    )
    back = np.stack([np.full(8, 0.004), np.linspace(0.006, -0.04, 8), np.zeros(8)], 1)
    path = np.concatenate([out, round_, back])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    return path, arc


def _hooked(slide: float) -> list[Chain]:
    """Cable a, and cable b's 5 mm links laid along :func:`_hook_path` from arc length
    `slide` on (b slides along itself round the hook)."""
    a = _line((-0.025, 0.0025, D), (1.0, 0.0))
    path, arc = _hook_path()
    at = slide + 0.005 * np.arange(13)
    b = np.stack([np.interp(at, arc, path[:, k]) for k in range(3)], axis=1)
    return [_chain("a", a), _chain("b", b)]


def _hook_slide() -> float:
    """The arc length of the hook between its crossing over a and its crossing under a."""
    path, arc = _hook_path()
    over = np.interp(0.0025, path[:8, 1], arc[:8])
    under = np.interp(0.0025, path[17:, 1][::-1], arc[17:][::-1])
    return float(under - over)


def test_a_cable_sliding_round_a_hook_within_one_interval_is_no_flip() -> None:
    """b slides along itself round a hook on a, far enough between two samples that its link
    over a at the first is under a at the second: the same pair of links crosses in the
    other order without anything passing through. Read at every physics step between the
    samples, the referee sees the slide; given the two samples only, it takes it for a flip."""
    slide = _hook_slide()
    start = 0.004
    both = [_hooked(start), _hooked(start + slide)]
    steps = [_hooked(start + slide * k / 8) for k in range(1, 8)]
    coarse = TopologyReferee()
    coarse.observe(both[0], step=0)
    coarse.observe(both[1], step=8)
    assert [e.kind for e in coarse.events] == ["flip"]  # the same link pair, swapped
    fine = TopologyReferee()
    fine.observe(both[0], step=0)
    fine.observe(both[1], step=8, between=steps)
    assert fine.events == []
    assert fine.min_clearance > 0.75  # nothing came near a pass-through


def test_a_flip_through_a_level_step_is_still_a_flip_at_step_resolution() -> None:
    """b pushed up through a in eight steps, one of them level with a (|dz| below the flip
    threshold): confirmed at the steps' resolution, it is one flip event."""
    ref = TopologyReferee()
    ref.observe(_crossing(over_z=D, under_z=0.0), step=0)
    steps = [_crossing(over_z=D, under_z=2 * D * k / 8) for k in range(1, 8)]
    assert any(abs(2 * D * k / 8 - D) < 1e-12 for k in range(1, 8))  # one level step
    ref.observe(_crossing(over_z=D, under_z=2 * D), step=8, between=steps)
    assert [(e.kind, e.links) for e in ref.events] == [("flip", (5, 5))]


def test_chain_stretch_counts_the_gaps_at_the_joints() -> None:
    a0 = np.array([[0.0, 0.0, 0.0], [0.006, 0.0, 0.0]])
    a1 = np.array([[0.005, 0.0, 0.0], [0.011, 0.0, 0.0]])
    assert chain_stretch(a0, a1, 0.010) == pytest.approx(1.1)


def test_the_referee_on_a_scene_samples_every_n_steps_and_leaves_the_physics_alone() -> None:
    line = np.array([[-0.075, 0.0, 0.004], [0.075, 0.0, 0.004]])
    watched, plain = Scene(), Scene()
    try:
        for scene in (watched, plain):
            scene.add_cable("a", line)
        ref = TopologyReferee(watched, every=5)
        ref.attach()
        watched.step(23)
        plain.step(23)
        assert ref.samples == 1 + 4  # the baseline, then steps 5, 10, 15, 20
        a, b = watched.centreline(watched.cables[0]), plain.centreline(plain.cables[0])
        assert np.array_equal(a, b)
        ref.detach()
        watched.step(10)
        assert ref.samples == 5
        assert ref.events == [] and ref.min_clearance == pytest.approx(1.0, abs=0.05)
    finally:
        watched.close()
        plain.close()
    with pytest.raises(InvalidArgumentError, match="positive int"):
        Scene.add_step_hook(watched, 0, ref.sample)
    with pytest.raises(InvalidArgumentError, match="no scene"):
        TopologyReferee().attach()


def test_an_episode_records_the_referee_and_a_clean_one_is_no_fault() -> None:
    result = run_episode("straight", budget=2)
    assert result.success and result.pass_throughs == 0 and result.first_pass_through is None
    assert result.min_clearance is not None and 0.9 < result.min_clearance < 1.1
    # The opening pull stretches even a straight cable (about 1.5x today: issue #14).
    assert set(result.max_stretch) == {"a"} and result.max_stretch["a"] > 1.0
    assert result.referee_seconds > 0.0


def test_a_pass_through_ends_the_episode_as_a_fault_never_a_success(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from knotgraph_sim import _topology

    # Every pair of a straight cable counts as too close: the baseline sample is an event.
    monkeypatch.setattr(_topology, "CLOSE_FRACTION", 10 * CLOSE_FRACTION)
    result = run_episode("straight", budget=2)
    assert not result.success and result.failure_mode == FailureMode.PASS_THROUGH
    assert result.total_actions == 0 and result.pass_throughs >= 1
    assert result.first_pass_through is not None
    assert result.first_pass_through["kind"] == "close"
    assert result.first_pass_through["cables"] == ["a", "a"]
    assert "close of cables a/a" in result.note


def test_closure_invariants_read_the_catalogue_knots() -> None:
    from knotgraph import catalog

    eight = closure_invariants(catalog.get("figure_eight").curves(variant="loose", seed=None))
    assert eight["cable_knots"] == [(1, -3, 1)] and eight["linking"] == [[0]]
    sheet = closure_invariants(catalog.get("sheet_bend").curves(variant="loose", seed=None))
    assert sheet["cable_knots"] == [(1,), (1,)]
    assert [abs(v) for v in np.ravel(sheet["linking"])] == [0, 1, 1, 0]  # the Hopf link


def test_the_bench_table_has_the_referee_columns(tmp_path: object) -> None:
    from pathlib import Path

    from knotgraph_sim.cli import write_outputs

    base = {
        "knot": "k",
        "success": True,
        "failure_mode": None,
        "disentangling_actions": 1,
        "recovery_actions": 0,
        "total_actions": 2,
        "wall_time": 2.0,
        "tier": 1,
        "colour_setting": "red-white",
        "planner_name": "hulk",
    }
    records = [
        {**base, "seed": 0, "pass_throughs": 0, "min_clearance": 0.8, "max_stretch": {"a": 1.3}},
        {
            **base,
            "seed": 1,
            "success": False,
            "failure_mode": "pass-through",
            "pass_throughs": 2,
            "min_clearance": 0.2,
            "max_stretch": {"a": 1.1, "b": 1.7},
        },
        {**base, "seed": 2},  # written before the referee: no columns
    ]
    out = Path(str(tmp_path))
    (row,) = write_outputs(records, str(out), tiers=(1,), planners=("hulk",))
    assert (row["pass_throughs"], row["min_clearance"], row["max_stretch"]) == (2, 0.2, 1.7)
    table = (out / "bench.md").read_text().splitlines()
    assert table[0].endswith("| pass-throughs | min clearance | max stretch |")
    assert table[2].endswith("| pass-through: 1 | 2 | 0.2 | 1.7 |")
    (old,) = write_outputs([records[2]], str(out), tiers=(1,), planners=("hulk",))
    assert old["pass_throughs"] is None
    assert (out / "bench.md").read_text().splitlines()[2].endswith("| - | - | - | - |")
