"""Training and evaluation of the perception networks (torch; CPU by default)."""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import torch
import torch.nn.functional as F  # noqa: N812
from PIL import Image

from knotgraph.exceptions import InvalidActionError, SimulationError
from knotgraph_sim._scene import Camera
from knotgraph_sim.learned._dataset import load_labels
from knotgraph_sim.learned._image import FULL_ROI, KEYPOINTS, RESOLUTIONS, roi_input, to_input
from knotgraph_sim.learned._infer import (
    LearnedPerception,
    _to_batch,
    read_checkpoint,
    write_checkpoint_sha256,
)
from knotgraph_sim.learned._models import GraspNet, KeypointNet, gaussian_targets
from knotgraph_sim.learned._render import resize_image

__all__ = ["TrainConfig", "evaluate", "inference_benchmark", "train"]

AnyArray = npt.NDArray[Any]

SIGMA_640 = 8.0
"""Heatmap target sigma in pixels at 640 x 480 (scaled with the resolution)."""


@dataclass(frozen=True)
class TrainConfig:
    """Arguments of :func:`train`.

    Attributes
    ----------
    data : tuple of str
        Dataset directories to train on.
    out : str
        Output directory: ``checkpoint.pt`` (after every epoch), ``metrics.jsonl``, ``config.json``.
    val : tuple of str
        Dataset directories evaluated after every epoch (may be empty).
    resolution : (int, int)
        Network input (width, height); the stored 640/320/160 copies are used when they match
        (and `roi` is the full frame).
    roi : (int, int, int, int)
        Region of the 640 x 480 image the network sees, ``(u0, v0, u1, v1)``: the full frame,
        or :data:`WORKSPACE_ROI` (the workspace +- 1.5 cm, twice the detail per input pixel).
    epochs : int
        Passes over the training images.
    max_steps : int or None
        Stop after this many optimiser steps (for smoke tests).
    batch : int
        Images per step (and twice as many crops).
    lr : float
        Adam learning rate (cosine-decayed to 5 % over the run).
    backbone : {"resnet34", "resnet18"}
        ResNet trunk of both networks (random initialisation).
    width : int
        Decoder channels of the keypoint network.
    crop : int
        Side the 200 x 200 crops are resized to for the grasp network.
    pos_weight : float
        BCE weight of the positive (target) term of the heatmap loss.
    threads : int
        torch CPU threads.
    device : str
        ``"cpu"`` or ``"cuda"`` (``"auto"``: cuda when available).
    seed : int
        Seed of initialisation and batch order.
    fp16_checkpoint : bool
        Store the weights as float16 (half the size).
    progress : bool
        Show tqdm progress bars.
    init : str or None
        A checkpoint to start from (same backbone, width and crop) instead of random weights.
    warmup_steps : int
        Linear learning-rate warm-up over this many steps before the cosine decay (useful when
        fine-tuning from `init` with a fresh optimiser).
    keep_epochs : bool
        Also keep every epoch's checkpoint as ``checkpoint-eN.pt`` (to pick one on a
        validation split afterwards).

    stale : tuple of str
        More dataset directories trained on without their `stale_keys` labels (data labelled by
        an older planner, e.g. before Node Deletion pulls moved >= 15 mm from the hold).
    stale_keys : tuple of str
        The keypoints ignored in the `stale` directories.
    """

    data: tuple[str, ...]
    out: str
    val: tuple[str, ...] = ()
    resolution: tuple[int, int] = (160, 120)
    roi: tuple[int, int, int, int] = FULL_ROI
    epochs: int = 5
    max_steps: int | None = None
    batch: int = 8
    lr: float = 1e-3
    backbone: str = "resnet34"
    width: int = 64
    crop: int = 64
    pos_weight: float = 20.0
    threads: int = 1
    device: str = "cpu"
    seed: int = 0
    fp16_checkpoint: bool = True
    progress: bool = True
    init: str | None = None
    warmup_steps: int = 0
    keep_epochs: bool = False
    stale: tuple[str, ...] = ()
    stale_keys: tuple[str, ...] = ("pull",)


def _lr_factor(step: int, total: int, warmup: int) -> float:
    """Learning-rate multiplier: linear warm-up over `warmup` steps, then cosine to 5 %."""
    if warmup > 0 and step < warmup:
        return (step + 1) / warmup
    t = min((step - warmup) / max(total - warmup, 1), 1.0)
    return 0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * t))


def _device(name: str) -> str:
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise SimulationError("device cuda requested but torch sees no CUDA device")
    return name


def _load_image(
    root: Path, rec_id: str, size: tuple[int, int], roi: tuple[int, int, int, int]
) -> AnyArray:
    w, h = size
    if (w, h) in RESOLUTIONS and tuple(roi) == FULL_ROI:
        return np.asarray(Image.open(root / "images" / f"{w}x{h}" / f"{rec_id}.png").convert("RGB"))
    full = np.asarray(Image.open(root / "images" / "640x480" / f"{rec_id}.png").convert("RGB"))
    return roi_input(full, roi, size)


@dataclass
class _Arrays:
    images: AnyArray
    points: AnyArray
    valid: AnyArray
    semi: AnyArray
    crops: AnyArray
    crop_targets: AnyArray


def _load(
    dirs: tuple[str, ...],
    size: tuple[int, int],
    crop_side: int,
    roi: tuple[int, int, int, int] = FULL_ROI,
    stale: tuple[str, ...] = (),
    stale_keys: tuple[str, ...] = ("pull",),
) -> _Arrays:
    images, points, valid, semi, crops, targets = [], [], [], [], [], []
    for d in (*dirs, *stale):
        root = Path(d)
        ignored = stale_keys if d in stale else ()
        for rec in load_labels(root):
            images.append(_load_image(root, rec["id"], size, roi))
            pts = np.zeros((len(KEYPOINTS), 2), dtype=np.float32)
            ok = np.zeros(len(KEYPOINTS), dtype=bool)
            for k, key in enumerate(KEYPOINTS):
                p = rec["keypoints"].get(key)
                if p is not None and key not in ignored:
                    pts[k] = to_input(p, roi, size)
                    ok[k] = True
            points.append(pts)
            valid.append(ok)
            semi.append(float(rec["semi_disentangled"]))
            for c in rec.get("crops", []):
                piece = np.asarray(Image.open(root / c["file"]).convert("RGB"))
                crops.append(resize_image(piece, crop_side, crop_side))
                a = 2.0 * c["angle"]
                targets.append(
                    [math.cos(a), math.sin(a), c["offset"][0] / 32.0, c["offset"][1] / 32.0]
                )
    if not images:
        raise InvalidActionError(f"no images in {dirs}")
    return _Arrays(
        np.stack(images),
        np.stack(points),
        np.stack(valid),
        np.asarray(semi, dtype=np.float32),
        np.stack(crops) if crops else np.zeros((0, crop_side, crop_side, 3), np.uint8),
        np.asarray(targets, dtype=np.float32).reshape(-1, 4),
    )


def _losses(
    net: KeypointNet,
    gnet: GraspNet,
    data: _Arrays,
    idx: AnyArray,
    cidx: AnyArray,
    cfg: TrainConfig,
    device: str,
    rng: np.random.Generator,
) -> dict[str, torch.Tensor]:
    w, h = cfg.resolution
    imgs = data.images[idx].astype(np.float32)
    imgs *= rng.uniform(0.9, 1.1, size=(len(idx), 1, 1, 1)).astype(np.float32)
    x = _to_batch(list(np.clip(imgs, 0, 255)))
    heat, logit = net(x.to(device))
    pts = torch.from_numpy(data.points[idx])
    ok = torch.from_numpy(data.valid[idx])
    sigma = SIGMA_640 * w / (cfg.roi[2] - cfg.roi[0])
    target = gaussian_targets(pts, ok, h, w, sigma).to(device)
    per_pixel = F.binary_cross_entropy_with_logits(
        heat, target, pos_weight=torch.tensor(cfg.pos_weight, device=device), reduction="none"
    )
    mask = ok.float().to(device)[:, :, None, None]
    heat_loss = (per_pixel * mask).sum() / (mask.sum() * h * w).clamp(min=1.0) * 100.0
    cls_loss = F.binary_cross_entropy_with_logits(
        logit, torch.from_numpy(data.semi[idx]).to(device)
    )
    out: dict[str, torch.Tensor] = {"heat": heat_loss, "cls": cls_loss}
    if len(cidx):
        crops = _to_batch(list(data.crops[cidx]))
        pred = gnet(crops.to(device))
        tgt = torch.from_numpy(data.crop_targets[cidx]).to(device)
        out["angle"] = F.mse_loss(pred[:, :2], tgt[:, :2])
        out["offset"] = F.smooth_l1_loss(pred[:, 2:], tgt[:, 2:], beta=0.1)
    return out


def _networks(cfg: TrainConfig, device: str) -> tuple[KeypointNet, GraspNet]:
    """Both networks on `device`, from `cfg.init`'s weights when given."""
    net = KeypointNet(cfg.backbone, cfg.width).to(device)
    gnet = GraspNet(cfg.backbone, cfg.crop).to(device)
    if cfg.init is not None:
        blob = read_checkpoint(cfg.init, device)
        net.load_state_dict({k: v.float() for k, v in blob["keypoint"].items()})
        gnet.load_state_dict({k: v.float() for k, v in blob["grasp"].items()})
    return net, gnet


def _optimiser(
    cfg: TrainConfig, net: KeypointNet, gnet: GraspNet, total: int
) -> tuple[torch.optim.Adam, torch.optim.lr_scheduler.LambdaLR]:
    """Adam over both networks and its warm-up / decay schedule over `total` steps."""
    params = list(net.parameters()) + list(gnet.parameters())
    opt = torch.optim.Adam(params, lr=cfg.lr)
    warmup = min(cfg.warmup_steps, max(total - 1, 0))
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda s: _lr_factor(s, total, warmup))
    return opt, sched


def _epoch_record(
    epoch: int, step: int, seconds: float, batch: int, sums: dict[str, float], count: int
) -> dict[str, Any]:
    """One line of ``metrics.jsonl``: the epoch, its step, time, speed and mean losses."""
    return {
        "epoch": epoch + 1,
        "step": step,
        "seconds": round(seconds, 1),
        "images_per_second": round(step * batch / max(seconds, 1e-9), 2),
        "train_loss": {k: round(v / max(count, 1), 4) for k, v in sums.items()},
    }


def train(cfg: TrainConfig) -> dict[str, Any]:
    """Train both networks; write the checkpoint and metrics to `cfg.out`. Returns the last
    metrics record."""
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    device = _device(cfg.device)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(asdict(cfg), indent=2) + "\n")
    t_load = time.perf_counter()
    data = _load(cfg.data, cfg.resolution, cfg.crop, cfg.roi, cfg.stale, cfg.stale_keys)
    load_s = time.perf_counter() - t_load
    net, gnet = _networks(cfg, device)
    n = len(data.images)
    steps_per_epoch = max(1, math.ceil(n / cfg.batch))
    total = steps_per_epoch * cfg.epochs
    if cfg.max_steps is not None:
        total = min(total, cfg.max_steps)
    opt, sched = _optimiser(cfg, net, gnet, total)
    rng = np.random.default_rng(cfg.seed)
    bar: Any = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=total, desc="train", unit="step")
    step = 0
    last: dict[str, Any] = {}
    t0 = time.perf_counter()
    metrics_path = out / "metrics.jsonl"
    metrics_path.write_text("")
    for epoch in range(cfg.epochs):
        net.train()
        gnet.train()
        order = rng.permutation(n)
        sums: dict[str, float] = {}
        count = 0
        for s in range(steps_per_epoch):
            if step >= total:
                break
            idx = order[s * cfg.batch : (s + 1) * cfg.batch]
            if len(idx) < 2:
                continue
            cidx = (
                rng.integers(0, len(data.crops), size=2 * cfg.batch)
                if len(data.crops)
                else np.zeros(0, dtype=int)
            )
            parts = _losses(net, gnet, data, idx, cidx, cfg, device, rng)
            loss = sum(parts.values(), torch.zeros((), device=device))
            opt.zero_grad()
            loss.backward()  # type: ignore[no-untyped-call]
            opt.step()
            sched.step()
            step += 1
            count += 1
            for k, v in parts.items():
                sums[k] = sums.get(k, 0.0) + float(v.item())
            if bar is not None:
                bar.update(1)
                bar.set_postfix({k: f"{v / count:.3f}" for k, v in sums.items()})
        record = _epoch_record(epoch, step, time.perf_counter() - t0, cfg.batch, sums, count)
        _save(out / "checkpoint.pt", net, gnet, cfg, record)
        if cfg.keep_epochs:
            _save(out / f"checkpoint-e{epoch + 1}.pt", net, gnet, cfg, record)
        if cfg.val:
            record["val"] = evaluate(
                nets=(net.eval(), gnet.eval(), _net_config(cfg)), data=cfg.val, progress=False
            )
        with metrics_path.open("a") as fh:
            fh.write(json.dumps(record) + "\n")
        last = record
        if step >= total:
            break
    if bar is not None:
        bar.close()
    last["load_seconds"] = round(load_s, 1)
    last["train_images"] = n
    last["train_crops"] = len(data.crops)
    return last


def _net_config(cfg: TrainConfig) -> dict[str, Any]:
    return {
        "backbone": cfg.backbone,
        "width": cfg.width,
        "crop": cfg.crop,
        "resolution": list(cfg.resolution),
        "roi": list(cfg.roi),
        "sigma_640": SIGMA_640,
    }


def _save(
    path: Path, net: KeypointNet, gnet: GraspNet, cfg: TrainConfig, record: dict[str, Any]
) -> None:
    def sd(m: torch.nn.Module) -> dict[str, torch.Tensor]:
        return {
            k: (v.half() if cfg.fp16_checkpoint and v.is_floating_point() else v).cpu()
            for k, v in m.state_dict().items()
        }

    blob = {
        "format": 1,
        "config": _net_config(cfg),
        # Plain JSON types only (a Path or other object would make the file need a full,
        # code-running unpickle): every checkpoint loads with weights_only=True.
        "train_config": json.loads(json.dumps(asdict(cfg), default=str)),
        "keypoint": sd(net),
        "grasp": sd(gnet),
        "record": record,
    }
    torch.save(blob, str(path))
    write_checkpoint_sha256(path)


# -- evaluation -------------------------------------------------------------------------------


def _angle_error(a: float, b: float) -> float:
    d = abs(a - b) % math.pi
    return math.degrees(min(d, math.pi - d))


def evaluate(
    checkpoint: str | Path | None = None,
    *,
    data: tuple[str, ...] | list[str],
    nets: tuple[KeypointNet, GraspNet, dict[str, Any]] | None = None,
    device: str = "cpu",
    progress: bool = True,
) -> dict[str, Any]:
    """Keypoint errors (px at 640 x 480, PCK at 8 / 16 px), h's accuracy and grasp-net errors.

    Each directory in `data` is scored separately (keyed by its split name, plus the directory
    name when two share a split); a keypoint counts only where the label defines it. Errors are
    for the heatmap argmax (``raw``), after projection onto the cable mask (``snapped``, what
    the paper's PCK refers to) and for the refined grasp point against the labelled grasp point
    (``grasp``).
    """
    perception = LearnedPerception(checkpoint, nets=nets, device=device)
    results: dict[str, Any] = {}
    for d in data:
        root = Path(d)
        records = load_labels(root)
        errs: dict[str, dict[str, list[float]]] = {
            k: {"raw": [], "snapped": [], "grasp": []} for k in KEYPOINTS
        }
        angle_errs: list[float] = []
        correct = 0
        times: list[float] = []
        iterator: Any = records
        if progress:
            from tqdm import tqdm

            iterator = tqdm(records, desc=f"evaluate {root.name}", unit="img")
        for rec in iterator:
            img = np.asarray(Image.open(root / "images" / "640x480" / f"{rec['id']}.png"))
            pred = perception.predict(img)
            times.append(pred.timings["total"])
            correct += int(pred.semi_disentangled == bool(rec["semi_disentangled"]))
            cam = Camera(
                centre=(rec["style"]["camera"]["centre"][0], rec["style"]["camera"]["centre"][1]),
                eye_height=rec["style"]["camera"]["eye_height"],
            )
            for key in KEYPOINTS:
                lab = rec["keypoints"].get(key)
                if lab is None:
                    continue
                kp = pred.keypoints[key]
                errs[key]["raw"].append(math.dist(kp.raw, lab))
                errs[key]["snapped"].append(math.dist(kp.snapped, lab))
                g = rec["grasps"][key]
                gu, gv = cam.workspace_to_pixel(*g[0])
                errs[key]["grasp"].append(math.dist(kp.refined, (gu, gv)))
                angle_errs.append(_angle_error(kp.theta, g[1]))
        summary: dict[str, Any] = {"images": len(records)}
        for key in KEYPOINTS:
            e = errs[key]
            if not e["raw"]:
                continue
            sn = np.asarray(e["snapped"])
            summary[key] = {
                "n": len(sn),
                "median_raw_px": round(float(np.median(e["raw"])), 1),
                "median_px": round(float(np.median(sn)), 1),
                "mean_px": round(float(sn.mean()), 1),
                "pck8": round(float((sn <= 8).mean()), 3),
                "pck16": round(float((sn <= 16).mean()), 3),
                "median_grasp_px": round(float(np.median(e["grasp"])), 1),
            }
        semi_rate = float(np.mean([r["semi_disentangled"] for r in records])) if records else 0.0
        summary["classifier_accuracy"] = round(correct / max(len(records), 1), 3)
        summary["classifier_majority_baseline"] = round(max(semi_rate, 1 - semi_rate), 3)
        summary["grasp_angle_median_deg"] = (
            round(float(np.median(angle_errs)), 1) if angle_errs else None
        )
        summary["median_inference_ms"] = round(1000 * float(np.median(times)), 1) if times else None
        key = str(records[0]["split"]) if records else root.name
        if key in results:  # two directories of the same split: keep both
            key = f"{key} ({root.name})"
        results[key] = summary
    return results


def inference_benchmark(
    checkpoint: str | Path | None = None,
    *,
    nets: tuple[KeypointNet, GraspNet, dict[str, Any]] | None = None,
    image: AnyArray | None = None,
    repeats: int = 20,
    threads: int = 1,
) -> dict[str, float]:
    """Median wall time (ms) of all networks on one 640 x 480 image, per stage (by default a
    render of the built-in overhand scene: a flat frame is refused as unlike the training
    images)."""
    perception = LearnedPerception(checkpoint, nets=nets, threads=threads)
    img = image if image is not None else _overhand_render()
    perception.predict(img)
    runs = [perception.predict(img).timings for _ in range(repeats)]
    return {k: round(1000 * float(np.median([r[k] for r in runs])), 1) for k in runs[0]}


def _overhand_render() -> AnyArray:
    """The overhead camera's image of the built-in overhand scene, the tools parked."""
    from knotgraph_sim import Robot, Scene, builtin_knot

    scene = Scene()
    try:
        scene.lay_curves(list(builtin_knot("overhand").curves), ["red"])
        Robot(scene)
        return scene.render()
    finally:
        scene.close()
