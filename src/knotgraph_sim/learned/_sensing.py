"""Sensing from the camera image alone: the re-posing trigger and the colour-free drag guard.

:class:`ImageSensing` is the :class:`~knotgraph_sim._sensing.RecoverySensing` of a pixels-only
episode (``Episode(..., pixels_only=True, sensing=ImageSensing())``): it reads the overhead
camera's image (:attr:`Observation.image <knotgraph_sim.Observation.image>`, the tools parked
at home) and nothing of the simulator. The in-play cable pixels
(:func:`~knotgraph_sim.learned.in_play_mask`: cable-coloured, inside the workspace, not
connected to cable lying in the termination area) stand for the cable mass: their centroid,
mapped onto the stage, is compared with w_c as the simulator's centrelines are
(:data:`~knotgraph_sim._referee.REPOSE_CENTROID`), and a pixel past the bounds by
:data:`~knotgraph_sim._referee.REPOSE_OUTSIDE` plus a cable radius (a pixel is on the cable's
side, not its centreline) means a cable is going out.

:func:`drag_share` is the extraction guard that needs no second colour: the share of the in-play
cable lying away from the pulled cable's own trace that the pull has moved. A cable pulled free
leaves the others where they lay; a cable still entangled drags another along.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from knotgraph import ArmAction
from knotgraph._geometry import jaw_angle
from knotgraph.exceptions import InvalidArgumentError
from knotgraph_sim._decision import Observation
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._referee import REPOSE_CENTROID, REPOSE_OUTSIDE
from knotgraph_sim._scene import CABLE_RADIUS, Camera, Workspace
from knotgraph_sim.learned._ood import _checked
from knotgraph_sim.learned._render import _dilate, in_play_mask, tool_mask

__all__ = [
    "DRAG_RADIUS",
    "DRAG_SHARE",
    "MIN_CABLE_PIXELS",
    "DragGuard",
    "ImageSensing",
    "drag_share",
    "unchanged",
]

BoolImage = npt.NDArray[np.bool_]

MIN_CABLE_PIXELS = 60
"""Fewer in-play cable pixels than this (about 3 cm of cable at the default camera) is no cable
mass to re-pose."""
DRAG_RADIUS = 0.02
"""Metres another cable may shift during a Cable Extraction without counting as dragged."""
DRAG_SHARE = 0.5
"""Share of the other-coloured cable beyond :data:`DRAG_RADIUS` that means the pulled cable is
dragging it (the colour guard
:meth:`~knotgraph_sim.learned.LearnedPerception.drags_other_cable`; the colour-free
:class:`DragGuard` takes it over for cable away from the pulled cable's trace, untuned). Chosen
from 36 extractions of the v3 policy (20 episodes, the model card's guard calibration): the 23
of semi-disentangled cables reached at most 0.37; 6 of the 10 that dropped an entangled cable
(failure D) passed 0.5 before the drop."""
GRASP_WINDOW = 0.006
"""Metres: the cable pixels this near the grasp give its centre across the cable and its axis."""


class ImageSensing:
    """The re-posing trigger and grasp from the overhead camera's image (pixels only).

    Parameters
    ----------
    camera : Camera, optional
        The camera :attr:`Observation.image <knotgraph_sim.Observation.image>` was taken with
        (the default 640 x 480 overhead camera).
    workspace : Workspace, optional
        Its bounds, w_c and termination area (the default).

    Examples
    --------
    >>> ImageSensing()
    ImageSensing(camera=640x480)
    """

    def __init__(self, camera: Camera | None = None, workspace: Workspace | None = None) -> None:
        self.camera = camera or Camera()
        self.workspace = workspace or Workspace()
        self._tools: BoolImage | None = None

    def __repr__(self) -> str:
        return f"ImageSensing(camera={self.camera.width}x{self.camera.height})"

    def in_play(self, image: object) -> BoolImage:
        """The in-play cable pixels of `image` (the parked tools never count)."""
        return self._mask(image, drop_extracted=True)

    def cable(self, image: object) -> BoolImage:
        """Every cable pixel of `image` inside the workspace (and cable connected to the
        termination area): what a pull guard compares."""
        return self._mask(image, drop_extracted=False)

    def _mask(self, image: object, *, drop_extracted: bool) -> BoolImage:
        """:func:`in_play_mask` of `image`, the parked tools (rendered once) excluded."""
        if self._tools is None:
            self._tools = tool_mask(self.camera)
        img = _checked(image, self.camera)
        return in_play_mask(
            img, self.camera, self.workspace, self._tools, drop_extracted=drop_extracted
        )

    def trace(self, line: FloatArray) -> BoolImage:
        """The pixels a perceived centreline (N, 2) in workspace metres passes over, sampled
        every half pixel (a thin trace: :func:`drag_share` grows it)."""
        mask = np.zeros((self.camera.height, self.camera.width), dtype=bool)
        pts = np.asarray(line, dtype=float).reshape(-1, 2)
        if not len(pts):
            return mask
        step = 0.5 * self.camera.metres_per_pixel
        dense = [pts[:1]]
        for a, b in itertools.pairwise(pts):
            n = max(1, math.ceil(math.dist(a, b) / step))
            dense.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
        xy = np.concatenate(dense)
        u, v = self.camera.workspace_to_pixel(xy[:, 0], xy[:, 1], z=CABLE_RADIUS)
        u, v = np.rint(u).astype(int), np.rint(v).astype(int)
        keep = (u >= 0) & (u < self.camera.width) & (v >= 0) & (v < self.camera.height)
        mask[v[keep], u[keep]] = True
        return mask

    def drag_guard(self, image: object, line: FloatArray) -> DragGuard:
        """The pull guard of an extraction chosen on `image` that pulls the cable perceived
        along `line` (workspace metres): :class:`DragGuard`."""
        return DragGuard(self, self.cable(image), self.trace(line))

    def _stage_points(self, mask: BoolImage) -> FloatArray:
        """The stage points (x, y) the pixels of `mask` see, on the plane of a cable's axis."""
        v, u = np.nonzero(mask)
        x, y = self.camera.pixel_to_workspace(u.astype(float), v.astype(float), z=CABLE_RADIUS)
        return np.column_stack([x, y])

    def needs_repose(self, observation: Observation) -> bool:
        """Whether the in-play cable's centroid is :data:`REPOSE_CENTROID` from w_c, or a cable
        pixel :data:`REPOSE_OUTSIDE` (plus a radius) past the bounds."""
        mask = self.in_play(observation.image)
        if int(mask.sum()) < MIN_CABLE_PIXELS:
            return False
        pts = self._stage_points(mask)
        far = math.dist(pts.mean(axis=0), self.workspace.w_c) > REPOSE_CENTROID
        return far or self.workspace.escaped(pts, REPOSE_OUTSIDE + CABLE_RADIUS)

    def repose_grasp(self, observation: Observation) -> ArmAction | None:
        """The cable pixel nearest the in-play centroid, centred across its cable, jaws across
        the cable's local axis (the principal axis of the pixels within :data:`GRASP_WINDOW`);
        None when no cable mass is seen."""
        mask = self.in_play(observation.image)
        if int(mask.sum()) < MIN_CABLE_PIXELS:
            return None
        pts = self._stage_points(mask)
        nearest = pts[int(np.argmin(np.hypot(*(pts - pts.mean(axis=0)).T)))]
        window = pts[np.hypot(*(pts - nearest).T) <= GRASP_WINDOW]
        centre = window.mean(axis=0)
        spread = window - centre
        axis = np.linalg.eigh(spread.T @ spread)[1][:, -1]  # the largest spread: along the cable
        theta = jaw_angle((float(axis[0]), float(axis[1])))
        return ArmAction(float(centre[0]), float(centre[1]), theta, 0.0, 0.0, True)


class DragGuard:
    """``guard(image) -> bool``: True once the pull drags other cable along (colour-free).

    True when :func:`drag_share` of the cable pixels of the image the move was chosen from and
    of `image`, away from the pulled cable's trace, reaches :data:`DRAG_SHARE` with a margin of
    :data:`DRAG_RADIUS` (the colour guard's figures,
    :meth:`~knotgraph_sim.learned.LearnedPerception.drags_other_cable`, not tuned again here).
    :attr:`shares` keeps every share seen.
    """

    def __init__(self, sensing: ImageSensing, before: BoolImage, trace: BoolImage) -> None:
        self.sensing = sensing
        self.before = before
        self.trace = trace
        self.radius = max(1, round(DRAG_RADIUS / sensing.camera.metres_per_pixel))
        self.shares: list[float] = []

    def __repr__(self) -> str:
        return f"DragGuard(radius={self.radius}px, checks={len(self.shares)})"

    def __call__(self, image: FloatArray) -> bool:
        now = self.sensing.cable(image)
        share = drag_share(self.before, now, self.trace, radius=self.radius)
        self.shares.append(round(share, 3))
        return share >= DRAG_SHARE


UNCHANGED_PIXELS = 40
"""In-play pixels that may differ (beyond 2 px) between two images of a scene nothing moved in."""


def unchanged(before: BoolImage, after: BoolImage) -> bool:
    """Whether two cable masks show the same scene: fewer than :data:`UNCHANGED_PIXELS` pixels
    of either lie over 2 px from the other (a move that touched nothing).

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((20, 40), bool); m[5:8, 5:30] = True
    >>> unchanged(m, m), unchanged(m, np.roll(m, 10, axis=0))
    (True, False)
    """
    moved = (after & ~_dilate(before, 2)).sum() + (before & ~_dilate(after, 2)).sum()
    return bool(moved < UNCHANGED_PIXELS)


def drag_share(
    before: BoolImage,
    now: BoolImage,
    trace: BoolImage,
    *,
    radius: int,
    min_pixels: int = 150,
) -> float:
    """The share of the cable away from a pulled cable's trace that the pull has moved.

    Colour-free: it compares two in-play masks. Of the cable pixels of `before` farther than
    `radius` from `trace` (the pulled cable's own pixels there, grown by `radius`), the share
    with no cable pixel of `now` within `radius`: cable that has left where it lay. The arm
    passing over a cable hides it rather than moving it (its pixels are not cable, but hidden
    cable counts as left only if nothing in `now` is near; a parked-tool mask belongs in
    neither mask).

    Parameters
    ----------
    before, now : numpy.ndarray
        bool (H, W): the in-play cable pixels the move was chosen from, and during the pull.
    trace : numpy.ndarray
        bool (H, W): the pulled cable's pixels in `before` (a perceived polyline drawn thick
        enough, or its traced pixels).
    radius : int
        Pixels a cable may shift without counting as moved (and the trace's margin).
    min_pixels : int
        Fewer pixels of cable away from the trace than this gives 0.0: nothing to watch.

    Returns
    -------
    float
        In [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> before = np.zeros((60, 120), bool)
    >>> before[10:13, 5:55] = True; before[40:44, 5:55] = True   # two white cables
    >>> trace = np.zeros_like(before); trace[10:13, 5:55] = True  # the top one is pulled
    >>> now = np.zeros_like(before); now[10:13, 60:110] = True; now[40:44, 5:55] = True
    >>> drag_share(before, now, trace, radius=5, min_pixels=10)  # the other stayed
    0.0
    >>> now[40:44, 5:55] = False; now[40:44, 60:110] = True       # it came along
    >>> drag_share(before, now, trace, radius=5, min_pixels=10)
    1.0
    """
    for name, mask in (("before", before), ("now", now), ("trace", trace)):
        if np.shape(mask) != np.shape(before) or np.ndim(mask) != 2:
            raise InvalidArgumentError(
                f"drag_share: {name} must be a 2-D mask of shape {np.shape(before)}, "
                f"not {np.shape(mask)}"
            )
    away = np.asarray(before, bool) & ~_grown(np.asarray(trace, bool), radius)
    total = int(away.sum())
    if total < min_pixels:
        return 0.0
    left = away & ~_grown(np.asarray(now, bool), radius)
    return float(left.sum()) / total


def _grown(mask: BoolImage, radius: int) -> BoolImage:
    """`mask` grown by `radius` pixels (Euclidean)."""
    if radius <= 0:
        return mask
    return np.asarray(ndimage.distance_transform_edt(~mask) <= radius, dtype=bool)
