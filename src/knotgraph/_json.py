"""The JSON exchange format of configurations.

A document is one JSON object, exactly the fields of :class:`~knotgraph.Configuration`:

.. code-block:: json

    {
      "cables": [
        {"name": "a", "passes": [["x", 0], ["y", 1]]},
        {"name": "b", "passes": [["x", 1], ["y", 0]]}
      ],
      "planar_map": null,
      "geometry": null
    }

- ``cables`` (required): the cables in order; each has a ``name`` (a non-empty string, unique)
  and ``passes``, its pass sequence walking from end 0 to end 1 as ``[crossing_label, depth]``
  pairs, depth 0 being the top pass of that crossing. The crossings and their stacks are read off
  the pass sequences: the passes naming one label must have the depths ``0 .. k-1``, ``k >= 2``.
- ``planar_map`` (optional, ``null`` when unknown): crossing label to the counter-clockwise list
  of its ``2k`` half-edges ``[depth, side]``, side 0 being the end towards the cable's end 0.
- ``geometry`` (optional): ``ends`` (per cable ``[[x0, y0], [x1, y1]]``, metres), ``crossings``
  (label to ``[x, y]``), ``edges`` (per cable one polyline ``[[x, y], ...]`` or ``null`` per
  segment, from the vertex nearer end 0) and ``bounds`` (``[xmin, ymin, xmax, ymax]``).

Unknown keys are rejected, numbers must be finite (no ``NaN`` / ``Infinity``), duplicate keys in
an object are rejected, and values are checked strictly (no ``"3"`` for ``3``, no ``true`` for
``1``). The JSON Schema is :func:`configuration_json_schema`; a copy is kept in
``docs/configuration.schema.json``; regenerate it from the repository root with
``python -c "import knotgraph._json as j; j.write_json_schema()"`` (a test checks it is current).

Examples
--------
>>> from knotgraph import from_pass_sequences
>>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
>>> text = to_json(twist)
>>> text[:52]
'{"cables":[{"name":"a","passes":[["x",0],["y",1]]},{'
>>> from_json(text) == twist
True
"""

from __future__ import annotations

import copy
import functools
import json
import math
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from knotgraph._model import Configuration
from knotgraph.exceptions import InputTypeError, InvalidConfigurationError, KnotGraphError

__all__ = [
    "SCHEMA_PATH",
    "configuration_json_schema",
    "from_json",
    "to_json",
    "write_json_schema",
]

#: Where the committed copy of the JSON Schema lives, relative to the repository root.
SCHEMA_PATH = Path("docs") / "configuration.schema.json"

_SCHEMA_ID = "https://knotgraph.invalid/configuration.schema.json"


def to_json(config: Configuration, *, indent: int | None = None) -> str:
    """Serialise a configuration (geometry included) to the JSON exchange format.

    Floats are written in their shortest round-tripping form, so :func:`from_json` gives back an
    equal configuration.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> to_json(from_pass_sequences({"a": []}))
    '{"cables":[{"name":"a","passes":[]}],"planar_map":null,"geometry":null}'

    Raises
    ------
    InputTypeError
        If `config` is not a :class:`~knotgraph.Configuration` or `indent` is not ``None`` or
        an int from 0 to 64.
    """
    if not isinstance(config, Configuration):
        raise InputTypeError(f"to_json needs a Configuration, got {type(config).__name__}")
    if indent is not None and (type(indent) is not int or not 0 <= indent <= _MAX_INDENT):
        raise InputTypeError(
            f"indent must be None or an int from 0 to {_MAX_INDENT}, got {indent!r:.40}"
        )
    return config.model_dump_json(indent=indent)


_MAX_INDENT = 64


def _reject_constant(token: str) -> Any:
    raise InvalidConfigurationError(
        f"JSON number {token} is not allowed; coordinates must be finite", rule="json-nan"
    )


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise InvalidConfigurationError(
                f"JSON object has the key {key!r} twice", rule="json-duplicate-key"
            )
        result[key] = value
    return result


_JSON_TYPES: dict[str, tuple[type, ...]] = {
    "object": (dict,),
    "array": (list,),
    "string": (str,),
    "integer": (int,),
    "number": (int, float),
    "null": (type(None),),
}


class _SchemaMismatchError(Exception):
    """A value that does not match the schema (turned into an InvalidConfigurationError)."""


def _type_error(where: str, message: str) -> _SchemaMismatchError:
    return _SchemaMismatchError(f"{where}: {message}")


def _as_float(value: Any) -> float:
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _may_match(value: Any, schema: dict[str, Any], defs: dict[str, Any]) -> bool:
    """Whether `schema`'s top-level JSON type admits `value` (a cheap filter for ``anyOf``)."""
    if "$ref" in schema:
        schema = defs[schema["$ref"].rsplit("/", 1)[-1]]
    kind = schema.get("type")
    return kind is None or (isinstance(value, _JSON_TYPES[kind]) and not isinstance(value, bool))


def _check_schema(value: Any, schema: dict[str, Any], defs: dict[str, Any], where: str) -> None:
    """Check `value` against the subset of JSON Schema that pydantic emits for the model.

    pydantic validates the tuple-like fields (passes, half-edges, bounds) leniently even in
    strict mode (``"3"`` or ``true`` for an integer); this check makes the schema authoritative.
    """
    if "$ref" in schema:
        _check_schema(value, defs[schema["$ref"].rsplit("/", 1)[-1]], defs, where)
        return
    if "anyOf" in schema:
        options = [o for o in schema["anyOf"] if _may_match(value, o, defs)]
        if len(options) == 1:  # the usual Optional[...]: report the real problem, not the union
            _check_schema(value, options[0], defs, where)
            return
        problems = []
        for option in options or schema["anyOf"]:
            try:
                _check_schema(value, option, defs, where)
            except _SchemaMismatchError as err:
                problems.append(str(err))
            else:
                return
        raise _type_error(where, "matches none of the allowed forms: " + " | ".join(problems))
    kind = schema.get("type")
    if kind is not None:
        allowed = _JSON_TYPES[kind]
        if isinstance(value, bool) or not isinstance(value, allowed):
            raise _type_error(where, f"expected {kind}, got {type(value).__name__} {value!r:.40}")
        if kind == "number" and not math.isfinite(_as_float(value)):
            raise _type_error(where, f"the number {value!r:.40} is not finite as a float")
    if "enum" in schema and value not in schema["enum"]:
        raise _type_error(where, f"{value!r:.40} is not one of {schema['enum']}")
    if isinstance(value, list):
        lo, hi = schema.get("minItems", 0), schema.get("maxItems", len(value))
        if not lo <= len(value) <= hi:
            raise _type_error(where, f"expected {lo}..{hi} items, got {len(value)}")
        prefix = schema.get("prefixItems", [])
        for index, item in enumerate(value):
            sub = prefix[index] if index < len(prefix) else schema.get("items")
            if sub is not None:
                _check_schema(item, sub, defs, f"{where}[{index}]")
    elif isinstance(value, dict):
        properties = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                raise _type_error(where, f"missing required key {key!r}")
        extra = schema.get("additionalProperties", True)
        for key, item in value.items():
            if key in properties:
                _check_schema(item, properties[key], defs, f"{where}.{key}")
            elif extra is False:
                raise _type_error(where, f"unknown key {key!r}")
            elif isinstance(extra, dict):
                _check_schema(item, extra, defs, f"{where}.{key}")


def from_json(text: str | bytes | bytearray) -> Configuration:
    """Parse and validate a configuration from the JSON exchange format.

    Raises
    ------
    InputTypeError
        If `text` is not a ``str``, ``bytes`` or ``bytearray``.
    InvalidConfigurationError
        With ``rule`` ``"json-syntax"`` (not JSON, or not decodable), ``"json-nan"`` (``NaN`` or
        ``Infinity``), ``"json-duplicate-key"``, ``"json-schema"`` (a value of the wrong JSON
        type, a missing or unknown key, a wrong length, a number too large to be finite; the
        message gives the path, such as ``$.cables[0].passes[1][1]``), ``"json-unexpected"``
        (any other failure while reading), or the rule of the diagram model that the document
        breaks (its subclasses :class:`~knotgraph.exceptions.GeometryError` and
        :class:`~knotgraph.exceptions.NotPlanarError` included).
    pydantic.ValidationError
        If a value passes the schema but not the model's field validation (for instance a
        number too large to be a finite float); its message names the location.

    Examples
    --------
    >>> from_json('{"cables": [{"name": "a", "passes": [["x", 0]]}]}')
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.InvalidConfigurationError: crossing 'x' has one pass ...
    >>> from_json("{")
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.InvalidConfigurationError: not a JSON document: ... [rule: json-syntax]
    """
    if not isinstance(text, str | bytes | bytearray):
        raise InputTypeError(f"from_json reads str, bytes or bytearray, got {type(text).__name__}")
    try:
        if not isinstance(text, str):
            text = bytes(text).decode("utf-8")
        document = json.loads(
            text, parse_constant=_reject_constant, object_pairs_hook=_no_duplicates
        )
        schema = _model_schema()
        try:
            _check_schema(document, schema, schema.get("$defs", {}), "$")
        except _SchemaMismatchError as err:
            raise InvalidConfigurationError(str(err), rule="json-schema") from None
        return Configuration.model_validate_json(text, strict=True)
    except (KnotGraphError, ValidationError):
        raise
    except (json.JSONDecodeError, UnicodeError, RecursionError) as err:
        raise InvalidConfigurationError(f"not a JSON document: {err}", rule="json-syntax") from None
    except Exception as err:  # the contract: only our errors or pydantic's
        raise InvalidConfigurationError(
            f"could not read the document: {type(err).__name__}: {err}", rule="json-unexpected"
        ) from None


@functools.cache
def _model_schema() -> dict[str, Any]:
    return Configuration.model_json_schema(mode="validation")


def configuration_json_schema() -> dict[str, Any]:
    """Return the JSON Schema (draft 2020-12) of the JSON exchange format.

    The schema describes the document's shape; the rules that tie parts together (strict
    stacks, rotations, geometry per cable) are checked by :func:`from_json`, not the schema.

    Examples
    --------
    >>> schema = configuration_json_schema()
    >>> schema["title"], schema["required"]
    ('Configuration', ['cables'])
    """
    schema = copy.deepcopy(_model_schema())
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": _SCHEMA_ID,
        **schema,
    }


def _schema_text() -> str:
    return json.dumps(configuration_json_schema(), indent=2, sort_keys=True) + "\n"


def write_json_schema(path: str | Path = SCHEMA_PATH) -> Path:
    """Write the JSON Schema to `path` (default ``docs/configuration.schema.json``).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(_schema_text(), encoding="utf-8")
    return target
