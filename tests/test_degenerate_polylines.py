"""Degenerate geometry in the geometric builders: ``degenerate="raise"`` and ``"perturb"``.

With ``"perturb"`` every touch (a vertex on a segment, collinear overlaps, strands through one
point, near-touches within ``TOUCH_TOLERANCE``) is decided as if each point ``n`` were moved to
``p_n + eps w_n`` for an infinitesimal ``eps``. The real test of that rule is the cross-check
below: on exact-degenerate input (small integer grids, where touches and overlaps are
frequent), the symbolic result must equal the result of the default ``"raise"`` mode on a copy of
the input explicitly moved by a small concrete ``eps``.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

import knotgraph
from knotgraph import (
    Configuration,
    canonical_key,
    from_polylines,
    from_stacked_polylines,
    reduce,
)
from knotgraph._polylines import _perturbation
from knotgraph.catalog import get, list_knots
from knotgraph.exceptions import GeometryError

A = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)]

#: the rules "perturb" may still raise on these inputs (the input itself is malformed)
INPUT_RULES = {"polyline-shape", "polyline-two-points", "zero-length-segment", "finite-coordinates"}


def _moved(polylines: Sequence[Any], eps: float) -> list[np.ndarray]:
    """`polylines` with point n (numbered by cable, then index) moved by ``eps * w_n`` in x, y."""
    arrays = [np.array(line, dtype=np.float64) for line in polylines]
    w = _perturbation(sum(len(a) for a in arrays))
    out, n = [], 0
    for a in arrays:
        a = a.copy()
        a[:, :2] += eps * w[n : n + len(a)]
        n += len(a)
        out.append(a)
    return out


def _first_stack(point: Any, passes: Sequence[tuple[str, int]]) -> list[tuple[str, int]]:
    return list(passes)  # top to bottom in cable order: any rule the same for both builds


def _stacked(
    polylines: Sequence[Any], degenerate: str = "raise", merge_radius: float = 0.005
) -> Configuration:
    return from_stacked_polylines(
        polylines,
        _first_stack,
        merge_radius=merge_radius,
        degenerate=degenerate,  # type: ignore[arg-type]
    )


# -- the reproducers, under both modes -----------------------------------------------------------

#: name -> (polylines, rule raised by "raise", the crossing counts any small perturbation gives)
REPRODUCERS: dict[str, tuple[list[list[tuple[float, float, float]]], str, set[int]]] = {
    # an end resting on another cable: the perturbation decides
    "end-on-segment": ([A, [(0.5, 0.0, 1.0), (0.5, 1.0, 1.0)]], "vertex-on-segment", {0, 1}),
    # a cable passing through the other at one of its vertices: one crossing whatever eps
    "vertex-through": (
        [A, [(0.5, -1.0, 1.0), (0.5, 0.0, 1.0), (0.6, 1.0, 1.0)]],
        "vertex-on-segment",
        {1},
    ),
    # a vertex touching the other cable and going back: no crossing whatever eps
    "vertex-bounce": (
        [A, [(0.4, 1.0, 1.0), (0.5, 0.0, 1.0), (0.6, 1.0, 1.0)]],
        "vertex-on-segment",
        {0, 2},
    ),
    # a collinear overlap, entering from above and leaving below: an odd number of crossings
    "collinear-overlap": (
        [A, [(0.2, 1.0, 1.0), (0.3, 0.0, 1.0), (0.7, 0.0, 1.0), (0.8, -1.0, 1.0)]],
        "collinear-overlap",
        {1, 3},
    ),
    # a cable folding straight back on itself, crossed by another cable at the overlap: two
    "fold-back": (
        [[(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.5, 0.0, 0.5)], [(0.7, -1.0, 1.0), (0.7, 1.0, 1.0)]],
        "collinear-overlap",
        {2},
    ),
    # three strands through one point, the third through the others' common point at a vertex
    "three-strands-at-a-vertex": (
        [
            A,
            [(0.5, -1.0, 1.0), (0.5, 1.0, 1.0)],
            [(0.0, -1.0, 2.0), (0.5, 0.0, 2.0), (1.0, 1.0, 2.0)],
        ],
        "vertex-on-segment",
        {1, 3},
    ),
    # the near-touch of #19 item 8: a vertex 4.4e-10 m from another cable's segment
    "near-touch": ([A, [(0.5, 4.4e-10, 1.0), (0.5, 1.0, 1.0)]], "vertex-on-segment", {0, 1}),
    # the same near-touch within one cable
    "near-self-touch": (
        [
            [
                (0.0, 0.0, 0.0),
                (1.0, 0.0, 0.0),
                (1.0, 1.0, 0.5),
                (0.5, 4.4e-10, 1.0),
                (0.5, -1.0, 1.0),
            ]
        ],
        "vertex-on-segment",
        {0, 1, 2},
    ),
}


@pytest.mark.parametrize("name", sorted(REPRODUCERS))
def test_reproducer_raise_mode(name: str) -> None:
    polylines, rule, _ = REPRODUCERS[name]
    with pytest.raises(GeometryError) as err:
        from_polylines(polylines)
    assert err.value.rule == rule
    with pytest.raises(GeometryError) as err:
        from_polylines(polylines, degenerate="raise")
    assert err.value.rule == rule


@pytest.mark.parametrize("name", sorted(REPRODUCERS))
def test_reproducer_perturb_mode(name: str) -> None:
    """Each reproducer fails on the old code (no `degenerate`) and builds the perturbed graph."""
    polylines, _, counts = REPRODUCERS[name]
    config = from_polylines(polylines, degenerate="perturb")
    assert config.crossing_count in counts
    # the symbolic result is that of the input moved by a small concrete eps
    for eps in (1e-4, 1e-5):
        moved = from_polylines(_moved(polylines, eps))
        assert canonical_key(moved) == canonical_key(config)


def test_three_straight_strands_through_one_point() -> None:
    """Three straight strands through one point: one stacked crossing in both modes."""
    lines = [A, [(0.5, -1.0, 1.0), (0.5, 1.0, 1.0)], [(0.0, -1.0, 2.0), (1.0, 1.0, 2.0)]]
    for mode in ("raise", "perturb"):
        config = from_polylines(lines, degenerate=mode)  # type: ignore[arg-type]
        assert config.crossing_count == 1
        assert config.stack("x0")[0].cable == "2"


def test_fold_back_crossings_are_apart() -> None:
    """The cable crossing a fold crosses its two strands one after the other, not as a stack."""
    polylines, _, _ = REPRODUCERS["fold-back"]
    config = from_polylines(polylines, degenerate="perturb")
    assert [len(c.passes) for c in config.cables] == [2, 2]
    assert config.geometry.crossings["x0"] == config.geometry.crossings["x1"] == (0.7, 0.0)


def test_unknown_degenerate_mode_is_refused() -> None:
    for bad in ("snap", "Perturb", None, 1, True):
        with pytest.raises(GeometryError, match="degenerate must be one of") as err:
            from_polylines([A], degenerate=bad)  # type: ignore[arg-type]
        assert err.value.rule == "degenerate-mode"
        assert repr(bad) in str(err.value)
        with pytest.raises(GeometryError) as err:
            from_stacked_polylines([[(0, 0), (1, 0)]], {}, degenerate=bad)  # type: ignore[arg-type]
        assert err.value.rule == "degenerate-mode"


def test_perturb_leaves_generic_input_alone() -> None:
    """Without touches, "perturb" gives exactly the "raise" result (geometry included)."""
    for name in ("overhand", "carrick_bend", "three_cable_braid"):
        curves = get(name).curves()
        plain, perturbed = from_polylines(curves), from_polylines(curves, degenerate="perturb")
        assert plain.model_dump() == perturbed.model_dump()


def test_perturbation_directions_are_fixed() -> None:
    """The directions are part of the documented rule: pinned, so no platform may change them."""
    w = _perturbation(3)
    assert w.shape == (3, 2)
    assert np.all((w >= -0.5) & (w < 0.5))
    assert w.tolist() == _perturbation(5)[:3].tolist()
    assert w[:2].tolist() == [  # exact: integer hashing and one exact scaling, no libm
        [0.3833108082136426, 0.0665615751722809],
        [0.09118973419807941, -0.38654965794284546],
    ]


# -- the cross-check on random exact-degenerate input ------------------------------------------


@st.composite
def grid_polylines(draw: st.DrawFn) -> list[list[tuple[float, float]]]:
    """1-3 cables on a 5 x 5 grid of 1 m: touches, overlaps and shared points are frequent."""
    cables = []
    for _ in range(draw(st.integers(1, 3))):
        n = draw(st.integers(2, 6))
        points = draw(
            st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=n, max_size=n)
        )
        cables.append([(float(x), float(y)) for x, y in points])
    return cables


def _valid_input(cables: list[list[tuple[float, float]]]) -> bool:
    return all(p != q for line in cables for p, q in pairwise(line))


def _moved_builds(
    cables: list[list[tuple[float, float]]], merge_radius: float
) -> list[tuple[float, Configuration]]:
    """The "raise" builds of `cables` moved by each of a few concrete eps that leave no touch.

    The eps are small against the grid (no generic decision changes) but not so small that the
    float crossing tests of the moved copy, whose overlapping segments meet at angles of order
    eps and whose crossings near a shared point are O(eps**2) apart, lose them to rounding. A
    concrete eps may still leave a near-touch (two perturbed terms cancelling by bad luck) or
    put two crossings within TOUCH_TOLERANCE; such an eps is skipped.
    """
    builds = []
    for eps in (2e-4, 1e-4, 5e-5):
        try:
            builds.append((eps, _stacked(_moved(cables, eps), merge_radius=merge_radius)))
        except GeometryError as err:
            assert err.rule in {"vertex-on-segment", "collinear-overlap", "concurrent-crossings"}
    return builds


@settings(max_examples=300)
@given(grid_polylines())
# found by this test on earlier versions: two crossings at one point of a segment whose order
# shows only at order eps**2 (and a first-order coefficient that cancels to 3.6e-15)
@example([[(1.0, 4.0), (4.0, 1.0), (2.0, 3.0), (0.0, 1.0), (4.0, 1.0)]])
# a crossing of two collinear segments (its planar map from the perturbed directions)
@example([[(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, 0.0), (0.0, 1.0), (0.0, 0.0)]])
# many overlaps on one line, three cables
@example(
    [
        [(0.0, 0.0), (0.0, 1.0), (0.0, 0.0)],
        [(0.0, 0.0), (0.0, 1.0), (4.0, 3.0), (0.0, 1.0), (0.0, 0.0)],
        [(1.0, 1.0), (0.0, 1.0), (0.0, 2.0), (0.0, 0.0), (0.0, 2.0)],
    ]
)
def test_perturb_equals_an_explicit_perturbation(cables: list[list[tuple[float, float]]]) -> None:
    """On exact-degenerate input the symbolic result is the explicitly moved input's, exactly.

    Without merging (``merge_radius=0``) every decision is the perturbation's: which segments
    cross, the order of crossings along each cable, each crossing's planar map. The moved copies
    use the default "raise" mode: had the perturbation left any touch, they would raise.
    """
    if not _valid_input(cables):
        with pytest.raises(GeometryError) as err:
            _stacked(cables, "perturb", merge_radius=0.0)
        assert err.value.rule == "zero-length-segment"
        return
    try:
        config = _stacked(cables, "perturb", merge_radius=0.0)
    except GeometryError as err:
        raise AssertionError(f"perturb raised [{err.rule}] on valid input: {err}") from None
    builds = _moved_builds(cables, 0.0)
    assume(builds)
    for eps, moved in builds:
        assert canonical_key(moved) == canonical_key(config), eps


@settings(max_examples=200)
@given(grid_polylines())
def test_perturb_with_merging(cables: list[list[tuple[float, float]]]) -> None:
    """With the default merge radius "perturb" builds every valid input, as the moved copy.

    Merging is declined where the disc test ties (so the merged crossings may differ from the
    moved copy's, which has no ties), but the knot is the same: equal closure invariants, and
    equal configurations whenever the moved copy merged nothing.
    """
    assume(_valid_input(cables))
    try:
        config = _stacked(cables, "perturb")
    except GeometryError as err:
        raise AssertionError(f"perturb raised [{err.rule}] on valid input: {err}") from None
    builds = _moved_builds(cables, 0.005)
    assume(builds)
    # (the invariant's state sum grows fast with the crossings: only for the smaller diagrams)
    small = config.crossing_count <= 12
    invariant = (
        knotgraph.alexander_polynomial(knotgraph.closure_pd(config, stacking="cable"))
        if small
        else None
    )
    for _, moved in builds:
        if small:
            assert (
                knotgraph.alexander_polynomial(knotgraph.closure_pd(moved, stacking="cable"))
                == invariant
            )
        if all(len(moved.stack(x)) == 2 for x in moved.planar_map):
            assert canonical_key(moved) == canonical_key(config)


@settings(max_examples=100)
@given(grid_polylines(), st.sampled_from([1e-3, 0.1, 0.3]))
def test_perturb_on_any_scale_is_valid(
    cables: list[list[tuple[float, float]]], scale: float
) -> None:
    """Scaled grids (not exact in binary) also build; only malformed input raises."""
    scaled = [[(x * scale, y * scale) for x, y in line] for line in cables]
    assume(_valid_input(cables))
    try:
        config = _stacked(scaled, "perturb")
    except GeometryError as err:
        raise AssertionError(f"perturb raised [{err.rule}]: {err}") from None
    assert config.crossing_count == len(config.planar_map)


# -- pixel-quantised catalogue knots --------------------------------------------------------------


def _quantised(curve: np.ndarray, pixel: float) -> np.ndarray:
    """x, y rounded to whole pixels (z kept), repeated pixels dropped as a perception would."""
    q = curve.copy()
    q[:, :2] = np.round(curve[:, :2] / pixel) * pixel
    keep = np.r_[True, np.any(q[1:, :2] != q[:-1, :2], axis=1)]
    return q[keep]


@pytest.mark.parametrize("pixel", [0.0005, 0.001])
@pytest.mark.parametrize("variant", ["loose", "dense"])
@pytest.mark.parametrize("name", list_knots())
def test_pixel_quantised_catalogue(name: str, variant: str, pixel: float) -> None:
    """Pixel-quantised knots build with "perturb"; reduced, they are the unquantised knot."""
    curves = get(name).curves(variant)  # type: ignore[arg-type]
    quantised = [_quantised(c, pixel) for c in curves]
    with pytest.raises(GeometryError) as err:  # touches everywhere: "raise" refuses them
        from_polylines(quantised)
    assert err.value.rule in {"vertex-on-segment", "collinear-overlap"}
    config = from_polylines(quantised, degenerate="perturb")
    reference = from_polylines(curves)
    assert canonical_key(reduce(config)) == canonical_key(reduce(reference))
    assert knotgraph.alexander_polynomial(knotgraph.closure_pd(config, stacking="cable")) == (
        knotgraph.alexander_polynomial(knotgraph.closure_pd(reference, stacking="cable"))
    )
