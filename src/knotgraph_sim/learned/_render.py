"""Domain-randomised rendering: lighting, cable and stage colours, camera jitter, blur, noise.

Nothing here needs torch. The randomisation only changes what the camera sees (visual shapes,
light, the camera pose and image post-processing), never the physics.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pybullet as p
from PIL import Image, ImageFilter

from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Camera, Scene, Workspace

__all__ = [
    "EXTRACTED_DEPTH",
    "RenderStyle",
    "cable_colour_masks",
    "cable_mask",
    "connected_to",
    "dragged_fraction",
    "in_play_mask",
    "random_style",
    "render_styled",
    "resize_image",
    "tool_mask",
]


EXTRACTED_DEPTH = 0.03
"""Metres: cable this far inside the termination area (and what connects to it) is extracted;
a cable in play may reach a little past the bounds (failure A allows 3 cm)."""


@dataclass(frozen=True)
class RenderStyle:
    """One draw of the domain randomisation.

    Attributes
    ----------
    camera : Camera
        The (jittered) camera: centre shifted by a few millimetres, eye height by a centimetre.
    light_direction, light_color : tuple of float
        PyBullet's TinyRenderer light.
    ambient, diffuse, specular : float
        Light coefficients.
    cable_rgb : dict of str to tuple of float
        Per cable name, its rendered colour (a random red or white shade).
    stage_tint : float
        Multiplier on the stage colour (0.85-1.15).
    blur : float
        Gaussian blur radius in pixels at 640 x 480 (0 = none).
    noise : float
        Standard deviation of additive pixel noise (uint8 units).
    gain, bias : float
        Brightness / contrast: ``out = gain * in + bias``.
    noise_seed : int
        Seed of the pixel noise.
    """

    camera: Camera
    light_direction: tuple[float, float, float] = (0.3, 0.5, 1.0)
    light_color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.35
    specular: float = 0.05
    cable_rgb: dict[str, tuple[float, float, float]] = dataclasses.field(default_factory=dict)
    stage_tint: float = 1.0
    blur: float = 0.0
    noise: float = 0.0
    gain: float = 1.0
    bias: float = 0.0
    noise_seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description (the camera as centre and eye height)."""
        d = dataclasses.asdict(self)
        d["camera"] = {
            "centre": list(self.camera.centre),
            "eye_height": self.camera.eye_height,
            "view_height": self.camera.view_height,
        }
        return d


def _shade(colour: str, rng: np.random.Generator) -> tuple[float, float, float]:
    if colour == "red":
        return (
            float(rng.uniform(0.62, 0.95)),
            float(rng.uniform(0.02, 0.18)),
            float(rng.uniform(0.02, 0.18)),
        )
    base = float(rng.uniform(0.82, 1.0))
    return tuple(float(np.clip(base + rng.uniform(-0.04, 0.04), 0, 1)) for _ in range(3))  # type: ignore[return-value]


def random_style(scene: Scene, rng: np.random.Generator, *, strength: float = 1.0) -> RenderStyle:
    """Draw a randomised style for `scene` (``strength=0`` gives the nominal rendering).

    Parameters
    ----------
    scene : Scene
        The scene (its camera and cable colours are the starting point).
    rng : numpy.random.Generator
        Source of randomness.
    strength : float
        Scales every perturbation (0 = none, 1 = the default ranges).
    """
    s = float(strength)
    cam = scene.camera
    jitter = dataclasses.replace(
        cam,
        centre=(
            cam.centre[0] + s * float(rng.uniform(-0.005, 0.005)),
            cam.centre[1] + s * float(rng.uniform(-0.005, 0.005)),
        ),
        eye_height=cam.eye_height + s * float(rng.uniform(-0.015, 0.015)),
    )
    if s == 0.0:
        return RenderStyle(camera=jitter)
    light = (
        float(rng.uniform(-1.0, 1.0)),
        float(rng.uniform(-1.0, 1.0)),
        float(rng.uniform(0.6, 1.6)),
    )
    tint = tuple(float(rng.uniform(0.9, 1.0)) for _ in range(3))
    cable_rgb = {cb.name: _shade(cb.colour, rng) for cb in scene.cables}
    return RenderStyle(
        camera=jitter,
        light_direction=light,
        light_color=tint,  # type: ignore[arg-type]
        ambient=float(rng.uniform(0.45, 0.8)),
        diffuse=float(rng.uniform(0.2, 0.6)),
        specular=float(rng.uniform(0.0, 0.25)),
        cable_rgb=cable_rgb,
        stage_tint=float(rng.uniform(0.85, 1.15)),
        blur=float(rng.uniform(0.0, 1.5)) if rng.random() < 0.5 else 0.0,
        noise=float(rng.uniform(0.0, 5.0)),
        gain=float(rng.uniform(0.85, 1.15)),
        bias=float(rng.uniform(-12.0, 12.0)),
        noise_seed=int(rng.integers(2**31)),
    )


def render_styled(scene: Scene, style: RenderStyle, *, robot: bool = True) -> FloatArray:
    """Render the scene's overhead image (camera size, uint8 (H, W, 3)) in `style`.

    Cable colours are changed on the visual shapes for this render and restored afterwards.
    ``robot=False`` leaves the robot out of the image (:meth:`Scene.render
    <knotgraph_sim.Scene.render>`: the arms out of view; nothing moves).
    """
    c = scene.client
    cam = style.camera
    changed: list[tuple[int, list[float]]] = []
    for cb in scene.cables:
        rgb = style.cable_rgb.get(cb.name)
        if rgb is None:
            continue
        for body in cb.links:
            old = list(p.getVisualShapeData(body, physicsClientId=c)[0][7])
            p.changeVisualShape(body, -1, rgbaColor=[*rgb, 1.0], physicsClientId=c)
            changed.append((body, old))
    stage_old: list[float] | None = None
    stage = getattr(scene, "stage_id", None)
    if stage is not None and style.stage_tint != 1.0:
        stage_old = list(p.getVisualShapeData(stage, physicsClientId=c)[0][7])
        new = [min(1.0, v * style.stage_tint) for v in stage_old[:3]] + [1.0]
        p.changeVisualShape(stage, -1, rgbaColor=new, physicsClientId=c)
    try:
        with scene.hidden(() if robot else scene.robot_bodies()):
            _, _, rgba, _, _ = p.getCameraImage(
                cam.width,
                cam.height,
                viewMatrix=cam.view_matrix(),
                projectionMatrix=cam.projection_matrix(),
                renderer=p.ER_TINY_RENDERER,
                lightDirection=list(style.light_direction),
                lightColor=list(style.light_color),
                lightAmbientCoeff=style.ambient,
                lightDiffuseCoeff=style.diffuse,
                lightSpecularCoeff=style.specular,
                shadow=0,
                flags=p.ER_NO_SEGMENTATION_MASK,
                physicsClientId=c,
            )
    finally:
        for body, old in changed:
            p.changeVisualShape(body, -1, rgbaColor=old, physicsClientId=c)
        if stage is not None and stage_old is not None:
            p.changeVisualShape(stage, -1, rgbaColor=stage_old, physicsClientId=c)
    img = np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)[:, :, :3]
    return _post(np.ascontiguousarray(img), style)


def _post(img: FloatArray, style: RenderStyle) -> FloatArray:
    out = img
    if style.blur > 0.05:
        blurred = Image.fromarray(out).filter(ImageFilter.GaussianBlur(style.blur))
        out = np.asarray(blurred, dtype=np.uint8)
    if style.gain != 1.0 or style.bias != 0.0 or style.noise > 0.0:
        f = out.astype(np.float32) * style.gain + style.bias
        if style.noise > 0.0:
            noise = np.random.default_rng(style.noise_seed).normal(0.0, style.noise, f.shape)
            f += np.asarray(noise, dtype=np.float32)
        out = np.clip(f, 0, 255).astype(np.uint8)
    return out


def resize_image(img: FloatArray, width: int, height: int) -> FloatArray:
    """Area-average downscale (or bilinear upscale) of a uint8 (H, W, 3) image."""
    if img.shape[1] == width and img.shape[0] == height:
        return img
    resample = Image.Resampling.BOX if width < img.shape[1] else Image.Resampling.BILINEAR
    return np.asarray(Image.fromarray(img).resize((width, height), resample))


def cable_colour_masks(
    img: FloatArray, exclude: npt.NDArray[np.bool_] | None = None
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """Pixels that look like red cable and like white cable, by colour thresholding.

    Red: the red channel clearly above green and blue. White: bright, unsaturated and not
    bluish (the light-grey robot tools are slightly blue). Pixels in `exclude` (for example
    :func:`tool_mask`, where the robot's own tools are) are left out of both.

    Returns
    -------
    red, white : numpy.ndarray
        bool (H, W) each; no pixel is in both (a red pixel is saturated, a white one not).
    """
    f = np.asarray(img, dtype=np.int16)
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    hi = np.maximum(np.maximum(r, g), b)
    lo = np.minimum(np.minimum(r, g), b)
    red = (r - np.maximum(g, b) > 70) & (r > 110)
    white = (lo > 130) & (hi - lo < 45) & (r >= b)
    if exclude is not None:
        red &= ~exclude
        white &= ~exclude
    return np.asarray(red, dtype=bool), np.asarray(white, dtype=bool)


def cable_mask(
    img: FloatArray, exclude: npt.NDArray[np.bool_] | None = None
) -> npt.NDArray[np.bool_]:
    """Pixels that look like cable (red or white): bool (H, W); see :func:`cable_colour_masks`."""
    red, white = cable_colour_masks(img, exclude)
    return np.asarray(red | white, dtype=bool)


def connected_to(
    mask: npt.NDArray[np.bool_], seeds: npt.NDArray[np.bool_]
) -> npt.NDArray[np.bool_]:
    """The pixels of `mask` 8-connected (within `mask`) to a pixel of ``mask & seeds``.

    A breadth-first fill over the mask's pixels only: O(pixels reached), a few milliseconds for
    a 15 cm cable at 640 x 480.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((3, 6), dtype=bool); m[1, :2] = True; m[1, 3:] = True
    >>> seeds = np.zeros_like(m); seeds[1, 5] = True
    >>> connected_to(m, seeds).astype(int)[1].tolist()
    [0, 0, 0, 1, 1, 1]
    """
    h, w = mask.shape
    out = np.asarray(mask & seeds, dtype=bool)
    stack = [(int(v), int(u)) for v, u in np.argwhere(out)]
    while stack:
        v, u = stack.pop()
        for dv in (-1, 0, 1):
            for du in (-1, 0, 1):
                y, x = v + dv, u + du
                if 0 <= y < h and 0 <= x < w and mask[y, x] and not out[y, x]:
                    out[y, x] = True
                    stack.append((y, x))
    return out


def in_play_mask(
    image: FloatArray,
    camera: Camera,
    workspace: Workspace,
    exclude: npt.NDArray[np.bool_] | None = None,
    *,
    drop_extracted: bool = True,
) -> npt.NDArray[np.bool_]:
    """Cable pixels of the cables still in play, from the image alone.

    Kept: red or white pixels (:func:`cable_colour_masks`) inside the workspace bounds (+- 1.5
    cm, except on the right, where the termination area begins), not in `exclude` (the robot's
    tools), and not connected, within their colour, to cable lying :data:`EXTRACTED_DEPTH` or
    more inside the termination area.

    The last rule is what lets a finished episode read as done: an extracted cable's tail can
    trail back over the workspace's right edge, and its pixels there belong to no cable in play.

    Parameters
    ----------
    image : numpy.ndarray
        RGB uint8 (H, W, 3).
    camera : Camera
        Maps the workspace to pixels.
    workspace : Workspace
        The bounds and the termination area.
    exclude : numpy.ndarray, optional
        bool (H, W): pixels never taken as cable.
    drop_extracted : bool
        Apply the last rule; False keeps cable connected to the termination area (a cable being
        pulled there still lies over the others).

    Returns
    -------
    numpy.ndarray
        bool (H, W).
    """
    red, white = cable_colour_masks(image, exclude)
    b, t = workspace.bounds, workspace.term_area
    if drop_extracted:
        u_term, _ = camera.workspace_to_pixel(t.xmin + EXTRACTED_DEPTH, 0.0)
        seeds = np.zeros(red.shape, dtype=bool)
        seeds[:, max(math.ceil(u_term), 0) :] = True
        mask = (red & ~connected_to(red, seeds)) | (white & ~connected_to(white, seeds))
    else:
        mask = red | white
    u0, v0 = camera.workspace_to_pixel(b.xmin - 0.015, b.ymax + 0.015)
    u1, v1 = camera.workspace_to_pixel(b.xmax, b.ymin - 0.015)
    keep = np.zeros(mask.shape, dtype=bool)
    keep[max(int(v0), 0) : int(v1) + 1, max(int(u0), 0) : int(u1) + 1] = True
    return np.asarray(mask & keep, dtype=bool)


def nearest_is_red(
    red: npt.NDArray[np.bool_], white: npt.NDArray[np.bool_], point: tuple[float, float]
) -> bool | None:
    """Whether the cable pixel nearest pixel `point` (u, v) is red (else white); None when
    there is no cable pixel."""
    cells = np.argwhere(red | white)
    if cells.size == 0:
        return None
    v, u = cells[int(np.argmin((cells[:, 1] - point[0]) ** 2 + (cells[:, 0] - point[1]) ** 2))]
    return bool(red[v, u])


def _dilate(mask: npt.NDArray[np.bool_], radius: int) -> npt.NDArray[np.bool_]:
    """`mask` grown by `radius` pixels in every direction (a square window, Chebyshev distance).

    Two separable passes of window sums over cumulative sums: O(pixels) for any radius (PIL's
    ``MaxFilter`` is O(pixels x radius^2): 5 s at radius 30 on 640 x 480, against 7 ms here).

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((1, 7), dtype=bool); m[0, 3] = True
    >>> _dilate(m, 2).astype(int).tolist()
    [[0, 1, 1, 1, 1, 1, 0]]
    """
    out = np.asarray(mask, dtype=bool)
    for axis in (0, 1):
        n = out.shape[axis]
        sums = np.cumsum(out, axis=axis, dtype=np.int32)
        sums = np.concatenate([np.zeros_like(np.take(sums, [0], axis=axis)), sums], axis=axis)
        hi = np.clip(np.arange(n) + radius + 1, 0, n)
        lo = np.clip(np.arange(n) - radius, 0, n)
        out = (np.take(sums, hi, axis=axis) - np.take(sums, lo, axis=axis)) > 0
    return np.asarray(out, dtype=bool)


def dragged_fraction(
    before: FloatArray,
    now: FloatArray,
    grasp: tuple[float, float],
    *,
    radius: int = 30,
    exclude: npt.NDArray[np.bool_] | None = None,
    min_pixels: int = 150,
) -> float:
    """The share of the other-coloured cable that has moved with a pull, from two images.

    The grasped cable's colour is the colour of the cable pixel nearest `grasp` in `before`.
    The share is that of the other colour's pixels in `now` lying more than `radius` px from
    every pixel of that colour in `before`. A cable pulled free leaves the other cables where
    they lay, or slides them a little off its trivial crossings; a cable still entangled drags
    another along, and the share grows towards 1 with the pull. Cable of the grasped cable's
    own colour is not seen (a limitation with like-coloured cables).

    Parameters
    ----------
    before, now : numpy.ndarray
        RGB uint8 (H, W, 3): the image the move was chosen from, and one taken during it.
    grasp : (u, v)
        The grasp's pixel in `before`.
    radius : int
        Pixels a cable may shift without counting as moved (30 px is 2 cm at the default
        camera).
    exclude : numpy.ndarray, optional
        bool (H, W): pixels never taken as cable in `before` (the parked tools).
    min_pixels : int
        Fewer other-coloured pixels than this in `now` (none left, or hidden under the tools)
        gives 0.0: too few to tell.

    Returns
    -------
    float
        In [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> before = np.zeros((60, 120, 3), dtype=np.uint8)
    >>> before[10:13, 5:55] = (200, 30, 30)     # the red cable, grasped at its left end
    >>> before[40:44, 5:55] = (220, 220, 215)   # a white cable
    >>> now = before.copy(); now[10:13, 5:55] = 0; now[10:13, 60:110] = (200, 30, 30)
    >>> dragged_fraction(before, now, (6.0, 11.0))
    0.0
    >>> now[40:44, 5:55] = 0; now[40:44, 60:110] = (220, 220, 215)  # the white one came along
    >>> dragged_fraction(before, now, (6.0, 11.0))  # the half beyond 30 px of where it lay
    0.5
    """
    red_b, white_b = cable_colour_masks(before, exclude)
    grasped_red = nearest_is_red(red_b, white_b, grasp)
    if grasped_red is None:
        return 0.0
    red_n, white_n = cable_colour_masks(now)
    other_b, other_n = (white_b, white_n) if grasped_red else (red_b, red_n)
    total = int(other_n.sum())
    if total < min_pixels:
        return 0.0
    return float((other_n & ~_dilate(other_b, radius)).sum()) / total


def tool_mask(camera: Camera | None = None, dilate: int = 3) -> npt.NDArray[np.bool_]:
    """Where the robot's tools, parked at home, appear in the image: bool (H, W).

    This is the robot's knowledge of its own pose (kinematics), not of the cables: an empty
    scene with the robot is rendered and its bodies' pixels are taken, dilated by `dilate` px.
    """
    from knotgraph_sim._robot import Robot

    scene = Scene(camera=camera or Camera())
    try:
        before = p.getNumBodies(physicsClientId=scene.client)
        Robot(scene)
        seg = scene.render_segmentation()
    finally:
        scene.close()
    ids = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
    mask = ids >= before
    if dilate > 0:
        mask = _dilate(mask, dilate)
    return np.asarray(mask, dtype=bool)
