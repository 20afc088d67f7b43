"""``disentangle(..., incremental=True)`` against planning from scratch on every configuration.

The incremental run keeps one reduction across moves. It must make legal moves (the trace's
configurations replay through :func:`~knotgraph.apply_move`, which checks each move against a
fresh classification), the same sequence of move kinds, and, on the inflated knot diagrams of
the benchmark, exactly the same moves. Where the reduction has a choice (which crossing of an
odd parallel run survives) a Node Deletion may target another crossing than from scratch.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from knotgraph import (
    Configuration,
    Done,
    NodeDeletion,
    PlannerState,
    Trace,
    apply_move,
    disentangle,
    from_pd,
    plan_next_move,
    plan_next_move_hulk,
)
from knotgraph._diagram import _Diagram
from knotgraph._execute import _disentangle_from_scratch
from knotgraph._incremental import _IncrementalScene, _Positions
from knotgraph._planner import Planner
from knotgraph.strategies import geometric_configurations

PLANNERS = [plan_next_move, plan_next_move_hulk]


def without_geometry(config: Configuration) -> Configuration:
    return config.model_copy(update={"geometry": None})


GEOMETRIC = geometric_configurations(cables=(1, 4), points=(4, 24), merge_radius=0.012).map(
    without_geometry
)


def both_ways(config: Configuration, planner: Planner, state: PlannerState) -> None:
    assert _IncrementalScene.applies_to(config)
    limit = 2 + config.pairwise_crossing_count + len(config.cables)
    fast = disentangle(config, planner=planner, state=state, incremental=True)
    slow = _disentangle_from_scratch(config, planner, state, limit)
    assert [m.kind for m in fast.moves] == [m.kind for m in slow.moves]
    replayed = fast.configurations  # apply_move rejects any illegal move
    for before, move in zip(replayed, fast.moves, strict=True):
        if isinstance(move, NodeDeletion):
            assert before.pass_at(move.target).depth > 0  # never a top pass


@given(GEOMETRIC, st.sampled_from(PLANNERS), st.booleans())
def test_incremental_run_plans_like_from_scratch(
    config: Configuration, planner: Planner, tension_done: bool
) -> None:
    # Skipping the opening Reidemeister move leaves R1 / R2 material for the deletions.
    both_ways(config, planner, PlannerState(reidemeister_done=tension_done))


@given(GEOMETRIC)
def test_default_run_is_the_planner_on_each_configuration(config: Configuration) -> None:
    trace = disentangle(config)
    state = PlannerState()
    for before, move in zip(trace.configurations, trace.moves, strict=True):
        assert plan_next_move(before, state=state) == move
        state = state.advance(move)


def _random_knot_pd(crossings: int, seed: int) -> Configuration:
    """An inflated random knot diagram cut open, as in ``benchmarks/bench_planner.py``."""
    pytest.importorskip("spherogram")
    benchmarks = str(Path(__file__).parents[1] / "benchmarks")
    sys.path.insert(0, benchmarks)
    try:
        from bench_planner import make_link, open_pd
    finally:
        sys.path.remove(benchmarks)
    return from_pd(open_pd(make_link(crossings, seed)))


@pytest.mark.parametrize(("crossings", "seed"), [(40, 1), (150, 2), (400, 3)])
@pytest.mark.parametrize("planner", PLANNERS, ids=["iron_man", "hulk"])
@pytest.mark.parametrize("tension_done", [False, True])
def test_incremental_run_on_inflated_knot_diagrams(
    crossings: int, seed: int, planner: Planner, tension_done: bool
) -> None:
    config = _random_knot_pd(crossings, seed)
    state = PlannerState(reidemeister_done=tension_done)
    limit = 2 + config.pairwise_crossing_count + len(config.cables)
    fast = disentangle(config, planner=planner, state=state, incremental=True)
    slow = _disentangle_from_scratch(config, planner, state, limit)
    assert fast.moves == slow.moves
    assert fast.move_count > 1


@given(st.lists(st.integers(0, 5), min_size=1, max_size=6), st.randoms(use_true_random=False))
def test_positions_track_indices_under_removals(lengths: list[int], rnd: random.Random) -> None:
    from knotgraph import from_pass_sequences

    cables = {}
    for c, n in enumerate(lengths):
        cables[f"c{c}"] = [(f"x{c}_{i}", 0) for i in range(n)]
    # Each crossing needs two passes: pair every pass with one on an extra cable.
    cables["z"] = [(x, 1) for passes in list(cables.values()) for x, _ in passes]
    config = from_pass_sequences(cables)
    positions = _Positions(_Diagram(config))
    live: list[list[int]] = []
    pid = 0
    for cable in config.cables:
        live.append(list(range(pid, pid + len(cable.passes))))
        pid += len(cable.passes)
    for _ in range(pid):
        c = rnd.randrange(len(live))
        if not live[c]:
            continue
        p = live[c].pop(rnd.randrange(len(live[c])))
        positions.remove(p)
        for cable, ids in enumerate(live):
            for index, q in enumerate(ids):
                assert positions.index(q, cable) == index


def test_trace_configurations_are_derived_from_start_and_moves() -> None:
    config = _random_knot_pd(40, 1)
    trace = disentangle(config)
    again = Trace.model_validate_json(trace.model_dump_json())
    assert again.start == config
    for before, move, after in zip(
        again.configurations, again.moves, again.configurations[1:], strict=False
    ):
        assert apply_move(before, move) == after
    assert not again.configurations[-1].cables


@pytest.mark.parametrize(
    ("moves", "message"),
    [((), "ends with Done"), ((Done(), Done()), "one Done")],
)
def test_trace_rejects_moves_without_a_single_final_done(
    moves: tuple[Done, ...], message: str
) -> None:
    config = _random_knot_pd(10, 1)
    with pytest.raises(ValueError, match=message):
        Trace(start=config, moves=moves)
