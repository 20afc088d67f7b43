"""Hypothesis strategies for valid configurations, to property-test disentangling policies.

Two families:

:func:`pass_sequence_configurations`
    Random pass sequences: any number of crossings with stacks of 2 or more passes, dealt to
    cables in random order. Every valid combinatorial configuration can come out, including
    ones no real cable could lie in; there is no planar map.
:func:`geometric_configurations`
    Random 3D polylines turned into diagrams by :func:`~knotgraph.from_polylines`, so every
    example is realisable on a table and has a planar map and geometry.

:func:`configurations` mixes both. Installing knotgraph registers it for
``st.from_type(Configuration)`` through hypothesis's entry point.

Examples
--------
>>> from hypothesis import given, settings
>>> from knotgraph import disentangle
>>> from knotgraph.strategies import pass_sequence_configurations
>>> @settings(max_examples=20, database=None)
... @given(pass_sequence_configurations(cables=(1, 2), crossings=(0, 4)))
... def test_ends_done(config):
...     assert disentangle(config).moves[-1].kind == "done"
>>> test_ends_done()
"""

from __future__ import annotations

from typing import Any

from hypothesis import assume
from hypothesis import strategies as st
from hypothesis.strategies import DrawFn, SearchStrategy

from knotgraph._builders import from_pass_sequences
from knotgraph._model import Configuration
from knotgraph.exceptions import GeometryError

__all__ = ["configurations", "geometric_configurations", "pass_sequence_configurations"]


def pass_sequence_configurations(
    *,
    cables: tuple[int, int] = (1, 3),
    crossings: tuple[int, int] = (0, 8),
    max_stack: int = 2,
    with_positions: bool = False,
) -> SearchStrategy[Configuration]:
    """Configurations from random pass sequences (no planar map).

    Parameters
    ----------
    cables : (min, max)
        How many cables.
    crossings : (min, max)
        How many crossings.
    max_stack : int
        The largest stack; 2 gives only ordinary crossings, more gives stacked ones.
    with_positions : bool
        Also draw distinct end positions in a 0.3 m x 0.3 m workspace with bounds.

    Returns
    -------
    SearchStrategy[Configuration]
    """
    if max_stack < 2:
        raise ValueError(f"max_stack must be at least 2, got {max_stack}")

    @st.composite
    def build(draw: DrawFn) -> Configuration:
        n = draw(st.integers(*cables))
        m = draw(st.integers(*crossings))
        sequences: list[list[tuple[str, int]]] = [[] for _ in range(n)]
        for x in range(m):
            k = draw(st.integers(2, max_stack))
            for depth in range(k):
                cable = draw(st.integers(0, n - 1))
                sequences[cable].append((f"x{x}", depth))
        shuffled = [draw(st.permutations(seq)) for seq in sequences]
        kwargs: dict[str, Any] = {}
        if with_positions:
            coords = st.floats(0.0, 0.3, allow_nan=False).map(lambda v: round(v, 4))
            points = draw(
                st.lists(st.tuples(coords, coords), min_size=2 * n, max_size=2 * n, unique=True)
            )
            kwargs["end_positions"] = [(points[2 * i], points[2 * i + 1]) for i in range(n)]
            kwargs["bounds"] = (-0.05, -0.05, 0.35, 0.35)
        return from_pass_sequences({f"c{i}": seq for i, seq in enumerate(shuffled)}, **kwargs)

    return build()


def geometric_configurations(
    *,
    cables: tuple[int, int] = (1, 3),
    points: tuple[int, int] = (3, 10),
    merge_radius: float = 0.005,
) -> SearchStrategy[Configuration]:
    """Configurations from random 3D polylines, realisable on a table.

    Each cable is a random polyline in a 0.2 m x 0.2 m workspace (heights 0–3 cm); the diagram
    comes from :func:`~knotgraph.from_polylines`. A larger `merge_radius` produces stacked
    crossings more often. Examples whose geometry is degenerate are rejected.

    Parameters
    ----------
    cables : (min, max)
        How many cables.
    points : (min, max)
        Vertices per cable polyline.
    merge_radius : float
        Passed to :func:`~knotgraph.from_polylines`.

    Returns
    -------
    SearchStrategy[Configuration]
    """

    @st.composite
    def build(draw: DrawFn) -> Configuration:
        from knotgraph._polylines import from_polylines

        n = draw(st.integers(*cables))
        xy = st.floats(0.0, 0.2, allow_nan=False, allow_infinity=False)
        z = st.floats(0.0, 0.03, allow_nan=False, allow_infinity=False)
        lines = []
        for _ in range(n):
            count = draw(st.integers(*points))
            lines.append(draw(st.lists(st.tuples(xy, xy, z), min_size=count, max_size=count)))
        try:
            return from_polylines(
                lines, merge_radius=merge_radius, bounds=(-0.05, -0.05, 0.25, 0.25)
            )
        except GeometryError:
            assume(False)
            raise  # unreachable: assume(False) rejects the example

    return build()


def configurations(
    *,
    cables: tuple[int, int] = (1, 3),
    crossings: tuple[int, int] = (0, 8),
    max_stack: int = 3,
    geometry: bool | None = None,
) -> SearchStrategy[Configuration]:
    """Valid configurations of either family.

    Parameters
    ----------
    cables : (min, max)
        How many cables.
    crossings : (min, max)
        How many crossings, for pass-sequence examples (geometric ones get what they get).
    max_stack : int
        The largest stack for pass-sequence examples.
    geometry : bool or None
        ``True``: only geometric examples; ``False``: only pass-sequence ones; ``None``: both.

    Returns
    -------
    SearchStrategy[Configuration]
    """
    combinatorial = pass_sequence_configurations(
        cables=cables, crossings=crossings, max_stack=max_stack
    )
    geometric = geometric_configurations(cables=cables)
    if geometry is True:
        return geometric
    if geometry is False:
        return combinatorial
    return st.one_of(combinatorial, geometric)
