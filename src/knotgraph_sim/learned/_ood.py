"""Is an image like the ones the networks were trained on? Checks on the pixels alone.

A network answers every input, confidently or not: a blank stage, a noise image or cables of
a colour it never saw still give keypoints, and the move built from them would be executed.
:func:`check_image` compares four statistics of the image with the range they take on the
simulator's training renders (the domain randomisation of
:func:`~knotgraph_sim.learned._render.random_style`, every catalogue knot, laid and
mid-episode), with wide margins:

* the **stage**: the median colour of the workspace (the tools left out);
* the **noise**: the median absolute difference of horizontally adjacent stage pixels (grey,
  every third row);
* the **foreground**: the share of the workspace and the termination area whose colour
  stands out from that region's median (cable, whatever its colour); an image without any,
  was not made by an episode (an extracted cable still lies in view);
* the **stray pixels**: the share of the workspace of a vivid colour that is neither the
  stage's nor red (cable is red, white or grey under a dim light): colours the training images
  never show.

The ranges (:data:`LIMITS`) were measured by ``benchmarks/ood_calibration.py`` on 60 renders
of one seed and checked on 60 of another (none flagged); the margins are the measured range
widened, not a fitted boundary. The checks need no network and no torch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from knotgraph import Bounds
from knotgraph.exceptions import InvalidArgumentError, KnotGraphError
from knotgraph_sim._scene import Camera, Workspace
from knotgraph_sim.learned._render import tool_mask

__all__ = [
    "GRAPH_LIMITS",
    "LIMITS",
    "ImageCheck",
    "ImageStats",
    "OutOfDistributionError",
    "check_image",
    "image_stats",
]

FOREGROUND_DISTANCE = 40
"""A pixel of the workspace or the termination area whose colour differs from that region's
median by more than this (uint8, largest channel) is foreground: cable, whatever its colour
and whether or not the colour masks take it."""
STRAY_SATURATION = 80
"""Vivid: the largest channel exceeds the smallest by more than this (grey and white are not)."""
REDDISH = 30
"""Red cable: the red channel exceeds the others by more than this, whatever the light."""


class OutOfDistributionError(KnotGraphError, ValueError):
    """The image is unlike the images the perception was trained on (see :func:`check_image`)."""


@dataclass(frozen=True)
class ImageStats:
    """The statistics :func:`check_image` judges an image by (see the module)."""

    stage_rgb: tuple[float, float, float]
    stage_noise: float
    foreground_fraction: float
    stray_fraction: float

    def __repr__(self) -> str:
        r, g, b = self.stage_rgb
        return (
            f"ImageStats(stage_rgb=({r:.0f}, {g:.0f}, {b:.0f}), noise={self.stage_noise:.1f}, "
            f"foreground={self.foreground_fraction:.4f}, stray={self.stray_fraction:.4f})"
        )


@dataclass(frozen=True)
class Limits:
    """The accepted range of each statistic."""

    stage_low: tuple[float, float, float]
    stage_high: tuple[float, float, float]
    noise_high: float
    foreground_low: float
    foreground_high: float
    stray_high: float
    blue_low: float = 0.0
    """The stage is blue-grey: its blue channel exceeds its red one by at least this."""


LIMITS = Limits(
    stage_low=(31.0, 42.0, 57.0),
    stage_high=(132.0, 153.0, 192.0),
    noise_high=8.0,
    foreground_low=0.004,
    foreground_high=0.2,
    stray_high=0.002,
)
"""The training renders' ranges, widened (``benchmarks/ood_calibration.py``, 60 renders of
seed 71): stage colour 51-112 / 62-133 / 77-172 (widened by 20 a channel), noise at most 2.7
(to 8), foreground 1.6-10.3 % (to 0.4-20 %), stray pixels none (to 0.2 %)."""

GRAPH_LIMITS = Limits(
    stage_low=(25.0, 35.0, 48.0),
    stage_high=(140.0, 158.0, 194.0),
    noise_high=8.0,
    foreground_low=0.0,
    foreground_high=0.13,
    stray_high=0.002,
    blue_low=10.0,
)
"""The ranges for graph perception's survey photographs (the graph camera, arms out of
view), widened the same way from its 60 first training scenes (seed 9001): stage
45-120 / 55-138 / 68-174 (by 20 a channel), blue over red at least 23 (to 10), noise at most 2.7
(to 8), foreground 3.1-6.4 % (to at most 13 %; none is allowed: every cable extracted), stray
pixels none (to 0.2 %). The validation scenes (seed 9002, 80) all lie inside."""


@dataclass(frozen=True)
class ImageCheck:
    """What :func:`check_image` found: the statistics and each problem, in words."""

    stats: ImageStats
    problems: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """No problem found."""
        return not self.problems

    def raise_if_unlike(self) -> None:
        """Raise :class:`OutOfDistributionError` naming the problems, if any."""
        if self.problems:
            raise OutOfDistributionError(
                "the image is unlike the training images: " + "; ".join(self.problems)
            )


_TOOLS: dict[tuple[int, int], np.ndarray] = {}


def _tools(camera: Camera) -> np.ndarray:
    key = (camera.width, camera.height)
    if key not in _TOOLS:  # rendered once per image size: the tools parked at home
        _TOOLS[key] = tool_mask(Camera(width=camera.width, height=camera.height))
    return _TOOLS[key]


def _box(camera: Camera, b: Bounds) -> tuple[slice, slice]:
    """The pixel rows and columns of the workspace rectangle `b` (on the stage)."""
    u0, v0 = camera.workspace_to_pixel(b.xmin, b.ymax)
    u1, v1 = camera.workspace_to_pixel(b.xmax, b.ymin)
    return slice(max(int(v0), 0), int(v1) + 1), slice(max(int(u0), 0), int(u1) + 1)


def _foreground(
    region: np.ndarray, free: np.ndarray, distance: float = FOREGROUND_DISTANCE
) -> tuple[np.ndarray, np.ndarray]:
    """The region's median colour over its `free` pixels, and which free pixels differ from it
    by more than `distance` (largest channel; :data:`FOREGROUND_DISTANCE` by default)."""
    # Every third pixel each way: the median of a region is as stable, nine times cheaper.
    sample = region[::3, ::3][free[::3, ::3]]
    median = np.median(sample, axis=0) if sample.size else np.zeros(3)
    far = np.abs(region - median[None, None, :]).max(axis=2) > distance
    return median, far & free


def _checked(image: object, camera: Camera) -> np.ndarray:
    arr = np.asarray(image)
    if arr.dtype != np.uint8 or arr.shape != (camera.height, camera.width, 3):
        raise InvalidArgumentError(
            f"image must be uint8 of shape ({camera.height}, {camera.width}, 3), "
            f"not {arr.dtype} of shape {arr.shape}"
        )
    return arr


def image_stats(
    image: object,
    camera: Camera | None = None,
    workspace: Workspace | None = None,
    tools: np.ndarray | None = None,
) -> ImageStats:
    """The statistics of `image` (RGB uint8 at the camera's size) that :func:`check_image`
    judges; `tools` is where the parked tools are (:func:`tool_mask` of the camera's size by
    default).

    Examples
    --------
    >>> import numpy as np
    >>> image_stats(np.zeros((480, 640, 3), dtype=np.uint8)).foreground_fraction
    0.0
    """
    cam = camera or Camera()
    ws = workspace or Workspace()
    img = _checked(image, cam).astype(np.int16)
    tools = _tools(cam) if tools is None else tools
    rows, cols = _box(cam, ws.bounds)
    box, free = img[rows, cols], ~tools[rows, cols]
    stage, stage_far = _foreground(box, free)  # the workspace: colour, noise, stray pixels
    background = free & ~stage_far
    rows, cols = _box(cam, ws.term_area)
    term_free = ~tools[rows, cols]
    _, term_far = _foreground(img[rows, cols], term_free)
    fg = int(stage_far.sum()) + int(term_far.sum())
    seen = int(free.sum()) + int(term_free.sum())
    grey = box.mean(axis=2)
    pairs = background[:, 1:] & background[:, :-1]
    diffs = np.abs(grey[::3, 1:] - grey[::3, :-1])[pairs[::3]]
    vivid = box.max(axis=2) - box.min(axis=2) > STRAY_SATURATION
    reddish = box[..., 0] - np.maximum(box[..., 1], box[..., 2]) > REDDISH
    stray = stage_far & vivid & ~reddish
    return ImageStats(
        stage_rgb=(float(stage[0]), float(stage[1]), float(stage[2])),
        stage_noise=float(np.median(diffs)) if diffs.size else 0.0,
        foreground_fraction=fg / max(seen, 1),
        stray_fraction=float(stray.sum()) / float(stray.size),
    )


def check_image(
    image: object,
    camera: Camera | None = None,
    workspace: Workspace | None = None,
    limits: Limits = LIMITS,
    tools: np.ndarray | None = None,
) -> ImageCheck:
    """Whether `image` looks like the simulator's training renders (see the module).

    Parameters
    ----------
    image : numpy.ndarray
        RGB uint8 (H, W, 3) at the camera's size (640 x 480 by default).
    camera, workspace : optional
        The camera and workspace the image was taken with (the defaults).
    limits : Limits
        The accepted ranges (:data:`LIMITS`).
    tools : numpy.ndarray, optional
        bool (H, W): the parked tools' pixels (:func:`tool_mask` by default).

    Returns
    -------
    ImageCheck
        Its ``problems`` are empty for an image like the training renders.

    Raises
    ------
    InvalidArgumentError
        `image` is not uint8 at the camera's size.

    Examples
    --------
    >>> import numpy as np
    >>> check = check_image(np.full((480, 640, 3), 200, dtype=np.uint8))
    >>> check.ok, check.problems
    (False, ('the stage colour (200, 200, 200) is outside the training range', 'no cable in view'))
    """
    stats = image_stats(image, camera, workspace, tools)
    problems = []
    rgb = stats.stage_rgb
    if any(
        not lo <= v <= hi
        for v, lo, hi in zip(rgb, limits.stage_low, limits.stage_high, strict=True)
    ):
        problems.append(
            f"the stage colour ({rgb[0]:.0f}, {rgb[1]:.0f}, {rgb[2]:.0f}) is outside the "
            "training range"
        )
    if rgb[2] - rgb[0] < limits.blue_low:
        problems.append(
            f"the stage colour ({rgb[0]:.0f}, {rgb[1]:.0f}, {rgb[2]:.0f}) is not the stage's "
            "blue-grey"
        )
    if stats.stage_noise > limits.noise_high:
        problems.append(
            f"the stage is noisier ({stats.stage_noise:.1f}) than any training image "
            f"({limits.noise_high:.1f})"
        )
    if stats.foreground_fraction < limits.foreground_low:
        problems.append("no cable in view")
    elif stats.foreground_fraction > limits.foreground_high:
        problems.append(
            f"{stats.foreground_fraction:.1%} of the stage and termination area stands out "
            f"from them (at most {limits.foreground_high:.1%} in training)"
        )
    if stats.stray_fraction > limits.stray_high:
        problems.append(
            f"{stats.stray_fraction:.2%} of the workspace is of a colour neither stage, cable "
            f"nor tool has (at most {limits.stray_high:.2%} in training)"
        )
    return ImageCheck(stats, tuple(problems))
