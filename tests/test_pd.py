"""PD-style codes: round trips, the convention, errors, and a cross-check against spherogram."""

from __future__ import annotations

import importlib.util
import itertools
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from _gen import configurations
from knotgraph import (
    Configuration,
    OpenPD,
    canonical_form,
    from_pass_sequences,
    from_pd,
    from_zero_based_pd,
    to_pd,
)
from knotgraph.exceptions import NotPlanarError

TWIST_MAP = {"x": [(0, 0), (1, 0), (0, 1), (1, 1)], "y": [(0, 0), (1, 1), (0, 1), (1, 0)]}
TWIST = from_pass_sequences(
    {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]}, planar_map=TWIST_MAP
)


@given(configurations(planar=True, geometry=None))
def test_round_trip_up_to_canonical_form(config: Configuration) -> None:
    pd = to_pd(config)
    back = from_pd(pd)
    assert canonical_form(back) == canonical_form(config)
    assert back.geometry is None
    assert to_pd(from_pd(pd)) == pd
    named = to_pd(config, names=True)
    assert from_pd(named).cable_names == config.cable_names
    # an OpenPD survives its own JSON form
    assert OpenPD.model_validate_json(pd.model_dump_json()) == pd


@given(configurations(planar=True))
def test_pd_shape(config: Configuration) -> None:
    pd = to_pd(config)
    first = 1  # numbered from 1, as a closed KnotInfo PD code
    for (lo, hi), cable in zip(pd.cables, config.cables, strict=True):
        assert lo == first
        assert hi - lo == len(cable.passes)
        first = hi + 1
    uses: dict[int, int] = {}
    for labels in pd.crossings:
        k = len(labels) // 2
        assert labels[k] == labels[0] + 1  # position 0 is the incoming bottom strand
        for edge in labels:
            uses[edge] = uses.get(edge, 0) + 1
    for lo, hi in pd.cables:
        for edge in range(lo, hi + 1):
            expected = 2 if lo < edge < hi else (0 if lo == hi else 1)
            assert uses.get(edge, 0) == expected
    for labels, depths in zip(pd.crossings, pd.depths or [()] * len(pd.crossings), strict=True):
        k = len(labels) // 2
        assert (k > 2) == bool(depths)
        if depths:
            assert depths[0] == k - 1
            assert sorted(depths) == list(range(k))


def test_twist_pd_by_hand() -> None:
    pd = to_pd(TWIST)
    # edges: a = 1, 2, 3; b = 4, 5, 6. At x (a over b): b enters on edge 4 (under, incoming),
    # then counter-clockwise a's outgoing edge 2, b's outgoing edge 5, a's incoming edge 1.
    assert pd == OpenPD(cables=((1, 3), (4, 6)), crossings=((4, 2, 5, 1), (2, 5, 3, 6)))


def test_stacked_crossing_records_depths() -> None:
    stacked = from_pass_sequences(
        {"a": [("s", 0)], "b": [("s", 1)], "c": [("s", 2)]},
        planar_map={"s": [(0, 0), (2, 0), (1, 1), (0, 1), (2, 1), (1, 0)]},
    )
    pd = to_pd(stacked)
    # edges a = 1, 2; b = 3, 4; c = 5, 6. Start at the bottom pass (c, depth 2) incoming:
    # edge 5; then counter-clockwise b out (4), a out (2), c out (6), b in (3), a in (1).
    assert pd.crossings == ((5, 4, 2, 6, 3, 1),)
    assert pd.depths == ((2, 1, 0),)
    assert canonical_form(from_pd(pd)) == canonical_form(stacked)


def test_needs_a_planar_map() -> None:
    with pytest.raises(NotPlanarError, match="planar map") as info:
        to_pd(from_pass_sequences({"a": [("x", 0), ("x", 1)]}))
    assert info.value.rule == "pd-needs-planar-map"


GOOD = {"cables": ((1, 3), (4, 6)), "crossings": ((4, 2, 5, 1), (2, 5, 3, 6))}


@pytest.mark.parametrize(
    ("change", "rule", "named"),
    [
        ({"cables": ((1, 3), (5, 7))}, "pd-edge-ranges", "cable 1"),
        ({"cables": ((1, 3), (4, 3))}, "pd-edge-ranges", "cable 1"),
        ({"cables": ((2, 4), (5, 7))}, "pd-edge-ranges", "cable 0"),
        ({"crossings": ((4, 2, 5), (2, 5, 3, 6))}, "pd-crossing-size", "crossing 0"),
        ({"crossings": ((4, 2, 5, 1), (2, 5, 3, 10))}, "pd-edge-use", "edge 10"),
        ({"crossings": ((4, 2, 5, 0), (2, 5, 3, 6))}, "pd-edge-use", "edge 0"),
        ({"crossings": ((4, 2, 6, 1), (2, 5, 3, 5))}, "pd-opposite-edges", "crossing 0"),
        ({"crossings": ((3, 2, 4, 1), (2, 5, 3, 6))}, "pd-opposite-edges", "crossing 0"),
        ({"crossings": ((5, 2, 4, 1), (2, 4, 3, 6))}, "pd-bottom-incoming", "crossing 0"),
        ({"crossings": ((4, 2, 5, 1), (4, 5, 5, 6))}, "pd-edge-use", "edge 4 enters two"),
        ({"crossings": ((4, 2, 5, 1),)}, "pd-edge-use", "edge 2"),
        ({"depths": ((1, 0),)}, "pd-depths", "2 crossings"),
        ({"depths": ((0, 1), ())}, "pd-depths", "crossing 0"),
        ({"cable_names": ("a",)}, "pd-cable-names", "1 cable names"),
    ],
)
def test_inconsistent_codes_name_the_culprit(change: dict[str, Any], rule: str, named: str) -> None:
    pd = OpenPD(**{**GOOD, **change})
    with pytest.raises(NotPlanarError) as info:
        from_pd(pd)
    assert info.value.rule == rule
    assert named in str(info.value)


def test_old_zero_based_codes_are_refused_never_misread() -> None:
    """A code in the convention of knotgraph <= 0.1.0 (edges from 0) names that convention; the
    converter reads it as it was meant."""
    old = OpenPD(cables=((0, 2), (3, 5)), crossings=((3, 1, 4, 0), (1, 4, 2, 5)))
    with pytest.raises(NotPlanarError) as info:
        from_pd(old)
    assert info.value.rule == "pd-zero-based"
    assert "numbers them from 0" in str(info.value) and "from_zero_based_pd" in str(info.value)
    assert from_zero_based_pd(old) == OpenPD(**GOOD)
    assert canonical_form(from_pd(from_zero_based_pd(old))) == canonical_form(TWIST)
    with pytest.raises(NotPlanarError) as info:
        from_zero_based_pd(OpenPD(**GOOD))
    assert info.value.rule == "pd-edge-ranges"


def test_duplicate_cable_names_are_a_model_error() -> None:
    from knotgraph.exceptions import InvalidConfigurationError

    with pytest.raises(InvalidConfigurationError) as info:
        from_pd(OpenPD(**GOOD, cable_names=("a", "a")))
    assert info.value.rule == "cable-name-unique"


@given(configurations(planar=True), st.data())
def test_random_corruptions_raise_only_not_planar_or_model_errors(
    config: Configuration, data: st.DataObject
) -> None:
    from knotgraph.exceptions import InvalidConfigurationError

    pd = to_pd(config)
    crossings = [list(c) for c in pd.crossings]
    if not crossings:
        return
    i = data.draw(st.integers(0, len(crossings) - 1))
    j = data.draw(st.integers(0, len(crossings[i]) - 1))
    crossings[i][j] = data.draw(st.integers(-3, 3 + sum(hi - lo + 1 for lo, hi in pd.cables)))
    bad = pd.model_copy(update={"crossings": tuple(tuple(c) for c in crossings)})
    try:
        back = from_pd(bad)
    except InvalidConfigurationError:
        return
    # a change that still decodes describes a valid configuration with a consistent code
    assert canonical_form(from_pd(to_pd(back))) == canonical_form(back)
    assert back.pass_count == config.pass_count


# -- cross-check with spherogram -------------------------------------------------------------

needs_spherogram = pytest.mark.skipif(
    importlib.util.find_spec("spherogram") is None, reason="spherogram not installed"
)


def _cut_open(closed: list[tuple[int, ...]]) -> OpenPD:
    """Cut a one-component closed PD code (edges 0..2n-1 along the orientation) on edge 0;
    the open code numbers from 1, so closed edge e is open edge e + 1."""
    n_edges = 2 * len(closed)
    crossings = []
    for labels in closed:
        labels = [e + 1 for e in labels]
        # edge 0 leaves the crossing where edge n_edges-1 enters: there it becomes edge n_edges
        for p in range(4):
            if labels[p] == 1 and labels[(p + 2) % 4] == n_edges:
                labels[p] = n_edges + 1
        crossings.append(tuple(labels))
    return OpenPD(cables=((1, n_edges + 1),), crossings=tuple(crossings))


def _close_up(pd: OpenPD) -> list[tuple[int, ...]]:
    """Join the cable's ends, numbering from 0 as spherogram does."""
    (first, last), *_ = pd.cables
    return [tuple((first if e == last else e) - 1 for e in labels) for labels in pd.crossings]


def _writhe(config: Configuration) -> int:
    """Sum of crossing signs from our planar map (k = 2, one cable, ccw rotations)."""
    assert config.planar_map is not None
    total = 0
    for rotation in config.planar_map.values():
        under = rotation.index((1, 0))  # incoming under strand
        over_in = rotation.index((0, 0))
        # counter-clockwise, over coming in one step after the under strand: negative
        total += -1 if (over_in - under) % 4 == 1 else 1
    return total


@needs_spherogram
@pytest.mark.parametrize("name", ["3_1", "4_1", "5_2", "6_2", "7_4", "8_19"])
def test_spherogram_knots_cut_open(name: str) -> None:
    spherogram = pytest.importorskip("spherogram")
    link = spherogram.Link(name)
    closed = [tuple(c) for c in link.PD_code()]
    pd = _cut_open(closed)
    config = from_pd(pd)
    assert config.crossing_count == len(closed)
    # our code of the open cable, closed up again, is spherogram's code (crossing order aside)
    assert sorted(_close_up(to_pd(config))) == sorted(closed)
    # spherogram reads the re-closed code as the same diagram: same crossing signs
    again = spherogram.Link(_close_up(to_pd(config)))
    assert sum(c.sign for c in again.crossings) == sum(c.sign for c in link.crossings)
    assert _writhe(config) == sum(c.sign for c in link.crossings)
    # alternating knots stay alternating along the open cable
    if link.is_alternating():
        depths = [p.depth for p in config.cables[0].passes]
        assert all(a != b for a, b in itertools.pairwise(depths))
