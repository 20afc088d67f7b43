"""Reduction by simplifying moves, and the trivial / non-trivial classification of crossings.

The simplifying moves (DESIGN §3) each remove passes and never add any:

``lift``
    The first pass met walking in from a cable's end is the top pass of its crossing: that free
    end can be lifted over, so the pass goes.
``R1``
    A kink: a cable leaves a crossing and comes straight back (a self-loop segment) with nothing
    enclosed, and its two passes are adjacent in the crossing's stack: both passes go.
``R2``
    A bigon: segments of cables a and b both run directly between crossings u and v, each with
    exactly two passes, a above b at both, bounding an empty face: the four passes go.

Removing a pass from a crossing of k passes leaves k - 1; a crossing left with one pass vanishes.
The *reduced configuration* is the fixpoint; a pass or crossing is *trivial* when the reduction
removes it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

from knotgraph._canonical import _least_order, _SearchLimitError, refined_cable_order
from knotgraph._diagram import NONE, MergeMode, _Diagram
from knotgraph._model import Configuration, PassRef

__all__ = [
    "Classification",
    "ReductionStep",
    "SimplifyingMove",
    "classify",
    "is_disentangled",
    "is_semi_disentangled",
    "reduce",
]

SimplifyingMove = Literal["lift", "R1", "R2"]
ALL_MOVES: tuple[SimplifyingMove, ...] = ("lift", "R1", "R2")


@dataclass(frozen=True)
class ReductionStep:
    """One simplifying move of a reduction: its kind and the passes it removed.

    Passes are named as in the configuration that was reduced.
    """

    move: SimplifyingMove
    passes: tuple[PassRef, ...]


@dataclass(frozen=True, eq=False)
class Classification:
    """Which passes and crossings of a configuration are trivial, and why.

    Attributes
    ----------
    configuration : Configuration
        The configuration that was classified.
    """

    configuration: Configuration
    _diagram: _Diagram = field(repr=False)
    _records: list[tuple[SimplifyingMove, list[int]]] = field(repr=False)

    # The steps are named lazily: planning only needs the reduced diagram, and building a
    # PassRef per removed pass would be most of the cost of a large reduction.
    @cached_property
    def steps(self) -> tuple[ReductionStep, ...]:
        """The moves of the reduction, in the order applied."""
        origin = self._diagram.origin
        return tuple(
            ReductionStep(move, tuple(origin(p) for p in passes)) for move, passes in self._records
        )

    @cached_property
    def removed_by(self) -> Mapping[PassRef, int]:
        """Each trivial pass to the index in `steps` of the move that removed it."""
        return {ref: index for index, step in enumerate(self.steps) for ref in step.passes}

    @cached_property
    def reduced(self) -> Configuration:
        """The reduced configuration."""
        return self._diagram.to_configuration()

    @cached_property
    def origin(self) -> Mapping[PassRef, PassRef]:
        """Each pass of `reduced` to the pass of `configuration` it is."""
        d = self._diagram
        return {
            PassRef(name, index): d.origin(p)
            for c, name in enumerate(d.cable_names)
            for index, p in enumerate(d.passes_of(c))
        }

    def first_nontrivial_pass(self, cable: str, end: int) -> PassRef | None:
        """The first non-trivial pass met walking `cable` in from `end`, or ``None``."""
        d = self._diagram
        p = d.end_pass(self.configuration.cable_position(cable), end)
        return None if p == NONE else d.origin(p)

    def is_trivial(self, ref: PassRef) -> bool:
        """Whether the pass `ref` of the classified configuration is trivial."""
        self.configuration.pass_at(ref)  # raises on an unknown pass
        return ref in self.removed_by

    def move_removing(self, ref: PassRef) -> ReductionStep | None:
        """The simplifying move that removes `ref`, or ``None`` if the pass is non-trivial."""
        index = self.removed_by.get(ref)
        return None if index is None else self.steps[index]

    def crossing_is_trivial(self, crossing: str) -> bool:
        """Whether every pass of `crossing` is trivial."""
        return all(ref in self.removed_by for ref in self.configuration.stack(crossing))

    @property
    def trivial_crossings(self) -> tuple[str, ...]:
        """The trivial crossings, in configuration order."""
        return tuple(c for c in self.configuration.crossing_names if self.crossing_is_trivial(c))

    @property
    def nontrivial_crossings(self) -> tuple[str, ...]:
        """The crossings the reduction keeps, in configuration order."""
        return self.reduced.crossing_names

    @property
    def nontrivial_passes(self) -> tuple[PassRef, ...]:
        """The passes the reduction keeps, as passes of the classified configuration."""
        return tuple(self.origin.values())


def reduce(
    config: Configuration, *, moves: Collection[SimplifyingMove] = ALL_MOVES
) -> Configuration:
    """Return the reduced configuration: the fixpoint of the simplifying moves.

    Parameters
    ----------
    config : Configuration
        The configuration to reduce.
    moves : collection of {"lift", "R1", "R2"}, optional
        The simplifying moves to use (all three by default; the Reidemeister robot move uses
        only R1 and R2).

    Returns
    -------
    Configuration
        The configuration without its trivial passes. The planar map is kept (faces merge);
        positions of surviving crossings and endpoints are kept; polylines of segments merged
        by a removal become unknown (``None``), since the virtual move changes their shape.

    Notes
    -----
    The moves are applied from a first-in first-out worklist, in a fixed order: first the lift
    checks of each cable's end 0 then end 1, in cable order, then each crossing in order of first
    appearance; a removal re-queues only the crossings and ends next to it. With several cables,
    "cable order" is the canonical order of :func:`~knotgraph.canonical_form`, so that renaming
    or reordering the cables cannot change the result. The order matters because the moves are
    not confluent: of an odd run of parallel crossings (say three, the same strand on top at
    each) R2 removes two, and which one survives depends on the order. At a
    crossing, R1 is tried before R2. Each check is O(k) for a crossing of k passes with a planar
    map, so the whole reduction is O(P k) for P passes. Without a planar map the "encloses
    nothing" checks are conservative: R1 only at crossings of two passes (where a kink can
    enclose nothing but unconnected cables), R2 only when the two crossings stay connected
    without the bigon's segments (then the bigon's inside holds nothing connected); such an R2
    check costs O(P).

    The reduction is sound: each move it applies is an isotopy of the cables in space with their
    ends free (R1 and R2 away from the ends, a lift sliding a free end over everything). For one
    cable this keeps the overpass closure (:func:`~knotgraph.closure_pd`) unchanged, as in knotoid
    theory. For several cables the closure with closing arcs stacked in cable order is *not*
    invariant under lifts (one crossing with cable 0 on top closes to a Hopf link, although the
    lift removes it); the ``"mirror"`` stacking of :func:`~knotgraph.closure_pd` is invariant under
    all three moves for any number of cables, and R1 / R2 keep every stacking. The reduction is
    conservative: a crossing that needs an R3 move, or a move that adds crossings, before it can
    go is reported non-trivial; at a stacked crossing R2 is not tried (removing two whole passes
    there would also remove their crossings with the others) and R1 needs the kink's two passes
    to be adjacent in the stack.

    Examples
    --------
    The overhand knot of DESIGN §3: crossing c1 lifts from end 0, c2 and c3 form a clasp.

    >>> from knotgraph import from_pass_sequences, reduce
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> [tuple(p) for p in reduce(overhand).cable("rope").passes]
    [('c2', 1), ('c3', 0), ('c2', 0), ('c3', 1)]
    """
    return _run(config, frozenset(moves)).reduced


def classify(config: Configuration) -> Classification:
    """Classify each pass and crossing of `config` as trivial or non-trivial.

    A pass or crossing is trivial when the full reduction (lift, R1, R2; see :func:`reduce`)
    removes it; the result also says which move removed each trivial pass. The result is cached
    on the (immutable) configuration.

    Examples
    --------
    >>> from knotgraph import classify, from_pass_sequences
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> result = classify(overhand)
    >>> result.trivial_crossings, result.nontrivial_crossings
    (('c1',), ('c2', 'c3'))
    >>> result.move_removing(overhand.stack("c1")[0]).move
    'lift'
    """
    cached: Classification | None = config.__dict__.get("_knotgraph_classification")
    if cached is None:
        cached = _run(config, frozenset(ALL_MOVES))
        config.__dict__["_knotgraph_classification"] = cached
    return cached


def is_semi_disentangled(config: Configuration, cable: str) -> bool:
    """Whether `cable` has no non-trivial pass: pulled away, with the others pinned, it frees.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences, is_semi_disentangled
    >>> lying_across = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]})
    >>> is_semi_disentangled(lying_across, "b")
    True
    """
    return classify(config).first_nontrivial_pass(cable, 0) is None


def is_disentangled(config: Configuration) -> bool:
    """Whether `config` has no crossings at all.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences, is_disentangled
    >>> is_disentangled(from_pass_sequences({"a": [], "b": []}))
    True
    """
    return config.crossing_count == 0


# -- the worklist -----------------------------------------------------------------------------


class _Reducer:
    """The worklist reduction of `diagram`, which it mutates."""

    def __init__(self, diagram: _Diagram, moves: frozenset[SimplifyingMove]) -> None:
        self.d = diagram
        self.moves = moves
        self.records: list[tuple[SimplifyingMove, list[int]]] = []  # each move, its passes
        # Work items as ints (no allocation per push): crossing x is x, end e of cable c is
        # ~(2 c + e), a negative number.
        self.queue: deque[int] = deque()
        self.queued: set[int] = set()

    def push(self, item: int) -> None:
        if item not in self.queued:
            self.queued.add(item)
            self.queue.append(item)

    def run(self) -> None:
        d = self.d
        order = _structural_cable_order(d.config)
        for c in order:
            self._push_ends_of(c)
        for c in order:  # crossings in order of first appearance along the cables in that order
            for p in d.passes_of(c):
                self.push(d.pass_crossing[p])
        self.drain()

    def drain(self) -> None:
        """Check queued ends and crossings until none is left: the fixpoint."""
        d = self.d
        while self.queue:
            item = self.queue.popleft()
            self.queued.discard(item)
            if item < 0:
                self.check_end(*divmod(~item, 2))
            elif d.crossing_alive(item):
                self.check_crossing(item)

    def apply(self, move: SimplifyingMove, passes: list[int]) -> None:
        self.records.append((move, self.remove(passes)))

    def remove(self, passes: list[int]) -> list[int]:
        """Remove `passes` (those still alive) and queue what their removal may have freed.

        Returns every pass removed, partners of vanished crossings included.
        """
        d = self.d
        removed: list[int] = []
        for p in passes:
            if not d.alive[p]:
                continue
            a, b, x, c = d.prev[p], d.next[p], d.pass_crossing[p], d.pass_cable[p]
            mode: MergeMode = "drop"
            gone = d.remove(p, mode)
            removed += gone
            for q in (a, b):
                if q != NONE and d.alive[q]:
                    self.push(d.pass_crossing[q])
            for q in gone[1:]:  # the partner of a vanished crossing: its neighbours changed too
                for r in (d.prev[q], d.next[q]):
                    if r != NONE:
                        self.push(d.pass_crossing[r])
                self._push_ends_of(d.pass_cable[q])
            if a == NONE or b == NONE:
                self._push_ends_of(c)
            if d.crossing_alive(x):
                self.push(x)
                for q in d.stacks[x]:
                    self._push_ends_of(d.pass_cable[q])
        return removed

    def _push_ends_of(self, cable: int) -> None:
        self.push(~(2 * cable))
        self.push(~(2 * cable + 1))

    def check_end(self, cable: int, end: int) -> None:
        if "lift" not in self.moves:
            return
        p = self.d.end_pass(cable, end)
        if p != NONE and self.d.is_top(p):
            self.apply("lift", [p])

    def check_crossing(self, x: int) -> None:
        if "R1" in self.moves:
            kink = self.find_kink(x)
            if kink is not None:
                self.apply("R1", list(kink))
                return
        if "R2" in self.moves:
            bigon = self.find_bigon(x)
            if bigon is not None:
                self.apply("R2", list(bigon))

    # -- R1 ---------------------------------------------------------------------------------

    def find_kink(self, x: int) -> tuple[int, int] | None:
        d = self.d
        stack = d.stacks[x]
        for p in stack:
            q = d.next[p]
            if q == NONE or d.pass_crossing[q] != x:
                continue
            if abs(stack.index(p) - stack.index(q)) != 1:
                continue  # another pass lies between the kink's two: a clasp, not a kink
            if d.rotation is None:
                if len(stack) == 2:
                    return p, q
            elif _adjacent(d.rotation[x], 2 * p + 1, 2 * q):
                return p, q
        return None

    # -- R2 ---------------------------------------------------------------------------------

    def find_bigon(self, x: int) -> tuple[int, int, int, int] | None:
        d = self.d
        stack = d.stacks[x]
        if len(stack) != 2:
            return None
        a, b = stack  # a above b at x
        for a2 in (d.prev[a], d.next[a]):
            if a2 == NONE:
                continue
            y = d.pass_crossing[a2]
            if y == x or len(d.stacks[y]) != 2 or d.stacks[y][0] != a2:
                continue
            b2 = d.stacks[y][1]
            if b2 not in (d.prev[b], d.next[b]):
                continue
            if self.bigon_is_empty(x, a, a2, b, b2):
                return a, b, a2, b2
        return None

    def bigon_is_empty(self, x: int, a: int, a2: int, b: int, b2: int) -> bool:
        d = self.d
        if d.rotation is not None:
            return self._face_is_bigon((a, a2), (b2, b)) or self._face_is_bigon((b, b2), (a2, a))
        return _connected_without(d, x, d.pass_crossing[a2], {(a, a2), (b, b2)})

    def _face_is_bigon(self, first: tuple[int, int], second: tuple[int, int]) -> bool:
        """Trace the face after segment first[0] -> first[1]; is it closed by `second`?"""
        d = self.d
        rotation = d.rotation
        assert rotation is not None
        (p, p2), (q2, q) = first, second
        # q2 is the pass of `second` at the far crossing, q the one back at the start.
        at_far = _half_toward(d, p2, p)
        if _successor(rotation[d.pass_crossing[p2]], at_far) != _half_toward(d, q2, q):
            return False
        at_start = _half_toward(d, q, q2)
        return _successor(rotation[d.pass_crossing[q]], at_start) == _half_toward(d, p, p2)


def _structural_cable_order(config: Configuration) -> list[int]:
    """The order in which cables seed the worklist: one that does not depend on labels.

    The reduction is not confluent: of an odd run of parallel crossings between two strands
    (three crossings, say, with the same strand on top) R2 removes two and one survives, and
    which one depends on the order the worklist meets them; without a planar map the R2
    connectivity test can also be undone by other removals. Seeding the worklist in the
    canonical cable order (see :func:`~knotgraph.canonical_form`) makes that order, and so the
    result, invariant under renaming and reordering the cables. The order is the one
    :func:`~knotgraph.canonical_form` itself takes (the same search, with the same limit), so it
    is the exact canonical order whenever ``canonical_form(config)`` returns: equal connected
    parts of any number of cables included. Past the limit
    (:func:`~knotgraph._canonical.search_limit`; only for pathologically symmetric single
    parts) the order comes from colour refinement
    (:func:`~knotgraph._canonical.refined_cable_order`), so seeding is always polynomial.
    """
    if len(config.cables) < 2:
        return list(range(len(config.cables)))
    try:
        return list(_least_order(config, False).order)
    except _SearchLimitError:
        return refined_cable_order(config)


def _half_toward(d: _Diagram, p: int, q: int) -> int:
    """The half-edge of pass `p` on the side of its neighbour `q` (see ``_Diagram.rotation``)."""
    return 2 * p + 1 if d.next[p] == q else 2 * p


def _successor(rotation: list[int], half: int) -> int:
    i = rotation.index(half)
    return rotation[(i + 1) % len(rotation)]


def _adjacent(rotation: list[int], h1: int, h2: int) -> bool:
    i, j = rotation.index(h1), rotation.index(h2)
    return (i - j) % len(rotation) in (1, len(rotation) - 1)


def _connected_without(d: _Diagram, x: int, y: int, cut: set[tuple[int, int]]) -> bool:
    """Whether crossings x and y are joined by segments other than the `cut` pass pairs."""
    blocked = cut | {(q, p) for p, q in cut}
    seen = {x}
    todo = [x]
    while todo:
        u = todo.pop()
        for p in d.stacks[u]:
            for q in (d.prev[p], d.next[p]):
                if q == NONE or (p, q) in blocked:
                    continue
                v = d.pass_crossing[q]
                if v == y:
                    return True
                if v not in seen:
                    seen.add(v)
                    todo.append(v)
    return False


def _run(config: Configuration, moves: frozenset[SimplifyingMove]) -> Classification:
    reducer = _Reducer(_Diagram(config), moves)
    reducer.run()
    return Classification(configuration=config, _diagram=reducer.d, _records=reducer.records)
