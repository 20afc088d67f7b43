"""The tug test: every catalogue knot, loose and dense, its opening Reidemeister pull to the end.

A cable that behaves like a cable keeps its topology under that pull: the topology referee
sees no pass-through, and the arc of a cable between the move's two grasps on it (a one-cable
knot's ends) keeps its closure invariants (its Alexander polynomial). The tails beyond the
grasps, and the free ends of multi-cable knots (held by one end of two cables), may slip out
under a strand, which legitimately changes the overpass closure (the fisherman's knot's tails
slip out with no strand ever nearer than 0.7 of a diameter); for those the referee is the
check.

Before issue #14's physics (one PyBullet step per 240 Hz step, a grasp that stopped on the
grasped link's lag) 7 of these 26 pulls passed cables through each other;
:func:`test_the_tug_fails_on_the_former_physics` keeps one of them, so the test is seen to
fail on cables that do. One seed per knot and variant keeps the file near a minute and a half.
"""

from __future__ import annotations

from typing import Literal

import pytest

pytest.importorskip("pybullet")
pytest.importorskip("knotgraph.catalog")

from knotgraph_sim._scene import FORMER_PHYSICS
from knotgraph_sim._tug import TUG_CASES, TugResult, opening_pull

pytestmark = pytest.mark.sim


def _problems(tug: TugResult) -> list[str]:
    """What is wrong with `tug` for a cable that behaves like a cable (empty: nothing)."""
    out = []
    if tug.kind != "reidemeister":
        out.append(f"the first move is {tug.kind}")
    if tug.before is None or tug.after is None:
        out.append(f"the knot cannot be read: {tug.note}")
    referee = tug.referee
    if referee["pass_throughs"]:
        out.append(
            f"{referee['pass_throughs']} pass-throughs, the first "
            f"{referee['first_pass_through']}, min clearance {referee['min_clearance']:.2f}"
        )
    if tug.held_before != tug.held_after:
        out.append(f"a held arc changed: {tug.held_before} -> {tug.held_after}")
    return out


def test_every_catalogue_knot_and_variant_is_tugged() -> None:
    from knotgraph import catalog

    wanted = {(k, v) for k in catalog.list_knots() for v in ("loose", "dense")}
    assert {(knot, variant) for knot, variant, _ in TUG_CASES} == wanted


@pytest.mark.parametrize(("knot", "variant", "seed"), TUG_CASES)
def test_the_opening_pull_keeps_the_topology(
    knot: str, variant: Literal["loose", "dense"], seed: int
) -> None:
    tug = opening_pull(knot, variant=variant, seed=seed)
    assert not _problems(tug), _problems(tug)


def test_the_tug_fails_on_the_former_physics() -> None:
    tug = opening_pull("figure_eight", variant="loose", seed=0, physics=FORMER_PHYSICS)
    problems = _problems(tug)
    assert problems and "pass-throughs" in problems[0], problems
