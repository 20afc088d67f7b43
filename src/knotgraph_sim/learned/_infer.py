"""Learned perception from pixels only: keypoints, grasp refinement, the classifier, the move.

How it plugs into the closed loop
---------------------------------
:class:`~knotgraph_sim.GroundTruthPerception` returns a full :class:`knotgraph.Configuration`
and the planner derives the move from the graph. As in the paper, the learned perception does
not reconstruct the graph: its networks are trained to output the planner's *decisions*
(v_r, v_l, the hold and pull points of the planned Node Deletion, and whether v_r's cable is
semi-disentangled). :meth:`LearnedPerception.propose` turns them into the move the planner
would make, with the same action tuples as ``knotgraph``'s moves: a Reidemeister move first,
then a Cable Extraction when h says semi-disentangled, else a Node Deletion. It therefore does
not implement the :class:`~knotgraph_sim.Perception` protocol (``observe -> Configuration``);
it is a policy instead: :func:`knotgraph_sim.learned.learned_policy` wraps it and
:func:`knotgraph_sim.learned.run_policy_episode` runs it through the one closed loop.

Pixel rules between the networks and the move: keypoints lie within :data:`SNAP_RADIUS` of cable
in play and are projected onto it; the two keypoints of one move are kept apart
(:func:`separated_peaks`, :data:`SAME_SPOT`); :meth:`LearnedPerception.drags_other_cable` is
the extraction guard's test; :meth:`LearnedPerception.unchanged` and
:meth:`LearnedPerception.inset` serve the retry of an extraction that touched nothing.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import torch

from knotgraph import BimanualAction, Bounds
from knotgraph._geometry import wrap_jaw
from knotgraph.actions import (
    PULL_DISTANCE,
    Arm,
    Grip,
    MoveKind,
    cable_extraction_action,
    node_deletion_action,
    reidemeister_action,
)
from knotgraph.exceptions import CheckpointError, InvalidActionError
from knotgraph_sim._decision import Decision, pull_speed_of
from knotgraph_sim._primitives import END_INSET
from knotgraph_sim._scene import CABLE_RADIUS, Camera, Workspace
from knotgraph_sim.learned._image import FULL_ROI, KEYPOINTS, crop, from_input, roi_input
from knotgraph_sim.learned._models import GraspNet, KeypointNet
from knotgraph_sim.learned._ood import check_image
from knotgraph_sim.learned._render import (
    _dilate,
    cable_colour_masks,
    dragged_fraction,
    in_play_mask,
    nearest_is_red,
    resize_image,
    tool_mask,
)
from knotgraph_sim.learned._sensing import DRAG_RADIUS, DRAG_SHARE, unchanged

__all__ = [
    "Keypoint",
    "LearnedPerception",
    "Prediction",
    "Proposal",
    "load_checkpoint",
    "read_checkpoint",
    "separated_peaks",
]

AnyArray = npt.NDArray[Any]

SNAP_RADIUS = 40.0
"""Largest distance (px at 640 x 480) a keypoint is moved to land on the cable mask."""
MIN_ARM_SEPARATION = 0.025
"""Metres: a Cable Extraction pin closer than this to the grasp is dropped (the jaws would meet)."""
SAME_SPOT = 0.005
"""Metres: a Reidemeister move's two grasps closer than this are on one spot, and only the
right arm pulls. Set between the closest pair of Tier-0 opening grasps that executed without a
collision (7.7 mm) and the farthest that collided (3.1 mm), v3 at 178b003."""
MAX_OFFSET = 30.0
"""Largest grasp refinement offset accepted from the crop network (px at 640 x 480)."""
KEYPOINT_SEPARATION = 0.01
"""Metres kept between the two keypoints of one move, v_r and v_l or hold and pull (see
:func:`separated_peaks`): below the closest the labels come (endpoints 12 mm apart on
a tight overhand; the planner's pull >= 15 mm from its hold), above a few pixels of error."""
PAIRS = (("right", "left"), ("hold", "pull"))
"""The keypoints that are grasped together in one move."""
CENTRE_RADIUS = 6.0
"""Pixels: the mean-shift window that centres a refined grasp point on the cable mask."""


@dataclass(frozen=True)
class Keypoint:
    """One predicted keypoint, in pixels of the 640 x 480 image.

    Attributes
    ----------
    raw : (float, float)
        The heatmap argmax.
    snapped : (float, float)
        `raw` projected onto the in-play cable mask (unless a parked tool is nearer).
    refined : (float, float)
        The grasp point: `raw` on the nearest visible cable, moved by the crop network's
        offset and centred on the cable.
    theta : float
        The crop network's jaw angle (workspace frame, radians, in (-pi/2, pi/2]).
    score : float
        The heatmap's peak probability.
    """

    raw: tuple[float, float]
    snapped: tuple[float, float]
    refined: tuple[float, float]
    theta: float
    score: float


@dataclass(frozen=True)
class Prediction:
    """Everything the networks say about one image."""

    keypoints: dict[str, Keypoint]
    semi_probability: float
    cable_pixels: int
    """Cable-mask pixels inside the workspace (0 means nothing left to do)."""
    timings: dict[str, float] = field(default_factory=dict)
    mask: AnyArray | None = None
    """The in-play cable mask the keypoints were projected onto (bool (H, W))."""

    @property
    def semi_disentangled(self) -> bool:
        """Whether h classifies v_r's cable as semi-disentangled."""
        return self.semi_probability >= 0.5


@dataclass(frozen=True)
class Proposal:
    """The move proposed from a prediction: its kind and the bimanual action."""

    kind: str
    """``"reidemeister"``, ``"node_deletion"``, ``"cable_extraction"`` or ``"done"``."""
    action: BimanualAction | None
    prediction: Prediction
    idle: frozenset[str] = frozenset()
    """Arms that stay parked (a pin that would land on the grasp itself is dropped)."""
    hold_arm: Arm | None = None
    """A Node Deletion's holding arm (as the action builder placed it), else None."""

    def to_decision(self) -> Decision:
        """The simulator's :class:`~knotgraph_sim.Decision` for this proposal: no graph move,
        no ground-truth refinement (the grasp points are the crop network's), `hold_arm` as
        stated."""
        kind = MoveKind(self.kind)
        return Decision(
            kind,
            self.action,
            hold_arm=self.hold_arm,
            refine=False,
            idle=self.idle,
            pull_speed=pull_speed_of(kind),
        )


def _to_batch(images: list[AnyArray]) -> torch.Tensor:
    arr = np.stack(images).astype(np.float32) / 255.0 - 0.5
    return torch.from_numpy(arr).permute(0, 3, 1, 2).contiguous()


#: What a checkpoint's ``config`` must hold (see :func:`load_checkpoint`).
CONFIG_KEYS = ("backbone", "width", "crop", "resolution")


#: Suffix of the file next to a checkpoint that records its SHA-256 (``sha256sum`` format).
SHA256_SUFFIX = ".sha256"


def checkpoint_sha256(path: str | Path) -> str:
    """The SHA-256 of a checkpoint file, as lowercase hex.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "empty.pt"; _ = f.write_bytes(b"")
    >>> checkpoint_sha256(f)[:16]
    'e3b0c44298fc1c14'
    """
    import hashlib

    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_checkpoint_sha256(path: str | Path) -> Path:
    """Record `path`'s SHA-256 next to it (``PATH.sha256``, readable by ``sha256sum -c``)."""
    path = Path(path)
    record = path.with_name(path.name + SHA256_SUFFIX)
    record.write_text(f"{checkpoint_sha256(path)}  {path.name}\n", encoding="utf-8")
    return record


def _check_recorded_sha256(path: Path) -> None:
    record = path.with_name(path.name + SHA256_SUFFIX)
    if not record.is_file():
        return
    fields = record.read_text(encoding="utf-8").split()
    expected = fields[0].lower() if fields else ""
    if not re.fullmatch(r"[0-9a-f]{64}", expected):
        raise CheckpointError(f"checkpoint hash file {str(record)!r} holds no SHA-256")
    actual = checkpoint_sha256(path)
    if actual != expected:
        raise CheckpointError(
            f"checkpoint {str(path)!r} does not match the SHA-256 recorded in {record.name!r} "
            f"(file {actual[:12]}..., recorded {expected[:12]}...): it was changed or is "
            f"incomplete; download it again or delete the hash file if you changed it on purpose"
        )


def safe_load(path: str | Path, device: str = "cpu") -> dict[str, Any]:
    """A checkpoint file's top-level dict, read with ``torch.load(weights_only=True)``.

    The SHA-256 recorded next to it (``PATH.sha256``), where there is one, is checked first.
    Raises :class:`~knotgraph.exceptions.CheckpointError` for a file that is not weights-only,
    is corrupt or cut short, does not match its digest, or holds no dict.
    """
    import pickle

    if Path(path).is_file():
        _check_recorded_sha256(Path(path))
    try:
        blob = torch.load(str(path), map_location=device, weights_only=True)
    except pickle.UnpicklingError as err:
        first = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
        raise CheckpointError(
            f"checkpoint {str(path)!r} is not a weights-only file and was not loaded "
            f"(loading it would run code from the file): {first[:300]}"
        ) from err
    except OSError:
        raise
    except (RuntimeError, EOFError, ValueError, KeyError, AttributeError) as err:
        raise CheckpointError(
            f"checkpoint {str(path)!r} is corrupt or cut short: {type(err).__name__}: "
            f"{str(err)[:300]}"
        ) from err
    if not isinstance(blob, dict):
        raise CheckpointError(
            f"checkpoint {str(path)!r} holds a {type(blob).__name__}, not a checkpoint dict"
        )
    return blob


def read_checkpoint(path: str | Path, device: str = "cpu") -> dict[str, Any]:
    """The raw contents of a checkpoint file, read safely (``torch.load(weights_only=True)``).

    Only tensors and plain containers and scalars are unpickled: a file whose pickle would
    import or call anything (run code) is refused before any of it runs. Where a file
    ``PATH.sha256`` lies next to the checkpoint (as for the shipped
    ``models/learned-perception/resnet18-ws200x144.pt``, and for every checkpoint
    :func:`~knotgraph_sim.learned.train` writes), the file's SHA-256 is checked against it
    first.

    Parameters
    ----------
    path : str or Path
        The ``.pt`` file.
    device : str
        Where the tensors are mapped.

    Returns
    -------
    dict
        The checkpoint's top-level dict, with ``keypoint`` and ``grasp`` state dicts.

    Raises
    ------
    knotgraph.exceptions.CheckpointError
        The file is not weights-only, is corrupt or cut short, is not a dict holding the
        two state dicts, or does not match the SHA-256 recorded next to it.
    OSError
        The file cannot be opened.
    """
    blob = safe_load(path, device)
    for key in ("config", "keypoint", "grasp"):
        if not isinstance(blob.get(key), dict):
            raise CheckpointError(f"checkpoint {str(path)!r} has no {key!r} dict")
    missing = [k for k in CONFIG_KEYS if k not in blob["config"]]
    if missing:
        raise CheckpointError(f"checkpoint {str(path)!r}: its config lacks {missing}")
    return blob


def load_checkpoint(
    path: str | Path, device: str = "cpu"
) -> tuple[KeypointNet, GraspNet, dict[str, Any]]:
    """Load a checkpoint written by :func:`knotgraph_sim.learned.train`: both nets (eval mode)
    and its config dict.

    The file is read with :func:`read_checkpoint` (weights only: loading never runs code from
    the file); a file that is not weights-only raises
    :class:`~knotgraph.exceptions.CheckpointError`.
    """
    blob = read_checkpoint(path, device)
    cfg = blob["config"]
    net = KeypointNet(cfg["backbone"], cfg["width"])
    net.load_state_dict({k: v.float() for k, v in blob["keypoint"].items()})
    gnet = GraspNet(cfg["backbone"], cfg["crop"])
    gnet.load_state_dict({k: v.float() for k, v in blob["grasp"].items()})
    net.to(device).eval()
    gnet.to(device).eval()
    return net, gnet, cfg


def separated_peaks(heat: AnyArray, radius: float) -> dict[str, tuple[tuple[int, int], float]]:
    """Each heatmap's argmax ``((u, v), score)``, the keypoints of one move kept apart.

    Two grasps of one move (:data:`PAIRS`) on (nearly) one spot make the jaws meet, and the
    labels never put them closer than :data:`KEYPOINT_SEPARATION`; so where two argmaxes lie
    under `radius` apart, one of them is wrong, and the weaker takes its heatmap's best peak
    outside the disc of `radius` around the stronger.

    Parameters
    ----------
    heat : numpy.ndarray
        (4, H, W) heatmaps in :data:`~knotgraph_sim.learned.KEYPOINTS` order, values in [0, 1].
    radius : float
        The separation, in heatmap pixels.

    Returns
    -------
    dict
        keypoint -> ((u, v), peak value).

    Examples
    --------
    >>> import numpy as np
    >>> heat = np.zeros((4, 20, 30)); heat[:, 5, 5] = [0.9, 0.1, 0.8, 0.7]
    >>> heat[1, 15, 25] = 0.05  # pull's second peak, away from the hold
    >>> heat[3, 10, 20] = 0.3  # left's second peak, away from right
    >>> peaks = separated_peaks(heat, 4.0)
    >>> peaks["hold"][0], peaks["pull"][0], peaks["right"][0], peaks["left"][0]
    ((5, 5), (25, 15), (5, 5), (20, 10))
    """
    w = heat.shape[-1]
    peaks: dict[str, tuple[tuple[int, int], float]] = {}
    for k, key in enumerate(KEYPOINTS):
        idx = int(np.argmax(heat[k]))
        peaks[key] = ((idx % w, idx // w), float(heat[k].flat[idx]))
    ys, xs = np.mgrid[0 : heat.shape[-2], 0:w]
    for a, b in PAIRS:
        (ua, va), sa = peaks[a]
        (ub, vb), sb = peaks[b]
        if math.hypot(ua - ub, va - vb) >= radius:
            continue
        weak, strong = (a, (ub, vb)) if sa < sb else (b, (ua, va))
        far = np.hypot(xs - strong[0], ys - strong[1]) >= radius
        layer = np.where(far, heat[KEYPOINTS.index(weak)], -1.0)
        idx = int(np.argmax(layer))
        peaks[weak] = ((idx % w, idx // w), float(layer.flat[idx]))
    return peaks


class LearnedPerception:
    """Predict keypoints, grasps and the semi-disentangled flag from an RGB image.

    Parameters
    ----------
    checkpoint : str or Path, optional
        A checkpoint from ``python -m knotgraph_sim.learned train``.
    nets : (KeypointNet, GraspNet, dict), optional
        Already loaded networks and their config (instead of `checkpoint`).
    camera : Camera
        The nominal camera (pixel <-> workspace).
    workspace : Workspace
        The workspace (only cable pixels inside its bounds, +- 1.5 cm, count).
    device : str
        ``"cpu"`` or ``"cuda"``.
    threads : int
        torch CPU threads (1 is steadiest on a shared machine).
    exclude_tools : bool
        Leave the robot's parked tools (:func:`~knotgraph_sim.learned.tool_mask`) out of the
        cable mask.
    centre_grasps : bool
        After the crop network's offset, put the grasp point on the cable mask and centre it
        across the cable width.
    check_inputs : bool
        Check each image against the training renders first
        (:func:`~knotgraph_sim.learned._ood.check_image`): :meth:`predict` raises
        :class:`~knotgraph_sim.learned._ood.OutOfDistributionError` for an image unlike them
        (no cable, other colours, noise) instead of answering it.
    """

    def __init__(
        self,
        checkpoint: str | Path | None = None,
        *,
        nets: tuple[KeypointNet, GraspNet, dict[str, Any]] | None = None,
        camera: Camera | None = None,
        workspace: Workspace | None = None,
        device: str = "cpu",
        threads: int = 1,
        exclude_tools: bool = True,
        centre_grasps: bool = True,
        check_inputs: bool = True,
    ) -> None:
        torch.set_num_threads(threads)
        if nets is None:
            if checkpoint is None:
                raise InvalidActionError("LearnedPerception: give a checkpoint or nets")
            nets = load_checkpoint(checkpoint, device)
        self.net, self.grasp_net, self.config = nets
        self.device = device
        self.camera = camera or Camera()
        self.workspace = workspace or Workspace()
        self.resolution = (int(self.config["resolution"][0]), int(self.config["resolution"][1]))
        self.roi = tuple(int(x) for x in self.config.get("roi", FULL_ROI))
        self.exclude = tool_mask(self.camera) if exclude_tools else None
        self._tool_coords = (
            np.argwhere(self.exclude).astype(float)
            if self.exclude is not None
            else np.zeros((0, 2))
        )
        self.centre_grasps = centre_grasps
        self.check_inputs = check_inputs
        # KEYPOINT_SEPARATION in heatmap pixels (the camera and the input size are fixed).
        self._separation = (
            KEYPOINT_SEPARATION
            * self._pixels_per_metre()
            * self.resolution[0]
            / (self.roi[2] - self.roi[0])
        )

    # -- pixels -------------------------------------------------------------------------------

    def _workspace_mask(self, image: AnyArray) -> AnyArray:
        return in_play_mask(image, self.camera, self.workspace, self.exclude)

    def _near_cable(self, heat: AnyArray, mask: AnyArray) -> AnyArray:
        """`heat` with zeros farther than :data:`SNAP_RADIUS` from every in-play cable pixel.

        A keypoint is a point of a cable in play (an end hidden under a parked tool lies within
        a tool's width of the cable's visible part). Without this an end of an extracted cable
        whose tail hangs back out of the termination area can win v_r's argmax, and the jaws
        close on the same empty spot move after move. Unchanged when no cable is in play.
        """
        if not mask.any():
            return heat
        w, h = self.resolution
        small = roi_input(np.repeat(mask[..., None] * np.uint8(255), 3, axis=2), self.roi, (w, h))
        radius = max(1, round(SNAP_RADIUS * w / (self.roi[2] - self.roi[0])))
        near = _dilate(small[..., 0] > 0, radius)
        return np.where(near[None], heat, 0.0)

    @staticmethod
    def _nearest_cable(point: tuple[float, float], coords: AnyArray) -> tuple[float, float]:
        """`point` moved to the nearest cable pixel of `coords` within :data:`SNAP_RADIUS`."""
        if len(coords) == 0:
            return point
        d = np.hypot(coords[:, 1] - point[0], coords[:, 0] - point[1])
        i = int(np.argmin(d))
        if d[i] > SNAP_RADIUS:
            return point
        return (float(coords[i, 1]), float(coords[i, 0]))

    def _snap(
        self, point: tuple[float, float], nearest: tuple[float, float]
    ) -> tuple[float, float]:
        """The keypoint estimate: `nearest` (:meth:`_nearest_cable` of `point`), unless a
        parked tool is nearer to `point` than that cable pixel.

        The cable there may run under the tool, hidden (v_r often ends under the right tool),
        so the nearest visible cable pixel is no better an estimate than the network's own.
        (Grasps still start from visible cable: see :meth:`predict`.)
        """
        if nearest == point or not len(self._tool_coords):
            return nearest
        d_cable = math.dist(point, nearest)
        d_tool = np.hypot(self._tool_coords[:, 1] - point[0], self._tool_coords[:, 0] - point[1])
        return point if bool((d_tool < d_cable).any()) else nearest

    def _centre(self, point: tuple[float, float], coords: AnyArray) -> tuple[float, float]:
        """Put a grasp point on the cable mask and centre it across the cable (mean shift over
        the mask pixels within :data:`CENTRE_RADIUS`; near a tip this also moves it inward)."""
        if not self.centre_grasps or len(coords) == 0:
            return point
        p = np.asarray(self._nearest_cable(point, coords), dtype=float)
        for _ in range(2):
            near = np.hypot(coords[:, 1] - p[0], coords[:, 0] - p[1]) <= CENTRE_RADIUS
            if not near.any():
                break
            p = np.array([coords[near, 1].mean(), coords[near, 0].mean()])
        return (float(p[0]), float(p[1]))

    def _pixels_per_metre(self) -> float:
        """Image scale at the workspace centre (px of the 640 x 480 image per metre)."""
        cx, cy = self.workspace.w_c
        u0, _ = self.camera.workspace_to_pixel(cx, cy)
        u1, _ = self.camera.workspace_to_pixel(cx + 0.01, cy)
        return abs(u1 - u0) / 0.01

    def predict(self, image: AnyArray) -> Prediction:
        """Run all networks on one 640 x 480 RGB uint8 image.

        Raises
        ------
        OutOfDistributionError
            With `check_inputs`, the image is unlike the training renders.
        """
        t0 = time.perf_counter()
        if self.check_inputs:
            check_image(image, self.camera, self.workspace, tools=self.exclude).raise_if_unlike()
        w, h = self.resolution
        small = roi_input(image, self.roi, (w, h))
        with torch.inference_mode():
            heat, logit = self.net(_to_batch([small]).to(self.device))
        heat = torch.sigmoid(heat[0]).cpu().numpy()
        semi = float(torch.sigmoid(logit[0]).item())
        t1 = time.perf_counter()
        mask = self._workspace_mask(image)
        coords = np.argwhere(mask).astype(float)
        peaks = separated_peaks(self._near_cable(heat, mask), self._separation)
        raw = {key: from_input(uv, self.roi, (w, h)) for key, (uv, _) in peaks.items()}
        scores = {key: score for key, (_, score) in peaks.items()}
        # Grasps start from visible cable (a hidden end under a parked tool cannot be grasped
        # where it is estimated to lie); the estimate may stay by the tool.
        base = {key: self._nearest_cable(pt, coords) for key, pt in raw.items()}
        snapped = {key: self._snap(pt, base[key]) for key, pt in raw.items()}
        t2 = time.perf_counter()
        size = int(self.config["crop"])
        crops = [
            resize_image(crop(image, (round(pt[0]), round(pt[1]))), size, size)
            for pt in base.values()
        ]
        with torch.inference_mode():
            out = self.grasp_net(_to_batch(crops).to(self.device)).cpu().numpy()
        t3 = time.perf_counter()
        keypoints = {}
        for k, key in enumerate(KEYPOINTS):
            c2, s2, du, dv = (float(x) for x in out[k])
            theta = 0.5 * math.atan2(s2, c2)
            off = np.array([du, dv]) * 32.0
            norm = float(np.hypot(*off))
            if norm > MAX_OFFSET:
                off *= MAX_OFFSET / norm
            su, sv = base[key]
            cu, cv = round(su), round(sv)
            refined = self._centre((cu + float(off[0]), cv + float(off[1])), coords)
            keypoints[key] = Keypoint(raw[key], snapped[key], refined, wrap_jaw(theta), scores[key])
        timings = {
            "keypoint_net": t1 - t0,
            "mask_and_argmax": t2 - t1,
            "grasp_net": t3 - t2,
            "total": t3 - t0,
        }
        return Prediction(keypoints, semi, int(mask.sum()), timings, mask)

    def unchanged(self, before: AnyArray, after: AnyArray) -> bool:
        """Whether two in-play masks show the same scene (:func:`._sensing.unchanged`)."""
        return unchanged(before, after)

    def inset(
        self, point: tuple[float, float], mask: AnyArray, depth: int = 1
    ) -> tuple[float, float]:
        """`point` moved along the cable away from a visible tip by `depth` x ``END_INSET``
        (5 mm: as far in as LOKI keeps the ground truth's endpoint grasps).

        The in-play pixels on a ring of that radius around `point` lie on one side of it
        when `point` is at a tip; their mean is the inset point. Away from a tip the ring
        crosses the cable on both sides and `point` stays.
        """
        radius = depth * END_INSET * self._pixels_per_metre()
        coords = np.argwhere(mask).astype(float)
        d = np.hypot(coords[:, 1] - point[0], coords[:, 0] - point[1])
        ring = coords[np.abs(d - radius) <= 1.5]
        if not len(ring):
            return point
        v, u = ring.mean(axis=0)
        return (float(u), float(v)) if math.dist((u, v), point) > radius / 2 else point

    def drags_other_cable(
        self, before: AnyArray, now: AnyArray, grasp: tuple[float, float]
    ) -> bool:
        """Whether a pull from `grasp` is dragging another cable along, from pixels only.

        True when at least :data:`DRAG_SHARE` of the other-coloured cable in `now` lies more
        than :data:`DRAG_RADIUS` from where that colour lay in `before` (see
        :func:`~knotgraph_sim.learned.dragged_fraction`): the pulled cable is still entangled.
        """
        radius = max(1, round(DRAG_RADIUS * self._pixels_per_metre()))
        share = dragged_fraction(before, now, grasp, radius=radius, exclude=self.exclude)
        return share >= DRAG_SHARE

    # -- the move -----------------------------------------------------------------------------

    def _xy(self, point: tuple[float, float]) -> tuple[float, float]:
        return self.camera.pixel_to_workspace(point[0], point[1], z=CABLE_RADIUS)

    def propose(
        self,
        image: AnyArray,
        *,
        reidemeister_done: bool,
        termination_point: tuple[float, float] | None = None,
        min_cable_pixels: int = 300,
        allow_extraction: bool = True,
        inset_depth: int = 0,
        prediction: Prediction | None = None,
    ) -> Proposal:
        """The IRON-MAN move from the image's keypoints (see the module notes).

        Parameters
        ----------
        image : numpy.ndarray
            640 x 480 RGB uint8.
        reidemeister_done : bool
            Whether the opening Reidemeister move has been made.
        termination_point : (x, y), optional
            Where Cable Extraction pulls to (default: the workspace's ``p_term``).
        min_cable_pixels : int
            Fewer cable-mask pixels in the workspace than this means ``"done"``.
        allow_extraction : bool
            False: a Node Deletion even where h says semi-disentangled (after an extraction
            that :meth:`drags_other_cable` stopped).
        inset_depth : int
            Move a Cable Extraction's grasp this many ``END_INSET`` (5 mm) in from the cable's
            tip (:meth:`inset`): a retry after an extraction that touched nothing.
        prediction : Prediction, optional
            :meth:`predict` of `image`, when the caller already has it (not run again).
        """
        pred = prediction if prediction is not None else self.predict(image)
        if pred.cable_pixels < min_cable_pixels:
            return Proposal("done", None, pred)
        kp = pred.keypoints
        r_xy, l_xy = self._xy(kp["right"].refined), self._xy(kp["left"].refined)
        if not reidemeister_done:
            action = reidemeister_action(
                Grip(*r_xy, kp["right"].theta), Grip(*l_xy, kp["left"].theta), self.bounds
            )
            # Both grasps on one spot (refinement can bring separated peaks back together on
            # one end of a tight knot): the jaws would meet; the right arm pulls alone.
            apart = math.dist(r_xy, l_xy) >= SAME_SPOT
            idle = frozenset() if apart else frozenset({"left"})
            return Proposal("reidemeister", action, pred, idle)
        if pred.semi_disentangled and allow_extraction:
            term = termination_point or self.workspace.p_term
            if inset_depth > 0:
                mask = pred.mask if pred.mask is not None else self._workspace_mask(image)
                r_xy = self._xy(self.inset(kp["right"].refined, mask, inset_depth))
            action = cable_extraction_action(
                Grip(*r_xy, kp["right"].theta), term, Grip(*l_xy, kp["left"].theta)
            )
            # The pin goes on v_l only where v_l is seen to be another cable (the other colour):
            # a pin on the pulled cable's own other end (the last cable, or one colour) holds
            # it back, and the pull stops for tension. Both points on (nearly) one spot: the
            # jaws would meet. Otherwise the left arm stays parked, as the planner's lone cable.
            apart = math.dist(r_xy, l_xy) >= MIN_ARM_SEPARATION
            other = self._colours_differ(image, kp["right"].refined, kp["left"].refined)
            idle = frozenset() if apart and other else frozenset({"left"})
            return Proposal("cable_extraction", action, pred, idle)
        h_xy, p_xy = self._xy(kp["hold"].refined), self._xy(kp["pull"].refined)
        # Hold and pull on one spot (the heatmaps keep them apart, refinement may not): the
        # pull has no direction, and the move is the old zero pull (length 0).
        length = PULL_DISTANCE if math.dist(h_xy, p_xy) > 0.0 else 0.0
        nd = node_deletion_action(
            Grip(*h_xy, kp["hold"].theta),
            Grip(*p_xy, kp["pull"].theta),
            length,
            fallback=(1.0, 0.0),
        )
        return Proposal("node_deletion", nd.action, pred, hold_arm=nd.hold_arm)

    def _colours_differ(
        self, image: AnyArray, a: tuple[float, float], b: tuple[float, float]
    ) -> bool:
        """Whether the cable pixels nearest pixels `a` and `b` are of different colours (red /
        white): then they are of different cables."""
        red, white = cable_colour_masks(image, self.exclude)
        first = nearest_is_red(red, white, a)
        return first is not None and first != nearest_is_red(red, white, b)

    @property
    def bounds(self) -> Bounds:
        """The workspace bounds the actions are built for."""
        return self.workspace.bounds
