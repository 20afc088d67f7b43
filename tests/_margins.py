"""How far each catalogue variant's geometry sits from the thresholds that decide its graph.

A crossing structure that flips with the last bit of a float is a design bug; these margins say
how much room each decision has. All distances in metres. ``from_polylines`` decides, per pair
of pairwise crossings, whether they merge (distance against ``merge_radius``); per two
consecutive crossings along a cable in one cluster, whether the cable runs straight through
(arc length against straight distance plus ``merge_radius``); per merged cluster, whether its
disc is clean (every strand's distance from the centre against the disc's radius). The
catalogue's own layering (``_lay``) joins a cable's passes of one cluster into one run when they
are closer than twice the merge radius along the cable.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from knotgraph.catalog._layout import pairwise_crossings

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Margins:
    """The smallest distance (m) of any decision from its threshold, per kind of decision."""

    merge: float
    straight_run: float
    lay_run: float
    disc: float

    def smallest(self) -> float:
        return min(self.merge, self.straight_run, self.lay_run, self.disc)


class _Sets:
    """Disjoint sets of ``0 .. n-1`` (union-find with path halving)."""

    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def root(self, v: int) -> int:
        while self.parent[v] != v:
            self.parent[v] = self.parent[self.parent[v]]
            v = self.parent[v]
        return v

    def join(self, a: int, b: int) -> bool:
        """Join the sets of `a` and `b`; whether they were apart."""
        ra, rb = self.root(a), self.root(b)
        self.parent[ra] = rb
        return ra != rb


def _components(n: int, edges: Sequence[tuple[int, int]]) -> list[int]:
    sets = _Sets(n)
    for a, b in edges:
        sets.join(a, b)
    return [sets.root(v) for v in range(n)]


def _merge_margin(distance: FloatArray, merge_radius: float) -> float:
    """How far `merge_radius` is from every distance at which the clusters change: single
    linkage changes exactly at the edge lengths of a minimum spanning tree (Kruskal)."""
    sets = _Sets(len(distance))
    best = np.inf
    for a, b in sorted(itertools.combinations(range(len(distance)), 2), key=lambda e: distance[e]):
        if sets.join(a, b):
            best = min(best, abs(float(distance[a, b]) - merge_radius))
    return float(best)


def _extrema_gap(line: FloatArray, centre: FloatArray, radius: float) -> float:
    """Smallest |d - radius| over the local extrema of the distance from `centre` along `line`
    (where the number of rim crossings can change), endpoints included."""
    xy = line[:, :2]
    d = np.hypot(*(xy - centre).T)
    gaps = [abs(d[0] - radius), abs(d[-1] - radius)]
    inner = (d[1:-1] <= np.minimum(d[:-2], d[2:])) | (d[1:-1] >= np.maximum(d[:-2], d[2:]))
    gaps += list(np.abs(d[1:-1][inner] - radius))
    a, b = xy[:-1], xy[1:]
    ab = b - a
    t = np.einsum("ij,ij->i", centre - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30)
    interior = (t > 0) & (t < 1)
    foot = a[interior] + t[interior, None] * ab[interior]
    gaps += list(np.abs(np.hypot(*(foot - centre).T) - radius))
    return float(min(gaps))


def _runs(
    found: Sequence[tuple[tuple[int, float, float], tuple[int, float, float], FloatArray]],
    label: Sequence[int],
    distance: FloatArray,
    merge_radius: float,
) -> tuple[dict[tuple[int, int], int], list[tuple[float, float]]]:
    """Each incidence's run, as ``from_polylines`` cuts them, and per two consecutive incidences
    of one cable in one cluster the straight-run and lay-run decisions' gaps."""
    incidences = sorted((p[0], p[1], x, side) for x, f in enumerate(found) for side, p in
                        enumerate(f[:2]))  # fmt: skip
    run_of: dict[tuple[int, int], int] = {}
    gaps = []
    run = -1
    previous: tuple[int, float, int, int] | None = None
    for cable, s, x, side in incidences:
        joined = False
        if previous is not None and previous[0] == cable and label[previous[2]] == label[x]:
            gap = s - previous[1] - distance[previous[2], x]
            gaps.append((gap - merge_radius, s - previous[1] - 2 * merge_radius))
            joined = gap <= merge_radius
        run += 0 if joined else 1
        run_of[(x, side)] = run
        previous = (cable, s, x, side)
    return run_of, gaps


def margins(curves: Sequence[FloatArray], merge_radius: float = 0.005) -> Margins:
    """The margins of `curves` (laid centrelines) under `merge_radius`.

    Only decisions that matter count: the merge margin is the distance from `merge_radius` to
    the nearest radius at which the clusters would change (whatever else moves with it); discs
    are those of clusters that are a true stack (every two runs cross there once), the only
    ones ``from_polylines`` tests for cleanness.
    """
    found = pairwise_crossings(curves)
    points = np.array([f[2] for f in found]).reshape(-1, 2)
    n = len(found)
    distance = np.linalg.norm(points[:, None] - points[None], axis=2)
    close = [
        (a, b) for a, b in itertools.combinations(range(n), 2) if distance[a, b] < merge_radius
    ]
    label = _components(n, close)
    merge = _merge_margin(distance, merge_radius)
    run_of, gaps = _runs(found, label, distance, merge_radius)
    straight = min((abs(g[0]) for g in gaps), default=np.inf)
    lay = min((abs(g[1]) for g in gaps), default=np.inf)
    disc = np.inf
    for cluster in set(label):
        members = [x for x in range(n) if label[x] == cluster]
        crossed = [tuple(sorted((run_of[(x, 0)], run_of[(x, 1)]))) for x in members]
        runs = {r for pair in crossed for r in pair}
        if len(members) < 2 or len(set(crossed)) != len(crossed):
            continue
        if len(crossed) != len(runs) * (len(runs) - 1) // 2:
            continue  # not a stack: left unmerged whatever its disc holds
        centre = points[members].mean(axis=0)
        radius = float(np.hypot(*(points[members] - centre).T).max()) + merge_radius
        others = [x for x in range(n) if label[x] != cluster]
        gaps_ = [abs(float(np.hypot(*(points[x] - centre))) - radius) for x in others]
        gaps_ += [_extrema_gap(c, centre, radius) for c in curves]
        disc = min(disc, *gaps_)
    return Margins(float(merge), float(straight), float(lay), float(disc))
