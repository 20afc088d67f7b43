"""Image geometry of the learned perception: keypoint names, stored resolutions, crops, regions
of interest and the pixel maps between the 640 x 480 image and a network's input.

A leaf module (it imports only numpy and the image resizer), shared by the dataset generator,
training and inference.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from knotgraph_sim.learned._render import resize_image

__all__ = [
    "CROP_SIZE",
    "FULL_ROI",
    "KEYPOINTS",
    "RESOLUTIONS",
    "WORKSPACE_ROI",
    "crop",
    "from_input",
    "roi_input",
    "to_input",
]

AnyArray = npt.NDArray[Any]

KEYPOINTS = ("hold", "pull", "right", "left")
"""The heatmap channels, in order: g1 = (hold, pull), g2 = (right, left)."""
RESOLUTIONS = ((640, 480), (320, 240), (160, 120))
"""The image sizes stored for every sample."""
CROP_SIZE = 200
"""Side of a grasp-refinement crop, pixels of the 640 x 480 image."""
FULL_ROI = (0, 0, 640, 480)
"""The whole 640 x 480 frame as a region of interest ``(u0, v0, u1, v1)``."""
WORKSPACE_ROI = (8, 96, 408, 384)
"""The workspace bounds +- 1.5 cm in the nominal camera's 640 x 480 image."""


def crop(img: AnyArray, centre: Sequence[float], size: int = CROP_SIZE) -> AnyArray:
    """The `size` x `size` crop of `img` centred on pixel `centre` (zero padded at borders)."""
    h, w = img.shape[:2]
    cu, cv = round(centre[0]), round(centre[1])
    half = size // 2
    out = np.zeros((size, size, img.shape[2]), dtype=img.dtype)
    u0, v0 = cu - half, cv - half
    su0, sv0 = max(u0, 0), max(v0, 0)
    su1, sv1 = min(u0 + size, w), min(v0 + size, h)
    if su1 > su0 and sv1 > sv0:
        out[sv0 - v0 : sv1 - v0, su0 - u0 : su1 - u0] = img[sv0:sv1, su0:su1]
    return out


def roi_input(image: AnyArray, roi: Sequence[int], size: tuple[int, int]) -> AnyArray:
    """The network input: region `roi` of a 640 x 480 image, resized to `size` (w, h)."""
    u0, v0, u1, v1 = (int(x) for x in roi)
    return resize_image(np.ascontiguousarray(image[v0:v1, u0:u1]), size[0], size[1])


def to_input(
    point: Sequence[float], roi: Sequence[int], size: tuple[int, int]
) -> tuple[float, float]:
    """A 640 x 480 pixel in the coordinates of the network input (see :func:`roi_input`)."""
    su, sv = size[0] / (roi[2] - roi[0]), size[1] / (roi[3] - roi[1])
    return ((point[0] - roi[0] + 0.5) * su - 0.5, (point[1] - roi[1] + 0.5) * sv - 0.5)


def from_input(
    point: Sequence[float], roi: Sequence[int], size: tuple[int, int]
) -> tuple[float, float]:
    """The inverse of :func:`to_input`."""
    su, sv = size[0] / (roi[2] - roi[0]), size[1] / (roi[3] - roi[1])
    return ((point[0] + 0.5) / su - 0.5 + roi[0], (point[1] + 0.5) / sv - 0.5 + roi[1])
