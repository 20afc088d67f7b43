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

import math
from typing import Any

from knotgraph.exceptions import GeometryError, InvalidArgumentError, MissingDependencyError

try:
    from hypothesis import assume
    from hypothesis import strategies as st
    from hypothesis.strategies import DrawFn, SearchStrategy
except ImportError as _err:  # pragma: no cover - exercised in a subprocess (tests)
    if (_err.name or "").partition(".")[0] != "hypothesis":
        raise
    raise MissingDependencyError("knotgraph.strategies", "testing", "hypothesis") from _err

from knotgraph._builders import from_pass_sequences
from knotgraph._hypothesis_plugin import register as _register
from knotgraph._model import Configuration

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

    Raises
    ------
    InvalidArgumentError
        If `max_stack` is below 2.
    """
    if max_stack < 2:
        raise InvalidArgumentError(f"max_stack must be at least 2, got {max_stack}")

    @st.composite
    def build(draw: DrawFn) -> Configuration:
        # Each pass is dealt a cable and a sort key as it is drawn, and the cable count follows
        # the highest cable dealt to (plus some without passes). The draws' shape does not
        # depend on their values, so shrinking a pass's cable to 0 shrinks the cable count and
        # a key to 0 the shuffle, without upsetting later draws; nothing is filtered.
        m = draw(st.integers(*crossings))
        dealt: list[tuple[int, int, str, int]] = []
        for x in range(m):
            k = draw(st.integers(2, max_stack))
            for depth in range(k):
                cable = draw(st.integers(0, cables[1] - 1))
                key = draw(st.integers(0, 255))
                dealt.append((cable, key, f"x{x}", depth))
        used = max((d[0] for d in dealt), default=-1) + 1
        n = max(cables[0], used)
        n += draw(st.integers(0, cables[1] - n))
        shuffled: list[list[tuple[str, int]]] = [[] for _ in range(n)]
        for cable, _, crossing, depth in sorted(dealt, key=lambda d: (d[0], d[1])):
            shuffled[cable].append((crossing, depth))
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

    Each cable is a random walk on the table: it starts at a point of a millimetre grid in a
    0.2 m x 0.2 m square and takes steps of 5 mm to 15 cm in whole degrees; its vertex heights
    are 0-3 cm in whole millimetres, plus 0.1 mm per vertex drawn before it, so that no two
    vertices share a height. The
    diagram comes from :func:`~knotgraph.from_polylines`, with the walks' bounding box grown by
    5 cm as workspace bounds. A larger `merge_radius` produces stacked crossings more often.

    Values are built to be valid rather than filtered: steps are never shorter than 5 mm and
    heights never tie at a vertex, so only coincidences (a vertex exactly on another segment,
    equal interpolated heights) are rejected, rarely (``docs/testing.rst`` gives the rate).
    Shrinking moves towards one cable, few points, short steps due east and cable 0 lowest.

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
        walks: list[list[tuple[float, float]]] = []
        for _ in range(n):
            count = draw(st.integers(*points))
            x = draw(st.integers(0, 200)) / 1000
            y = draw(st.integers(0, 200)) / 1000
            walk = [(x, y)]
            for _ in range(count - 1):
                angle = math.radians(draw(st.integers(0, 359)))
                length = draw(st.integers(5, 150)) / 1000
                x, y = x + length * math.cos(angle), y + length * math.sin(angle)
                walk.append((x, y))
            walks.append(walk)
        # Heights in whole millimetres plus a tenth of a millimetre per vertex drawn before,
        # so that no two vertices share a height, whatever the millimetres shrink to.
        index = iter(range(sum(len(w) for w in walks)))
        lines = [
            [(px, py, draw(st.integers(0, 30)) / 1000 + next(index) * 1e-4) for px, py in w]
            for w in walks
        ]
        xs = [p[0] for w in walks for p in w]
        ys = [p[1] for w in walks for p in w]
        bounds = (min(xs) - 0.05, min(ys) - 0.05, max(xs) + 0.05, max(ys) + 0.05)
        try:
            return from_polylines(lines, merge_radius=merge_radius, bounds=bounds)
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


# Registered here too, so that st.from_type(Configuration) works without the entry point
# (HYPOTHESIS_NO_PLUGINS, or a source checkout that is not installed).
_register()
