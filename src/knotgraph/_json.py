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

import json
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from knotgraph._model import Configuration
from knotgraph.exceptions import InvalidConfigurationError, KnotGraphError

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
    """
    return config.model_dump_json(indent=indent)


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


def from_json(text: str | bytes | bytearray) -> Configuration:
    """Parse and validate a configuration from the JSON exchange format.

    Raises
    ------
    InvalidConfigurationError
        With ``rule`` ``"json-syntax"`` (not JSON, or not decodable), ``"json-nan"`` (``NaN`` or
        ``Infinity``), ``"json-duplicate-key"``, ``"json-unexpected"`` (any other failure while
        reading), or the rule of the diagram model that the document breaks (its subclasses
        :class:`~knotgraph.exceptions.GeometryError` and
        :class:`~knotgraph.exceptions.NotPlanarError` included).
    pydantic.ValidationError
        If the document does not have the shape of the schema (missing or unknown keys, wrong
        types); its message names the location.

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
    try:
        if not isinstance(text, str):
            text = bytes(text).decode("utf-8")
        json.loads(text, parse_constant=_reject_constant, object_pairs_hook=_no_duplicates)
        return Configuration.model_validate_json(text, strict=True)
    except (KnotGraphError, ValidationError):
        raise
    except (json.JSONDecodeError, UnicodeError, RecursionError) as err:
        raise InvalidConfigurationError(f"not a JSON document: {err}", rule="json-syntax") from None
    except Exception as err:  # the contract: only our errors or pydantic's
        raise InvalidConfigurationError(
            f"could not read the document: {type(err).__name__}: {err}", rule="json-unexpected"
        ) from None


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
    schema = Configuration.model_json_schema(mode="validation")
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
