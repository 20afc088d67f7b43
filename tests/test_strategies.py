"""The strategies build valid values instead of filtering, and shrink towards small examples."""

from __future__ import annotations

from collections import Counter
from typing import Any

import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st
from hypothesis.internal.observability import (
    add_observability_callback,
    remove_observability_callback,
)

from knotgraph import Configuration
from knotgraph.strategies import (
    configurations,
    geometric_configurations,
    pass_sequence_configurations,
)

FIXED = settings(database=None, derandomize=True, suppress_health_check=list(HealthCheck))


def _rejected_fraction(strategy: st.SearchStrategy[Configuration], examples: int) -> float:
    statuses: Counter[str] = Counter()

    def observe(obs: Any) -> None:
        if getattr(obs, "type", None) == "test_case":
            statuses[obs.status] += 1

    @seed(0)
    @settings(FIXED, max_examples=examples, derandomize=False)
    @given(strategy)
    def draw_all(config: Configuration) -> None:
        pass

    add_observability_callback(observe)
    try:
        draw_all()
    finally:
        remove_observability_callback(observe)
    return statuses["gave_up"] / sum(statuses.values())


@pytest.mark.parametrize(
    "strategy",
    [configurations(), geometric_configurations(), st.from_type(Configuration)],
    ids=["configurations", "geometric", "from_type"],
)
def test_few_draws_are_rejected(strategy: st.SearchStrategy[Configuration]) -> None:
    # Before: about half of from_type's draws and two thirds of the geometric ones.
    assert _rejected_fraction(strategy, 150) < 0.2


@pytest.mark.parametrize("run_seed", [0, 1, 2])
def test_a_failing_property_shrinks_to_one_cable(run_seed: int) -> None:
    seen: list[Configuration] = []

    @seed(run_seed)
    @settings(FIXED, max_examples=1000, derandomize=False, print_blob=False)
    @given(pass_sequence_configurations())
    def no_more_than_three_crossings(config: Configuration) -> None:
        seen.append(config)
        assert config.crossing_count <= 3

    with pytest.raises(AssertionError):
        no_more_than_three_crossings()
    reported = seen[-1]  # hypothesis replays the shrunk example last
    assert reported.crossing_count == 4
    assert len(reported.cables) == 1  # before: 3 cables at seeds 0 and 2
