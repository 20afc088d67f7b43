"""Hostile input to every public builder and loader (issue #19, items 4 and 5).

Reproducers first, one regression test each; then a hypothesis fuzz over
:func:`~knotgraph.from_pass_sequences`, ``Configuration(...)`` / ``model_validate`` /
``model_validate_json`` and :func:`~knotgraph.from_json` / :func:`~knotgraph.to_json` with
hostile values (wrong types, NaN / infinite / huge floats, bools, negative and huge ints,
empty / unicode / odd names, missing and extra keys, deep nesting). The contract: only a
:class:`~knotgraph.KnotGraphError` or pydantic's ``ValidationError`` comes out, and everything
accepted round-trips exactly through JSON and can be planned. Run with
``--hypothesis-show-statistics`` to see how many examples were accepted or rejected, and how.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from _gen import as_document, configurations
from knotgraph import (
    Configuration,
    Geometry,
    KnotGraphError,
    disentangle,
    from_json,
    from_pass_sequences,
    plan_next_move,
    to_json,
)
from knotgraph._model import COORDINATE_LIMIT
from knotgraph.exceptions import GeometryError, InputTypeError, InvalidConfigurationError

TWIST = {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]}
ENDS = {"a": ((0.0, 0.0), (0.2, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))}
KINK_MAP = {"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}


def _rule(build: Callable[[], object], cls: type[Exception], rule: str, *needles: str) -> None:
    with pytest.raises(cls) as info:
        build()
    assert getattr(info.value, "rule", None) == rule, info.value
    for needle in needles:
        assert needle in str(info.value)


def _invalid_type(build: Callable[[], object], *where: str) -> None:
    with pytest.raises(ValidationError) as info:
        build()
    locations = {".".join(str(p) for p in e["loc"]) for e in info.value.errors()}
    for loc in where:
        assert loc in locations, locations


# -- item 4: reproducers -----------------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_non_finite_bounds_are_rejected(bad: float) -> None:
    build = lambda: from_pass_sequences(TWIST, end_positions=ENDS, bounds=(bad, 0.0, 1.0, 1.0))  # noqa: E731
    _rule(build, GeometryError, "finite-coordinates", "bounds")
    geometry = Geometry(ends=tuple(ENDS.values()), bounds=(-1.0, -1.0, 1.0, bad))
    cables = from_pass_sequences(TWIST).cables
    _rule(
        lambda: Configuration(cables=cables, geometry=geometry), GeometryError, "finite-coordinates"
    )


def test_finite_bounds_still_plan_and_round_trip() -> None:
    config = from_pass_sequences(TWIST, end_positions=ENDS, bounds=(-0.05, -0.05, 0.25, 0.15))
    assert from_json(to_json(config)) == config
    assert disentangle(config).moves[-1].kind == "done"


@pytest.mark.parametrize("depth", [0.9, 1.0, "1", True, None])
def test_depths_are_not_coerced(depth: Any) -> None:
    _invalid_type(
        lambda: from_pass_sequences({"a": [("x", 0), ("x", depth)]}), "cables.0.passes.1.1"
    )
    document = {"cables": [{"name": "a", "passes": [["x", 0], ["x", depth]]}]}
    _invalid_type(lambda: Configuration.model_validate(document), "cables.0.passes.1.1")


@pytest.mark.parametrize("side", [True, 1.0, "1"])
def test_half_edge_sides_are_not_coerced(side: Any) -> None:
    rotation = {"x": [(0, 0), (1, 0), (0, side), (1, 1)]}
    _invalid_type(
        lambda: from_pass_sequences({"a": [("x", 0), ("x", 1)]}, planar_map=rotation),
        "planar_map.x.2.1",
    )


@pytest.mark.parametrize("label", [1, 1.5, None, b"x"])
def test_names_are_not_coerced(label: Any) -> None:
    _invalid_type(
        lambda: from_pass_sequences({"a": [(label, 0), (label, 1)]}), "cables.0.passes.0.0"
    )
    _invalid_type(lambda: from_pass_sequences({label: []}), "cables.0.name")
    _invalid_type(lambda: from_pass_sequences({"a": [("x", 0), ("x", 1)]}, planar_map={label: []}))


@pytest.mark.parametrize("coordinate", [True, "0.5", None])
def test_coordinates_are_not_coerced(coordinate: Any) -> None:
    _invalid_type(
        lambda: from_pass_sequences({"a": []}, end_positions=[((0.0, coordinate), (1, 1))]),
        "geometry.ends.0.0.1",
    )


def test_end_positions_missing_a_cable_is_a_geometry_error() -> None:
    build = lambda: from_pass_sequences({"a": [], "b": []}, end_positions={"a": ((0, 0), (1, 0))})  # noqa: E731
    _rule(build, GeometryError, "geometry-ends-per-cable", "cable 'b'")


def test_end_positions_for_an_unknown_cable_are_not_dropped() -> None:
    ends = {"a": ((0, 0), (1, 0)), "ghost": ((0, 1), (1, 1))}
    _rule(
        lambda: from_pass_sequences({"a": []}, end_positions=ends),
        GeometryError,
        "geometry-ends-per-cable",
        "'ghost'",
    )


def test_bounds_without_end_positions_are_not_dropped() -> None:
    build = lambda: from_pass_sequences({"a": []}, bounds=(0.0, 0.0, 1.0, 1.0))  # noqa: E731
    _rule(build, GeometryError, "bounds-need-ends", "end_positions")


@pytest.mark.parametrize("huge", [1e154, -1e154, 1e308, COORDINATE_LIMIT * 1.0000001])
def test_coordinates_beyond_the_limit_are_rejected(huge: float) -> None:
    ends = {"a": ((0.0, 0.0), (huge, 0.0)), "b": ((0.0, 0.1), (0.2, 0.1))}
    _rule(
        lambda: from_pass_sequences(TWIST, end_positions=ends),
        GeometryError,
        "coordinate-range",
        "cable 'a' end 1",
    )
    bounds = (-huge, -1.0, 1.0, 1.0) if huge > 0 else (huge, -1.0, 1.0, 1.0)
    _rule(
        lambda: from_pass_sequences(TWIST, end_positions=ENDS, bounds=bounds),
        GeometryError,
        "coordinate-range",
        "bounds",
    )


def test_coordinates_at_the_limit_plan() -> None:
    s = COORDINATE_LIMIT
    ends = {"a": ((-s, -s), (s, -s)), "b": ((-s, s), (s, s))}
    config = from_pass_sequences(TWIST, end_positions=ends, bounds=(-s, -s, s, s))
    assert from_json(to_json(config)) == config
    assert disentangle(config).moves[-1].kind == "done"


@pytest.mark.parametrize("name", ["\ud800", "a\udfffb"])
def test_names_that_cannot_be_written_as_json_are_rejected(name: str) -> None:
    _rule(
        lambda: from_pass_sequences({name: []}),
        InvalidConfigurationError,
        "name-is-text",
        "position 0",
    )
    _rule(
        lambda: from_pass_sequences({"a": [(name, 0), (name, 1)]}),
        InvalidConfigurationError,
        "name-is-text",
        "cable 'a' pass 0",
    )


def test_odd_but_valid_names_round_trip() -> None:
    config = from_pass_sequences({"\x00": [("名", 0), ("名", 1)], " ": [], "é\n": []})
    assert from_json(to_json(config)) == config


@pytest.mark.parametrize(
    ("build", "needle"),
    [
        (lambda: from_pass_sequences(5), "cables"),
        (lambda: from_pass_sequences("ab"), "cables"),
        (lambda: from_pass_sequences({"a": {("x", 0), ("x", 1)}}), "cable 'a'"),
        (lambda: from_pass_sequences({"a": "x0"}), "cable 'a'"),
        (lambda: from_pass_sequences({"a": []}, planar_map=[("x", [])]), "planar_map"),
        (lambda: from_pass_sequences({"a": [("x", 0), ("x", 1)]}, planar_map={"x": 5}), "'x'"),
        (lambda: from_pass_sequences({"a": []}, end_positions=7), "end_positions"),
        (lambda: to_json({"cables": []}), "Configuration"),
        (lambda: to_json(from_pass_sequences({"a": []}), indent=-1), "indent"),
        (lambda: to_json(from_pass_sequences({"a": []}), indent=True), "indent"),
        (lambda: from_json(10**10), "str"),
        (lambda: from_json(None), "str"),
    ],
)
def test_wrong_shapes_are_input_type_errors(build: Callable[[], object], needle: str) -> None:
    with pytest.raises(InputTypeError, match="input-type") as info:
        build()
    assert isinstance(info.value, TypeError) and isinstance(info.value, KnotGraphError)
    assert needle in str(info.value)


def test_sets_are_not_taken_for_ordered_fields() -> None:
    document = {"cables": [{"name": "a", "passes": {("x", 0), ("x", 1)}}]}
    _invalid_type(lambda: Configuration.model_validate(document), "cables.0.passes")
    _invalid_type(lambda: Configuration(cables=frozenset()), "cables")


# -- the fuzz ----------------------------------------------------------------------------------

_ODD_NAMES = ["", " ", "\x00", "\ud800", "é", "名前", "a" * 300, "\n", "x0", "0", "$", "-"]
_ODD_FLOATS = [math.nan, math.inf, -math.inf, 1e154, -1e308, 1e308, 5e-324, -0.0, 0.9, 1.5, 2.0]
_ODD_INTS = [-1, 0, 1, 2, 3, 2**31, 2**63, -(2**63), 10**30, 10**400]

_leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from(_ODD_INTS),
    st.integers(-3, 5),
    st.sampled_from(_ODD_FLOATS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(_ODD_NAMES),
    st.text(max_size=4),
    st.binary(max_size=3),
)
_hostile = st.recursive(
    _leaf,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.tuples(inner, inner),
        st.dictionaries(st.sampled_from(_ODD_NAMES) | st.text(max_size=3), inner, max_size=3),
        st.frozensets(st.integers(0, 3), max_size=3),
    ),
    max_leaves=8,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    found = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _paths(item, (*prefix, key))
    elif isinstance(value, list | tuple):
        for index, item in enumerate(value):
            found += _paths(item, (*prefix, index))
    return found


def _edit(value: Any, path: tuple[Any, ...], action: Callable[[Any], Any]) -> Any:
    if not path:
        return action(value)
    head, *rest = path
    if isinstance(value, dict):
        return {k: (_edit(v, tuple(rest), action) if k == head else v) for k, v in value.items()}
    items = [(_edit(v, tuple(rest), action) if i == head else v) for i, v in enumerate(value)]
    return type(value)(items) if isinstance(value, tuple) else items


@st.composite
def _mutated(draw: st.DrawFn, value: Any) -> Any:
    """`value` with one to three hostile edits: a replaced, deleted, added or renamed part."""
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(_paths(value)))
        kind = draw(st.sampled_from(["replace", "replace", "delete", "add", "rename", "nest"]))
        if kind == "replace":
            new = draw(_hostile)
            value = _edit(value, path, lambda _old, new=new: new)
        elif kind == "nest":
            depth = draw(st.integers(1, 60))
            value = _edit(value, path, lambda old, depth=depth: _nested(old, depth))
        elif kind == "delete" and path:
            parent, last = path[:-1], path[-1]
            value = _edit(value, parent, lambda old, last=last: _without(old, last))
        elif kind == "add":
            key, new = draw(st.sampled_from(_ODD_NAMES)), draw(_hostile)
            value = _edit(value, path, lambda old, key=key, new=new: _with(old, key, new))
        elif kind == "rename" and path and isinstance(path[-1], str):
            key, last = draw(st.sampled_from(_ODD_NAMES)), path[-1]
            value = _edit(
                value, path[:-1], lambda old, key=key, last=last: _renamed(old, last, key)
            )
    return value


def _nested(value: Any, depth: int) -> Any:
    for _ in range(depth):
        value = [value]
    return value


def _without(value: Any, key: Any) -> Any:
    if isinstance(value, dict):
        return {k: v for k, v in value.items() if k != key}
    items = [v for i, v in enumerate(value) if i != key]
    return type(value)(items) if isinstance(value, tuple) else items


def _with(value: Any, key: str, new: Any) -> Any:
    if isinstance(value, dict):
        return {**value, key: new}
    if isinstance(value, list | tuple):
        items = [*value, new]
        return type(value)(items) if isinstance(value, tuple) else items
    return value


def _renamed(value: Any, old: str, new: str) -> Any:
    if not isinstance(value, dict) or new in value:
        return value
    return {(new if k == old else k): v for k, v in value.items()}


def _accepted_contract(config: Configuration) -> None:
    """What an accepted configuration owes: an exact JSON round trip, and a plan."""
    assert isinstance(config, Configuration)
    text = to_json(config)
    back = from_json(text)
    assert back == config
    assert to_json(back) == text
    assert hash(back) == hash(config)
    move = plan_next_move(config)
    assert move.kind in ("reidemeister", "node_deletion", "cable_extraction", "done")


def _outcome(build: Callable[[], Configuration]) -> None:
    try:
        config = build()
    except (KnotGraphError, ValidationError) as err:
        event(
            f"rejected: {type(err).__name__}" + (f" [{err.rule}]" if hasattr(err, "rule") else "")
        )
        return
    event("accepted")
    _accepted_contract(config)


def _as_python(config: Configuration) -> dict[str, Any]:
    """The arguments of from_pass_sequences that rebuild `config`."""
    arguments: dict[str, Any] = {
        "cables": {c.name: [tuple(p) for p in c.passes] for c in config.cables}
    }
    if config.planar_map is not None:
        arguments["planar_map"] = {c: [tuple(h) for h in r] for c, r in config.planar_map.items()}
    if (
        config.geometry is not None
        and not config.geometry.crossings
        and config.geometry.edges is None
    ):
        arguments["end_positions"] = {
            c.name: e for c, e in zip(config.cables, config.geometry.ends, strict=True)
        }
        if config.geometry.bounds is not None:
            arguments["bounds"] = tuple(config.geometry.bounds)
    return arguments


_FUZZ = settings(max_examples=300, deadline=None)


@_FUZZ
@given(st.data())
def test_fuzz_from_pass_sequences(data: st.DataObject) -> None:
    config = data.draw(configurations(planar=None, geometry=None, max_cables=3, max_crossings=4))
    arguments = data.draw(_mutated(_as_python(config)))
    if not isinstance(arguments, dict) or "cables" not in arguments:
        arguments = {"cables": arguments}
    keys = ("cables", "end_positions", "planar_map", "bounds")
    kwargs = {k: v for k, v in arguments.items() if k in keys[1:]}
    _outcome(lambda: from_pass_sequences(arguments["cables"], **kwargs))


@_FUZZ
@given(st.data())
def test_fuzz_model_validate(data: st.DataObject) -> None:
    config = data.draw(configurations(planar=None, geometry=None, max_cables=3, max_crossings=4))
    document = data.draw(_mutated(as_document(config)))
    _outcome(lambda: Configuration.model_validate(document))
    if isinstance(document, dict) and all(isinstance(k, str) for k in document):
        _outcome(lambda: Configuration(**document))


@_FUZZ
@given(st.data())
def test_fuzz_from_json(data: st.DataObject) -> None:
    config = data.draw(configurations(planar=None, geometry=None, max_cables=3, max_crossings=4))
    document = data.draw(_mutated(as_document(config)))
    try:
        text = json.dumps(document, allow_nan=True)
    except (TypeError, ValueError, RecursionError):  # bytes, frozensets: not JSON at all
        event("not expressible as JSON")
        return
    if data.draw(st.booleans()):
        raw: str | bytes = text.encode("utf-8", "surrogatepass")
        _outcome(lambda: from_json(raw))
    _outcome(lambda: from_json(text))
    _outcome(lambda: Configuration.model_validate_json(text.encode("utf-8", "surrogatepass")))


@settings(max_examples=200, deadline=None)
@given(configurations(planar=None, geometry=None, max_cables=3, max_crossings=4))
def test_fuzz_valid_configurations_round_trip(config: Configuration) -> None:
    _accepted_contract(config)
    assert from_pass_sequences(**_as_python(config)).cables == config.cables


def test_deeply_nested_json_is_a_clean_error() -> None:
    for depth in (100, 10_000, 200_000):
        text = '{"cables": ' + "[" * depth + "]" * depth + "}"
        with pytest.raises((KnotGraphError, ValidationError)):
            from_json(text)
