"""The configuration model: cables, passes, stacked crossings, planar map and geometry.

A :class:`Configuration` stores, per cable, the passes met walking from end 0 to end 1; each pass
names its crossing and its depth in that crossing's stack (0 = top). Everything else (stacks,
the multigraph view, depth labels X(v, e)) is derived from that one source of truth, so the model
cannot disagree with itself.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from functools import cached_property
from itertools import chain, repeat
from operator import itemgetter
from typing import Annotated, Any, Literal, NamedTuple, NoReturn, Self, TypeVar

import numpy as np
import numpy.typing as npt
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    WrapSerializer,
    model_validator,
)

from knotgraph._disjoint import DisjointSets
from knotgraph.exceptions import (
    GeometryError,
    InvalidConfigurationError,
    NotPlanarError,
    ReadOnlyError,
    UnknownReferenceError,
)

__all__ = [
    "COORDINATE_LIMIT",
    "Bounds",
    "Cable",
    "Configuration",
    "FrozenDict",
    "Geometry",
    "HalfEdge",
    "Pass",
    "PassRef",
    "Point",
    "Polyline",
    "check_coordinates",
]

_T = TypeVar("_T")
_S = TypeVar("_S", bound=np.generic)
_K = TypeVar("_K")
_V = TypeVar("_V")


def _reject_unordered(value: Any) -> Any:
    """Refuse a set (or a mapping) where an ordered sequence is expected: its order is arbitrary."""
    if isinstance(value, set | frozenset | Mapping):
        raise ValueError(
            f"expected an ordered sequence (list or tuple), got {type(value).__name__}"
        )
    return value


def _strict_side(value: Any) -> Any:
    """Refuse ``True`` / ``1.0`` / ``"1"`` for a half-edge side (pydantic's Literal takes them)."""
    if type(value) is not int:
        raise ValueError(f"a side is the int 0 or 1, got {type(value).__name__} {value!r:.40}")
    return value


Ordered = Annotated[tuple[_T, ...], BeforeValidator(_reject_unordered)]
"""A tuple field that takes a list or tuple, never a set (whose order is arbitrary)."""


class FrozenDict(dict[_K, _V]):
    """A read-only ``dict``: the mappings a :class:`Configuration` exposes cannot be changed.

    It is a ``dict`` subclass so that pydantic serialises it like any dict and ``==`` compares it
    with plain dicts; every method that would change it raises
    :class:`~knotgraph.exceptions.ReadOnlyError` (a ``TypeError``). Fields typed with it
    are declared as :class:`~collections.abc.Mapping`, so ``mypy`` also rejects item assignment.

    Examples
    --------
    >>> frozen = FrozenDict({"x": 1})
    >>> frozen["x"], frozen == {"x": 1}
    (1, True)
    >>> frozen["y"] = 2
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.ReadOnlyError: a configuration's mappings are read-only; ...
    """

    def _read_only(self, *args: Any, **kwargs: Any) -> NoReturn:
        raise ReadOnlyError(
            "a configuration's mappings are read-only; build a new configuration instead"
        )

    __setitem__ = _read_only
    __delitem__ = _read_only
    __ior__ = _read_only
    clear = _read_only
    pop = _read_only
    popitem = _read_only
    setdefault = _read_only
    update = _read_only

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(tuple(self.items()))

    def __reduce__(self) -> tuple[Any, ...]:  # pickle / deepcopy without __setitem__
        return (type(self), (dict(self),))

    def __repr__(self) -> str:
        return dict.__repr__(self)


def _freeze(value: Any) -> Any:
    return value if value is None or isinstance(value, FrozenDict) else FrozenDict(value)


def _serialise_mapping(value: Any, handler: Any) -> Any:
    return handler(dict(value))


ReadOnlyMapping = Annotated[Mapping[_K, _V], WrapSerializer(_serialise_mapping)]
"""A mapping field stored as a :class:`FrozenDict` (frozen after validation)."""

Coordinate = StrictFloat
"""A coordinate in metres: an int or a float, never a bool or a string."""

Point = tuple[Coordinate, Coordinate]
"""A workspace point (x, y) in metres."""

Polyline = Ordered[Point]
"""A polyline of workspace points, from one vertex of an edge to the other, both included."""

#: How far (metres) a polyline's first and last points may lie from the vertices they join.
VERTEX_TOLERANCE = 1e-6

#: The largest absolute value (metres) of any workspace coordinate. Coordinates outside
#: ``[-COORDINATE_LIMIT, COORDINATE_LIMIT]`` (a thousand kilometres) are rejected with the rule
#: ``"coordinate-range"``: far beyond any robot's workspace, yet small enough that squared
#: distances and cross products of coordinates can never overflow a float.
COORDINATE_LIMIT = 1e6


class Pass(NamedTuple):
    """One traversal of a crossing by a cable: the crossing's name and the depth (0 = top)."""

    crossing: StrictStr
    depth: StrictInt


class PassRef(NamedTuple):
    """A pass named by its cable and its index along the cable (0 = nearest end 0)."""

    cable: str
    index: int  # type: ignore[assignment]  # shadows tuple.index; the name is the concept


class HalfEdge(NamedTuple):
    """An edge end at a crossing: the pass (by depth) and the side (0 = towards end 0)."""

    depth: StrictInt
    side: Annotated[Literal[0, 1], BeforeValidator(_strict_side)]


class Bounds(NamedTuple):
    """Workspace bounds in metres."""

    xmin: Coordinate
    ymin: Coordinate
    xmax: Coordinate
    ymax: Coordinate


_FROZEN = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Cable(BaseModel):
    """An open cable: its name and its passes walking from end 0 to end 1.

    Examples
    --------
    >>> Cable(name="a", passes=[("x", 0), ("x", 1)]).passes
    (Pass(crossing='x', depth=0), Pass(crossing='x', depth=1))
    """

    model_config = _FROZEN

    name: StrictStr
    passes: Ordered[Pass] = ()

    def __repr__(self) -> str:
        """Field by field up to 2 passes; else one line of passes (the first 8)."""
        if len(self.passes) <= 2:
            return super().__repr__()
        return f"<Cable {self.name!r}: {len(self.passes)} passes {_pass_list(self.passes)}>"

    def __str__(self) -> str:
        """Every field, nested models included (the repr before the one-line summaries)."""
        return _full_repr(self)


class Geometry(BaseModel):
    """Optional workspace geometry of a configuration.

    Parameters
    ----------
    ends : tuple of ((x, y), (x, y))
        Per cable (in cable order) the positions of end 0 and end 1.
    crossings : Mapping
        Crossing name to its (x, y) position; may be empty. Read-only (a :class:`FrozenDict`).
    edges : tuple or None
        Per cable, one polyline (or ``None`` where unknown) for each of its ``len(passes) + 1``
        segments, from the vertex nearer end 0 to the vertex nearer end 1, both vertices included.
    bounds : Bounds or None
        The workspace rectangle.

    Every coordinate (bounds included) must be finite and at most :data:`COORDINATE_LIMIT`
    (10^6 m) in absolute value, an ``int`` or a ``float`` but never a ``bool`` or a string;
    the configuration checks this (rules ``"finite-coordinates"`` and ``"coordinate-range"``).
    """

    # NaN and infinities pass pydantic here so that the configuration's own rule
    # ("finite-coordinates") can name the cable or crossing that holds them.
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=True)

    ends: Ordered[tuple[Point, Point]]
    crossings: ReadOnlyMapping[StrictStr, Point] = {}
    edges: Ordered[Ordered[Polyline | None]] | None = None
    bounds: Bounds | None = None

    def model_post_init(self, context: Any, /) -> None:
        """Freeze the mapping (also after :meth:`model_construct`)."""
        self.__dict__["crossings"] = _freeze(self.__dict__.get("crossings", FrozenDict()))

    def __repr__(self) -> str:
        """One line of counts; ``str()`` and :meth:`model_dump` give the coordinates."""
        parts = [f"ends of {_plural(len(self.ends), 'cable')}"]
        parts.append(_plural(len(self.crossings), "crossing position"))
        if self.edges is not None:
            lines = [line for cable in self.edges for line in cable if line is not None]
            points = sum(len(line) for line in lines)
            parts.append(f"{_plural(len(lines), 'edge polyline')} ({points} points)")
        if self.bounds is not None:
            parts.append("bounds ({:g}, {:g}, {:g}, {:g})".format(*self.bounds))
        return f"<Geometry: {', '.join(parts)}>"

    def __str__(self) -> str:
        """Every field, nested models included (the repr before the one-line summaries)."""
        return _full_repr(self)

    def model_copy(self, *, update: Mapping[str, Any] | None = None, deep: bool = False) -> Self:
        """Copy, keeping the mapping read-only (an `update` is not validated)."""
        copied = super().model_copy(update=update, deep=deep)
        copied.model_post_init(None)
        return copied


class Configuration(BaseModel):
    """An overhead view of open cables: passes, stacked crossings, planar map and geometry.

    Build one with :func:`~knotgraph.from_pass_sequences`, :func:`~knotgraph.from_polylines`,
    :func:`~knotgraph.from_stacked_polylines` or :func:`~knotgraph.from_pd`; every rule of the
    diagram model is checked on construction and a broken rule raises
    :class:`~knotgraph.exceptions.InvalidConfigurationError` naming the cable or crossing.

    Parameters
    ----------
    cables : tuple of Cable
        The cables, each with its passes from end 0 to end 1.
    planar_map : Mapping or None
        Crossing name to the counter-clockwise cyclic order of its ``2k`` half-edges, or ``None``
        when the embedding is unknown. A pass's two half-edges are opposite (``k`` apart).
    geometry : Geometry or None
        Workspace positions and polylines, when known.

    A configuration is immutable all the way down: its models are frozen, its sequences tuples
    and its mappings read-only (:class:`FrozenDict`, typed :class:`~collections.abc.Mapping`),
    so the derived views and the cached classification cannot go stale. Values are never
    converted: depths and sides are ``int`` (not ``bool``, ``float`` or ``str``), names ``str``.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> twist = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> twist.crossing_names
    ('x', 'y')
    >>> twist.stack("x")
    (PassRef(cable='a', index=0), PassRef(cable='b', index=0))
    """

    model_config = _FROZEN

    cables: Ordered[Cable]
    planar_map: ReadOnlyMapping[StrictStr, Ordered[HalfEdge]] | None = None
    geometry: Geometry | None = None

    def model_post_init(self, context: Any, /) -> None:
        """Freeze the planar map (also after :meth:`model_construct`)."""
        self.__dict__["planar_map"] = _freeze(self.__dict__.get("planar_map"))

    def __repr__(self) -> str:
        """One line: counts, what is known, and the passes of a small configuration.

        ``str()`` and :meth:`model_dump` give every field.

        Examples
        --------
        >>> from knotgraph import from_pass_sequences
        >>> from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
        <Configuration: 2 cables, 2 crossings, no planar map, no geometry; a: x/0 y/1; b: x/1 y/0>
        """
        stacked = sum(len(s) > 2 for s in self._stacks.values())
        crossings = _plural(self.crossing_count, "crossing")
        if stacked:
            crossings += f" ({stacked} stacked)"
        parts = [_plural(len(self.cables), "cable"), crossings]
        parts.append("no planar map" if self.planar_map is None else "planar map")
        parts.append("no geometry" if self.geometry is None else "geometry")
        text = ", ".join(parts)
        if self.pass_count <= _CABLE_REPR_PASSES and len(self.cables) <= 4:
            text += "".join(
                f"; {c.name}: {_pass_list(c.passes, _CABLE_REPR_PASSES)}"
                if c.passes
                else f"; {c.name}: -"
                for c in self.cables
            )
        return f"<Configuration: {text}>"

    def __str__(self) -> str:
        """Every field, nested models included (the repr before the one-line summaries)."""
        return _full_repr(self)

    @model_validator(mode="after")
    def _check(self) -> Configuration:
        _check_configuration(self, typed=True)
        return self

    # pydantic wraps a ValueError raised by a validator into its ValidationError; at the top level
    # we re-raise our own error so callers get the precise type (nested models keep the wrapper).
    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as err:
            _reraise_model_error(err)
            raise

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> Self:
        try:
            return super().model_validate(obj, **kwargs)
        except ValidationError as err:
            _reraise_model_error(err)
            raise

    @classmethod
    def model_validate_json(cls, json_data: str | bytes | bytearray, **kwargs: Any) -> Self:
        try:
            return super().model_validate_json(json_data, **kwargs)
        except ValidationError as err:
            _reraise_model_error(err)
            raise

    # -- derived views ---------------------------------------------------------------------

    @cached_property
    def _stacks(self) -> dict[str, tuple[PassRef, ...]]:
        slots: dict[str, dict[int, PassRef]] = {}
        for cable in self.cables:
            for index, (crossing, depth) in enumerate(cable.passes):
                slots.setdefault(crossing, {})[depth] = PassRef(cable.name, index)
        return {c: tuple(s[d] for d in range(len(s))) for c, s in slots.items()}

    @cached_property
    def _crossing_order(self) -> tuple[str, ...]:
        # Without building the stacks: planning a fresh configuration needs only this.
        return tuple(dict.fromkeys(p.crossing for cable in self.cables for p in cable.passes))

    @cached_property
    def _cable_index(self) -> dict[str, int]:
        return {cable.name: i for i, cable in enumerate(self.cables)}

    @property
    def cable_names(self) -> tuple[str, ...]:
        """The cable names, in cable order."""
        return tuple(c.name for c in self.cables)

    @property
    def crossing_names(self) -> tuple[str, ...]:
        """The crossing names in order of first appearance (cable order, end 0 to end 1)."""
        return self._crossing_order

    @property
    def crossing_count(self) -> int:
        """The number of crossings (a stacked crossing counts once)."""
        return len(self._crossing_order)

    @property
    def pass_count(self) -> int:
        """The number of passes over all cables."""
        return sum(len(c.passes) for c in self.cables)

    @property
    def pairwise_crossing_count(self) -> int:
        """Crossings of a generic perturbation: a stack of ``k`` passes counts ``k(k-1)/2``."""
        return sum(len(s) * (len(s) - 1) // 2 for s in self._stacks.values())

    def cable(self, name: str) -> Cable:
        """Return the cable called `name`.

        Raises
        ------
        UnknownReferenceError
            If there is no such cable.
        """
        return self.cables[self.cable_position(name)]

    def cable_position(self, name: str) -> int:
        """Return the position of cable `name` in :attr:`cables`."""
        try:
            return self._cable_index[name]
        except KeyError:
            raise UnknownReferenceError(
                f"no cable {name!r}; cables are {list(self.cable_names)}"
            ) from None

    def stack(self, crossing: str) -> tuple[PassRef, ...]:
        """Return the passes of `crossing`, top to bottom.

        Raises
        ------
        UnknownReferenceError
            If there is no such crossing.
        """
        try:
            return self._stacks[crossing]
        except KeyError:
            raise UnknownReferenceError(f"no crossing {crossing!r}") from None

    def pass_at(self, ref: PassRef) -> Pass:
        """Return the pass that `ref` names."""
        passes = self.cable(ref.cable).passes
        if not 0 <= ref.index < len(passes):
            raise UnknownReferenceError(
                f"cable {ref.cable!r} has {len(passes)} passes; no pass {ref.index}"
            )
        return passes[ref.index]

    def iter_passes(self) -> Iterator[tuple[PassRef, Pass]]:
        """Yield every pass with its reference, cable by cable from end 0."""
        for cable in self.cables:
            for index, p in enumerate(cable.passes):
                yield PassRef(cable.name, index), p

    def end_position(self, cable: str, end: int) -> Point | None:
        """Return the (x, y) of `cable`'s end `end`, or ``None`` without geometry."""
        if self.geometry is None:
            return None
        return self.geometry.ends[self.cable_position(cable)][end]

    def __hash__(self) -> int:  # frozen models hash their fields; dict fields are not hashable.
        return hash(self.model_dump_json())

    def model_copy(self, *, update: Mapping[str, Any] | None = None, deep: bool = False) -> Self:
        """Copy, validating the result; derived views cached on `self` are not carried over."""
        copied = super().model_copy(update=update, deep=deep)
        for key in _DERIVED:
            copied.__dict__.pop(key, None)
        copied.model_post_init(None)
        if update:
            _check_configuration(copied)
        return copied


#: A configuration's repr lists its passes up to this many; a cable's repr lists half of it.
_CABLE_REPR_PASSES = 12


def _full_repr(value: Any) -> str:
    """pydantic's field-by-field repr all the way down (the summary reprs stop at one line)."""
    if isinstance(value, BaseModel):
        args = ", ".join(f"{k}={_full_repr(v)}" for k, v in value.__repr_args__() if k)
        return f"{type(value).__name__}({args})"
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        inner = ", ".join(_full_repr(v) for v in value)
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {_full_repr(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _plural(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _pass_list(passes: tuple[Pass, ...], limit: int = _CABLE_REPR_PASSES // 2) -> str:
    shown = " ".join(f"{p.crossing}/{p.depth}" for p in passes[:limit])
    return shown + (" ..." if len(passes) > limit else "")


#: Instance attributes derived from the fields and cached (by cached_property or classify).
_DERIVED = ("_stacks", "_crossing_order", "_cable_index", "_knotgraph_classification")


# -- validation -------------------------------------------------------------------------------


def _reraise_model_error(err: ValidationError) -> None:
    """Re-raise the knotgraph error that pydantic wrapped, if that is all `err` holds."""
    errors = err.errors()
    if len(errors) == 1:
        cause = errors[0].get("ctx", {}).get("error")
        if isinstance(cause, InvalidConfigurationError):
            raise cause from None


def _fail(
    message: str, rule: str, cls: type[InvalidConfigurationError] = InvalidConfigurationError
) -> None:
    raise cls(message, rule=rule)


def _check_configuration(config: Configuration, *, typed: bool = False) -> None:
    """Check every rule of the model; raise the first broken one.

    With `typed` (the fields have the exact types the schema validates: ``str`` names, ``int``
    depths and sides, tuples), the rules are first checked all at once in numpy
    (:func:`_valid_fast`); only if that finds a broken rule (or cannot decide) are they checked
    again one by one below, which names the first broken rule exactly as before.
    """
    if typed and _valid_fast(config):
        return
    _check_names(config)
    depths = _check_stacks(config)
    if config.planar_map is not None:
        _check_planar_map(config.planar_map, depths)
        _check_genus(config, config.planar_map)
    if config.geometry is not None:
        _check_geometry(config, config.geometry)


def _check_names(config: Configuration) -> None:
    seen: set[str] = set()
    for position, cable in enumerate(config.cables):
        if not cable.name:
            _fail(f"cable at position {position} has an empty name", "cable-name-nonempty")
        if not _is_text(cable.name):
            _fail(
                f"cable at position {position} has the name {cable.name!r}, which is not valid "
                f"Unicode text (a lone surrogate cannot be written as JSON)",
                "name-is-text",
            )
        if cable.name in seen:
            _fail(f"cable name {cable.name!r} is used twice", "cable-name-unique")
        seen.add(cable.name)
        for index, (crossing, depth) in enumerate(cable.passes):
            if not crossing:
                _fail(
                    f"cable {cable.name!r} pass {index} names an empty crossing",
                    "crossing-name-nonempty",
                )
            if not _is_text(crossing):
                _fail(
                    f"cable {cable.name!r} pass {index} names the crossing {crossing!r}, which is "
                    f"not valid Unicode text (a lone surrogate cannot be written as JSON)",
                    "name-is-text",
                )
            if depth < 0:
                _fail(
                    f"cable {cable.name!r} pass {index} at crossing {crossing!r} has negative "
                    f"depth {depth}",
                    "depth-nonnegative",
                )


def _is_text(name: str) -> bool:
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _check_stacks(config: Configuration) -> dict[str, list[str]]:
    """Check that each crossing's depths form a strict stack 0..k-1; return who holds each."""
    holders: dict[str, dict[int, str]] = {}
    for cable in config.cables:
        for index, (crossing, depth) in enumerate(cable.passes):
            slot = holders.setdefault(crossing, {})
            where = f"cable {cable.name!r} pass {index}"
            if depth in slot:
                _fail(
                    f"crossing {crossing!r}: depth {depth} is held by both {slot[depth]} and "
                    f"{where}; a stack is a strict order",
                    "strict-stack",
                )
            slot[depth] = where
    result: dict[str, list[str]] = {}
    for crossing, slot in holders.items():
        k = len(slot)
        if k < 2:
            only = next(iter(slot.values()))
            _fail(
                f"crossing {crossing!r} has one pass ({only}); a crossing needs two or more",
                "crossing-has-two-passes",
            )
        missing = sorted(set(range(k)) - set(slot))
        if missing:
            _fail(
                f"crossing {crossing!r} has {k} passes with depths {sorted(slot)}; depths must be "
                f"0..{k - 1} (missing {missing})",
                "strict-stack",
            )
        result[crossing] = [slot[d] for d in range(k)]
    return result


def _check_planar_map(
    planar_map: Mapping[str, tuple[HalfEdge, ...]], stacks: Mapping[str, list[str]]
) -> None:
    unknown = sorted(set(planar_map) - set(stacks))
    if unknown:
        _fail(
            f"planar map names unknown crossings {unknown}",
            "rotation-crossing-known",
            NotPlanarError,
        )
    absent = sorted(set(stacks) - set(planar_map))
    if absent:
        _fail(
            f"planar map has no rotation for crossings {absent}",
            "rotation-covers-crossings",
            NotPlanarError,
        )
    for crossing, rotation in planar_map.items():
        k = len(stacks[crossing])
        expected = {HalfEdge(d, s) for d in range(k) for s in (0, 1)}
        if len(rotation) != 2 * k or set(rotation) != expected:
            _fail(
                f"crossing {crossing!r}: rotation {list(rotation)} must list each of the {2 * k} "
                f"half-edges (depth, side) exactly once",
                "rotation-half-edges",
                NotPlanarError,
            )
        for position, half in enumerate(rotation[:k]):
            opposite = rotation[position + k]
            if opposite.depth != half.depth:
                _fail(
                    f"crossing {crossing!r}: the two half-edges of the pass at depth {half.depth} "
                    f"are not opposite in the rotation",
                    "rotation-opposite",
                    NotPlanarError,
                )


def check_coordinates(values: tuple[float, ...], where: str) -> None:
    """Check that every coordinate is finite and within :data:`COORDINATE_LIMIT`.

    Shared by every builder of geometry, so that they all reject the same coordinates.

    Raises
    ------
    GeometryError
        With rule ``"finite-coordinates"`` (NaN or an infinity) or ``"coordinate-range"``
        (an absolute value above :data:`COORDINATE_LIMIT`); the message starts with `where`.

    Examples
    --------
    >>> check_coordinates((0.0, 1e7), "cable 'a' end 0")
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.GeometryError: cable 'a' end 0 has the coordinate 10000000.0, ...
    """
    if not all(math.isfinite(v) for v in values):
        _fail(f"{where} has a non-finite coordinate {values}", "finite-coordinates", GeometryError)
    for v in values:
        if abs(v) > COORDINATE_LIMIT:
            _fail(
                f"{where} has the coordinate {v!r}, outside the supported range "
                f"[-{COORDINATE_LIMIT:g}, {COORDINATE_LIMIT:g}] metres",
                "coordinate-range",
                GeometryError,
            )


def _check_point(point: Point, where: str) -> None:
    check_coordinates(tuple(point), where)


def _check_geometry(config: Configuration, geometry: Geometry) -> None:
    if len(geometry.ends) != len(config.cables):
        _fail(
            f"geometry gives end positions for {len(geometry.ends)} cables, the configuration has "
            f"{len(config.cables)}",
            "geometry-ends-per-cable",
            GeometryError,
        )
    crossings = set(config._stacks)
    for name, point in geometry.crossings.items():
        if name not in crossings:
            _fail(
                f"geometry places unknown crossing {name!r}",
                "geometry-crossing-known",
                GeometryError,
            )
        _check_point(point, f"crossing {name!r}")
    for cable, ends in zip(config.cables, geometry.ends, strict=True):
        for end, point in enumerate(ends):
            _check_point(point, f"cable {cable.name!r} end {end}")
    if geometry.bounds is not None:
        b = geometry.bounds
        check_coordinates(tuple(b), "the bounds rectangle")
        if not (b.xmin < b.xmax and b.ymin < b.ymax):
            _fail(
                f"workspace bounds {tuple(b)} are empty or inverted", "bounds-order", GeometryError
            )
    if geometry.edges is not None:
        _check_edges(config, geometry, geometry.edges)


def _check_edges(
    config: Configuration, geometry: Geometry, edges: tuple[tuple[Polyline | None, ...], ...]
) -> None:
    if len(edges) != len(config.cables):
        _fail(
            f"geometry gives edge polylines for {len(edges)} cables, the configuration has "
            f"{len(config.cables)}",
            "geometry-edges-per-cable",
            GeometryError,
        )
    for cable, ends, polylines in zip(config.cables, geometry.ends, edges, strict=True):
        if len(polylines) != len(cable.passes) + 1:
            _fail(
                f"cable {cable.name!r} has {len(cable.passes) + 1} segments but "
                f"{len(polylines)} polylines",
                "geometry-edges-per-cable",
                GeometryError,
            )
        vertices: list[Point | None] = [ends[0]]
        vertices += [geometry.crossings.get(p.crossing) for p in cable.passes]
        vertices.append(ends[1])
        for segment, line in enumerate(polylines):
            if line is None:
                continue
            where = f"cable {cable.name!r} segment {segment}"
            if len(line) < 2:
                _fail(
                    f"{where} polyline has fewer than two points",
                    "polyline-two-points",
                    GeometryError,
                )
            for point in line:
                _check_point(point, where)
            for vertex, point in ((vertices[segment], line[0]), (vertices[segment + 1], line[-1])):
                if vertex is not None and math.dist(vertex, point) > VERTEX_TOLERANCE:
                    _fail(
                        f"{where} polyline ends at {point}, not at its vertex {vertex}",
                        "polyline-joins-vertices",
                        GeometryError,
                    )


def _check_genus(config: Configuration, planar_map: Mapping[str, tuple[HalfEdge, ...]]) -> None:
    """Check that the rotations draw each connected piece on the sphere: V - E + F = 2.

    Locally consistent rotations can still describe a diagram on a torus (crossings that no
    drawing in the plane has). Faces are traced dart by dart: arriving at a crossing by a
    half-edge, leave by the next half-edge counter-clockwise; at an endpoint, turn back.
    """
    # A dart is (cable position, segment, direction); direction 1 runs towards end 1.
    position: dict[tuple[str, int, int], int] = {}  # (crossing, depth, side) -> rotation index
    for crossing, rotation in planar_map.items():
        for i, half in enumerate(rotation):
            position[(crossing, half.depth, half.side)] = i
    cables = config.cables

    def head(c: int, segment: int, direction: int) -> tuple[str, int, int] | None:
        """The half-edge by which the dart arrives, or None at an endpoint."""
        passes = cables[c].passes
        index = segment if direction == 1 else segment - 1
        if not 0 <= index < len(passes):
            return None
        crossing, depth = passes[index]
        return (crossing, depth, 0 if direction == 1 else 1)

    leaving: dict[tuple[str, int, int], tuple[int, int, int]] = {}
    for c, cable in enumerate(cables):
        for index, (crossing, depth) in enumerate(cable.passes):
            leaving[(crossing, depth, 0)] = (c, index, 0)  # back along segment `index`
            leaving[(crossing, depth, 1)] = (c, index + 1, 1)

    seen: set[tuple[int, int, int]] = set()
    faces: dict[int, int] = {}
    component = _components(config)
    for c, cable in enumerate(cables):
        for segment in range(len(cable.passes) + 1):
            for direction in (0, 1):
                dart = (c, segment, direction)
                if dart in seen:
                    continue
                faces[component[c]] = faces.get(component[c], 0) + 1
                while dart not in seen:
                    seen.add(dart)
                    dc, dseg, ddir = dart
                    arrive = head(dc, dseg, ddir)
                    if arrive is None:
                        dart = (dc, dseg, 1 - ddir)
                        continue
                    crossing = arrive[0]
                    rotation = planar_map[crossing]
                    nxt = rotation[(position[arrive] + 1) % len(rotation)]
                    dart = leaving[(crossing, nxt.depth, nxt.side)]
    vertices: dict[int, int] = {}
    edges: dict[int, int] = {}
    for c, cable in enumerate(cables):
        k = component[c]
        vertices[k] = vertices.get(k, 0) + 2
        edges[k] = edges.get(k, 0) + len(cable.passes) + 1
    for crossing in planar_map:
        first = config._stacks[crossing][0]
        k = component[config._cable_index[first.cable]]
        vertices[k] += 1
    for k, count in faces.items():
        euler = vertices[k] - edges[k] + count
        if euler != 2:
            names = [cable.name for c, cable in enumerate(cables) if component[c] == k]
            _fail(
                f"the planar map of the piece with cables {names} has Euler characteristic "
                f"{euler}, not 2: no drawing in the plane has these rotations",
                "planar-map-on-sphere",
                NotPlanarError,
            )


def _components(config: Configuration) -> list[int]:
    """Per cable, the index of its connected piece (cables joined by shared crossings)."""
    sets = DisjointSets(range(len(config.cables)))
    for stack in config._stacks.values():
        first = sets.find(config._cable_index[stack[0].cable])
        for ref in stack[1:]:
            sets.union(config._cable_index[ref.cable], first)
    return [sets.find(i) for i in range(len(config.cables))]


# -- the same rules, checked all at once --------------------------------------------------------

_IntArray = npt.NDArray[np.int64]
_FloatArray = npt.NDArray[np.float64]


def _offsets(counts: _IntArray) -> _IntArray:
    """Exclusive prefix sums: where each group starts in the concatenation."""
    out = np.zeros(len(counts), dtype=np.int64)
    np.cumsum(counts[:-1], out=out[1:])
    return out


def _coordinates_ok(values: _FloatArray) -> bool:
    """Whether every coordinate passes :func:`check_coordinates`."""
    return bool(np.isfinite(values).all()) and bool((np.abs(values) <= COORDINATE_LIMIT).all())


def _valid_fast(config: Configuration, *, check_edges: bool = True) -> bool:
    """Whether every rule of :func:`_check_configuration` holds, decided with numpy.

    For correctly typed fields it accepts exactly what the one-by-one checks accept, in time
    linear in the size of the configuration (plus a logarithmic factor for tracing the faces).
    It returns ``False`` on any broken rule -- the one-by-one checks then name it -- and also
    where it cannot decide cheaply (an integer beyond int64, a polyline end at the very edge of
    :data:`VERTEX_TOLERANCE`), so a ``False`` costs time, never correctness. Without
    `check_edges` the edge polylines are not checked.
    """
    try:
        return _valid_fast_unguarded(config, check_edges)
    except (OverflowError, TypeError, ValueError, KeyError, IndexError):
        return False


def _valid_fast_unguarded(config: Configuration, check_edges: bool) -> bool:
    cables = config.cables
    names = [cable.name for cable in cables]
    n_cables = len(cables)
    per_cable = np.fromiter((len(c.passes) for c in cables), dtype=np.int64, count=n_cables)
    n_passes = int(per_cable.sum())
    flat = list(chain.from_iterable(cable.passes for cable in cables))
    crossing_names = list(map(itemgetter(0), flat))
    order = dict.fromkeys(crossing_names)  # crossing names by first appearance
    if not _names_ok(names, list(order)):
        return False
    index = {name: i for i, name in enumerate(order)}
    cid = np.fromiter(map(index.__getitem__, crossing_names), dtype=np.int64, count=n_passes)
    depth = np.fromiter(map(itemgetter(1), flat), dtype=np.int64, count=n_passes)
    stacks = _stacks_ok(per_cable, cid, depth, len(order))
    if stacks is None:
        return False
    planar_map = config.planar_map
    if planar_map is not None:
        if planar_map.keys() != order.keys():
            return False
        rotations = [planar_map[name] for name in order]
        lengths = np.fromiter(map(len, rotations), dtype=np.int64, count=len(rotations))
        # each half-edge as its code 2 depth + side, looked up (a half-edge beyond the table is
        # a KeyError: undecided here, refused by the one-by-one checks)
        k_max = int(stacks.counts.max()) if len(rotations) else 0
        code = {HalfEdge(d, s): 2 * d + s for d in range(k_max) for s in (0, 1)}
        halves = np.fromiter(
            map(code.__getitem__, chain.from_iterable(rotations)),
            dtype=np.int64,
            count=int(lengths.sum()),
        )
        if not _planar_map_ok(halves, lengths, cid, depth, per_cable, stacks):
            return False
    geometry = config.geometry
    if geometry is None:
        return True
    return _geometry_ok(geometry, order, index, cid, per_cable, check_edges)


def _names_ok(cable_names: list[str], crossing_names: list[str]) -> bool:
    """The name rules of :func:`_check_names`: every name non-empty text, cable names unique
    (and, for :func:`_construct_parts`, crossing names unique)."""
    return (
        all(cable_names)
        and _is_text("".join(cable_names))
        and len(set(cable_names)) == len(cable_names)
        and all(crossing_names)
        and _is_text("".join(crossing_names))
        and len(set(crossing_names)) == len(crossing_names)
    )


class _StackArrays(NamedTuple):
    """Per crossing its pass count and where its stack starts; per stack slot its pass."""

    counts: _IntArray
    stack_start: _IntArray
    pass_at: _IntArray  # stack slot (stack_start[crossing] + depth) -> pass (in cable order)
    pass_cable: _IntArray  # pass -> its cable


def _stacks_ok(
    per_cable: _IntArray, cid: _IntArray, depth: _IntArray, n_crossings: int
) -> _StackArrays | None:
    """The stack rules of :func:`_check_names` / :func:`_check_stacks` on passes (in cable
    order, `per_cable` of them per cable) at crossings `cid` (indices below `n_crossings`) with
    depths `depth`: the stacks' arrays if every rule holds, else ``None``."""
    n_passes = len(cid)
    if n_passes != int(per_cable.sum()) or len(depth) != n_passes:
        return None
    if n_passes and (int(depth.min()) < 0 or int(cid.min()) < 0 or int(cid.max()) >= n_crossings):
        return None
    # strict stacks: per crossing the depths are 0..k-1 with k >= 2
    counts = np.bincount(cid, minlength=n_crossings).astype(np.int64)
    if n_crossings and int(counts.min()) < 2:
        return None
    if (depth >= counts[cid]).any():
        return None
    stack_start = _offsets(counts)
    pass_at = np.full(n_passes, -1, dtype=np.int64)
    pass_at[stack_start[cid] + depth] = np.arange(n_passes)
    if (pass_at < 0).any():  # a slot held twice leaves another empty
        return None
    pass_cable = np.repeat(np.arange(len(per_cable)), per_cable)
    return _StackArrays(counts, stack_start, pass_at, pass_cable)


def _planar_map_ok(
    halves: _IntArray,
    lengths: _IntArray,
    cid: _IntArray,
    depth: _IntArray,
    per_cable: _IntArray,
    stacks: _StackArrays,
) -> bool:
    """The rotation rules and the genus rule of :func:`_check_planar_map` / :func:`_check_genus`.

    Crossing ``c``'s rotation is ``halves[s : s + lengths[c]]`` (``s`` the sum of the lengths
    before it), each half-edge as its code ``2 depth + side``.
    """
    counts, stack_start, pass_at, pass_cable = stacks
    n_crossings = len(counts)
    if len(lengths) != n_crossings or (lengths != 2 * counts).any():
        return False
    n_halves = int(lengths.sum())
    if len(halves) != n_halves or (n_halves and int(halves.min()) < 0):
        return False
    hd, hs = halves >> 1, halves & 1
    hc = np.repeat(np.arange(n_crossings), lengths)
    k = counts[hc]
    start = 2 * stack_start  # where each rotation starts in `halves`
    if (hd >= k).any():
        return False
    at = np.full(n_halves, -1, dtype=np.int64)  # half-edge key -> position in `halves`
    at[start[hc] + 2 * hd + hs] = np.arange(n_halves)
    if (at < 0).any():  # 2k entries, one of them twice: another half-edge is missing
        return False
    first = np.flatnonzero(np.arange(n_halves) - start[hc] < k)
    if (hd[first] != hd[first + k[first]]).any():
        return False
    # Genus. A dart is (cable, segment, direction), numbered 2 * (segment's index over all
    # cables) + direction; pass g of cable c lies between segments g + c and g + c + 1.
    n_cables = len(per_cable)
    n_passes = len(cid)
    n_darts = 2 * (n_passes + n_cables)
    nxt = np.empty(n_darts, dtype=np.int64)
    base = 2 * (_offsets(per_cable) + np.arange(n_cables))  # dart (c, 0, towards end 0)
    nxt[base] = base + 1  # turn back at end 0
    nxt[base + 2 * per_cable + 1] = base + 2 * per_cable  # turn back at end 1
    gc = np.arange(n_passes) + pass_cable
    rot_start = start[cid]
    rot_len = 2 * counts[cid]
    for side in (0, 1):  # arrive at pass g by its half-edge `side`, leave by the next one
        here = at[rot_start + 2 * depth + side]
        after = np.asarray(rot_start + (here - rot_start + 1) % rot_len, dtype=np.int64)
        g2 = pass_at[stack_start[cid] + hd[after]]
        nxt[2 * gc + 1 + side] = 2 * (g2 + pass_cable[g2]) + 3 * hs[after]
    faces = _cycle_roots(nxt)
    component = _cable_components(n_cables, pass_cable, pass_cable[pass_at[stack_start[cid]]])
    dart_cable = np.repeat(np.arange(n_cables), 2 * (per_cable + 1))
    count_faces = np.bincount(component[dart_cable[faces]], minlength=n_cables)
    vertices = np.bincount(component, minlength=n_cables) * 2
    vertices += np.bincount(component[pass_cable[pass_at[stack_start]]], minlength=n_cables)
    edges = np.bincount(component, weights=per_cable + 1, minlength=n_cables).astype(np.int64)
    present = np.unique(component)
    return bool((vertices[present] - edges[present] + count_faces[present] == 2).all())


def _unique_sorted(values: _IntArray) -> _IntArray:
    """The distinct `values`, ascending: ``np.unique(values)``, by one sort.

    (numpy 2.3 and later make ``np.unique`` of integers hash first, which on the 1e5 to 1e6
    pair keys of the geometric builder cost 10 to 50 times a sort.)
    """
    ordered = np.sort(values)
    keep = np.ones(len(ordered), dtype=np.bool_)
    np.not_equal(ordered[1:], ordered[:-1], out=keep[1:])
    result: _IntArray = ordered[keep]
    return result


def _cycle_roots(nxt: _IntArray) -> _IntArray:
    """The smallest element of each cycle of the permutation `nxt` (pointer doubling)."""
    label = np.arange(len(nxt))
    step = nxt.copy()
    while True:  # label[i] = min over i, nxt(i), ... (a window that doubles each round)
        merged = np.minimum(label, label[step])
        if np.array_equal(merged, label):  # no window grew its minimum: each is its cycle's
            break
        label = merged
        step = step[step]
    return np.flatnonzero(label == np.arange(len(nxt)))


def _cable_components(n_cables: int, a: _IntArray, b: _IntArray) -> _IntArray:
    """Per cable, a label of its connected piece, cables `a[i]` and `b[i]` being joined."""
    sets = DisjointSets(range(n_cables))
    for pair in _unique_sorted(a * n_cables + b).tolist():
        sets.union(pair // n_cables, pair % n_cables)
    return np.array([sets.find(i) for i in range(n_cables)], dtype=np.int64)


def _points(points: Any, count: int) -> _FloatArray:
    """Points (x, y) as a (count, 2) float array."""
    flat = np.fromiter(chain.from_iterable(points), dtype=np.float64, count=2 * count)
    return flat.reshape(count, 2)


def _geometry_ok(
    geometry: Geometry,
    order: Mapping[str, None],
    index: Mapping[str, int],
    cid: _IntArray,
    per_cable: _IntArray,
    check_edges: bool,
) -> bool:
    """The rules of :func:`_check_geometry` and (with `check_edges`) :func:`_check_edges`."""
    n_cables = len(per_cable)
    if len(geometry.ends) != n_cables:
        return False
    if not geometry.crossings.keys() <= order.keys():
        return False
    placed = _points(geometry.crossings.values(), len(geometry.crossings))
    ends = _points(chain.from_iterable(geometry.ends), 2 * n_cables).reshape(n_cables, 2, 2)
    if not (_coordinates_ok(placed) and _coordinates_ok(ends)):
        return False
    if not _bounds_ok(geometry.bounds):
        return False
    if geometry.edges is None or not check_edges:
        return True
    edges = geometry.edges
    if len(edges) != n_cables:
        return False
    lines_per_cable = np.fromiter(map(len, edges), dtype=np.int64, count=n_cables)
    if (lines_per_cable != per_cable + 1).any():
        return False
    lines = list(chain.from_iterable(edges))
    present = np.fromiter((line is not None for line in lines), dtype=np.bool_, count=len(lines))
    known = [line for line in lines if line is not None]
    sizes = np.fromiter(map(len, known), dtype=np.int64, count=len(known))
    if (sizes < 2).any():
        return False
    points = _points(chain.from_iterable(known), int(sizes.sum()))
    if not _coordinates_ok(points):
        return False
    # the vertex each line starts and ends at: a cable end or a placed crossing (NaN: unplaced)
    crossing_at = np.full((len(order), 2), np.nan)
    crossing_at[[index[name] for name in geometry.crossings]] = placed
    first_point = points[_offsets(sizes)]
    last_point = points[_offsets(sizes) + sizes - 1]
    return _line_ends_ok(ends, crossing_at, cid, per_cable, present, first_point, last_point)


def _bounds_ok(bounds: Bounds | None) -> bool:
    """The bounds' rules of :func:`_check_geometry` (``None``: no bounds, nothing to check)."""
    if bounds is None:
        return True
    if not _coordinates_ok(np.array(tuple(bounds), dtype=np.float64)):
        return False
    return bool(bounds.xmin < bounds.xmax and bounds.ymin < bounds.ymax)


def _line_vertices(
    ends: npt.NDArray[_S], crossing_at: npt.NDArray[_S], cid: _IntArray, per_cable: _IntArray
) -> tuple[npt.NDArray[_S], npt.NDArray[_S]]:
    """Per edge polyline (``per_cable + 1`` per cable), the vertices it starts and ends at.

    `ends` holds per cable its two ends and `crossing_at` per crossing its vertex, as
    positions (``(cables, 2, 2)`` and ``(crossings, 2)``) or as indices (``(cables, 2)`` and
    ``(crossings,)``); the vertices come out alike.
    """
    n_cables = len(per_cable)
    n_lines = int(per_cable.sum()) + n_cables
    line_cable = np.repeat(np.arange(n_cables), per_cable + 1)
    segment = np.arange(n_lines) - np.repeat(_offsets(per_cable + 1), per_cable + 1)
    pass_of_line = np.arange(n_lines) - line_cable  # the pass a line ends at (if any)
    last = segment == per_cable[line_cable]
    start_vertex = ends[line_cable, 0].copy()
    inner = np.flatnonzero(segment > 0)
    start_vertex[inner] = crossing_at[cid[pass_of_line[inner] - 1]]
    end_vertex = ends[line_cable, 1].copy()
    before = np.flatnonzero(~last)
    end_vertex[before] = crossing_at[cid[pass_of_line[before]]]
    return start_vertex, end_vertex


def _line_ends_ok(
    ends: _FloatArray,
    crossing_at: _FloatArray,
    cid: _IntArray,
    per_cable: _IntArray,
    present: npt.NDArray[np.bool_],
    first_point: _FloatArray,
    last_point: _FloatArray,
) -> bool:
    """Whether each known edge polyline starts and ends at its vertices (:func:`_check_edges`).

    Per cable ``per_cable + 1`` lines, `present` saying which are known; `first_point` and
    `last_point` are the known lines' first and last points, `ends` the cables' end positions
    ``(cables, 2, 2)`` and `crossing_at` each crossing's position (NaN where not placed).
    """
    if len(present) != int(per_cable.sum()) + len(per_cable):
        return False
    start_vertex, end_vertex = _line_vertices(ends, crossing_at, cid, per_cable)
    limit = VERTEX_TOLERANCE * (1 - 1e-9)  # nearer the edge, the exact check decides
    for vertex, point in ((start_vertex[present], first_point), (end_vertex[present], last_point)):
        gap = np.hypot(*(vertex - point).T)
        if (gap > limit).any():  # NaN (an unplaced crossing) compares False: not checked
            return False
    return True


class _Parts(NamedTuple):
    """A configuration as flat arrays, for :func:`_construct_parts` (which makes the objects).

    Passes are listed cable after cable, each cable's from end 0; crossings are numbered by
    their position in `crossing_names`; points are rows of `points`.
    """

    cable_names: list[str]
    crossing_names: list[str]
    per_cable: _IntArray  #: passes per cable
    crossing: _IntArray  #: per pass, its crossing
    depth: _IntArray  #: per pass, its depth
    rotation: _IntArray  #: half-edges (codes 2 depth + side), crossing after crossing, CCW
    rotation_lengths: _IntArray  #: per crossing, how many of `rotation` are its
    points: _FloatArray  #: (P, 2), every point of the geometry
    end_point: _IntArray  #: (cables, 2): the rows of `points` of each cable's end 0 and end 1
    placed: _IntArray  #: the placed crossings, in the order of ``Geometry.crossings``
    placed_point: _IntArray  #: per placed crossing, the row of `points` of its position
    line_point: _IntArray  #: per edge polyline (``per_cable + 1`` per cable), its rows of points
    line_lengths: _IntArray  #: per edge polyline, how many of `line_point` are its
    bounds: Bounds | None


def _construct_parts(parts: _Parts) -> Configuration:
    """The configuration `parts` describe (with a planar map and geometry), every rule checked.

    For builders that hold their configuration as arrays: the objects (passes, half-edges,
    points, polylines) are made here from those arrays with their exact types (``str`` names
    from `parts`' lists, ``int`` depths and sides and ``float`` coordinates from ``tolist``),
    without pydantic's per-value type checks, and every rule of the model is checked on the
    same arrays (:func:`_parts_ok`: the numpy checks of :func:`_valid_fast`, on the arrays the
    objects are made of instead of reading them back from the objects). If that finds a broken
    rule (or cannot decide), the objects are checked one by one (:func:`_check_configuration`),
    which raises the same error as the public constructor.
    """
    points: list[Point] = list(zip(*(c.tolist() for c in parts.points.T), strict=True))
    pass_name = _pick(parts.crossing_names, parts.crossing)
    pass_depth = parts.depth.tolist()
    lines: list[Polyline] = _gather(points, parts.line_point, parts.line_lengths)
    cables: list[Cable] = []
    edges: list[tuple[Polyline | None, ...]] = []
    first = _offsets(parts.per_cable).tolist()
    for c, (name, a, n) in enumerate(
        zip(parts.cable_names, first, parts.per_cable.tolist(), strict=True)
    ):
        pairs = zip(pass_name[a : a + n], pass_depth[a : a + n], strict=True)
        passes = tuple(map(tuple.__new__, repeat(Pass), pairs))  # Pass(name, depth), unchecked
        cables.append(Cable.model_construct(name=name, passes=passes))
        edges.append(tuple(lines[a + c : a + n + c + 1]))
    ends = [(points[i], points[j]) for i, j in parts.end_point.tolist()]
    crossings = FrozenDict(
        zip(
            _pick(parts.crossing_names, parts.placed),
            _pick(points, parts.placed_point),
            strict=True,
        )
    )
    k_table = int(parts.rotation.max()) // 2 + 1 if len(parts.rotation) else 0
    table = [HalfEdge(d, s) for d in range(k_table) for s in (0, 1)]  # shared: tuples immutable
    rotations = _gather(table, parts.rotation, parts.rotation_lengths)
    planar_map = FrozenDict(zip(parts.crossing_names, rotations, strict=True))
    geometry = Geometry.model_construct(
        ends=tuple(ends), crossings=crossings, edges=tuple(edges), bounds=parts.bounds
    )
    config = Configuration.model_construct(
        cables=tuple(cables), planar_map=planar_map, geometry=geometry
    )
    if not _parts_ok(parts):
        _check_configuration(config)  # names the broken rule (or accepts what was undecided)
    return config


def _parts_ok(parts: _Parts) -> bool:
    """Whether every rule of :func:`_check_configuration` holds for the configuration `parts`
    describe (as :func:`_construct_parts` makes it), decided with numpy on `parts`' arrays;
    like :func:`_valid_fast`, ``False`` where a rule is broken or it cannot decide."""
    try:
        return _parts_ok_unguarded(parts)
    except (OverflowError, TypeError, ValueError, KeyError, IndexError):
        return False


def _parts_ok_unguarded(parts: _Parts) -> bool:
    n_cables, n_crossings = len(parts.cable_names), len(parts.crossing_names)
    per_cable, cid = parts.per_cable, parts.crossing
    if len(per_cable) != n_cables or not _names_ok(parts.cable_names, parts.crossing_names):
        return False
    stacks = _stacks_ok(per_cable, cid, parts.depth, n_crossings)
    if stacks is None:
        return False
    if not _planar_map_ok(
        parts.rotation, parts.rotation_lengths, cid, parts.depth, per_cable, stacks
    ):
        return False
    points = parts.points
    if points.ndim != 2 or points.shape[1] != 2 or not _coordinates_ok(points):
        return False  # every point of the geometry: ends, placed crossings and polylines
    lengths, line_point = parts.line_lengths, parts.line_point
    if (
        parts.end_point.shape != (n_cables, 2)
        or len(parts.placed) != len(parts.placed_point)
        or len(lengths) != len(cid) + n_cables
        or len(line_point) != int(lengths.sum())
        or (lengths < 2).any()
    ):
        return False
    for rows in (parts.end_point, parts.placed_point, line_point):
        if rows.size and (int(rows.min()) < 0 or int(rows.max()) >= len(points)):
            return False
    placed = parts.placed
    if placed.size and (int(placed.min()) < 0 or int(placed.max()) >= n_crossings):
        return False
    if len(_unique_sorted(placed)) != len(placed):  # a crossing placed twice: one key
        return False
    if not _bounds_ok(parts.bounds):
        return False
    starts = _offsets(lengths)
    first_point, last_point = line_point[starts], line_point[starts + lengths - 1]
    # a line that starts (ends) at the very point of its vertex starts (ends) there; only if
    # one does not are the positions compared
    crossing_point = np.full(n_crossings, -1, dtype=np.int64)
    crossing_point[placed] = parts.placed_point
    start_vertex, end_vertex = _line_vertices(parts.end_point, crossing_point, cid, per_cable)
    if np.array_equal(start_vertex, first_point) and np.array_equal(end_vertex, last_point):
        return True
    crossing_at = np.full((n_crossings, 2), np.nan)
    crossing_at[placed] = points[parts.placed_point]
    return _line_ends_ok(
        points[parts.end_point],
        crossing_at,
        cid,
        per_cable,
        np.ones(len(lengths), dtype=np.bool_),
        points[first_point],
        points[last_point],
    )


def _pick(items: Sequence[_T], indices: _IntArray) -> tuple[_T, ...]:
    """``items[i]`` for each of `indices`, as one tuple (one ``itemgetter`` call, not a Python
    call per item)."""
    at = indices.tolist()
    if len(at) < 2:
        return tuple(items[i] for i in at)  # itemgetter(i) gives the item, not a tuple
    picked: tuple[_T, ...] = itemgetter(*at)(items)
    return picked


def _gather(items: Sequence[_T], flat: _IntArray, lengths: _IntArray) -> list[tuple[_T, ...]]:
    """Per ``i``, the tuple of ``items[f]`` for the next ``lengths[i]`` indices ``f`` of `flat`.

    Built a length at a time (the items of all tuples of one length picked at once, then cut
    into tuples by ``zip``), not a tuple at a time: fewer Python steps, and there are at most
    ``sqrt(2 len(flat))`` distinct lengths; the tuples are then put back in order by one
    ``map``.
    """
    n = len(lengths)
    if not n:
        return []
    starts = _offsets(lengths)
    by_length = np.argsort(lengths, kind="stable")
    sizes = np.bincount(lengths)
    built: list[tuple[_T, ...]] = []
    lo = 0
    for k in np.flatnonzero(sizes).tolist():
        which = by_length[lo : lo + int(sizes[k])]
        lo += int(sizes[k])
        if k == 0:
            built += [()] * len(which)
            continue
        picked = iter(_pick(items, flat[starts[which, None] + np.arange(k)].ravel()))
        built += zip(*[picked] * k, strict=True)  # consecutive k of `picked` per tuple
    if np.array_equal(by_length, np.arange(n)):  # already in order
        return built
    position = np.empty(n, dtype=np.int64)
    position[by_length] = np.arange(n)
    return list(map(built.__getitem__, position.tolist()))
