"""knotgraph.interop: converters, cutting closed knots open, identification.

Independent checks: KnotInfo / LinkInfo table invariants (database_knotinfo), knot Floer
homology (knot_floer_homology), spherogram's own codes and SnapPy's census identification.
"""

from __future__ import annotations

import ast
import random
import sys
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotgraph import (
    alexander_polynomial,
    cable_closures,
    canonical_form,
    closure_pd,
    from_pass_sequences,
    linking_matrix,
    reduce,
)
from knotgraph.catalog import get
from knotgraph.exceptions import InvalidCodeError, KnotGraphError, MissingDependencyError
from knotgraph.interop import (
    ClosedGauss,
    OpenGauss,
    _orient,
    _relabel,
    cut_open,
    dt_code,
    from_gauss,
    from_spherogram,
    gauss_code,
    identify,
    identify_components,
    pd_from_dt,
    pd_from_gauss,
    sublink_pd,
    to_gauss,
    to_spherogram,
)
from knotgraph.strategies import geometric_configurations

database_knotinfo = pytest.importorskip("database_knotinfo")
spherogram = pytest.importorskip("spherogram")
hfk = pytest.importorskip("knot_floer_homology")

KNOTS = [r for r in database_knotinfo.link_list()[2:] if int(r["crossing_number"]) <= 10]
LINKS = [
    r for r in database_knotinfo.link_list(proper_links=True)[1:] if int(r["crossing_number"]) <= 8
]


def _table_alexander(row: dict[str, str]) -> tuple[int, ...]:
    from knotgraph.interop import _alexander_of_row

    return _alexander_of_row(row)


def _random_cut(pd: list[tuple[int, int, int, int]], seed: str) -> list[int]:
    rng = random.Random(seed)
    return [rng.choice(comp) for comp in _orient(pd).components]


def test_knot_table_is_covered() -> None:
    assert len(KNOTS) == 249 and KNOTS[0]["name"] == "3_1" and KNOTS[-1]["name"] == "10_165"


@pytest.mark.parametrize("row", KNOTS, ids=[r["name"] for r in KNOTS])
def test_every_table_knot_cut_open_reduced_and_closed_keeps_its_invariants(
    row: dict[str, str],
) -> None:
    pd = [tuple(c) for c in ast.literal_eval(row["pd_notation"])]
    cut = _random_cut(pd, row["name"])  # type: ignore[arg-type]
    config = reduce(cut_open(pd, cut))
    assert len(config.cables) == 1
    closed = closure_pd(config)
    alexander = alexander_polynomial(closed).coefficients
    assert alexander == _table_alexander(row)
    determinant = abs(sum(c * (-1) ** i for i, c in enumerate(alexander)))
    assert determinant == int(row["determinant"])


@pytest.mark.parametrize("row", KNOTS[:35], ids=[r["name"] for r in KNOTS[:35]])
def test_cut_open_then_close_has_the_table_knot_floer_homology(row: dict[str, str]) -> None:
    """Knot Floer homology sees chirality: the closure is the table knot, not its mirror
    (all knots up to 8 crossings)."""
    from knotgraph.interop import _hfk_of_row

    config = reduce(cut_open(row["name"], None))
    ranks = hfk.pd_to_hfk(_relabel(closure_pd(config)))["ranks"]
    assert {(int(a), int(m)): r for (a, m), r in ranks.items()} == _hfk_of_row(row)


@pytest.mark.parametrize("name", ["4_1", "5_2", "6_1", "7_4", "8_17"])
def test_cut_open_then_close_is_the_same_manifold(name: str) -> None:
    pytest.importorskip("snappy")
    import snappy  # noqa: F401  (spherogram's exterior() needs it imported)

    original = spherogram.Link(name).exterior().identify()
    config = cut_open(name)
    closed = to_spherogram(config).exterior().identify()
    assert original and set(map(str, original)) & set(map(str, closed))


def test_link_table_is_covered() -> None:
    assert len(LINKS) == 140


@pytest.mark.parametrize("row", LINKS, ids=[r["name"] for r in LINKS])
def test_every_table_link_cut_open_and_closed_keeps_its_invariants(row: dict[str, str]) -> None:
    """Every LinkInfo link up to 8 crossings, cut open at a random edge: the "cable" closure is
    the table link (determinant, Alexander from the Conway polynomial, linking matrix). Reduced,
    two ropes that were linked may come apart (Theorem 2 of docs/model.rst), so the reduction is
    checked against what it preserves: the default (mirror) closure and each cable's knot."""
    from knotgraph.interop import _conway_to_alexander, _normalised

    text = row["pd_notation_vector"].replace("{", "[").replace("}", "]")
    pd = [tuple(c) for c in ast.literal_eval(text)]
    config = cut_open(pd, _random_cut(pd, row["name"]))  # type: ignore[arg-type]
    n = int(row["components"])
    assert len(config.cables) == n
    closed = closure_pd(config, stacking="cable")
    alexander = alexander_polynomial(closed).coefficients
    determinant = abs(sum(c * (-1) ** i for i, c in enumerate(alexander)))
    assert determinant == int(row["determinant"])
    assert _normalised(alexander) == _conway_to_alexander(row["conway_polynomial"])
    table = ast.literal_eval(row["linking_matrix"].replace("{", "[").replace("}", "]"))
    ours = linking_matrix(config, stacking="cable")
    assert [[abs(v) for v in r] for r in ours] == [[abs(v) for v in r] for r in table]
    assert sum(map(sum, ours)) == sum(map(sum, table))
    reduced = reduce(config)
    assert linking_matrix(reduced) == linking_matrix(config) == [[0] * n for _ in range(n)]
    knots = [alexander_polynomial(k) for k in cable_closures(config)]
    assert [alexander_polynomial(k) for k in cable_closures(reduced)] == knots


def test_cut_edges_choose_where_each_cable_starts() -> None:
    hopf = [(1, 3, 2, 4), (3, 1, 4, 2)]
    a = cut_open(hopf, [2, 3], names=["a", "b"])
    b = cut_open(hopf, [4, 1], names=["b", "a"])
    assert a.cable_names == ("a", "b") and b.cable_names == ("b", "a")
    assert (
        linking_matrix(a, stacking="cable")
        == linking_matrix(b, stacking="cable")
        == [[0, 1], [1, 0]]
    )


@pytest.mark.parametrize(
    ("cut", "rule"), [([1], "cut-edges"), ([1, 2], "cut-edges"), ([1, 9], "cut-edges")]
)
def test_bad_cuts_are_refused(cut: list[int], rule: str) -> None:
    with pytest.raises(InvalidCodeError) as info:
        cut_open([(1, 3, 2, 4), (3, 1, 4, 2)], cut)
    assert info.value.rule == rule


@pytest.mark.parametrize(
    ("pd", "rule"),
    [
        ([(1, 2, 3)], "pd-crossing-size"),
        ([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 7)], "pd-edge-twice"),
        ([(1, 2, 3, 4), (1, 4, 3, 2)], "pd-orientation"),
    ],
)
def test_bad_closed_codes_are_refused(pd: list[tuple[int, ...]], rule: str) -> None:
    with pytest.raises(InvalidCodeError) as info:
        cut_open(pd)
    assert info.value.rule == rule and isinstance(info.value, KnotGraphError)


def test_virtual_trefoil_is_not_planar() -> None:
    with pytest.raises(InvalidCodeError) as info:
        pd_from_gauss(ClosedGauss(((1, -2, -1, 2),), (1, 1)))
    assert info.value.rule == "not-planar"


def test_unknown_table_name() -> None:
    with pytest.raises(InvalidCodeError) as info:
        cut_open("3_9")
    assert info.value.rule == "table-name"


def test_unknot_and_unlinked_components() -> None:
    unknot = cut_open("0_1")
    assert [len(c.passes) for c in unknot.cables] == [0]
    link = spherogram.Link([(1, 3, 2, 4), (3, 1, 4, 2)])
    link.unlinked_unknot_components = 1
    config = from_spherogram(link)
    assert [len(c.passes) for c in config.cables] == [2, 2, 0]
    back = to_spherogram(config)
    assert back.unlinked_unknot_components == 1 and len(back.link_components) == 2


# --- round trips -----------------------------------------------------------------------------


def _closure_invariants(config: Any) -> tuple[object, ...]:
    pd = closure_pd(config)
    return alexander_polynomial(pd), linking_matrix(config)


@settings(max_examples=10, deadline=None)
@given(geometric_configurations(cables=(1, 2), points=(3, 5), merge_radius=0.0))
def test_spherogram_round_trip_keeps_the_closure(config: Any) -> None:
    again = from_spherogram(to_spherogram(config))
    assert len(again.cables) == len(config.cables)
    pd, back = closure_pd(config), closure_pd(again)
    assert alexander_polynomial(pd) == alexander_polynomial(back)
    link = to_spherogram(config)
    assert link.linking_matrix() == to_spherogram(again).linking_matrix()


@settings(max_examples=10, deadline=None)
@given(geometric_configurations(cables=(1, 2), points=(3, 5), merge_radius=0.0))
def test_open_gauss_round_trip(config: Any) -> None:
    code = to_gauss(config, names=True)
    again = from_gauss(code)
    assert to_gauss(again, names=True) == code
    assert canonical_form(again) == canonical_form(config.model_copy(update={"geometry": None}))


def test_open_gauss_of_the_overhand_and_without_planar_map() -> None:
    overhand = get("overhand").configuration()
    code = to_gauss(overhand)
    assert code.cables == ((1, -2, 3, -1, 2, -3),) and code.signs == (-1, -1, -1)
    bare = from_pass_sequences({"a": [("x", 0), ("y", 1), ("x", 1), ("y", 0)]})
    assert to_gauss(bare).signs is None and from_gauss(to_gauss(bare)).planar_map is None


@pytest.mark.parametrize(
    ("code", "rule"),
    [
        (OpenGauss(cables=((1, 1),)), "gauss-passes"),
        (OpenGauss(cables=((1, -2, -1, 2),), signs=(1,)), "gauss-signs"),
        (OpenGauss(cables=((2, -2),)), "gauss-passes"),
        (OpenGauss(cables=((1, -1),), cable_names=("a", "b")), "gauss-names"),
    ],
)
def test_bad_open_gauss_codes(code: OpenGauss, rule: str) -> None:
    with pytest.raises(InvalidCodeError) as info:
        from_gauss(code)
    assert info.value.rule == rule


def test_stacked_crossings_have_no_gauss_code() -> None:
    stacked = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)], "c": [("x", 2)]})
    with pytest.raises(InvalidCodeError) as info:
        to_gauss(stacked)
    assert info.value.rule == "gauss-stacked-crossing"


@pytest.mark.parametrize("row", KNOTS[:35], ids=[r["name"] for r in KNOTS[:35]])
def test_closed_gauss_and_dt_round_trips(row: dict[str, str]) -> None:
    pd = [tuple(c) for c in ast.literal_eval(row["pd_notation"])]
    assert pd_from_gauss(gauss_code(pd)) == _relabel(pd)  # type: ignore[arg-type]
    dt = dt_code(pd)  # type: ignore[arg-type]
    assert sorted(abs(v) for v in dt) == list(range(2, 2 * len(pd) + 1, 2))
    assert alexander_polynomial(pd_from_dt(dt)) == alexander_polynomial(pd)  # type: ignore[arg-type]
    # spherogram's own DT code of the same diagram, up to its choice of start and direction
    theirs = spherogram.Link(pd).DT_code()[0]
    assert alexander_polynomial(pd_from_dt(theirs)) == alexander_polynomial(pd_from_dt(dt))


def test_closure_gauss_and_dt_of_a_configuration() -> None:
    overhand = get("overhand").configuration()
    code = gauss_code(overhand)
    assert len(code.components) == 1 and len(code.signs) == len(closure_pd(overhand))
    assert alexander_polynomial(pd_from_dt(dt_code(reduce(overhand)))).coefficients == (1, -1, 1)
    with pytest.raises(InvalidCodeError, match="describes a knot"):
        dt_code(get("square_knot").configuration())


def test_sublink_of_the_whitehead_link_is_an_unknot() -> None:
    pd, _ = [tuple(c) for c in spherogram.Link("L5a1").PD_code()], None
    assert alexander_polynomial(sublink_pd(pd, [0])).coefficients == (1,)  # type: ignore[arg-type]
    assert alexander_polynomial(sublink_pd(pd, [0, 1])) == alexander_polynomial(pd)  # type: ignore[arg-type]


# --- identification --------------------------------------------------------------------------


def test_identify_the_catalogue() -> None:
    assert identify(get("overhand").configuration()) == ["3_1"]
    assert identify(get("figure_eight").configuration()) == ["4_1"]
    assert identify_components(get("fishermans_knot").configuration()) == (["3_1"], ["3_1"])
    # several cables: the link of the "cable" closure, named in LinkInfo (a list, maybe empty)
    square = get("square_knot").configuration()
    assert isinstance(identify(square), list)
    assert identify(cut_open("L4a1{1}")) == ["L4a1{1}"]
    # the Hopf link's two orientation classes are mirror images: both, never a guess
    assert identify(cut_open([(1, 3, 2, 4), (3, 1, 4, 2)])) == ["L2a1{0}", "L2a1{1}"]
    # a split unknotted component is not in LinkInfo
    assert identify(from_pass_sequences({"a": [], "b": []}, planar_map={})) == []


SAMPLE_9_10 = [r for r in KNOTS if int(r["crossing_number"]) >= 9][::7]


def test_identify_names_a_fixed_sample_of_9_and_10_crossing_knots() -> None:
    """A deterministic sample (every 7th knot of 9 and 10 crossings) in the default suite; the
    full sweep over all 249 knots up to 10 crossings is benchmarks/bench_identify.py."""
    assert len(SAMPLE_9_10) == 31
    for row in SAMPLE_9_10:
        pd = [tuple(c) for c in ast.literal_eval(row["pd_notation"])]
        config = reduce(cut_open(pd, _random_cut(pd, row["name"])))  # type: ignore[arg-type]
        assert row["name"] in identify(config), row["name"]


LINKS_8 = [
    r for r in database_knotinfo.link_list(proper_links=True)[1:] if int(r["crossing_number"]) <= 8
]


def test_identify_names_every_table_link_up_to_8_crossings() -> None:
    """Every LinkInfo link up to 8 crossings, cut open at a random edge (seeded by its name):
    identify's list holds its name. The ambiguous ones are orientation classes of one link with
    the same Jones polynomial and linking matrix up to renumbering and mirror image."""
    right, ambiguous = 0, 0
    for row in LINKS_8:
        pd = [
            tuple(c)
            for c in ast.literal_eval(row["pd_notation_vector"].replace("{", "[").replace("}", "]"))
        ]
        names = identify(cut_open(pd, _random_cut(pd, row["name"])))  # type: ignore[arg-type]
        assert row["name"] in names, (row["name"], names)
        assert {n.split("{")[0] for n in names} == {row["name"].split("{")[0]}
        right += len(names) == 1
        ambiguous += len(names) > 1
    assert (len(LINKS_8), right, ambiguous) == (140, 54, 86)


IDENTIFY = [r for r in KNOTS if int(r["crossing_number"]) <= 8]


def test_identify_names_every_table_knot_up_to_8_crossings() -> None:
    """The right name is always among the answers; the ambiguous ones are exactly the pairs
    that Alexander, knot Floer homology and Jones cannot tell apart."""
    ambiguous = {}
    for row in IDENTIFY:
        pd = [tuple(c) for c in ast.literal_eval(row["pd_notation"])]
        config = cut_open(pd, _random_cut(pd, row["name"]))  # type: ignore[arg-type]
        names = identify(config)
        assert row["name"] in names, (row["name"], names)
        if len(names) > 1:
            ambiguous[row["name"]] = names
    assert len(IDENTIFY) == 35
    # Alexander, HFK and Jones agree on these pairs: answered as lists, never guessed
    assert ambiguous == {
        "8_8": ["8_8", "10_129", "13n_1836"],
        "8_16": ["8_16", "10_156"],
    }


def test_identify_the_unknot_and_a_closed_code() -> None:
    assert identify("0_1") == ["0_1"]
    assert identify(cut_open("0_1")) == ["0_1"]
    assert identify([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]) == ["3_1"]


def test_missing_dependency_has_an_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "spherogram", None)  # import now raises ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install 'knotgraph\[knots\]'"):
        to_spherogram(get("overhand").configuration())


@given(st.sampled_from([r["name"] for r in KNOTS[:20]]), st.randoms(use_true_random=False))
@settings(max_examples=30, deadline=None)
def test_any_cut_gives_the_same_knot(name: str, rng: random.Random) -> None:
    """Property: wherever the knot is cut, the closure has the table's Alexander polynomial."""
    row = next(r for r in KNOTS if r["name"] == name)
    pd = [tuple(c) for c in ast.literal_eval(row["pd_notation"])]
    cut = [rng.choice(comp) for comp in _orient(pd).components]  # type: ignore[arg-type]
    assert alexander_polynomial(closure_pd(cut_open(pd, cut))).coefficients == _table_alexander(row)  # type: ignore[arg-type]
