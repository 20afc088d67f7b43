"""Tests of the geometric builders from_polylines and from_stacked_polylines.

The reference is an independent O(N^2) crossing finder written here in exact rational arithmetic
(``fractions.Fraction``), compared with the library on hypothesis-generated random walks.
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import combinations
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from knotgraph import Configuration, HalfEdge, Pass, from_polylines, from_stacked_polylines
from knotgraph._canonical import canonical_form
from knotgraph.exceptions import GeometryError
from knotgraph.strategies import geometric_configurations

# -- the brute-force reference -----------------------------------------------------------------


class DegenerateError(Exception):
    """The reference found touching / overlapping / equal-height geometry."""


def _orient(p: Any, q: Any, r: Any) -> Fraction:
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _on_segment(p: Any, a: Any, b: Any) -> bool:
    if _orient(a, b, p) != 0:
        return False
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def reference_events(polylines: list[np.ndarray], exact: bool = True) -> list[tuple[Any, ...]]:
    """Every pairwise crossing ``(cable, s, cable, s, point)`` with the top side first.

    ``s`` is the cable parameter (segment index + t). Raises :class:`DegenerateError` on a
    zero-length segment, a vertex on a segment it does not end, an overlap, or equal heights.
    With `exact`, all arithmetic is rational; otherwise plain floats (general-position input).
    """
    number = Fraction if exact else float
    pts = [[tuple(number(float(v)) for v in p) for p in line] for line in polylines]
    segs = [
        (c, i, line[i], line[i + 1]) for c, line in enumerate(pts) for i in range(len(line) - 1)
    ]
    for _, _, a, b in segs:
        if a[:2] == b[:2]:
            raise DegenerateError("zero-length")
    events = []
    for (ca, ia, a0, a1), (cb, ib, b0, b1) in combinations(segs, 2):
        if ca == cb and ib == ia + 1:  # neighbours share a0/a1 = b0: only a fold is degenerate
            if _on_segment(b1, a0, a1) or _on_segment(a0, b0, b1):
                raise DegenerateError("fold")
            continue
        if any(
            _on_segment(p, s, e)
            for p, s, e in ((b0, a0, a1), (b1, a0, a1), (a0, b0, b1), (a1, b0, b1))
        ):
            raise DegenerateError("touch")
        o1, o2 = _orient(a0, a1, b0), _orient(a0, a1, b1)
        o3, o4 = _orient(b0, b1, a0), _orient(b0, b1, a1)
        if (o1 > 0) != (o2 > 0) and (o3 > 0) != (o4 > 0):
            ta, tb = o3 / (o3 - o4), o1 / (o1 - o2)
            za = a0[2] + ta * (a1[2] - a0[2])
            zb = b0[2] + tb * (b1[2] - b0[2])
            if za == zb:
                raise DegenerateError("equal heights")
            point = (a0[0] + ta * (a1[0] - a0[0]), a0[1] + ta * (a1[1] - a0[1]))
            if za > zb:
                events.append((ca, ia + ta, cb, ib + tb, point))
            else:
                events.append((cb, ib + tb, ca, ia + ta, point))
    return events


def reference_sequences(
    n_cables: int, events: list[tuple[Any, ...]]
) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Each cable's (crossing number, depth) passes, crossings numbered by first appearance."""
    incidences: list[list[tuple[Fraction, int, int]]] = [[] for _ in range(n_cables)]
    for e, (top, s_top, bottom, s_bottom, _) in enumerate(events):
        incidences[top].append((s_top, e, 0))
        incidences[bottom].append((s_bottom, e, 1))
    numbers: dict[int, int] = {}
    result = []
    for inc in incidences:
        inc.sort()
        result.append(tuple((numbers.setdefault(e, len(numbers)), d) for _, e, d in inc))
    return tuple(result)


def sequences(config: Configuration) -> tuple[tuple[tuple[int, int], ...], ...]:
    """The library's passes in the same first-appearance numbering."""
    numbers: dict[str, int] = {}
    return tuple(
        tuple((numbers.setdefault(p.crossing, len(numbers)), p.depth) for p in cable.passes)
        for cable in config.cables
    )


def check_geometry(config: Configuration, polylines: list[np.ndarray]) -> None:
    """Polylines start and end exactly at their vertices and retrace the input."""
    geometry = config.geometry
    assert geometry is not None and geometry.edges is not None
    for cable, ends, lines, source in zip(
        config.cables, geometry.ends, geometry.edges, polylines, strict=True
    ):
        vertices = [ends[0], *(geometry.crossings[p.crossing] for p in cable.passes), ends[1]]
        assert len(lines) == len(vertices) - 1
        retraced: list[tuple[float, float]] = []
        for k, line in enumerate(lines):
            assert line is not None and len(line) >= 2
            assert line[0] == vertices[k] and line[-1] == vertices[k + 1]
            inner = list(line[1:-1])
            retraced += inner
        original = [tuple(map(float, p[:2])) for p in source]
        # without merging, the interior points are exactly the input vertices between the ends
        assert [tuple(p) for p in retraced] == original[1:-1]
        assert ends == (original[0], original[-1])


def check_rotation_matches_geometry(config: Configuration) -> None:
    """At each crossing, the CCW order of the edges' first steps is the planar map's."""
    geometry = config.geometry
    assert geometry is not None and geometry.edges is not None and config.planar_map is not None
    for name in config.crossing_names:
        centre = geometry.crossings[name]
        angles = {}
        for depth, ref in enumerate(config.stack(name)):
            lines = geometry.edges[config.cable_position(ref.cable)]
            before, after = lines[ref.index], lines[ref.index + 1]
            assert before is not None and after is not None
            for side, towards in ((0, before[-2]), (1, after[1])):
                angle = math.atan2(towards[1] - centre[1], towards[0] - centre[0]) % (2 * math.pi)
                angles[HalfEdge(depth, side)] = angle  # type: ignore[arg-type]
        observed = sorted(angles, key=angles.__getitem__)
        rotation = list(config.planar_map[name])
        start = rotation.index(observed[0])
        assert rotation[start:] + rotation[:start] == observed


# -- strategies --------------------------------------------------------------------------------


@st.composite
def lattice_walks(draw: st.DrawFn) -> list[np.ndarray]:
    """1-3 cables on an integer lattice with integer heights: plenty of degenerate cases."""
    n = draw(st.integers(1, 3))
    cables = []
    for _ in range(n):
        length = draw(st.integers(2, 10))
        start = draw(st.tuples(st.integers(0, 8), st.integers(0, 8)))
        steps = draw(
            st.lists(
                st.tuples(st.integers(-3, 3), st.integers(-3, 3)),
                min_size=length - 1,
                max_size=length - 1,
            )
        )
        xy = np.cumsum(np.array([start, *steps], dtype=float), axis=0)
        z = np.array(draw(st.lists(st.integers(0, 20), min_size=length, max_size=length)), float)
        cables.append(np.c_[xy, z])
    return cables


def random_walks(seed: int, n_cables: int, points: int, scale: float = 1.0) -> list[np.ndarray]:
    """General-position random walks (floats from a seeded generator)."""
    rng = np.random.default_rng(seed)
    return [
        np.c_[
            scale * np.cumsum(rng.normal(size=(points, 2)), axis=0),
            rng.uniform(0, 1, size=points),
        ]
        for _ in range(n_cables)
    ]


# -- brute force comparison --------------------------------------------------------------------


@given(lattice_walks())
def test_matches_brute_force_on_lattice_walks(cables: list[np.ndarray]) -> None:
    try:
        events = reference_events(cables)
    except DegenerateError:
        with pytest.raises(GeometryError):
            from_polylines(cables, merge_radius=0)
        return
    points = [e[4] for e in events]
    config = from_polylines(cables, merge_radius=0)
    assert config.pairwise_crossing_count == len(events)
    if len(set(points)) == len(points):  # concurrent crossings have no order along a cable
        assert sequences(config) == reference_sequences(len(cables), events)
        check_geometry(config, cables)


@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(2, 40))
def test_matches_brute_force_on_random_walks(seed: int, n_cables: int, points: int) -> None:
    cables = random_walks(seed, n_cables, points)
    events = reference_events(cables, exact=False)
    config = from_polylines(cables, merge_radius=0)
    assert config.crossing_count == len(events)
    assert sequences(config) == reference_sequences(n_cables, events)
    check_geometry(config, cables)
    check_rotation_matches_geometry(config)
    # the polylines are attached without revalidation: the full validator must accept them
    assert Configuration.model_validate(config.model_dump()) == config


# -- invariance --------------------------------------------------------------------------------


def _structure(cables: list[np.ndarray], **kwargs: Any) -> Configuration:
    return canonical_form(from_polylines(cables, **kwargs))


@settings(max_examples=40)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 3),
    st.integers(2, 30),
    st.floats(-10, 10),
    st.floats(-10, 10),
    st.floats(0, 2 * math.pi),
)
def test_invariant_under_translation_and_rotation(
    seed: int, n_cables: int, points: int, dx: float, dy: float, angle: float
) -> None:
    cables = random_walks(seed, n_cables, points, scale=0.1)
    c, s = math.cos(angle), math.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    moved = [line @ turn.T + np.array([dx, dy, 0.0]) for line in cables]
    try:
        expected = _structure(cables)
    except GeometryError as err:  # a merge rule; it must not depend on the pose either
        with pytest.raises(GeometryError) as again:
            _structure(moved)
        assert again.value.rule == err.rule
        return
    assert _structure(moved) == expected


@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1), st.integers(2, 3), st.integers(2, 30), st.randoms())
def test_invariant_under_relabelling(seed: int, n_cables: int, points: int, rnd: Any) -> None:
    cables = random_walks(seed, n_cables, points, scale=0.1)
    names = [f"c{i}" for i in range(n_cables)]
    order = list(range(n_cables))
    rnd.shuffle(order)
    try:
        original = from_polylines(cables, names=names)
    except GeometryError:
        assume(False)
    shuffled = from_polylines([cables[i] for i in order], names=[f"k{i}" for i in order])
    assert canonical_form(shuffled) == canonical_form(original)
    # and cable by cable: the same passes in the same first-appearance numbering per crossing
    by_name = {c.name[1:]: c for c in shuffled.cables}
    renamed = {}
    for cable in original.cables:
        twin = by_name[cable.name[1:]]
        assert [p.depth for p in twin.passes] == [p.depth for p in cable.passes]
        for mine, theirs in zip(cable.passes, twin.passes, strict=True):
            assert renamed.setdefault(mine.crossing, theirs.crossing) == theirs.crossing


# -- hand-made cases ---------------------------------------------------------------------------


def test_kink() -> None:
    cable = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 1), (1, -1, 1), (3, -1, 1)]
    config = from_polylines([cable], names=["rope"])
    assert config.cables[0].passes == (Pass("x0", 1), Pass("x0", 0))
    assert config.geometry is not None and config.geometry.edges is not None
    assert config.geometry.crossings == {"x0": (1.0, 0.0)}
    assert config.geometry.edges[0] == (
        ((0.0, 0.0), (1.0, 0.0)),
        ((1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 0.0)),
        ((1.0, 0.0), (1.0, -1.0), (3.0, -1.0)),
    )
    assert config.planar_map == {
        "x0": (HalfEdge(1, 1), HalfEdge(0, 0), HalfEdge(1, 0), HalfEdge(0, 1))
    }
    check_rotation_matches_geometry(config)


def test_kink_tighter_than_merge_radius_is_dropped() -> None:
    tiny = [(0, 0, 0), (0.002, 0, 0), (0.002, 0.001, 0), (0.001, 0.001, 1), (0.001, -0.001, 1),
            (0.003, -0.001, 1)]  # fmt: skip
    assert from_polylines([tiny]).crossing_count == 0
    assert from_polylines([tiny], merge_radius=0.001).crossing_count == 1


def test_two_cable_twist() -> None:
    a = [(0.0, 0.0, 0.01), (0.3, 0.0, 0.01)]
    b = [(0.0, -0.1, 0.0), (0.1, 0.1, 0.01), (0.2, -0.1, 0.03)]
    config = from_polylines([a, b], names=["a", "b"], bounds=(-1, -1, 1, 1))
    assert [c.passes for c in config.cables] == [
        (Pass("x0", 0), Pass("x1", 1)),
        (Pass("x0", 1), Pass("x1", 0)),
    ]
    assert config.geometry is not None and config.geometry.bounds == (-1, -1, 1, 1)
    assert config.geometry.ends == (((0.0, 0.0), (0.3, 0.0)), ((0.0, -0.1), (0.2, -0.1)))
    check_rotation_matches_geometry(config)


def _three_lines(offset: float = 1e-4) -> list[list[tuple[float, float, float]]]:
    lines = []
    for k, (angle, height) in enumerate(
        ((0.0, 0.03), (math.pi / 3, 0.01), (2 * math.pi / 3, 0.02))
    ):
        c, s = math.cos(angle), math.sin(angle)
        ox, oy = -s * offset * k, c * offset * k  # shift each line a little off the origin
        lines.append([(ox - 0.1 * c, oy - 0.1 * s, height), (ox + 0.1 * c, oy + 0.1 * s, height)])
    return lines


def test_three_nearly_concurrent_lines_make_one_stacked_crossing() -> None:
    config = from_polylines(_three_lines(), names=["a", "b", "c"])
    assert config.crossing_count == 1
    assert [ref.cable for ref in config.stack("x0")] == ["a", "c", "b"]
    assert config.planar_map is not None and len(config.planar_map["x0"]) == 6
    assert config.planar_map["x0"] == (
        HalfEdge(0, 1), HalfEdge(2, 1), HalfEdge(1, 1), HalfEdge(0, 0), HalfEdge(2, 0),
        HalfEdge(1, 0),
    )  # fmt: skip
    assert config.geometry is not None
    x, y = config.geometry.crossings["x0"]
    assert math.hypot(x, y) < 2e-4
    # unmerged, the same lines give three pairwise crossings
    assert from_polylines(_three_lines(), merge_radius=0).crossing_count == 3


def test_cable_crossing_another_twice() -> None:
    a = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)]
    b = [(0.2, 0.5, 1.0), (0.3, -0.5, 1.0), (0.7, -0.5, 1.0), (0.8, 0.5, 1.0)]
    config = from_polylines([a, b], names=["a", "b"])
    assert [c.passes for c in config.cables] == [
        (Pass("x0", 1), Pass("x1", 1)),
        (Pass("x0", 0), Pass("x1", 0)),
    ]
    assert config.geometry is not None and config.geometry.edges is not None
    x0, x1 = config.geometry.crossings["x0"], config.geometry.crossings["x1"]
    assert x0 == pytest.approx((0.25, 0.0)) and x1 == pytest.approx((0.75, 0.0))
    assert config.geometry.edges[0][1] == (x0, x1)  # a's middle edge is the straight bigon side
    assert config.geometry.edges[1][1] == (x0, (0.3, -0.5), (0.7, -0.5), x1)


def test_clusters_that_are_not_stacks_stay_unmerged() -> None:
    """Merged, every two passes cross once; a tight bigon, twist or hairpin would change that."""
    a = [(0.0, 0.0, 0.5), (1.0, 0.0, 0.5)]
    bigon = [(0.5, 0.002, 1.0), (0.501, -0.002, 1.0), (0.502, 0.002, 1.0)]
    twist = [(0.5, 0.002, 1.0), (0.501, -0.002, 1.0), (0.502, 0.002, -1.0)]
    for b, depths in ((bigon, (1, 1)), (twist, (1, 0))):
        config = from_polylines([a, b], names=["a", "b"])
        assert config.crossing_count == 2
        assert tuple(p.depth for p in config.cables[0].passes) == depths
        assert Configuration.model_validate(config.model_dump()) == config


def test_cable_returning_to_a_cluster_is_not_merged_with_itself() -> None:
    b = [(0.0, 0.0, 0.5), (1.0, 0.0, 0.5)]
    a = [(0.5, 0.1, 1.0), (0.5, -0.1, 1.0), (0.9, -0.1, 0.0), (0.9, 0.2, 0.0), (0.501, 0.2, 0.0),
         (0.501, -0.05, 0.0)]  # fmt: skip
    config = from_polylines([a, b], names=["a", "b"])
    # a's two passes near x = 0.5 do not cross each other, so they are no stack: three crossings
    assert config.cables[0].passes == (Pass("x0", 0), Pass("x1", 1), Pass("x2", 1))
    assert config.cables[1].passes == (Pass("x0", 1), Pass("x2", 0), Pass("x1", 0))


def test_merged_planar_map_follows_the_drawing() -> None:
    """Three curved runs through one cluster: the planar map is the order the cables leave it."""
    lines = _three_lines()
    lines[0] = [lines[0][0], (0.0, -2e-4, 0.03), lines[0][1]]  # bend cable a inside the cluster
    config = from_polylines(lines, names=["a", "b", "c"])
    assert config.crossing_count == 1
    assert Configuration.model_validate(config.model_dump()) == config
    assert config.planar_map is not None and len(config.planar_map["x0"]) == 6


# -- from_stacked_polylines --------------------------------------------------------------------


def test_stacked_twist_and_occurrences() -> None:
    cable = [(0, 0), (2, 0), (2, 1), (1, 1), (1, -1), (3, -1)]
    config = from_stacked_polylines([cable], {(1.0, 0.0): [("rope", 1), ("rope", 0)]},
                                    names=["rope"])  # fmt: skip
    assert config.cables[0].passes == (Pass("x0", 1), Pass("x0", 0))
    with pytest.raises(GeometryError, match="cable 'rope' passes the crossing") as err:
        from_stacked_polylines([cable], {(1.0, 0.0): ["rope", "rope"]}, names=["rope"])
    assert err.value.rule == "stack-passes"


@settings(max_examples=30)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(2, 30))
def test_stacked_agrees_with_heights(seed: int, n_cables: int, points: int) -> None:
    cables = random_walks(seed, n_cables, points, scale=0.1)
    names = [f"c{i}" for i in range(n_cables)]
    try:
        config = from_polylines(cables, names=names)
    except GeometryError:
        assume(False)
    assert config.geometry is not None
    stacks = {}
    for name in config.crossing_names:
        order = []
        for ref in config.stack(name):
            passes = config.cable(ref.cable).passes
            occurrence = sum(1 for p in passes[: ref.index] if p.crossing == name)
            order.append((ref.cable, occurrence))
        stacks[config.geometry.crossings[name]] = order
    flat = [line[:, :2] for line in cables]
    assert from_stacked_polylines(flat, stacks, names=names) == config
    assert from_stacked_polylines(flat, list(stacks.items()), names=names) == config


def test_stacked_errors() -> None:
    a, b = [(0.0, 0.0), (0.3, 0.0)], [(0.0, -0.1), (0.1, 0.1), (0.2, -0.1)]
    both = {(0.05, 0.0): ["a", "b"], (0.15, 0.0): ["b", "a"]}
    cases = [
        ({(0.05, 0.0): ["a", "b"]}, "stack-missing", r"\(0\.15, 0\).*cable 'a'"),
        ({**both, (0.5, 0.5): ["a", "b"]}, "stack-without-crossing", r"stack at \(0\.5, 0\.5\)"),
        ({**both, (0.0501, 0.0): ["a", "b"]}, "stack-duplicate", r"\(0\.0501, 0\)"),
        ({**both, (0.05, 0.0): ["a"]}, "stack-passes", "exactly once"),
        ({**both, (0.05, 0.0): ["a", "c"]}, "stack-passes", "cable 'c'"),
        ({**both, (0.05, 0.0): ["a", 3]}, "stack-format", "3"),
        ({**both, (0.05, 0.0): "ab"}, "stack-format", "'ab'"),
    ]
    for stacks, rule, pattern in cases:
        with pytest.raises(GeometryError, match=pattern) as err:
            from_stacked_polylines([a, b], stacks, names=["a", "b"])
        assert err.value.rule == rule, stacks


# -- degenerate geometry: one test per rule ----------------------------------------------------


def _raises(rule: str, pattern: str, *polylines: Any, **kwargs: Any) -> None:
    with pytest.raises(GeometryError, match=pattern) as err:
        from_polylines(list(polylines), names=["a", "b"][: len(polylines)], **kwargs)
    assert type(err.value) is GeometryError
    assert err.value.rule == rule


A = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)]


def test_nan_and_inf() -> None:
    _raises("finite-coordinates", "cable 'b' point 1", A, [(0, 1, 0), (0, math.nan, 0)])
    _raises("finite-coordinates", "cable 'a' point 0", [(math.inf, 0, 0), (1, 0, 0)])


def test_fewer_than_two_points() -> None:
    _raises("polyline-two-points", "cable 'b'", A, [(0.0, 1.0, 0.0)])


def test_wrong_shape() -> None:
    _raises("polyline-shape", r"cable 'b'.*\(2, 2\)", A, [(0.0, 1.0), (1.0, 1.0)])
    _raises("polyline-shape", "cable 'a'", [(0.0, 1.0, 0.0), (1.0, 1.0)])
    _raises("polyline-shape", "no polylines")
    with pytest.raises(GeometryError, match="1 names given for 2") as err:
        from_polylines([A, A], names=["a"])
    assert err.value.rule == "polyline-shape"
    with pytest.raises(GeometryError, match="shape") as err:
        from_stacked_polylines([A], {})
    assert err.value.rule == "polyline-shape"


def test_zero_length_segment() -> None:
    line = [(0, 1, 0), (1, 1, 0), (1, 1, 5), (2, 1, 0)]  # a vertical step is zero-length too
    _raises("zero-length-segment", "cable 'b' segment 1", A, line)


def test_collinear_overlap() -> None:
    _raises(
        "collinear-overlap",
        "cable 'a' segment 0 and cable 'b' segment 1",
        A,
        [(0.5, 1, 1), (0.5, 0, 1), (2, 0, 1)],
    )


def test_fold_back_is_a_collinear_overlap() -> None:
    _raises("collinear-overlap", "cable 'a' segment 0 and segment 1", [(0, 0, 0), (1, 0, 0),
            (0.5, 0, 1)])  # fmt: skip


def test_vertex_on_segment() -> None:
    _raises(
        "vertex-on-segment",
        "cable 'b' point 1 .* lies on cable 'a' segment 0",
        A,
        [(0.5, 1, 1), (0.5, 0, 1), (0.7, 1, 1)],
    )
    # an end resting on another cable
    _raises("vertex-on-segment", "cable 'b' point 0", A, [(0.5, 0, 1), (0.5, 1, 1)])
    # a cable through one of its own vertices
    own = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0.5, 0.5, 1), (1, 0, 1), (2, 0, 1)]
    _raises("vertex-on-segment", "cable 'a' point 4", own)


def test_equal_heights() -> None:
    _raises(
        "equal-heights",
        "cable 'a' segment 0 and cable 'b' segment 0 cross at",
        A,
        [(0.5, 1, 0), (0.5, -1, 0)],
    )
    _raises("equal-heights", "cable 'a'", A, [(0.5, 1, 0.0), (0.5, -1, 1e-6)])
    assert from_polylines([A, [(0.5, 1, 0.0), (0.5, -1, 1e-5)]]).crossing_count == 1


def test_bad_merge_radius() -> None:
    _raises("merge-radius", "merge_radius", A, merge_radius=-1.0)
    _raises("merge-radius", "merge_radius", A, merge_radius=math.nan)
    _raises("merge-radius", "merge_radius", A, merge_radius="0.005")  # no string taken for a number
    _raises("merge-radius", "merge_radius", A, merge_radius=True)


def test_bad_height_tolerance() -> None:
    """A negative tolerance let two equal heights through and picked an order silently."""
    level = [(0.5, -1.0, 0.0), (0.5, 1.0, 0.0)]
    for bad in (-1.0, math.nan, math.inf, True, "0"):
        _raises("height-tolerance", "height_tolerance", A, level, height_tolerance=bad)


def test_huge_coordinates_are_out_of_range() -> None:
    """1e154 overflowed inside the assembly (a numpy ValueError); now the model's range."""
    _raises("coordinate-range", "cable 'a' point 1", [(0.0, 0.0, 0.0), (1e154, 0.0, 0.0)])


def test_touching_within_tolerance_is_refused() -> None:
    _raises("vertex-on-segment", "cable 'b' point 0", A, [(0.5, 1e-10, 1), (0.5, 1, 1)])
    assert from_polylines([A, [(0.5, 1e-8, 1), (0.5, 1, 1)]]).crossing_count == 0


def test_long_segments_among_short_ones() -> None:
    """A long segment is split into grid-sized pieces; no crossing may be lost."""
    rng = np.random.default_rng(1)
    xs = np.linspace(0, 1, 201)
    wiggle = np.c_[xs, 0.01 * np.sin(xs * 300), np.zeros_like(xs)]
    diagonal = np.array([[0.0, -1.0, 1.0], [1.0, 1.0, 1.0], [0.3, 1.0, 2.0], [0.35, -1.0, 3.0]])
    wiggle[:, 2] = rng.uniform(-0.1, 0.1)
    cables = [wiggle, diagonal]
    events = reference_events(cables)
    config = from_polylines(cables, merge_radius=0)
    assert config.crossing_count == len(events) == 3  # two with the wiggle, one self-crossing


def test_cyclic_stack_is_refused() -> None:
    """Three lines through a 1 mm triangle, each over the next: no stack exists."""
    p_ab, p_bc, p_ca = np.array([0.0, 0.0]), np.array([1e-3, 0.0]), np.array([5e-4, 8.66e-4])

    def line(p: np.ndarray, q: np.ndarray, zp: float, zq: float) -> list[tuple[float, ...]]:
        d = (q - p) / np.linalg.norm(q - p)
        out = []
        for s in (-0.1, 0.1 + float(np.linalg.norm(q - p))):
            t = s / float(np.linalg.norm(q - p))
            x, y = p + s * d
            out.append((float(x), float(y), zp + t * (zq - zp)))
        return out

    lines = [
        line(p_ab, p_ca, 2.0, 0.0),  # a: over b at p_ab, under c at p_ca
        line(p_ab, p_bc, 1.0, 2.0),  # b: under a at p_ab, over c at p_bc
        line(p_bc, p_ca, 1.0, 2.0),  # c: under b at p_bc, over a at p_ca
    ]
    with pytest.raises(GeometryError, match="cyclically") as err:
        from_polylines(lines, names=["a", "b", "c"])
    assert err.value.rule == "merge-ambiguous"
    assert "cable 'a'" in str(err.value) and "cable 'c'" in str(err.value)
    assert from_polylines(lines, merge_radius=0).crossing_count == 3


# -- planar maps of clusters and of strands through one point (regressions) --------------------


def _cyclic(rotation: tuple[HalfEdge, ...] | None, expected: list[HalfEdge]) -> bool:
    assert rotation is not None and len(rotation) == len(expected)
    start = list(rotation).index(expected[0])
    return list(rotation[start:] + rotation[:start]) == expected


@st.composite
def table_polylines(draw: st.DrawFn) -> list[list[tuple[float, float, float]]]:
    """The polylines behind ``geometric_configurations(cables=(1, 4), points=(4, 24))``."""
    xy = st.floats(0.0, 0.2, allow_nan=False, allow_infinity=False)
    z = st.floats(0.0, 0.03, allow_nan=False, allow_infinity=False)
    lines = []
    for _ in range(draw(st.integers(1, 4))):
        count = draw(st.integers(4, 24))
        lines.append(draw(st.lists(st.tuples(xy, xy, z), min_size=count, max_size=count)))
    return lines


# found by hypothesis: a kink tighter than merge_radius just before a pass in the same cluster
KINK_BEFORE_A_PASS = [
    [(0.0546875, 0.046875, 0.0), (0.12890625, 0.11328125, 0.0),
     (0.125, 0.109375, 0.019552247487663023), (0.0, 0.125, 0.012943288918166427),
     (0.125, 0.0, 0.021352035933128448), (0.1328125, 0.1875, 0.013636397556402604),
     (0.0859375, 0.0, 0.01100603728210631)],
]  # fmt: skip

# found by hypothesis on lattice walks: cable 1 passes (6, 11/3) twice and cable 0 once
THROUGH_ONE_LATTICE_POINT = [
    [(0, 0, 0), (0, -1, 0), (1, -1, 0), (2, -1, 0), (3, -1, 0), (3, 0, 0), (4, 3, 0), (7, 4, 1),
     (7, 5, 0)],
    [(7, 3, 0), (5, 4, 0), (8, 3, 0), (8, 2, 0), (6, 2, 0), (6, 4, 1)],
]  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(table_polylines(), st.sampled_from([0.0, 0.005, 0.012]))
@example(KINK_BEFORE_A_PASS, 0.012)
@example(THROUGH_ONE_LATTICE_POINT, 0.0)
def test_random_polylines_give_a_valid_planar_map_or_a_geometry_error(
    lines: list[list[tuple[float, float, float]]], merge_radius: float
) -> None:
    """Every input is either realisable (the full validator accepts it) or a GeometryError."""
    try:
        config = from_polylines(lines, merge_radius=merge_radius)
    except GeometryError:
        return
    assert Configuration.model_validate(config.model_dump()) == config


@settings(max_examples=50, deadline=None)
@given(geometric_configurations(cables=(1, 4), points=(4, 24), merge_radius=0.012))
def test_geometric_configurations_with_merging_are_valid(config: Configuration) -> None:
    # the strategy rejects only GeometryError; a NotPlanarError from the builder fails here
    assert config.planar_map is not None
    assert Configuration.model_validate(config.model_dump()) == config


def test_pass_after_a_dropped_kink_follows_its_own_segment() -> None:
    """A run whose first pairwise crossing is a dropped tight kink: the map is the pass's own."""
    s = 0.001
    a = [(-0.05, 0, 0), (2 * s, 0, 0), (2 * s, s, 0), (s, s, 1), (s, -4 * s, 1)]  # kink, then down
    b = [(-0.05, -0.0005, 0.5), (-0.0005, -0.0005, 0.5), (0.0105, -0.0115, 0.5)]  # down-right
    config = from_polylines([a, b], names=["a", "b"])
    assert config.cables[0].passes == (Pass("x0", 0),)  # the kink went, the pass over b stays
    # a leaves the crossing up (end 0) and down (end 1); b up-left (end 0) and down-right (end 1)
    expected = [HalfEdge(0, 0), HalfEdge(1, 0), HalfEdge(0, 1), HalfEdge(1, 1)]
    assert config.planar_map is not None and _cyclic(config.planar_map["x0"], expected)


def test_kink_before_a_pass_in_a_cluster_is_planar() -> None:
    config = from_polylines(KINK_BEFORE_A_PASS, merge_radius=0.012)
    assert Configuration.model_validate(config.model_dump()) == config
    assert config.crossing_count == 4


def _bar_through_a_cross() -> list[list[tuple[float, float, float]]]:
    bar = [(-0.5, 0.0, 0.0), (0.5, 0.0, 0.0)]
    cross = [(-1.0, -1.0, 1.0), (1.0, 1.0, 2.0), (1.0, -1.0, 2.0), (-1.0, 1.0, 3.0)]
    return [bar, cross]


@pytest.mark.parametrize("merge_radius", [0.0, 0.005])
def test_three_strands_through_one_point_are_one_stacked_crossing(merge_radius: float) -> None:
    """Exactly concurrent strands have no order along the cables: they are one stack."""
    config = from_polylines(_bar_through_a_cross(), names=["a", "b"], merge_radius=merge_radius)
    assert config.crossing_count == 1 and config.pairwise_crossing_count == 3
    assert config.cables[0].passes == (Pass("x0", 2),)
    assert config.cables[1].passes == (Pass("x0", 1), Pass("x0", 0))  # b at z = 1.5, then 2.5
    assert config.geometry is not None and config.geometry.crossings == {"x0": (0.0, 0.0)}
    # CCW from angle 0: a (0 deg), b's first pass (45 deg), b's second (135 deg) to their end 1,
    # then the opposite half-edges
    expected = [HalfEdge(2, 1), HalfEdge(1, 1), HalfEdge(0, 1), HalfEdge(2, 0), HalfEdge(1, 0),
                HalfEdge(0, 0)]  # fmt: skip
    assert config.planar_map is not None and _cyclic(config.planar_map["x0"], expected)
    check_rotation_matches_geometry(config)
    assert Configuration.model_validate(config.model_dump()) == config


def test_strands_through_one_lattice_point() -> None:
    config = from_polylines(THROUGH_ONE_LATTICE_POINT, merge_radius=0)
    assert config.pairwise_crossing_count == len(reference_events(
        [np.array(line, dtype=float) for line in THROUGH_ONE_LATTICE_POINT]))  # fmt: skip
    stacked = [name for name in config.crossing_names if len(config.stack(name)) == 3]
    assert len(stacked) == 1
    assert config.geometry is not None
    assert config.geometry.crossings[stacked[0]] == pytest.approx((6.0, 11 / 3))
    check_rotation_matches_geometry(config)
    # three exact lines through the origin, every order of cables and heights
    lines = [[(-1.0, 0.0, 0.0), (1.0, 0.0, 0.0)], [(0.0, -1.0, 1.0), (0.0, 1.0, 1.0)],
             [(-1.0, -1.0, 2.0), (1.0, 1.0, 2.0)]]  # fmt: skip
    for order in ([0, 1, 2], [2, 0, 1], [1, 2, 0]):
        config = from_polylines([lines[k] for k in order], merge_radius=0)
        assert config.crossing_count == 1 and config.pairwise_crossing_count == 3
        check_rotation_matches_geometry(config)


def test_strand_through_a_tight_kinks_crossing_is_refused() -> None:
    """A kink shorter than merge_radius whose crossing another strand goes through exactly."""
    s = 0.001
    kink = [(0, 0, 0), (2 * s, 0, 0), (2 * s, s, 0), (s, s, 1), (s, -s, 1), (-s, -s, 1)]
    strand = [(s + 0.01, -0.01, 0.5), (s - 0.01, 0.01, 0.5)]  # through the kink's crossing (s, 0)
    _raises(
        "concurrent-crossings",
        r"cable 'a' segment 0, cable 'a' segment 3 and cable 'b' segment 0 pass through one "
        r"point \(0\.001, ",
        kink,
        strand,
    )
    # without merging the kink is kept: one crossing where a passes twice and b once
    config = from_polylines([kink, strand], names=["a", "b"], merge_radius=0)
    assert config.crossing_count == 1 and config.pairwise_crossing_count == 3
    check_rotation_matches_geometry(config)
