"""A canonical form of configurations up to relabelling.

Two configurations that differ only by the names of their cables and crossings, by the order in
which the cables are listed, and by where each crossing's cyclic rotation is written to start,
have equal canonical forms (compared with ``==``). The direction of a cable (which end is end 0)
is intrinsic and is *not* a relabelling, nor is the mirror image of a planar map.

The canonical form
------------------
For an order of the cables, name the crossings ``0, 1, ...`` in order of first appearance
(walking the cables in that order, each from end 0) and encode cable ``j`` as the tuple of its
``(crossing number, depth)`` pairs. The *structural encoding* of the order is the tuple of the
cable encodings; the canonical order is the one with the lexicographically least structural
encoding, ties broken by the planar map (each rotation written from the top pass's side-0
half-edge ``HalfEdge(0, 0)``, crossings in number order) and, with ``keep_geometry``, by the
geometry. In the result the cables are named ``"0"``, ``"1"``, ... in that order, the crossings
``"x0"``, ``"x1"``, ... by number, and every rotation starts at ``HalfEdge(0, 0)``.

The least order over all ``n!`` cable orders is found exactly, for every ``n``, by a prefix
search: a prefix whose last cable encodes larger than another surviving prefix's cannot win, and
two prefixes that used the same cables and named the same crossings alike have the same futures,
so only the better of them is kept.
"""

from __future__ import annotations

from collections.abc import Mapping

from knotgraph._model import Cable, Configuration, Geometry, HalfEdge, Pass, Point, Polyline

__all__ = ["canonical_form", "canonical_key", "canonical_rotation"]

_CableCode = tuple[tuple[int, int], ...]
_GeomCode = tuple[object, ...]


def canonical_rotation(rotation: tuple[HalfEdge, ...]) -> tuple[HalfEdge, ...]:
    """Rotate a crossing's cyclic half-edge order so that it starts at ``HalfEdge(0, 0)``.

    Examples
    --------
    >>> canonical_rotation((HalfEdge(1, 0), HalfEdge(0, 1), HalfEdge(1, 1), HalfEdge(0, 0)))
    (HalfEdge(depth=0, side=0), HalfEdge(depth=1, side=0), HalfEdge(depth=0, side=1),
     HalfEdge(depth=1, side=1))
    """
    start = rotation.index(HalfEdge(0, 0))
    return rotation[start:] + rotation[:start]


def _encode_cable(cable: Cable, names: Mapping[str, int]) -> tuple[_CableCode, dict[str, int]]:
    """Encode `cable` under the crossing numbering `names`, extending a copy of it."""
    extended = dict(names)
    code = []
    for crossing, depth in cable.passes:
        number = extended.setdefault(crossing, len(extended))
        code.append((number, depth))
    return tuple(code), extended


def _geometry_code(config: Configuration, position: int) -> _GeomCode:
    """A comparable code of one cable's geometry (its ends and polylines)."""
    geometry = config.geometry
    if geometry is None:
        return ()
    edges: tuple[object, ...] = ()
    if geometry.edges is not None:
        edges = tuple(line if line is not None else () for line in geometry.edges[position])
    return (geometry.ends[position], edges)


class _Branch:
    __slots__ = ("geometry", "names", "order")

    def __init__(self, order: tuple[int, ...], names: dict[str, int], geometry: _GeomCode) -> None:
        self.order = order
        self.names = names
        self.geometry = geometry


def _tie_code(config: Configuration, branch: _Branch, keep_geometry: bool) -> tuple[object, ...]:
    """The tie-break code of a (partial) order: rotations, then geometry, by crossing number."""
    by_number = sorted(branch.names, key=branch.names.__getitem__)
    planar: tuple[object, ...] = ()
    if config.planar_map is not None:
        planar = tuple(canonical_rotation(config.planar_map[c]) for c in by_number)
    geometry: tuple[object, ...] = ()
    if keep_geometry and config.geometry is not None:
        positions = config.geometry.crossings
        geometry = (branch.geometry, tuple(positions.get(c, ()) for c in by_number))
    return (planar, geometry)


def _canonical_orders(config: Configuration, keep_geometry: bool) -> list[_Branch]:
    """Return the surviving full cable orders of the prefix search (all with the least code).

    Two prefixes with the same encoding, the same set of cables used and the same numbers for
    the crossings that the *remaining* cables meet have identical futures; of those only the one
    with the least tie-break code so far is kept. The tie-break codes (rotations, then cable and
    crossing geometry, each listed by crossing number) of such prefixes differ only in entries
    already fixed, so comparing them now decides the final comparison.
    """
    n = len(config.cables)
    meets = [frozenset(p.crossing for p in cable.passes) for cable in config.cables]
    branches: list[_Branch] = [_Branch((), {}, ())]
    for _ in range(n):
        best: _CableCode | None = None
        found: dict[tuple[frozenset[int], frozenset[tuple[str, int]]], _Branch] = {}
        for branch in branches:
            used = set(branch.order)
            for position in range(n):
                if position in used:
                    continue
                code, names = _encode_cable(config.cables[position], branch.names)
                if best is not None and code > best:
                    continue
                if best is None or code < best:
                    best = code
                    found = {}
                order = (*branch.order, position)
                geometry = (
                    (*branch.geometry, _geometry_code(config, position)) if keep_geometry else ()
                )
                ahead = frozenset().union(*(meets[p] for p in range(n) if p not in order))
                state = (
                    frozenset(order),
                    frozenset((c, i) for c, i in names.items() if c in ahead),
                )
                candidate = _Branch(order, names, geometry)
                old = found.get(state)
                if old is None or _less(
                    _tie_code(config, candidate, keep_geometry),
                    _tie_code(config, old, keep_geometry),
                ):
                    found[state] = candidate
        branches = list(found.values())
    return branches


def _less(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    """Compare two codes; every code is built from tuples of ints, floats and strings."""
    result: bool = a < b
    return result


def _renamed(
    config: Configuration, branch: _Branch, keep_geometry: bool
) -> tuple[Configuration, tuple[object, ...]]:
    """Build the configuration for `branch` and its tie-break code (planar map, geometry)."""
    rename = {old: f"x{number}" for old, number in branch.names.items()}
    cables = tuple(
        Cable(
            name=str(i),
            passes=tuple(Pass(rename[c], d) for c, d in config.cables[position].passes),
        )
        for i, position in enumerate(branch.order)
    )
    by_number = sorted(branch.names, key=branch.names.__getitem__)
    planar_map = None
    if config.planar_map is not None:
        planar_map = {rename[old]: canonical_rotation(config.planar_map[old]) for old in by_number}
    geometry = None
    if keep_geometry and config.geometry is not None:
        source = config.geometry
        crossings: dict[str, Point] = {
            rename[old]: source.crossings[old] for old in by_number if old in source.crossings
        }
        edges: tuple[tuple[Polyline | None, ...], ...] | None = None
        if source.edges is not None:
            edges = tuple(source.edges[p] for p in branch.order)
        geometry = Geometry(
            ends=tuple(source.ends[p] for p in branch.order),
            crossings=crossings,
            edges=edges,
            bounds=source.bounds,
        )
    result = Configuration(cables=cables, planar_map=planar_map, geometry=geometry)
    return result, _tie_code(config, branch, keep_geometry)


def canonical_form(config: Configuration, *, keep_geometry: bool = False) -> Configuration:
    """Return the canonical representative of `config` up to relabelling.

    Parameters
    ----------
    config : Configuration
        Any configuration.
    keep_geometry : bool, default False
        Carry the geometry along under the renaming (ends and polylines follow their cables,
        crossing positions their crossings) instead of dropping it. The structural part of the
        result is the same either way.

    Returns
    -------
    Configuration
        Cables named ``"0"``, ``"1"``, ... in canonical order, crossings ``"x0"``, ``"x1"``, ...
        in order of first appearance, rotations starting at ``HalfEdge(0, 0)``. See the module
        documentation for the exact definition.

    Notes
    -----
    Exact for every number of cables. Each level of the prefix search costs ``O(B * n * P)``
    for ``B`` surviving prefixes, ``n`` cables and ``P`` passes. ``B`` is at most the number of
    sets of cables that tie on the encoding (``2**n`` for ``n`` interchangeable cables that
    share no crossing) times the ways the crossings still ahead could have been numbered; it
    stays small for real scenes but is exponential for large, highly symmetric ones.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> a = from_pass_sequences({"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]})
    >>> b = from_pass_sequences({"q": [("u", 0), ("v", 1)], "p": [("u", 1), ("v", 0)]})
    >>> canonical_form(a) == canonical_form(b)
    True
    >>> [(c.name, [tuple(p) for p in c.passes]) for c in canonical_form(a).cables]
    [('0', [('x0', 0), ('x1', 1)]), ('1', [('x0', 1), ('x1', 0)])]
    >>> reversed_b = from_pass_sequences({"a": [("y", 1), ("x", 0)], "b": [("x", 1), ("y", 0)]})
    >>> canonical_form(a) == canonical_form(reversed_b)  # a cable's direction is intrinsic
    False
    """
    best: tuple[tuple[object, ...], Configuration] | None = None
    for branch in _canonical_orders(config, keep_geometry):
        candidate, code = _renamed(config, branch, keep_geometry)
        if best is None or _less(code, best[0]):
            best = (code, candidate)
    assert best is not None  # at least one cable order always exists (possibly the empty one)
    return best[1]


def canonical_key(config: Configuration, *, keep_geometry: bool = False) -> str:
    """Return a string that is equal for two configurations iff their canonical forms are.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> a = from_pass_sequences({"a": [("x", 0), ("x", 1)], "b": []})
    >>> b = from_pass_sequences({"b": [], "z": [("k", 0), ("k", 1)]})
    >>> canonical_key(a) == canonical_key(b)
    True
    """
    return canonical_form(config, keep_geometry=keep_geometry).model_dump_json()
