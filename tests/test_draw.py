"""Tests of knotgraph.draw: image comparisons (pytest-mpl) and counts of what was drawn.

Regenerate the baselines, with the same matplotlib and the Agg backend, by::

    MPLBACKEND=Agg .venv/bin/pytest tests/test_draw.py --mpl-generate-path=tests/baseline
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt
from matplotlib.artist import Artist
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.text import Text

from knotgraph import (
    Configuration,
    CrossingNode,
    Geometry,
    PlannerState,
    classify,
    disentangle,
    from_pass_sequences,
    from_polylines,
    plan_next_move,
)
from knotgraph.draw import (
    NONTRIVIAL_COLOUR,
    TRIVIAL_COLOUR,
    crossing_colours,
    draw_configuration,
    draw_crossings,
    draw_endpoints,
    draw_labels,
    draw_legend,
    draw_move,
    draw_names,
    draw_strands,
    draw_trace,
    draw_workspace,
    frame_axes,
    layout_diagram,
)
from knotgraph.exceptions import InvalidArgumentError, KnotGraphError, MissingDependencyError

IMAGE = {
    "baseline_dir": "baseline",
    "tolerance": 2,
    "style": "default",
    "savefig_kwargs": {"dpi": 80},
}

OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}


@pytest.fixture(autouse=True)
def _close_figures() -> object:
    yield
    plt.close("all")


def overhand() -> Configuration:
    return from_pass_sequences(OVERHAND)


def stacked() -> Configuration:
    return from_pass_sequences(
        {"a": [("s", 0), ("t", 1)], "b": [("s", 1), ("t", 0)], "c": [("s", 2), ("t", 2)]}
    )


def geometric_overhand() -> Configuration:
    """An open trefoil laid on a table, with tails, from 3D points."""
    t = np.linspace(0.25, 2 * np.pi - 0.25, 160)
    knot = 0.02 * np.stack(
        [np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1
    )
    head = np.array([knot[0] + (knot[0] - knot[3]) * k for k in (12, 6)])
    tail = np.array([knot[-1] + (knot[-1] - knot[-4]) * k for k in (6, 12)])
    return from_polylines(
        [np.concatenate([head, knot, tail])], names=["rope"], bounds=(-0.1, -0.1, 0.1, 0.1)
    )


def geometric_twist() -> Configuration:
    a = [(0.0, 0.0, 0.01), (0.3, 0.0, 0.01)]
    b = [(0.0, -0.1, 0.0), (0.1, 0.1, 0.0), (0.2, -0.1, 0.03), (0.28, 0.08, 0.0)]
    return from_polylines([a, b], names=["a", "b"], bounds=(-0.02, -0.12, 0.32, 0.12))


# -- images -----------------------------------------------------------------------------------


@pytest.mark.mpl_image_compare(filename="overhand_layout.png", **IMAGE)
def test_image_overhand_layout() -> object:
    art = draw_configuration(overhand(), labels=True)
    return art.ax.figure


@pytest.mark.mpl_image_compare(filename="overhand_geometric.png", **IMAGE)
def test_image_overhand_geometric() -> object:
    art = draw_configuration(geometric_overhand(), labels=True)
    return art.ax.figure


@pytest.mark.mpl_image_compare(filename="stacked.png", **IMAGE)
def test_image_stacked() -> object:
    return draw_configuration(stacked(), labels=True).ax.figure


@pytest.mark.mpl_image_compare(filename="node_deletion.png", **IMAGE)
def test_image_node_deletion() -> object:
    config = geometric_overhand()
    move = plan_next_move(config, state=PlannerState(reidemeister_done=True))
    return draw_move(config, move).ax.figure


@pytest.mark.mpl_image_compare(filename="trace_twist.png", **IMAGE)
def test_image_trace() -> object:
    return draw_trace(disentangle(geometric_twist()), ncols=3).figure


# -- counts -----------------------------------------------------------------------------------


@pytest.mark.parametrize("build", [overhand, stacked, geometric_overhand, geometric_twist])
def test_one_gap_per_under_pass_and_one_strand_more_per_cable(build: object) -> None:
    config = build()  # type: ignore[operator]
    art = draw_configuration(config, labels=True)
    under = [ref for ref, p in config.iter_passes() if p.depth > 0]
    assert sorted(art.gaps) == sorted(under)
    assert len(art.gaps) == config.pass_count - config.crossing_count
    assert len(art.strands) == len(config.cables) + len(under)
    assert len(art.endpoints) == 2 * len(config.cables)
    segments = config.pass_count + len(config.cables)
    assert len(art.labels) == 2 * segments
    assert len(art.crossings) == config.crossing_count


def test_gaps_leave_the_under_strand_short_of_the_crossing() -> None:
    config = geometric_twist()
    art = draw_configuration(config)
    centre = np.array(config.geometry.crossings["x0"])  # type: ignore[union-attr]
    distances = [np.min(np.hypot(*(np.array(s.get_data()) - centre[:, None]))) for s in art.strands]
    # One strand of each cable reaches the crossing x0 exactly (the top pass); b's stops short.
    assert sum(d < 1e-9 for d in distances) >= 1
    assert max(distances) > 0


def test_crossing_colours_follow_the_classification() -> None:
    config = overhand()
    art = draw_configuration(config)
    result = classify(config)
    for name in config.crossing_names:
        want = TRIVIAL_COLOUR if name in result.trivial_crossings else NONTRIVIAL_COLOUR
        assert art.crossing_colours[name] == want
        assert art.crossings[name].get_markeredgecolor() == want
    assert set(art.crossing_colours.values()) == {TRIVIAL_COLOUR, NONTRIVIAL_COLOUR}
    plain = draw_configuration(config, classification=False)
    assert len(set(plain.crossing_colours.values())) == 1
    assert not plain.crossing_colours.keys() - set(config.crossing_names)


def test_labels_are_the_depth_labels() -> None:
    art = draw_configuration(stacked(), labels=True)
    texts = sorted(t.get_text() for t in art.labels)
    # 3 cables, 6 passes: 18 half-edges; the bottom passes of the two 3-stacks say -2.
    assert texts.count("-2") == 4
    assert texts.count("-1") == 4
    assert texts.count("+1") == 10


def test_endpoints_are_named() -> None:
    art = draw_configuration(geometric_twist())
    names = {t.get_text() for t in art.texts}
    assert {"a:0", "a:1", "b:0", "b:1"} <= names


def test_draws_on_the_given_axes_and_never_shows(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_show(*args: object, **kwargs: object) -> None:
        raise AssertionError("plt.show() was called")

    monkeypatch.setattr(plt, "show", no_show)
    _fig, ax = plt.subplots()
    art = draw_configuration(overhand(), ax=ax)
    assert art.ax is ax
    assert all(a.axes is ax for a in art.artists)
    strip = draw_trace(disentangle(overhand()))
    assert len(strip.panels) == len(disentangle(overhand()).moves)


def test_move_overlays() -> None:
    config = geometric_overhand()
    state = PlannerState()
    trace = disentangle(config)
    kinds = []
    for before, move in zip(trace.configurations, trace.moves, strict=True):
        art = draw_move(before, move)
        kinds.append(move.kind)
        if move.kind == "reidemeister":
            assert len(art.arrows) == 2 and len(art.jaw_ticks) == 2
        elif move.kind == "node_deletion":
            assert len(art.arrows) == 1 and len(art.markers) == 2 and len(art.jaw_ticks) == 2
        elif move.kind == "cable_extraction":
            roles = {t.get_text() for t in art.texts}
            assert "grasp" in roles
            # The last cable is extracted with no pin (the overhand has one cable).
            assert ("soft pin" in roles) == (move.pin_end is not None)
            assert len(art.arrows) == 1
        else:
            assert any(t.get_text() == "done" for t in art.texts)
        state = state.advance(move)
    assert kinds[0] == "reidemeister" and kinds[-1] == "done"


def test_move_overlays_without_geometry() -> None:
    trace = disentangle(overhand())
    arrows = [
        len(draw_move(c, m).arrows) for c, m in zip(trace.configurations, trace.moves, strict=True)
    ]
    assert arrows == [2, 1, 1, 0]


def test_trace_axes_must_match() -> None:
    trace = disentangle(overhand())
    fig, axes = plt.subplots(1, 2)
    with pytest.raises(InvalidArgumentError, match="4 moves but 2 axes"):
        draw_trace(trace, axes=list(axes))
    with pytest.raises(InvalidArgumentError, match="ncols must be at least 1"):
        draw_trace(trace, ncols=0)
    fig, axes = plt.subplots(1, 4)
    strip = draw_trace(trace, axes=list(axes))
    assert strip.figure is fig


def test_empty_and_straight_fallback() -> None:
    empty = disentangle(overhand()).configurations[-1]
    assert not empty.cables
    assert draw_configuration(empty).strands == []
    # Positions without polylines: straight lines between vertices, a loop for the kink.
    kink = from_pass_sequences({"a": [("x", 0), ("x", 1)]})
    placed = kink.model_copy(
        update={"geometry": Geometry(ends=(((0.0, 0.0), (0.2, 0.0)),), crossings={"x": (0.1, 0.0)})}
    )
    art = draw_configuration(placed, labels=True)
    assert len(art.strands) == 2 and len(art.gaps) == 1
    assert art.positions[CrossingNode("x")] == (0.1, 0.0)
    loop = art.segments[("a", 1)]
    assert loop[0] == loop[-1] == (0.1, 0.0) and len(loop) > 2


def test_missing_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingDependencyError, match=r"knotgraph\[plot\]"):
        draw_configuration(overhand())


# -- layers -----------------------------------------------------------------------------------


def placed_kink() -> Configuration:
    kink = from_pass_sequences({"a": [("x", 0), ("x", 1)]})
    geometry = Geometry(
        ends=(((0.0, 0.0), (0.2, 0.0)),), crossings={"x": (0.1, 0.0)}, bounds=(-0.1, -0.1, 0.3, 0.1)
    )
    return Configuration(cables=kink.cables, geometry=geometry)


def _signature(artist: Artist) -> tuple[object, ...]:
    """What an artist shows: its kind, place, colour, size and stacking order."""
    if isinstance(artist, Line2D):
        data = tuple(map(tuple, np.asarray(artist.get_xydata()).round(12)))
        style = (artist.get_color(), artist.get_marker(), artist.get_markersize())
        edge = (str(artist.get_markeredgecolor()), artist.get_markeredgewidth())
        return ("line", data, *style, *edge, artist.get_linewidth(), artist.get_zorder())
    if isinstance(artist, Text):
        xy = getattr(artist, "xy", artist.get_position())
        return ("text", artist.get_text(), tuple(xy), artist.get_color(), artist.get_zorder())
    if isinstance(artist, Rectangle):
        return ("rect", artist.get_xy(), artist.get_width(), artist.get_height())
    return (type(artist).__name__,)


def _drawn(ax: object) -> list[tuple[object, ...]]:
    kinds = (Line2D, Text, Rectangle)
    children = ax.get_children()  # type: ignore[attr-defined]
    return [_signature(a) for a in children if isinstance(a, kinds) and a is not ax.patch]  # type: ignore[attr-defined]


def _layers(config: Configuration, ax: object) -> dict[str, object]:
    """Every layer of draw_configuration(labels=True), called one by one on `ax`."""
    layout = layout_diagram(config)
    draw_workspace(config, layout, ax=ax)  # type: ignore[arg-type]
    frame_axes(layout, ax=ax)  # type: ignore[arg-type]
    colours = crossing_colours(config)
    return {
        "strands": draw_strands(config, layout, ax=ax),  # type: ignore[arg-type]
        "endpoints": list(draw_endpoints(config, layout, ax=ax).values()),  # type: ignore[arg-type]
        "crossings": draw_crossings(config, layout, ax=ax, colours=colours),  # type: ignore[arg-type]
        "texts": draw_names(config, layout, ax=ax, colours=colours),  # type: ignore[arg-type]
        "labels": draw_labels(config, layout, ax=ax),  # type: ignore[arg-type]
        "legend": draw_legend(ax=ax) if config.crossing_count else None,  # type: ignore[arg-type]
    }


BUILDS = [overhand, stacked, geometric_overhand, geometric_twist, placed_kink]


@pytest.mark.parametrize("build", BUILDS)
def test_the_layers_one_by_one_draw_what_the_composition_draws(build: object) -> None:
    config = build()  # type: ignore[operator]
    art = draw_configuration(config, labels=True)
    _fig, ax = plt.subplots(figsize=(5.0, 5.0))
    layers = _layers(config, ax)
    assert ax.get_xlim() == art.ax.get_xlim() and ax.get_ylim() == art.ax.get_ylim()
    for name in ("strands", "endpoints", "texts", "labels"):
        assert [_signature(a) for a in layers[name]] == [  # type: ignore[attr-defined]
            _signature(a) for a in getattr(art, name)
        ], name
    rings = layers["crossings"]
    assert list(rings) == list(art.crossings)  # type: ignore[call-overload]
    assert [_signature(r) for r in rings.values()] == [  # type: ignore[attr-defined]
        _signature(r) for r in art.crossings.values()
    ]
    # Everything on the two axes, in drawing order (which decides what covers what).
    assert _drawn(ax) == _drawn(art.ax)
    assert (layers["legend"] is None) == (art.ax.get_legend() is None)


LAYERS = {
    "workspace": lambda c, ax: [draw_workspace(c, ax=ax)],
    "strands": lambda c, ax: draw_strands(c, ax=ax),
    "endpoints": lambda c, ax: list(draw_endpoints(c, ax=ax).values()),
    "crossings": lambda c, ax: list(draw_crossings(c, ax=ax).values()),
    "names": lambda c, ax: draw_names(c, ax=ax),
    "labels": lambda c, ax: draw_labels(c, ax=ax),
    "legend": lambda c, ax: [draw_legend(ax=ax)],
}


@pytest.mark.parametrize("layer", LAYERS, ids=str)
def test_each_layer_returns_its_artists_on_the_given_or_a_new_axes(layer: str) -> None:
    config = placed_kink()
    draw = LAYERS[layer]
    _fig, ax = plt.subplots(figsize=(5.0, 5.0))  # the size of a layer's own new figure
    frame_axes(layout_diagram(config), ax=ax)
    made = draw(config, ax)
    assert made and all(isinstance(a, Artist) and a.axes is ax for a in made)
    assert all(a in ax.get_children() for a in made)
    alone = draw(config, None)
    new_ax = alone[0].axes
    assert new_ax is not ax and all(a.axes is new_ax for a in alone)
    if layer != "legend":  # a layer on a new axes frames it to the configuration's layout
        assert new_ax.get_xlim() == layout_diagram(config).frame[:2]
    assert [_signature(a) for a in alone] == [_signature(a) for a in made]


def test_layout_keys_are_the_graph_views_vertices_and_segments() -> None:
    from knotgraph import EndpointNode, SegmentKey

    config = geometric_twist()
    layout = layout_diagram(config)
    assert set(layout.positions) == {
        *(EndpointNode(c, e) for c in ("a", "b") for e in (0, 1)),
        *(CrossingNode(n) for n in config.crossing_names),
    }
    assert all(type(v) in (EndpointNode, CrossingNode) for v in layout.positions)
    assert all(type(k) is SegmentKey for k in layout.segments)
    assert layout.geometric and layout.bounds == config.geometry.bounds  # type: ignore[union-attr]
    assert layout_diagram(config, show_bounds=False).bounds is None
    assert "\n" not in repr(layout) and repr(layout).startswith("DiagramLayout(")
    assert draw_configuration(config).positions is not None
    assert draw_workspace(overhand()) is None  # no geometry, no workspace


def test_no_function_in_draw_is_longer_than_80_lines() -> None:
    import knotgraph.draw

    tree = ast.parse(Path(knotgraph.draw.__file__).read_text())
    long = {
        node.name: node.end_lineno - node.lineno + 1  # type: ignore[operator]
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno + 1 > 80  # type: ignore[operator]
    }
    assert not long, long


def test_trace_errors_are_knotgraph_errors() -> None:
    with pytest.raises(KnotGraphError):
        draw_trace(disentangle(overhand()), ncols=0)
    with pytest.raises(ValueError, match="no moves"):
        draw_trace(disentangle(overhand()).model_copy(update={"moves": ()}), axes=[])


@pytest.mark.parametrize("build", [geometric_overhand, overhand, stacked])
def test_the_panels_of_a_trace_share_one_frame(build: object) -> None:
    """A Node Deletion's long arrow must not shrink its panel's knot: one frame for them all."""
    trace = disentangle(build())  # type: ignore[operator]
    strip = draw_trace(trace)
    limits = {(p.ax.get_xlim(), p.ax.get_ylim()) for p in strip.panels}
    assert len(limits) == 1, limits
    ((x0, x1), (y0, y1)) = limits.pop()
    # ... and that frame holds what each panel drawn alone would show.
    for config, move in zip(trace.configurations, trace.moves, strict=True):
        alone = draw_move(config, move).ax
        (a0, a1), (b0, b1) = alone.get_xlim(), alone.get_ylim()
        if config.cables:
            assert x0 <= a0 and a1 <= x1 and y0 <= b0 and b1 <= y1
