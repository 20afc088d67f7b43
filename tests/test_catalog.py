"""The knot catalogue: every knot builds loose and dense, and closes to what the knot is.

What is verified per knot (closures are the overpass closures of :func:`knotgraph.closure_pd`):

* "cable" stacking = joining each cable's own two ends: its Alexander polynomial (native and on
  the spherogram-simplified diagram), linking numbers, and the same values for the dense variant;
* "mirror" stacking (lift-invariant for several cables): equal between loose and dense; split
  for the twist and the plait, which lifting free ends undoes;
* each cable alone closes to the unknot for the bends, the crown and the plait;
* the square knot is the reef, not the granny: joining its two top ends and its two bottom ends
  gives a knot with the Alexander polynomial (1 - t + t^2)^2 and a symmetric Jones polynomial
  (3_1 # 3_1*; the granny 3_1 # 3_1 is chiral).
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import knotgraph
from _golden import SEEDS, VARIANTS, compute, encode, load
from _margins import margins
from knotgraph import alexander_polynomial, closure_pd, from_polylines, jones_polynomial
from knotgraph.catalog import get, list_knots
from knotgraph.catalog._layout import Design, centrelines, pairwise_crossings

spherogram = pytest.importorskip("spherogram")

NAMES = list_knots()
MULTI = [n for n in NAMES if get(n).n_cables > 1]

#: Alexander polynomial (t^0 up, normalised) of each knot's "cable" closure; () = split.
ALEXANDER = {
    "overhand": (1, -1, 1),
    "figure_eight": (1, -3, 1),
    "two_cable_twist": (1, -1, 1, -1),
    "carrick_bend": (1, -5, 9, -9, 5, -1),
    "sheet_bend": (1, -1),
    "square_knot": (),
    "crown_knot": (1, -4, 7, -7, 4, -1),
    "three_cable_braid": (1, -4, 6, -4, 1),
    "fishermans_knot": (2, -6, 10, -12, 12, -10, 6, -2),
    "two_cable_overhand": (1, -1, 0, 0, 1, -1, 0, 0, 1, -1),
    "three_cable_carrick_bend": (1, -5, 10, -12, 10, -5, 1),
    "three_cable_sheet_bend": (2, -5, 6, -5, 2),
    "three_cable_square_knot": (1, -2, 1),
}
#: Linking numbers of the "cable" closure (upper triangle).
LINKING = {
    "two_cable_twist": [2],
    "carrick_bend": [1],
    "sheet_bend": [-1],
    "square_knot": [0],
    "crown_knot": [0],
    "three_cable_braid": [0, 0, 0],
    "fishermans_knot": [-2],
    "two_cable_overhand": [-3],
    "three_cable_carrick_bend": [1, 1, -1],
    "three_cable_sheet_bend": [-1, -1, -1],
    "three_cable_square_knot": [0, -1, -1],
}
#: Knots whose cables alone close to the (left-handed) trefoil; the others' cables are unknotted.
TREFOIL_CABLES = {"fishermans_knot", "two_cable_overhand"}
#: Minimum distance (m) between crossing points of the loose variant where it is below 6 mm.
TIGHT_GAPS = {"three_cable_carrick_bend": 0.0054, "three_cable_sheet_bend": 0.0052}


def _simplified(pd: list[tuple[int, int, int, int]]) -> list[tuple[int, int, int, int]]:
    if not pd:
        return []
    link = spherogram.Link(pd)
    link.simplify("global")
    return [tuple(x) for x in link.PD_code()]  # type: ignore[misc]


def _upper(matrix: list[list[int]]) -> list[int]:
    return [matrix[i][j] for i in range(len(matrix)) for j in range(i + 1, len(matrix))]


def _invariants(config: knotgraph.Configuration, stacking: str) -> tuple[object, ...]:
    diagram = knotgraph.closure_diagram(config, stacking=stacking)  # type: ignore[arg-type]
    pd = diagram.pd
    small = _simplified(pd)
    touched = {c for pair in diagram.components for c in pair}
    split = diagram.n_components > 1 and len(touched) < diagram.n_components
    return (
        knotgraph.LaurentPolynomial() if split else alexander_polynomial(pd),  # a split link
        alexander_polynomial(small) if small else "unlink",
        _upper(knotgraph.linking_matrix(config, stacking=stacking)),  # type: ignore[arg-type]
    )


@pytest.mark.parametrize("name", NAMES)
def test_loose_variant_is_a_plausible_cable_layout(name: str) -> None:
    entry = get(name)
    curves = entry.curves()
    assert len(curves) == entry.n_cables
    for c in curves:
        assert c.shape[1] == 3 and 100 <= len(c) <= 200
        length = float(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1).sum())
        assert abs(length - 0.15) < 0.002
        assert c[:, 2].min() >= 0.0025 - 1e-9  # on the table (radius 2.5 mm) or above
    found = pairwise_crossings(curves)
    assert len(found) == entry.crossings
    for (_, _, zi), (_, _, zj), _ in found:
        assert abs(zi - zj) >= 0.005 - 1e-6  # one cable thickness apart at every crossing
    points = np.array([f[2] for f in found])
    gaps = np.linalg.norm(points[:, None] - points[None], axis=2) + np.eye(len(points))
    assert gaps.min() > TIGHT_GAPS.get(
        name, 0.006
    )  # no merge under the 5 mm radius, with room for jitter
    config = entry.configuration()
    assert config.crossing_count == entry.crossings
    assert all(len(config.stack(x)) == 2 for x in config.crossing_names)
    assert config.planar_map is not None


def _bend_radius(curve: np.ndarray) -> float:
    """Smallest radius (m) of the circles through every three points three samples apart."""
    xy = curve[:, :2]
    a, b, c = xy[:-6], xy[3:-3], xy[6:]
    ab, bc, ca = (np.linalg.norm(u - v, axis=1) for u, v in ((a, b), (b, c), (c, a)))
    u, v = b - a, c - a
    area = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) / 2
    return float(np.min(ab * bc * ca / np.maximum(4 * area, 1e-18)))


#: Smallest bend radius (m) a dense cable may have, and the room every variant keeps above it.
BEND_BOUND, BEND_ROOM = 0.0015, 0.0001


@pytest.mark.parametrize("name", NAMES)
def test_dense_variant_is_a_plausible_cable_layout(name: str) -> None:
    curves = get(name).curves("dense")
    for c in curves:
        length = float(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1).sum())
        assert abs(length - 0.15) < 0.002
        assert c[:, 2].min() >= 0.0025 - 1e-9
    for (_, _, zi), (_, _, zj), _ in pairwise_crossings(curves):
        assert abs(zi - zj) >= 0.005 - 1e-6  # also inside a stack: one thickness per level


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", NAMES)
def test_dense_bend_radius_clears_its_bound_by_0_1_mm(name: str, seed: int | None) -> None:
    """No kink: the tightest bend of every dense cable is 0.1 mm wider than 1.5 mm."""
    for c in get(name).curves("dense", seed=seed):
        assert _bend_radius(c) - BEND_BOUND >= BEND_ROOM


#: Room (m) every merge decision keeps from its threshold: designed variants 0.1 mm; seeded
#: ones, random draws for augmentation, 5 um (50 times the perturbation the property below
#: applies, and ten orders of magnitude above any rounding).
MARGIN_DESIGNED, MARGIN_SEEDED = 1e-4, 5e-6


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", NAMES)
def test_merge_decisions_clear_merge_radius_and_disc_bounds(
    name: str, variant: str, seed: int | None
) -> None:
    """Every decision ``from_polylines`` (and the catalogue's layering) takes on a variant clears
    its threshold by the room above: crossing distances against the 5 mm merge radius, straight
    runs against their arc-length bound, lay runs against twice the radius, and every strand
    against the rim of each merged crossing's disc."""
    m = margins(get(name).curves(variant, seed=seed))  # type: ignore[arg-type]
    room = MARGIN_DESIGNED if seed is None else MARGIN_SEEDED
    assert m.merge >= room, f"a crossing distance is {m.merge:.3g} m from the merge radius"
    assert m.straight_run >= room, f"a straight-run gap is {m.straight_run:.3g} m from its bound"
    assert m.lay_run >= room, f"a lay-run gap is {m.lay_run:.3g} m from its bound"
    assert m.disc >= room, f"a strand is {m.disc:.3g} m from a merged crossing's rim"


def test_catalogue_matches_the_golden_file() -> None:
    """Every variant's canonical form (stacks and planar map included) is the stored one; after a
    deliberate change, regenerate with ``python tests/_golden.py`` and read the diff."""
    expected, actual = load(), compute()
    assert sorted(actual) == sorted(expected)
    changed = [k for k in sorted(actual) if actual[k] != expected[k]]
    assert not changed, f"canonical forms changed: {changed}"


def _nudged(design: Design, rng: np.random.Generator, size: float) -> Design:
    """`design` with every free waypoint, crossing point and via point moved by up to `size`
    (design units, cm) in x and y."""

    def move(point: tuple[float, float]) -> tuple[float, float]:
        dx, dy = rng.uniform(-size, size, 2)
        return (point[0] + float(dx), point[1] + float(dy))

    target = design.dense_target
    return dataclasses.replace(
        design,
        points={k: move(v) for k, v in design.points.items()},
        cables=[[t if isinstance(t, str) else move(t) for t in c] for c in design.cables],
        dense_via=tuple(move(v) for v in design.dense_via),
        dense_target=target if isinstance(target, str) else move(target),
    )


#: The perturbation of the property below, in metres.
NUDGE = 1e-7


@settings(max_examples=60, deadline=None)
@given(
    name=st.sampled_from(NAMES),
    variant=st.sampled_from(VARIANTS),
    seed=st.sampled_from(SEEDS),
    nudge=st.integers(0, 2**32 - 1),
)
def test_rounding_sized_nudges_change_no_crossing_structure(
    name: str, variant: str, seed: int | None, nudge: int
) -> None:
    """Moving every design waypoint, or every centreline point, by up to 1e-7 m changes no
    variant's canonical form (stacks included), and moves the centrelines by at most 1e-5 m: no
    decision of the layout (cut points, bisectors, merges) sits within rounding of its bound."""
    rng = np.random.default_rng(nudge)
    entry = get(name)
    expected = encode(entry.configuration(variant, seed=seed))  # type: ignore[arg-type]
    curves = entry.curves(variant, seed=seed)  # type: ignore[arg-type]
    design = _nudged(entry._design, rng, NUDGE / 0.01)
    moved = centrelines(design, dense=variant == "dense", seed=seed)
    pairs = zip(curves, moved, strict=True)
    shift = max(float(np.abs(a[:, :2] - b[:, :2]).max()) for a, b in pairs)
    assert shift <= 100 * NUDGE
    names = [chr(ord("a") + i) for i in range(entry.n_cables)]
    assert encode(from_polylines(moved, names=names)) == expected
    jiggled = [c + rng.uniform(-NUDGE, NUDGE, c.shape) for c in curves]
    assert encode(from_polylines(jiggled, names=names)) == expected


@pytest.mark.parametrize("name", NAMES)
def test_dense_variant_has_a_stacked_crossing(name: str) -> None:
    entry = get(name)
    config = entry.configuration("dense")
    stacked = [x for x in config.crossing_names if len(config.stack(x)) > 2]
    assert stacked, "no crossing of three or more passes"
    for x in stacked:  # a true stack: distinct passes, the dense end (last cable) on top
        passes = config.stack(x)
        assert len(set(passes)) == len(passes)
        assert passes[0].cable == config.cable_names[-1]
    # the merge is the drawing's: the same curves left unmerged (every pairwise crossing its own)
    # close to the same link
    unmerged = from_polylines(entry.curves("dense"), merge_radius=0.0, names=config.cable_names)
    assert unmerged.crossing_count == config.pairwise_crossing_count
    assert all(len(unmerged.stack(x)) == 2 for x in unmerged.crossing_names)
    stackings = ["cable", "mirror"] if entry.n_cables > 1 else ["cable"]
    for stacking in stackings:
        assert _invariants(unmerged, stacking) == _invariants(config, stacking)
    # the dense end lifts away: as many non-trivial crossings as the loose variant
    loose = entry.configuration()
    assert config.crossing_count - len(knotgraph.classify(config).trivial_crossings) == (
        loose.crossing_count - len(knotgraph.classify(loose).trivial_crossings)
    )


@pytest.mark.parametrize("name", NAMES)
def test_closure_type_as_documented_and_equal_loose_dense(name: str) -> None:
    entry = get(name)
    loose, dense = entry.configuration(), entry.configuration("dense")
    ours = _invariants(loose, "cable")
    assert ours[0].coefficients == ALEXANDER[name]
    assert ours == _invariants(dense, "cable")
    if entry.n_cables > 1:
        assert ours[2] == LINKING[name]
        assert _invariants(loose, "mirror") == _invariants(dense, "mirror")


@pytest.mark.parametrize("name", NAMES)
def test_seeds_keep_the_structure(name: str) -> None:
    entry = get(name)
    a, b, c = entry.curves(seed=1), entry.curves(seed=1), entry.curves(seed=2)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))
    expected = _invariants(entry.configuration(), "cable")
    for seed in (1, 2, 3):
        config = entry.configuration(seed=seed)
        assert config.crossing_count == entry.crossings
        assert _invariants(config, "cable")[0] == expected[0]


@pytest.mark.parametrize("name", ["overhand", "figure_eight"])
def test_single_cable_knots_have_their_chirality(name: str) -> None:
    small = _simplified(closure_pd(get(name).configuration("dense")))
    v = {str(e): c for e, c in jones_polynomial(small).to_dict().items()}
    if name == "overhand":  # the left-handed trefoil: -t^-4 + t^-3 + t^-1
        assert v == {"-4": -1, "-3": 1, "-1": 1}
    else:  # 4_1 (amphichiral)
        assert v == {"-2": 1, "-1": -1, "0": 1, "1": -1, "2": 1}


@pytest.mark.parametrize("name", MULTI)
def test_each_cable_alone_is_unknotted(name: str) -> None:
    for curve in get(name).curves():
        small = _simplified(closure_pd(from_polylines([curve])))
        if name in TREFOIL_CABLES:  # the left-handed trefoil: -t^-4 + t^-3 + t^-1
            v = {str(e): c for e, c in jones_polynomial(small).to_dict().items()}
            assert v == {"-4": -1, "-3": 1, "-1": 1}
        else:
            assert small == []


NEW = [
    "fishermans_knot",
    "two_cable_overhand",
    "three_cable_carrick_bend",
    "three_cable_sheet_bend",
    "three_cable_square_knot",
]


@pytest.mark.parametrize("name", NEW)
def test_new_knots_are_entangled_and_disentangle(name: str) -> None:
    entry = get(name)
    config = entry.configuration()
    classification = knotgraph.classify(config)
    assert len(config.crossing_names) - len(classification.trivial_crossings) >= 4
    link = spherogram.Link(closure_pd(config))
    link.simplify("global")
    assert len(link.link_components) == entry.n_cables  # no component falls away
    assert len(link.split_link_diagram()) == 1
    for variant in ("loose", "dense"):
        knotgraph.disentangle(entry.configuration(variant))  # type: ignore[arg-type]


def test_every_tier_has_knots() -> None:
    assert {t: len(list_knots(tier=t)) for t in range(4)} == {0: 2, 1: 4, 2: 3, 3: 4}


@pytest.mark.parametrize("name", ["two_cable_twist", "three_cable_braid"])
def test_twists_and_plaits_are_undone_by_lifting(name: str) -> None:
    for variant in ("loose", "dense"):
        pd = closure_pd(get(name).configuration(variant), stacking="mirror")  # type: ignore[arg-type]
        assert _simplified(pd) == []


def _join(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """One cable: `a` to its end 1, round below the knot at table height to b's end 1, b back
    to its end 0 (the overpass closure then joins b's end 0 to a's end 0 over everything)."""
    below = min(float(a[:, 1].min()), float(b[:, 1].min())) - 0.01
    p, q = a[-1], b[-1]
    down = [p + np.array([0, (below - p[1]) * t, 0]) for t in np.linspace(0.05, 1, 10)]
    across = [np.array([x, below, 0.0025]) for x in np.linspace(p[0], q[0], 30)[1:-1]]
    up = [q + np.array([0, (below - q[1]) * t, 0]) for t in np.linspace(1, 0.05, 10)]
    bridge = np.array(down + across + up)
    bridge[:, 2] = 0.0025
    return np.vstack([a, bridge, b[::-1]])


def test_square_knot_is_the_reef_not_the_granny() -> None:
    a, b = get("square_knot").curves()
    pd = closure_pd(from_polylines([_join(a, b)]))
    small = _simplified(pd)
    assert len(small) == 6
    assert alexander_polynomial(small).coefficients == (1, -2, 3, -2, 1)
    v = jones_polynomial(small)
    assert v == v.mirror()  # amphichiral: 3_1 # 3_1*, not the granny
    flipped = [np.column_stack([c[:, :2], 0.01 - c[:, 2]]) for c in (a, b)]  # the mirror image
    v_mirror = jones_polynomial(_simplified(closure_pd(from_polylines([_join(*flipped)]))))
    assert v_mirror == v


def test_catalog_import_is_light() -> None:
    code = "import sys, knotgraph.catalog; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_unknown_knot_and_variant() -> None:
    with pytest.raises(knotgraph.KnotGraphError):
        get("bowline")
    with pytest.raises(ValueError, match="variant"):
        get("overhand").curves("tight")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", NAMES)
def test_dense_closure_is_unchanged_by_reduce_and_reidemeister_moves(name: str) -> None:
    """The lift-invariant closure ("mirror"; for one cable the standard "cable" one) survives
    the reduction and the planner's Reidemeister moves, stacked crossing included."""
    config = get(name).configuration("dense")
    stacking = "mirror" if get(name).n_cables > 1 else "cable"
    expected = _invariants(config, stacking)
    assert _invariants(knotgraph.reduce(config), stacking) == expected
    trace = knotgraph.disentangle(config)
    moves = 0
    for before, move in zip(trace.configurations, trace.moves, strict=False):
        if not isinstance(move, knotgraph.Reidemeister):
            break
        assert _invariants(knotgraph.apply_move(before, move), stacking) == expected
        moves += 1
    assert moves >= 1
