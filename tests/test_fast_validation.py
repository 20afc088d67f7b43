"""The fast paths of validation and assembly agree with the one-by-one checks they stand in for.

``Configuration`` checks its rules all at once in numpy (``_model._valid_fast``) and falls back
to the one-by-one checks (which name the broken rule) only when that finds a broken rule;
``from_polylines`` assembles its configuration without pydantic's per-value type checks
(``_model._construct_parts``). Here: every built configuration equals what full validation of
its dump gives, and the numpy check accepts exactly what the one-by-one checks accept.
"""

from __future__ import annotations

import gc
import itertools
import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from knotgraph import Configuration, from_polylines
from knotgraph._model import _check_configuration, _valid_fast
from knotgraph._polylines import _gc_paused, _rotation, _rotations
from knotgraph.catalog import get, list_knots
from knotgraph.exceptions import GeometryError, InvalidConfigurationError
from knotgraph.strategies import configurations


def _fully_validated(config: Configuration) -> Configuration:
    return Configuration.model_validate(config.model_dump())


def _assert_valid_as_built(config: Configuration) -> None:
    again = _fully_validated(config)
    assert again == config
    assert again.model_dump() == config.model_dump()
    assert again.model_dump_json() == config.model_dump_json()  # same key order, same values
    assert _valid_fast(config)  # the numpy check decides it, no fallback


_coordinate = st.floats(0.0, 0.2, allow_nan=False, allow_infinity=False)
_height = st.floats(0.0, 0.03, allow_nan=False, allow_infinity=False)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    lines=st.lists(
        st.lists(st.tuples(_coordinate, _coordinate, _height), min_size=2, max_size=25),
        min_size=1,
        max_size=4,
    ),
    merge_radius=st.sampled_from([0.0, 0.005, 0.03]),
    bounded=st.booleans(),
)
def test_from_polylines_equals_its_full_validation(
    lines: list[list[tuple[float, float, float]]], merge_radius: float, bounded: bool
) -> None:
    bounds = (-0.05, -0.05, 0.25, 0.25) if bounded else None
    try:
        config = from_polylines(lines, merge_radius=merge_radius, bounds=bounds)
    except GeometryError:
        assume(False)
        raise
    _assert_valid_as_built(config)


@pytest.mark.parametrize("name", list_knots())
@pytest.mark.parametrize("variant", ["loose", "dense"])
def test_catalogue_builds_equal_their_full_validation(name: str, variant: Any) -> None:
    entry = get(name)
    for radius in (0.0, 0.005):
        _assert_valid_as_built(from_polylines(entry.curves(variant), merge_radius=radius))


def test_dense_random_input_equals_its_full_validation() -> None:
    rng = np.random.default_rng(1)
    cables = []
    for k in range(4):
        turn = np.cumsum(rng.normal(0, 0.3, 500)) + rng.uniform(0, 2 * np.pi)
        xy = np.cumsum(np.c_[np.cos(turn), np.sin(turn)] * 0.02, axis=0) + 0.5
        xy = np.abs(((xy + 1.0) % 2.0) - 1.0)
        cables.append(np.c_[xy, k + np.linspace(0.0, 1.0, 500)])
    config = from_polylines(cables, merge_radius=0.0)
    assert config.crossing_count > 100
    _assert_valid_as_built(config)


def _accepted_one_by_one(config: Configuration) -> bool:
    try:
        _check_configuration(config)
    except InvalidConfigurationError:
        return False
    return True


def _mutations(dump: dict[str, Any], draw: Any) -> dict[str, Any]:
    """`dump` with one random change that may break a rule (or not)."""
    cables = dump["cables"]
    passes = [(c, i) for c, cable in enumerate(cables) for i in range(len(cable["passes"]))]
    kind = draw(st.sampled_from(["depth", "crossing", "name", "rotation", "end", "point"]))
    if kind == "depth" and passes:
        c, i = draw(st.sampled_from(passes))
        crossing, depth = cables[c]["passes"][i]
        cables[c]["passes"][i] = (crossing, draw(st.sampled_from([depth + 1, depth - 1, 0, 1])))
    elif kind == "crossing" and passes:
        c, i = draw(st.sampled_from(passes))
        crossing, depth = cables[c]["passes"][i]
        other = draw(st.sampled_from([p[0] for cable in cables for p in cable["passes"]] + ["z"]))
        cables[c]["passes"][i] = (other, depth)
    elif kind == "name" and cables:
        c = draw(st.integers(0, len(cables) - 1))
        cables[c]["name"] = draw(st.sampled_from(["", "\ud800", cables[0]["name"], "fresh"]))
    elif kind == "rotation" and dump.get("planar_map"):
        name = draw(st.sampled_from(sorted(dump["planar_map"])))
        rotation = list(dump["planar_map"][name])
        a = draw(st.integers(0, len(rotation) - 1))
        b = draw(st.integers(0, len(rotation) - 1))
        rotation[a], rotation[b] = rotation[b], rotation[a]
        if draw(st.booleans()):
            rotation[a] = (rotation[a][0], 1 - rotation[a][1])
        dump["planar_map"][name] = rotation
    elif kind == "end" and dump.get("geometry"):
        ends = dump["geometry"]["ends"]
        c = draw(st.integers(0, len(ends) - 1))
        value = draw(st.sampled_from([math.inf, 2e6, -1e6, 0.1]))
        ends[c] = ((value, ends[c][0][1]), ends[c][1])
    elif kind == "point" and dump.get("geometry") and dump["geometry"]["edges"]:
        edges = dump["geometry"]["edges"]
        c = draw(st.integers(0, len(edges) - 1))
        s = draw(st.integers(0, len(edges[c]) - 1))
        line = edges[c][s]
        if line is not None:
            shift = draw(st.sampled_from([0.0, 5e-7, 2e-6, math.nan]))
            line[0] = (line[0][0] + shift, line[0][1])
    return dump


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), config=configurations(crossings=(0, 6)))
def test_numpy_check_accepts_exactly_what_the_one_by_one_checks_accept(
    data: st.DataObject, config: Configuration
) -> None:
    dump = _mutations(json.loads(config.model_dump_json()), data.draw)  # lists: mutable
    # built without validation, so that broken rules reach both checks
    try:
        typed = Configuration.model_validate(dump)
    except InvalidConfigurationError:
        typed = None
    except ValueError:  # a type broken by the mutation (pydantic's own error)
        return
    raw = _unvalidated(dump)
    expected = _accepted_one_by_one(raw)
    event(f"accepted: {expected}")
    assert _valid_fast(raw) == expected
    assert (typed is not None) == expected


def _unvalidated(dump: dict[str, Any]) -> Configuration:
    from knotgraph._model import Bounds, Cable, FrozenDict, Geometry, HalfEdge, Pass

    cables = tuple(
        Cable.model_construct(name=c["name"], passes=tuple(Pass(*p) for p in c["passes"]))
        for c in dump["cables"]
    )
    planar_map = dump.get("planar_map")
    if planar_map is not None:
        planar_map = FrozenDict({k: tuple(HalfEdge(*h) for h in v) for k, v in planar_map.items()})
    geometry = dump.get("geometry")
    if geometry is not None:
        edges = geometry["edges"]
        geometry = Geometry.model_construct(
            ends=tuple((tuple(a), tuple(b)) for a, b in geometry["ends"]),
            crossings=FrozenDict({k: tuple(v) for k, v in geometry["crossings"].items()}),
            edges=None
            if edges is None
            else tuple(
                tuple(None if line is None else tuple(map(tuple, line)) for line in cable)
                for cable in edges
            ),
            bounds=None if geometry["bounds"] is None else Bounds(*geometry["bounds"]),
        )
    return Configuration.model_construct(cables=cables, planar_map=planar_map, geometry=geometry)


@given(
    stacks=st.lists(st.integers(2, 5), min_size=0, max_size=30),
    angles=st.lists(
        st.one_of(
            st.sampled_from([0.0, -0.0, math.pi, -math.pi / 2, math.pi / 2, 1e-300]),
            st.floats(-math.pi, math.pi, exclude_min=True),
        ),
        min_size=150,
        max_size=150,
    ),
    seed=st.integers(0, 2**32 - 1),
)
def test_rotations_in_numpy_equal_the_rotation_of_each_crossing(
    stacks: list[int], angles: list[float], seed: int
) -> None:
    runs = np.random.default_rng(seed).permutation(150)[: sum(stacks)].tolist()
    cut = np.cumsum([0, *stacks]).tolist()
    groups = [runs[a:b] for a, b in itertools.pairwise(cut)]
    tangent = np.array(angles)
    assert _rotations(groups, tangent) == [_rotation(g, angles) for g in groups]


@pytest.mark.parametrize("enabled", [True, False])
def test_gc_paused_restores_the_collector(enabled: bool) -> None:
    was = gc.isenabled()
    try:
        (gc.enable if enabled else gc.disable)()
        with _gc_paused():
            assert not gc.isenabled()
        assert gc.isenabled() == enabled
        with pytest.raises(RuntimeError), _gc_paused():
            raise RuntimeError
        assert gc.isenabled() == enabled
    finally:
        (gc.enable if was else gc.disable)()
