"""The polynomial invariants (issue #16 part 3): LaurentPolynomial, Jones by tangle contraction,
Alexander by modular elimination, simplify_pd.

Cross-checked against the previous implementations (``_invariants_reference``: the ``2**n``
state sum, the dense Kronecker determinant), KnotInfo / LinkInfo's tables, spherogram's
``simplify("basic")`` crossing counts and knot Floer homology's Euler characteristic.
spherogram's own ``jones_polynomial()`` / ``alexander_polynomial()`` need Sage, which is not
installed, so the tables and the references stand in for them.
"""

from __future__ import annotations

import ast
import contextlib
import random
from collections.abc import Iterator
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _invariants_reference import alexander_kronecker, jones_state_sum
from knotgraph import (
    LaurentPolynomial,
    alexander_polynomial,
    closure_pd,
    contraction_width,
    jones_polynomial,
    simplify_pd,
)
from knotgraph._simplify import _simplify
from knotgraph.catalog import get, list_knots
from knotgraph.exceptions import InputTypeError, InvalidCodeError, SizeLimitError

database_knotinfo = pytest.importorskip("database_knotinfo")
spherogram = pytest.importorskip("spherogram")

TREFOIL = [(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]
HOPF = [(1, 3, 2, 4), (3, 1, 4, 2)]


def _knots(max_crossings: int) -> list[dict[str, str]]:
    rows = database_knotinfo.link_list()[2:]
    return [r for r in rows if int(r["crossing_number"]) <= max_crossings]


KNOTS_10 = _knots(10)
LINKS = [
    r for r in database_knotinfo.link_list(proper_links=True)[1:] if int(r["crossing_number"]) <= 8
]


@contextlib.contextmanager
def _seeded(seed: int) -> Iterator[None]:
    state = random.getstate()
    random.seed(seed)
    try:
        yield
    finally:
        random.setstate(state)


def _random_pd(seed: int, crossings: int) -> list[tuple[int, int, int, int]]:
    """A random, unsimplified planar diagram (spherogram's random 4-valent maps)."""
    with _seeded(seed):
        link = spherogram.random_link(
            crossings,
            num_components="any",
            initial_map_gives_link=True,
            simplify=None,
            prime_decomposition=False,
        )
    return [(a, b, c, d) for a, b, c, d in link.PD_code()]


# -- LaurentPolynomial ----------------------------------------------------------------------


def test_str_is_knotinfo_notation_for_every_table_alexander_polynomial() -> None:
    rows = database_knotinfo.link_list()[2:]
    for row in rows:
        text = row["alexander_polynomial"]
        assert str(LaurentPolynomial.parse(text)) == text.strip(), row["name"]


def test_parse_reads_both_table_formats_and_linkinfo_half_exponents() -> None:
    older = LaurentPolynomial.parse("t^(-2)-t^(-1)+ 1-t+ t^2")
    newer = LaurentPolynomial.parse("1 + t^(-2) - 1/t - t + t^2")
    assert older == newer == LaurentPolynomial({-2: 1, -1: -1, 0: 1, 1: -1, 2: 1})
    hopf = LaurentPolynomial.parse("-x^(-5)-x^(-1)", variable="x", half=True)
    assert hopf.to_dict() == {Fraction(-5, 2): -1, Fraction(-1, 2): -1}
    assert str(hopf) == "-t^(-5/2)-t^(-1/2)"
    assert LaurentPolynomial.parse(str(hopf)) == hopf
    assert str(LaurentPolynomial()) == "0" and LaurentPolynomial.parse("0") == LaurentPolynomial()


@pytest.mark.parametrize("text", ["", "t^", "2**t", "t^(1/3)", "1 2", "t+", "x", "t^(a)"])
def test_parse_refuses_what_is_no_polynomial(text: str) -> None:
    with pytest.raises(InvalidCodeError):
        LaurentPolynomial.parse(text)


def test_bad_terms_raise_the_library_errors() -> None:
    with pytest.raises(InputTypeError):
        LaurentPolynomial({0.5: 1})  # type: ignore[dict-item]
    with pytest.raises(InputTypeError):
        LaurentPolynomial({1: 1.0})  # type: ignore[dict-item]
    with pytest.raises(InvalidCodeError):
        LaurentPolynomial({Fraction(1, 4): 1})
    with pytest.raises(AttributeError):
        LaurentPolynomial({1: 1})._terms = ()  # type: ignore[misc]


laurent = st.dictionaries(
    st.integers(-12, 12).map(lambda k: Fraction(k, 2)), st.integers(-5, 5), max_size=6
).map(LaurentPolynomial)
integral = st.dictionaries(st.integers(-6, 6), st.integers(-5, 5), max_size=6).map(
    LaurentPolynomial
)


@given(laurent, laurent, laurent)
def test_ring_laws_equality_hash_and_order(
    p: LaurentPolynomial, q: LaurentPolynomial, r: LaurentPolynomial
) -> None:
    assert p + q == q + p and p * q == q * p
    assert (p + q) * r == p * r + q * r
    assert p - p == LaurentPolynomial() and p * 1 == p and 0 + p == p
    assert (p == q) == (hash(p) == hash(q) and p.terms == q.terms)
    assert LaurentPolynomial.parse(str(p)) == p
    assert eval(repr(p), {"LaurentPolynomial": LaurentPolynomial}) == p
    assert sum((p < q, p == q, p > q)) == 1  # total
    if p < q and q < r:
        assert p < r
    assert p.mirror().mirror() == p and (p * q).mirror() == p.mirror() * q.mirror()


@given(integral, integral, st.integers(-4, 4).filter(bool))
def test_evaluation_is_a_ring_homomorphism(
    p: LaurentPolynomial, q: LaurentPolynomial, x: int
) -> None:
    assert (p * q)(x) == p(x) * q(x)
    assert (p + q)(x) == p(x) + q(x)
    assert p.normalised() == (p * LaurentPolynomial.monomial(3, -1)).normalised()


def test_half_integer_evaluation_is_exact_at_squares() -> None:
    hopf = jones_polynomial(HOPF)
    assert hopf(4) == -2 - 32  # -t^(1/2) - t^(5/2) at t = 4
    assert hopf(Fraction(1, 4)) == Fraction(-1, 2) - Fraction(1, 32)


# -- Jones ------------------------------------------------------------------------------------


@pytest.mark.parametrize("row", KNOTS_10, ids=[r["name"] for r in KNOTS_10])
def test_jones_and_alexander_match_knotinfo_up_to_10_crossings(row: dict[str, str]) -> None:
    pd = ast.literal_eval(row["pd_notation"])
    assert jones_polynomial(pd) == LaurentPolynomial.parse(row["jones_polynomial"])
    assert (
        alexander_polynomial(pd)
        == LaurentPolynomial.parse(row["alexander_polynomial"]).normalised()
    )


@pytest.mark.parametrize("row", LINKS, ids=[r["name"] for r in LINKS])
def test_jones_matches_linkinfo_up_to_8_crossings(row: dict[str, str]) -> None:
    pd = ast.literal_eval(row["pd_notation_vector"].replace("{", "[").replace("}", "]"))
    expected = LaurentPolynomial.parse(row["jones_polynomial"], variable="x", half=True)
    assert jones_polynomial(pd) == expected


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 13))
def test_jones_equals_the_state_sum_on_random_diagrams(seed: int, crossings: int) -> None:
    pd = _random_pd(seed, crossings)
    expected = jones_state_sum(pd)
    assert jones_polynomial(pd, simplify=False).to_dict() == expected
    assert jones_polynomial(pd).to_dict() == expected


def _small_closures() -> list[tuple[str, str]]:
    out = []
    for name in list_knots():
        for stacking in ("cable", "mirror"):
            out.append((name, stacking))
    return out


@pytest.mark.parametrize(("name", "stacking"), _small_closures())
def test_catalogue_closures_agree_with_the_state_sum_after_simplification(
    name: str, stacking: str
) -> None:
    """Every catalogue closure (up to 48 crossings): the contraction of the whole closure equals
    the state sum of its R1/R2 simplification (small enough for the state sum), and the
    Alexander polynomial equals the dense determinant's."""
    pd = closure_pd(get(name).configuration(), stacking=stacking)  # type: ignore[arg-type]
    small, free = _simplify(pd, free=True)
    if len(small) > 16:
        pytest.skip(f"{len(small)} crossings after simplification: too many for the state sum")
    reference = LaurentPolynomial(jones_state_sum(small)) if small else LaurentPolynomial({0: 1})
    circle = LaurentPolynomial({Fraction(1, 2): -1, Fraction(-1, 2): -1})
    reference *= circle ** (free - (0 if small else 1)) if free else 1
    assert jones_polynomial(pd, simplify=False) == reference
    assert alexander_polynomial(pd, simplify=False).coefficients == alexander_kronecker(pd)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["overhand", "figure_eight", "two_cable_twist"])
def test_unsimplified_closures_up_to_16_crossings_agree_with_the_state_sum(name: str) -> None:
    pd = closure_pd(get(name).configuration())
    assert len(pd) <= 16
    assert jones_polynomial(pd, simplify=False).to_dict() == jones_state_sum(pd)


def test_width_limit_is_checked_before_work_and_the_state_budget_during() -> None:
    pd = closure_pd(get("two_cable_overhand").configuration())
    width = contraction_width(pd)
    with pytest.raises(SizeLimitError) as info:
        jones_polynomial(pd, max_width=width - 1)
    assert (info.value.size, info.value.limit) == (width, width - 1)
    with pytest.raises(SizeLimitError) as budget:
        jones_polynomial(pd, max_states=1)
    assert budget.value.limit == 1 and budget.value.size > 1
    assert jones_polynomial(pd, max_width=width) == jones_polynomial(pd)


@pytest.mark.parametrize(
    ("pd", "rule"),
    [
        ([(1, 2, 3)], "pd-crossing-size"),
        ([(1, 2, 3, 4)], "pd-edge-twice"),
        ([(1, 1, 2, 2), (3, 3, 4, 4)] * 2, "pd-edge-twice"),
        ([(1, 5, 2, 4.0), (3, 1, 4, 6), (5, 3, 6, 2)], "pd-crossing-size"),
    ],
)
def test_bad_codes_raise_invalid_code_error(pd: list[tuple[int, ...]], rule: str) -> None:
    for function in (jones_polynomial, alexander_polynomial, simplify_pd):
        with pytest.raises(InvalidCodeError) as info:
            function(pd)  # type: ignore[operator]
        assert info.value.rule == rule


def test_polynomials_of_trivial_codes() -> None:
    one = LaurentPolynomial({0: 1})
    assert jones_polynomial([]) == alexander_polynomial([]) == one
    assert jones_polynomial([(1, 1, 2, 2)]) == one == alexander_polynomial([(1, 1, 2, 2)])
    # two unlinked one-crossing curls: a split link
    two = [(1, 1, 2, 2), (3, 3, 4, 4)]
    assert jones_polynomial(two) == LaurentPolynomial.parse("-t^(-1/2)-t^(1/2)")
    assert alexander_polynomial(two) == LaurentPolynomial()


# -- Alexander --------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 40))
def test_alexander_equals_the_dense_determinant_on_random_diagrams(
    seed: int, crossings: int
) -> None:
    pd = _random_pd(seed, crossings)
    expected = alexander_kronecker(pd)
    assert alexander_polynomial(pd, simplify=False).coefficients == expected
    assert alexander_polynomial(pd).coefficients == expected


def _hfk_alexander(pd: list[tuple[int, int, int, int]]) -> LaurentPolynomial:
    """The Alexander polynomial as knot Floer homology's graded Euler characteristic."""
    hfk = pytest.importorskip("knot_floer_homology")
    ranks = hfk.pd_to_hfk(pd)["ranks"]
    return LaurentPolynomial(_euler(ranks)).normalised()


def _euler(ranks: dict[tuple[int, int], int]) -> dict[int, int]:
    out: dict[int, int] = {}
    for (a, m), r in ranks.items():
        out[int(a)] = out.get(int(a), 0) + (-1 if int(m) % 2 else 1) * int(r)
    return out


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10**6), st.integers(3, 24))
def test_alexander_equals_knot_floer_homologys_euler_characteristic(
    seed: int, crossings: int
) -> None:
    with _seeded(seed):
        link = spherogram.random_link(
            crossings,
            num_components=1,
            initial_map_gives_link=True,
            simplify=None,
            prime_decomposition=False,
            max_tries=1000,
        )
    pd = [(a, b, c, d) for a, b, c, d in link.PD_code()]
    assert alexander_polynomial(pd) == _hfk_alexander(pd)
    assert alexander_polynomial(pd, simplify=False) == _hfk_alexander(pd)


# -- simplify_pd ------------------------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 14))
def test_simplification_keeps_the_invariants_and_never_adds_crossings(
    seed: int, crossings: int
) -> None:
    pd = _random_pd(seed, crossings)
    small = simplify_pd(pd)
    assert len(small) <= len(pd)
    assert simplify_pd(small) == small  # a fixpoint
    assert jones_state_sum(small) == jones_state_sum(pd)
    assert alexander_kronecker(small) == alexander_kronecker(pd)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 30))
def test_simplification_matches_spherogram_basic(seed: int, crossings: int) -> None:
    """R1 and R2 to a fixpoint leave as many crossings (and split-off unknots) as spherogram's
    ``simplify("basic")``, which does the same moves."""
    pd = _random_pd(seed, crossings)
    small, free = _simplify(pd, free=True)
    link = spherogram.Link(pd)
    link.simplify("basic")
    assert (len(small), free) == (len(link.crossings), link.unlinked_unknot_components)


def test_simplification_keeps_jones_on_fixed_random_links() -> None:
    """60 fixed random 8-crossing diagrams, links among them: R2 moves between components can
    leave a component passing only over, whose orientation is read from its labels; the
    renumbering must keep it (or the signs of its crossings, and Jones, could change)."""
    links = 0
    for seed in range(60):
        pd = _random_pd(seed, 8)
        small = simplify_pd(pd)
        links += len(spherogram.Link(pd).link_components) > 1
        assert jones_state_sum(small) == jones_state_sum(pd), seed
    assert links > 5
