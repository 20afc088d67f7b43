"""Scenes for graph perception: a zoomed overhead image and the true crossings under it.

Graph perception traces cables through their crossings, so it needs more pixels per cable
than the keypoint networks' 640 x 480 view (0.68 mm/px: a 5 mm cable is 7 px wide and a dense
knot's crossings lie 15 px apart). :data:`GRAPH_CAMERA` covers the workspace bounds with a
1 cm margin at 0.3 mm/px (a cable is about 17 px wide). Nothing here needs torch.
"""

from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from knotgraph.exceptions import KnotGraphError
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Camera, Scene

__all__ = [
    "GRAPH_CAMERA",
    "GraphSample",
    "TrueCrossing",
    "load_samples",
    "make_graph_sample",
    "save_samples",
    "true_crossings",
    "visible_links",
]

GRAPH_CAMERA = Camera(width=864, height=576, centre=(0.0, 0.0), view_height=0.1728)
"""The graph camera: 0.3 mm/px over x in [-0.1296, 0.1296], y in [-0.0864, 0.0864] m."""


@dataclass(frozen=True)
class TrueCrossing:
    """One pairwise crossing of the true centrelines, as seen from above.

    Attributes
    ----------
    xy : (float, float)
        Where the two strands' axes cross (workspace metres).
    cables : (str, str)
        The two strands' cables (``cables[0]`` is the upper strand).
    directions : (float, float)
        Each strand's direction there (radians, in the workspace plane), upper strand first.
    arcs : (float, float)
        Each strand's arc length from its cable's end 0 (metres), upper strand first.
    """

    xy: tuple[float, float]
    cables: tuple[str, str]
    directions: tuple[float, float]
    arcs: tuple[float, float]


@dataclass(frozen=True)
class GraphSample:
    """One scene drawn for graph perception: the image and what it shows."""

    index: int
    knot: str
    tier: int
    colours: tuple[str, ...]
    image: npt.NDArray[np.uint8]
    camera: Camera
    centrelines: dict[str, FloatArray]
    """The true centrelines of the cables in play (x, y, z), by cable name."""

    def __repr__(self) -> str:
        return f"GraphSample({self.index}, {self.knot!r}, colours={'-'.join(self.colours)})"

    def visible_links(self) -> tuple[FloatArray, FloatArray]:
        """The links seen from above: pixel centres (K, 2) as (u, v), and their axes' angles
        in the image (radians, as lines); see :func:`visible_links`."""
        return visible_links(self.centrelines, self.camera)

    @property
    def crossings(self) -> list[TrueCrossing]:
        """The true pairwise crossings (see :func:`true_crossings`)."""
        return true_crossings(self.centrelines)


def _arc(line: FloatArray) -> FloatArray:
    steps = np.linalg.norm(np.diff(line[:, :2], axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def true_crossings(lines: dict[str, FloatArray]) -> list[TrueCrossing]:
    """Every pairwise crossing of the centrelines' segments in the plane, the higher one first.

    Segments of one cable that share a point are not crossings. O(S^2) in the number of
    segments S (a few hundred in a scene): every pair is tested at once with numpy.
    """
    names = list(lines)
    segs = []
    for k, name in enumerate(names):
        line = np.asarray(lines[name], dtype=float)
        arc = _arc(line)
        for i in range(len(line) - 1):
            segs.append((k, i, line[i], line[i + 1], arc[i], arc[i + 1]))
    if len(segs) < 2:
        return []
    a = np.array([s[2] for s in segs])
    b = np.array([s[3] for s in segs])
    d = b - a
    cable = np.array([s[0] for s in segs])
    index = np.array([s[1] for s in segs])
    # Solve a_i + t d_i = a_j + u d_j in the plane for every pair at once.
    den = d[:, None, 0] * d[None, :, 1] - d[:, None, 1] * d[None, :, 0]
    w = a[None, :, :2] - a[:, None, :2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * d[None, :, 1] - w[..., 1] * d[None, :, 0]) / den
        u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / den
    # Closed intervals with a margin: a crossing exactly at a joint is found on both segments
    # there (and kept once below), never on neither by the last bit of a float.
    eps = 1e-9
    hit = (np.abs(den) > 1e-12) & (t >= -eps) & (t <= 1 + eps) & (u >= -eps) & (u <= 1 + eps)
    near = (cable[:, None] == cable[None, :]) & (np.abs(index[:, None] - index[None, :]) <= 1)
    hit &= ~near
    hit &= np.triu(np.ones_like(hit), 1)
    out = []
    kept: list[tuple[int, int, int, int, FloatArray]] = []
    for i, j in zip(*np.nonzero(hit), strict=True):
        ti, uj = float(np.clip(t[i, j], 0, 1)), float(np.clip(u[i, j], 0, 1))
        xy = a[i, :2] + ti * d[i, :2]
        if any(
            ci == cable[i]
            and cj == cable[j]
            and abs(ii - index[i]) <= 1
            and abs(jj - index[j]) <= 1
            and np.hypot(*(p - xy)) < 1e-7
            for ci, ii, cj, jj, p in kept
        ):
            continue
        kept.append((int(cable[i]), int(index[i]), int(cable[j]), int(index[j]), xy))
        zi = a[i, 2] + ti * d[i, 2]
        zj = a[j, 2] + uj * d[j, 2]
        strands = [
            (
                zi,
                names[cable[i]],
                float(np.arctan2(d[i, 1], d[i, 0])),
                segs[i][4] + ti * (segs[i][5] - segs[i][4]),
            ),
            (
                zj,
                names[cable[j]],
                float(np.arctan2(d[j, 1], d[j, 0])),
                segs[j][4] + uj * (segs[j][5] - segs[j][4]),
            ),
        ]
        strands.sort(key=lambda s: -s[0])
        out.append(
            TrueCrossing(
                xy=(float(xy[0]), float(xy[1])),
                cables=(strands[0][1], strands[1][1]),
                directions=(strands[0][2], strands[1][2]),
                arcs=(strands[0][3], strands[1][3]),
            )
        )
    return out


HIDDEN_RADIUS = 0.004
"""A link is hidden where another link's centre lies within this (m) in the plane ..."""
HIDDEN_HEIGHT = 0.0015
"""... and this much (m) higher."""


def visible_links(lines: dict[str, FloatArray], camera: Camera) -> tuple[FloatArray, FloatArray]:
    """The link centres a camera above sees, in pixels, with their axes' image angles.

    A link is hidden when another link (not its own neighbours) lies over it: within
    :data:`HIDDEN_RADIUS` in the plane and :data:`HIDDEN_HEIGHT` higher. O(L^2) in the links.
    """
    pts, ang = [], []
    every = [
        (c, i, np.asarray(line, dtype=float))
        for c, line in enumerate(lines.values())
        for i in range(len(line))
    ]
    if not every:
        return np.zeros((0, 2)), np.zeros(0)
    allp = np.array([line[i] for _, i, line in every])
    owner = np.array([c for c, _, _ in every])
    index = np.array([i for _, i, _ in every])
    for k, (_, i, line) in enumerate(every):
        d = np.hypot(*(allp[:, :2] - line[i, :2]).T)
        near_self = (owner == owner[k]) & (np.abs(index - i) <= 2)
        if ((d < HIDDEN_RADIUS) & (allp[:, 2] > line[i, 2] + HIDDEN_HEIGHT) & ~near_self).any():
            continue
        a, b = line[max(i - 1, 0)], line[min(i + 1, len(line) - 1)]
        ua, va = camera.workspace_to_pixel(*a)
        ub, vb = camera.workspace_to_pixel(*b)
        pts.append(camera.workspace_to_pixel(*line[i]))
        ang.append(float(np.arctan2(vb - va, ub - ua)))
    return np.asarray(pts, dtype=float).reshape(-1, 2), np.asarray(ang, dtype=float)


def _graph_style_camera(rng: np.random.Generator, strength: float) -> Camera:
    """The graph camera with the keypoint data's jitter: centre +-5 mm, height +-1.5 cm."""
    cam = GRAPH_CAMERA
    return dataclasses.replace(
        cam,
        centre=(
            cam.centre[0] + strength * float(rng.uniform(-0.005, 0.005)),
            cam.centre[1] + strength * float(rng.uniform(-0.005, 0.005)),
        ),
        eye_height=cam.eye_height + strength * float(rng.uniform(-0.015, 0.015)),
    )


def make_graph_sample(
    index: int,
    seed: int,
    knots: tuple[str, ...],
    *,
    colours: Literal["drawn", "alternate"] = "drawn",
    move_fraction: float = 0.5,
    randomise: float = 1.0,
) -> GraphSample | None:
    """Draw scene `index` of `seed`: a laid (and perhaps part-solved) knot and its image.

    As the keypoint data's :func:`~knotgraph_sim.learned.make_sample` draws it (knot, variant,
    layout, 1-2 planner moves with probability `move_fraction`, the domain randomisation), but
    photographed with the (jittered) :data:`GRAPH_CAMERA`. ``colours="alternate"`` makes even
    indices red-white and odd ones white-white (the evaluation sets weigh both equally).
    ``None`` when no cable is left in play.
    """
    from knotgraph.catalog import get
    from knotgraph_sim._robot import Robot
    from knotgraph_sim.learned._dataset import _colours, _premoves, _random_layout
    from knotgraph_sim.learned._render import random_style, render_styled

    rng = np.random.default_rng(seed * 1_000_003 + index)
    name = knots[int(rng.integers(len(knots)))]
    entry = get(name)
    variant: Literal["dense", "loose"] = "dense" if rng.random() < 0.5 else "loose"
    curves = entry.curves(
        variant, seed=int(rng.integers(1_000_000)), jitter=float(rng.uniform(0.0, 0.003))
    )
    drawn = _colours(len(curves), rng)
    if colours == "alternate":
        drawn = ["red" if k % 2 == 0 and index % 2 == 0 else "white" for k in range(len(curves))]
    scene = Scene()
    try:
        scene.lay_curves(_random_layout(curves, rng), drawn)
        robot = Robot(scene)
        if rng.random() < move_fraction:
            # A move that fails leaves the scene as it lies: it is photographed so.
            with contextlib.suppress(KnotGraphError):
                _premoves(scene, robot, int(rng.integers(1, 3)), None)
        lines = scene.centrelines()
        if not lines:
            return None
        style = random_style(scene, rng, strength=randomise)
        style = dataclasses.replace(style, camera=_graph_style_camera(rng, randomise))
        image = render_styled(scene, style, robot=False)
    finally:
        scene.close()
    return GraphSample(
        index=index,
        knot=name,
        tier=int(entry.tier),
        colours=tuple(drawn[: len(lines)]),
        image=np.asarray(image, dtype=np.uint8),
        camera=style.camera,
        centrelines={k: np.asarray(v, dtype=float) for k, v in lines.items()},
    )


def save_samples(path: str, samples: list[GraphSample]) -> None:
    """Write samples to one ``.npz`` (images as arrays, the rest as JSON; no pickle)."""
    import json

    meta = [
        {
            "index": s.index,
            "knot": s.knot,
            "tier": s.tier,
            "colours": list(s.colours),
            "camera": dataclasses.asdict(s.camera),
            "centrelines": {k: v.tolist() for k, v in s.centrelines.items()},
        }
        for s in samples
    ]
    arrays: dict[str, Any] = {f"image_{k}": s.image for k, s in enumerate(samples)}
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez_compressed(path, **arrays)


def load_samples(path: str) -> list[GraphSample]:
    """Read samples written by :func:`save_samples` (``allow_pickle=False``)."""
    import json

    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        out = []
        for k, m in enumerate(meta):
            cam = m["camera"]
            cam["centre"] = tuple(cam["centre"])
            out.append(
                GraphSample(
                    index=int(m["index"]),
                    knot=str(m["knot"]),
                    tier=int(m["tier"]),
                    colours=tuple(m["colours"]),
                    image=np.asarray(data[f"image_{k}"], dtype=np.uint8),
                    camera=Camera(**cam),
                    centrelines={
                        n: np.asarray(v, dtype=float) for n, v in m["centrelines"].items()
                    },
                )
            )
    return out
