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

The least order over all ``n!`` cable orders is found exactly by a prefix search: a prefix
whose last cable encodes larger than another surviving prefix's cannot win, and two prefixes
whose remaining cables match (crossings, numbers and rotations included) have the same futures,
so only the better of them is kept. The remaining cables are matched component by component
(cables joined by crossings not yet numbered): a single cable by its structure, so that
interchangeable single cables are swapped; a component of several cables by the canonical code
of its connected part (computed once per part that has a possible twin, by the same search run
on that part alone) with the places of its cables and numbered crossings in that code, so that
equal parts, started or not, are swapped; with ``keep_geometry`` the matching includes the
geometry. The search is held to a documented number of steps (:func:`search_limit`, quadratic
in the number of cables; the part searches share a second such budget, and a part whose search
runs out is matched by identity only); past it :func:`canonical_form` raises
:class:`~knotgraph.exceptions.SizeLimitError` rather than run for hours.

The least encoding is *not* in general the part encodings concatenated in sorted order: a cable
of one part can encode smaller than the next cable of a part already begun (``a: p0``,
``b: q0 t1``, ``c: q1 p1 t0`` and ``d: r0 r1``: the order is ``a d b c``). The definition above
is kept, so that every canonical form is the same as before #19; equal parts are merged inside
the search instead.

What is polynomial, and what is not
-----------------------------------
Each level of the search costs ``O(B * n * (n + P))`` for ``B`` surviving prefixes, ``n``
cables and ``P`` passes. ``B`` stays 1 (``n (n + 1) / 2`` encodings, plus a few per part) when
every tie between prefixes comes from interchangeable pieces: equal single cables, equal
connected parts of any number of cables (10 or 30 separate equal two-cable tangles), and with
``keep_geometry`` pieces equal in structure and geometry too. ``B`` can still grow
exponentially *within one connected part* whose cables tie in many orders that are not
symmetries of it (for example equal clasps all threaded on one more cable); then the step
limit raises :class:`~knotgraph.exceptions.SizeLimitError` after a bounded search. The
reduction never raises it.

What is guaranteed under symmetry
---------------------------------
:func:`canonical_form` and :func:`canonical_key` are exact whenever they return: equal for two
configurations if and only if one is a relabelling of the other. The reduction's cable order
(:func:`~knotgraph.reduce`) is the canonical order when that search fits in its limit; when
several orders tie (truly interchangeable cables) it takes the first in input order, and the
tied orders give reductions equal up to relabelling. Past the limit the reduction orders its
cables by colour refinement (:func:`refined_cable_order`), which is invariant under renaming,
and under reordering wherever refinement tells the cables apart; among cables it leaves with
one colour the input order decides. Either way the order is a deterministic function of the
input, the same on every machine and for every ``PYTHONHASHSEED``, and polynomial to compute.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from knotgraph._disjoint import DisjointSets
from knotgraph._model import Cable, Configuration, Geometry, HalfEdge, Pass, Point, Polyline
from knotgraph.exceptions import SizeLimitError

__all__ = [
    "canonical_form",
    "canonical_key",
    "canonical_rotation",
    "refined_cable_order",
    "search_limit",
]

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


class _SearchLimitError(Exception):
    """Internal: the prefix search needed more than its budget of steps."""

    def __init__(self, steps: int) -> None:
        super().__init__(steps)
        self.steps = steps


@dataclass(frozen=True)
class _Search:
    """The outcome of the prefix search: the surviving full orders and the work it took."""

    branches: list[_Branch]
    steps: int  # cable encodings examined (one per branch and remaining cable, at every level)


def search_limit(cables: int) -> int:
    """The most steps the canonical-order search may take for `cables` cables.

    A step encodes one remaining cable after one surviving prefix. When the search would take
    more, :func:`canonical_form` raises :class:`~knotgraph.exceptions.SizeLimitError` and the
    reduction seeds its worklist by colour refinement instead (see :func:`refined_cable_order`).

    Examples
    --------
    >>> search_limit(17)
    12312
    """
    return 10_000 + 8 * cables * cables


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


@dataclass(frozen=True)
class _PartKey:
    """The canonical code of one connected part and where its cables and crossings land in it.

    ``code`` is the part's least structural encoding with its tie-break code (see
    :func:`_tie_code`); ``index`` maps each cable position of the part to its place in the
    part's canonical order and ``number`` each crossing of the part to its canonical number.
    Two parts with equal codes are relabellings of each other, and these maps compose into an
    isomorphism between them (the canonical form is exact).
    """

    code: tuple[object, ...]
    index: dict[int, int]
    number: dict[str, int]


def _part_key(
    config: Configuration, positions: tuple[int, ...], keep_geometry: bool, budget: int
) -> tuple[_PartKey | None, int]:
    """The :class:`_PartKey` of the part made of the cables `positions`, and the steps it took.

    ``None`` when its own search needs more than `budget` steps (the part is then keyed by
    identity, which is exact but merges nothing).
    """
    try:
        search = _canonical_orders(config, keep_geometry, budget=budget, positions=positions)
    except _SearchLimitError as err:
        return None, err.steps
    best = _least_branch(config, search, keep_geometry)
    encoding = tuple(
        tuple((best.names[c], d) for c, d in config.cables[p].passes) for p in best.order
    )
    code = (encoding, _tie_code(config, best, keep_geometry))
    index = {p: i for i, p in enumerate(best.order)}
    return _PartKey(code, index, dict(best.names)), search.steps


class _Structure:
    """What the search needs of `config`, computed once: which cables meet which crossings.

    The search runs over the cables `positions` (all of them by default, or one connected part
    when a part's own canonical code is wanted). With ``parts=True`` every connected part of
    several cables that has a possible twin (another part with the same number of cables,
    crossings and sorted pass counts) gets its :class:`_PartKey`, structural and, with
    `with_geometry`, geometric; the part searches share a budget of `budget` steps.
    """

    def __init__(
        self,
        config: Configuration,
        positions: tuple[int, ...] | None = None,
        *,
        with_geometry: bool = False,
        parts: bool = False,
        budget: int | None = None,
    ) -> None:
        self.config = config
        self.positions = tuple(range(len(config.cables))) if positions is None else positions
        self.n = len(self.positions)
        self.with_geometry = with_geometry
        meeting: dict[str, list[int]] = {}
        for position in self.positions:
            for crossing, _ in config.cables[position].passes:
                cables = meeting.setdefault(crossing, [])
                if not cables or cables[-1] != position:
                    cables.append(position)
        self.meeting = meeting  # crossing -> the cables through it, in cable order
        self.part_of: dict[int, int] = {}  # cable position -> first cable of its part
        self.keys: dict[int, _PartKey] = {}  # first cable of a part -> its structural key
        self.geometric_keys: dict[int, _PartKey] = {}  # ... and its key with geometry
        self.part_steps = 0
        if parts:
            self._key_parts(budget)

    def _key_parts(self, budget: int | None) -> None:
        config = self.config
        groups = self._components(set(), {})
        by_invariant: dict[tuple[object, ...], list[list[int]]] = {}
        for members in groups:
            for p in members:
                self.part_of[p] = members[0]
            if len(members) < 2:
                continue
            crossings = {c for p in members for c, _ in config.cables[p].passes}
            lengths = tuple(sorted(len(config.cables[p].passes) for p in members))
            by_invariant.setdefault((len(members), len(crossings), lengths), []).append(members)
        left = budget
        for invariant in sorted(by_invariant):
            twins = by_invariant[invariant]
            if len(twins) < 2:
                continue  # a part without a twin is matched only with itself: identity is enough
            for members in twins:
                for target, keep_geometry in (
                    (self.keys, False),
                    (self.geometric_keys, True),
                ):
                    if keep_geometry and not self.with_geometry:
                        continue
                    own = search_limit(len(members))
                    part_budget = own if left is None else min(own, left)
                    key, steps = _part_key(config, tuple(members), keep_geometry, part_budget)
                    self.part_steps += steps
                    if left is not None:
                        left = max(0, left - steps)
                    if key is not None:
                        target[members[0]] = key

    def _components(self, used: set[int], names: Mapping[str, int]) -> list[list[int]]:
        """The cables not `used`, in components joined by crossings not in `names`."""
        sets = DisjointSets(p for p in self.positions if p not in used)
        for crossing, cables in self.meeting.items():
            if crossing in names or len(cables) < 2:
                continue
            root = sets.find(cables[0])
            for other in cables[1:]:
                sets.union(other, root)
        groups: dict[int, list[int]] = {}
        for p in sorted(sets):
            groups.setdefault(sets.find(p), []).append(p)
        return list(groups.values())

    def state_key(
        self, order: tuple[int, ...], names: Mapping[str, int]
    ) -> tuple[tuple[object, ...], tuple[object, ...] | None]:
        """Keys equal for two prefixes (of one code) whose futures are isomorphic.

        The cables left split into components joined by crossings not yet numbered (a numbered
        crossing is a fixed label, so it joins nothing). A component of one cable is keyed by
        its structure alone: its passes with numbered crossings by number and the others by
        local first appearance, and the rotations of those others; so interchangeable cables
        give equal keys. A component of several cables lies in one connected part of the
        configuration. If that part has a :class:`_PartKey`, the component is keyed by the
        part's canonical code, the canonical places of its cables in it, and the numbers of the
        numbered crossings it meets, each paired with its canonical number in the part: equal
        keys give an isomorphism of the two components (the composed canonical maps) that
        keeps every number. Otherwise it is keyed by identity (its cables and the numbers of
        the numbered crossings they meet). A part not started yet (no numbered crossing) is the
        first case with no numbers, so equal untouched parts give equal keys. Either way the
        key is exact: equal keys mean the cables left can be matched, crossings and rotations
        included, keeping every number.

        The second key is ``None`` without geometry. With it, it is the same key with the
        geometry added (each single cable's ends and polylines and its private crossings'
        positions; parts keyed with their geometry): equal second keys mean the cables left
        can be matched geometry included.
        """
        config = self.config
        keys: list[tuple[object, ...]] = []
        geometric: list[tuple[object, ...]] = []
        for members in self._components(set(order), names):
            if len(members) == 1:
                code, rotations, local = self._single_key(members[0], names)
                keys.append((0, code, rotations))
                if self.with_geometry:
                    geometry = config.geometry
                    assert geometry is not None
                    positions = tuple(geometry.crossings.get(c, ()) for c in local)
                    place = _geometry_code(config, members[0])
                    geometric.append((0, code, rotations, place, positions))
                continue
            keys.append(self._part_component_key(members, names, self.keys))
            if self.with_geometry:
                geometric.append(self._part_component_key(members, names, self.geometric_keys))
        keys.sort()
        if not self.with_geometry:
            return tuple(keys), None
        geometric.sort()
        return tuple(keys), tuple(geometric)

    def _part_component_key(
        self, members: list[int], names: Mapping[str, int], part_keys: Mapping[int, _PartKey]
    ) -> tuple[object, ...]:
        passes = [self.config.cables[p].passes for p in members]
        part = part_keys.get(self.part_of.get(members[0], -1))
        if part is None:
            met = sorted({(names[c], c) for cable in passes for c, _ in cable if c in names})
            return (2, tuple(members), tuple(met))
        places = tuple(sorted(part.index[p] for p in members))
        numbered = sorted(
            {(part.number[c], names[c]) for cable in passes for c, _ in cable if c in names}
        )
        return (1, part.code, places, tuple(numbered))

    def _single_key(
        self, position: int, names: Mapping[str, int]
    ) -> tuple[tuple[tuple[int, int], ...], tuple[object, ...], dict[str, int]]:
        local: dict[str, int] = {}
        code = []
        for crossing, depth in self.config.cables[position].passes:
            number = names.get(crossing)
            if number is None:
                number = -1 - local.setdefault(crossing, len(local))
            code.append((number, depth))
        rotations: tuple[object, ...] = ()
        planar_map = self.config.planar_map
        if planar_map is not None:
            rotations = tuple(canonical_rotation(planar_map[c]) for c in local)
        return tuple(code), rotations, local


def _canonical_orders(
    config: Configuration,
    keep_geometry: bool,
    *,
    budget: int | None = None,
    positions: tuple[int, ...] | None = None,
) -> _Search:
    """Return the surviving full cable orders of the prefix search (all with the least code).

    Prefixes of the least code so far whose futures are isomorphic (equal
    :meth:`_Structure.state_key`) can complete in the same ways, so only the better of them is
    kept. When the two used the same cables their futures are identical and the tie-break codes
    (rotations, then cable and crossing geometry, each listed by crossing number) differ only in
    entries already fixed: comparing them now decides the final comparison. When they used
    different cables, the futures are equal up to the matching but may differ in geometry: the
    comparison is decided now if the rotations so far, or the cable geometry so far, differ,
    or if the futures match geometry included (equal second keys); otherwise both are kept.
    Without geometry (``keep_geometry=False``) equal codes so far mean equal final forms, and
    one of the two is kept.

    With `positions` the search orders only those cables (one connected part, for its
    :class:`_PartKey`); otherwise all of them, with the parts keyed first (their searches
    share a second budget of `budget` steps, see :class:`_Structure`).

    Raises
    ------
    _SearchLimitError
        If `budget` is given and the search would take more steps (the part searches are not
        counted here: a part whose search runs out is keyed by identity instead).
    """
    with_geometry = keep_geometry and config.geometry is not None
    structure = _Structure(
        config, positions, with_geometry=with_geometry, parts=positions is None, budget=budget
    )
    n = structure.n
    branches: list[_Branch] = [_Branch((), {}, ())]
    steps = 0
    for _ in range(n):
        best: _CableCode | None = None
        found: dict[tuple[object, ...], list[_Kept]] = {}
        for branch in branches:
            used = set(branch.order)
            for position in structure.positions:
                if position in used:
                    continue
                steps += 1
                if budget is not None and steps > budget:
                    raise _SearchLimitError(steps)
                code, names = _encode_cable(config.cables[position], branch.names)
                if best is not None and code > best:
                    continue
                if best is None or code < best:
                    best = code
                    found = {}
                order = (*branch.order, position)
                geometry = (
                    (*branch.geometry, _geometry_code(config, position)) if with_geometry else ()
                )
                candidate = _Branch(order, names, geometry)
                key, geometric = structure.state_key(order, names)
                kept = found.setdefault(key, [])
                tie = _tie_code(config, candidate, keep_geometry)
                _keep(kept, _Kept(candidate, tie, geometric), with_geometry)
        branches = [kept.branch for group in found.values() for kept in group]
    return _Search(branches, steps + structure.part_steps)


@dataclass(frozen=True)
class _Kept:
    """A surviving prefix with its tie-break code and (with geometry) its geometric key."""

    branch: _Branch
    tie: tuple[object, ...]
    geometric: tuple[object, ...] | None


def _keep(kept: list[_Kept], candidate: _Kept, with_geometry: bool) -> None:
    """Add `candidate` to the prefixes `kept` for one state key, dropping whichever loses."""
    survivors = []
    tie = candidate.tie
    for old in kept:
        if (
            with_geometry
            and set(old.branch.order) != set(candidate.branch.order)
            and old.geometric != candidate.geometric
        ):
            # tie = (rotations, (cable geometry, crossing positions)); see _tie_code
            geometry, old_geometry = tie[1], old.tie[1]
            assert isinstance(geometry, tuple) and isinstance(old_geometry, tuple)
            decided = tie[0] != old.tie[0] or geometry[0] != old_geometry[0]
        else:
            decided = True
        if not decided:
            survivors.append(old)
        elif _less(tie, old.tie):
            continue  # the candidate beats `old`
        else:
            return  # `old` is at least as good: the candidate goes
    survivors.append(candidate)
    kept[:] = survivors


def refined_cable_order(config: Configuration) -> list[int]:
    """Order the cables by colour refinement; ties keep the input order. Polynomial time.

    Colour refinement (1-dimensional Weisfeiler-Leman) on cables and crossings: a cable starts
    coloured by its number of passes, a crossing by its stack size and (with a planar map) its
    rotation written from ``HalfEdge(0, 0)``. Each round recolours a cable by its colour and the
    sequence of (crossing colour, depth) along it from end 0, and a crossing by its colour and,
    top to bottom, the (cable colour, index along the cable) of its passes; colours are numbered
    by sorting these label-free signatures. When no class splits any more the cables are
    sorted by colour, and cables of equal colour keep their relative input order.

    Returns
    -------
    list of int
        Cable positions. The order is a deterministic function of the input (no hashing of
        names is involved, so it does not depend on ``PYTHONHASHSEED``). Renaming the cables
        and crossings never changes it; reordering the cables permutes it accordingly, except
        among cables that refinement leaves with one colour, which keep their input order.

    Notes
    -----
    At most ``n + m`` rounds for ``n`` cables and ``m`` crossings, each ``O(P log P)`` for
    ``P`` passes.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> config = from_pass_sequences({"a": [("x", 0), ("x", 1)], "b": [], "c": []})
    >>> refined_cable_order(config)
    [1, 2, 0]
    """
    cables = config.cables
    crossings = config.crossing_names
    number = {name: i for i, name in enumerate(crossings)}
    stacks = [
        tuple((config.cable_position(ref.cable), ref.index) for ref in config.stack(name))
        for name in crossings
    ]
    passes = [tuple((number[c], d) for c, d in cable.passes) for cable in cables]

    def ranks(signatures: list[tuple[object, ...]]) -> list[int]:
        order = {s: i for i, s in enumerate(sorted(set(signatures)))}
        return [order[s] for s in signatures]

    rotations: list[tuple[object, ...]] = [() for _ in crossings]
    if config.planar_map is not None:
        rotations = [canonical_rotation(config.planar_map[name]) for name in crossings]
    cable_colour = ranks([(len(p),) for p in passes])
    crossing_colour = ranks([(len(s), r) for s, r in zip(stacks, rotations, strict=True)])
    classes = (len(set(cable_colour)), len(set(crossing_colour)))
    for _ in range(len(cables) + len(crossings) + 1):
        cable_colour, crossing_colour = (
            ranks(
                [
                    (cable_colour[i], tuple((crossing_colour[x], d) for x, d in p))
                    for i, p in enumerate(passes)
                ]
            ),
            ranks(
                [
                    (crossing_colour[x], tuple((cable_colour[c], i) for c, i in s))
                    for x, s in enumerate(stacks)
                ]
            ),
        )
        now = (len(set(cable_colour)), len(set(crossing_colour)))
        if now == classes:
            break
        classes = now
    return sorted(range(len(cables)), key=lambda i: (cable_colour[i], i))


def _least_branch(config: Configuration, search: _Search, keep_geometry: bool) -> _Branch:
    """The surviving order with the least tie-break code (the first of equal ones)."""
    best = search.branches[0]
    best_tie = _tie_code(config, best, keep_geometry)
    for branch in search.branches[1:]:
        tie = _tie_code(config, branch, keep_geometry)
        if _less(tie, best_tie):
            best, best_tie = branch, tie
    return best


def _less(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    """Compare two codes; every code is built from tuples of ints, floats and strings."""
    result: bool = a < b
    return result


def _least_order(config: Configuration, keep_geometry: bool) -> _Branch:
    """The canonical order: the search within :func:`search_limit`, then the least tie-break.

    Shared by :func:`canonical_form` and the reduction's seeding, so the two never differ.

    Raises
    ------
    _SearchLimitError
        If the search needs more than ``search_limit(n)`` steps.
    """
    search = _canonical_orders(config, keep_geometry, budget=search_limit(len(config.cables)))
    return _least_branch(config, search, keep_geometry)


def _renamed(config: Configuration, branch: _Branch, keep_geometry: bool) -> Configuration:
    """Build the configuration for the cable order of `branch`."""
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
    return Configuration(cables=cables, planar_map=planar_map, geometry=geometry)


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

    Raises
    ------
    SizeLimitError
        If the cable-order search needs more than ``search_limit(n)`` (``10_000 + 8 n**2``)
        steps for ``n`` cables (the searches of single parts, at most as many again, are not
        counted). It then stops there, before building anything.

    Notes
    -----
    Exact whenever it returns. Each level of the prefix search costs ``O(B * n * (n + P))``
    for ``B`` surviving prefixes, ``n`` cables and ``P`` passes. Prefixes are merged when the
    cables left are the same up to swapping interchangeable pieces: single cables (matched
    with their rotations) and connected parts of several cables (matched by the part's own
    canonical code, so equal parts are swapped whether begun or not), with ``keep_geometry``
    geometry included. So ``n`` interchangeable cables, ``k`` equal separate tangles of any
    number of cables each, and pieces equal in structure and geometry keep ``B = 1``:
    ``O(n**2)`` steps. ``B`` can still grow exponentially inside one connected part whose
    cables tie in many orders that are not symmetries of it; the step limit turns that into a
    :class:`~knotgraph.exceptions.SizeLimitError` instead of hours. The reduction
    (:func:`~knotgraph.reduce`) never raises it: past the limit it orders its worklist by
    colour refinement.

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
    limit = search_limit(len(config.cables))
    try:
        best = _least_order(config, keep_geometry)
    except _SearchLimitError as err:
        raise SizeLimitError(
            f"the canonical form of these {len(config.cables)} cables needs more than {limit} "
            f"steps of the cable-order search (search_limit({len(config.cables)})): its cables "
            "tie in too many ways that are not interchangeable one cable at a time",
            limit=limit,
            size=err.steps,
        ) from None
    return _renamed(config, best, keep_geometry)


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
