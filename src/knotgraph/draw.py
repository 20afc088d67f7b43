"""Pictures of configurations, planned moves and whole traces (needs the ``plot`` extra).

Every function draws on a matplotlib :class:`~matplotlib.axes.Axes` (a new figure when `ax` is
``None``), returns the artists it made and never calls ``plt.show()``.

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

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from knotgraph._execute import Trace
from knotgraph._model import Configuration, PassRef, Point
from knotgraph._moves import (
    ArmAction,
    CableExtraction,
    Done,
    EndRef,
    NodeDeletion,
    Reidemeister,
)
from knotgraph._reduce import classify
from knotgraph.exceptions import MissingDependencyError

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.text import Text

__all__ = [
    "CABLE_COLOURS",
    "NONTRIVIAL_COLOUR",
    "TRIVIAL_COLOUR",
    "ConfigurationArtists",
    "MoveArtists",
    "TraceArtists",
    "draw_configuration",
    "draw_move",
    "draw_trace",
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
_Vertex = tuple[str, str, int]  # ("end", cable, end) or ("x", crossing, 0)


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


# -- results ----------------------------------------------------------------------------------


@dataclass
class ConfigurationArtists:
    """The artists :func:`draw_configuration` made, grouped by what they show.

    Attributes
    ----------
    ax : Axes
        The axes drawn on.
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
    positions : dict
        Where each vertex was drawn: ``("end", cable, end)`` or ``("x", crossing, 0)`` to (x, y).
    scale : float
        The diagram's extent (used to size gaps, arrows and ticks).
    """

    ax: Axes
    strands: list[Line2D] = field(default_factory=list)
    gaps: list[PassRef] = field(default_factory=list)
    crossings: dict[str, Line2D] = field(default_factory=dict)
    crossing_colours: dict[str, str] = field(default_factory=dict)
    endpoints: list[Line2D] = field(default_factory=list)
    texts: list[Text] = field(default_factory=list)
    labels: list[Text] = field(default_factory=list)
    positions: dict[_Vertex, Point] = field(default_factory=dict)
    scale: float = 1.0
    segments: dict[tuple[str, int], list[Point]] = field(default_factory=dict)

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


def _vertices(config: Configuration, cable: int) -> list[_Vertex]:
    c = config.cables[cable]
    out: list[_Vertex] = [("end", c.name, 0)]
    out += [("x", p.crossing, 0) for p in c.passes]
    out.append(("end", c.name, 1))
    return out


def _known_positions(config: Configuration) -> dict[_Vertex, Point] | None:
    """Vertex positions from the geometry, or ``None`` when some needed one is missing."""
    geometry = config.geometry
    if geometry is None:
        return None
    positions: dict[_Vertex, Point] = {}
    for cable, (e0, e1) in zip(config.cables, geometry.ends, strict=True):
        positions[("end", cable.name, 0)] = e0
        positions[("end", cable.name, 1)] = e1
    for name in config.crossing_names:
        if name not in geometry.crossings:
            return None
        positions[("x", name, 0)] = geometry.crossings[name]
    return positions


def _circular_positions(config: Configuration) -> dict[_Vertex, Point]:
    positions: dict[_Vertex, Point] = {}
    names = config.crossing_names
    m = len(names)
    for i, name in enumerate(names):
        angle = math.pi / 2 - 2 * math.pi * i / max(m, 1)
        positions[("x", name, 0)] = (math.cos(angle), math.sin(angle)) if m > 1 else (0.0, 0.0)
    free = 0
    used: dict[str, int] = {}
    for cable in config.cables:
        if not cable.passes:
            y = -1.6 - 0.35 * free if m else -0.35 * free
            positions[("end", cable.name, 0)] = (-0.8, y)
            positions[("end", cable.name, 1)] = (0.8, y)
            free += 1
            continue
        for end, neighbour in ((0, cable.passes[0].crossing), (1, cable.passes[-1].crossing)):
            centre = positions[("x", neighbour, 0)]
            count = used.get(neighbour, 0)
            used[neighbour] = count + 1
            base = math.atan2(centre[1], centre[0]) if m > 1 else math.pi
            angle = base + (0.28 if count % 2 == 0 else -0.28) * (1 + count // 2)
            if m > 1:  # just outside the circle, beside the crossing
                where = (1.55 * math.cos(angle), 1.55 * math.sin(angle))
            else:
                where = (centre[0] + 0.9 * math.cos(angle), centre[1] + 0.9 * math.sin(angle))
            positions[("end", cable.name, end)] = where
    return positions


def _layout(
    config: Configuration,
) -> tuple[dict[_Vertex, Point], dict[tuple[str, int], list[Point]], bool]:
    """Vertex positions, one polyline per segment, and whether the positions are the geometry's."""
    positions = _known_positions(config)
    geometric = positions is not None
    if positions is None:
        positions = _circular_positions(config)
        return positions, _smooth_segments(config, positions), False
    polylines: dict[tuple[str, int], list[Point]] = {}
    missing: list[tuple[str, int, _Vertex, _Vertex]] = []
    edges = config.geometry.edges if geometric and config.geometry is not None else None
    for ci, cable in enumerate(config.cables):
        verts = _vertices(config, ci)
        for s in range(len(cable.passes) + 1):
            line = edges[ci][s] if edges is not None else None
            if line is not None:
                polylines[(cable.name, s)] = [tuple(p) for p in line]  # type: ignore[misc]
            else:
                missing.append((cable.name, s, verts[s], verts[s + 1]))
    xs = [p[0] for p in positions.values()] or [0.0]
    ys = [p[1] for p in positions.values()] or [0.0]
    scale = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    centre = ((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2)
    seen: dict[tuple[_Vertex, _Vertex], int] = {}
    for cable_name, s, u, v in missing:
        key = (u, v) if u <= v else (v, u)
        count = seen.get(key, 0)
        seen[key] = count + 1
        a, b = positions[u], positions[v]
        if u == v:
            polylines[(cable_name, s)] = _loop(a, centre, scale, count)
            continue
        if count == 0:
            polylines[(cable_name, s)] = [a, b]
            continue
        first, second = (a, b) if u <= v else (b, a)
        dx, dy = second[0] - first[0], second[1] - first[1]
        norm = math.hypot(dx, dy) or 1.0
        bend = 0.22 * ((count + 1) // 2) * (1 if count % 2 else -1)
        normal = (-dy / norm * bend * norm, dx / norm * bend * norm)
        c1 = (a[0] + (b[0] - a[0]) / 3 + normal[0], a[1] + (b[1] - a[1]) / 3 + normal[1])
        c2 = (a[0] + 2 * (b[0] - a[0]) / 3 + normal[0], a[1] + 2 * (b[1] - a[1]) / 3 + normal[1])
        polylines[(cable_name, s)] = _bezier(a, c1, c2, b)
    return positions, polylines, geometric


def _pass_directions(
    config: Configuration, positions: dict[_Vertex, Point]
) -> dict[PassRef, float]:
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
    config: Configuration, positions: dict[_Vertex, Point]
) -> dict[tuple[str, int], list[Point]]:
    """Bezier segments that leave and enter each crossing along their pass's direction."""
    directions = _pass_directions(config, positions)
    polylines: dict[tuple[str, int], list[Point]] = {}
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
            polylines[(cable.name, s)] = _bezier(a, c1, c2, b, 32)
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


# -- draw_configuration -----------------------------------------------------------------------


def draw_configuration(
    config: Configuration,
    *,
    ax: Axes | None = None,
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
    """Draw `config` as a knot diagram with gaps at its under-passes.

    Parameters
    ----------
    config : Configuration
        What to draw.
    ax : Axes, optional
        Where to draw; a new figure when ``None``.
    labels : bool, default False
        Write the depth label ``X(v, e)`` at every half-edge (``+1`` at endpoints and top passes,
        ``-d`` for a pass with ``d`` passes above it).
    classification : bool, default True
        Colour each crossing's ring by :func:`knotgraph.classify` (trivial or non-trivial).
    crossing_names, endpoint_names : bool, default True
        Write crossing names, and ``cable:end`` beside each endpoint.
    legend : bool, default True
        Add a legend for the crossing colours (when `classification` is on).
    show_bounds : bool, default True
        Draw the workspace rectangle when the geometry has bounds.
    linewidth : float, default 2.5
        Cable line width in points.
    gap : float, default 5.0
        Half-width in points of the gap at an under-pass; a pass at depth ``d`` leaves a gap
        ``1 + 0.6 (d - 1)`` times as wide (never more than most of its segment).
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
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> art = draw_configuration(twist)
    >>> len(art.strands), [tuple(g) for g in art.gaps]
    (4, [('a', 1), ('b', 0)])
    """
    ax = _new_axes(ax)
    art = ConfigurationArtists(ax=ax)
    positions, polylines, geometric = _layout(config)
    art.positions = positions
    art.segments = polylines
    points = [p for line in polylines.values() for p in line] + list(positions.values())
    bounds = config.geometry.bounds if config.geometry is not None and geometric else None
    if bounds is not None and show_bounds:
        points += [(bounds.xmin, bounds.ymin), (bounds.xmax, bounds.ymax)]
        from matplotlib.patches import Rectangle

        ax.add_patch(
            Rectangle(
                (bounds.xmin, bounds.ymin),
                bounds.xmax - bounds.xmin,
                bounds.ymax - bounds.ymin,
                fill=False,
                linestyle=":",
                edgecolor="#aaaaaa",
                linewidth=1.0,
                zorder=0,
            )
        )
    xs = [p[0] for p in points] or [0.0]
    ys = [p[1] for p in points] or [0.0]
    scale = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
    art.scale = scale
    _set_limits(ax, xs, ys, scale)
    half_gap = gap * _data_per_point(ax)

    trivial: set[str] = set()
    if classification and config.crossing_count:
        trivial = set(classify(config).trivial_crossings)

    for ci, cable in enumerate(config.cables):
        colour = CABLE_COLOURS[ci % len(CABLE_COLOURS)]
        pieces: list[list[Point]] = [[]]
        for s in range(len(cable.passes) + 1):
            start_depth = cable.passes[s - 1].depth if s > 0 else 0
            end_depth = cable.passes[s].depth if s < len(cable.passes) else 0
            line = _trim(
                polylines[(cable.name, s)],
                _gap_for(start_depth, half_gap),
                _gap_for(end_depth, half_gap),
            )
            if start_depth > 0:
                art.gaps.append(PassRef(cable.name, s - 1))
                pieces.append([])
            current = pieces[-1]
            current.extend(line[1:] if current and current[-1] == line[0] else line)
        for piece in pieces:
            (strand,) = ax.plot(
                [p[0] for p in piece],
                [p[1] for p in piece],
                color=colour,
                linewidth=linewidth,
                solid_capstyle="butt",
                zorder=2,
            )
            art.strands.append(strand)
        for end in (0, 1):
            where = positions[("end", cable.name, end)]
            (dot,) = ax.plot(
                [where[0]],
                [where[1]],
                "o",
                color=colour,
                markersize=6,
                markeredgecolor="black",
                markeredgewidth=0.6,
                zorder=4,
            )
            art.endpoints.append(dot)
            if endpoint_names:
                art.texts.append(_name_text(ax, where, polylines, cable.name, end, scale))

    from matplotlib.colors import to_rgba

    for name in config.crossing_names:
        where = positions[("x", name, 0)]
        if not classification:
            colour = NEUTRAL_COLOUR
        else:
            colour = TRIVIAL_COLOUR if name in trivial else NONTRIVIAL_COLOUR
        (ring,) = ax.plot(
            [where[0]],
            [where[1]],
            "o",
            markersize=15,
            markerfacecolor=to_rgba(colour, 0.25),
            markeredgecolor=colour,
            markeredgewidth=1.2,
            zorder=1,
        )
        art.crossings[name] = ring
        art.crossing_colours[name] = colour
        if crossing_names:
            art.texts.append(
                ax.annotate(
                    name,
                    where,
                    xytext=(8, 8),
                    textcoords="offset points",
                    fontsize=7,
                    color=colour,
                    zorder=5,
                )
            )

    if labels:
        _draw_labels(ax, config, polylines, art, half_gap)

    if classification and legend and config.crossing_count:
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
        ax.legend(handles, ["non-trivial", "trivial"], loc="best", fontsize=7, frameon=False)

    if title is not None:
        ax.set_title(title, fontsize=9)
    return art


def _gap_for(depth: int, half_gap: float) -> float:
    return 0.0 if depth == 0 else half_gap * (1 + 0.6 * (depth - 1))


def _data_per_point(ax: Axes) -> float:
    """Data units per typographic point, once the limits are set (equal aspect)."""
    size = ax.get_figure(root=True).get_size_inches()  # type: ignore[union-attr]
    box = ax.get_position()
    width = box.width * size[0] * 72
    height = box.height * size[1] * 72
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    return float(max(abs(x1 - x0) / max(width, 1e-9), abs(y1 - y0) / max(height, 1e-9)))


def _set_limits(ax: Axes, xs: Sequence[float], ys: Sequence[float], scale: float) -> None:
    margin = 0.12 * scale
    ax.set_xlim(min(xs) - margin, max(xs) + margin)
    ax.set_ylim(min(ys) - margin, max(ys) + margin)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


def _name_text(
    ax: Axes,
    where: Point,
    polylines: dict[tuple[str, int], list[Point]],
    cable: str,
    end: int,
    scale: float,
) -> Text:
    segs = [s for c, s in polylines if c == cable]
    line = polylines[(cable, 0 if end == 0 else max(segs))]
    line = line if end == 0 else line[::-1]
    _, tangent = _point_at(line, 0.02 * scale)
    # Write the name behind the end, away from the cable.
    offset = (-tangent[0] * 14, -tangent[1] * 14)
    return ax.annotate(
        f"{cable}:{end}",
        where,
        xytext=offset,
        textcoords="offset points",
        fontsize=8,
        ha="center",
        va="center",
        zorder=5,
    )


def _draw_labels(
    ax: Axes,
    config: Configuration,
    polylines: dict[tuple[str, int], list[Point]],
    art: ConfigurationArtists,
    half_gap: float,
) -> None:
    from knotgraph._graph import edge_labels

    for ci, cable in enumerate(config.cables):
        colour = CABLE_COLOURS[ci % len(CABLE_COLOURS)]
        for s in range(len(cable.passes) + 1):
            line = polylines[(cable.name, s)]
            values = edge_labels(config, cable.name, s)
            for end, value in enumerate(values):
                walk = line if end == 0 else line[::-1]
                point, tangent = _point_at(walk, 2.4 * half_gap)
                normal = (-tangent[1], tangent[0])
                art.labels.append(
                    ax.annotate(
                        f"{value:+d}",
                        point,
                        xytext=(normal[0] * 7, normal[1] * 7),
                        textcoords="offset points",
                        fontsize=6,
                        color=colour,
                        ha="center",
                        va="center",
                        zorder=6,
                    )
                )


# -- draw_move --------------------------------------------------------------------------------


def _describe(move: Reidemeister | NodeDeletion | CableExtraction | Done) -> str:
    """A two-line description: the move, then its targets."""
    if isinstance(move, Reidemeister):
        return (
            f"Reidemeister\npull {move.right.cable}:{move.right.end} right, "
            f"{move.left.cable}:{move.left.end} left"
        )
    if isinstance(move, NodeDeletion):
        return (
            f"Node Deletion at {move.crossing}\nundo {move.cable} pass {move.target.index} "
            f"from {move.end.cable}:{move.end.end}"
        )
    if isinstance(move, CableExtraction):
        pin = f", pin {move.pin_end.cable}:{move.pin_end.end}" if move.pin_end else ""
        return f"Cable Extraction\npull {move.cable} out{pin}"
    return "Done\nno cable left"


def draw_move(
    config: Configuration,
    move: Reidemeister | NodeDeletion | CableExtraction | Done,
    *,
    ax: Axes | None = None,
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
        config, ax=ax, labels=labels, classification=classification, legend=legend
    )
    art = MoveArtists(configuration=base)
    axes = base.ax
    extra: list[Point] = []
    if isinstance(move, Done):
        art.texts.append(
            axes.text(0.5, 0.5, "done", transform=axes.transAxes, ha="center", fontsize=14)
        )
    elif move.action is not None:
        arms = [("right", move.action.right), ("left", move.action.left)]
        if isinstance(move, CableExtraction) and move.pin_end is None:
            arms = arms[:1]  # no pin: the left arm's tuple is only a rest pose
        for side, arm in arms:
            role = _role(move, arm, side)
            extra += _draw_arm(axes, art, arm, role, base.scale)
    else:
        extra += _draw_symbolic(axes, art, config, move, base)
    if isinstance(move, NodeDeletion) and move.crossing in base.crossings:
        base.crossings[move.crossing].set_markeredgewidth(3.2)
    if extra:
        xs = [p[0] for p in extra] + list(axes.get_xlim())
        ys = [p[1] for p in extra] + list(axes.get_ylim())
        pad = 0.04 * base.scale
        axes.set_xlim(min(xs) - pad, max(xs) + pad)
        axes.set_ylim(min(ys) - pad, max(ys) + pad)
    text = title if title is not None else _describe(move)
    art.texts.append(axes.set_title(text, fontsize=8))
    return art


def _role(move: Reidemeister | NodeDeletion | CableExtraction, arm: ArmAction, side: str) -> str:
    if not arm.grasp:
        return "soft pin"
    if isinstance(move, NodeDeletion):
        return "hold" if arm.dx == 0 and arm.dy == 0 else "pull"
    if isinstance(move, Reidemeister):
        return "v_r" if side == "right" else "v_l"
    return "grasp"


def _draw_arm(ax: Axes, art: MoveArtists, arm: ArmAction, role: str, scale: float) -> list[Point]:
    start = (arm.x, arm.y)
    end = (arm.x + arm.dx, arm.y + arm.dy)
    _marker(ax, art, start, role)
    if arm.dx != 0 or arm.dy != 0:
        _arrow(ax, art, start, end)
    tick = 0.05 * scale
    c, s = math.cos(arm.theta), math.sin(arm.theta)
    (line,) = ax.plot(
        [arm.x - tick * c, arm.x + tick * c],
        [arm.y - tick * s, arm.y + tick * s],
        color="black",
        linewidth=1.6,
        zorder=7,
    )
    art.jaw_ticks.append(line)
    return [start, end]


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


def _draw_symbolic(
    ax: Axes,
    art: MoveArtists,
    config: Configuration,
    move: Reidemeister | NodeDeletion | CableExtraction,
    base: ConfigurationArtists,
) -> list[Point]:
    """Markers and direction arrows from the move's graph targets, on the drawn layout."""
    length = 0.2 * base.scale
    out: list[Point] = []

    def end_at(ref: EndRef) -> Point:
        return base.positions[("end", ref.cable, ref.end)]

    def push(where: Point, role: str, direction: Point | None) -> None:
        _marker(ax, art, where, role)
        out.append(where)
        if direction is not None:
            tip = (where[0] + length * direction[0], where[1] + length * direction[1])
            _arrow(ax, art, where, tip)
            out.append(tip)

    if isinstance(move, Reidemeister):
        push(end_at(move.right), "v_r", (1.0, 0.0))
        push(end_at(move.left), "v_l", (-1.0, 0.0))
    elif isinstance(move, CableExtraction):
        push(end_at(move.grasp_end), "grasp", (1.0, 0.0))
        if move.pin_end is not None:
            push(end_at(move.pin_end), "soft pin", None)
    else:
        centre = base.positions[("x", move.crossing, 0)]
        push(centre, "hold", None)
        line = base.segments[(move.cable, move.pull_segment)]
        if move.pull_segment == move.target.index:
            line = line[::-1]  # walk the pull segment away from the crossing
        grasp, _ = _point_at(line, 0.12 * base.scale)
        away = (grasp[0] - centre[0], grasp[1] - centre[1])
        norm = math.hypot(*away) or 1.0
        push(grasp, "pull", (away[0] / norm, away[1] / norm))
    return out


# -- draw_trace -------------------------------------------------------------------------------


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
    ValueError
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
    >>> len(strip.panels)
    4
    """
    n = len(trace.moves)
    if axes is None:
        if ncols < 1:
            raise ValueError(f"ncols must be at least 1, got {ncols}")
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
        panel_axes: Sequence[Axes] = flat[:n]
    else:
        if len(axes) != n:
            raise ValueError(f"the trace has {n} moves but {len(axes)} axes were given")
        panel_axes = axes
        if not n:
            raise ValueError("the trace has no moves")
        root = panel_axes[0].get_figure(root=True)
        assert root is not None
        fig = root
    panels = []
    for step, (config, move, ax) in enumerate(
        zip(trace.configurations, trace.moves, panel_axes, strict=True)
    ):
        panel = draw_move(
            config,
            move,
            ax=ax,
            labels=labels,
            classification=classification,
            legend=False,
            title=f"{step + 1}. {_describe(move)}",
        )
        panels.append(panel)
    return TraceArtists(figure=fig, panels=panels)
