"""The geometric builder's arrays are checked as the objects made from them would be.

``from_polylines`` hands its arrays to ``_model._construct_parts``, which makes the objects from
them and checks every rule on the same arrays (``_model._parts_ok``), falling back to the
one-by-one checks of the objects only when that finds a broken rule. Here: on arrays broken at
random, the array check never accepts what the one-by-one checks of the objects made from those
arrays refuse, ``_construct_parts`` raises exactly when they refuse, and the two agree wherever
each changed entry is one value of the objects (not a negative index, which picks from the end
in numpy and in a list alike and which the array check refuses rather than follows, nor a count
that no longer adds up, which the objects' slices clamp, nor a crossing placed twice, which the
objects' mapping holds once).
"""

from __future__ import annotations

from typing import Any
from unittest import mock

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from knotgraph import _model, _polylines, from_polylines
from knotgraph._model import _construct_parts, _Parts, _parts_ok
from knotgraph.catalog import get
from knotgraph.exceptions import KnotGraphError
from test_fast_validation import _accepted_one_by_one


def _parts_of(curves: Any, merge_radius: float) -> _Parts:
    captured: list[_Parts] = []

    def capture(parts: _Parts) -> Any:
        captured.append(parts)
        return _construct_parts(parts)

    with mock.patch.object(_polylines, "_construct_parts", capture):
        from_polylines(curves, merge_radius=merge_radius)
    return captured[0]


_INPUTS = {
    ("overhand", 0.0): _parts_of(get("overhand").curves(), 0.0),
    ("overhand", 0.005): _parts_of(get("overhand").curves(), 0.005),
    ("figure_eight dense", 0.005): _parts_of(get("figure_eight").curves("dense"), 0.005),
    ("three_cable_braid", 0.005): _parts_of(get("three_cable_braid").curves(), 0.005),
}


def _objects(parts: _Parts) -> Any:
    """The configuration `parts` make, unchecked."""
    with mock.patch.object(_model, "_parts_ok", lambda _: True):
        return _construct_parts(parts)


_ARRAYS = [
    "per_cable",
    "crossing",
    "depth",
    "rotation",
    "rotation_lengths",
    "points",
    "end_point",
    "placed",
    "placed_point",
    "line_point",
    "line_lengths",
]


def _broken(parts: _Parts, field: str, rng: np.random.Generator) -> tuple[_Parts, bool]:
    """`parts` with one entry of `field` changed; and whether the check may now refuse what the
    objects' checks accept (a negative index, or counts that no longer add up, which the
    objects' slices clamp)."""
    if field in ("cable_names", "crossing_names"):
        names = list(getattr(parts, field))
        i = int(rng.integers(len(names)))
        names[i] = str(rng.choice(["", "\ud800", names[(i + 1) % len(names)], "new"]))
        return parts._replace(**{field: names}), False
    if field == "bounds":
        bounds = _model.Bounds(*rng.choice([0.0, 1.0, -1.0, np.inf, np.nan, 2e6], 4).tolist())
        return parts._replace(bounds=bounds), False
    array = getattr(parts, field).copy()
    flat = array.reshape(-1)
    if not flat.size:
        return parts, False
    i = int(rng.integers(flat.size))
    if field == "points":
        flat[i] = rng.choice(
            [np.nan, np.inf, 2e6, flat[i] + 1e-3, flat[i] + 1e-7, flat[(i + 2) % flat.size]]
        )
        return parts._replace(points=array), False
    if field in ("rotation_lengths", "line_lengths", "per_cable"):
        j = int(rng.integers(flat.size))  # move one from j to i (with one entry: add one)
        flat[i] += 1
        if j != i:
            flat[j] -= 1
        return parts._replace(**{field: array}), True
    n_points, n_crossings = len(parts.points), len(parts.crossing_names)
    top = {
        "crossing": n_crossings,
        "placed": n_crossings,
        "end_point": n_points,
        "placed_point": n_points,
        "line_point": n_points,
    }.get(field, int(flat.max()) + 2)  # in range, or (depths, half-edges) just beyond
    flat[i] = int(rng.integers(-1, max(top, 1)))
    twice = field == "placed" and len(set(flat.tolist())) < flat.size  # one key in the dict
    return parts._replace(**{field: array}), bool(flat[i] < 0) or twice


@settings(max_examples=400, deadline=None)
@given(
    which=st.sampled_from(sorted(_INPUTS)),
    field=st.sampled_from([*_ARRAYS, "cable_names", "crossing_names", "bounds"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_array_check_accepts_what_the_one_by_one_checks_accept(
    which: tuple[str, float], field: str, seed: int
) -> None:
    broken, loose = _broken(_INPUTS[which], field, np.random.default_rng(seed))
    try:
        config = _objects(broken)
    except (IndexError, ValueError):  # arrays that make no objects (an index past the end)
        event("makes no objects")
        return
    expected = _accepted_one_by_one(config)
    fast = _parts_ok(broken)
    event(f"{field}: {'valid' if expected else 'broken'}")
    assert not fast or expected  # never accepts what the one-by-one checks refuse
    if not loose:
        assert fast == expected
    if expected:
        assert _construct_parts(broken) == config
    else:
        with pytest.raises(KnotGraphError):
            _construct_parts(broken)


@pytest.mark.parametrize("which", sorted(_INPUTS))
def test_the_builders_arrays_pass_the_array_check(which: tuple[str, float]) -> None:
    parts = _INPUTS[which]
    assert _parts_ok(parts)
    assert _accepted_one_by_one(_objects(parts))
