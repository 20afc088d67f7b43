"""The tug test: every catalogue knot, loose and dense, its opening Reidemeister pull to the end.

A cable that behaves like a cable keeps its topology under that pull: the topology referee
sees no pass-through, and a cable the move holds at both ends keeps its own closure (its
Alexander polynomial). Multi-cable knots are held by one end of two cables: a free end may
slip out under a strand, which legitimately changes overpass-closure invariants (the
fisherman's knot's tails slip out with no strand ever nearer than 0.7 of a diameter), so for
them the referee is the check and the invariants are compared only for cables held at both
ends.

Today's physics (issue #14) passes cables through each other under the pull in the cases
marked ``xfail(strict=True)``: a fix of the physics turns them into XPASS, a red test, and the
mark must then be removed. One seed per knot and variant, chosen where today's outcome has a
margin (the smallest clearance at least 0.05 of a diameter from the referee's 0.5, see
``benchmarks/SIM_RESULTS.md``), keeps the file near a minute.
"""

from __future__ import annotations

from typing import Literal

import pytest

pytest.importorskip("pybullet")
pytest.importorskip("knotgraph.catalog")

from knotgraph_sim._tug import opening_pull

pytestmark = pytest.mark.sim

PASS_THROUGH = pytest.mark.xfail(
    strict=True, reason="issue #14: cables pass through each other under the opening pull"
)

#: (knot, variant, seed, fails today) and today's smallest clearance (diameters), for the reader.
TODAY = [
    ("figure_eight", "loose", 0, True),  # 0.00, unties
    ("figure_eight", "dense", 1, True),  # 0.07, unties
    ("overhand", "loose", 0, True),  # 0.03, unties
    ("overhand", "dense", 0, True),  # 0.40
    ("carrick_bend", "loose", 1, False),  # 0.67
    ("carrick_bend", "dense", 1, True),  # 0.43
    ("sheet_bend", "loose", 0, False),  # 0.73
    ("sheet_bend", "dense", 0, True),  # 0.10, an a/b flip
    ("square_knot", "loose", 1, False),  # 0.83
    ("square_knot", "dense", 0, False),  # 0.74
    ("two_cable_twist", "loose", 0, False),  # 0.83
    ("two_cable_twist", "dense", 1, False),  # 0.80
    ("crown_knot", "loose", 0, False),  # 0.62
    ("crown_knot", "dense", 2, False),  # 0.66
    ("fishermans_knot", "loose", 0, False),  # 0.76
    ("fishermans_knot", "dense", 0, False),  # 0.79
    ("two_cable_overhand", "loose", 1, False),  # 0.58
    ("two_cable_overhand", "dense", 1, True),  # 0.40
    ("three_cable_braid", "loose", 0, False),  # 0.86
    ("three_cable_braid", "dense", 0, False),  # 0.86
    ("three_cable_carrick_bend", "loose", 1, False),  # 0.75
    ("three_cable_carrick_bend", "dense", 0, False),  # 0.66
    ("three_cable_sheet_bend", "loose", 0, False),  # 0.63
    ("three_cable_sheet_bend", "dense", 1, False),  # 0.60
    ("three_cable_square_knot", "loose", 1, False),  # 0.69
    ("three_cable_square_knot", "dense", 1, False),  # 0.82
]
CASES = [
    pytest.param(knot, variant, seed, marks=[PASS_THROUGH] if fails else [])
    for knot, variant, seed, fails in TODAY
]


def test_every_catalogue_knot_and_variant_is_tugged() -> None:
    from knotgraph import catalog

    wanted = {(k, v) for k in catalog.list_knots() for v in ("loose", "dense")}
    assert {(knot, variant) for knot, variant, _, _ in TODAY} == wanted


@pytest.mark.parametrize(("knot", "variant", "seed"), CASES)
def test_the_opening_pull_keeps_the_topology(
    knot: str, variant: Literal["loose", "dense"], seed: int
) -> None:
    tug = opening_pull(knot, variant=variant, seed=seed)
    assert tug.kind == "reidemeister", tug
    assert tug.before is not None, tug.note
    assert tug.after is not None, f"the pulled knot cannot be read: {tug.note}"
    referee = tug.referee
    assert referee["pass_throughs"] == 0, (
        f"{referee['pass_throughs']} pass-throughs, the first {referee['first_pass_through']}, "
        f"min clearance {referee['min_clearance']:.2f}"
    )
    for k in tug.held_cables():
        assert tug.after["cable_knots"][k] == tug.before["cable_knots"][k], (k, tug)
