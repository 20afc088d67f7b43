"""Issue #19: equal connected parts of several cables are keyed by their canonical code.

The cable-order search merges prefixes whose remaining cables match; since #19 a connected part
of several cables that has a twin is matched by its own canonical code, so equal parts (and,
with ``keep_geometry``, parts equal in geometry too) no longer multiply the search. The result
must be *identical* to the search before (``_canonical_reference``, a frozen copy) wherever that
one returned, and the least over all cable orders (brute force) everywhere.
"""

from __future__ import annotations

import itertools

from hypothesis import assume, given, settings
from hypothesis import strategies as st

import _canonical_reference as reference
from _gen import configurations, relabel
from knotgraph import (
    Cable,
    Configuration,
    Geometry,
    Pass,
    canonical_form,
    from_pass_sequences,
    reduce,
)
from knotgraph._canonical import canonical_rotation
from knotgraph.exceptions import KnotGraphError


def least_over_all_orders(config: Configuration, keep_geometry: bool) -> tuple[object, ...]:
    """Brute force: the least (encoding, rotations, geometry) over all n! cable orders."""
    best: tuple[object, ...] | None = None
    for order in itertools.permutations(range(len(config.cables))):
        value = order_code(config, order, keep_geometry)
        if best is None or value < best:  # type: ignore[operator]
            best = value
    assert best is not None
    return best


def order_code(
    config: Configuration, order: tuple[int, ...], keep_geometry: bool
) -> tuple[object, ...]:
    """The module docstring's definition, written out for one cable order."""
    names: dict[str, int] = {}
    code = tuple(
        tuple((names.setdefault(c, len(names)), d) for c, d in config.cables[p].passes)
        for p in order
    )
    by_number = sorted(names, key=names.__getitem__)
    planar: tuple[object, ...] = ()
    if config.planar_map is not None:
        planar = tuple(canonical_rotation(config.planar_map[c]) for c in by_number)
    geometry: tuple[object, ...] = ()
    if keep_geometry and config.geometry is not None:
        g = config.geometry
        lines = [
            tuple(line if line is not None else () for line in g.edges[p])
            if g.edges is not None
            else ()
            for p in order
        ]
        geometry = (
            tuple((g.ends[p], lines[i]) for i, p in enumerate(order)),
            tuple(g.crossings.get(c, ()) for c in by_number),
        )
    return (code, planar, geometry)


@st.composite
def replicated_parts(draw: st.DrawFn) -> Configuration:
    """Copies of one random part of 1-3 cables (planar map and geometry copied too: the copies
    are equal in structure *and* geometry, or shifted apart), plus maybe a random other part,
    the cables shuffled. At most 6 cables, so brute force and the old search are cheap."""
    part = draw(configurations(max_cables=3, max_crossings=3, planar=None, geometry=None))
    copies = draw(st.integers(1, 6 // len(part.cables)))
    shift = draw(st.booleans())
    pieces = [(f"r{k}", part, 0.1 * k if shift else 0.0) for k in range(copies)]
    room = 6 - copies * len(part.cables)
    if room >= 1 and draw(st.booleans()):
        other = draw(
            configurations(
                max_cables=room,
                max_crossings=2,
                planar=part.planar_map is not None,
                geometry=part.geometry is not None,
            )
        )
        pieces.append(("o", other, 0.0))
    cables: list[Cable] = []
    planar: dict[str, object] | None = {} if part.planar_map is not None else None
    ends: list[object] = []
    edges: list[object] | None = [] if part.geometry and part.geometry.edges else None
    positions: dict[str, object] = {}
    with_geometry = part.geometry is not None
    for prefix, piece, dx in pieces:

        def moved(point: tuple[float, float], dx: float = dx) -> tuple[float, float]:
            return (point[0] + dx, point[1])

        for cable in piece.cables:
            passes = tuple(Pass(prefix + x, d) for x, d in cable.passes)
            cables.append(Cable(name=prefix + cable.name, passes=passes))
        if planar is not None:
            assert piece.planar_map is not None
            planar.update({prefix + x: r for x, r in piece.planar_map.items()})
        if with_geometry:
            g = piece.geometry
            assert g is not None
            ends.extend((moved(a), moved(b)) for a, b in g.ends)
            positions.update({prefix + x: moved(p) for x, p in g.crossings.items()})
            if edges is not None:
                per = g.edges or tuple((None,) * (len(c.passes) + 1) for c in piece.cables)
                edges.extend(
                    tuple(None if line is None else tuple(map(moved, line)) for line in lines)
                    for lines in per
                )
    order = draw(st.permutations(range(len(cables))))
    geometry = None
    if with_geometry:
        geometry = Geometry(
            ends=tuple(ends[i] for i in order),  # type: ignore[misc]
            crossings=positions,  # type: ignore[arg-type]
            edges=None if edges is None else tuple(edges[i] for i in order),  # type: ignore[misc]
        )
    try:
        return Configuration(
            cables=tuple(cables[i] for i in order), planar_map=planar, geometry=geometry
        )
    except KnotGraphError:
        assume(False)
        raise


def as_code(canon: Configuration, keep_geometry: bool) -> tuple[object, ...]:
    return order_code(canon, tuple(range(len(canon.cables))), keep_geometry)


@settings(max_examples=150, deadline=None)
@given(replicated_parts(), st.booleans(), st.integers(0, 2**32))
def test_identical_to_the_old_search_and_least_over_all_orders(
    config: Configuration, keep_geometry: bool, seed: int
) -> None:
    canon = canonical_form(config, keep_geometry=keep_geometry)
    # identical, field for field, to the search before #19 (it is within its limit here)
    assert canon == reference.canonical_form(config, keep_geometry=keep_geometry)
    assert (
        canon.model_dump_json()
        == reference.canonical_form(config, keep_geometry=keep_geometry).model_dump_json()
    )
    # the least over all n! cable orders, tie-breaks included
    assert as_code(canon, keep_geometry) == least_over_all_orders(config, keep_geometry)
    # exact: a relabelling gives the same form
    assert canonical_form(relabel(config, seed), keep_geometry=keep_geometry) == canon


@settings(max_examples=100, deadline=None)
@given(configurations(max_cables=5, max_crossings=5, planar=None, geometry=None))
def test_identical_to_the_old_search_on_random_configurations(config: Configuration) -> None:
    for keep_geometry in (False, True):
        canon = canonical_form(config, keep_geometry=keep_geometry)
        assert canon == reference.canonical_form(config, keep_geometry=keep_geometry)
        assert as_code(canon, keep_geometry) == least_over_all_orders(config, keep_geometry)


def test_the_least_order_can_interleave_parts() -> None:
    """Why parts are not simply canonicalised apart and concatenated: the least encoding (the
    definition, and what the golden files hold) can put a cable of one part between two cables
    of another. Here part {a, b, c} starts with `a`, then the private kink `d` beats `b` and `c`.
    """
    config = from_pass_sequences(
        {
            "a": [("p", 0)],
            "c": [("q", 1), ("p", 1), ("t", 0)],
            "b": [("q", 0), ("t", 1)],
            "d": [("r", 0), ("r", 1)],
        }
    )
    canon = canonical_form(config)
    assert [[tuple(p) for p in c.passes] for c in canon.cables] == [
        [("x0", 0)],
        [("x1", 0), ("x1", 1)],  # d, between a and the rest of a's part
        [("x2", 0), ("x3", 1)],
        [("x2", 1), ("x0", 1), ("x3", 0)],
    ]
    assert canon == reference.canonical_form(config)
    assert reduce(config).crossing_count == reduce(relabel(config, 3)).crossing_count
