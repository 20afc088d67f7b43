"""A small fully convolutional network that finds the cable links an overhead camera sees.

Input: the graph camera's image at half size (432 x 288), standardised per image. Output at
the same size: a heatmap of visible link centres and each link axis's direction as
(cos 2a, sin 2a) (a line has no sense). The tracer (:mod:`._trace`) chains the detected links.
Labels come from the simulator (:func:`~._graph_data.visible_links`). torch is imported on
first use only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from knotgraph_sim._geometry import FloatArray
from knotgraph_sim.learned._graph_data import GraphSample

if TYPE_CHECKING:
    import torch

__all__ = ["DOWNSCALE", "LinkRecord", "detect_links", "link_net", "link_targets", "train_links"]

DOWNSCALE = 2
"""The network sees the image at 1 / DOWNSCALE of its size (a link ~8 px across)."""
SIGMA = 1.5
"""Target peak width (px at the network's scale)."""
PATCH = 128
"""Training patches (network px), centred near cable."""


def _standardise(image: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
    """(3, H/D, W/D) float32: area-averaged down, zero mean and unit spread per channel."""
    h, w = image.shape[0] // DOWNSCALE, image.shape[1] // DOWNSCALE
    f = np.asarray(image[: h * DOWNSCALE, : w * DOWNSCALE], dtype=np.float32)
    f = f.reshape(h, DOWNSCALE, w, DOWNSCALE, 3).mean(axis=(1, 3))
    f = (f - f.mean(axis=(0, 1))) / (f.std(axis=(0, 1)) + 1.0)
    return np.ascontiguousarray(f.transpose(2, 0, 1))


def link_targets(sample: GraphSample) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Training targets at the network's scale: heat (H, W) in [0, 1], axis (2, H, W)."""
    pts, angles = sample.visible_links()
    h, w = sample.image.shape[0] // DOWNSCALE, sample.image.shape[1] // DOWNSCALE
    heat = np.zeros((h, w), np.float32)
    axis = np.zeros((2, h, w), np.float32)
    yy, xx = np.mgrid[0:h, 0:w]
    for (u, v), a in zip(pts / DOWNSCALE, angles, strict=True):
        r0, r1 = max(int(v) - 5, 0), min(int(v) + 6, h)
        c0, c1 = max(int(u) - 5, 0), min(int(u) + 6, w)
        g = np.exp(-((xx[r0:r1, c0:c1] - u) ** 2 + (yy[r0:r1, c0:c1] - v) ** 2) / (2 * SIGMA**2))
        take = g > heat[r0:r1, c0:c1]
        heat[r0:r1, c0:c1] = np.where(take, g, heat[r0:r1, c0:c1])
        axis[0, r0:r1, c0:c1] = np.where(take, np.cos(2 * a), axis[0, r0:r1, c0:c1])
        axis[1, r0:r1, c0:c1] = np.where(take, np.sin(2 * a), axis[1, r0:r1, c0:c1])
    return heat, axis


def link_net() -> torch.nn.Module:
    """The network: two pooling levels and back (about 120 k weights)."""
    import torch
    from torch import nn

    def block(a: int, b: int) -> nn.Sequential:
        return nn.Sequential(
            nn.Conv2d(a, b, 3, padding=1), nn.ReLU(), nn.Conv2d(b, b, 3, padding=1), nn.ReLU()
        )

    class LinkNet(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.e1, self.e2, self.e3 = block(3, 16), block(16, 32), block(32, 48)
            self.d2, self.d1 = block(48 + 32, 32), block(32 + 16, 16)
            self.head = nn.Conv2d(16, 3, 1)
            self.pool = nn.MaxPool2d(2)

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            f1 = self.e1(x)
            f2 = self.e2(self.pool(f1))
            f3 = self.e3(self.pool(f2))
            up = nn.functional.interpolate
            g2 = self.d2(torch.cat([up(f3, size=f2.shape[2:]), f2], dim=1))
            g1 = self.d1(torch.cat([up(g2, size=f1.shape[2:]), f1], dim=1))
            return self.head(g1)  # type: ignore[no-any-return]

    torch.manual_seed(0)
    return LinkNet()


@dataclass(frozen=True)
class LinkRecord:
    """Per epoch: the training loss, and the validation heat loss."""

    losses: tuple[float, ...]
    val_losses: tuple[float, ...]
    best_epoch: int


def _patches(
    inputs: list[npt.NDArray[np.float32]],
    targets: list[tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]],
    rng: np.random.Generator,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    xs, ys = [], []
    for x, (heat, axis) in zip(inputs, targets, strict=True):
        h, w = heat.shape
        vv, uu = np.nonzero(heat > 0.5)
        if len(vv):
            k = int(rng.integers(len(vv)))
            cv, cu = (
                int(vv[k]) + int(rng.integers(-40, 41)),
                int(uu[k]) + int(rng.integers(-40, 41)),
            )
        else:
            cv, cu = h // 2, w // 2
        r0 = int(np.clip(cv - PATCH // 2, 0, h - PATCH))
        c0 = int(np.clip(cu - PATCH // 2, 0, w - PATCH))
        xs.append(x[:, r0 : r0 + PATCH, c0 : c0 + PATCH])
        ys.append(np.concatenate([heat[None], axis], axis=0)[:, r0 : r0 + PATCH, c0 : c0 + PATCH])
    return np.stack(xs), np.stack(ys)


def _loss(out: torch.Tensor, y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    import torch

    heat = y[:, 0]
    # Peaks are rare: weigh the pixels near a link up (as heatmap detectors do).
    weight = 1.0 + 20.0 * heat
    bce = torch.nn.functional.binary_cross_entropy_with_logits(out[:, 0], heat, weight=weight)
    near = (heat > 0.3).float()
    axis = ((torch.tanh(out[:, 1:]) - y[:, 1:]) ** 2).sum(dim=1)
    ax = (axis * near).sum() / (near.sum() + 1.0)
    return bce + 0.5 * ax, bce


def train_links(
    train: Sequence[GraphSample],
    val: Sequence[GraphSample],
    *,
    epochs: int = 30,
    seed: int = 0,
    threads: int = 1,
    lr: float = 2e-3,
    batch: int = 8,
    patches_per_image: int = 2,
) -> tuple[dict[str, torch.Tensor], LinkRecord]:
    """Train the link network on samples; return the best epoch's weights (by validation
    heat loss on whole images) and the record."""
    import torch

    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    inputs = [_standardise(s.image) for s in train]
    targets = [link_targets(s) for s in train]
    val_x = [torch.from_numpy(_standardise(s.image)[None]) for s in val]
    val_y = [
        torch.from_numpy(np.concatenate([h[None], a], axis=0)[None])
        for h, a in map(link_targets, val)
    ]
    net = link_net()
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, epochs)
    losses, val_losses = [], []
    best, best_state = np.inf, None
    for _ in range(epochs):
        net.train()
        total, count = 0.0, 0
        for _ in range(patches_per_image):
            order = rng.permutation(len(inputs))
            for start in range(0, len(order), batch):
                pick = order[start : start + batch]
                xb, yb = _patches([inputs[i] for i in pick], [targets[i] for i in pick], rng)
                if rng.random() < 0.5:
                    xb, yb = xb[..., ::-1].copy(), yb[..., ::-1].copy()
                    yb[:, 2] *= -1  # a mirror in u flips the axis angle: sin 2a changes sign
                loss, _ = _loss(net(torch.from_numpy(xb)), torch.from_numpy(yb))
                opt.zero_grad()
                loss.backward()  # type: ignore[no-untyped-call]
                opt.step()
                total += float(loss.detach()) * len(pick)
                count += len(pick)
        sched.step()
        losses.append(total / max(count, 1))
        net.eval()
        with torch.no_grad():
            vl = [float(_loss(net(x), y)[1]) for x, y in zip(val_x, val_y, strict=True)]
        val_losses.append(float(np.mean(vl)) if vl else 0.0)
        if val_losses[-1] < best:
            best = val_losses[-1]
            best_state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    assert best_state is not None
    return best_state, LinkRecord(tuple(losses), tuple(val_losses), int(np.argmin(val_losses)))


def detect_links(
    net: torch.nn.Module, image: npt.NDArray[np.uint8], *, threshold: float = 0.35
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Links in `image`: pixel centres (K, 2) as (u, v) at full size, axis angles (radians,
    as lines, in the image), and peak scores. Peaks are 3 x 3 local maxima above
    `threshold`, refined to sub-pixel by the heat's centroid around them."""
    import torch
    from scipy import ndimage

    with torch.no_grad():
        out = net(torch.from_numpy(_standardise(image)[None]))[0].numpy()
    heat = 1.0 / (1.0 + np.exp(-out[0].astype(np.float64)))
    peak = (heat == ndimage.maximum_filter(heat, size=3)) & (heat > threshold)
    vv, uu = np.nonzero(peak)
    pts, angles, scores = [], [], []
    for v, u in zip(vv, uu, strict=True):
        r0, r1 = max(v - 1, 0), min(v + 2, heat.shape[0])
        c0, c1 = max(u - 1, 0), min(u + 2, heat.shape[1])
        win = heat[r0:r1, c0:c1]
        gy, gx = np.mgrid[r0:r1, c0:c1]
        cu, cv = float((win * gx).sum() / win.sum()), float((win * gy).sum() / win.sum())
        c2, s2 = np.tanh(out[1, v, u]), np.tanh(out[2, v, u])
        pts.append(((cu + 0.5) * DOWNSCALE - 0.5, (cv + 0.5) * DOWNSCALE - 0.5))
        angles.append(0.5 * float(np.arctan2(s2, c2)))
        scores.append(float(heat[v, u]))
    return (
        np.asarray(pts, dtype=float).reshape(-1, 2),
        np.asarray(angles, dtype=float),
        np.asarray(scores, dtype=float),
    )
