"""Hostile and degenerate input for the geometric builders (issue #19, items 3 and 8).

* Merging never changes the knot: catalogue knots scaled down until the whole knot lies inside
  one merge radius keep the invariants of their overpass closure (checked with the library's
  Alexander polynomial and linking numbers, and independently with spherogram).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import knotgraph
from knotgraph import Configuration, from_polylines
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
    pd = knotgraph.closure_pd(config)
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
