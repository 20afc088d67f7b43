"""Disentangling in near-linear time: one working diagram, its reduction kept up to date.

Planning from scratch after every move re-reduces the whole configuration, so a run of O(n) moves
costs O(n^2). Here (``disentangle(..., incremental=True)``) one :class:`_Diagram` follows the
moves and one reduction of it is kept at a fixpoint: a move removes passes, and the reduction
only re-checks what those removals touched.

Why the kept reduction stays sound (with a planar map): a simplifying move stays applicable, or
is absorbed by crossings vanishing, when *other* passes are removed. A Node Deletion removes a
run U of the cable from its end up to the target, and every pass of U but the target is
trivial; replaying the old reduction's moves after the deletion, each is still applicable or
absorbed (a bigon or kink with a pass in U has its cable-mates in U too, since U is a
contiguous run ending at a non-trivial pass). So removing the target from the old reduced
diagram and re-checking around it gives a reduction of the new configuration. A Cable
Extraction removes a cable all of whose passes are trivial, which changes nothing else. The
opening Reidemeister move is followed by one fresh reduction.

The reduction is not confluent: of an odd run of parallel crossings one survives, and which one
depends on the order. So this reduction can keep another crossing of such a run than a fresh
classification of the same configuration; the planner then targets another crossing of it.

Without a planar map the R2 test is a connectivity test that other removals can undo, and with
geometry the planner computes action tuples from the configuration itself; both plan from
scratch instead.
"""

from __future__ import annotations

from collections.abc import Sequence

from knotgraph._diagram import NONE, _Diagram
from knotgraph._model import Configuration, PassRef
from knotgraph._moves import CableExtraction, Done, EndRef, NodeDeletion, Reidemeister
from knotgraph._planner import AnyMove, PlannerState, _decide
from knotgraph._reduce import ALL_MOVES, _Reducer
from knotgraph.exceptions import IllegalMoveError

__all__: list[str] = []


class _Positions:
    """Each live pass's index along its cable under removals: a Fenwick tree over pass ids.

    Pass ids run along each cable in turn, so a pass's index is the number of live ids between
    its cable's first id and its own; queries and removals are O(log P).
    """

    def __init__(self, d: _Diagram) -> None:
        self.size = len(d.pass_cable)
        self.tree = [0] + [i & -i for i in range(1, self.size + 1)]  # every pass alive
        self.start = d.cable_start

    def remove(self, p: int) -> None:
        i = p + 1
        while i <= self.size:
            self.tree[i] -= 1
            i += i & -i

    def _live_before(self, p: int) -> int:
        total = 0
        i = p
        while i > 0:
            total += self.tree[i]
            i -= i & -i
        return total

    def index(self, p: int, cable: int) -> int:
        return self._live_before(p) - self._live_before(self.start[cable])


class _IncrementalScene:
    """A configuration under a run of moves, with its reduction at its fixpoint throughout.

    Implements the planner's scene protocol (``knotgraph._planner._Scene``).
    """

    def __init__(self, config: Configuration, *, hulk: bool) -> None:
        self.hulk = hulk
        self.diagram = _Diagram(config)
        self.positions = _Positions(self.diagram)
        self.present = list(range(len(config.cables)))  # cables still in the scene, in order
        self.cable_id = {name: c for c, name in enumerate(self.diagram.cable_names)}
        self.crossing_id = {name: x for x, name in enumerate(self.diagram.crossing_names)}
        self.issued: dict[PassRef, int] = {}  # pass refs handed to the planner, to their ids
        self._reduction: _Reducer | None = None  # built when first needed

    @staticmethod
    def applies_to(config: Configuration) -> bool:
        """Whether the incremental run applies: a planar map and no geometry."""
        return config.planar_map is not None and config.geometry is None

    # -- the planner's view -----------------------------------------------------------------

    @property
    def cable_names(self) -> Sequence[str]:
        return [self.diagram.cable_names[c] for c in self.present]

    def target(self, right: EndRef) -> PassRef | None:
        p = self._target_pass(self.cable_id[right.cable], right.end)
        return None if p == NONE else self._ref(p)

    def crossing_of(self, ref: PassRef) -> str:
        return self.diagram.crossing_names[self.diagram.pass_crossing[self.issued[ref]]]

    def top_pass(self, crossing: str) -> PassRef:
        return self._ref(self.diagram.stacks[self.crossing_id[crossing]][0])

    # -- moves ------------------------------------------------------------------------------

    def apply(self, move: AnyMove) -> None:
        """Make `move`'s graph effect, as :func:`~knotgraph.apply_move` would."""
        d = self.diagram
        if isinstance(move, Reidemeister):
            alive = list(d.alive)
            _Reducer(d, frozenset(("R1", "R2"))).run()
            removed = [p for p, was in enumerate(alive) if was and not d.alive[p]]
            # Where the reduction has a choice (which crossing of an odd run of parallel
            # crossings survives) tension may keep another one than a kept reduction would:
            # reduce afresh, once, when next needed.
            self._reduction = None
        elif isinstance(move, NodeDeletion):
            c = self.cable_id[move.cable]
            removed = d.retract(c, move.end.end, self.issued[move.target])
        elif isinstance(move, CableExtraction):
            c = self.cable_id[move.cable]
            removed = d.remove_cable(c)
            self.present.remove(c)
        else:
            return
        self.issued.clear()  # indices shift with the removals
        for p in removed:
            self.positions.remove(p)
        if self._reduction is not None:
            # The removals are the move's; the reduction re-checks only what they touched.
            self._reduction.remove(removed)
            self._reduction.drain()

    @property
    def reduction(self) -> _Reducer:
        """The reduction of the current diagram, kept at its fixpoint."""
        if self._reduction is None:
            self._reduction = _reduction_of(self.diagram)
        return self._reduction

    # -- helpers ----------------------------------------------------------------------------

    def _target_pass(self, cable: int, end: int) -> int:
        if not self.hulk:
            return self.reduction.d.end_pass(cable, end)
        d = self.diagram
        p = d.end_pass(cable, end)
        while p != NONE and d.is_top(p):  # every pass walked here goes with the deletion
            p = d.next[p] if end == 0 else d.prev[p]
        return p

    def _ref(self, p: int) -> PassRef:
        """`p` as the current configuration names it; remembered until the next move."""
        c = self.diagram.pass_cable[p]
        ref = PassRef(self.diagram.cable_names[c], self.positions.index(p, c))
        self.issued[ref] = p
        return ref


def _reduction_of(d: _Diagram) -> _Reducer:
    """The full reduction of `d`'s current state, on a copy with the same pass ids."""
    reducer = _Reducer(_Diagram(d.config), frozenset(ALL_MOVES))
    removed = [p for p, alive in enumerate(d.alive) if not alive]
    reducer.remove(removed)
    reducer.queue.clear()
    reducer.queued.clear()
    reducer.run()
    return reducer


def run_incremental(
    config: Configuration, *, hulk: bool, state: PlannerState, limit: int
) -> list[AnyMove]:
    """Plan and apply moves from `config` until ``Done``; the moves, ``Done`` last."""
    scene = _IncrementalScene(config, hulk=hulk)
    moves: list[AnyMove] = []
    while True:
        move = _decide(scene, None, state)
        moves.append(move)
        if isinstance(move, Done):
            return moves
        if len(moves) > limit:
            raise IllegalMoveError(f"planner made more than {limit} moves without finishing")
        scene.apply(move)
        state = state.advance(move)
