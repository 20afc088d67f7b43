"""The graph view: to_multigraph, depth_label, walk_cable, edge_labels on random configurations."""

from __future__ import annotations

from collections import Counter

import pytest
from hypothesis import given

from _gen import configurations
from knotgraph import (
    Configuration,
    CrossingNode,
    EndpointNode,
    PassRef,
    SegmentKey,
    depth_label,
    edge_labels,
    from_pass_sequences,
    to_multigraph,
    walk_cable,
)
from knotgraph.exceptions import AmbiguousHalfEdgeError


@given(configurations(planar=None, geometry=None))
def test_degrees_and_counts(config: Configuration) -> None:
    graph = to_multigraph(config)
    assert graph.number_of_edges() == config.pass_count + len(config.cables)
    assert graph.number_of_nodes() == 2 * len(config.cables) + config.crossing_count
    for node, data in graph.nodes(data=True):
        if isinstance(node, EndpointNode):
            assert data["kind"] == "endpoint"
            assert graph.degree(node) == 1
            assert data["cable"] == node.cable
            assert ("position" in data) == (config.geometry is not None)
        else:
            assert isinstance(node, CrossingNode)
            assert data["kind"] == "crossing"
            assert data["k"] == len(config.stack(node.name))
            assert graph.degree(node) == 2 * data["k"]
            assert ("rotation" in data) == (config.planar_map is not None)


@given(configurations(planar=None, geometry=None))
def test_edges_follow_the_cables(config: Configuration) -> None:
    graph = to_multigraph(config)
    label_count: Counter[tuple[str, int]] = Counter()
    for u, v, key, data in graph.edges(keys=True, data=True):
        assert isinstance(key, SegmentKey)
        assert (data["cable"], data["segment"]) == key
        assert {data["tail"], data["head"]} == {u, v}
        assert data["labels"] == edge_labels(config, *key)
        tail_ref, head_ref = data["passes"]
        for ref, label in zip((tail_ref, head_ref), data["labels"], strict=True):
            if ref is None:
                assert label == 1
            else:
                depth = config.pass_at(ref).depth
                assert label == (1 if depth == 0 else -depth)
                label_count[(config.pass_at(ref).crossing, label)] += 1
        if config.geometry is not None and config.geometry.edges is not None:
            line = config.geometry.edges[config.cable_position(key.cable)][key.segment]
            assert data.get("polyline") == line
    # every pass has two half-edges with its label; a crossing's labels are +1, -1, ..., -(k-1)
    for name in config.crossing_names:
        k = len(config.stack(name))
        expected = {(name, 1 if d == 0 else -d): 2 for d in range(k)}
        assert {key: n for key, n in label_count.items() if key[0] == name} == expected


@given(configurations())
def test_depth_label_agrees_with_edge_labels(config: Configuration) -> None:
    for cable in config.cables:
        for segment in range(len(cable.passes) + 1):
            labels = edge_labels(config, cable.name, segment)
            tail = (
                EndpointNode(cable.name, 0)
                if segment == 0
                else CrossingNode(cable.passes[segment - 1].crossing)
            )
            head = (
                EndpointNode(cable.name, 1)
                if segment == len(cable.passes)
                else CrossingNode(cable.passes[segment].crossing)
            )
            assert depth_label(config, tail, (cable.name, segment), end=0) == labels[0]
            assert depth_label(config, head, (cable.name, segment), end=1) == labels[1]
            if tail == head:
                with pytest.raises(AmbiguousHalfEdgeError):
                    depth_label(config, tail, (cable.name, segment))
            else:
                assert depth_label(config, tail, (cable.name, segment)) == labels[0]
                assert depth_label(config, head, (cable.name, segment)) == labels[1]


@given(configurations())
def test_walk_cable_both_ways(config: Configuration) -> None:
    for cable in config.cables:
        forward = list(walk_cable(config, cable.name))
        backward = list(walk_cable(config, cable.name, from_end=1))
        assert backward == forward[::-1]
        assert [ref for _, ref, _ in forward] == [
            PassRef(cable.name, i) for i in range(len(cable.passes))
        ]
        assert [c for c, _, _ in forward] == [p.crossing for p in cable.passes]


def test_self_loops_are_kept_in_the_multigraph() -> None:
    double_kink = from_pass_sequences({"a": [("x", 0), ("x", 1), ("x", 2)]})
    graph = to_multigraph(double_kink)
    loops = [k for u, v, k in graph.edges(keys=True) if u == v]
    assert loops == [("a", 1), ("a", 2)]
    assert graph.degree(CrossingNode("x")) == 6
    assert edge_labels(double_kink, "a", 2) == (-1, -2)
    assert depth_label(double_kink, "x", ("a", 2), end=1) == -2


def test_positions_and_polylines() -> None:
    config = from_pass_sequences({"a": []}, end_positions=[((0.0, 0.0), (1.0, 0.0))])
    graph = to_multigraph(config)
    assert graph.nodes[EndpointNode("a", 1)]["position"] == (1.0, 0.0)
    assert "polyline" not in graph.edges[EndpointNode("a", 0), EndpointNode("a", 1), ("a", 0)]
