"""Hand-worked examples of classification and planning (DESIGN §3–4), checked move by move."""

from __future__ import annotations

import pytest

from knotgraph import (
    CableExtraction,
    Configuration,
    NodeDeletion,
    PassRef,
    PlannerState,
    Reidemeister,
    apply_move,
    classify,
    disentangle,
    from_pass_sequences,
    is_semi_disentangled,
    plan_next_move,
    plan_next_move_hulk,
    reduce,
)
from knotgraph.exceptions import IllegalMoveError

OVERHAND = {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}


def kinds(config: Configuration, **kwargs: object) -> list[str]:
    return [m.kind for m in disentangle(config, **kwargs).moves]  # type: ignore[arg-type]


def test_overhand_is_undone_by_exactly_one_node_deletion() -> None:
    config = from_pass_sequences(OVERHAND)
    result = classify(config)
    assert result.trivial_crossings == ("c1",)
    assert result.nontrivial_crossings == ("c2", "c3")
    assert result.move_removing(PassRef("rope", 0)) == result.steps[0]
    assert result.steps[0].move == "lift"
    # v_r is end 1 (no geometry: end 1 of the last cable); the first pass from there is c3 under.
    move = plan_next_move(config, state=PlannerState(reidemeister_done=True))
    assert isinstance(move, NodeDeletion)
    assert (move.crossing, move.target, move.hold) == ("c3", PassRef("rope", 5), PassRef("rope", 2))
    assert move.pull_segment == 5  # the segment leaving c3 away from end 1
    after = apply_move(config, move)
    assert [tuple(p) for p in after.cable("rope").passes] == [
        ("c1", 0),
        ("c2", 1),
        ("c1", 1),
        ("c2", 0),
    ]
    assert classify(after).nontrivial_crossings == ()
    assert is_semi_disentangled(after, "rope")
    assert kinds(config) == ["reidemeister", "node_deletion", "cable_extraction", "done"]
    assert kinds(config, planner=plan_next_move_hulk).count("node_deletion") == 2


@pytest.mark.parametrize("half_twists", [1, 2, 3, 4, 7])
def test_two_cable_twist_is_all_trivial(half_twists: int) -> None:
    a = [(f"t{i}", i % 2) for i in range(half_twists)]
    b = [(f"t{i}", 1 - i % 2) for i in range(half_twists)]
    config = from_pass_sequences({"a": a, "b": b})
    result = classify(config)
    assert result.nontrivial_crossings == ()
    assert {s.move for s in result.steps} == {"lift"}
    assert kinds(config) == ["reidemeister", "cable_extraction", "cable_extraction", "done"]


def test_cable_lying_across_another_is_all_trivial() -> None:
    config = from_pass_sequences({"under": [("x", 1)], "over": [("x", 0)]})
    assert classify(config).trivial_crossings == ("x",)
    assert is_semi_disentangled(config, "under") and is_semi_disentangled(config, "over")
    assert kinds(config).count("node_deletion") == 0


def test_stacked_three_pass_crossing() -> None:
    # Three cables through one point: top, middle, bottom; each lies straight.
    config = from_pass_sequences({"t": [("s", 0)], "m": [("s", 1)], "b": [("s", 2)]})
    assert config.pairwise_crossing_count == 3
    result = classify(config)
    assert result.steps[0].passes == (PassRef("t", 0),)  # the top lifts alone; k 3 -> 2
    assert result.trivial_crossings == ("s",)
    trace = disentangle(config)
    assert trace.count("node_deletion") == 0
    assert trace.count("cable_extraction") == 3


def test_stacked_kink_with_a_pass_between_is_kept() -> None:
    # Cable k passes s twice in a row (a kink) with cable m's pass between the two in the stack:
    # that is a clasp around m, not a removable kink. Without a planar map, R1 is only tried at
    # crossings of two passes, so nothing here is removed by R1.
    config = from_pass_sequences(
        {"k": [("w", 1), ("s", 0), ("s", 2), ("v", 1)], "m": [("w", 0), ("s", 1), ("v", 0)]}
    )
    steps = classify(config).steps
    assert all(step.move != "R1" for step in steps)


def test_kink_and_bigon_are_removed_by_r1_and_r2() -> None:
    kink = from_pass_sequences(
        {"a": [("w", 1), ("k", 0), ("k", 1), ("v", 1)], "b": [("w", 0), ("v", 0)]}
    )
    # The walls w and v are lifted only after the kink went (b's ends are on top).
    reduced_r = reduce(kink, moves=("R1", "R2"))
    assert "k" not in reduced_r.crossing_names
    bigon = from_pass_sequences(
        {
            "a": [("w", 1), ("u", 0), ("v", 0), ("z", 1)],
            "b": [("u", 1), ("v", 1)],
            "c": [("w", 0), ("z", 0)],
        }
    )
    reduced_b = reduce(bigon, moves=("R1", "R2"))
    assert set(reduced_b.crossing_names) == {"w", "z"}


def test_clasp_is_not_a_bigon() -> None:
    # a over b at u, b over a at v: the upper strand changes, R2 does not apply.
    clasp = from_pass_sequences({"a": [("u", 0), ("v", 1)], "b": [("u", 1), ("v", 0)]})
    assert reduce(clasp, moves=("R1", "R2")) == clasp


def test_illegal_moves_are_refused() -> None:
    config = from_pass_sequences(OVERHAND)
    move = plan_next_move(config, state=PlannerState(reidemeister_done=True))
    assert isinstance(move, NodeDeletion)
    on_top = move.model_copy(update={"target": PassRef("rope", 2), "crossing": "c3"})
    with pytest.raises(IllegalMoveError, match="top pass"):
        apply_move(config, on_top)
    with pytest.raises(IllegalMoveError, match="non-trivial"):
        apply_move(config, CableExtraction(cable="rope", grasp_end=move.end))
    with pytest.raises(IllegalMoveError, match="no cable"):
        apply_move(config, Reidemeister(right=("nope", 1), left=("rope", 0)))  # type: ignore[arg-type]
