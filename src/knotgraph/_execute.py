"""Symbolic execution: a move's graph effect, and running a planner until the scene is done."""

from __future__ import annotations

import logging
from functools import cached_property

from pydantic import BaseModel, ConfigDict, model_validator

from knotgraph._diagram import _Diagram
from knotgraph._incremental import _IncrementalScene, run_incremental
from knotgraph._model import Configuration, _full_repr
from knotgraph._moves import CableExtraction, Done, EndRef, Move, NodeDeletion, Reidemeister
from knotgraph._planner import (
    AnyMove,
    Planner,
    PlannerState,
    plan_next_move,
    plan_next_move_hulk,
)
from knotgraph._reduce import is_semi_disentangled, reduce
from knotgraph.exceptions import IllegalMoveError, UnknownReferenceError

_log = logging.getLogger(__name__)

__all__ = ["Trace", "apply_move", "disentangle"]


def apply_move(config: Configuration, move: AnyMove) -> Configuration:
    """Return the configuration after `move`'s graph effect (DESIGN §4).

    Parameters
    ----------
    config : Configuration
        The configuration the move was planned on.
    move : Reidemeister, NodeDeletion, CableExtraction or Done
        The move to apply.

    Returns
    -------
    Configuration
        ``Reidemeister``: the R1 / R2 reduction, with v_r and v_l moved to the right and left
        workspace bounds (when known); segments whose shape changed lose their polylines.
        ``NodeDeletion``: every pass of the cable from its end up to and including the target
        goes; the end now lies at the target's crossing; other cables keep their polylines.
        ``CableExtraction``: the cable leaves the scene. ``Done``: unchanged.

    Raises
    ------
    IllegalMoveError
        If the move does not fit the configuration (an unknown cable, a Node Deletion target
        that is a top pass, an extraction of a cable that is not semi-disentangled, ``Done``
        with cables left).

    Examples
    --------
    >>> from knotgraph import PlannerState, apply_move, from_pass_sequences, plan_next_move
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> move = plan_next_move(overhand, state=PlannerState(reidemeister_done=True))
    >>> [tuple(p) for p in apply_move(overhand, move).cable("rope").passes]
    [('c1', 0), ('c2', 1), ('c1', 1), ('c2', 0)]
    """
    try:
        if isinstance(move, Reidemeister):
            return _apply_reidemeister(config, move)
        if isinstance(move, NodeDeletion):
            return _apply_node_deletion(config, move)
        if isinstance(move, CableExtraction):
            return _apply_extraction(config, move)
    except UnknownReferenceError as err:
        raise IllegalMoveError(f"{move.kind}: {err}") from None
    if config.cables:
        raise IllegalMoveError(f"Done, but cables {list(config.cable_names)} are left")
    return config


def _check_end(config: Configuration, end: EndRef, what: str) -> None:
    config.cable(end.cable)
    if end.end not in (0, 1):
        raise IllegalMoveError(f"{what} {tuple(end)}: an end is 0 or 1")


def _apply_reidemeister(config: Configuration, move: Reidemeister) -> Configuration:
    _check_end(config, move.right, "Reidemeister right endpoint")
    _check_end(config, move.left, "Reidemeister left endpoint")
    reduced = reduce(config, moves=("R1", "R2"))
    geometry = reduced.geometry
    if geometry is None or geometry.bounds is None:
        return reduced
    ends = [list(pair) for pair in geometry.ends]
    edges = [list(lines) for lines in geometry.edges] if geometry.edges is not None else None
    for end, bound in ((move.right, geometry.bounds.xmax), (move.left, geometry.bounds.xmin)):
        c = reduced.cable_position(end.cable)
        ends[c][end.end] = (bound, ends[c][end.end][1])
        if edges is not None:
            edges[c][0 if end.end == 0 else -1] = None  # the pulled end's segment moved
    new_geometry = geometry.model_copy(
        update={
            "ends": tuple((a, b) for a, b in ends),
            "edges": tuple(tuple(lines) for lines in edges) if edges is not None else None,
        }
    )
    return reduced.model_copy(update={"geometry": new_geometry})


def _apply_node_deletion(config: Configuration, move: NodeDeletion) -> Configuration:
    _check_end(config, move.end, "Node Deletion endpoint")
    target = config.pass_at(move.target)
    if move.target.cable != move.end.cable or move.cable != move.end.cable:
        raise IllegalMoveError(
            f"Node Deletion: target {tuple(move.target)} and end {tuple(move.end)} must be on "
            f"cable {move.cable!r}"
        )
    if target.crossing != move.crossing:
        raise IllegalMoveError(
            f"Node Deletion: pass {tuple(move.target)} lies at crossing {target.crossing!r}, "
            f"not {move.crossing!r}"
        )
    if target.depth == 0:
        raise IllegalMoveError(
            f"Node Deletion: pass {tuple(move.target)} is the top pass of crossing "
            f"{move.crossing!r}; only an undercrossing can be undone"
        )
    d = _Diagram(config)
    c = config.cable_position(move.cable)
    passes = d.passes_of(c)
    d.retract(c, move.end.end, passes[move.target.index])
    return d.to_configuration()


def _apply_extraction(config: Configuration, move: CableExtraction) -> Configuration:
    _check_end(config, move.grasp_end, "Cable Extraction grasp endpoint")
    if move.grasp_end.cable != move.cable:
        raise IllegalMoveError(
            f"Cable Extraction of {move.cable!r} grasps cable {move.grasp_end.cable!r}"
        )
    if not is_semi_disentangled(config, move.cable):
        raise IllegalMoveError(
            f"Cable Extraction: cable {move.cable!r} still has non-trivial passes; pulling it "
            f"out would drag the others along"
        )
    d = _Diagram(config)
    c = config.cable_position(move.cable)
    d.remove_cable(c)
    return d.to_configuration(drop_cables=[c])


class Trace(BaseModel):
    """A run of a planner to done: where it started and the moves it made.

    The moves end with the only ``Done``. The configurations between them are derived, like
    everything else in a configuration beyond its cables' passes: ``configurations[0]`` is
    `start` and ``configurations[i + 1] == apply_move(configurations[i], moves[i])``, so there
    is one configuration before each move. Storing them would make a trace (and its JSON)
    quadratic in size; they are computed on first access, O(P) per move.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    start: Configuration
    moves: tuple[Move, ...]

    @model_validator(mode="after")
    def _check_done(self) -> Trace:
        if not self.moves or not isinstance(self.moves[-1], Done):
            raise ValueError("a trace ends with Done")
        if any(isinstance(m, Done) for m in self.moves[:-1]):
            raise ValueError("a trace has one Done, at its end")
        return self

    @cached_property
    def configurations(self) -> tuple[Configuration, ...]:
        """The configuration before each move (the last is the empty scene)."""
        configurations = [self.start]
        for move in self.moves[:-1]:
            configurations.append(apply_move(configurations[-1], move))
        return tuple(configurations)

    @property
    def move_count(self) -> int:
        """Moves made, not counting the final ``Done``."""
        return sum(not isinstance(m, Done) for m in self.moves)

    def count(self, kind: str) -> int:
        """How many moves of `kind` (e.g. ``"node_deletion"``) the trace holds."""
        return sum(m.kind == kind for m in self.moves)

    def __repr__(self) -> str:
        """One line: the move counts by kind and the start's counts."""
        kinds = dict.fromkeys(m.kind for m in self.moves if not isinstance(m, Done))
        counts = ", ".join(f"{self.count(k)} {k}" for k in kinds)
        start = repr(self.start).removeprefix("<Configuration: ").split(";")[0].rstrip(">")
        moves = f"{self.move_count} move" + ("" if self.move_count == 1 else "s")
        return f"<Trace: {moves} ({counts or 'none'}) from {start}>"

    def __str__(self) -> str:
        """Every field, nested models included."""
        return _full_repr(self)


def disentangle(
    config: Configuration,
    *,
    planner: Planner = plan_next_move,
    state: PlannerState | None = None,
    max_moves: int | None = None,
    incremental: bool = False,
) -> Trace:
    """Run `planner` from `config` until it says ``Done``, applying each move symbolically.

    Parameters
    ----------
    config : Configuration
        The start.
    planner : callable, optional
        ``planner(config, *, state=...)``; IRON-MAN by default.
    state : PlannerState, optional
        The starting state.
    max_moves : int, optional
        Stop with an error past this many moves; by default ``2 + pairwise crossings + cables``
        (one more than IRON-MAN ever needs, so a planner that loops is caught).
    incremental : bool, optional
        Keep one working diagram and its reduction across moves instead of planning from
        scratch on each configuration: near-linear instead of quadratic on large
        configurations (see Notes). Only for the built-in planners on configurations with a
        planar map and no geometry; elsewhere it is ignored.

    Returns
    -------
    Trace
        The start and the moves, JSON-serialisable with ``trace.model_dump_json()``;
        ``trace.configurations`` holds the configuration before each move.

    Raises
    ------
    IllegalMoveError
        If the planner makes an illegal move or exceeds `max_moves`.

    Notes
    -----
    By default each move is planned from scratch, so ``trace.moves[i]`` is exactly
    ``plan_next_move(trace.configurations[i], state=...)``; a run of m moves on P passes costs
    O(m P k). With ``incremental=True`` one working diagram follows the moves and its reduction
    is updated only where a move removed passes (``knotgraph._incremental`` says why that
    reduction stays sound), so the run costs about O(P k log P) in all. The reduction is
    conservative and, where it has a choice, order dependent: of an odd run of parallel
    crossings between two cables one survives, and which one depends on the order in which the
    simplifying moves meet them. The incremental run meets them in another order than a fresh
    classification does, so on such configurations a Node Deletion may target another crossing
    of the same run. The sequence of move kinds is the same in every case the test suite has
    found, and every move is legal for its configuration.

    Examples
    --------
    >>> from knotgraph import disentangle, from_pass_sequences
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> [m.kind for m in disentangle(overhand).moves]
    ['reidemeister', 'node_deletion', 'cable_extraction', 'done']
    """
    limit = (
        max_moves
        if max_moves is not None
        else 2 + config.pairwise_crossing_count + len(config.cables)
    )
    state = state or PlannerState()
    builtin = {plan_next_move: False, plan_next_move_hulk: True}
    if incremental and planner in builtin and _IncrementalScene.applies_to(config):
        moves = run_incremental(config, hulk=builtin[planner], state=state, limit=limit)
        trace = Trace.model_construct(start=config, moves=tuple(moves))
        how = "incrementally"
    else:
        trace = _disentangle_from_scratch(config, planner, state, limit)
        how = "from scratch"
    if _log.isEnabledFor(logging.DEBUG):
        _log.debug(
            "disentangled %d cable(s), %d crossing(s) %s in %d moves: %s",
            len(config.cables),
            config.crossing_count,
            how,
            trace.move_count,
            ", ".join(m.kind for m in trace.moves),
        )
    return trace


def _disentangle_from_scratch(
    config: Configuration, planner: Planner, state: PlannerState, limit: int
) -> Trace:
    configurations = [config]
    moves: list[AnyMove] = []
    while True:
        move = planner(configurations[-1], state=state)
        moves.append(move)
        if isinstance(move, Done):
            apply_move(configurations[-1], move)  # checks that nothing is left
            break
        if len(moves) > limit:
            raise IllegalMoveError(f"planner made more than {limit} moves without finishing")
        configurations.append(apply_move(configurations[-1], move))
        state = state.advance(move)
    trace = Trace.model_construct(start=config, moves=tuple(moves))
    trace.__dict__["configurations"] = tuple(configurations)  # already computed
    return trace
