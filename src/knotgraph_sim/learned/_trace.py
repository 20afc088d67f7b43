"""Cables from pixels: find the cable's links, and chain them from tip to tip.

No colour is used: a cable pixel is one that stands out from the stage (any cable colour, so
white-white scenes trace as red-white ones do). A cable's silhouette does not separate strands
that touch (in a dense knot most do), so the tracer does not skeletonise it. It looks for the
cable's *links* instead: each rendered link is a rounded bead with one brightest point, so the
local maxima of the smoothed grey image inside the cable pixels are the links (offset from the
axis by the same vector for every link of one image: one light). A chain starts at a link with
neighbours on one side only (a tip) and steps to the next link ahead, keeping its direction
within a cone; where nothing lies ahead, it jumps a gap straight on over cable pixels (the
strand passes under another one there). Every link joins one chain. The chains cross where
strands cross, so :func:`knotgraph.from_stacked_polylines` finds the crossings from them.
Needs scikit-image and scipy (the ``sim`` extra), not torch. Every step is polynomial: a
k-d tree over the links, each link visited once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from knotgraph import Bounds
from knotgraph.exceptions import MissingDependencyError
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Camera, Workspace

__all__ = ["TraceSettings", "Traced", "cable_pixels", "find_links", "trace_cables"]

BoolImage = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class TraceSettings:
    """Sizes of the tracer, in pixels of the graph camera (0.3 mm/px: a cable ~17 px wide).

    Attributes
    ----------
    foreground : int
        A pixel is cable where a channel differs from the stage's median by more than this.
    min_area : int
        Foreground components smaller than this (px) are noise, not cable.
    smooth : float
        Gaussian sigma of the grey image whose maxima are the links.
    min_distance : int
        Two link maxima are at least this far apart.
    step : tuple of float
        A chain's next link lies this far (in link spacings, measured per image as the median
        nearest-neighbour distance) from its last.
    cone : float
        ... and within this angle (degrees) of its direction.
    gap : tuple of float
        Where no link is ahead, a link this far (spacings) ...
    gap_cone : float
        ... within this angle (degrees) may follow, if the gap is cable all along.
    min_links : int
        Chains of fewer links are dropped (stray maxima).
    axis_cone : float
        Where each link's axis is known (the learned detector gives it), a neighbour joins
        only within this angle (degrees) of the axis, with its own axis as near.
    """

    foreground: int = 40
    min_area: int = 300
    smooth: float = 2.5
    min_distance: int = 6
    step: tuple[float, float] = (0.55, 1.6)
    cone: float = 45.0
    gap: tuple[float, float] = (1.6, 3.8)
    gap_cone: float = 22.0
    min_links: int = 3
    axis_cone: float = 35.0


@dataclass
class Traced:
    """What :func:`trace_cables` found, in pixels.

    Attributes
    ----------
    paths : list of numpy.ndarray
        One (N, 2) array of (u, v) link positions per traced cable, tip to tip.
    gaps : list of list of int
        Per path, the indices ``i`` where the step from link i to i + 1 jumped a gap.
    links : numpy.ndarray
        (K, 2) every link found.
    spacing : float
        The link spacing measured (px).
    mask : numpy.ndarray
        The cable pixels.
    unchained : int
        Links left out of every kept chain.
    """

    paths: list[FloatArray]
    gaps: list[list[int]]
    links: FloatArray
    spacing: float
    mask: BoolImage
    unchained: int

    def __repr__(self) -> str:
        return (
            f"Traced({len(self.paths)} paths, {len(self.links)} links, "
            f"spacing {self.spacing:.1f} px, {self.unchained} unchained)"
        )


def _box(camera: Camera, b: Bounds) -> tuple[slice, slice]:
    u0, v0 = camera.workspace_to_pixel(b.xmin, b.ymax)
    u1, v1 = camera.workspace_to_pixel(b.xmax, b.ymin)
    return slice(max(int(v0), 0), int(v1) + 1), slice(max(int(u0), 0), int(u1) + 1)


def cable_pixels(
    image: npt.NDArray[np.uint8], camera: Camera, settings: TraceSettings | None = None
) -> BoolImage:
    """Pixels that stand out from the stage: bool (H, W).

    The stage inside the workspace bounds and the darker border around it each have their own
    median colour; a pixel is cable where a channel differs from its region's median by more
    than ``settings.foreground``. Specks under ``settings.min_area`` pixels are dropped.
    """
    st = settings or TraceSettings()
    img = np.asarray(image, dtype=np.int16)
    inside = np.zeros(img.shape[:2], dtype=bool)
    inside[_box(camera, Workspace().bounds)] = True
    far = np.zeros_like(inside)
    for region in (inside, ~inside):
        if not region.any():
            continue
        median = np.median(img[::3, ::3][region[::3, ::3]], axis=0)
        far |= region & (np.abs(img - median[None, None, :]).max(axis=2) > st.foreground)
    far = ndimage.binary_opening(far, structure=np.ones((3, 3), dtype=bool))
    labels, count = ndimage.label(far, structure=np.ones((3, 3), dtype=int))
    if count:
        sizes = np.bincount(labels.ravel())
        keep = sizes >= st.min_area
        keep[0] = False
        far = keep[labels]
    return np.asarray(far, dtype=bool)


def find_links(
    image: npt.NDArray[np.uint8], mask: BoolImage, settings: TraceSettings = TraceSettings()
) -> FloatArray:
    """The links: local maxima of the smoothed grey image inside `mask`, (K, 2) as (u, v).

    Ordered by (v, u), so the result does not depend on how ties are broken.
    """
    try:
        from skimage.feature import peak_local_max
    except ImportError as exc:  # pragma: no cover - the sim extra brings it
        raise MissingDependencyError(
            "graph perception (knotgraph_sim.learned)", "sim", "scikit-image"
        ) from exc
    # The brightest channel: a red and a white link both peak where they face the light.
    grey = ndimage.gaussian_filter(np.asarray(image, dtype=np.float64).max(axis=2), settings.smooth)
    peaks = peak_local_max(  # type: ignore[no-untyped-call]
        grey, min_distance=settings.min_distance, labels=mask.astype(np.int32), exclude_border=False
    )
    peaks = peaks[np.lexsort((peaks[:, 1], peaks[:, 0]))]
    return np.asarray(peaks[:, ::-1], dtype=float)


def _unit(v: FloatArray) -> FloatArray:
    n = float(np.hypot(*v))
    return np.asarray(v / n if n > 0 else np.array([1.0, 0.0]))


def _angle(a: FloatArray, b: FloatArray) -> float:
    """Degrees between two directions (0-180)."""
    c = float(_unit(a) @ _unit(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


class _Linker:
    """Links to chains: each link names the neighbours it lies between, agreement makes a joint.

    A link proposes the two neighbours that make the straightest line through it (at about one
    spacing, bending by at most the cone), or, with no such pair, its nearest neighbour (it is
    a tip). Two links are joined where each proposed the other, so no link has more than two
    joints and the result does not depend on the order links are visited. Chain ends that
    face each other across a gap over cable pixels are then joined, best first (a strand
    passing under another, or a link a crossing hid).
    """

    def __init__(
        self,
        links: FloatArray,
        axes: FloatArray | None,
        mask: BoolImage,
        settings: TraceSettings,
    ) -> None:
        from scipy.spatial import cKDTree

        self.links = links
        self.axes = None if axes is None else np.stack([np.cos(axes), np.sin(axes)], axis=1)
        self.mask = mask
        self.st = settings
        self.tree = cKDTree(links)
        d, _ = self.tree.query(links, k=2)
        self.spacing = float(np.median(d[:, 1]))

    def neighbours(self, i: int, lo: float, hi: float) -> list[int]:
        s = self.spacing
        near = self.tree.query_ball_point(self.links[i], hi * s)
        return sorted(
            j for j in near if j != i and np.hypot(*(self.links[j] - self.links[i])) >= lo * s
        )

    def _along(self, i: int, j: int) -> bool:
        """Whether j lies along i's axis and runs the same way (always, without axes)."""
        if self.axes is None:
            return True
        lim = self.st.axis_cone
        off = _angle(self.links[j] - self.links[i], self.axes[i])
        turn = _angle(self.axes[j], self.axes[i])
        return min(off, 180.0 - off) <= lim and min(turn, 180.0 - turn) <= lim

    def proposal(self, i: int) -> tuple[int, ...]:
        near = [j for j in self.neighbours(i, *self.st.step) if self._along(i, j)]
        if not near:
            return ()
        s, p = self.spacing, self.links

        def off(j: int) -> float:
            return abs(float(np.hypot(*(p[j] - p[i]))) / s - 1.0)

        best: tuple[float, tuple[int, ...]] = (math.inf, ())
        for x, j in enumerate(near):
            for k in near[x + 1 :]:
                bend = 180.0 - _angle(p[j] - p[i], p[k] - p[i])
                if bend > self.st.cone:
                    continue
                cost = bend / self.st.cone + off(j) + off(k)
                if cost < best[0]:
                    best = (cost, (j, k))
        if best[1]:
            return best[1]
        return (min(near, key=lambda j: (off(j), j)),)

    def chains(self) -> list[list[int]]:
        props = [set(self.proposal(i)) for i in range(len(self.links))]
        joints: list[list[int]] = [[] for _ in self.links]
        for i, prop in enumerate(props):
            for j in prop:
                if j > i and i in props[j]:
                    joints[i].append(j)
                    joints[j].append(i)
        seen = np.zeros(len(self.links), dtype=bool)
        out = []
        starts = [i for i in range(len(self.links)) if len(joints[i]) == 1]
        starts += [i for i in range(len(self.links)) if len(joints[i]) == 2]  # closed rings
        for i in starts:
            if seen[i]:
                continue
            chain, prev = [i], -1
            seen[i] = True
            while True:
                nxt = [j for j in joints[chain[-1]] if j != prev and not seen[j]]
                if not nxt:
                    break
                prev = chain[-1]
                chain.append(nxt[0])
                seen[nxt[0]] = True
            out.append(chain)
        return out

    def _on_cable(self, a: FloatArray, b: FloatArray) -> bool:
        n = max(int(np.hypot(*(b - a)) / 2.0), 2)
        pts = a[None, :] + np.linspace(0.0, 1.0, n)[:, None] * (b - a)[None, :]
        u = np.clip(np.round(pts[:, 0]).astype(int), 0, self.mask.shape[1] - 1)
        v = np.clip(np.round(pts[:, 1]).astype(int), 0, self.mask.shape[0] - 1)
        return bool(self.mask[v, u].all())

    def _end(self, chain: list[int], which: int) -> tuple[FloatArray, FloatArray]:
        """A chain end's position and outward direction (over up to three links)."""
        pts = self.links[chain] if which == 1 else self.links[chain[::-1]]
        back = pts[max(len(pts) - 3, 0)]
        return pts[-1], _unit(pts[-1] - back)

    def bridge(self, chains: list[list[int]]) -> tuple[list[list[int]], list[set[int]]]:
        """Join chain ends across gaps, best first; the chains and, per chain, its gap steps
        (as the index of the link before each gap).

        Every candidate pair of ends is scored once (a k-d tree finds the ends within the
        gap's reach), then accepted best first where both ends are still free and they
        belong to different chains: O(E log E) in the candidate pairs.
        """
        from scipy.spatial import cKDTree

        lo, hi = self.st.step[0], self.st.gap[1]
        chains = [c for c in chains if len(c) >= 2]
        ends = [(c, w, *self._end(chains[c], w)) for c in range(len(chains)) for w in (0, 1)]
        if len(ends) < 2:
            return chains, [set() for _ in chains]
        tree = cKDTree(np.array([e[2] for e in ends]))
        candidates = []
        for x, y in sorted(tree.query_pairs(hi * self.spacing)):
            ca, _, pa, da = ends[x]
            cb, _, pb, db = ends[y]
            if ca == cb:
                continue
            gap = pb - pa
            dist = float(np.hypot(*gap)) / self.spacing
            if dist < lo:
                continue
            turn = _angle(da, gap) + _angle(gap, -db)
            if turn > 2 * self.st.gap_cone or not self._on_cable(pa, pb):
                continue
            candidates.append((turn / (2 * self.st.gap_cone) + dist / hi, x, y))
        parent = list(range(len(chains)))

        def root(c: int) -> int:
            while parent[c] != c:
                parent[c] = parent[parent[c]]
                c = parent[c]
            return c

        partner: dict[int, int] = {}
        for _, x, y in sorted(candidates):
            if x in partner or y in partner or root(ends[x][0]) == root(ends[y][0]):
                continue
            partner[x], partner[y] = y, x
            parent[root(ends[x][0])] = root(ends[y][0])
        # Walk each joined run of chains from a free end.
        out: list[list[int]] = []
        done = set()
        for start in range(len(ends)):
            if start in partner or ends[start][0] in done:
                continue
            run: list[int] = []
            e = start
            while True:
                c, w = ends[e][0], ends[e][1]
                done.add(c)
                run += chains[c] if w == 0 else chains[c][::-1]
                other = 2 * c + (1 - w)  # the chain's far end
                if other not in partner:
                    break
                e = partner[other]
            out.append(run)
        gaps = []
        for run in out:
            steps = np.hypot(*(np.diff(self.links[run], axis=0).T))
            gaps.append({int(k) for k in np.nonzero(steps > self.st.step[1] * self.spacing)[0]})
        return out, gaps


def chain_links(
    links: FloatArray,
    axes: FloatArray | None,
    mask: BoolImage,
    settings: TraceSettings = TraceSettings(),
) -> Traced:
    """Chain detected links (pixels (K, 2), axis angles or ``None``) into cables, tip to tip."""
    if len(links) < 2:
        return Traced([], [], links, 0.0, mask, len(links))
    linker = _Linker(links, axes, mask, settings)
    chains, gaps = linker.bridge(linker.chains())
    kept = [(c, g) for c, g in zip(chains, gaps, strict=True) if len(c) >= settings.min_links]
    kept.sort(key=lambda cg: (-len(cg[0]), cg[0][0]))
    chained = sum(len(c) for c, _ in kept)
    return Traced(
        paths=[links[c] for c, _ in kept],
        gaps=[sorted(g) for _, g in kept],
        links=links,
        spacing=linker.spacing,
        mask=mask,
        unchained=len(links) - chained,
    )


def trace_cables(
    image: npt.NDArray[np.uint8], camera: Camera, settings: TraceSettings = TraceSettings()
) -> Traced:
    """Trace every visible cable from tip to tip, in pixels.

    Parameters
    ----------
    image : numpy.ndarray
        uint8 (H, W, 3), taken with `camera`.
    camera : Camera
        The camera (for the workspace bounds' stage region).
    settings : TraceSettings
        The tracer's sizes.

    Returns
    -------
    Traced
        The paths (link positions, tip to tip), where each jumped a gap, and the links.
    """
    mask = cable_pixels(image, camera, settings)
    return chain_links(find_links(image, mask, settings), None, mask, settings)
