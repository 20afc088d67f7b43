"""Cross-checks of the overpass closure and the native invariants against KnotInfo / spherogram."""

from __future__ import annotations

import ast
import itertools
import math
import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

import knotgraph
from knotgraph import (
    _closure,
    alexander_polynomial,
    closure_diagram,
    closure_pd,
    from_pass_sequences,
    from_polylines,
    jones_polynomial,
    linking_matrix,
)
from knotgraph.exceptions import GeometryError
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
    assert jones_polynomial(pd).to_dict() == _parse(row["jones_polynomial"])
    alexander = _parse(row["alexander_polynomial"])
    expected = tuple(alexander.get(Fraction(i), 0) for i in range(int(max(alexander)) + 1))
    assert alexander_polynomial(pd).coefficients in (expected, tuple(-c for c in expected))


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
    assert closure_pd(top_first, stacking="mirror")
    assert linking_matrix(top_first, stacking="mirror") == [[0, 0], [0, 0]]
    link = spherogram.Link(closure_pd(top_first, stacking="mirror"))
    link.simplify("global")
    assert len(link.crossings) == 0


def test_there_is_no_hybrid_stacking() -> None:
    """The mixed rule (mirror between cables, cable order within one) was removed: see below."""
    top_first = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}, planar_map=X_MAP)
    for call in (closure_pd, closure_diagram, linking_matrix):
        with pytest.raises(ValueError, match="stacking must be one of"):
            call(top_first, stacking="hybrid")  # type: ignore[operator]


def _line(p: tuple[float, float], q: tuple[float, float], z: float) -> np.ndarray:
    t = np.linspace(0.0, 1.0, 20)[:, None]
    return np.column_stack([np.asarray(p) + t * (np.asarray(q) - np.asarray(p)), np.full(20, z)])


def _a_over_b_over_a(shift: float) -> list[np.ndarray]:
    """Cable a through the origin along x (bottom), round below and back through it at 60
    degrees (top); cable b through it at 120 degrees between the two, moved `shift` along x."""
    angles = np.linspace(-0.3, -2 * np.pi / 3 - 0.05, 30)
    loop = np.column_stack([3.5 * np.cos(angles), 3.5 * np.sin(angles), np.zeros(30)])
    a = np.vstack([_line((-3, 0), (3, 0), 0.0), loop, _line((-1.5, -2.6), (1.5, 2.6), 2.0)])
    b = _line((1 + shift, -1.73), (-1 + shift, 1.73), 1.0)
    return [a * [0.01, 0.01, 1.0], b * [0.01, 0.01, 1.0]]


def _link_type(config: knotgraph.Configuration, stacking: str) -> tuple[object, ...]:
    pd = closure_pd(config, stacking=stacking)  # type: ignore[arg-type]
    link = spherogram.Link(pd)
    link.simplify("global")
    small = [tuple(x) for x in link.PD_code()]
    jones = sorted(jones_polynomial(small).to_dict().items()) if small else None  # type: ignore[arg-type]
    return len(small), jones, linking_matrix(config, stacking=stacking)  # type: ignore[arg-type]


@pytest.mark.parametrize("stacking", ["cable", "mirror"])
def test_closure_does_not_depend_on_how_a_stack_is_resolved(
    stacking: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A stack of a's second pass over b over a's first pass, and b slid to either side of a's
    crossing: R3 moves of the same cables, so the same closure. This is why a mixed stacking
    rule (arcs of different cables as in "mirror", a cable's own arcs as in "cable") is not
    offered: its three arcs cross cyclically there and the two sides close to different links."""
    stacked = from_polylines(_a_over_b_over_a(0.0))
    assert [len(stacked.stack(x)) for x in stacked.crossing_names] == [3]
    sides = [from_polylines(_a_over_b_over_a(d), merge_radius=0.0) for d in (0.08, -0.08)]
    assert all(c.crossing_count == 3 for c in sides)
    assert sides[0].stack("x0") != sides[1].stack("x0")  # b meets a different pass first
    expected = _link_type(stacked, stacking)
    assert [_link_type(c, stacking) for c in sides] == [expected, expected]

    def mixed(p: _closure._Pairwise, stacking: object) -> bool:  # the removed "hybrid" rule
        return p.over.cable == p.under.cable and p.over.index > p.under.index

    monkeypatch.setattr(_closure, "_arcs_order", mixed)
    assert _link_type(sides[0], "cable")[0] != _link_type(sides[1], "cable")[0]


def _ring(a: float, b: float, radius: float, height: float) -> list[tuple[float, float, float]]:
    """Points from angle `a` to angle `b` on a circle round (0.05, 0.05)."""
    return [
        (0.05 + radius * math.cos(t), 0.05 + radius * math.sin(t), height)
        for t in np.linspace(a, b, 6).tolist()
    ]


@st.composite
def _merged_and_unmerged(draw: st.DrawFn) -> tuple[knotgraph.Configuration, ...]:
    """3-4 straight strands within about 1 mm of one point, at spread angles and random heights,
    joined into 1-3 cables (so one cable may pass several times) by arcs far from that point;
    built with the crossings there merged into a stack and left unmerged."""
    unit = st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)
    n = draw(st.integers(3, 4))
    order = draw(st.permutations(range(n)))
    cuts = sorted(draw(st.sets(st.integers(1, n - 1), max_size=2)))
    groups = [order[a:b] for a, b in itertools.pairwise([0, *cuts, n])]
    level = draw(st.permutations(range(n)))
    strands = []  # (start angle, end angle, points)
    for k in range(n):
        angle = math.pi * (k + 0.2 + 0.6 * draw(unit)) / n + math.pi * draw(st.integers(0, 1))
        ux, uy = math.cos(angle), math.sin(angle)
        # off the point sideways by a distinct amount per strand
        side = (0.0002 * (k + 1) + 0.0002 * draw(unit)) * draw(st.sampled_from([1, -1]))
        jx, jy = -side * uy, side * ux
        z = 0.004 * level[k] + 0.003 * draw(unit)  # the height order is `level`
        points = [(0.05 + jx + r * ux, 0.05 + jy + r * uy, z) for r in (-0.015, 0.015)]
        strands.append((angle + math.pi, angle, points))

    # never three through one point (merge_radius=0 cannot draw that as three crossings)
    def cross(a: np.ndarray, b: np.ndarray) -> float:
        return float(a[0] * b[1] - a[1] * b[0])

    for i, j, k in itertools.permutations(range(n), 3):
        (p, q), (r, t), (u, v) = (np.asarray(strands[x][2])[:, :2] for x in (i, j, k))
        meet = p + (q - p) * cross(r - p, t - r) / cross(q - p, t - r)
        assume(abs(cross(v - u, meet - u)) / float(np.linalg.norm(v - u)) > 5e-5)
    lines = []
    arcs = 0
    for group in groups:
        line: list[tuple[float, float, float]] = []
        previous = None
        for k in group:
            start, stop, points = strands[k]
            if previous is not None:  # round the outside, from the last strand's exit
                turn = (start - previous) % (2 * math.pi)
                line += _ring(previous, previous + turn, 0.03 + 0.006 * arcs, 0.02 + 0.002 * arcs)
                arcs += 1
            line += points
            previous = stop
        lines.append(line)
    try:
        merged, unmerged = (from_polylines(lines, merge_radius=r) for r in (0.005, 0.0))
    except GeometryError:
        assume(False)
        raise
    return merged, unmerged


@settings(max_examples=100, deadline=None)
@given(_merged_and_unmerged(), st.sampled_from(["cable", "mirror"]))
def test_merging_stacks_keeps_the_closure(configs, stacking) -> None:  # type: ignore[no-untyped-def]
    """Collapsing a crossing cluster into a stack is a sequence of R3 moves and a planar isotopy,
    which every offered stacking turns into the same moves of the closure."""
    merged, unmerged = configs
    event("stacked" if merged.crossing_count < merged.pairwise_crossing_count else "no stack")
    assert merged.pairwise_crossing_count <= unmerged.crossing_count
    assert _invariants(merged, stacking) == _invariants(unmerged, stacking)


@settings(max_examples=40, deadline=None)
@given(
    geometric_configurations(cables=(1, 3), points=(3, 8), merge_radius=0.0),
    st.sampled_from(["cable", "mirror"]),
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
    alexander = knotgraph.LaurentPolynomial() if split else alexander_polynomial(diagram.pd)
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


# -- the default closure for several cables, and the preserved invariant of each cable (#16) --


def _times_unknot(jones: dict[Fraction, int]) -> dict[Fraction, int]:
    """V(L + a split unknot) = -(t^(1/2) + t^(-1/2)) V(L)."""
    out: dict[Fraction, int] = {}
    for e, c in jones.items():
        for shift in (Fraction(1, 2), Fraction(-1, 2)):
            out[e + shift] = out.get(e + shift, 0) - c
    return {e: c for e, c in out.items() if c}


def _default_closure_jones(config: knotgraph.Configuration) -> dict[Fraction, int] | None:
    """The Jones polynomial of the default closure (spherogram-simplified), unknots included;
    None where the simplified diagram is still too big for the state sum."""
    diagram = closure_diagram(config)
    free = diagram.n_components - len({c for pair in diagram.components for c in pair})
    pd: list[tuple[int, ...]] = []
    if diagram.pd:
        link = spherogram.Link(diagram.pd)
        link.simplify("global")
        free += link.unlinked_unknot_components
        pd = [tuple(c) for c in link.PD_code()] if link.crossings else []
    if len(pd) > 12:
        return None
    jones = jones_polynomial(pd).to_dict() if pd else {Fraction(0): 1}
    for _ in range(free):
        jones = _times_unknot(jones)
    return jones


def _cable_knots(config: knotgraph.Configuration) -> tuple[tuple[int, ...], ...]:
    return tuple(alexander_polynomial(k).coefficients for k in knotgraph.cable_closures(config))


def _each_simplifying_move(config: knotgraph.Configuration) -> list[knotgraph.Configuration]:
    """The configuration after each kind of simplifying move alone (to its fixpoint), after the
    whole reduction, and after the planner's Reidemeister move when it plans one."""
    out = [knotgraph.reduce(config, moves=[move]) for move in ("lift", "R1", "R2")]  # type: ignore[list-item]
    out.append(knotgraph.reduce(config))
    move = knotgraph.plan_next_move(config)
    if isinstance(move, knotgraph.Reidemeister):
        out.append(knotgraph.apply_move(config, move))
    return out


@settings(max_examples=60, deadline=None)
@given(geometric_configurations(cables=(1, 3), points=(3, 8), merge_radius=0.0))
def test_default_closure_and_cable_knots_are_kept_by_every_simplifying_move(config) -> None:  # type: ignore[no-untyped-def]
    """The default closure ("cable" for one cable, "mirror" for several) and each cable's own
    knot are unchanged by lifts, R1, R2, the reduction and the planner's Reidemeister move."""
    event(f"{len(config.cables)} cables")
    jones = _default_closure_jones(config)
    knots = _cable_knots(config)
    matrix = linking_matrix(config)
    for after in _each_simplifying_move(config):
        assert linking_matrix(after) == matrix
        assert _cable_knots(after) == knots
        theirs = _default_closure_jones(after)
        if jones is not None and theirs is not None:
            assert theirs == jones


def test_cable_stacking_as_default_for_several_cables_would_fail() -> None:
    """The property above fails for the old default: one liftable crossing, a Hopf link."""
    top_first = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}, planar_map=X_MAP)
    lifted = knotgraph.reduce(top_first, moves=["lift"])
    assert linking_matrix(top_first, stacking="cable") != linking_matrix(lifted, stacking="cable")
    assert linking_matrix(top_first) == linking_matrix(lifted) == [[0, 0], [0, 0]]
    assert _default_closure_jones(top_first) == _default_closure_jones(lifted)


@settings(max_examples=40, deadline=None)
@given(geometric_configurations(cables=(2, 2), points=(3, 8), merge_radius=0.0))
def test_mirror_closure_of_two_cables_has_zero_linking_and_conway(config) -> None:  # type: ignore[no-untyped-def]
    """The mirror closure is the double of the tangle: its linking numbers vanish, and for an
    even number of cables so do its Conway / Alexander polynomial and determinant (docs/model)."""
    assert linking_matrix(config) == [[0, 0], [0, 0]]
    pd = closure_pd(config)
    touched = {c for pair in closure_diagram(config).components for c in pair}
    if len(touched) == 2:
        assert set(alexander_polynomial(pd)) <= {0}


def _trefoil_and_free_cable() -> tuple[knotgraph.Configuration, knotgraph.Configuration]:
    from knotgraph.interop import cut_open

    trefoil = cut_open("3_1", names=["a"])
    with_b = knotgraph.Configuration(
        cables=(*trefoil.cables, knotgraph.Cable(name="b", passes=())),
        planar_map=trefoil.planar_map,
    )
    free = from_pass_sequences({"a": [], "b": []}, planar_map={})
    return with_b, free


def test_cable_knots_tell_apart_what_the_mirror_linking_matrix_cannot() -> None:
    """Worked in docs/model.rst: a trefoil cable beside a free cable, and two free cables. The
    preserved mirror closure's linking matrix and Alexander polynomial agree (zero, split); the
    cable knots are a trefoil and an unknot against two unknots."""
    knotted, free = _trefoil_and_free_cable()
    assert linking_matrix(knotted) == linking_matrix(free) == [[0, 0], [0, 0]]
    assert knotgraph.cable_closures(free) == ([], [])
    assert _cable_knots(knotted) == ((1, -1, 1), (1,))
    assert _cable_knots(free) == ((1,), (1,))
    assert len(knotgraph.cable_closures(knotted)[0]) == 12  # 3 crossings, 4 each in the closure
    # the same on the catalogue: the fisherman's knot and the square knot
    from knotgraph.catalog import get

    fisherman, square = (get(n).configuration() for n in ("fishermans_knot", "square_knot"))
    assert linking_matrix(fisherman) == linking_matrix(square) == [[0, 0], [0, 0]]
    assert _cable_knots(fisherman) == ((1, -1, 1), (1, -1, 1))
    assert _cable_knots(square) == ((1,), (1,))


def test_no_lift_invariant_linking_number() -> None:
    """docs/model.rst: the two one-crossing configurations differ by a crossing change between
    the cables, yet both lift to the empty one, so no lift-invariant function changes by the
    crossing's sign under a crossing change between two cables."""
    a_top = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}, planar_map=X_MAP)
    b_top = from_pass_sequences({"a": [("x", 1)], "b": [("x", 0)]}, planar_map=X_MAP)
    empty = [[0, 0], [0, 0]]
    for config in (a_top, b_top):
        lifted = knotgraph.reduce(config, moves=["lift"])
        assert lifted.crossing_count == 0 and linking_matrix(lifted, stacking="cable") == empty
    assert linking_matrix(a_top, stacking="cable") != linking_matrix(b_top, stacking="cable")
