"""Cross-checks of the overpass closure and the native invariants against KnotInfo / spherogram."""

from __future__ import annotations

import ast
import re
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import knotgraph
from knotgraph import (
    alexander_polynomial,
    closure_diagram,
    closure_pd,
    from_pass_sequences,
    jones_polynomial,
    linking_matrix,
)
from knotgraph.strategies import geometric_configurations

database_knotinfo = pytest.importorskip("database_knotinfo")
spherogram = pytest.importorskip("spherogram")

X_MAP = {"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}


def _parse(poly: str) -> dict[Fraction, int]:
    out: dict[Fraction, int] = {}
    for m in re.finditer(r"([+-]?)(\d*)\*?(t(\^\(?(-?[\d/]+)\)?)?)?", poly.replace(" ", "")):
        if not m.group(0):
            continue
        coefficient = (-1 if m.group(1) == "-" else 1) * (int(m.group(2)) if m.group(2) else 1)
        exponent = Fraction(m.group(5)) if m.group(5) else Fraction(1 if m.group(3) else 0)
        out[exponent] = out.get(exponent, 0) + coefficient
    return {e: c for e, c in out.items() if c}


def _knots(max_crossings: int) -> list[dict[str, str]]:
    rows = database_knotinfo.link_list()[2:]
    return [r for r in rows if int(r["crossing_number"]) <= max_crossings]


KNOTS = _knots(8)


@pytest.mark.parametrize("row", KNOTS, ids=[r["name"] for r in KNOTS])
def test_native_invariants_match_knotinfo(row: dict[str, str]) -> None:
    pd = ast.literal_eval(row["pd_notation"])
    assert jones_polynomial(pd) == _parse(row["jones_polynomial"])
    alexander = _parse(row["alexander_polynomial"])
    expected = tuple(alexander.get(Fraction(i), 0) for i in range(int(max(alexander)) + 1))
    assert alexander_polynomial(pd) in (expected, tuple(-c for c in expected))


def test_named_knots_are_covered() -> None:
    assert {"3_1", "4_1", "5_1", "5_2"} <= {r["name"] for r in KNOTS}


def _single(passes: list[tuple[str, int]], planar_map: dict[str, list[tuple[int, int]]]):  # type: ignore[no-untyped-def]
    return from_pass_sequences({"a": passes}, planar_map=planar_map)


def test_no_planar_map_is_refused() -> None:
    config = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]})
    with pytest.raises(knotgraph.NoPlanarMapError):
        closure_pd(config)
    assert issubclass(knotgraph.NoPlanarMapError, knotgraph.KnotGraphError)


def test_cable_order_closure_is_not_lift_invariant() -> None:
    """DESIGN's fixed cable order: one liftable crossing closes to a Hopf link (documented)."""
    top_first = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}, planar_map=X_MAP)
    link = spherogram.Link(closure_pd(top_first, stacking="cable"))
    link.simplify("global")
    assert len(link.crossings) == 2 and link.linking_matrix() == [[0, 1], [1, 0]]
    for stacking in ("mirror", "hybrid"):
        assert closure_pd(top_first, stacking=stacking)
        assert linking_matrix(top_first, stacking=stacking) == [[0, 0], [0, 0]]
        link = spherogram.Link(closure_pd(top_first, stacking=stacking))
        link.simplify("global")
        assert len(link.crossings) == 0


@settings(max_examples=40, deadline=None)
@given(
    geometric_configurations(cables=(1, 3), points=(3, 8), merge_radius=0.0),
    st.sampled_from(["cable", "mirror", "hybrid"]),
)
def test_linking_matrix_and_pd_agree_with_spherogram(config, stacking) -> None:  # type: ignore[no-untyped-def]
    diagram = closure_diagram(config, stacking=stacking)
    assert len(diagram.pd) == 4 * config.pairwise_crossing_count
    labels = sorted(e for x in diagram.pd for e in x)
    assert labels == sorted(list(range(1, 2 * len(diagram.pd) + 1)) * 2)
    if not diagram.pd:
        return
    link = spherogram.Link(diagram.pd)  # raises on a non-planar code
    ours = linking_matrix(config, stacking=stacking)
    used = sorted({c for pair in diagram.components for c in pair})
    assert [[ours[i][j] for j in used] for i in used] == link.linking_matrix()


def _invariants(config: knotgraph.Configuration, stacking: str):  # type: ignore[no-untyped-def]
    diagram = closure_diagram(config, stacking=stacking)  # type: ignore[arg-type]
    touched = {c for pair in diagram.components for c in pair}
    split = len(touched) < diagram.n_components and diagram.n_components > 1
    alexander = () if split else alexander_polynomial(diagram.pd)
    return alexander, linking_matrix(config, stacking=stacking)  # type: ignore[arg-type]


@settings(max_examples=60, deadline=None)
@given(geometric_configurations(cables=(1, 1), points=(3, 9), merge_radius=0.0))
def test_single_cable_closure_is_invariant_under_reduce(config) -> None:  # type: ignore[no-untyped-def]
    assert _invariants(knotgraph.reduce(config), "cable") == _invariants(config, "cable")


@settings(max_examples=60, deadline=None)
@given(geometric_configurations(cables=(2, 3), points=(3, 8), merge_radius=0.0))
def test_mirror_closure_is_invariant_under_reduce_and_first_move(config) -> None:  # type: ignore[no-untyped-def]
    before = _invariants(config, "mirror")
    assert _invariants(knotgraph.reduce(config), "mirror") == before
    after = knotgraph.apply_move(config, knotgraph.plan_next_move(config))
    assert _invariants(after, "mirror") == before


def test_disentangled_configuration_closes_to_the_trivial_link() -> None:
    config = from_pass_sequences({"a": [], "b": []}, planar_map={})
    assert closure_pd(config) == []
    assert linking_matrix(config) == [[0, 0], [0, 0]]
