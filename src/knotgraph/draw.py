"""Pictures of configurations, planned moves and whole traces (needs the ``plot`` extra).

Every function draws on a matplotlib :class:`~matplotlib.axes.Axes` (a new figure when `ax` is
``None``), returns the artists it made and never calls ``plt.show()``.

:func:`draw_configuration` is a short composition of *layers*, each a public function that can
also be used on its own (as networkx composes ``draw_networkx`` from ``draw_networkx_nodes``,
``_edges`` and ``_labels``). The layout is computed once, by :func:`layout_diagram`, and handed
to every layer:

1. :func:`layout_diagram`: where each endpoint, crossing and segment goes, and the frame;
2. :func:`frame_axes`: the axes limits, equal aspect, no ticks;
3. :func:`draw_workspace`: the workspace rectangle;
4. :func:`draw_strands`: the cables, broken by a gap at every under-pass;
5. :func:`draw_endpoints`: a dot per endpoint;
6. :func:`draw_crossings`: a ring per crossing, coloured by :func:`crossing_colours`;
7. :func:`draw_names`: ``cable:end`` beside each endpoint, and the crossing names;
8. :func:`draw_labels`: the depth labels ``X(v, e)``;
9. :func:`draw_legend`: the key to the ring colours.

How a configuration is drawn:

* each cable is drawn in its own colour along its geometry polylines; a segment without a
  polyline is a straight line between its vertices' known positions (bent when several such
  segments join the same two vertices, a loop when it is a kink); a configuration without
  geometry (or with a vertex whose position is unknown) gets a circular layout: crossings on a
  circle in order of first appearance, endpoints just outside it;
* at every crossing the top pass is drawn unbroken and each lower pass is broken by a *gap*, so
  a pass of depth ``d`` in a stack leaves a gap that grows with ``d``;
* every crossing gets a ring coloured by :func:`knotgraph.classify`: :data:`TRIVIAL_COLOUR` for
  a trivial crossing, :data:`NONTRIVIAL_COLOUR` for one the reduction keeps;
* endpoints are dots named ``cable:end``; with ``labels=True`` each half-edge carries its depth
  label ``X(v, e)``.

The panels of one :func:`draw_trace` share one frame, so the knot keeps its size from panel to
panel.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from knotgraph import from_pass_sequences
>>> from knotgraph.draw import draw_configuration
>>> overhand = from_pass_sequences(
...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
... )
>>> art = draw_configuration(overhand, labels=True)
>>> len(art.gaps), len(art.strands), len(art.labels)
(3, 4, 14)
>>> sorted(art.crossing_colours.items())
[('c1', '#2ca02c'), ('c2', '#d62728'), ('c3', '#d62728')]
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

from knotgraph._execute import Trace
from knotgraph._graph import CrossingNode, EndpointNode, SegmentKey, Vertex
from knotgraph._model import Bounds, Cable, Configuration, PassRef, Point
from knotgraph._moves import (
    ArmAction,
    CableExtraction,
    Done,
    EndRef,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._reduce import classify
from knotgraph.exceptions import InvalidArgumentError, MissingDependencyError

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle
    from matplotlib.text import Text

__all__ = [
    "CABLE_COLOURS",
    "NONTRIVIAL_COLOUR",
    "TRIVIAL_COLOUR",
    "ConfigurationArtists",
    "DiagramLayout",
    "MoveArtists",
    "TraceArtists",
    "crossing_colours",
    "draw_configuration",
    "draw_crossings",
    "draw_endpoints",
    "draw_labels",
    "draw_legend",
    "draw_move",
    "draw_names",
    "draw_strands",
    "draw_trace",
    "draw_workspace",
    "frame_axes",
    "layout_diagram",
]

#: Cable colours, in cable order (repeating); none of them is a crossing colour.
CABLE_COLOURS: tuple[str, ...] = (
    "#1f77b4",
    "#ff7f0e",
    "#9467bd",
    "#8c564b",
    "#17becf",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
)
#: Ring colour of a trivial crossing (one the reduction removes).
TRIVIAL_COLOUR = "#2ca02c"
#: Ring colour of a non-trivial crossing (one the reduction keeps).
NONTRIVIAL_COLOUR = "#d62728"
#: Ring colour when classification is switched off.
NEUTRAL_COLOUR = "#555555"

_MOVE_COLOUR = "#000000"
_PIN_COLOUR = "#6a3d9a"
_Frame = tuple[float, float, float, float]
"""What the axes show: ``(xmin, xmax, ymin, ymax)``."""
_AnyMove = Reidemeister | NodeDeletion | CableExtraction | Done


def _require_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError as err:  # pragma: no cover - exercised only without the extra
        raise MissingDependencyError("knotgraph.draw", "plot", "matplotlib") from err


def _new_axes(ax: Axes | None, figsize: tuple[float, float] = (5.0, 5.0)) -> Axes:
    _require_matplotlib()
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=figsize)
    return new


def _cable_colour(index: int) -> str:
    return CABLE_COLOURS[index % len(CABLE_COLOURS)]


def _ends(cable: Cable) -> tuple[EndpointNode, EndpointNode]:
    return EndpointNode(cable.name, 0), EndpointNode(cable.name, 1)


def _end_name(node: EndRef) -> str:
    return f"{node.cable}:{node.end}"


# -- results ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class DiagramLayout:
    """Where a configuration is drawn, computed once by :func:`layout_diagram` for every layer.

    Attributes
    ----------
    positions : dict
        Each vertex (:class:`~knotgraph.EndpointNode` or :class:`~knotgraph.CrossingNode`) to
        the (x, y) it is drawn at.
    segments : dict
        Each segment (:class:`~knotgraph.SegmentKey`) to its polyline, from its end-0 side.
    geometric : bool
        Whether the positions are the configuration's geometry (not the circular layout).
    bounds : Bounds or None
        The workspace rectangle to draw (``None`` without one, or when it is hidden).
    frame : tuple of float
        What the axes show, ``(xmin, xmax, ymin, ymax)``: everything above with a margin.
    scale : float
        The diagram's extent (sizes gaps, arrows and ticks).
    """

    positions: dict[Vertex, Point]
    segments: dict[SegmentKey, list[Point]]
    geometric: bool
    bounds: Bounds | None
    frame: _Frame
    scale: float

    def __repr__(self) -> str:
        x0, x1, y0, y1 = self.frame
        kind = "geometric" if self.geometric else "circular"
        return (
            f"DiagramLayout({len(self.positions)} vertices, {len(self.segments)} segments, "
            f"{kind}, frame=({x0:.3g}, {x1:.3g}, {y0:.3g}, {y1:.3g}))"
        )


@dataclass
class ConfigurationArtists:
    """The artists :func:`draw_configuration` made, grouped by what they show.

    Attributes
    ----------
    ax : Axes
        The axes drawn on.
    layout : DiagramLayout
        Where everything was drawn.
    strands : list of Line2D
        One line per unbroken piece of cable: a cable with ``u`` under-passes is ``u + 1``
        strands.
    gaps : list of PassRef
        The passes at which a strand was broken (every pass that is not on top).
    crossings : dict
        Crossing name to its ring (a ``Line2D`` marker).
    crossing_colours : dict
        Crossing name to its ring colour.
    endpoints : list of Line2D
        One dot per endpoint.
    texts : list of Text
        Endpoint and crossing names.
    labels : list of Text
        The depth labels ``X(v, e)`` (empty unless ``labels=True``), two per segment.
    """

    ax: Axes
    layout: DiagramLayout
    strands: list[Line2D] = field(default_factory=list)
    gaps: list[PassRef] = field(default_factory=list)
    crossings: dict[str, Line2D] = field(default_factory=dict)
    crossing_colours: dict[str, str] = field(default_factory=dict)
    endpoints: list[Line2D] = field(default_factory=list)
    texts: list[Text] = field(default_factory=list)
    labels: list[Text] = field(default_factory=list)

    @property
    def positions(self) -> dict[Vertex, Point]:
        """Where each vertex was drawn (:attr:`DiagramLayout.positions`)."""
        return self.layout.positions

    @property
    def segments(self) -> dict[SegmentKey, list[Point]]:
        """Each segment's polyline (:attr:`DiagramLayout.segments`)."""
        return self.layout.segments

    @property
    def scale(self) -> float:
        """The diagram's extent (:attr:`DiagramLayout.scale`)."""
        return self.layout.scale

    @property
    def artists(self) -> list[Artist]:
        """Every artist made, in one list."""
        out: list[Artist] = [*self.strands, *self.crossings.values(), *self.endpoints]
        return [*out, *self.texts, *self.labels]


@dataclass
class MoveArtists:
    """The artists :func:`draw_move` made on top of its configuration.

    Attributes
    ----------
    configuration : ConfigurationArtists
        The configuration underneath.
    arrows : list of Artist
        One arrow per arm motion (dx, dy) that is not zero.
    markers : list of Line2D
        Grasp, hold and soft-pin markers.
    jaw_ticks : list of Line2D
        One short tick per arm along its jaw angle (only when the move has an action).
    texts : list of Text
        Marker names and the title.
    """

    configuration: ConfigurationArtists
    arrows: list[Artist] = field(default_factory=list)
    markers: list[Line2D] = field(default_factory=list)
    jaw_ticks: list[Line2D] = field(default_factory=list)
    texts: list[Text] = field(default_factory=list)

    @property
    def ax(self) -> Axes:
        """The axes drawn on."""
        return self.configuration.ax


@dataclass
class TraceArtists:
    """The figure of :func:`draw_trace` and one :class:`MoveArtists` per panel."""

    figure: Figure
    panels: list[MoveArtists]


# -- geometry helpers -------------------------------------------------------------------------


def _length(line: Sequence[Point]) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(line))


def _trim_start(line: list[Point], amount: float) -> list[Point]:
    """Drop the first `amount` of arc length from `line`."""
    if amount <= 0:
        return line
    for i in range(len(line) - 1):
        a, b = line[i], line[i + 1]
        step = math.dist(a, b)
        if step >= amount and step > 0:
            t = amount / step
            return [(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), *line[i + 1 :]]
        amount -= step
    return line[-1:]


def _trim(line: list[Point], start: float, end: float) -> list[Point]:
    total = _length(line)
    if total <= 0:
        return line
    budget = 0.9 * total
    if start + end > budget:
        factor = budget / (start + end)
        start, end = start * factor, end * factor
    line = _trim_start(line, start)
    return _trim_start(line[::-1], end)[::-1]


def _point_at(line: Sequence[Point], distance: float) -> tuple[Point, Point]:
    """The point `distance` along `line` (clamped to its middle) and the unit tangent there."""
    total = _length(line)
    want = min(distance, total / 2)
    for a, b in itertools.pairwise(line):
        step = math.dist(a, b)
        if step > 0 and want <= step:
            t = want / step
            tangent = ((b[0] - a[0]) / step, (b[1] - a[1]) / step)
            return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), tangent
        want -= step
    return line[-1], (1.0, 0.0)


def _bezier(p0: Point, p1: Point, p2: Point, p3: Point, n: int = 24) -> list[Point]:
    out = []
    for i in range(n + 1):
        t = i / n
        u = 1 - t
        out.append(
            (
                u**3 * p0[0] + 3 * u * u * t * p1[0] + 3 * u * t * t * p2[0] + t**3 * p3[0],
                u**3 * p0[1] + 3 * u * u * t * p1[1] + 3 * u * t * t * p2[1] + t**3 * p3[1],
            )
        )
    return out


def _rotate(v: Point, angle: float) -> Point:
    c, s = math.cos(angle), math.sin(angle)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


# -- layout -----------------------------------------------------------------------------------


def _vertices(config: Configuration, cable: int) -> list[Vertex]:
    c = config.cables[cable]
    start, end = _ends(c)
    return [start, *(CrossingNode(p.crossing) for p in c.passes), end]


def _rank(vertex: Vertex) -> tuple[int, str, int]:
    """A total order of vertices: endpoints (by cable, end) before crossings (by name)."""
    if isinstance(vertex, CrossingNode):
        return (1, vertex.name, 0)
    return (0, vertex.cable, vertex.end)


def _known_positions(config: Configuration) -> dict[Vertex, Point] | None:
    """Vertex positions from the geometry, or ``None`` when some needed one is missing."""
    geometry = config.geometry
    if geometry is None:
        return None
    positions: dict[Vertex, Point] = {}
    for cable, (e0, e1) in zip(config.cables, geometry.ends, strict=True):
        start, end = _ends(cable)
        positions[start] = e0
        positions[end] = e1
    for name in config.crossing_names:
        if name not in geometry.crossings:
            return None
        positions[CrossingNode(name)] = geometry.crossings[name]
    return positions


def _circular_positions(config: Configuration) -> dict[Vertex, Point]:
    positions: dict[Vertex, Point] = {}
    names = config.crossing_names
    m = len(names)
    for i, name in enumerate(names):
        angle = math.pi / 2 - 2 * math.pi * i / max(m, 1)
        positions[CrossingNode(name)] = (math.cos(angle), math.sin(angle)) if m > 1 else (0.0, 0.0)
    free = 0
    used: dict[str, int] = {}
    for cable in config.cables:
        start, end = _ends(cable)
        if not cable.passes:
            y = -1.6 - 0.35 * free if m else -0.35 * free
            positions[start] = (-0.8, y)
            positions[end] = (0.8, y)
            free += 1
            continue
        for node, neighbour in (
            (start, cable.passes[0].crossing),
            (end, cable.passes[-1].crossing),
        ):
            centre = positions[CrossingNode(neighbour)]
            count = used.get(neighbour, 0)
            used[neighbour] = count + 1
            base = math.atan2(centre[1], centre[0]) if m > 1 else math.pi
            angle = base + (0.28 if count % 2 == 0 else -0.28) * (1 + count // 2)
            if m > 1:  # just outside the circle, beside the crossing
                where = (1.55 * math.cos(angle), 1.55 * math.sin(angle))
            else:
                where = (centre[0] + 0.9 * math.cos(angle), centre[1] + 0.9 * math.sin(angle))
            positions[node] = where
    return positions


def _place(
    config: Configuration,
) -> tuple[dict[Vertex, Point], dict[SegmentKey, list[Point]], bool]:
    """Vertex positions, one polyline per segment, and whether the positions are the geometry's."""
    positions = _known_positions(config)
    if positions is None or config.geometry is None:
        positions = _circular_positions(config)
        return positions, _smooth_segments(config, positions), False
    polylines: dict[SegmentKey, list[Point]] = {}
    missing: list[tuple[SegmentKey, Vertex, Vertex]] = []
    edges = config.geometry.edges
    for ci, cable in enumerate(config.cables):
        verts = _vertices(config, ci)
        for s in range(len(cable.passes) + 1):
            line = edges[ci][s] if edges is not None else None
            if line is not None:
                polylines[SegmentKey(cable.name, s)] = [tuple(p) for p in line]  # type: ignore[misc]
            else:
                missing.append((SegmentKey(cable.name, s), verts[s], verts[s + 1]))
    polylines.update(_fallback_segments(positions, missing))
    return positions, polylines, True


def _fallback_segments(
    positions: dict[Vertex, Point], missing: list[tuple[SegmentKey, Vertex, Vertex]]
) -> dict[SegmentKey, list[Point]]:
    """Segments without a polyline: straight, bent when parallel, a loop for a kink."""
    xs = [p[0] for p in positions.values()] or [0.0]
    ys = [p[1] for p in positions.values()] or [0.0]
    scale = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    centre = ((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2)
    seen: dict[tuple[Vertex, Vertex], int] = {}
    out: dict[SegmentKey, list[Point]] = {}
    for key, u, v in missing:
        ordered = _rank(u) <= _rank(v)
        pair = (u, v) if ordered else (v, u)
        count = seen.get(pair, 0)
        seen[pair] = count + 1
        a, b = positions[u], positions[v]
        if u == v:
            out[key] = _loop(a, centre, scale, count)
            continue
        if count == 0:
            out[key] = [a, b]
            continue
        first, second = (a, b) if ordered else (b, a)
        dx, dy = second[0] - first[0], second[1] - first[1]
        norm = math.hypot(dx, dy) or 1.0
        bend = 0.22 * ((count + 1) // 2) * (1 if count % 2 else -1)
        normal = (-dy / norm * bend * norm, dx / norm * bend * norm)
        c1 = (a[0] + (b[0] - a[0]) / 3 + normal[0], a[1] + (b[1] - a[1]) / 3 + normal[1])
        c2 = (a[0] + 2 * (b[0] - a[0]) / 3 + normal[0], a[1] + 2 * (b[1] - a[1]) / 3 + normal[1])
        out[key] = _bezier(a, c1, c2, b)
    return out


def _pass_directions(config: Configuration, positions: dict[Vertex, Point]) -> dict[PassRef, float]:
    """A direction (radians, side 0 to side 1) for each pass, spread evenly around its crossing.

    Each pass wants to run from its previous vertex towards its next; the passes of a crossing
    get directions ``pi / k`` apart, rotated to fit those wishes best.
    """
    wishes: dict[str, list[tuple[PassRef, float]]] = {}
    for ci, cable in enumerate(config.cables):
        verts = _vertices(config, ci)
        for index, p in enumerate(cable.passes):
            a, b = positions[verts[index]], positions[verts[index + 2]]
            angle = math.atan2(b[1] - a[1], b[0] - a[0]) if a != b else 0.0
            wishes.setdefault(p.crossing, []).append((PassRef(cable.name, index), angle))
    out: dict[PassRef, float] = {}
    for items in wishes.values():
        k = len(items)
        ranked = sorted(items, key=lambda item: item[1] % math.pi)
        # Best common rotation (mod pi) by the doubled-angle mean of the residuals.
        sx = sum(math.cos(2 * (w - math.pi * r / k)) for r, (_, w) in enumerate(ranked))
        sy = sum(math.sin(2 * (w - math.pi * r / k)) for r, (_, w) in enumerate(ranked))
        base = math.atan2(sy, sx) / 2
        for r, (ref, wish) in enumerate(ranked):
            angle = base + math.pi * r / k
            out[ref] = angle if math.cos(angle - wish) >= 0 else angle + math.pi
    return out


def _smooth_segments(
    config: Configuration, positions: dict[Vertex, Point]
) -> dict[SegmentKey, list[Point]]:
    """Bezier segments that leave and enter each crossing along their pass's direction."""
    directions = _pass_directions(config, positions)
    polylines: dict[SegmentKey, list[Point]] = {}
    for ci, cable in enumerate(config.cables):
        verts = _vertices(config, ci)
        n = len(cable.passes)
        for s in range(n + 1):
            a, b = positions[verts[s]], positions[verts[s + 1]]
            reach = 0.45 * math.dist(a, b) if a != b else 0.7
            reach = max(reach, 0.35)
            if s > 0:  # leave the crossing forwards along pass s - 1
                t = directions[PassRef(cable.name, s - 1)]
                c1 = (a[0] + reach * math.cos(t), a[1] + reach * math.sin(t))
            else:
                c1 = (a[0] + (b[0] - a[0]) / 3, a[1] + (b[1] - a[1]) / 3)
            if s < n:  # enter the crossing forwards along pass s
                t = directions[PassRef(cable.name, s)]
                c2 = (b[0] - reach * math.cos(t), b[1] - reach * math.sin(t))
            else:
                c2 = (b[0] + (a[0] - b[0]) / 3, b[1] + (a[1] - b[1]) / 3)
            polylines[SegmentKey(cable.name, s)] = _bezier(a, c1, c2, b, 32)
    return polylines


def _loop(p: Point, centre: Point, scale: float, count: int) -> list[Point]:
    out = (p[0] - centre[0], p[1] - centre[1])
    norm = math.hypot(*out)
    direction = (out[0] / norm, out[1] / norm) if norm > 1e-12 else (0.0, 1.0)
    direction = _rotate(direction, 0.9 * count * (1 if count % 2 else -1))
    size = 0.3 * scale
    left = _rotate(direction, 0.6)
    right = _rotate(direction, -0.6)
    c1 = (p[0] + size * left[0], p[1] + size * left[1])
    c2 = (p[0] + size * right[0], p[1] + size * right[1])
    return _bezier(p, c1, c2, p)


def layout_diagram(config: Configuration, *, show_bounds: bool = True) -> DiagramLayout:
    """Lay `config` out for drawing: each vertex's position, each segment's polyline, the frame.

    The positions and polylines are the geometry's where it has them; a configuration without
    geometry (or with a crossing whose position is unknown) gets the circular layout described
    in :mod:`knotgraph.draw`. Nothing is drawn.

    Parameters
    ----------
    config : Configuration
        What to lay out.
    show_bounds : bool, default True
        Keep the geometry's workspace bounds (they widen the frame and
        :func:`draw_workspace` draws them).

    Returns
    -------
    DiagramLayout

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> layout = layout_diagram(twist)
    >>> layout.geometric, len(layout.positions), len(layout.segments)
    (False, 6, 6)
    >>> list(layout.positions)[:3]
    [CrossingNode(name='x'), CrossingNode(name='y'), EndRef(cable='a', end=0)]
    >>> layout
    DiagramLayout(6 vertices, 6 segments, circular, frame=(-0.786, 0.786, -1.85, 1.85))
    """
    positions, segments, geometric = _place(config)
    points = [p for line in segments.values() for p in line] + list(positions.values())
    bounds = config.geometry.bounds if config.geometry is not None and geometric else None
    if not show_bounds:
        bounds = None
    if bounds is not None:
        points += [(bounds.xmin, bounds.ymin), (bounds.xmax, bounds.ymax)]
    xs = [p[0] for p in points] or [0.0]
    ys = [p[1] for p in points] or [0.0]
    scale = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    margin = 0.12 * scale
    frame = (min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin)
    return DiagramLayout(positions, segments, geometric, bounds, frame, scale)


def frame_axes(layout: DiagramLayout, *, ax: Axes | None = None) -> Axes:
    """Show `layout`'s frame on `ax`: its limits, equal aspect, no ticks and no spines.

    Parameters
    ----------
    layout : DiagramLayout
        From :func:`layout_diagram`.
    ax : Axes, optional
        Where; a new figure when ``None``.

    Returns
    -------
    Axes
        `ax`, or the new axes.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> layout = layout_diagram(from_pass_sequences({"a": [("x", 0), ("x", 1)]}))
    >>> ax = frame_axes(layout)
    >>> ax.get_xlim() == layout.frame[:2], ax.get_aspect()
    (True, 1.0)
    """
    ax = _new_axes(ax)
    _set_limits(ax, layout.frame)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    return ax


def _set_limits(ax: Axes, frame: _Frame) -> None:
    ax.set_xlim(frame[0], frame[1])
    ax.set_ylim(frame[2], frame[3])


def _layer(
    config: Configuration, layout: DiagramLayout | None, ax: Axes | None
) -> tuple[DiagramLayout, Axes]:
    """A layer's layout (`config`'s own by default) and axes (a new one, framed, by default)."""
    if layout is None:
        layout = layout_diagram(config)
    return layout, (frame_axes(layout) if ax is None else ax)


def _data_per_point(ax: Axes, frame: _Frame) -> float:
    """Data units per typographic point when `ax` shows `frame` (equal aspect)."""
    size = ax.get_figure(root=True).get_size_inches()  # type: ignore[union-attr]
    box = ax.get_position()
    width = box.width * size[0] * 72
    height = box.height * size[1] * 72
    x0, x1, y0, y1 = frame
    return float(max(abs(x1 - x0) / max(width, 1e-9), abs(y1 - y0) / max(height, 1e-9)))


def _gap_for(depth: int, half_gap: float) -> float:
    return 0.0 if depth == 0 else half_gap * (1 + 0.6 * (depth - 1))


def draw_workspace(
    config: Configuration, layout: DiagramLayout | None = None, *, ax: Axes | None = None
) -> Rectangle | None:
    """Draw the workspace rectangle of `config`'s geometry, dotted grey, behind everything.

    Parameters
    ----------
    config : Configuration
        What is drawn.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default); its
        :attr:`~DiagramLayout.bounds` are drawn.
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.

    Returns
    -------
    Rectangle or None
        The rectangle, or ``None`` when there are no bounds to draw.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import Configuration, Geometry, from_pass_sequences
    >>> cross = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]})
    >>> geometry = Geometry(
    ...     ends=(((0.0, 0.0), (0.2, 0.0)), ((0.1, -0.1), (0.1, 0.1))),
    ...     crossings={"x": (0.1, 0.0)},
    ...     bounds=(-0.1, -0.2, 0.3, 0.2),
    ... )
    >>> placed = Configuration(cables=cross.cables, geometry=geometry)
    >>> draw_workspace(placed).get_width(), draw_workspace(cross)
    (0.4, None)
    """
    layout, ax = _layer(config, layout, ax)
    bounds = layout.bounds
    if bounds is None:
        return None
    from matplotlib.patches import Rectangle

    rectangle = Rectangle(
        (bounds.xmin, bounds.ymin),
        bounds.xmax - bounds.xmin,
        bounds.ymax - bounds.ymin,
        fill=False,
        linestyle=":",
        edgecolor="#aaaaaa",
        linewidth=1.0,
        zorder=0,
    )
    ax.add_patch(rectangle)
    return rectangle


def _pieces(
    cable: Cable, segments: dict[SegmentKey, list[Point]], half_gap: float
) -> list[list[Point]]:
    """The unbroken pieces of `cable`: its segments joined, cut at every pass not on top."""
    pieces: list[list[Point]] = [[]]
    for s in range(len(cable.passes) + 1):
        start_depth = cable.passes[s - 1].depth if s > 0 else 0
        end_depth = cable.passes[s].depth if s < len(cable.passes) else 0
        line = _trim(
            segments[SegmentKey(cable.name, s)],
            _gap_for(start_depth, half_gap),
            _gap_for(end_depth, half_gap),
        )
        if start_depth > 0:
            pieces.append([])
        current = pieces[-1]
        current.extend(line[1:] if current and current[-1] == line[0] else line)
    return pieces


def _gaps(config: Configuration) -> list[PassRef]:
    """Every pass that is not on top, in cable order: where a strand is broken."""
    return [ref for ref, p in config.iter_passes() if p.depth > 0]


def draw_strands(
    config: Configuration,
    layout: DiagramLayout | None = None,
    *,
    ax: Axes | None = None,
    linewidth: float = 2.5,
    gap: float = 5.0,
) -> list[Line2D]:
    """Draw every cable in its colour, broken by a gap at each pass that is not on top.

    Parameters
    ----------
    config : Configuration
        What to draw.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default).
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.
    linewidth : float, default 2.5
        Cable line width in points.
    gap : float, default 5.0
        Half-width in points (on axes showing `layout`'s frame) of the gap at an under-pass; a
        pass at depth ``d`` leaves a gap ``1 + 0.6 (d - 1)`` times as wide (never more than
        most of its segment).

    Returns
    -------
    list of Line2D
        One line per unbroken piece, cable by cable from end 0: ``u + 1`` for a cable with
        ``u`` under-passes.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> len(draw_strands(twist))
    4
    """
    layout, ax = _layer(config, layout, ax)
    half_gap = gap * _data_per_point(ax, layout.frame)
    strands: list[Line2D] = []
    for ci, cable in enumerate(config.cables):
        for piece in _pieces(cable, layout.segments, half_gap):
            (strand,) = ax.plot(
                [p[0] for p in piece],
                [p[1] for p in piece],
                color=_cable_colour(ci),
                linewidth=linewidth,
                solid_capstyle="butt",
                zorder=2,
            )
            strands.append(strand)
    return strands


def draw_endpoints(
    config: Configuration, layout: DiagramLayout | None = None, *, ax: Axes | None = None
) -> dict[EndpointNode, Line2D]:
    """Draw a dot in its cable's colour at every endpoint.

    Parameters
    ----------
    config : Configuration
        What to draw.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default).
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.

    Returns
    -------
    dict
        Each endpoint (:class:`~knotgraph.EndpointNode`) to its dot, in cable order.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import EndpointNode, from_pass_sequences
    >>> dots = draw_endpoints(from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}))
    >>> list(dots)[:2]
    [EndRef(cable='a', end=0), EndRef(cable='a', end=1)]
    """
    layout, ax = _layer(config, layout, ax)
    dots: dict[EndpointNode, Line2D] = {}
    for ci, cable in enumerate(config.cables):
        for node in _ends(cable):
            where = layout.positions[node]
            (dots[node],) = ax.plot(
                [where[0]],
                [where[1]],
                "o",
                color=_cable_colour(ci),
                markersize=6,
                markeredgecolor="black",
                markeredgewidth=0.6,
                zorder=4,
            )
    return dots


def crossing_colours(config: Configuration, *, classification: bool = True) -> dict[str, str]:
    """The ring colour of each crossing: by :func:`knotgraph.classify`, or all neutral.

    Parameters
    ----------
    config : Configuration
        Whose crossings.
    classification : bool, default True
        :data:`TRIVIAL_COLOUR` / :data:`NONTRIVIAL_COLOUR` by the classification; every
        crossing ``NEUTRAL_COLOUR`` when ``False``.

    Returns
    -------
    dict
        Crossing name to colour, in the configuration's crossing order.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> crossing_colours(from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}))
    {'x': '#2ca02c'}
    """
    if not classification:
        return dict.fromkeys(config.crossing_names, NEUTRAL_COLOUR)
    trivial = set(classify(config).trivial_crossings) if config.crossing_count else set()
    return {
        name: TRIVIAL_COLOUR if name in trivial else NONTRIVIAL_COLOUR
        for name in config.crossing_names
    }


def draw_crossings(
    config: Configuration,
    layout: DiagramLayout | None = None,
    *,
    ax: Axes | None = None,
    colours: Mapping[str, str] | None = None,
) -> dict[str, Line2D]:
    """Draw a translucent ring at every crossing, behind the cables.

    Parameters
    ----------
    config : Configuration
        What to draw.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default).
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.
    colours : mapping, optional
        Crossing name to ring colour; :func:`crossing_colours` by default.

    Returns
    -------
    dict
        Crossing name to its ring (a ``Line2D`` marker).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> rings = draw_crossings(from_pass_sequences({"a": [("x", 0), ("x", 1)]}))
    >>> rings["x"].get_markeredgecolor()
    '#2ca02c'
    """
    layout, ax = _layer(config, layout, ax)
    colours = crossing_colours(config) if colours is None else colours
    from matplotlib.colors import to_rgba

    rings: dict[str, Line2D] = {}
    for name in config.crossing_names:
        where = layout.positions[CrossingNode(name)]
        (rings[name],) = ax.plot(
            [where[0]],
            [where[1]],
            "o",
            markersize=15,
            markerfacecolor=to_rgba(colours[name], 0.25),
            markeredgecolor=colours[name],
            markeredgewidth=1.2,
            zorder=1,
        )
    return rings


def _name_text(ax: Axes, layout: DiagramLayout, cable: Cable, node: EndpointNode) -> Text:
    last = len(cable.passes)
    line = layout.segments[SegmentKey(cable.name, 0 if node.end == 0 else last)]
    line = line if node.end == 0 else line[::-1]
    _, tangent = _point_at(line, 0.02 * layout.scale)
    # Write the name behind the end, away from the cable.
    offset = (-tangent[0] * 14, -tangent[1] * 14)
    return ax.annotate(
        _end_name(node),
        layout.positions[node],
        xytext=offset,
        textcoords="offset points",
        fontsize=8,
        ha="center",
        va="center",
        zorder=5,
    )


def draw_names(
    config: Configuration,
    layout: DiagramLayout | None = None,
    *,
    ax: Axes | None = None,
    endpoints: bool = True,
    crossings: bool = True,
    colours: Mapping[str, str] | None = None,
) -> list[Text]:
    """Write ``cable:end`` behind each endpoint and each crossing's name beside its ring.

    Parameters
    ----------
    config : Configuration
        What to draw.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default).
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.
    endpoints, crossings : bool, default True
        Which names to write.
    colours : mapping, optional
        Crossing name to the colour of its name; :func:`crossing_colours` by default.

    Returns
    -------
    list of Text
        The endpoint names (cable by cable, end 0 first), then the crossing names.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> names = draw_names(from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}))
    >>> [t.get_text() for t in names]
    ['a:0', 'a:1', 'b:0', 'b:1', 'x']
    """
    layout, ax = _layer(config, layout, ax)
    texts: list[Text] = []
    if endpoints:
        for cable in config.cables:
            texts += [_name_text(ax, layout, cable, node) for node in _ends(cable)]
    if crossings:
        colours = crossing_colours(config) if colours is None else colours
        for name in config.crossing_names:
            text = ax.annotate(
                name,
                layout.positions[CrossingNode(name)],
                xytext=(8, 8),
                textcoords="offset points",
                fontsize=7,
                color=colours[name],
                zorder=5,
            )
            texts.append(text)
    return texts


def draw_labels(
    config: Configuration,
    layout: DiagramLayout | None = None,
    *,
    ax: Axes | None = None,
    gap: float = 5.0,
) -> list[Text]:
    """Write the depth label ``X(v, e)`` at both ends of every segment, in its cable's colour.

    ``+1`` at endpoints and top passes, ``-d`` for a pass with ``d`` passes above it
    (:func:`knotgraph.edge_labels`).

    Parameters
    ----------
    config : Configuration
        What to draw.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (``config``'s own by default).
    ax : Axes, optional
        Where to draw; a new figure, framed to `layout`, when ``None``.
    gap : float, default 5.0
        The gap of :func:`draw_strands`; a label sits 2.4 gaps along its segment.

    Returns
    -------
    list of Text
        Two labels per segment, segment by segment along each cable.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> labels = draw_labels(from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]}))
    >>> [t.get_text() for t in labels]
    ['+1', '+1', '+1', '+1', '+1', '-1', '-1', '+1']
    """
    from knotgraph._graph import edge_labels

    layout, ax = _layer(config, layout, ax)
    half_gap = gap * _data_per_point(ax, layout.frame)
    texts: list[Text] = []
    for ci, cable in enumerate(config.cables):
        for s in range(len(cable.passes) + 1):
            line = layout.segments[SegmentKey(cable.name, s)]
            for end, value in enumerate(edge_labels(config, cable.name, s)):
                walk = line if end == 0 else line[::-1]
                point, tangent = _point_at(walk, 2.4 * half_gap)
                normal = (-tangent[1], tangent[0])
                text = ax.annotate(
                    f"{value:+d}",
                    point,
                    xytext=(normal[0] * 7, normal[1] * 7),
                    textcoords="offset points",
                    fontsize=6,
                    color=_cable_colour(ci),
                    ha="center",
                    va="center",
                    zorder=6,
                )
                texts.append(text)
    return texts


def draw_legend(*, ax: Axes | None = None) -> Legend:
    """Add the key to the crossing rings: non-trivial (red) and trivial (green).

    Parameters
    ----------
    ax : Axes, optional
        Where; a new figure when ``None``.

    Returns
    -------
    Legend

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> [t.get_text() for t in draw_legend().get_texts()]
    ['non-trivial', 'trivial']
    """
    ax = _new_axes(ax)
    from matplotlib.colors import to_rgba
    from matplotlib.lines import Line2D as _Line

    handles = [
        _Line(
            [],
            [],
            marker="o",
            linestyle="",
            markerfacecolor=to_rgba(c, 0.25),
            markeredgecolor=c,
            markersize=9,
        )
        for c in (NONTRIVIAL_COLOUR, TRIVIAL_COLOUR)
    ]
    return ax.legend(handles, ["non-trivial", "trivial"], loc="best", fontsize=7, frameon=False)


# -- draw_configuration -----------------------------------------------------------------------


def draw_configuration(
    config: Configuration,
    *,
    ax: Axes | None = None,
    layout: DiagramLayout | None = None,
    labels: bool = False,
    classification: bool = True,
    crossing_names: bool = True,
    endpoint_names: bool = True,
    legend: bool = True,
    show_bounds: bool = True,
    linewidth: float = 2.5,
    gap: float = 5.0,
    title: str | None = None,
) -> ConfigurationArtists:
    """Draw `config` as a knot diagram with gaps at its under-passes: every layer, in order.

    Parameters
    ----------
    config : Configuration
        What to draw.
    ax : Axes, optional
        Where to draw; a new figure when ``None``.
    layout : DiagramLayout, optional
        From :func:`layout_diagram` (by default ``config``'s own, with `show_bounds`); give one
        to draw several configurations in one frame.
    labels : bool, default False
        Write the depth labels (:func:`draw_labels`).
    classification : bool, default True
        Colour each crossing's ring by :func:`knotgraph.classify` (:func:`crossing_colours`).
    crossing_names, endpoint_names : bool, default True
        Write crossing names, and ``cable:end`` beside each endpoint (:func:`draw_names`).
    legend : bool, default True
        Add the key to the ring colours (:func:`draw_legend`) when `classification` is on.
    show_bounds : bool, default True
        Draw the workspace rectangle when the geometry has bounds (:func:`draw_workspace`).
    linewidth, gap : float
        Cable width and gap half-width in points (:func:`draw_strands`).
    title : str, optional
        The axes title.

    Returns
    -------
    ConfigurationArtists
        The strands, gaps, crossing rings and their colours, endpoints, names and labels.

    Raises
    ------
    MissingDependencyError
        Without matplotlib.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> art = draw_configuration(twist)
    >>> len(art.strands), [tuple(g) for g in art.gaps]
    (4, [('a', 1), ('b', 0)])
    """
    ax = _new_axes(ax)
    layout = layout_diagram(config, show_bounds=show_bounds) if layout is None else layout
    if show_bounds:
        draw_workspace(config, layout, ax=ax)
    frame_axes(layout, ax=ax)
    colours = crossing_colours(config, classification=classification)
    art = ConfigurationArtists(ax=ax, layout=layout, gaps=_gaps(config), crossing_colours=colours)
    art.strands = draw_strands(config, layout, ax=ax, linewidth=linewidth, gap=gap)
    art.endpoints = list(draw_endpoints(config, layout, ax=ax).values())
    art.crossings = draw_crossings(config, layout, ax=ax, colours=colours)
    art.texts = draw_names(
        config, layout, ax=ax, endpoints=endpoint_names, crossings=crossing_names, colours=colours
    )
    art.labels = draw_labels(config, layout, ax=ax, gap=gap) if labels else []
    if classification and legend and config.crossing_count:
        draw_legend(ax=ax)
    if title is not None:
        ax.set_title(title, fontsize=9)
    return art


# -- draw_move --------------------------------------------------------------------------------


class _Mark(NamedTuple):
    """One arm's marker in a move panel: where, its role, the motion's tip, the jaw angle."""

    where: Point
    role: str
    tip: Point | None = None
    theta: float | None = None


def _describe(move: _AnyMove) -> str:
    """A two-line description: the move, then its targets."""
    if isinstance(move, Reidemeister):
        return f"Reidemeister\npull {_end_name(move.right)} right, {_end_name(move.left)} left"
    if isinstance(move, NodeDeletion):
        return (
            f"Node Deletion at {move.crossing}\nundo {move.cable} pass {move.target.index} "
            f"from {_end_name(move.end)}"
        )
    if isinstance(move, CableExtraction):
        pin = f", pin {_end_name(move.pin_end)}" if move.pin_end else ""
        return f"Cable Extraction\npull {move.cable} out{pin}"
    return "Done\nno cable left"


def _role(move: Reidemeister | NodeDeletion | CableExtraction, arm: ArmAction, side: str) -> str:
    if not arm.grasp:
        return "soft pin"
    if isinstance(move, NodeDeletion):
        if move.hold_arm is not None:
            return "hold" if side == move.hold_arm else "pull"
        return "hold" if arm.dx == 0 and arm.dy == 0 else "pull"  # a move made without hold_arm
    if isinstance(move, Reidemeister):
        return "v_r" if side == "right" else "v_l"
    return "grasp"


def _marks(move: _AnyMove, layout: DiagramLayout) -> list[_Mark]:
    """What a panel shows of `move`: its arms' actions, or its graph targets on `layout`."""
    if isinstance(move, Done):
        return []
    if move.action is None:
        return _symbolic_marks(move, layout)
    arms = [("right", move.action.right), ("left", move.action.left)]
    if isinstance(move, CableExtraction) and move.pin_end is None:
        arms = arms[:1]  # no pin: the left arm's tuple is only a rest pose
    marks = []
    for side, arm in arms:
        moving = arm.dx != 0 or arm.dy != 0
        tip = (arm.x + arm.dx, arm.y + arm.dy) if moving else None
        marks.append(_Mark((arm.x, arm.y), _role(move, arm, side), tip, arm.theta))
    return marks


def _symbolic_marks(
    move: Reidemeister | NodeDeletion | CableExtraction, layout: DiagramLayout
) -> list[_Mark]:
    """Markers and direction arrows from the move's graph targets, on the drawn layout."""
    length = 0.2 * layout.scale

    def toward(where: Point, direction: Point) -> Point:
        return (where[0] + length * direction[0], where[1] + length * direction[1])

    if isinstance(move, Reidemeister):
        right, left = (
            layout.positions[move.right],
            layout.positions[move.left],
        )
        return [
            _Mark(right, "v_r", toward(right, (1.0, 0.0))),
            _Mark(left, "v_l", toward(left, (-1.0, 0.0))),
        ]
    if isinstance(move, CableExtraction):
        grasp = layout.positions[move.grasp_end]
        marks = [_Mark(grasp, "grasp", toward(grasp, (1.0, 0.0)))]
        if move.pin_end is not None:
            marks.append(_Mark(layout.positions[move.pin_end], "soft pin"))
        return marks
    centre = layout.positions[CrossingNode(move.crossing)]
    line = layout.segments[SegmentKey(move.cable, move.pull_segment)]
    if move.pull_segment == move.target.index:
        line = line[::-1]  # walk the pull segment away from the crossing
    grasp, _ = _point_at(line, 0.12 * layout.scale)
    away = (grasp[0] - centre[0], grasp[1] - centre[1])
    norm = math.hypot(*away) or 1.0
    return [
        _Mark(centre, "hold"),
        _Mark(grasp, "pull", toward(grasp, (away[0] / norm, away[1] / norm))),
    ]


def _move_frame(layout: DiagramLayout, marks: Sequence[_Mark]) -> _Frame:
    """`layout`'s frame grown to hold every mark and arrow tip, with a small pad."""
    points = [p for mark in marks for p in (mark.where, mark.tip) if p is not None]
    if not points:
        return layout.frame
    x0, x1, y0, y1 = layout.frame
    xs = [p[0] for p in points] + [x0, x1]
    ys = [p[1] for p in points] + [y0, y1]
    pad = 0.04 * layout.scale
    return (min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad)


def draw_move(
    config: Configuration,
    move: _AnyMove,
    *,
    ax: Axes | None = None,
    layout: DiagramLayout | None = None,
    labels: bool = False,
    classification: bool = True,
    legend: bool = True,
    title: str | None = None,
) -> MoveArtists:
    """Draw `config` with the planned `move` on top.

    Grasp points are filled circles, the hold point of a Node Deletion a filled square and a
    soft pin an open triangle with a dashed ring; each arm motion ``(dx, dy)`` is an arrow and
    each arm's jaw angle a short black tick through its point. When the move has no action
    (no geometry), the markers are placed on the drawn diagram from the move's graph targets
    and the arrows only show the direction.

    Parameters
    ----------
    config : Configuration
        The configuration the move was planned on.
    move : Reidemeister, NodeDeletion, CableExtraction or Done
        The move.
    ax : Axes, optional
        Where to draw; a new figure when ``None``.
    layout : DiagramLayout, optional
        The layout and frame to draw in, as is (:func:`draw_trace` gives every panel one
        frame); by default `config`'s own, its frame grown to hold the move's arrows.
    labels, classification, legend : bool
        Passed to :func:`draw_configuration`.
    title : str, optional
        The title; by default a one-line description of the move.

    Returns
    -------
    MoveArtists

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import PlannerState, from_pass_sequences, plan_next_move
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> move = plan_next_move(overhand, state=PlannerState(reidemeister_done=True))
    >>> art = draw_move(overhand, move)
    >>> len(art.arrows), len(art.markers)
    (1, 2)
    """
    base = draw_configuration(
        config, ax=ax, layout=layout, labels=labels, classification=classification, legend=legend
    )
    art = MoveArtists(configuration=base)
    if isinstance(move, Done):
        done = base.ax.text(0.5, 0.5, "done", transform=base.ax.transAxes, ha="center", fontsize=14)
        art.texts.append(done)
    marks = _marks(move, base.layout)
    for mark in marks:
        _draw_mark(art, mark)
    if isinstance(move, NodeDeletion) and move.crossing in base.crossings:
        base.crossings[move.crossing].set_markeredgewidth(3.2)
    if layout is None:
        _set_limits(base.ax, _move_frame(base.layout, marks))
    text = title if title is not None else _describe(move)
    art.texts.append(base.ax.set_title(text, fontsize=8))
    return art


def _draw_mark(art: MoveArtists, mark: _Mark) -> None:
    """Draw one mark: its marker and role, the arrow of its motion, the tick of its jaws."""
    ax = art.ax
    _marker(ax, art, mark.where, mark.role)
    if mark.tip is not None:
        _arrow(ax, art, mark.where, mark.tip)
    if mark.theta is not None:
        tick = 0.05 * art.configuration.scale
        c, s = math.cos(mark.theta), math.sin(mark.theta)
        x, y = mark.where
        (line,) = ax.plot(
            [x - tick * c, x + tick * c],
            [y - tick * s, y + tick * s],
            color="black",
            linewidth=1.6,
            zorder=7,
        )
        art.jaw_ticks.append(line)


def _marker(ax: Axes, art: MoveArtists, where: Point, role: str) -> None:
    if role == "soft pin":
        (pin,) = ax.plot(
            [where[0]],
            [where[1]],
            "v",
            markersize=10,
            markerfacecolor="none",
            markeredgecolor=_PIN_COLOUR,
            markeredgewidth=1.8,
            zorder=8,
        )
        (ring,) = ax.plot(
            [where[0]],
            [where[1]],
            "o",
            markersize=20,
            markerfacecolor="none",
            markeredgecolor=_PIN_COLOUR,
            linestyle="none",
            markeredgewidth=1.0,
            zorder=8,
        )
        ring.set_dashes((2, 2))
        art.markers.append(pin)
        colour = _PIN_COLOUR
    else:
        style = "s" if role == "hold" else "o"
        (dot,) = ax.plot(
            [where[0]],
            [where[1]],
            style,
            markersize=8,
            markerfacecolor=_MOVE_COLOUR,
            markeredgecolor="white",
            zorder=8,
        )
        art.markers.append(dot)
        colour = _MOVE_COLOUR
    art.texts.append(
        ax.annotate(
            role,
            where,
            xytext=(9, -11),
            textcoords="offset points",
            fontsize=7,
            ha="left",
            color=colour,
            fontweight="bold",
            zorder=9,
        )
    )


def _arrow(ax: Axes, art: MoveArtists, start: Point, end: Point) -> None:
    from matplotlib.patches import FancyArrowPatch

    arrow = FancyArrowPatch(
        start,
        end,
        arrowstyle="-|>",
        mutation_scale=14,
        color=_MOVE_COLOUR,
        linewidth=1.5,
        shrinkA=0,
        shrinkB=0,
        zorder=7,
    )
    ax.add_patch(arrow)
    art.arrows.append(arrow)


# -- draw_trace -------------------------------------------------------------------------------


def _trace_axes(
    n: int,
    axes: Sequence[Axes] | None,
    ncols: int,
    panel_size: float,
    kwargs: dict[str, Any],
) -> tuple[Figure, Sequence[Axes]]:
    """The figure and one axes per move: `axes`, checked, or a new grid of `ncols` columns."""
    if axes is not None:
        if len(axes) != n:
            raise InvalidArgumentError(f"the trace has {n} moves but {len(axes)} axes were given")
        if not n:
            raise InvalidArgumentError("the trace has no moves")
        root = axes[0].get_figure(root=True)
        if root is None:  # pragma: no cover - an Axes always belongs to a figure
            raise InvalidArgumentError("the first of the given axes belongs to no figure")
        return root, axes
    if ncols < 1:
        raise InvalidArgumentError(f"ncols must be at least 1, got {ncols}")
    _require_matplotlib()
    import matplotlib.pyplot as plt

    cols = min(ncols, max(n, 1))
    rows = math.ceil(n / cols) if n else 1
    kwargs.setdefault("figsize", (panel_size * cols, panel_size * rows))
    kwargs.setdefault("squeeze", False)
    fig, grid = plt.subplots(rows, cols, **kwargs)
    flat = list(grid.flat)
    for extra in flat[n:]:
        extra.set_axis_off()
    return fig, flat[:n]


def _shared_layouts(trace: Trace) -> list[DiagramLayout]:
    """Each panel's layout, all in one frame: the union of the panels' own frames.

    A panel with nothing to show (no vertex, no workspace) does not widen the frame.
    """
    layouts = [layout_diagram(c) for c in trace.configurations[: len(trace.moves)]]
    frames = [
        _move_frame(layout, _marks(move, layout))
        for layout, move in zip(layouts, trace.moves, strict=True)
        if layout.positions or layout.bounds is not None
    ]
    if not frames:
        return layouts
    x0s, x1s, y0s, y1s = zip(*frames, strict=True)
    shared = (min(x0s), max(x1s), min(y0s), max(y1s))
    return [dataclasses.replace(layout, frame=shared) for layout in layouts]


def draw_trace(
    trace: Trace,
    *,
    axes: Sequence[Axes] | None = None,
    ncols: int = 4,
    panel_size: float = 3.2,
    labels: bool = False,
    classification: bool = True,
    **kwargs: Any,
) -> TraceArtists:
    """Draw a strip of panels, one per move of `trace`, each on the configuration it was made on.

    All panels show one frame (what every panel's configuration and move needs), so the knot
    keeps its size and place from panel to panel.

    Parameters
    ----------
    trace : Trace
        From :func:`knotgraph.disentangle`.
    axes : sequence of Axes, optional
        One axes per move (``len(trace.moves)``); a new figure with `ncols` columns otherwise.
    ncols : int, default 4
        Panels per row of a new figure.
    panel_size : float, default 3.2
        Inches per panel of a new figure.
    labels, classification : bool
        Passed to :func:`draw_move`.
    **kwargs
        Passed to :func:`matplotlib.pyplot.subplots` for a new figure.

    Returns
    -------
    TraceArtists
        The figure and one :class:`MoveArtists` per panel.

    Raises
    ------
    InvalidArgumentError
        If `axes` does not hold one axes per move, or `ncols` is below 1.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import disentangle, from_pass_sequences
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> strip = draw_trace(disentangle(overhand))
    >>> len(strip.panels), len({p.ax.get_xlim() for p in strip.panels})
    (4, 1)
    """
    fig, panel_axes = _trace_axes(len(trace.moves), axes, ncols, panel_size, kwargs)
    layouts = _shared_layouts(trace)
    panels = []
    for step, (config, move, ax) in enumerate(
        zip(trace.configurations, trace.moves, panel_axes, strict=True)
    ):
        title = f"{step + 1}. {_describe(move)}"
        panel = draw_move(
            config,
            move,
            ax=ax,
            layout=layouts[step],
            labels=labels,
            classification=classification,
            legend=False,
            title=title,
        )
        panels.append(panel)
    return TraceArtists(figure=fig, panels=panels)
