"""Cables from pixels: chain the detected cable links from tip to tip.

A cable's silhouette does not separate strands that touch (in a dense knot most do), so the
tracer does not skeletonise it. It works on the cable's *links* instead, as the learned link
detector (:mod:`._linknet`) finds them: each with its position and its axis's direction. A
chain starts at a tip (a link with neighbours along its axis on one side only) and steps to
the next link ahead: about one link spacing away, along the two links' mean axis, with an axis
like its own. Where nothing lies ahead it jumps a gap straight on over cable pixels (the
strand passes under another one there, or a link went undetected). Each link joins one chain;
chain ends that face each other across a gap are then joined, best first. Last, a chain end
that is no cable tip (cable goes on just ahead of it: the trace broke where strands touch or
pass under others) is joined to another such end it faces, up to :attr:`TraceSettings.join`
spacings away over cable pixels, best first (:func:`join_open_ends`). The chains cross
where strands cross, so :func:`knotgraph.from_stacked_polylines` finds the crossings from
them. Cable pixels (:func:`cable_pixels`) use no colour: anything that stands out from the
stage. Needs scipy (the ``sim`` extra), not torch. Every step is polynomial: a k-d tree over
the links, each link joined once, candidate bridges sorted once.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Camera, Workspace
from knotgraph_sim.learned._ood import _box, _foreground

__all__ = ["TraceSettings", "Traced", "cable_pixels", "chain_links"]

BoolImage = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class TraceSettings:
    """Sizes and angles of the tracer (pixels of the graph camera: a cable ~17 px wide).

    Attributes
    ----------
    foreground : int
        A pixel is cable where a channel differs from the stage's median by more than this.
    min_area : int
        Foreground components smaller than this (px) are noise, not cable.
    step : tuple of float
        A chain's next link lies this far (in link spacings, measured per image as the median
        nearest-neighbour distance) from its last ...
    cone : float
        ... within this angle (degrees) of the two links' mean axis ...
    axis_turn : float
        ... with an axis turned by at most this (degrees) from the last link's.
    gap : tuple of float
        Where no link is ahead, a link this far (spacings) ...
    gap_cone : float
        ... within this angle (degrees) of the chain's direction, its axis as near, may
        follow, if the gap is cable all along.
    min_links : int
        Chains of fewer links are dropped (stray detections).
    join : float
        A chain end that is not a cable tip (cable goes on ahead of it) may be joined to
        another such end up to this far (spacings) ...
    join_cone : float
        ... where each end faces the other within this angle (degrees), over cable pixels.
        0 turns the pass off.
    """

    foreground: int = 40
    min_area: int = 300
    step: tuple[float, float] = (0.5, 1.7)
    cone: float = 45.0
    axis_turn: float = 90.0
    gap: tuple[float, float] = (1.4, 4.5)
    gap_cone: float = 30.0
    min_links: int = 3
    join: float = 6.0
    join_cone: float = 60.0


@dataclass
class Traced:
    """What :func:`chain_links` found, in pixels.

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
    # The out-of-distribution check's foreground rule, per region (the same pixels count).
    far = _foreground(img, inside, st.foreground)[1] | _foreground(img, ~inside, st.foreground)[1]
    far = ndimage.binary_opening(far, structure=np.ones((3, 3), dtype=bool))
    labels, count = ndimage.label(far, structure=np.ones((3, 3), dtype=int))
    if count:
        sizes = np.bincount(labels.ravel())
        keep = sizes >= st.min_area
        keep[0] = False
        far = keep[labels]
    return np.asarray(far, dtype=bool)


def _unit(v: FloatArray) -> FloatArray:
    n = float(np.hypot(*v))
    return np.asarray(v / n if n > 0 else np.array([1.0, 0.0]))


def _angle(a: FloatArray, b: FloatArray) -> float:
    """Degrees between two directions (0-180)."""
    c = float(_unit(a) @ _unit(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def _aligned(axis: FloatArray, direction: FloatArray) -> FloatArray:
    """`axis` (a line's unit vector) given the sense of `direction`."""
    return axis if float(axis @ direction) >= 0 else -axis


class _Linker:
    """Joins links along their axes (see the module docstring)."""

    def __init__(
        self, links: FloatArray, axes: FloatArray, mask: BoolImage, settings: TraceSettings
    ) -> None:
        from scipy.spatial import cKDTree

        self.links = links
        self.axes = np.stack([np.cos(axes), np.sin(axes)], axis=1)
        self.mask = mask
        self.st = settings
        self.tree = cKDTree(links)
        d, _ = self.tree.query(links, k=2)
        self.spacing = float(np.median(d[:, 1]))

    def _on_cable(self, a: FloatArray, b: FloatArray) -> bool:
        n = max(int(np.hypot(*(b - a)) / 2.0), 2)
        pts = a[None, :] + np.linspace(0.0, 1.0, n)[:, None] * (b - a)[None, :]
        u = np.clip(np.round(pts[:, 0]).astype(int), 0, self.mask.shape[1] - 1)
        v = np.clip(np.round(pts[:, 1]).astype(int), 0, self.mask.shape[0] - 1)
        return bool(self.mask[v, u].all())

    def _score(self, i: int, j: int, gap: bool) -> float | None:
        """How well link j continues link i (lower is better), or None if it cannot."""
        st = self.st
        delta = self.links[j] - self.links[i]
        dist = float(np.hypot(*delta)) / self.spacing
        lo, hi = st.gap if gap else st.step
        if not lo <= dist <= hi:
            return None
        ai = _aligned(self.axes[i], delta)
        aj = _aligned(self.axes[j], delta)
        turn = _angle(ai, aj)
        if gap:
            off = max(_angle(delta, ai), _angle(delta, aj))
            if (
                off > st.gap_cone
                or turn > st.gap_cone
                or not self._on_cable(self.links[i], self.links[j])
            ):
                return None
            return 2.0 + off / st.gap_cone + dist / hi  # after every plain joint
        off = _angle(delta, ai + aj)
        if off > st.cone or turn > st.axis_turn:
            return None
        return off / st.cone + turn / st.axis_turn + abs(dist - 1.0)

    def chains(self) -> tuple[list[list[int]], list[set[int]]]:
        """Join links best first, each side of a link (along its axis, and against it) at
        most once and never into a ring; plain joints (about a spacing) before gap joints.
        The chains, and per chain the steps (index of the link before) that jumped a gap."""
        reach = self.st.gap[1] * self.spacing
        candidates = []
        for i, j in sorted(self.tree.query_pairs(reach)):
            for gap in (False, True):
                score = self._score(i, j, gap)
                if score is not None:
                    candidates.append((score, i, j, gap))
                    break
        parent = list(range(len(self.links)))

        def root(k: int) -> int:
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k

        side: dict[tuple[int, int], int] = {}
        gaps: set[tuple[int, int]] = set()
        for _, i, j, gap in sorted(candidates):
            delta = self.links[j] - self.links[i]
            si = (i, int(float(delta @ self.axes[i]) >= 0))
            sj = (j, int(float(-delta @ self.axes[j]) >= 0))
            if si in side or sj in side or root(i) == root(j):
                continue
            side[si], side[sj] = j, i
            parent[root(i)] = root(j)
            if gap:
                gaps.add((min(i, j), max(i, j)))
        joined: list[list[int]] = [[] for _ in self.links]
        for (i, _), j in side.items():
            joined[i].append(j)
        out, steps = [], []
        seen = np.zeros(len(self.links), dtype=bool)
        for start in range(len(self.links)):
            if seen[start] or len(joined[start]) > 1:
                continue
            chain = [start]
            seen[start] = True
            while True:
                nxt = [k for k in joined[chain[-1]] if not seen[k]]
                if not nxt:
                    break
                chain.append(nxt[0])
                seen[nxt[0]] = True
            out.append(chain)
            steps.append(
                {
                    k
                    for k, (x, y) in enumerate(itertools.pairwise(chain))
                    if (min(x, y), max(x, y)) in gaps
                }
            )
        return out, steps


def _end(linker: _Linker, chain: list[int], last: bool) -> tuple[int, FloatArray]:
    """A chain end's link and the direction out of the chain there (for a lone link: along
    its axis, either sense; the caller tries both)."""
    k = chain[-1] if last else chain[0]
    if len(chain) == 1:
        return k, linker.axes[k] if last else -linker.axes[k]
    inner = chain[-2] if last else chain[1]
    return k, _aligned(linker.axes[k], linker.links[k] - linker.links[inner])


def _is_tip(linker: _Linker, k: int, out: FloatArray) -> bool:
    """Whether the cable ends just past link k in direction `out` (no cable pixels about a
    spacing ahead): a real cable tip, not a break in the trace."""
    mask = linker.mask
    ahead = linker.links[k] + out * linker.spacing
    u, v = round(float(ahead[0])), round(float(ahead[1]))
    r = max(1, round(0.3 * linker.spacing))
    disc = mask[max(v - r, 0) : v + r + 1, max(u - r, 0) : u + r + 1]
    return disc.size == 0 or float(disc.mean()) < 0.3


def join_open_ends(linker: _Linker, chains: list[list[int]], gaps: list[set[int]]) -> None:
    """Join chain ends that are not cable tips, best first, each end once, never into a ring
    (in place; a joint is recorded as a gap step)."""
    st = linker.st
    if st.join_cone <= 0 or len(chains) < 2:
        return
    ends = []  # (chain, last, link, outward)
    for c, chain in enumerate(chains):
        for last in (False, True):
            k, out = _end(linker, chain, last)
            if not _is_tip(linker, k, out):
                ends.append((c, last, k, out))
    candidates = []
    reach = st.join * linker.spacing
    for a, b in itertools.combinations(range(len(ends)), 2):
        (ca, _, ka, oa), (cb, _, kb, ob) = ends[a], ends[b]
        delta = linker.links[kb] - linker.links[ka]
        dist = float(np.hypot(*delta))
        if ca == cb or dist > reach or dist == 0:
            continue
        off = max(_angle(oa, delta), _angle(ob, -delta))
        if off <= st.join_cone and linker._on_cable(linker.links[ka], linker.links[kb]):
            candidates.append((dist / reach + off / st.join_cone, a, b))
    parent = list(range(len(chains)))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    used: set[tuple[int, bool]] = set()
    pairs = []
    for _, a, b in sorted(candidates):
        (ca, la, _, _), (cb, lb, _, _) = ends[a], ends[b]
        if (ca, la) in used or (cb, lb) in used or root(ca) == root(cb):
            continue
        used.update({(ca, la), (cb, lb)})
        parent[root(ca)] = root(cb)
        pairs.append(((ca, la), (cb, lb)))
    _merge(chains, gaps, pairs)


def _merge(
    chains: list[list[int]],
    gaps: list[set[int]],
    pairs: list[tuple[tuple[int, bool], tuple[int, bool]]],
) -> None:
    """Concatenate the chains `pairs` joins (end to end), in place; the joint is a gap step."""
    link = {}
    for (ca, la), (cb, lb) in pairs:
        link[ca, la] = (cb, lb)
        link[cb, lb] = (ca, la)
    seen: set[int] = set()
    merged, merged_gaps = [], []
    for start in range(len(chains)):
        if start in seen or ((start, False) in link and (start, True) in link):
            continue
        # Walk from the chain's free end (its start unless only its start is joined).
        last = (start, False) in link
        path: list[int] = []
        steps: set[int] = set()
        c, forward = start, not last
        while True:
            seen.add(c)
            piece = chains[c] if forward else chains[c][::-1]
            off = len(path)
            inner = gaps[c] if forward else {len(chains[c]) - 2 - g for g in gaps[c]}
            steps.update(off + g for g in inner)
            if path:
                steps.add(off - 1)
            path.extend(piece)
            nxt = link.get((c, forward))  # the end the walk leaves by
            if nxt is None:
                break
            c, forward = nxt[0], not nxt[1]  # enter the next chain at the joined end
        merged.append(path)
        merged_gaps.append(steps)
    chains[:] = merged
    gaps[:] = merged_gaps


def chain_links(
    links: FloatArray,
    axes: FloatArray,
    mask: BoolImage,
    settings: TraceSettings | None = None,
) -> Traced:
    """Chain detected links into cables, tip to tip.

    Parameters
    ----------
    links : numpy.ndarray
        (K, 2) link centres (u, v) in pixels.
    axes : numpy.ndarray
        (K,) each link's axis direction in the image (radians; as lines, either sense).
    mask : numpy.ndarray
        bool (H, W): cable pixels (:func:`cable_pixels`); gaps are jumped over cable only.
    settings : TraceSettings, optional
        The tracer's sizes and angles.

    Returns
    -------
    Traced
        The paths (link positions, tip to tip), where each jumped a gap, and the links.
    """
    settings = settings or TraceSettings()
    if len(links) < 2:
        return Traced([], [], links, 0.0, mask, len(links))
    linker = _Linker(links, axes, mask, settings)
    chains, gaps = linker.chains()
    join_open_ends(linker, chains, gaps)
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
