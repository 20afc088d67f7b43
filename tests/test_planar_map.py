"""The planar-map rule 'planar-map-on-sphere', cross-checked against networkx's embedding check."""

from __future__ import annotations

import itertools

import networkx as nx
from hypothesis import given
from hypothesis import strategies as st

from knotgraph import Configuration, HalfEdge, from_pass_sequences
from knotgraph.exceptions import NotPlanarError
from knotgraph.strategies import geometric_configurations, pass_sequence_configurations


def networkx_accepts(config: Configuration, planar_map: dict[str, tuple[HalfEdge, ...]]) -> bool:
    """Whether networkx calls the rotation system planar (each segment subdivided twice)."""
    emb = nx.PlanarEmbedding()

    # Half-edge node at a crossing: the subdivision vertex next to it on its segment.
    def near(cable: int, segment: int, at_tail: bool) -> tuple[str, int, int, int]:
        return ("m", cable, segment, 0 if at_tail else 1)

    def half_node(crossing: str, half: HalfEdge) -> tuple[str, int, int, int]:
        ref = config.stack(crossing)[half.depth]
        c = config.cable_position(ref.cable)
        # side 0 leads back along segment `index` (arriving at its head); side 1 forward.
        return near(c, ref.index, False) if half.side == 0 else near(c, ref.index + 1, True)

    for crossing, rotation in planar_map.items():
        nodes = [half_node(crossing, h) for h in rotation]
        centre = ("x", crossing)
        emb.add_half_edge(centre, nodes[0])
        for prev, node in itertools.pairwise(nodes):
            emb.add_half_edge(centre, node, ccw=prev)
    for c, cable in enumerate(config.cables):
        for segment in range(len(cable.passes) + 1):
            a, b = near(c, segment, True), near(c, segment, False)
            tail = ("x", cable.passes[segment - 1].crossing) if segment > 0 else ("e", c, 0)
            last = segment == len(cable.passes)
            head = ("e", c, 1) if last else ("x", cable.passes[segment].crossing)
            # Subdivision vertices have degree 2, so their order is immaterial.
            emb.add_half_edge(a, tail)
            emb.add_half_edge(a, b, ccw=tail)
            emb.add_half_edge(b, head)
            emb.add_half_edge(b, a, ccw=head)
            for end_node, nbr in ((tail, a), (head, b)):
                if end_node[0] == "e":
                    emb.add_half_edge(end_node, nbr)
    try:
        emb.check_structure()
    except nx.NetworkXException:
        return False
    return True


@st.composite
def with_random_rotations(draw: st.DrawFn) -> tuple[Configuration, dict[str, tuple[HalfEdge, ...]]]:
    config = draw(pass_sequence_configurations(cables=(1, 3), crossings=(1, 5), max_stack=3))
    planar_map = {}
    for crossing in config.crossing_names:
        k = len(config.stack(crossing))
        order = draw(st.permutations(range(k)))
        sides = draw(st.lists(st.integers(0, 1), min_size=k, max_size=k))
        first = [HalfEdge(d, s) for d, s in zip(order, sides, strict=True)]  # type: ignore[arg-type]
        planar_map[crossing] = tuple(first + [HalfEdge(h.depth, 1 - h.side) for h in first])  # type: ignore[arg-type]
    return config, planar_map


@given(with_random_rotations())
def test_sphere_rule_agrees_with_networkx(
    case: tuple[Configuration, dict[str, tuple[HalfEdge, ...]]],
) -> None:
    config, planar_map = case
    expected = networkx_accepts(config, planar_map)
    try:
        Configuration(cables=config.cables, planar_map=planar_map)
    except NotPlanarError as err:
        assert err.rule == "planar-map-on-sphere"
        assert not expected
    else:
        assert expected


@given(geometric_configurations(cables=(1, 3), points=(3, 10)))
def test_geometry_gives_planar_maps_networkx_accepts(config: Configuration) -> None:
    assert config.planar_map is not None
    assert networkx_accepts(config, config.planar_map)


def test_a_toroidal_rotation_is_refused() -> None:
    # One cable with Gauss word x y x y, both crossings turned the same way, closes on a torus.
    seq = {"a": [("x", 0), ("y", 0), ("x", 1), ("y", 1)]}
    bad = None
    for rx in ([(0, 0), (1, 0), (0, 1), (1, 1)], [(0, 0), (1, 1), (0, 1), (1, 0)]):
        for ry in ([(0, 0), (1, 0), (0, 1), (1, 1)], [(0, 0), (1, 1), (0, 1), (1, 0)]):
            try:
                from_pass_sequences(seq, planar_map={"x": rx, "y": ry})
            except NotPlanarError as err:
                bad = err
    assert bad is not None and bad.rule == "planar-map-on-sphere"
    assert "Euler characteristic" in str(bad) and "'a'" in str(bad)
