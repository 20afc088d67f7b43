"""A mutable working copy of a configuration, for fast pass removal.

Reduction, classification and symbolic execution all remove passes. A :class:`Configuration` is
immutable and validated, so rebuilding one per removal would make every algorithm quadratic.
`_Diagram` holds the same data in flat lists with a doubly linked list of passes per cable; a
removal is O(k) for a crossing of k passes. Conversion back to a `Configuration` is O(size) and
happens once per public call.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Literal

from knotgraph._model import (
    Cable,
    Configuration,
    Geometry,
    HalfEdge,
    Pass,
    PassRef,
    Point,
    Polyline,
)

__all__: list[str] = []

#: How the polyline of two edges merged by a pass removal is kept.
#: ``"drop"``: unknown afterwards (the cable moved, as in a virtual reduction);
#: ``"join"``: the two polylines joined through the crossing (the cable did not move).
MergeMode = Literal["drop", "join"]

NONE = -1  # "no pass": the cable's end lies here

# Half-edges are immutable; sharing instances keeps rebuilding planar maps cheap.
_HALF_EDGES = [(HalfEdge(d, 0), HalfEdge(d, 1)) for d in range(64)]


def _half_edge(depth: int, side: int) -> HalfEdge:
    if depth < len(_HALF_EDGES):
        return _HALF_EDGES[depth][side]
    return HalfEdge(depth, 1 if side else 0)


class _Diagram:
    """Passes as integers ``0..P-1`` in configuration order, with per-cable linked lists."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        self.cable_names = [c.name for c in config.cables]
        names = list(config.crossing_names)
        self.crossing_names = names
        crossing_id = {name: i for i, name in enumerate(names)}
        self.pass_cable: list[int] = []
        self.pass_crossing: list[int] = []
        self.cable_start: list[int] = []  # ids run along each cable in turn
        self.first: list[int] = []
        self.last: list[int] = []
        stacks: list[list[int]] = [[] for _ in names]
        pid = 0
        for ci, cable in enumerate(config.cables):
            self.cable_start.append(pid)
            self.first.append(pid if cable.passes else NONE)
            for crossing, depth in cable.passes:
                x = crossing_id[crossing]
                self.pass_cable.append(ci)
                self.pass_crossing.append(x)
                stack = stacks[x]
                if depth < len(stack):
                    stack[depth] = pid
                else:  # deeper passes of this crossing come later along the cables
                    stack.extend([NONE] * (depth - len(stack)))
                    stack.append(pid)
                pid += 1
            self.last.append(pid - 1 if cable.passes else NONE)
        count = pid
        self.prev = [i - 1 for i in range(count)]
        self.next = [i + 1 for i in range(count)]
        for ci in range(len(self.cable_names)):
            if self.first[ci] != NONE:
                self.prev[self.first[ci]] = NONE
                self.next[self.last[ci]] = NONE
        self.alive = [True] * count
        # What removals changed, so that untouched cables and rotations are reused as they are.
        self.touched_crossings: set[int] = set()
        self.touched_cables: set[int] = set()
        self.stacks = stacks
        # Rotations list half-edges as ints, 2 p + side (side 0 towards end 0 of p's cable).
        self.rotation: list[list[int]] | None = None
        if config.planar_map is not None:
            planar_map = config.planar_map
            self.rotation = [
                [2 * stack[depth] + side for depth, side in planar_map[name]]
                for stack, name in zip(stacks, names, strict=True)
            ]
        self._init_geometry(config.geometry, crossing_id)

    def _init_geometry(self, geometry: Geometry | None, crossing_id: dict[str, int]) -> None:
        self.ends: list[list[Point]] | None = None
        self.crossing_pos: list[Point | None] = [None] * len(self.crossing_names)
        # seg0[c]: polyline of cable c's first segment; seg_after[p]: the segment after pass p.
        self.seg0: list[Polyline | None] = [None] * len(self.cable_names)
        self.seg_after: list[Polyline | None] = [None] * len(self.pass_cable)
        if geometry is None:
            return
        self.ends = [list(pair) for pair in geometry.ends]
        for name, point in geometry.crossings.items():
            self.crossing_pos[crossing_id[name]] = point
        if geometry.edges is not None:
            pid = 0
            for ci, lines in enumerate(geometry.edges):
                self.seg0[ci] = lines[0]
                for line in lines[1:]:
                    self.seg_after[pid] = line
                    pid += 1

    # -- queries ----------------------------------------------------------------------------

    def origin(self, p: int) -> PassRef:
        """Pass `p` as the configuration this diagram was made from names it."""
        c = self.pass_cable[p]
        return PassRef(self.cable_names[c], p - self.cable_start[c])

    def depth(self, p: int) -> int:
        return self.stacks[self.pass_crossing[p]].index(p)

    def is_top(self, p: int) -> bool:
        return self.stacks[self.pass_crossing[p]][0] == p

    def end_pass(self, cable: int, end: int) -> int:
        """The first pass met walking in from `end` of `cable`, or NONE."""
        return self.first[cable] if end == 0 else self.last[cable]

    def passes_of(self, cable: int) -> list[int]:
        out = []
        p = self.first[cable]
        while p != NONE:
            out.append(p)
            p = self.next[p]
        return out

    def crossing_alive(self, x: int) -> bool:
        return len(self.stacks[x]) >= 2

    # -- removal ----------------------------------------------------------------------------

    def remove(self, p: int, mode: MergeMode, *, moving: int | None = None) -> list[int]:
        """Remove pass `p`; a crossing left with one pass vanishes. Returns the removed passes.

        With `moving` (a cable that is being pulled), `p`'s own segments and any of that cable's
        are dropped, while another cable's segments merged through a vanished crossing are
        joined: that cable did not move. Without it, `mode` applies to every merge.
        """
        removed = [p]
        self._unlink(p, "drop" if moving is not None else mode)
        x = self.pass_crossing[p]
        stack = self.stacks[x]
        stack.remove(p)
        if self.rotation is not None:
            self.rotation[x] = [h for h in self.rotation[x] if h >> 1 != p]
        if len(stack) == 1:
            q = stack.pop()
            if self.rotation is not None:
                self.rotation[x] = []
            if moving is not None:
                mode = "drop" if self.pass_cable[q] == moving else "join"
            self._unlink(q, mode)
            removed.append(q)
        return removed

    def _unlink(self, p: int, mode: MergeMode) -> None:
        c = self.pass_cable[p]
        self.touched_cables.add(c)
        self.touched_crossings.add(self.pass_crossing[p])
        a, b = self.prev[p], self.next[p]
        before = self.seg0[c] if a == NONE else self.seg_after[a]
        after = self.seg_after[p]
        merged: Polyline | None = None
        if mode == "join" and before is not None and after is not None:
            merged = before + after[1:]
        if a == NONE:
            self.first[c] = b
            self.seg0[c] = merged
        else:
            self.next[a] = b
            self.seg_after[a] = merged
        if b == NONE:
            self.last[c] = a
        else:
            self.prev[b] = a
        self.alive[p] = False

    def retract(self, cable: int, end: int, upto: int) -> list[int]:
        """Draw `cable`'s free `end` back through the crossing of pass `upto` (Node Deletion).

        Every pass from `end` up to and including `upto` goes; the end now lies at that crossing
        and its segment keeps the polyline it had beyond `upto`. Other cables do not move, so
        their segments merged through vanished crossings keep their joined polylines.
        """
        x = self.pass_crossing[upto]
        point = self.crossing_pos[x]
        beyond = self.seg_after[upto] if end == 0 else self._seg_before(upto)
        neighbour = self.next[upto] if end == 0 else self.prev[upto]
        removed: list[int] = []
        while self.alive[upto]:  # `upto` may go early, as the partner of a pass before it
            removed += self.remove(self.end_pass(cable, end), "drop", moving=cable)
        if neighbour != NONE and not self.alive[neighbour]:
            beyond = None  # a kink went with it: the new end segment's shape is unknown
        if end == 0:
            self.seg0[cable] = beyond
        else:
            last = self.last[cable]
            if last == NONE:
                self.seg0[cable] = beyond
            else:
                self.seg_after[last] = beyond
        if self.ends is not None and point is not None:
            self.ends[cable][end] = point
        return removed

    def _seg_before(self, p: int) -> Polyline | None:
        a = self.prev[p]
        return self.seg0[self.pass_cable[p]] if a == NONE else self.seg_after[a]

    def remove_cable(self, cable: int) -> list[int]:
        """Remove every pass of `cable` (Cable Extraction); other cables keep joined polylines."""
        removed: list[int] = []
        while self.first[cable] != NONE:
            removed += self.remove(self.first[cable], "drop", moving=cable)
        return removed

    # -- back to a configuration ------------------------------------------------------------

    def to_configuration(self, *, drop_cables: Iterable[int] = ()) -> Configuration:
        """The current diagram as a `Configuration` (correct by construction, not re-validated)."""
        dropped = set(drop_cables)
        kept = [c for c in range(len(self.cable_names)) if c not in dropped]
        dirty = set(self.touched_cables)
        for x in self.touched_crossings:  # depths changed here, so these cables' passes did
            dirty.update(self.pass_cable[p] for p in self.stacks[x])
        old_cables = self.config.cables
        cables = []
        for c in kept:
            if c not in dirty:
                cables.append(old_cables[c])
                continue
            passes = tuple(
                Pass(self.crossing_names[self.pass_crossing[p]], self.depth(p))
                for p in self.passes_of(c)
            )
            cables.append(Cable.model_construct(name=self.cable_names[c], passes=passes))
        live = [x for x in range(len(self.crossing_names)) if self.crossing_alive(x)]
        planar_map = None
        if self.rotation is not None:
            old_map = self.config.planar_map
            assert old_map is not None
            planar_map = {}
            for x in live:
                name = self.crossing_names[x]
                if x not in self.touched_crossings:
                    planar_map[name] = old_map[name]
                    continue
                stack = self.stacks[x]
                planar_map[name] = tuple(
                    _half_edge(stack.index(h >> 1), h & 1) for h in self.rotation[x]
                )
        geometry = None
        if self.ends is not None:
            old = self.config.geometry
            assert old is not None
            has_edges = old.edges is not None
            geometry = Geometry.model_construct(
                ends=tuple((self.ends[c][0], self.ends[c][1]) for c in kept),
                crossings={
                    self.crossing_names[x]: pos
                    for x in live
                    if (pos := self.crossing_pos[x]) is not None
                },
                edges=tuple(self._edges_of(c) for c in kept) if has_edges else None,
                bounds=old.bounds,
            )
        return Configuration.model_construct(
            cables=tuple(cables), planar_map=planar_map, geometry=geometry
        )

    def _edges_of(self, cable: int) -> tuple[Polyline | None, ...]:
        return (self.seg0[cable], *(self.seg_after[p] for p in self.passes_of(cable)))
