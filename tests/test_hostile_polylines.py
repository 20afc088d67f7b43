"""Hostile and degenerate input for the geometric builders (issue #19, items 3 and 8).

* Merging never changes the knot: catalogue knots scaled down until the whole knot lies inside
  one merge radius keep the invariants of their overpass closure (checked with the library's
  Alexander polynomial and linking numbers, and independently with spherogram).
* Crowded input: many segments in one small spot cost memory linear in the points plus the
  crossings (the uniform grid went quadratic); the vectorised union-find agrees with a plain one.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import knotgraph
from knotgraph import Configuration, from_polylines
from knotgraph._polylines import _components
from knotgraph.catalog import get, list_knots

spherogram = pytest.importorskip("spherogram")

NAMES = list_knots()
SINGLE = [name for name in NAMES if get(name).n_cables == 1]
SCALES = [0.5, 0.25, 0.15, 0.1, 0.05]


def _names(n: int) -> list[str]:
    return [chr(ord("a") + i) for i in range(n)]


def _closure_invariants(config: Configuration) -> tuple[object, ...]:
    """The overpass closure's Alexander polynomial and linking numbers, both stackings."""
    result: list[object] = []
    for stacking in ("cable", "mirror"):
        pd = knotgraph.closure_pd(config, stacking=stacking)
        result.append(knotgraph.alexander_polynomial(pd))
        result.append(knotgraph.linking_matrix(config, stacking=stacking))
    return tuple(result)


def _spherogram_invariants(config: Configuration) -> tuple[object, ...]:
    """Independently: spherogram's linking matrix and each component's knot Floer homology."""
    pd = knotgraph.closure_pd(config, stacking="cable")
    if not pd:
        return ("unknot",)
    link = spherogram.Link(pd)
    components = []
    for k in range(len(link.link_components)):
        knot = link.sublink([k])
        knot.simplify("global")
        components.append(knot.knot_floer_homology()["ranks"] if knot.crossings else "unknot")
    return (link.linking_matrix(), components)


@pytest.fixture(scope="module")
def reference() -> dict[str, tuple[tuple[object, ...], tuple[object, ...]]]:
    out = {}
    for name in NAMES:
        config = get(name).configuration()
        out[name] = (_closure_invariants(config), _spherogram_invariants(config))
    return out


def _scaled(name: str, scale: float, variant: str = "loose") -> Configuration:
    entry = get(name)
    curves = [c * scale for c in entry.curves(variant)]  # type: ignore[arg-type]
    return from_polylines(curves, names=_names(entry.n_cables))


@pytest.mark.parametrize("name", SINGLE)
def test_small_single_cable_knots_keep_their_crossings(name: str) -> None:
    """Issue #19 item 3: a 9 mm overhand built with 0 crossings instead of 3."""
    entry = get(name)
    for scale in SCALES:
        config = _scaled(name, scale)
        assert config.crossing_count >= entry.crossings - 1, (scale, config.crossing_count)
        assert knotgraph.reduce(config).crossing_count > 0, scale  # still knotted


@pytest.mark.parametrize("name", NAMES)
def test_scaled_down_catalogue_knots_keep_their_knot_type(
    name: str, reference: dict[str, tuple[tuple[object, ...], tuple[object, ...]]]
) -> None:
    mine, theirs = reference[name]
    for scale in SCALES:
        config = _scaled(name, scale)
        assert _closure_invariants(config) == mine, scale
        assert _spherogram_invariants(config) == theirs, scale


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(NAMES), st.floats(0.02, 1.0), st.sampled_from(["loose", "dense"]))
def test_closure_invariants_do_not_depend_on_scale(name: str, scale: float, variant: str) -> None:
    """Merging at any scale (everything within one radius, or nothing) keeps the knot."""
    entry = get(name)
    unscaled = entry.configuration(variant)  # type: ignore[arg-type]
    assert _closure_invariants(_scaled(name, scale, variant)) == _closure_invariants(unscaled)


def test_kink_around_a_cable_end_is_kept() -> None:
    """A loop tighter than merge_radius that holds another cable's end is no isolated kink."""
    s = 0.001
    kink = [(0, 0, 0), (2 * s, 0, 0), (2 * s, s, 0), (s, s, 1), (s, -s, 1), (-s, -s, 1)]
    inner = [(1.5 * s, 0.5 * s, 3), (1.6 * s, 0.6 * s, 3)]  # wholly inside the loop
    config = from_polylines([kink, inner], names=["a", "b"])
    assert config.crossing_count == 1
    assert from_polylines([kink]).crossing_count == 0  # alone it is a genuine kink
    assert np.isfinite(config.geometry.crossings["x0"]).all()  # type: ignore[union-attr]


# -- crowded input -----------------------------------------------------------------------------


def _crowded(points: int, disc: float = 0.001, lines: int = 20) -> list[np.ndarray]:
    """A smooth closed-ish curve squeezed into a `disc` wide spot, beside long straight cables.

    The long cables keep the mean segment extent (the old grid's cell) above the spot's size,
    so the old grid put every segment of the spot in one cell.
    """
    u = np.linspace(0.0, 0.97, points)
    r = 0.5 * disc * (0.6 + 0.3 * np.cos(14 * np.pi * u))
    spot = np.c_[0.5 + r * np.cos(6 * np.pi * u), 0.5 + r * np.sin(6 * np.pi * u), u]
    cables = [spot]
    for k in range(lines):
        y = 0.1 + 0.3 * k / lines
        cables.append(np.array([(0.0, y, 2.0 + k), (1.0, y + 0.05, 2.0 + k)]))
    return cables


def test_crowded_spot_costs_memory_linear_in_points_and_crossings() -> None:
    """Issue #19 item 8: 6000 points in one grid cell took 2.7 s and 1.1 GB (quadratic pairs)."""
    cables = _crowded(6000)
    tracemalloc.start()
    try:
        config = from_polylines(cables, merge_radius=0)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # pairs of candidate segments in one cell: 6000^2 / 2 int64 pairs are > 100 MB alone
    assert peak < 60e6, peak
    assert config.pairwise_crossing_count == _brute_force_count(cables) > 0


def _brute_force_count(cables: list[np.ndarray]) -> int:
    """Proper crossings of non-adjacent segments, every pair tested (numpy, in chunks)."""
    a = np.concatenate([c[:-1, :2] for c in cables])
    b = np.concatenate([c[1:, :2] for c in cables])
    cable = np.concatenate([np.full(len(c) - 1, k) for k, c in enumerate(cables)])
    d = b - a
    total = 0
    for lo in range(0, len(a), 512):
        i = np.arange(lo, min(lo + 512, len(a)))[:, None]
        j = np.arange(len(a))[None, :]
        o1 = d[i, 0] * (a[j, 1] - a[i, 1]) - d[i, 1] * (a[j, 0] - a[i, 0])
        o2 = d[i, 0] * (b[j, 1] - a[i, 1]) - d[i, 1] * (b[j, 0] - a[i, 0])
        o3 = d[j, 0] * (a[i, 1] - a[j, 1]) - d[j, 1] * (a[i, 0] - a[j, 0])
        o4 = d[j, 0] * (b[i, 1] - a[j, 1]) - d[j, 1] * (b[i, 0] - a[j, 0])
        hit = (o1 * o2 < 0) & (o3 * o4 < 0) & (j > i + 1) | (o1 * o2 < 0) & (o3 * o4 < 0) & (
            j == i + 1
        ) & (cable[i] != cable[j])
        total += int(hit.sum())
    return total


def _plain_components(n: int, edges: list[tuple[int, int]]) -> list[int]:
    parent = list(range(n))

    def root(v: int) -> int:
        while parent[v] != v:
            v = parent[v]
        return v

    for u, v in edges:
        ru, rv = root(u), root(v)
        if ru != rv:
            parent[max(ru, rv)] = min(ru, rv)
    return [root(v) for v in range(n)]


@settings(max_examples=200, deadline=None)
@st.composite
def _graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int]]]:
    n = draw(st.integers(1, 40))
    vertex = st.integers(0, n - 1)
    return n, draw(st.lists(st.tuples(vertex, vertex), max_size=80))


@settings(max_examples=200, deadline=None)
@given(_graphs())
def test_vectorised_components_agree_with_union_find(
    graph: tuple[int, list[tuple[int, int]]],
) -> None:
    n, edges = graph
    a = np.array([u for u, _ in edges], dtype=np.int64)
    b = np.array([v for _, v in edges], dtype=np.int64)
    assert _components(n, a, b).tolist() == _plain_components(n, edges)


def test_components_of_a_long_path_in_scrambled_order() -> None:
    rng = np.random.default_rng(0)
    n = 20_000
    label = rng.permutation(n)  # a path through the vertices in random order
    a, b = label[:-1].astype(np.int64), label[1:].astype(np.int64)
    assert (_components(n, a, b) == 0).all()
