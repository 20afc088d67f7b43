"""The graph view of a configuration: a multigraph of endpoints and crossings with depth labels.

Vertices are the ``2n`` cable endpoints (:class:`EndpointNode`) and the crossings
(:class:`CrossingNode`); an edge is a cable segment between consecutive vertices along a cable,
keyed ``(cable, segment)`` (:class:`SegmentKey`), segment ``0`` starting at end 0. Every edge
*end* (half-edge) carries the depth label ``X(v, e)`` of DESIGN §2: ``+1`` at an endpoint and
for the top pass of a crossing, ``-d`` for the pass with ``d`` passes above it. Labels belong to
edge ends rather than edges because a kink (a self-loop) touches its crossing twice, possibly
with two different labels.

Everything here is derived from the configuration's pass sequences; nothing is stored twice.

Examples
--------
>>> from knotgraph import from_pass_sequences
>>> kink = from_pass_sequences({"a": [("x", 0), ("x", 1)]})
>>> g = to_multigraph(kink)
>>> sorted(g.degree(n) for n in g)
[1, 1, 4]
>>> edge_labels(kink, "a", 1)  # the self-loop: top pass out, bottom pass in
(1, -1)
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Literal, NamedTuple

import networkx as nx

from knotgraph._model import Configuration, PassRef
from knotgraph._moves import EndRef
from knotgraph.exceptions import AmbiguousHalfEdgeError, UnknownReferenceError

__all__ = [
    "CrossingNode",
    "EndpointNode",
    "SegmentKey",
    "Vertex",
    "depth_label",
    "edge_labels",
    "label_for_depth",
    "segment_vertices",
    "to_multigraph",
    "walk_cable",
]


EndpointNode = EndRef
"""A cable endpoint as a graph vertex: the same type as a move's :class:`~knotgraph.EndRef`."""


class CrossingNode(NamedTuple):
    """A crossing as a graph vertex, by its name."""

    name: str


class SegmentKey(NamedTuple):
    """An edge of the graph view: a cable and the index of its segment (0 = at end 0).

    A cable with ``m`` passes has ``m + 1`` segments; segment ``i`` runs from the vertex before
    pass ``i`` (end 0 for ``i = 0``) to pass ``i`` (end 1 for ``i = m``). A plain tuple
    ``(cable, segment)`` compares and hashes equal, so either may be used as a key.
    """

    cable: str
    segment: int


Vertex = EndpointNode | CrossingNode
"""A vertex of the graph view."""


def label_for_depth(depth: int) -> int:
    """Return the depth label of a pass at `depth` (0 = top): ``+1`` for the top, else ``-depth``.

    Examples
    --------
    >>> [label_for_depth(d) for d in range(4)]
    [1, -1, -2, -3]
    """
    return 1 if depth == 0 else -depth


def _check_segment(config: Configuration, cable: str, segment: int) -> int:
    """Return the number of passes of `cable`, checking that `segment` exists."""
    passes = len(config.cable(cable).passes)
    if not 0 <= segment <= passes:
        raise UnknownReferenceError(
            f"cable {cable!r} has {passes + 1} segments (0..{passes}); no segment {segment}"
        )
    return passes


def segment_vertices(config: Configuration, cable: str, segment: int) -> tuple[Vertex, Vertex]:
    """Return the two vertices of a segment: the one towards end 0, then the other.

    Raises
    ------
    UnknownReferenceError
        If the cable or the segment does not exist.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> segment_vertices(twist, "a", 0)
    (EndRef(cable='a', end=0), CrossingNode(name='x'))
    """
    passes = config.cable(cable).passes
    _check_segment(config, cable, segment)
    tail: Vertex = EndpointNode(cable, 0) if segment == 0 else CrossingNode(passes[segment - 1][0])
    head: Vertex = (
        EndpointNode(cable, 1) if segment == len(passes) else CrossingNode(passes[segment][0])
    )
    return tail, head


def edge_labels(config: Configuration, cable: str, segment: int) -> tuple[int, int]:
    """Return the depth labels of a segment's two ends: the end towards end 0, then the other.

    Raises
    ------
    UnknownReferenceError
        If the cable or the segment does not exist.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> [edge_labels(twist, "a", s) for s in range(3)]
    [(1, 1), (1, -1), (-1, 1)]
    """
    passes = config.cable(cable).passes
    _check_segment(config, cable, segment)
    tail = 1 if segment == 0 else label_for_depth(passes[segment - 1].depth)
    head = 1 if segment == len(passes) else label_for_depth(passes[segment].depth)
    return tail, head


def _as_vertex(vertex: Vertex | str) -> Vertex:
    if isinstance(vertex, EndpointNode | CrossingNode):
        return vertex
    if isinstance(vertex, str):
        return CrossingNode(vertex)
    raise UnknownReferenceError(
        f"{vertex!r} is not a vertex; use EndpointNode(cable, end) or CrossingNode(name)"
    )


def depth_label(
    config: Configuration,
    vertex: Vertex | str,
    edge: SegmentKey | tuple[str, int],
    *,
    end: Literal[0, 1] | None = None,
) -> int:
    """Return the depth label ``X(v, e)`` of the end of `edge` at `vertex`.

    Parameters
    ----------
    config : Configuration
        The configuration.
    vertex : EndpointNode, CrossingNode or str
        The vertex; a plain string names a crossing.
    edge : SegmentKey or (cable, segment)
        The edge.
    end : {0, 1}, optional
        Which end of the edge: ``0`` the end towards the cable's end 0, ``1`` the other. Required
        when the edge is a self-loop at `vertex` (its two ends are different half-edges with
        possibly different labels); otherwise optional, and checked against `vertex` if given.

    Returns
    -------
    int
        ``+1`` at an endpoint or for the top pass; ``-d`` for the pass with ``d`` passes above.

    Raises
    ------
    AmbiguousHalfEdgeError
        If `edge` is a self-loop at `vertex` and `end` is not given.
    UnknownReferenceError
        If the edge does not exist or is not incident to `vertex` (at `end`, if given).

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> kink = from_pass_sequences({"a": [("x", 0), ("x", 1)]})
    >>> depth_label(kink, EndpointNode("a", 0), ("a", 0))
    1
    >>> depth_label(kink, "x", ("a", 1), end=1)
    -1
    >>> depth_label(kink, "x", ("a", 1))
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.AmbiguousHalfEdgeError: segment 1 of cable 'a' is a self-loop at ...
    """
    node = _as_vertex(vertex)
    cable, segment = edge
    ends = segment_vertices(config, cable, segment)
    labels = edge_labels(config, cable, segment)
    if end is not None:
        if end not in (0, 1):
            raise UnknownReferenceError(f"end must be 0 or 1, not {end!r}")
        if ends[end] != node:
            raise UnknownReferenceError(
                f"end {end} of segment {segment} of cable {cable!r} is at {ends[end]}, not {node}"
            )
        return labels[end]
    if ends[0] == node and ends[1] == node:
        raise AmbiguousHalfEdgeError(
            f"segment {segment} of cable {cable!r} is a self-loop at crossing {node[0]!r}; pass "
            f"end=0 (the half-edge towards end 0, label {labels[0]}) or end=1 (label {labels[1]})"
        )
    if ends[0] == node:
        return labels[0]
    if ends[1] == node:
        return labels[1]
    raise UnknownReferenceError(
        f"segment {segment} of cable {cable!r} joins {ends[0]} and {ends[1]}, not {node}"
    )


def walk_cable(
    config: Configuration, cable: str, *, from_end: Literal[0, 1] = 0
) -> Iterator[tuple[str, PassRef, int]]:
    """Yield ``(crossing, pass, label)`` for each pass of `cable`, walking in from `from_end`.

    Raises
    ------
    UnknownReferenceError
        If there is no such cable.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> list(walk_cable(twist, "a", from_end=1))
    [('y', PassRef(cable='a', index=1), -1), ('x', PassRef(cable='a', index=0), 1)]
    """
    if from_end not in (0, 1):
        raise UnknownReferenceError(f"from_end must be 0 or 1, not {from_end!r}")
    passes = config.cable(cable).passes
    order = range(len(passes)) if from_end == 0 else range(len(passes) - 1, -1, -1)
    for index in order:
        crossing, depth = passes[index]
        yield crossing, PassRef(cable, index), label_for_depth(depth)


def to_multigraph(config: Configuration) -> nx.MultiGraph:  # type: ignore[type-arg]
    """Return the graph view of `config` as a networkx multigraph.

    Nodes are :class:`EndpointNode` and :class:`CrossingNode` values with attributes

    - ``kind``: ``"endpoint"`` or ``"crossing"``;
    - ``cable`` and ``end`` (endpoints); ``k`` (number of passes) and ``stack`` (the
      :class:`~knotgraph.PassRef` values top to bottom) for crossings;
    - ``position``: the workspace (x, y), only when the geometry gives it;
    - ``rotation``: for crossings, the counter-clockwise half-edges, only with a planar map.

    There is one edge per cable segment, keyed :class:`SegmentKey` ``(cable, segment)``, with
    attributes ``cable``, ``segment``, ``tail`` (the vertex towards the cable's end 0), ``head``
    (the other vertex), ``labels`` (the depth labels at ``tail`` and ``head``), ``passes`` (the
    :class:`~knotgraph.PassRef` at ``tail`` and ``head``, ``None`` at an endpoint) and, when
    known, ``polyline`` (from ``tail`` to ``head``). Parallel edges and self-loops are kept.
    The graph attribute ``planar`` says whether a planar map is known.

    Notes
    -----
    ``O(n + P)`` for ``n`` cables and ``P`` passes. The graph is a snapshot: it does not
    follow later changes (configurations are immutable anyway).

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> g = to_multigraph(twist)
    >>> g.number_of_nodes(), g.number_of_edges()
    (6, 6)
    >>> g.degree(CrossingNode("x"))
    4
    >>> g.edges[CrossingNode("x"), CrossingNode("y"), ("b", 1)]["labels"]
    (-1, 1)
    """
    graph: nx.MultiGraph = nx.MultiGraph(planar=config.planar_map is not None)  # type: ignore[type-arg]
    geometry = config.geometry
    for position, cable in enumerate(config.cables):
        for end in (0, 1):
            attrs: dict[str, object] = {"kind": "endpoint", "cable": cable.name, "end": end}
            if geometry is not None:
                attrs["position"] = geometry.ends[position][end]
            graph.add_node(EndpointNode(cable.name, end), **attrs)
    for name in config.crossing_names:
        stack = config.stack(name)
        attrs = {"kind": "crossing", "k": len(stack), "stack": stack}
        if geometry is not None and name in geometry.crossings:
            attrs["position"] = geometry.crossings[name]
        if config.planar_map is not None:
            attrs["rotation"] = config.planar_map[name]
        graph.add_node(CrossingNode(name), **attrs)
    for position, cable in enumerate(config.cables):
        polylines = geometry.edges[position] if geometry and geometry.edges else None
        count = len(cable.passes)
        for segment in range(count + 1):
            tail, head = segment_vertices(config, cable.name, segment)
            edge: dict[str, object] = {
                "cable": cable.name,
                "segment": segment,
                "tail": tail,
                "head": head,
                "labels": edge_labels(config, cable.name, segment),
                "passes": (
                    PassRef(cable.name, segment - 1) if segment > 0 else None,
                    PassRef(cable.name, segment) if segment < count else None,
                ),
            }
            if polylines is not None and polylines[segment] is not None:
                edge["polyline"] = polylines[segment]
            graph.add_edge(tail, head, key=SegmentKey(cable.name, segment), **edge)
    return graph
