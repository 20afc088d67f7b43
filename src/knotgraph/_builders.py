"""Builders from the hand-written exchange format: pass sequences per cable."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from knotgraph._model import Configuration, Point
from knotgraph.exceptions import GeometryError, InputTypeError

__all__ = ["from_pass_sequences"]

PassSequences = Mapping[str, Sequence[tuple[str, int]]] | Sequence[Sequence[tuple[str, int]]]


def from_pass_sequences(
    cables: PassSequences,
    *,
    end_positions: Mapping[str, tuple[Point, Point]] | Sequence[tuple[Point, Point]] | None = None,
    planar_map: Mapping[str, Sequence[tuple[int, int]]] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
) -> Configuration:
    """Build a configuration from each cable's passes, walking from end 0 to end 1.

    Parameters
    ----------
    cables : mapping or sequence
        Cable name to its list of ``(crossing_label, depth)`` pairs, depth 0 meaning the top pass
        of that crossing. A plain sequence names the cables ``"0"``, ``"1"``, ...
    end_positions : mapping or sequence, optional
        The workspace (x, y) of end 0 and end 1 of each cable (by name, or in cable order).
    planar_map : mapping, optional
        Crossing label to the counter-clockwise order of its half-edges ``(depth, side)``, side 0
        pointing towards end 0 of that pass's cable.
    bounds : (xmin, ymin, xmax, ymax), optional
        Workspace bounds; only together with `end_positions`.

    Every value is taken as given, never converted: a depth is an ``int`` (not ``True``, ``0.9``
    or ``"1"``), a name a ``str``, a coordinate an ``int`` or ``float`` within
    :data:`~knotgraph._model.COORDINATE_LIMIT`.

    Returns
    -------
    Configuration
        The validated configuration.

    Raises
    ------
    InvalidConfigurationError
        If a rule of the model is broken; the message names the cable / crossing. Its
        subclasses: :class:`~knotgraph.exceptions.InputTypeError` where an argument is not a
        mapping or sequence of the documented shape, :class:`~knotgraph.exceptions.GeometryError`
        where `end_positions` misses or adds a cable (rule ``"geometry-ends-per-cable"``), where
        `bounds` come without `end_positions` (``"bounds-need-ends"``) or coordinates are not
        finite or out of range.
    pydantic.ValidationError
        If a value has the wrong type (a float or string depth, a non-string name, a point that
        is not two numbers); its message gives the location, such as ``cables.0.passes.1.1``.

    Examples
    --------
    One cable tied in an overhand knot (DESIGN's worked example):

    >>> from knotgraph import from_pass_sequences
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> overhand.crossing_count, overhand.pass_count
    (3, 6)
    """
    named = _named_cables(cables)
    document: dict[str, Any] = {
        "cables": [
            {"name": name, "passes": _ordered(seq, f"the passes of cable {name!r}")}
            for name, seq in named.items()
        ],
    }
    if end_positions is not None:
        document["geometry"] = {"ends": _ends(end_positions, named), "bounds": bounds}
    elif bounds is not None:
        raise GeometryError(
            "bounds were given without end_positions; a workspace rectangle needs the cables' "
            "end positions",
            rule="bounds-need-ends",
        )
    if planar_map is not None:
        if not isinstance(planar_map, Mapping):
            raise InputTypeError(
                f"planar_map must be a mapping of crossing to half-edges, got "
                f"{type(planar_map).__name__}"
            )
        document["planar_map"] = {
            c: _ordered(order, f"the rotation of crossing {c!r}") for c, order in planar_map.items()
        }
    return Configuration.model_validate(document)


def _ordered(value: Any, what: str) -> Any:
    """`value` if it is an ordered sequence (not a string, set or mapping); else raise."""
    if isinstance(value, str | bytes | bytearray) or not isinstance(value, Sequence):
        raise InputTypeError(
            f"{what} must be a list or tuple, got {type(value).__name__} {value!r:.40}"
        )
    return value


def _named_cables(cables: Any) -> dict[Any, Any]:
    if isinstance(cables, Mapping):
        return dict(cables.items())
    return {str(i): seq for i, seq in enumerate(_ordered(cables, "cables"))}


def _ends(end_positions: Any, named: Mapping[Any, Any]) -> Any:
    if not isinstance(end_positions, Mapping):
        return _ordered(end_positions, "end_positions")
    missing = [name for name in named if name not in end_positions]
    unknown = [name for name in end_positions if name not in named]
    if missing or unknown:
        parts = [f"no end positions for cable {missing[0]!r}"] if missing else []
        parts += [f"end positions for unknown cable {unknown[0]!r}"] if unknown else []
        raise GeometryError(
            f"end_positions must give both ends of every cable: {'; '.join(parts)}",
            rule="geometry-ends-per-cable",
        )
    return [end_positions[name] for name in named]
