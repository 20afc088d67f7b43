"""Canonical form: invariance under relabelling, and nothing more."""

from __future__ import annotations

import itertools

from hypothesis import given
from hypothesis import strategies as st

from _gen import configurations, relabel
from knotgraph import (
    Cable,
    Configuration,
    HalfEdge,
    Pass,
    canonical_form,
    canonical_key,
    from_pass_sequences,
)


@given(configurations(planar=None, geometry=None), st.integers(0, 2**32))
def test_relabelling_invariance(config: Configuration, seed: int) -> None:
    other = relabel(config, seed)
    assert canonical_form(other) == canonical_form(config)
    assert canonical_key(other) == canonical_key(config)
    assert canonical_form(other, keep_geometry=True) == canonical_form(config, keep_geometry=True)


@given(configurations(planar=None, geometry=None))
def test_canonical_form_shape(config: Configuration) -> None:
    canon = canonical_form(config)
    assert canon.geometry is None
    assert canon.cable_names == tuple(str(i) for i in range(len(config.cables)))
    assert canon.crossing_names == tuple(f"x{i}" for i in range(config.crossing_count))
    if canon.planar_map is not None:
        assert all(r[0] == HalfEdge(0, 0) for r in canon.planar_map.values())
    # idempotent, and the structure kept
    assert canonical_form(canon) == canon
    assert sorted(len(c.passes) for c in canon.cables) == sorted(
        len(c.passes) for c in config.cables
    )
    assert canon.pairwise_crossing_count == config.pairwise_crossing_count
    # keep_geometry changes nothing but the geometry
    kept = canonical_form(config, keep_geometry=True)
    assert kept.model_copy(update={"geometry": None}) == canon
    assert (kept.geometry is None) == (config.geometry is None)


@given(configurations(max_cables=3, max_crossings=4, planar=None, geometry=False))
def test_least_over_all_cable_orders(config: Configuration) -> None:
    """The search returns the least encoding over all n! orders (checked by brute force)."""

    def encode(order: tuple[int, ...]) -> tuple[object, ...]:
        names: dict[str, int] = {}
        code = []
        for p in order:
            code.append(
                tuple((names.setdefault(c, len(names)), d) for c, d in config.cables[p].passes)
            )
        return tuple(code)

    best = min(encode(o) for o in itertools.permutations(range(len(config.cables))))
    canon = canonical_form(config)
    assert tuple(tuple((int(c[1:]), d) for c, d in cable.passes) for cable in canon.cables) == best


def test_cable_direction_is_not_a_relabelling() -> None:
    forward = from_pass_sequences({"a": [("x", 0), ("y", 0), ("x", 1), ("y", 1)]})
    reverse = from_pass_sequences({"a": [("y", 1), ("x", 1), ("y", 0), ("x", 0)]})
    assert canonical_form(forward) != canonical_form(reverse)


def test_depths_matter() -> None:
    twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    clasp = from_pass_sequences({"a": [("x", 0), ("y", 0)], "b": [("x", 1), ("y", 1)]})
    assert canonical_key(twist) != canonical_key(clasp)


def test_rotation_start_is_not_structure_but_its_cyclic_order_is() -> None:
    def kink(rotation: list[tuple[int, int]]) -> Configuration:
        return from_pass_sequences({"a": [("x", 0), ("x", 1)]}, planar_map={"x": rotation})

    a = kink([(0, 0), (1, 0), (0, 1), (1, 1)])
    shifted = kink([(0, 1), (1, 1), (0, 0), (1, 0)])
    mirrored = kink([(0, 0), (1, 1), (0, 1), (1, 0)])
    assert canonical_form(a) == canonical_form(shifted)
    assert canonical_form(a) != canonical_form(mirrored)


def test_many_identical_cables_are_fast_and_exact() -> None:
    """Twelve interchangeable cables (12! orders) collapse in the prefix search."""
    cables = [Cable(name=f"c{i}", passes=(Pass(f"k{i}", 0), Pass(f"k{i}", 1))) for i in range(12)]
    config = Configuration(cables=tuple(cables))
    canon = canonical_form(config)
    assert [tuple(c.passes) for c in canon.cables] == [
        (Pass(f"x{i}", 0), Pass(f"x{i}", 1)) for i in range(12)
    ]
    flipped = Configuration(cables=tuple(reversed(cables)))
    assert canonical_form(flipped) == canon


def test_geometry_is_carried_under_the_renaming() -> None:
    config = from_pass_sequences(
        {"b": [("y", 1), ("x", 0)], "a": [("y", 0), ("x", 1)]},
        end_positions={"a": ((0.0, 0.0), (1.0, 0.0)), "b": ((0.0, 1.0), (1.0, 1.0))},
    )
    canon = canonical_form(config, keep_geometry=True)
    assert canon.geometry is not None
    for new, old in zip(canon.cables, ("a", "b"), strict=True):
        assert canon.end_position(new.name, 0) == config.end_position(old, 0)
