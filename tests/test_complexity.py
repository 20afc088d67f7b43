"""Issue #19: no exponential work from small symmetric inputs; size limits before work starts.

Work is counted (cable encodings of the canonical-order search), never timed.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Callable, Iterator

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _cpu_variants import run_script
from _gen import relabel
from knotgraph import (
    CableExtraction,
    Configuration,
    OpenPD,
    PlannerState,
    _canonical,
    canonical_form,
    classify,
    from_pass_sequences,
    from_pd,
    from_polylines,
    jones_polynomial,
    plan_next_move,
    reduce,
)
from knotgraph._canonical import refined_cable_order, search_limit
from knotgraph._reduce import _structural_cable_order
from knotgraph.exceptions import KnotGraphError, NotPlanarError, SizeLimitError
from knotgraph.strategies import pass_sequence_configurations

N = 17


def kinked(n: int) -> Configuration:
    return from_pass_sequences({f"c{i}": [(f"k{i}", 0), (f"k{i}", 1)] for i in range(n)})


def empty(n: int) -> Configuration:
    return from_pass_sequences({f"c{i}": [] for i in range(n)})


def straight(n: int, *, reverse: bool = False) -> Configuration:
    lines = [[(0.0, 0.01 * i, 0.002), (0.1, 0.01 * i, 0.002)] for i in range(n)]
    if reverse:
        lines.reverse()
    return from_polylines(lines, bounds=(-0.05, -0.05, 0.15, 0.01 * n + 0.05))


def clasps(pairs: int) -> Configuration:
    """`pairs` separate, equal two-cable tangles: interchangeable parts of two cables each."""
    sequences: dict[str, list[tuple[str, int]]] = {}
    for i in range(pairs):
        sequences[f"a{i}"] = [(f"p{i}", 0), (f"q{i}", 1)]
        sequences[f"b{i}"] = [(f"p{i}", 1), (f"q{i}", 0)]
    return from_pass_sequences(sequences)


FAMILIES: dict[str, Callable[[int], Configuration]] = {
    "kinked": kinked,
    "empty": empty,
    "straight": straight,
}


class _BudgetError(Exception):
    pass


@pytest.fixture
def encodings(monkeypatch: pytest.MonkeyPatch) -> Iterator[Callable[[int], list[int]]]:
    """Count the search's cable encodings; past `cap` fail at once (the old search made 2**n)."""
    original = _canonical._encode_cable

    def install(cap: int) -> list[int]:
        count = [0]

        def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
            count[0] += 1
            if count[0] > cap:
                raise _BudgetError(f"more than {cap} cable encodings")
            return original(*args, **kwargs)

        monkeypatch.setattr(_canonical, "_encode_cable", counted)
        return count

    yield install


@pytest.mark.parametrize("family", FAMILIES)
def test_seventeen_interchangeable_cables_classify_and_plan_in_quadratic_work(
    family: str, encodings: Callable[[int], list[int]]
) -> None:
    config = FAMILIES[family](N)
    count = encodings(N * N)
    result = classify(config)
    assert result.nontrivial_crossings == ()
    assert result.reduced.crossing_count == 0
    assert [len(c.passes) for c in result.reduced.cables] == [0] * N
    move = plan_next_move(config, state=PlannerState(reidemeister_done=True))
    assert isinstance(move, CableExtraction)
    # One search, one encoding per (level, cable left): n (n + 1) / 2.
    assert count[0] <= N * (N + 1) // 2


@pytest.mark.parametrize("family", FAMILIES)
def test_seventeen_interchangeable_cables_have_an_exact_canonical_form_in_quadratic_work(
    family: str, encodings: Callable[[int], list[int]]
) -> None:
    config = FAMILIES[family](N)
    count = encodings(3 * N * N)
    canon = canonical_form(config)
    assert canon.cable_names == tuple(str(i) for i in range(N))
    if family == "straight":
        reversed_config = straight(N, reverse=True)
    else:
        reversed_config = Configuration(cables=tuple(reversed(config.cables)))
    assert canonical_form(reversed_config) == canon
    if config.geometry is not None:
        kept = canonical_form(config, keep_geometry=True)
        assert canonical_form(reversed_config, keep_geometry=True) == kept
        assert kept.geometry is not None
        assert [e[0][1] for e in kept.geometry.ends] == sorted(e[0][1] for e in kept.geometry.ends)
    assert count[0] <= 5 * N * (N + 1) // 2


def threaded(pairs: int) -> Configuration:
    """`pairs` equal clasps threaded on one more cable: ONE connected part, pathologically
    symmetric for the prefix search (every order of the clasps ties until the last cable)."""
    sequences: dict[str, list[tuple[str, int]]] = {
        "t": [("z", 1), ("z", 0), *((f"y{i}", 1) for i in range(pairs))]
    }
    for i in range(pairs):
        sequences[f"a{i}"] = [(f"p{i}", 0), (f"q{i}", 1), (f"y{i}", 0)]
        sequences[f"b{i}"] = [(f"p{i}", 1), (f"q{i}", 0)]
    return from_pass_sequences(sequences)


def shuffled(config: Configuration, seed: int) -> Configuration:
    """The same cables (names, geometry) listed in a random order."""
    order = list(range(len(config.cables)))
    random.Random(seed).shuffle(order)
    update: dict[str, object] = {"cables": tuple(config.cables[p] for p in order)}
    if config.geometry is not None:
        ends = tuple(config.geometry.ends[p] for p in order)
        update["geometry"] = config.geometry.model_copy(update={"ends": ends})
        assert config.geometry.edges is None
    return config.model_copy(update=update)


@pytest.mark.parametrize("pairs", [10, 20, 30])
def test_equal_two_cable_parts_have_an_exact_canonical_form_in_quadratic_work(
    pairs: int, encodings: Callable[[int], list[int]]
) -> None:
    """Before #19 these raised SizeLimitError (20 pairs) after a bounded exponential search."""
    n = 2 * pairs
    config = clasps(pairs)
    count = encodings(n * (n + 1) // 2 + 2 * n)
    canon = canonical_form(config)
    # One search, n (n + 1) / 2 encodings, plus one search per part (3 encodings each).
    assert count[0] <= n * (n + 1) // 2 + 2 * n
    assert [[tuple(p) for p in c.passes] for c in canon.cables] == [
        [(f"x{2 * i}", 0), (f"x{2 * i + 1}", 1)]
        if j == 0
        else [(f"x{2 * i}", 1), (f"x{2 * i + 1}", 0)]
        for i in range(pairs)
        for j in (0, 1)
    ]
    for other in (relabel(config, 5), shuffled(config, 6)):
        count[0] = 0
        assert canonical_form(other) == canon
    count[0] = 0
    assert canonical_form(config, keep_geometry=True) == canon  # no geometry here
    count[0] = 0
    move = plan_next_move(config, state=PlannerState(reidemeister_done=True))
    assert isinstance(move, CableExtraction)
    assert count[0] <= n * (n + 1) // 2 + 2 * n


def equal_geometry_clasps(pairs: int) -> Configuration:
    """Equal clasps whose cables are also equal in geometry (every `a` and every `b` has the
    same ends): with ``keep_geometry`` nothing tells the copies apart."""
    sequences: dict[str, list[tuple[str, int]]] = {}
    ends: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {}
    for i in range(pairs):
        sequences[f"a{i}"] = [(f"p{i}", 0), (f"q{i}", 1)]
        sequences[f"b{i}"] = [(f"p{i}", 1), (f"q{i}", 0)]
        ends[f"a{i}"] = ((0.0, 0.0), (1.0, 0.0))
        ends[f"b{i}"] = ((0.5, -1.0), (0.5, 1.0))
    return from_pass_sequences(sequences, end_positions=ends)


def test_parts_and_cables_equal_in_geometry_keep_geometry_in_quadratic_work(
    encodings: Callable[[int], list[int]],
) -> None:
    """Before #19 both raised SizeLimitError with keep_geometry (equal geometry never decided
    between two prefixes, so both were kept)."""
    for config in (
        equal_geometry_clasps(12),
        from_pass_sequences(
            {f"c{i}": [(f"k{i}", 0), (f"k{i}", 1)] for i in range(N)},
            end_positions={f"c{i}": ((0.0, 0.0), (1.0, 0.0)) for i in range(N)},
        ),
    ):
        n = len(config.cables)
        count = encodings(n * (n + 1) // 2 + 3 * n)
        kept = canonical_form(config, keep_geometry=True)
        # the main search, n (n + 1) / 2, and per part of two cables one search without and
        # one with geometry (3 encodings each)
        assert count[0] <= n * (n + 1) // 2 + 3 * n
        assert kept.geometry is not None
        count[0] = 0
        assert kept.model_copy(update={"geometry": None}) == canonical_form(config)
        count[0] = 0
        assert canonical_form(shuffled(config, 1), keep_geometry=True) == kept


def test_one_pathological_part_still_hits_the_documented_limit_not_hours(
    encodings: Callable[[int], list[int]],
) -> None:
    """Within one connected part the search may still branch exponentially: it stops there."""
    config = threaded(8)  # 17 cables in one part
    limit = search_limit(17)
    count = encodings(2 * limit)
    with pytest.raises(SizeLimitError) as info:
        canonical_form(config)
    assert isinstance(info.value, KnotGraphError) and isinstance(info.value, ValueError)
    assert info.value.limit == limit and info.value.size == limit + 1
    assert "17 cables" in str(info.value)
    # The reduction never raises: past the limit it seeds its worklist by colour refinement.
    count[0] = 0
    result = classify(config)
    assert count[0] <= limit + 1
    assert result.reduced.crossing_count == 0  # every tangle here lifts off


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2**32))
def test_seeding_takes_the_exact_canonical_order_whenever_canonical_form_succeeds(
    pairs: int, seed: int
) -> None:
    """The reduction's worklist order is a least order (its encoding is the canonical one).
    Before #19, 7 or more equal clasps fell back to colour refinement, which groups all `a`
    cables before the `b` cables: not a least order."""
    config = shuffled(clasps(pairs), seed)
    order = _structural_cable_order(config)
    assert sorted(order) == list(range(len(config.cables)))
    canon = canonical_form(config)
    reordered = config.model_copy(update={"cables": tuple(config.cables[p] for p in order)})
    assert canonical_form_codes(reordered) == canonical_form_codes(canon)


def canonical_form_codes(config: Configuration) -> tuple[tuple[tuple[int, int], ...], ...]:
    """The structural encoding of `config` in its own cable order."""
    names: dict[str, int] = {}
    return tuple(
        tuple((names.setdefault(c, len(names)), d) for c, d in cable.passes)
        for cable in config.cables
    )


def test_refined_order_past_the_limit_is_invariant_under_renaming() -> None:
    config = threaded(8)
    with pytest.raises(SizeLimitError):
        canonical_form(config)
    assert refined_cable_order(relabel_names(config)) == refined_cable_order(config)
    before = reduce(config)
    after = reduce(relabel_names(config))
    assert canonical_form_small(after) == canonical_form_small(before)


def relabel_names(config: Configuration) -> Configuration:
    """The same cables in the same order, every cable and crossing renamed."""
    sequences = {f"z{c.name}": [(f"w{x}", d) for x, d in c.passes] for c in config.cables}
    return from_pass_sequences(sequences)


def canonical_form_small(config: Configuration) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Per cable, its pass count and stack sizes: enough to compare reduced tangles here."""
    return tuple(
        tuple((len(c.passes), len(config.stack(x))) for x, _ in c.passes) for c in config.cables
    )


SEED_SCRIPT = """
import hashlib, random
from knotgraph import from_pass_sequences, reduce
rng = random.Random(7)
seqs = {}
for i in range(20):
    seqs[f"a{i}"] = [(f"p{i}", 0), (f"q{i}", 1), (f"r{i}", 1)]
    seqs[f"b{i}"] = [(f"p{i}", 1), (f"r{i}", 0), (f"q{i}", 0)]
names = list(seqs)
rng.shuffle(names)
print(hashlib.sha256(reduce(from_pass_sequences({n: seqs[n] for n in names})).model_dump_json()
      .encode()).hexdigest())
"""


def test_refined_order_does_not_depend_on_the_hash_seed() -> None:
    outputs = {run_script(SEED_SCRIPT, {"PYTHONHASHSEED": seed}) for seed in ("1", "99")}
    assert len(outputs) == 1


@st.composite
def replicated(draw: st.DrawFn) -> Configuration:
    """Copies of one small random part (renamed), plus a random other part: deep symmetry."""
    part = draw(pass_sequence_configurations(cables=(1, 2), crossings=(0, 3), max_stack=3))
    copies = draw(st.integers(1, 6 // len(part.cables)))
    room = 6 - copies * len(part.cables)
    other = None
    if room >= 1 and draw(st.booleans()):
        other = draw(pass_sequence_configurations(cables=(1, room), crossings=(0, 2)))
    sequences: dict[str, list[tuple[str, int]]] = {}
    for k in range(copies):
        for c in part.cables:
            sequences[f"r{k}{c.name}"] = [(f"r{k}{x}", d) for x, d in c.passes]
    if other is not None:
        for c in other.cables:
            sequences[f"o{c.name}"] = [(f"o{x}", d) for x, d in c.passes]
    names = draw(st.permutations(list(sequences)))
    return from_pass_sequences({n: sequences[n] for n in names})


@settings(max_examples=60, deadline=None)
@given(replicated(), st.integers(0, 2**32))
def test_merged_search_stays_exact_on_symmetric_configurations(
    config: Configuration, seed: int
) -> None:
    """The least encoding over all orders (brute force), and invariance under relabelling."""

    def encode(order: tuple[int, ...]) -> tuple[object, ...]:
        names: dict[str, int] = {}
        return tuple(
            tuple((names.setdefault(c, len(names)), d) for c, d in config.cables[p].passes)
            for p in order
        )

    best = min(encode(o) for o in itertools.permutations(range(len(config.cables))))
    canon = canonical_form(config)
    assert tuple(tuple((int(c[1:]), d) for c, d in cable.passes) for cable in canon.cables) == best
    assert canonical_form(relabel(config, seed)) == canon
    assert reduce(relabel(config, seed)).pass_count == reduce(config).pass_count


# -- size limits before work starts -----------------------------------------------------------


def test_jones_polynomial_refuses_wide_diagrams_with_the_library_error() -> None:
    trefoil = [(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]  # contraction width 4
    with pytest.raises(SizeLimitError) as info:
        jones_polynomial(trefoil, max_width=3)
    assert (info.value.size, info.value.limit) == (4, 3)
    assert "width 4" in str(info.value) and "max_width=3" in str(info.value)
    # a long chain of kinks is narrow: width, not crossings, is the limit
    assert str(jones_polynomial(trefoil * 1, max_width=4)) == "t+ t^3-t^4"


def test_from_pd_checks_a_huge_declared_cable_before_allocating() -> None:
    # 40 bytes of code declaring one cable of 10**8 passes (and a trillion, for good measure).
    for size in (10**8, 10**12):
        with pytest.raises(NotPlanarError) as info:
            from_pd(OpenPD(cables=((1, size),), crossings=((1, 2, 2, 3),)))
        assert info.value.rule in {"pd-edge-use", "pd-opposite-edges"}
        assert f"({size})" in str(info.value) or "edge" in str(info.value)
