"""The configuration model: hand-made diagrams and one test per validation rule of _model.py."""

from __future__ import annotations

import ast
import copy
import math
import pickle
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError

import knotgraph._model as model_module
from knotgraph import (
    Cable,
    Configuration,
    CrossingNode,
    EndpointNode,
    Geometry,
    HalfEdge,
    Pass,
    PassRef,
    classify,
    depth_label,
    edge_labels,
    from_pass_sequences,
    to_json,
    to_multigraph,
    walk_cable,
)
from knotgraph.exceptions import (
    AmbiguousHalfEdgeError,
    GeometryError,
    InvalidConfigurationError,
    KnotGraphError,
    NotPlanarError,
    UnknownReferenceError,
)

# -- hand-made diagrams ------------------------------------------------------------------------

KINK = {"a": [("x", 0), ("x", 1)]}
TWIST = {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]}
# A square knot of two cables, as pass sequences: two interlocked bights, six crossings,
# alternating over/under along each cable.
SQUARE = {
    "a": [("c1", 0), ("c2", 1), ("c3", 0), ("c4", 1), ("c5", 0), ("c6", 1)],
    "b": [("c6", 0), ("c5", 1), ("c4", 0), ("c3", 1), ("c2", 0), ("c1", 1)],
}
STACKED = {"a": [("s", 0)], "b": [("s", 1)], "c": [("s", 2)]}
TWICE = {"a": [("x", 0), ("y", 0), ("x", 1)], "b": [("y", 1)]}


def degrees(config: Configuration) -> dict[Any, int]:
    graph = to_multigraph(config)
    return {node: graph.degree(node) for node in graph}


def test_kink_is_a_self_loop_with_two_labels() -> None:
    kink = from_pass_sequences(KINK)
    assert kink.stack("x") == (PassRef("a", 0), PassRef("a", 1))
    graph = to_multigraph(kink)
    assert graph.number_of_edges() == 3
    assert graph.has_edge(CrossingNode("x"), CrossingNode("x"), ("a", 1))
    assert nx_selfloops(graph) == 1
    assert degrees(kink) == {EndpointNode("a", 0): 1, EndpointNode("a", 1): 1, CrossingNode("x"): 4}
    assert edge_labels(kink, "a", 1) == (1, -1)
    assert depth_label(kink, "x", ("a", 1), end=0) == 1
    assert depth_label(kink, CrossingNode("x"), ("a", 1), end=1) == -1
    with pytest.raises(AmbiguousHalfEdgeError, match=r"self-loop at crossing 'x'.*end=0"):
        depth_label(kink, "x", ("a", 1))
    # the ends of the non-loop edges are unambiguous
    assert depth_label(kink, "x", ("a", 0)) == 1
    assert depth_label(kink, "x", ("a", 2)) == -1
    assert depth_label(kink, EndpointNode("a", 1), ("a", 2)) == 1


def nx_selfloops(graph: Any) -> int:
    return sum(1 for u, v in graph.edges() if u == v)


def test_two_cable_twist_has_parallel_edges() -> None:
    twist = from_pass_sequences(TWIST)
    graph = to_multigraph(twist)
    assert graph.number_of_edges(CrossingNode("x"), CrossingNode("y")) == 2
    assert twist.stack("y") == (PassRef("b", 1), PassRef("a", 1))
    assert edge_labels(twist, "a", 1) == (1, -1)
    assert edge_labels(twist, "b", 1) == (-1, 1)
    assert list(walk_cable(twist, "b")) == [("x", PassRef("b", 0), -1), ("y", PassRef("b", 1), 1)]
    assert all(d == (1 if isinstance(n, EndpointNode) else 4) for n, d in degrees(twist).items())


def test_square_knot_stacks_labels_degrees() -> None:
    square = from_pass_sequences(SQUARE)
    assert square.crossing_count == 6
    assert square.pass_count == 12
    for i in range(1, 7):
        stack = square.stack(f"c{i}")
        assert {ref.cable for ref in stack} == {"a", "b"}
    labels = [label for _, _, label in walk_cable(square, "a")]
    assert labels == [1, -1, 1, -1, 1, -1]
    assert [label for *_, label in walk_cable(square, "b", from_end=1)] == [-1, 1, -1, 1, -1, 1]
    graph = to_multigraph(square)
    assert graph.number_of_nodes() == 4 + 6
    assert graph.number_of_edges() == 14
    assert sorted(degrees(square).values()) == [1] * 4 + [4] * 6


def test_three_pass_stacked_crossing() -> None:
    stacked = from_pass_sequences(STACKED)
    assert stacked.stack("s") == (PassRef("a", 0), PassRef("b", 0), PassRef("c", 0))
    assert stacked.pairwise_crossing_count == 3
    assert degrees(stacked)[CrossingNode("s")] == 6
    assert [edge_labels(stacked, c, 0)[1] for c in "abc"] == [1, -1, -2]
    # both edges of one pass carry the same label
    assert [edge_labels(stacked, c, 1)[0] for c in "abc"] == [1, -1, -2]
    assert to_multigraph(stacked).nodes[CrossingNode("s")]["k"] == 3


def test_cable_passing_one_crossing_twice() -> None:
    twice = from_pass_sequences(TWICE)
    assert twice.stack("x") == (PassRef("a", 0), PassRef("a", 2))
    assert degrees(twice)[CrossingNode("x")] == 4
    assert [c for c, _, _ in walk_cable(twice, "a", from_end=1)] == ["x", "y", "x"]
    graph = to_multigraph(twice)
    # not a self-loop: x -> y -> x
    assert nx_selfloops(graph) == 0
    assert depth_label(twice, "x", ("a", 2)) == -1
    assert depth_label(twice, "x", ("a", 1)) == 1


def test_disentangled_cable_is_one_edge_labelled_plus_one() -> None:
    free = from_pass_sequences({"a": []})
    graph = to_multigraph(free)
    assert list(graph.edges(keys=True)) == [(EndpointNode("a", 0), EndpointNode("a", 1), ("a", 0))]
    assert edge_labels(free, "a", 0) == (1, 1)


def test_unknown_references() -> None:
    twist = from_pass_sequences(TWIST)
    with pytest.raises(UnknownReferenceError, match="no cable 'z'"):
        edge_labels(twist, "z", 0)
    with pytest.raises(UnknownReferenceError, match="no segment 3"):
        edge_labels(twist, "a", 3)
    with pytest.raises(UnknownReferenceError, match="not CrossingNode"):
        depth_label(twist, "y", ("a", 0))
    with pytest.raises(UnknownReferenceError, match="end 1"):
        depth_label(twist, "x", ("a", 1), end=1)
    with pytest.raises(UnknownReferenceError, match="no crossing 'q'"):
        twist.stack("q")


# -- one test per validation rule ----------------------------------------------------------------


def _rules_in_model_source() -> set[str]:
    """Every rule string passed to ``_fail`` in _model.py."""
    tree = ast.parse(Path(model_module.__file__).read_text(encoding="utf-8"))
    rules = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "_fail":
            rule = node.args[1] if len(node.args) > 1 else None
            if rule is None:
                rule = next(k.value for k in node.keywords if k.arg == "rule")
            assert isinstance(rule, ast.Constant), ast.dump(node)
            rules.add(rule.value)
    return rules


def _raises(
    build: Any, error: type[InvalidConfigurationError], rule: str, *names: str
) -> InvalidConfigurationError:
    with pytest.raises(error) as info:
        build()
    err = info.value
    assert type(err) is error, f"{type(err).__name__} is not exactly {error.__name__}"
    assert err.rule == rule
    message = str(err)
    for name in names:
        assert name in message, f"{name!r} not named in {message!r}"
    assert f"[rule: {rule}]" in message
    return err


TESTED_RULES: set[str] = set()


def rule_test(rule: str) -> Any:
    TESTED_RULES.add(rule)
    return lambda f: f


def test_every_rule_in_the_model_has_a_test() -> None:
    assert _rules_in_model_source() == TESTED_RULES


def _geo(**kw: Any) -> Geometry:
    return Geometry(**kw)


@rule_test("cable-name-nonempty")
def test_rule_cable_name_nonempty() -> None:
    build = lambda: from_pass_sequences({"": []})  # noqa: E731
    _raises(build, InvalidConfigurationError, "cable-name-nonempty", "position 0")


@rule_test("cable-name-unique")
def test_rule_cable_name_unique() -> None:
    build = lambda: Configuration(cables=(Cable(name="a"), Cable(name="a")))  # noqa: E731
    _raises(build, InvalidConfigurationError, "cable-name-unique", "'a'")


@rule_test("crossing-name-nonempty")
def test_rule_crossing_name_nonempty() -> None:
    build = lambda: from_pass_sequences({"a": [("", 0), ("", 1)]})  # noqa: E731
    _raises(build, InvalidConfigurationError, "crossing-name-nonempty", "cable 'a'", "pass 0")


@rule_test("depth-nonnegative")
def test_rule_depth_nonnegative() -> None:
    build = lambda: from_pass_sequences({"a": [("x", 0)], "b": [("x", -1)]})  # noqa: E731
    _raises(build, InvalidConfigurationError, "depth-nonnegative", "cable 'b'", "'x'", "-1")


@rule_test("strict-stack")
def test_rule_strict_stack_duplicate_depth() -> None:
    build = lambda: from_pass_sequences({"a": [("x", 0)], "b": [("x", 0)]})  # noqa: E731
    _raises(build, InvalidConfigurationError, "strict-stack", "'x'", "cable 'a'", "cable 'b'")


def test_rule_strict_stack_gap_in_depths() -> None:
    build = lambda: from_pass_sequences({"a": [("x", 0)], "b": [("x", 2)]})  # noqa: E731
    _raises(build, InvalidConfigurationError, "strict-stack", "'x'", "missing [1]")


@rule_test("crossing-has-two-passes")
def test_rule_crossing_has_two_passes() -> None:
    build = lambda: from_pass_sequences({"a": [("x", 0), ("y", 0)], "b": [("x", 1)]})  # noqa: E731
    _raises(build, InvalidConfigurationError, "crossing-has-two-passes", "'y'", "cable 'a'")


KINK_MAP = {"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}


@rule_test("rotation-crossing-known")
def test_rule_rotation_crossing_known() -> None:
    build = lambda: from_pass_sequences(KINK, planar_map={**KINK_MAP, "ghost": []})  # noqa: E731
    _raises(build, NotPlanarError, "rotation-crossing-known", "ghost")


@rule_test("rotation-covers-crossings")
def test_rule_rotation_covers_crossings() -> None:
    build = lambda: from_pass_sequences(TWIST, planar_map=KINK_MAP)  # noqa: E731
    _raises(build, NotPlanarError, "rotation-covers-crossings", "'y'")


@rule_test("rotation-half-edges")
def test_rule_rotation_half_edges() -> None:
    bad = {"x": [(0, 0), (1, 0), (0, 1), (0, 1)]}
    build = lambda: from_pass_sequences(KINK, planar_map=bad)  # noqa: E731
    _raises(build, NotPlanarError, "rotation-half-edges", "'x'", "4 half-edges")


@rule_test("rotation-opposite")
def test_rule_rotation_opposite() -> None:
    bad = {"x": [(0, 0), (0, 1), (1, 0), (1, 1)]}
    build = lambda: from_pass_sequences(KINK, planar_map=bad)  # noqa: E731
    _raises(build, NotPlanarError, "rotation-opposite", "'x'", "depth 0")


@rule_test("finite-coordinates")
def test_rule_finite_coordinates() -> None:
    build = lambda: from_pass_sequences(  # noqa: E731
        {"a": []}, end_positions=[((0.0, math.nan), (1.0, 1.0))]
    )
    _raises(build, GeometryError, "finite-coordinates", "cable 'a' end 0", "nan")
    inf_crossing = _geo(ends=(((0, 0), (1, 1)), ((0, 1), (1, 0))), crossings={"x": (math.inf, 0)})
    build = lambda: Configuration(  # noqa: E731
        cables=from_pass_sequences(TWIST).cables, geometry=inf_crossing
    )
    _raises(build, GeometryError, "finite-coordinates", "crossing 'x'", "inf")


@rule_test("planar-map-on-sphere")
def test_rule_planar_map_on_sphere() -> None:
    # One cable, Gauss word x y x y, both crossings turned the same way: only a torus has it.
    seq = {"a": [("x", 0), ("y", 0), ("x", 1), ("y", 1)]}
    turn = [(0, 0), (1, 0), (0, 1), (1, 1)]
    build = lambda: from_pass_sequences(seq, planar_map={"x": turn, "y": turn})  # noqa: E731
    _raises(build, NotPlanarError, "planar-map-on-sphere", "['a']", "Euler characteristic 0")


@rule_test("geometry-ends-per-cable")
def test_rule_geometry_ends_per_cable() -> None:
    build = lambda: from_pass_sequences(TWIST, end_positions=[((0, 0), (1, 1))])  # noqa: E731
    _raises(build, GeometryError, "geometry-ends-per-cable", "1 cables", "has 2")


@rule_test("geometry-crossing-known")
def test_rule_geometry_crossing_known() -> None:
    geometry = _geo(ends=(((0, 0), (1, 1)),), crossings={"zz": (0.5, 0.5)})
    build = lambda: Configuration(cables=(Cable(name="a"),), geometry=geometry)  # noqa: E731
    _raises(build, GeometryError, "geometry-crossing-known", "'zz'")


@rule_test("bounds-order")
def test_rule_bounds_order() -> None:
    build = lambda: from_pass_sequences(  # noqa: E731
        {"a": []}, end_positions=[((0, 0), (1, 1))], bounds=(1.0, 0.0, 0.0, 1.0)
    )
    _raises(build, GeometryError, "bounds-order", "(1.0, 0.0, 0.0, 1.0)")


@rule_test("geometry-edges-per-cable")
def test_rule_geometry_edges_per_cable_count_of_cables() -> None:
    geometry = _geo(ends=(((0, 0), (1, 1)),), edges=())
    build = lambda: Configuration(cables=(Cable(name="a"),), geometry=geometry)  # noqa: E731
    _raises(build, GeometryError, "geometry-edges-per-cable", "0 cables")


def test_rule_geometry_edges_per_cable_count_of_segments() -> None:
    geometry = _geo(ends=(((0, 0), (1, 1)),), edges=((None, None),))
    build = lambda: Configuration(cables=(Cable(name="a"),), geometry=geometry)  # noqa: E731
    _raises(build, GeometryError, "geometry-edges-per-cable", "cable 'a'", "1 segments")


@rule_test("polyline-two-points")
def test_rule_polyline_two_points() -> None:
    geometry = _geo(ends=(((0, 0), (1, 1)),), edges=(((((0.0, 0.0)),),),))
    build = lambda: Configuration(cables=(Cable(name="a"),), geometry=geometry)  # noqa: E731
    _raises(build, GeometryError, "polyline-two-points", "cable 'a' segment 0")


@rule_test("polyline-joins-vertices")
def test_rule_polyline_joins_vertices() -> None:
    geometry = _geo(ends=(((0, 0), (1, 1)),), edges=((((0.0, 0.0), (1.0, 0.5)),),))
    build = lambda: Configuration(cables=(Cable(name="a"),), geometry=geometry)  # noqa: E731
    _raises(build, GeometryError, "polyline-joins-vertices", "cable 'a' segment 0", "(1.0, 1.0)")


def test_validation_errors_are_knotgraph_and_value_errors() -> None:
    with pytest.raises(KnotGraphError):
        from_pass_sequences({"a": [("x", 0)]})
    with pytest.raises(ValueError, match="crossing-has-two-passes"):
        from_pass_sequences({"a": [("x", 0)]})


def test_model_is_frozen_and_hashable() -> None:
    twist = from_pass_sequences(TWIST)
    assert hash(twist) == hash(from_pass_sequences(TWIST))
    assert twist.cables[0].passes[0] == Pass("x", 0)
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        twist.cables = ()  # type: ignore[misc]
    assert HalfEdge(0, 1).side == 1


@rule_test("coordinate-range")
def test_rule_coordinate_range() -> None:
    build = lambda: from_pass_sequences(  # noqa: E731
        {"a": []}, end_positions=[((0.0, 0.0), (2e6, 1.0))]
    )
    _raises(build, GeometryError, "coordinate-range", "cable 'a' end 1", "2000000.0")


@rule_test("name-is-text")
def test_rule_name_is_text() -> None:
    build = lambda: from_pass_sequences({"a\ud800": []})  # noqa: E731
    _raises(build, InvalidConfigurationError, "name-is-text", "position 0")


# -- immutability (issue #19 item 5) -----------------------------------------------------------

PLACED = {"a": ((0.0, 0.0), (0.2, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))}
TWIST_MAP = {"x": [(0, 0), (1, 0), (0, 1), (1, 1)], "y": [(0, 0), (1, 0), (0, 1), (1, 1)]}


def _mapped_and_placed() -> Configuration:
    plain = from_pass_sequences(TWIST, planar_map=TWIST_MAP, end_positions=PLACED)
    assert plain.geometry is not None
    geometry = plain.geometry.model_copy(update={"crossings": {"x": (0.1, 0.05)}})
    return Configuration(cables=plain.cables, planar_map=plain.planar_map, geometry=geometry)


def _mutations(config: Configuration) -> list[tuple[str, Any]]:
    assert config.planar_map is not None and config.geometry is not None
    planar_map: Any = config.planar_map
    crossings: Any = config.geometry.crossings
    return [
        ("planar_map[k] = v", lambda: planar_map.__setitem__("x", ())),
        ("del planar_map[k]", lambda: planar_map.__delitem__("x")),
        ("planar_map.update", lambda: planar_map.update({"x": ()})),
        ("planar_map.pop", lambda: planar_map.pop("x")),
        ("planar_map.popitem", lambda: planar_map.popitem()),
        ("planar_map.clear", lambda: planar_map.clear()),
        ("planar_map.setdefault", lambda: planar_map.setdefault("z", ())),
        ("planar_map |= ...", lambda: planar_map.__ior__({"z": ()})),
        ("crossings[k] = v", lambda: crossings.__setitem__("x", (9.0, 9.0))),
        ("crossings[new] = v", lambda: crossings.__setitem__("y", (9.0, 9.0))),
        ("del crossings[k]", lambda: crossings.__delitem__("x")),
        ("crossings.update", lambda: crossings.update(y=(1.0, 1.0))),
        ("crossings.clear", lambda: crossings.clear()),
    ]


def test_mappings_of_a_configuration_are_read_only() -> None:
    config = _mapped_and_placed()
    before = to_json(config)
    classified = classify(config)
    for what, mutate in _mutations(config):
        with pytest.raises(TypeError, match="read-only"):
            mutate()
        assert to_json(config) == before, what
    assert classify(config) == classified
    assert isinstance(config.planar_map, Mapping) and config.planar_map == TWIST_MAP_AS_MODEL


TWIST_MAP_AS_MODEL = {c: tuple(HalfEdge(d, s) for d, s in r) for c, r in TWIST_MAP.items()}  # type: ignore[arg-type]


def test_sequences_of_a_configuration_are_tuples() -> None:
    config = _mapped_and_placed()
    assert config.geometry is not None and config.planar_map is not None
    containers: list[Any] = [
        config.cables,
        config.cables[0].passes,
        config.cables[0].passes[0],
        config.planar_map["x"],
        config.planar_map["x"][0],
        config.geometry.ends,
        config.geometry.ends[0],
        config.geometry.ends[0][0],
        config.geometry.crossings["x"],
    ]
    for container in containers:
        assert isinstance(container, tuple), type(container)
        with pytest.raises((TypeError, AttributeError)):
            container.append(1)
        with pytest.raises(TypeError):
            container[0] = container[0]


def test_nested_models_refuse_attribute_assignment() -> None:
    config = _mapped_and_placed()
    assert config.geometry is not None
    targets: list[tuple[Any, str, Any]] = [
        (config, "cables", ()),
        (config, "planar_map", None),
        (config, "geometry", None),
        (config.cables[0], "name", "zz"),
        (config.cables[0], "passes", ()),
        (config.geometry, "crossings", {}),
        (config.geometry, "ends", ()),
        (config.geometry, "bounds", None),
    ]
    for model, attribute, value in targets:
        with pytest.raises(ValidationError, match="frozen"):
            setattr(model, attribute, value)
    with pytest.raises(AttributeError):
        config.cables[0].passes[0].depth = 5  # type: ignore[misc]


def test_every_way_of_making_a_configuration_freezes_its_mappings() -> None:
    config = _mapped_and_placed()
    assert config.geometry is not None
    made = [
        config,
        config.model_copy(),
        config.model_copy(deep=True),
        config.model_copy(update={"planar_map": dict(TWIST_MAP_AS_MODEL)}),
        Configuration.model_validate(config.model_dump()),
        Configuration.model_validate_json(config.model_dump_json()),
        Configuration.model_construct(
            cables=config.cables, planar_map=dict(TWIST_MAP_AS_MODEL), geometry=config.geometry
        ),
        pickle.loads(pickle.dumps(config)),
        copy.deepcopy(config),
    ]
    for other in made:
        assert other == config
        assert other.geometry is not None
        for mapping in (other.planar_map, other.geometry.crossings):
            with pytest.raises(TypeError, match="read-only"):
                mapping["x"] = ()  # type: ignore[index]
    geometries = [
        config.geometry.model_copy(update={"crossings": {"x": (0.0, 0.0)}}),
        Geometry.model_construct(ends=config.geometry.ends, crossings={"x": (0.0, 0.0)}),
        Geometry(ends=config.geometry.ends, crossings={"x": (0.0, 0.0)}),
    ]
    for geometry in geometries:
        with pytest.raises(TypeError, match="read-only"):
            geometry.crossings["x"] = (1.0, 1.0)  # type: ignore[index]
