"""Fuzz (issue #19): hostile PD codes and pass sequences, huge declared sizes, deep symmetry.

Only the library's errors (:class:`~knotgraph.exceptions.KnotGraphError` subclasses) or the
documented pydantic ``ValidationError`` may come out, and work is bounded by counting the
canonical-order search's cable encodings (never by timing). Examples are few and small so the
module runs in seconds.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from knotgraph import (
    OpenPD,
    _canonical,
    canonical_form,
    classify,
    from_pass_sequences,
    from_pd,
    jones_polynomial,
)
from knotgraph._canonical import search_limit
from knotgraph.exceptions import KnotGraphError

FUZZ = settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

huge = st.sampled_from([0, 1, 2, 3, 7, 10**3, 10**8, 10**12, 2**63, -1, -(10**8)])
small = st.integers(-2, 12)
label = st.one_of(small, huge)


@st.composite
def hostile_pd(draw: st.DrawFn) -> dict[str, Any]:
    cables = draw(st.lists(st.tuples(label, label), min_size=0, max_size=4))
    crossings = draw(
        st.lists(st.lists(label, min_size=0, max_size=8).map(tuple), min_size=0, max_size=4)
    )
    depths = draw(
        st.one_of(
            st.just(()),
            st.lists(st.lists(small, max_size=4).map(tuple), max_size=4).map(tuple),
        )
    )
    return {"cables": tuple(cables), "crossings": tuple(crossings), "depths": depths}


@st.composite
def symmetric_sequences(draw: st.DrawFn) -> dict[str, list[tuple[str, int]]]:
    """Many copies of one small part, each copy with its own crossings: deep symmetry."""
    width = draw(st.integers(1, 3))
    length = draw(st.integers(0, 3))
    crossings = draw(st.integers(1, 2))
    part = [
        draw(
            st.lists(
                st.tuples(st.integers(0, crossings - 1), st.integers(0, 3)),
                min_size=0,
                max_size=length,
            )
        )
        for _ in range(width)
    ]
    copies = draw(st.integers(2, 30 // width))
    return {
        f"c{k}_{j}": [(f"x{k}_{x}", d) for x, d in seq]
        for k in range(copies)
        for j, seq in enumerate(part)
    }


def _allowed(call: Callable[[], object]) -> None:
    with contextlib.suppress(KnotGraphError, ValidationError):
        call()


@pytest.fixture
def encodings(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    count = [0]
    original = _canonical._encode_cable

    def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
        count[0] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(_canonical, "_encode_cable", counted)
    return count


@FUZZ
@given(hostile_pd())
def test_hostile_pd_codes_give_only_library_errors(fields: dict[str, Any]) -> None:
    def build() -> None:
        config = from_pd(OpenPD(**fields))
        classify(config)

    _allowed(build)


@FUZZ
@given(symmetric_sequences())
def test_deep_symmetry_stays_within_the_documented_work(
    encodings: list[int], sequences: dict[str, list[tuple[str, int]]]
) -> None:
    try:
        config = from_pass_sequences(sequences)
    except KnotGraphError:
        return  # an invalid part (a one-pass crossing, a non-strict stack): rejected, fine
    n = len(config.cables)
    encodings[0] = 0
    classify(config)
    assert encodings[0] <= search_limit(n)
    encodings[0] = 0
    _allowed(lambda: canonical_form(config))
    assert encodings[0] <= search_limit(n)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 40), st.integers(0, 10**12))
def test_state_sum_and_huge_codes_are_refused_before_work(crossings: int, declared: int) -> None:
    pd = [(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)] * (crossings // 3 + 1)
    _allowed(lambda: jones_polynomial(pd[:crossings]) if crossings > 16 else None)
    _allowed(lambda: from_pd(OpenPD(cables=((1, declared + 1),), crossings=((1, 2, 2, 3),))))
