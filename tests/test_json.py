"""JSON exchange format: exact round trips, the committed schema, and malformed documents."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from _gen import as_document, configurations
from knotgraph import (
    Configuration,
    canonical_form,
    configuration_json_schema,
    from_json,
    from_pass_sequences,
    to_json,
)
from knotgraph._json import SCHEMA_PATH, _schema_text
from knotgraph.exceptions import InvalidConfigurationError, KnotGraphError

ROOT = Path(__file__).resolve().parents[1]


@given(configurations(planar=None, geometry=None))
def test_exact_round_trip(config: Configuration) -> None:
    text = to_json(config)
    back = from_json(text)
    assert back == config
    assert to_json(back) == text
    assert from_json(text.encode()) == config
    assert from_json(to_json(config, indent=2)) == config


@given(configurations(planar=None, geometry=False))
def test_pass_sequences_round_trip(config: Configuration) -> None:
    """Pass sequences -> configuration -> JSON -> pass sequences."""
    sequences = {c.name: [tuple(p) for p in c.passes] for c in config.cables}
    document = json.loads(to_json(config))
    assert {c["name"]: [tuple(p) for p in c["passes"]] for c in document["cables"]} == sequences
    rebuilt = from_pass_sequences(
        sequences,
        planar_map=(
            {c: [tuple(h) for h in r] for c, r in config.planar_map.items()}
            if config.planar_map is not None
            else None
        ),
    )
    assert rebuilt == config


def test_documented_example() -> None:
    text = """
    {"cables": [{"name": "a", "passes": [["x", 0], ["y", 1]]},
                {"name": "b", "passes": [["x", 1], ["y", 0]]}],
     "planar_map": null, "geometry": null}
    """
    config = from_json(text)
    assert config.stack("y")[0].cable == "b"


def test_committed_schema_is_up_to_date() -> None:
    committed = (ROOT / SCHEMA_PATH).read_text(encoding="utf-8")
    assert committed == _schema_text(), (
        "docs/configuration.schema.json is stale; regenerate it with "
        "python -c 'import knotgraph._json as j; j.write_json_schema()'"
    )
    assert json.loads(committed) == configuration_json_schema()


def test_schema_shape() -> None:
    schema = configuration_json_schema()
    assert schema["$schema"].endswith("2020-12/schema")
    assert schema["additionalProperties"] is False
    assert set(schema["properties"]) == {"cables", "planar_map", "geometry"}


# -- malformed documents ---------------------------------------------------------------------


def _expect_clean_failure(text: str | bytes) -> BaseException:
    try:
        from_json(text)
    except (KnotGraphError, ValidationError) as err:
        return err
    except BaseException as err:  # pragma: no cover - the failure this test exists for
        pytest.fail(f"from_json raised {type(err).__name__}: {err!r} on {text!r:.200}")
    pytest.fail(f"from_json accepted {text!r:.200}")


@pytest.mark.parametrize(
    ("text", "rule"),
    [
        ("", "json-syntax"),
        ("{", "json-syntax"),
        ("[" * 100_000, "json-syntax"),
        (b"\xff\xfe", "json-syntax"),
        ('{"cables": [], "cables": []}', "json-duplicate-key"),
        ('{"cables": [], "geometry": {"ends": [], "bounds": [NaN, 0, 1, 1]}}', "json-nan"),
        ('{"cables": [], "geometry": {"ends": [], "bounds": [0, 0, Infinity, 1]}}', "json-nan"),
        ('{"cables": [], "geometry": {"ends": [], "bounds": [0, 0, 1e999, 1]}}', "json-schema"),
        (
            '{"cables": [], "geometry": {"ends": [], "bounds": [0, 0, 1' + "0" * 400 + ", 1]}}",
            "json-schema",
        ),
        ("[]", "json-schema"),
        ("null", "json-schema"),
        ("{}", "json-schema"),
        ('{"cables": [{"name": "a", "passes": [["x", "0"], ["x", 1]]}]}', "json-schema"),
        ('{"cables": [{"name": "a", "passes": [["x", true], ["x", 0]]}]}', "json-schema"),
        ('{"cables": [{"name": "a", "passes": [["x", 0.0], ["x", 1]]}]}', "json-schema"),
        ('{"cables": [{"name": 7, "passes": []}]}', "json-schema"),
        ('{"cables": [{"name": "a", "passes": [["x", 0, 1]]}]}', "json-schema"),
        ('{"cables": [{"name": "a"}], "colour": "red"}', "json-schema"),
        ('{"cables": [{"name": "a", "passes": [["x", 0]]}]}', "crossing-has-two-passes"),
        ('{"cables": [{"name": "a", "passes": [["x", 0], ["x", 0]]}]}', "strict-stack"),
        ('{"cables": [{"name": "a", "passes": [["x", 0], ["x", -5]]}]}', "depth-nonnegative"),
        (
            '{"cables": [{"name": "a", "passes": [["x", 0], ["x", 99999999999999999999999]]}]}',
            "strict-stack",
        ),
        ('{"cables": [{"name": "a"}], "planar_map": {"x": [[0, 2]]}}', "json-schema"),
        ('{"cables": [{"name": "a"}], "planar_map": {"x": [[0, 0]]}}', "rotation-crossing-known"),
        ('{"cables": [{"name": "a"}], "geometry": {"ends": []}}', "geometry-ends-per-cable"),
    ],
)
def test_malformed_documents(text: str | bytes, rule: str) -> None:
    err = _expect_clean_failure(text)
    assert isinstance(err, InvalidConfigurationError), repr(err)
    assert err.rule == rule


_json_leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
)
_json_value = st.recursive(
    _json_leaf,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    found = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            found += _paths(item, (*prefix, index))
    return found


def _replace(value: Any, path: tuple[Any, ...], new: Any) -> Any:
    if not path:
        return new
    head, *rest = path
    copy = dict(value) if isinstance(value, dict) else list(value)
    copy[head] = _replace(value[head], tuple(rest), new)
    return copy


def _delete(value: Any, path: tuple[Any, ...]) -> Any:
    head, *rest = path
    if rest:
        copy = dict(value) if isinstance(value, dict) else list(value)
        copy[head] = _delete(value[head], tuple(rest))
        return copy
    if isinstance(value, dict):
        return {k: v for k, v in value.items() if k != head}
    return value[:head] + value[head + 1 :]


@st.composite
def mutated_documents(draw: st.DrawFn) -> str:
    """A valid document with a few random changes: replaced, deleted or added values."""
    config = draw(configurations(planar=None, geometry=None))
    document: Any = as_document(config)
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(document)
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "delete", "add", "tweak"]))
        if action == "delete" and path:
            document = _delete(document, path)
        elif action == "add":
            target: Any = document
            for step in path:
                target = target[step]
            if isinstance(target, dict):
                document = _replace(
                    document, path, {**target, draw(st.text(max_size=6)): draw(_json_value)}
                )
            elif isinstance(target, list):
                document = _replace(document, path, [*target, draw(_json_value)])
        elif action == "tweak":
            target = document
            for step in path:
                target = target[step]
            if isinstance(target, bool) or not isinstance(target, int | float):
                continue
            new = draw(
                st.sampled_from(
                    [-1, 0, 1, 2, target + 1, -target, 10**40, 1e308, -(2**63), 0.5, math.nan]
                )
            )
            document = _replace(document, path, new)
        else:
            document = _replace(document, path, draw(_json_value))
    text = json.dumps(document, allow_nan=True)
    if draw(st.booleans()):  # also damage the text itself
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["", "}", "]", ",", '"', "\\", "NaN", "\ud800"]))
        text += text[cut:] if draw(st.booleans()) else ""
    return text


@given(mutated_documents())
def test_mutated_documents_fail_cleanly_or_parse(text: str) -> None:
    try:
        config = from_json(text)
    except (KnotGraphError, ValidationError):
        return
    # a mutation may leave a valid document: then it must round trip like any other
    assert from_json(to_json(config)) == config


@given(_json_value)
def test_arbitrary_json_values_fail_cleanly(value: Any) -> None:
    text = json.dumps(value, allow_nan=True)
    try:
        config = from_json(text)
    except (KnotGraphError, ValidationError):
        return
    assert isinstance(config, Configuration)


@given(st.text(max_size=40) | st.binary(max_size=40))
def test_arbitrary_text_fails_cleanly(text: str | bytes) -> None:
    try:
        from_json(text)
    except (KnotGraphError, ValidationError):
        return


@given(configurations(planar=None, geometry=None))
def test_inconsistent_stacks_in_documents(config: Configuration) -> None:
    """Moving one pass to another depth of its crossing always breaks the stack rule."""
    document = as_document(config)
    cables = [c for c in document["cables"] if c["passes"]]
    if not cables:
        return
    passes = cables[0]["passes"]
    name, depth = passes[0]
    k = len(config.stack(name))
    passes[0] = [name, (depth + 1) % k]
    err = _expect_clean_failure(json.dumps(document))
    assert isinstance(err, InvalidConfigurationError)
    assert err.rule == "strict-stack"
    assert repr(name) in str(err)


def test_canonical_form_survives_json() -> None:
    config = from_pass_sequences({"b": [("q", 1), ("p", 0)], "a": [("q", 0), ("p", 1)]})
    canon = canonical_form(config)
    assert from_json(to_json(canon)) == canon
