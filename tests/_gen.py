"""Local hypothesis strategies for valid configurations (pass sequences, planar map, geometry).

A small stand-in used by the core-model tests; the public strategies live in
``knotgraph.strategies``.
"""

from __future__ import annotations

import itertools
import random
from typing import Any

from hypothesis import assume
from hypothesis import strategies as st

from knotgraph import Cable, Configuration, Geometry, HalfEdge, Pass, from_pass_sequences
from knotgraph.exceptions import NotPlanarError

__all__ = ["as_document", "configurations", "relabel"]


def _planar_rotations(
    seqs: dict[str, list[tuple[str, int]]], sizes: list[int], rng: random.Random, tries: int = 200
) -> dict[str, list[tuple[int, int]]] | None:
    """Random rotations (a pass's two half-edges opposite) that draw on the sphere, or None.

    Rotations drawn independently per crossing are often not planar as a whole (the model's
    rule "planar-map-on-sphere"), so draw whole systems until one is.
    """
    for _ in range(tries):
        planar_map = {}
        for i, k in enumerate(sizes):
            depths = rng.sample(range(k), k)
            sides = [rng.randint(0, 1) for _ in range(k)]
            rotation = [(d, s) for d, s in zip(depths, sides, strict=True)]
            rotation += [(d, 1 - s) for d, s in zip(depths, sides, strict=True)]
            shift = rng.randrange(2 * k)
            planar_map[f"c{i}"] = rotation[shift:] + rotation[:shift]
        try:
            from_pass_sequences(seqs, planar_map=planar_map)
        except NotPlanarError:
            continue
        return planar_map
    return None


_coord = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)
_point = st.tuples(_coord, _coord)


@st.composite
def configurations(
    draw: st.DrawFn,
    *,
    max_cables: int = 4,
    max_crossings: int = 6,
    max_k: int = 4,
    planar: bool | None = None,
    geometry: bool | None = False,
) -> Configuration:
    """Draw a valid configuration; `planar` / `geometry` ``None`` means "maybe"."""
    n = draw(st.integers(1, max_cables))
    m = draw(st.integers(0, max_crossings))
    sizes = [draw(st.sampled_from([2, 2, 2, *range(3, max_k + 1)])) for _ in range(m)]
    slots = [(f"c{i}", d) for i, k in enumerate(sizes) for d in range(k)]
    order = draw(st.permutations(slots))
    cuts = sorted(draw(st.lists(st.integers(0, len(order)), min_size=n - 1, max_size=n - 1)))
    bounds = [0, *cuts, len(order)]
    names = draw(
        st.lists(st.text("abcdefgh", min_size=1, max_size=3), min_size=n, max_size=n, unique=True)
    )
    seqs = {names[j]: list(order[bounds[j] : bounds[j + 1]]) for j in range(n)}
    planar_map = None
    if planar or (planar is None and draw(st.booleans())):
        planar_map = _planar_rotations(seqs, sizes, random.Random(draw(st.integers(0, 2**32))))
        assume(planar_map is not None or not planar)
    config = from_pass_sequences(seqs, planar_map=planar_map)
    if geometry or (geometry is None and draw(st.booleans())):
        ends = tuple((draw(_point), draw(_point)) for _ in range(n))
        crossings = {f"c{i}": draw(_point) for i in range(m) if draw(st.booleans())}
        edges = None
        if draw(st.booleans()):
            per_cable = []
            for (end0, end1), cable in zip(ends, config.cables, strict=True):
                vertices = [end0, *(crossings.get(p.crossing) for p in cable.passes), end1]
                lines = []
                for a, b in itertools.pairwise(vertices):
                    if draw(st.booleans()):
                        lines.append(None)
                        continue
                    start = a if a is not None else draw(_point)
                    stop = b if b is not None else draw(_point)
                    middle = draw(st.lists(_point, max_size=3))
                    lines.append((start, *middle, stop))
                per_cable.append(tuple(lines))
            edges = tuple(per_cable)
        bounds_box = (-2.0, -2.0, 2.0, 2.0) if draw(st.booleans()) else None
        config = Configuration(
            cables=config.cables,
            planar_map=config.planar_map,
            geometry=Geometry(ends=ends, crossings=crossings, edges=edges, bounds=bounds_box),
        )
    return config


def relabel(config: Configuration, seed: int) -> Configuration:
    """Rename cables and crossings, permute the cables and shift every rotation at random."""
    rng = random.Random(seed)
    order = list(range(len(config.cables)))
    rng.shuffle(order)
    cable_names = {c.name: f"K{rng.randrange(10**6)}_{i}" for i, c in enumerate(config.cables)}
    crossing_names = {
        c: f"X{rng.randrange(10**6)}_{i}" for i, c in enumerate(config.crossing_names)
    }
    cables = tuple(
        Cable(
            name=cable_names[config.cables[p].name],
            passes=tuple(Pass(crossing_names[c], d) for c, d in config.cables[p].passes),
        )
        for p in order
    )
    planar_map: dict[str, tuple[HalfEdge, ...]] | None = None
    if config.planar_map is not None:
        planar_map = {}
        items = list(config.planar_map.items())
        rng.shuffle(items)
        for old, rotation in items:
            shift = rng.randrange(len(rotation))
            planar_map[crossing_names[old]] = rotation[shift:] + rotation[:shift]
    geometry = None
    if config.geometry is not None:
        g = config.geometry
        geometry = Geometry(
            ends=tuple(g.ends[p] for p in order),
            crossings={crossing_names[c]: xy for c, xy in g.crossings.items()},
            edges=tuple(g.edges[p] for p in order) if g.edges is not None else None,
            bounds=g.bounds,
        )
    return Configuration(cables=cables, planar_map=planar_map, geometry=geometry)


def as_document(config: Configuration) -> dict[str, Any]:
    """The JSON-compatible dict of a configuration (the exchange format, parsed)."""
    return config.model_dump(mode="json")
