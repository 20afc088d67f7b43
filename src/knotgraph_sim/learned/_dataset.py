"""The simulator-rendered, self-labelled perception dataset (no torch needed to generate it).

On-disk format (one directory per split)::

    DIR/
      DATACARD.md              what is in it, how it was made, the label definitions
      meta.json                the generation arguments and counts
      labels.jsonl             one JSON object per image (see LABEL_FIELDS), sorted by id
      images/640x480/ID.png    the rendered RGB image
      images/320x240/ID.png    area-downscaled copies (for training on a CPU)
      images/160x120/ID.png
      crops/ID_K.png           200 x 200 crops of the 640 x 480 image (grasp refinement)

Every pixel coordinate is ``[u, v]`` in the 640 x 480 image (u right, v down, pixel centres at
integers); at another resolution ``W x H`` a point maps to ``(u + 0.5) * W / 640 - 0.5``.
"""

from __future__ import annotations

import bisect
import io
import json
import logging
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

import knotgraph
from knotgraph import (
    CableExtraction,
    Configuration,
    KnotGraphError,
    NodeDeletion,
    PlannerState,
    leftmost_endpoint,
    plan_next_move,
    rightmost_endpoint,
)
from knotgraph._geometry import arc_lengths, jaw_angle
from knotgraph.exceptions import InvalidActionError, ResultsFileError
from knotgraph_sim._decision import Policy
from knotgraph_sim._executors import TaskFailure, make_executor
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._knots import jitter
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._primitives import END_INSET
from knotgraph_sim._robot import Robot
from knotgraph_sim._scene import Camera, Scene
from knotgraph_sim.learned._image import KEYPOINTS, RESOLUTIONS, crop
from knotgraph_sim.learned._render import RenderStyle, random_style, render_styled, resize_image

_log = logging.getLogger(__name__)

__all__ = [
    "LABEL_FIELDS",
    "TRAIN_KNOTS",
    "UNSEEN_KNOTS",
    "GenerateConfig",
    "generate_dataset",
    "label_scene",
    "load_labels",
    "make_sample",
]

TRAIN_KNOTS = ("carrick_bend", "sheet_bend", "square_knot", "two_cable_twist")
"""The two-cable Tier-1 catalogue knots: the only types trained on (as in the paper)."""
UNSEEN_KNOTS = ("overhand", "figure_eight", "three_cable_braid")
"""Catalogue knots never trained on (held out to test generalisation)."""

LABEL_FIELDS = {
    "id": "sample id; the image file is images/WxH/ID.png",
    "split": "the split name given to the generator",
    "knot": "catalogue knot name",
    "tier": "the paper's tier of the knot (0 = single-cable knots)",
    "variant": "'loose' or 'dense'",
    "knot_seed": "seed of the catalogue's smooth perturbation",
    "moves_before": "moves executed before the image was taken (see the card for who chose them)",
    "n_cables": "cables still in play (extracted cables left out)",
    "crossings": "crossings of the ground-truth configuration",
    "colours": "nominal colour per cable ('red' / 'white')",
    "keypoints": "{hold, pull, right, left}: [u, v] at 640 x 480, or null when undefined",
    "keypoints_xy": "the same points in workspace metres [x, y] (null when undefined)",
    "semi_disentangled": "whether v_r's cable is semi-disentangled (the classifier's target)",
    "move": "the planner's move with the Reidemeister move done: node_deletion / cable_extraction",
    "action": "that move's bimanual action tuples {right, left}: [x, y, theta, dx, dy, grasp]",
    "crops": "list of {file, kind, centre [u, v], offset [du, dv], angle}: the crop's centre in "
    "the 640 x 480 image, the offset (px) from it to the grasp point, the jaw angle "
    "(radians, workspace frame, modulo pi)",
    "grasps": "{hold, pull, right, left}: [[x, y, z], jaw angle] where that grasp closes "
    "(an end grasp 5 mm in from the tip), or null",
    "style": "the domain randomisation drawn for the image",
}


@dataclass(frozen=True)
class GenerateConfig:
    """Arguments of :func:`generate_dataset`.

    Attributes
    ----------
    out : str
        Output directory (created).
    count : int
        Number of images.
    knots : tuple of str
        Catalogue knot names, drawn uniformly.
    split : str
        Name stored in every label (``train``, ``val``, ``unseen`` ...).
    seed : int
        Base seed; sample ``i`` uses ``seed * 1_000_003 + i``.
    workers : int
        Parallel processes (with the Ray executor and no `address`: the local instance's CPUs).
    dense_fraction : float
        Fraction of layouts in the catalogue's dense variant.
    move_fraction : float
        Fraction of samples taken after 1-2 ground-truth planner moves (mid-episode states).
    randomise : float
        Strength of the domain randomisation (0 = nominal renders).
    extra_crops : int
        Crops at random cable points per image, besides the keypoint crops.
    progress : bool
        Show a tqdm progress bar.
    policy_checkpoint : str, optional
        A :class:`~knotgraph_sim.learned.LearnedPerception` checkpoint: the mid-episode moves are
        then chosen by its policy from the rendered image (and executed as the learned loop
        does), not by the planner, so the data shows the states a learned policy gets itself
        into, still labelled by the planner (one DAgger round). Needs torch (and the file on
        every worker node).
    executor : {"local", "ray"}
        Where each image is made: a local process pool, or a Ray task (see
        :func:`knotgraph_sim._executors.make_executor`).
    address : str, optional
        A Ray cluster to join (``executor="ray"`` only).
    retries : int
        Retries of an image whose task raises, whose worker dies or that overruns.
    task_timeout : float, optional
        Seconds one image may take.
    """

    out: str
    count: int
    knots: tuple[str, ...] = TRAIN_KNOTS
    split: str = "train"
    seed: int = 0
    workers: int = 1
    dense_fraction: float = 0.3
    move_fraction: float = 0.35
    randomise: float = 1.0
    extra_crops: int = 2
    progress: bool = True
    policy_checkpoint: str | None = None
    executor: str = "local"
    address: str | None = None
    retries: int = 2
    task_timeout: float | None = None


#: The settings an image is a function of (with its index and the code version): resuming into
#: a folder made with other values of these is refused.
SAMPLE_SETTINGS = (
    "knots",
    "split",
    "seed",
    "dense_fraction",
    "move_fraction",
    "randomise",
    "extra_crops",
    "policy_checkpoint",
)


# -- labels ----------------------------------------------------------------------------------


def _dense_lines(scene: Scene) -> list[tuple[str, FloatArray]]:
    from knotgraph_sim._geometry import resample_polyline

    return [(n, resample_polyline(line, 121)) for n, line in scene.centrelines().items()]


def _z_at(lines: list[tuple[str, FloatArray]], xy: Sequence[float], top: bool) -> float:
    """Height of the cable seen at `xy`: the highest point within 3 mm (`top`) or the nearest."""
    pts = np.concatenate([line for _, line in lines])
    d = np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1])
    if top:
        near = d < 0.003
        if near.any():
            return float(pts[near, 2].max())
    return float(pts[int(np.argmin(d)), 2])


def _tangent_angle(line: FloatArray, xy: Sequence[float] | FloatArray) -> tuple[float, int]:
    """Jaw angle (perpendicular to the cable, modulo pi) at the point of `line` nearest `xy`."""
    d = np.hypot(line[:, 0] - xy[0], line[:, 1] - xy[1])
    i = int(np.argmin(d))
    a, b = line[max(i - 2, 0)], line[min(i + 2, len(line) - 1)]
    return jaw_angle((float(b[0] - a[0]), float(b[1] - a[1]))), i


def _inset(line: FloatArray, end: int) -> FloatArray:
    """The point END_INSET along `line` from its end `end` (where an end grasp closes)."""
    pts = line if end == 0 else line[::-1]
    arc = arc_lengths(pts[:, :2].tolist())
    k = min(max(bisect.bisect_left(arc, END_INSET), 1), len(pts) - 1)
    t = (END_INSET - arc[k - 1]) / max(arc[k] - arc[k - 1], 1e-12)
    return np.asarray(pts[k - 1] + min(max(t, 0.0), 1.0) * (pts[k] - pts[k - 1]), dtype=float)


def label_scene(
    scene: Scene, config: Configuration, camera: Camera | None = None
) -> dict[str, Any]:
    """Labels of the current scene from its ground-truth configuration and the planner.

    Parameters
    ----------
    scene : Scene
        The scene (its centrelines give heights and tangents).
    config : Configuration
        Its ground-truth configuration (:class:`~knotgraph_sim.GroundTruthPerception`).
    camera : Camera, optional
        The camera the image was taken with (default: the scene's).

    Returns
    -------
    dict
        ``keypoints`` and ``keypoints_xy`` (hold, pull, right, left), ``semi_disentangled``,
        ``move``, ``action`` and ``grasps`` (per keypoint: grasp point [x, y, z] and jaw angle),
        as described in :data:`LABEL_FIELDS`.
    """
    cam = camera or scene.camera
    lines = _dense_lines(scene)
    by_name = dict(lines)
    right = rightmost_endpoint(config)
    left = leftmost_endpoint(config, besides=right.cable)
    semi = knotgraph.is_semi_disentangled(config, right.cable)
    state = PlannerState(reidemeister_done=True, termination_point=scene.workspace.p_term)
    move = plan_next_move(config, state=state)
    points: dict[str, tuple[float, float, float] | None] = dict.fromkeys(KEYPOINTS)
    grasps: dict[str, tuple[list[float], float] | None] = dict.fromkeys(KEYPOINTS)
    for key, ref in (("right", right), ("left", left)):
        line = by_name[ref.cable]
        tip = line[0] if ref.end == 0 else line[-1]
        points[key] = (float(tip[0]), float(tip[1]), float(tip[2]))
        g = _inset(line, ref.end)
        theta, _ = _tangent_angle(line, g[:2])
        grasps[key] = ([float(g[0]), float(g[1]), float(g[2])], theta)
    action_d: dict[str, list[float]] | None = None
    if isinstance(move, NodeDeletion) and move.action is not None:
        act = move.action
        right_holds = move.hold_arm == "right"
        hold_arm, pull_arm = (act.right, act.left) if right_holds else (act.left, act.right)
        z_hold = _z_at(lines, (hold_arm.x, hold_arm.y), top=True)
        pull_line = by_name[move.cable]
        i = int(np.argmin(np.hypot(pull_line[:, 0] - pull_arm.x, pull_line[:, 1] - pull_arm.y)))
        z_pull = float(pull_line[i, 2])
        points["hold"] = (hold_arm.x, hold_arm.y, z_hold)
        points["pull"] = (pull_arm.x, pull_arm.y, z_pull)
        grasps["hold"] = ([hold_arm.x, hold_arm.y, z_hold], hold_arm.theta)
        grasps["pull"] = ([pull_arm.x, pull_arm.y, z_pull], pull_arm.theta)
    if isinstance(move, NodeDeletion | CableExtraction) and move.action is not None:
        action_d = {
            side: [float(v) for v in getattr(move.action, side)] for side in ("right", "left")
        }
    pix: dict[str, list[float] | None] = {}
    xy: dict[str, list[float] | None] = {}
    for key, pt in points.items():
        if pt is None:
            pix[key] = None
            xy[key] = None
            continue
        u, v = cam.workspace_to_pixel(*pt)
        pix[key] = [round(u, 2), round(v, 2)]
        xy[key] = [round(pt[0], 5), round(pt[1], 5)]
    return {
        "keypoints": pix,
        "keypoints_xy": xy,
        "semi_disentangled": bool(semi),
        "move": move.kind,
        "action": action_d,
        "grasps": grasps,
        "crossings": config.crossing_count,
        "n_cables": len(config.cables),
    }


# -- one sample ------------------------------------------------------------------------------


def _random_layout(curves: list[FloatArray], rng: np.random.Generator) -> list[FloatArray]:
    """A dataset layout: +-0.5 rad and +-1.2 cm (wider than an episode's)."""
    return jitter(curves, rng, turn=0.5, shift=0.012)


def _colours(count: int, rng: np.random.Generator) -> list[str]:
    if rng.random() < 0.3:
        return ["white"] * count
    first = "red" if rng.random() < 0.5 else "white"
    other = "white" if first == "red" else "red"
    return [first if k % 2 == 0 else other for k in range(count)]


def _random_cable_points(scene: Scene, rng: np.random.Generator, count: int) -> list[list[float]]:
    """`count` random points [x, y, z, jaw angle] on the cables in play (ends avoided)."""
    lines = [line for _, line in _dense_lines(scene)]
    out = []
    for _ in range(count):
        line = lines[int(rng.integers(len(lines)))]
        i = int(rng.integers(6, len(line) - 6))
        theta, _ = _tangent_angle(line, line[i, :2])
        out.append([float(line[i, 0]), float(line[i, 1]), float(line[i, 2]), theta])
    return out


_PERCEPTIONS: dict[str, Any] = {}
"""Per process: checkpoint path -> its LearnedPerception (the checkpoint loaded once per worker)."""


def _premoves(scene: Scene, robot: Robot, count: int, checkpoint: str | None) -> int:
    """Execute up to `count` moves before the image is taken; return how many were made.

    :func:`~knotgraph_sim.learned.ground_truth_policy` chooses them, or (with `checkpoint`)
    :func:`~knotgraph_sim.learned.learned_policy` from the rendered image, each executed by
    :meth:`Episode.step <knotgraph_sim.Episode.step>` (refereed as in an episode; no
    between-move recoveries). They stop at the first move the ground truth cannot read, at
    ``"done"``, at a move that ends the episode, or when an arm is left wedged.
    """
    from knotgraph_sim._episode import Episode
    from knotgraph_sim._knots import KnotSpec
    from knotgraph_sim.learned._loop import ground_truth_policy, learned_policy

    policy: Policy = ground_truth_policy
    if checkpoint is not None:
        if checkpoint not in _PERCEPTIONS:
            from knotgraph_sim.learned._infer import LearnedPerception

            _PERCEPTIONS[checkpoint] = LearnedPerception(checkpoint)
        policy = learned_policy(_PERCEPTIONS[checkpoint])  # a fresh memory per scene
    spec = KnotSpec("dataset-scene", tuple(scene.centrelines().values()))
    episode = Episode(spec, budget=count, recover=False, decision_timeout=None)
    observation = episode.reset(scene=scene, robot=robot)
    while observation is not None:
        try:
            decision = policy(observation)
        except KnotGraphError:
            break  # a scene the ground truth cannot read ends the moves (labelled as it lies)
        if decision.kind == "done" or decision.action is None:
            break
        observation = episode.step(decision).observation
        if observation is not None and observation.robot.wedged:
            break
    episode.close()
    return episode.result.moves


def make_sample(index: int, cfg: GenerateConfig) -> tuple[dict[str, Any], FloatArray] | None:
    """Build one scene, render and label it; ``None`` when it cannot be labelled.

    Returns the label record (without crops) and the 640 x 480 image.
    """
    from knotgraph.catalog import get

    rng = np.random.default_rng(cfg.seed * 1_000_003 + index)
    name = cfg.knots[int(rng.integers(len(cfg.knots)))]
    entry = get(name)
    variant = "dense" if rng.random() < cfg.dense_fraction else "loose"
    knot_seed = int(rng.integers(1_000_000))
    curves = entry.curves(
        "dense" if variant == "dense" else "loose",
        seed=knot_seed,
        jitter=float(rng.uniform(0.0, 0.003)),
    )
    colours = _colours(len(curves), rng)
    scene = Scene()
    try:
        scene.lay_curves(_random_layout(curves, rng), colours)
        robot = Robot(scene)
        perception = GroundTruthPerception()
        moves_before = 0
        if rng.random() < cfg.move_fraction:
            moves_before = _premoves(scene, robot, int(rng.integers(1, 3)), cfg.policy_checkpoint)
        try:
            config = perception.observe(scene)
        except KnotGraphError:
            return None
        if not config.cables:
            return None
        style: RenderStyle = random_style(scene, rng, strength=cfg.randomise)
        labels = label_scene(scene, config, style.camera)
        img = render_styled(scene, style)
        labels["_cable_points"] = _random_cable_points(scene, rng, 8)
    finally:
        scene.close()
    record: dict[str, Any] = {
        "id": f"{index:06d}",
        "split": cfg.split,
        "knot": name,
        "tier": entry.tier,
        "variant": variant,
        "knot_seed": knot_seed,
        "moves_before": moves_before,
        "colours": colours,
        **labels,
        "style": style.to_dict(),
    }
    return record, img


def _crops_for(
    record: dict[str, Any], img: FloatArray, rng: np.random.Generator, extra: int, camera: Camera
) -> list[tuple[dict[str, Any], FloatArray]]:
    out: list[tuple[dict[str, Any], FloatArray]] = []
    wanted: list[tuple[str, list[float], float]] = []
    for key in KEYPOINTS:
        g = record["grasps"].get(key)
        if g is not None:
            wanted.append((key, g[0], g[1]))
    cable_pts = record.pop("_cable_points", [])
    for k in range(extra):
        if not cable_pts:
            break
        pt = cable_pts[int(rng.integers(len(cable_pts)))]
        wanted.append(("random", pt[:3], pt[3]))
        del k
    for k, (kind, xyz, theta) in enumerate(wanted):
        gu, gv = camera.workspace_to_pixel(*xyz)
        jitter = np.clip(rng.normal(0.0, 8.0, size=2), -24.0, 24.0)
        cu, cv = round(gu + jitter[0]), round(gv + jitter[1])
        piece = crop(img, (cu, cv))
        info = {
            "file": f"crops/{record['id']}_{k}.png",
            "kind": kind,
            "centre": [cu, cv],
            "offset": [round(gu - cu, 2), round(gv - cv, 2)],
            "angle": round(float(theta), 4),
        }
        out.append((info, piece))
    return out


def _png(array: FloatArray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(array).save(buffer, format="PNG")
    return buffer.getvalue()


def _worker(args: tuple[int, GenerateConfig]) -> tuple[dict[str, Any], dict[str, bytes]] | None:
    """One task of :func:`generate_dataset`: image `index`'s label record and its files.

    A pure function of (code version, the :data:`SAMPLE_SETTINGS` of `cfg`, index): it writes
    nothing, so it runs the same on any node; the files come back as ``{relative path: PNG
    bytes}`` and the driver writes them. ``None``: the draw could not be labelled.
    """
    index, cfg = args
    made = make_sample(index, cfg)
    if made is None:
        return None
    record, img = made
    files: dict[str, bytes] = {}
    for w, h in RESOLUTIONS:
        files[f"images/{w}x{h}/{record['id']}.png"] = _png(resize_image(img, w, h))
    rng = np.random.default_rng(cfg.seed * 7_919 + index)
    cam = Camera(
        centre=(record["style"]["camera"]["centre"][0], record["style"]["camera"]["centre"][1]),
        eye_height=record["style"]["camera"]["eye_height"],
    )
    crops = _crops_for(record, img, rng, cfg.extra_crops, cam)
    record["crops"] = []
    for info, piece in crops:
        files[info["file"]] = _png(piece)
        record["crops"].append(info)
    return record, files


def _record_files(record: dict[str, Any]) -> list[str]:
    """The files (relative to the dataset folder) that a label record names."""
    images = [f"images/{w}x{h}/{record['id']}.png" for w, h in RESOLUTIONS]
    return images + [str(c["file"]) for c in record.get("crops", [])]


def _read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The JSON objects of a file written line by line; a cut-short last line is left out."""
    if not path.exists():
        return []
    lines = path.read_text(encoding="utf-8").split("\n")
    out: list[dict[str, Any]] = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            value = json.loads(line)
        except json.JSONDecodeError as err:
            if number == len(lines):  # no newline after it: being written when the run stopped
                break
            raise ResultsFileError(f"{path}: line {number} is not a JSON record ({err})") from err
        if not isinstance(value, dict):
            raise ResultsFileError(f"{path}: line {number} is not a JSON object")
        out.append(value)
    return out


def _settings(cfg: GenerateConfig) -> dict[str, Any]:
    values = {k: getattr(cfg, k) for k in SAMPLE_SETTINGS}
    values["knots"] = list(cfg.knots)
    values["version"] = knotgraph.__version__
    return values


def _resume(root: Path, cfg: GenerateConfig) -> tuple[dict[int, dict[str, Any]], set[int]]:
    """What an earlier run into `root` finished: complete records by index, skipped indices.

    A record counts only when every file it names is there; one with a file missing (or a
    label line cut short) is made again.

    Raises
    ------
    knotgraph.exceptions.ResultsFileError
        `root` was made with other settings or another code version, or a line of its
        ``labels.jsonl`` / ``skipped.jsonl`` (other than a cut-short last one) is not a record.
    """
    meta_path = root / "meta.json"
    if meta_path.exists():
        try:
            earlier = json.loads(meta_path.read_text())["settings"]
        except (json.JSONDecodeError, KeyError, TypeError) as err:
            raise ResultsFileError(f"{meta_path} does not say how the dataset was made") from err
        mine = _settings(cfg)
        differ = sorted(k for k in mine if earlier.get(k) != mine[k])
        if differ:
            raise ResultsFileError(
                f"{root} was generated with other settings ({', '.join(differ)}): "
                "use another --out or the same settings to resume"
            )
    done: dict[int, dict[str, Any]] = {}
    for record in _read_jsonl(root / "labels.jsonl"):
        try:
            index = int(record["id"])
        except (KeyError, ValueError) as err:
            raise ResultsFileError(f"{root / 'labels.jsonl'}: a record without an id") from err
        if index < cfg.count and all((root / f).is_file() for f in _record_files(record)):
            done[index] = record
    skipped = {
        int(r["index"])
        for r in _read_jsonl(root / "skipped.jsonl")
        if isinstance(r.get("index"), int) and r["index"] < cfg.count
    }
    return done, skipped - set(done)


def _end_line(path: Path) -> None:
    """End a cut-short last line of `path` (if any), so the next record starts a line."""
    if path.exists() and path.stat().st_size > 0:
        with path.open("r+b") as fh:
            fh.seek(-1, os.SEEK_END)
            if fh.read(1) != b"\n":
                fh.write(b"\n")


def _write_atomic(path: Path, data: bytes) -> None:
    part = path.with_name(path.name + ".part")
    part.write_bytes(data)
    os.replace(part, path)


def _run_samples(
    runner: Any,
    todo: list[tuple[int, GenerateConfig]],
    root: Path,
    done: dict[int, dict[str, Any]],
    skipped: set[int],
    cfg: GenerateConfig,
) -> tuple[dict[int, str], bool]:
    """Make the images of `todo` with `runner`, each on disk as it arrives (files first, then
    its line in ``labels.jsonl``, or ``skipped.jsonl``); fills `done` and `skipped`. Returns the
    failed images' reasons and whether the run was interrupted (SIGINT)."""
    failed: dict[int, str] = {}
    ran = 0
    interrupted = False
    bar: Any = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc=f"generate {cfg.split}", unit="img")
    path = root / "labels.jsonl"
    for journal in (path, root / "skipped.jsonl"):
        _end_line(journal)
    with path.open("a", encoding="utf-8") as fh, (root / "skipped.jsonl").open("a") as sk:
        try:
            for (index, _), result in runner.run(_worker, todo):
                if isinstance(result, TaskFailure):
                    failed[index] = result.reason
                    _log.warning("generate: image %d failed: %s", index, result.reason)
                elif result is None:
                    skipped.add(index)
                    sk.write(json.dumps({"index": index}) + "\n")
                    sk.flush()
                else:
                    record, files = result
                    for name, data in files.items():
                        _write_atomic(root / name, data)
                    done[index] = record
                    fh.write(json.dumps(record, sort_keys=True) + "\n")
                    fh.flush()
                if bar is not None:
                    bar.update(1)
                ran += 1
                if ran % 100 == 0 or ran == len(todo):
                    _log.info("generate: %d of %d draws finished", ran, len(todo))
        except KeyboardInterrupt:
            # Stopped early (Ctrl-C / SIGINT): keep what was made and still write the card.
            interrupted = True
    if bar is not None:
        bar.close()
    for (index, _), reason in runner.retried:
        _log.warning("generate: image %d was tried again after it %s", index, reason)
    return failed, interrupted


def generate_dataset(cfg: GenerateConfig) -> Path:
    """Generate `cfg.count` samples into `cfg.out` (in parallel) and write the data card.

    Each image is one task of the executor `cfg.executor` (:func:`_worker`, a pure function of
    the code version, the settings and the index, so every executor makes the same files).
    As each finishes its files are written under `cfg.out` and its label line appended to
    ``labels.jsonl`` (a draw that cannot be labelled, to ``skipped.jsonl``), so a run that is
    stopped keeps what it made: generating again into the same folder with the same settings
    resumes, making only the images not there yet (or with a file missing) and skipping the
    draws already found unlabellable. At the end ``labels.jsonl`` is rewritten sorted by id.

    Samples that cannot be labelled (a scene the ground-truth perception cannot read, or no
    cable left after the moves) are skipped, so the directory may hold fewer than `count`. An
    image whose task fails on every attempt (see `retries`) is reported on stderr and listed
    in ``meta.json`` (``failed``); a resumed run tries it again. An interrupted run (SIGINT)
    keeps the samples made so far and still writes the data card.

    Returns
    -------
    pathlib.Path
        The label file.

    Raises
    ------
    knotgraph.exceptions.ResultsFileError
        `cfg.out` holds a dataset made with other settings or another code version.
    knotgraph.exceptions.InvalidActionError, knotgraph.exceptions.MissingDependencyError
        A bad executor setting, or the Ray executor without ray (see
        :func:`~knotgraph_sim._executors.make_executor`).
    """
    if cfg.count < 0 or cfg.workers < 1:
        raise InvalidActionError(
            f"generate: count must be >= 0 and workers >= 1, not {cfg.count}, {cfg.workers}"
        )
    runner = make_executor(
        cfg.executor,
        workers=cfg.workers,
        address=cfg.address,
        retries=cfg.retries,
        timeout=cfg.task_timeout,
    )
    root = Path(cfg.out)
    for w, h in RESOLUTIONS:
        (root / "images" / f"{w}x{h}").mkdir(parents=True, exist_ok=True)
    (root / "crops").mkdir(parents=True, exist_ok=True)
    done, skipped = _resume(root, cfg)
    t0 = time.perf_counter()
    config = {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(cfg).items()}
    meta: dict[str, Any] = {"config": config, "settings": _settings(cfg), "complete": False}
    (root / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    todo = [(i, cfg) for i in range(cfg.count) if i not in done and i not in skipped]
    if (done or skipped) and cfg.progress:
        _log.warning(
            "generate: resuming into %s: %d images kept, %d skipped draws, %d to make",
            root,
            len(done),
            len(skipped),
            len(todo),
        )
    _log.info("generate: %d images to make into %s", len(todo), root)
    failed, interrupted = _run_samples(runner, todo, root, done, skipped, cfg)
    records = [done[i] for i in sorted(done)]
    text = "".join(json.dumps(rec, sort_keys=True) + "\n" for rec in records)
    path = root / "labels.jsonl"
    _write_atomic(path, text.encode("utf-8"))
    seconds = time.perf_counter() - t0
    meta.update(
        {
            "images": len(records),
            "skipped": len(skipped),
            "failed": [{"index": i, "reason": failed[i]} for i in sorted(failed)],
            "crops": sum(len(r["crops"]) for r in records),
            "seconds": round(seconds, 1),
            "interrupted": interrupted,
            "complete": not interrupted and not failed,
        }
    )
    (root / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    (root / "DATACARD.md").write_text(_data_card(cfg, records, seconds))
    return path


def load_labels(root: str | Path) -> list[dict[str, Any]]:
    """Read a dataset's ``labels.jsonl`` (one dict per image)."""
    with (Path(root) / "labels.jsonl").open() as fh:
        records = [json.loads(line) for line in fh if line.strip()]
    return sorted(records, key=lambda r: str(r["id"]))


def _data_card(cfg: GenerateConfig, records: list[dict[str, Any]], seconds: float) -> str:
    by_knot: dict[str, int] = {}
    for r in records:
        by_knot[r["knot"]] = by_knot.get(r["knot"], 0) + 1
    semi = sum(r["semi_disentangled"] for r in records)
    moved = sum(r["moves_before"] > 0 for r in records)
    chooser = (
        f"the learned policy of `{cfg.policy_checkpoint}`"
        if cfg.policy_checkpoint
        else "the ground-truth planner"
    )
    rows = "\n".join(f"| {k} | {n} |" for k, n in sorted(by_knot.items()))
    fields = "\n".join(f"- `{k}`: {v}" for k, v in LABEL_FIELDS.items())
    return f"""# Data card: knotgraph_sim learned-perception dataset (split `{cfg.split}`)

Synthetic overhead RGB images of knotted cables rendered by the knotgraph_sim PyBullet scene
(ER_TINY_RENDERER, 640 x 480) and labelled automatically from the simulator's ground truth:
the cable centrelines are read into a knotgraph configuration (GroundTruthPerception) and the
IRON-MAN planner (`knotgraph.plan_next_move`) gives the keypoints. No human labels, no real
images, no downloaded data.

- Images: {len(records)} ({cfg.count - len(records)} of {cfg.count} draws not in it: unreadable
  scene, nothing left, or a failed task (see `meta.json`)),
  {sum(len(r["crops"]) for r in records)} crops; generated in {seconds:.0f} s (the last run)
  with {cfg.workers} {cfg.executor} worker(s), base seed {cfg.seed}.
- Knots (catalogue names, drawn uniformly; variant dense with p = {cfg.dense_fraction}):

| knot | images |
| --- | --- |
{rows}

- Semi-disentangled (v_r's cable): {semi} of {len(records)}. Mid-episode states (taken after
  1-2 moves executed by the simulated robot, chosen by {chooser}): {moved}.
- Domain randomisation (strength {cfg.randomise}): light direction, colour and coefficients;
  cable shades (red / white; both white with p = 0.3); stage tint; camera centre +-5 mm and
  height +-1.5 cm (labels projected with the jittered camera); Gaussian blur (p = 0.5, radius
  <= 1.5 px); gain / bias; pixel noise. Layouts rotated +-0.5 rad and shifted +-1.2 cm.

## Files
- `images/640x480/ID.png`, `images/320x240/ID.png`, `images/160x120/ID.png`: the same image
  (the smaller ones area-downscaled).
- `crops/ID_K.png`: 200 x 200 crops of the 640 x 480 image around a grasp point (jittered by
  N(0, 8 px), clipped to 24 px), one per defined keypoint plus {cfg.extra_crops} at random cable
  points.
- `labels.jsonl`: one JSON object per image, sorted by id, with the fields below.

## Label fields
{fields}

## Definitions
- v_r (`right`): the rightmost cable endpoint; v_l (`left`): the leftmost endpoint on another
  cable (the other end of the same cable when only one is left).
- `hold` / `pull`: the planner's Node Deletion at the first non-trivial crossing from v_r (with
  the opening Reidemeister move taken as done): hold at the crossing (top pass), pull on the
  target cable on the side of the crossing away from the free end, 2 cm along it or further,
  until at least 15 mm from the hold (`knotgraph`'s `PULL_GRASP_DISTANCE` and
  `MIN_GRASP_SPACING`). Null when v_r's cable is semi-disentangled (the planner would extract
  it).
- Pixel coordinates are at 640 x 480 (u right, v down); heights are taken into account in the
  projection (the camera is a pinhole at ~0.6 m).

## Known limits
- Rendered cables are chains of capsules with flat shading: much simpler than real images.
- Mid-episode states chosen by the planner are the states a good policy sees, not those a bad
  learned policy gets itself into (`policy_checkpoint` gives those, for one checkpoint).
- The robot's tools are visible at their home poses in every image.
"""
