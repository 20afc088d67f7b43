"""Properties of reduction, planning and symbolic execution on random configurations (DESIGN §3–4).

The examples come from the public strategies, so these tests also exercise what users get.
Profiles (``tests/conftest.py``) make CI run thousands of examples with a fixed seed.
"""

from __future__ import annotations

import json
import math
import random

from hypothesis import assume, given, note
from hypothesis import strategies as st

from knotgraph import (
    CableExtraction,
    Configuration,
    Done,
    NodeDeletion,
    PassRef,
    PlannerState,
    Reidemeister,
    Trace,
    apply_move,
    canonical_form,
    classify,
    disentangle,
    from_pass_sequences,
    from_polylines,
    is_semi_disentangled,
    move_from_json,
    plan_next_move,
    plan_next_move_hulk,
    reduce,
)
from knotgraph.exceptions import GeometryError
from knotgraph.strategies import (
    configurations,
    geometric_configurations,
    pass_sequence_configurations,
)

ANY = configurations(cables=(1, 3), crossings=(0, 8), max_stack=3)
STACKED = pass_sequence_configurations(cables=(1, 4), crossings=(0, 10), max_stack=4)


def revalidated(config: Configuration) -> Configuration:
    """Run every model rule on a configuration built internally without validation."""
    return Configuration.model_validate(config.model_dump())


@given(ANY)
def test_every_move_keeps_the_configuration_valid_and_terminates(config: Configuration) -> None:
    trace = disentangle(config)
    for c in trace.configurations:
        assert revalidated(c) == c
    bound = 1 + config.pairwise_crossing_count + len(config.cables)
    assert trace.move_count <= bound
    assert isinstance(trace.moves[-1], Done)
    assert not trace.configurations[-1].cables or isinstance(trace.moves[-1], Done)


@given(st.one_of(ANY, STACKED))
def test_crossings_never_increase_and_node_deletion_removes_one(config: Configuration) -> None:
    trace = disentangle(config)
    pairs = zip(trace.configurations, trace.configurations[1:], strict=False)
    for (before, after), move in zip(pairs, trace.moves, strict=False):
        assert after.crossing_count <= before.crossing_count
        assert after.pairwise_crossing_count <= before.pairwise_crossing_count
        assert after.pass_count <= before.pass_count
        if isinstance(move, NodeDeletion):
            assert after.pairwise_crossing_count < before.pairwise_crossing_count
        if isinstance(move, CableExtraction):
            assert len(after.cables) == len(before.cables) - 1


@given(st.one_of(ANY, STACKED))
def test_planner_makes_a_legal_move_until_done(config: Configuration) -> None:
    state = PlannerState()
    for _ in range(1 + config.pairwise_crossing_count + len(config.cables)):
        move = plan_next_move(config, state=state)
        if isinstance(move, Done):
            assert not config.cables
            return
        assert config.cables
        config = apply_move(config, move)  # raises IllegalMoveError on an illegal move
        state = state.advance(move)
    assert isinstance(plan_next_move(config, state=state), Done)


@given(st.one_of(ANY, STACKED))
def test_node_deletion_target_is_first_nontrivial_pass_and_never_on_top(
    config: Configuration,
) -> None:
    state = PlannerState(reidemeister_done=True)
    while config.cables:
        move = plan_next_move(config, state=state)
        if isinstance(move, NodeDeletion):
            result = classify(config)
            target = config.pass_at(move.target)
            assert target.depth > 0
            assert not result.is_trivial(move.target)
            passes = config.cable(move.cable).passes
            between = (
                range(move.target.index)
                if move.end.end == 0
                else range(move.target.index + 1, len(passes))
            )
            assert all(result.is_trivial(PassRef(move.cable, i)) for i in between)
            assert move.hold == config.stack(move.crossing)[0]
        elif isinstance(move, CableExtraction):
            assert is_semi_disentangled(config, move.cable)
        config = apply_move(config, move)
        state = state.advance(move)


@given(st.one_of(ANY, STACKED))
def test_reduce_is_idempotent_and_keeps_only_nontrivial(config: Configuration) -> None:
    once = reduce(config)
    assert reduce(once) == once
    assert revalidated(once) == once
    result = classify(config)
    assert once.pass_count == len(result.nontrivial_passes)
    assert config.pass_count == once.pass_count + len(result.removed_by)
    for cable in once.cables:  # in a reduced configuration no free end starts on top
        for index in (0, len(cable.passes) - 1) if cable.passes else ():
            assert cable.passes[index].depth > 0


def relabelled(config: Configuration, seed: int) -> tuple[Configuration, dict[str, str]]:
    """Rename cables and crossings and shuffle the cable order; return the cable renaming."""
    rng = random.Random(seed)
    cables = list(config.cables)
    rng.shuffle(cables)
    crossing_names = list(config.crossing_names)
    new_names = [f"k{i}" for i in range(len(crossing_names))]
    rng.shuffle(new_names)
    cross = dict(zip(crossing_names, new_names, strict=True))
    cable_map = {c.name: f"rope-{c.name}-{seed}" for c in cables}
    planar_map = None
    if config.planar_map is not None:
        planar_map = {cross[x]: [tuple(h) for h in r] for x, r in config.planar_map.items()}
    renamed = from_pass_sequences(
        {cable_map[c.name]: [(cross[p.crossing], p.depth) for p in c.passes] for c in cables},
        planar_map=planar_map,
    )
    return renamed, cable_map


# Larger scenes: odd runs of parallel crossings, where the reduction has a choice, occur here.
LARGE = geometric_configurations(cables=(2, 4), points=(10, 24))


@given(st.one_of(ANY, STACKED, LARGE), st.integers(0, 10_000), st.booleans())
def test_classification_is_invariant_under_relabelling(
    config: Configuration, seed: int, keep_map: bool
) -> None:
    config = Configuration(cables=config.cables, planar_map=config.planar_map if keep_map else None)
    renamed, cable_map = relabelled(config, seed)
    original = classify(config)
    other = classify(renamed)
    expected = {PassRef(cable_map[r.cable], r.index) for r in original.removed_by}
    note(f"renamed: {renamed}")
    assert set(other.removed_by) == expected


XY = st.floats(0.0, 0.2, allow_nan=False)
LINES = st.lists(
    st.lists(st.tuples(XY, XY, st.floats(0.0, 0.03, allow_nan=False)), min_size=3, max_size=9),
    min_size=1,
    max_size=3,
)


@given(LINES, st.floats(0, 2 * math.pi), st.floats(-1, 1), st.floats(-1, 1))
def test_classification_is_invariant_under_rigid_motions(
    lines: list[list[tuple[float, float, float]]], angle: float, dx: float, dy: float
) -> None:
    c, s = math.cos(angle), math.sin(angle)
    moved = [[(c * x - s * y + dx, s * x + c * y + dy, z) for x, y, z in line] for line in lines]
    try:
        config = from_polylines(lines)
        other = from_polylines(moved)
    except GeometryError:
        assume(False)
        return
    # Rotation about the vertical axis keeps every crossing, stack and counter-clockwise order.
    assert canonical_form(other) == canonical_form(config)
    assert set(classify(other).removed_by) == set(classify(config).removed_by)
    assert canonical_form(reduce(other)) == canonical_form(reduce(config))


@given(ANY)
def test_planning_is_deterministic(config: Configuration) -> None:
    again = Configuration.model_validate_json(config.model_dump_json())
    first = disentangle(config)
    second = disentangle(again)
    assert first.model_dump_json() == second.model_dump_json()


@given(ANY)
def test_moves_and_traces_round_trip_through_json(config: Configuration) -> None:
    trace = disentangle(config)
    for move in trace.moves:
        assert move_from_json(move.model_dump_json()) == move
    back = Trace.model_validate_json(trace.model_dump_json())
    assert back.model_dump_json() == trace.model_dump_json()
    json.loads(trace.model_dump_json())


@given(st.one_of(ANY, STACKED))
def test_iron_man_never_needs_more_node_deletions_than_hulk(config: Configuration) -> None:
    iron = disentangle(config)
    hulk = disentangle(config, planner=plan_next_move_hulk)
    assert iron.count("node_deletion") <= hulk.count("node_deletion")
    assert iron.move_count <= hulk.move_count


def test_reidemeister_comes_first_and_only_once() -> None:
    overhand = from_pass_sequences(
        {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    )
    trace = disentangle(overhand)
    assert isinstance(trace.moves[0], Reidemeister)
    assert sum(isinstance(m, Reidemeister) for m in trace.moves) == 1


@given(STACKED)
def test_move_count_is_at_most_one_plus_pairwise_crossings_plus_cables(
    config: Configuration,
) -> None:
    """The true bound with stacked crossings: a Node Deletion removes at least one *pass*.

    A stack of k passes counts k (k - 1) / 2 pairwise crossings; the bound counting it once,
    ``1 + crossings + cables``, is false (see the example below).
    """
    trace = disentangle(config)
    assert trace.move_count <= 1 + config.pairwise_crossing_count + len(config.cables)


def test_one_plus_crossings_plus_cables_is_not_a_bound_with_stacked_crossings() -> None:
    config = from_pass_sequences(
        {
            "c0": [("x0", 1), ("x1", 0), ("x2", 0), ("x0", 0), ("x2", 1)],
            "c1": [("x0", 2), ("x0", 3), ("x1", 1)],
        }
    )
    trace = disentangle(config)
    assert trace.move_count > 1 + config.crossing_count + len(config.cables)
    assert trace.move_count <= 1 + config.pairwise_crossing_count + len(config.cables)
