"""The networks (torch + torchvision; imported only through :mod:`knotgraph_sim.learned`).

- :class:`KeypointNet`: one ResNet trunk (``weights=None``) with a small feature-pyramid
  decoder and three heads: g1 (hold and pull heatmaps), g2 (right and left endpoint heatmaps)
  and h (the semi-disentangled classifier, from the pooled deepest features).
- :class:`GraspNet`: the LOKI-style crop network: a 200 x 200 crop (resized) around a coarse
  grasp point to the jaw angle (as ``cos 2 theta, sin 2 theta``) and the pixel offset to the
  grasp point.
"""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F  # noqa: N812
import torchvision
from torch import nn

from knotgraph.exceptions import InvalidActionError

__all__ = ["BACKBONES", "GraspNet", "KeypointNet", "gaussian_targets", "pad_to"]

BACKBONES = ("resnet34", "resnet18")
_CHANNELS = (64, 64, 128, 256, 512)


def _resnet(name: str) -> Any:
    if name == "resnet34":
        return torchvision.models.resnet34(weights=None)
    if name == "resnet18":
        return torchvision.models.resnet18(weights=None)
    raise InvalidActionError(f"backbone must be one of {BACKBONES}, not {name!r}")


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)
    )


def pad_to(x: torch.Tensor, multiple: int = 32) -> torch.Tensor:
    """Zero-pad an (B, C, H, W) batch at the bottom and right to a multiple of `multiple`."""
    h, w = x.shape[-2:]
    ph, pw = (-h) % multiple, (-w) % multiple
    if ph or pw:
        x = F.pad(x, (0, pw, 0, ph))
    return x


class KeypointNet(nn.Module):
    """ResNet trunk + FPN decoder to stride 2, heads g1 / g2 upsampled to the input size, and h.

    Parameters
    ----------
    backbone : {"resnet34", "resnet18"}
        The trunk (torchvision, random initialisation: ``weights=None``).
    width : int
        Channels of the decoder.
    """

    def __init__(self, backbone: str = "resnet34", width: int = 64) -> None:
        super().__init__()
        r = _resnet(backbone)
        self.stem = nn.Sequential(r.conv1, r.bn1, r.relu)
        self.pool = r.maxpool
        self.layers = nn.ModuleList([r.layer1, r.layer2, r.layer3, r.layer4])
        self.lateral = nn.ModuleList([nn.Conv2d(c, width, 1) for c in _CHANNELS])
        self.smooth = nn.ModuleList([_block(width, width) for _ in range(4)])
        self.g1 = nn.Conv2d(width, 2, 1)
        self.g2 = nn.Conv2d(width, 2, 1)
        self.h = nn.Sequential(nn.Dropout(0.2), nn.Linear(_CHANNELS[-1], 1))

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Return heatmap logits (B, 4, H, W) (hold, pull, right, left) and h's logit (B,).

        `x` is a normalised (B, 3, H, W) batch; it is padded to a multiple of 32 inside and the
        heatmaps are cropped back to (H, W).
        """
        h, w = x.shape[-2:]
        x = pad_to(x)
        feats = [self.stem(x)]
        y = self.pool(feats[0])
        for layer in self.layers:
            y = layer(y)
            feats.append(y)
        top = self.lateral[4](feats[4])
        for k in (3, 2, 1, 0):
            up = F.interpolate(top, size=feats[k].shape[-2:], mode="nearest")
            top = self.smooth[k](up + self.lateral[k](feats[k]))
        heat = torch.cat([self.g1(top), self.g2(top)], dim=1)
        heat = F.interpolate(heat, scale_factor=2.0, mode="bilinear", align_corners=False)
        logit = self.h(torch.flatten(F.adaptive_avg_pool2d(feats[4], 1), 1)).squeeze(1)
        return heat[..., :h, :w], logit


class GraspNet(nn.Module):
    """LOKI-style crop network: crop -> (cos 2 theta, sin 2 theta, du / 32, dv / 32).

    Uses the ResNet stem and its first two stages (stride 8), flattened so that the offset can
    depend on where in the crop the cable is.

    Parameters
    ----------
    backbone : {"resnet34", "resnet18"}
        Which ResNet's first stages to use.
    crop : int
        Input side (the 200 x 200 crop is resized to it); a multiple of 8.
    """

    def __init__(self, backbone: str = "resnet18", crop: int = 64) -> None:
        super().__init__()
        r = _resnet(backbone)
        self.crop = crop
        self.trunk = nn.Sequential(r.conv1, r.bn1, r.relu, r.maxpool, r.layer1, r.layer2)
        self.reduce = nn.Sequential(nn.Conv2d(128, 32, 1), nn.ReLU(inplace=True))
        side = crop // 8
        self.head = nn.Sequential(
            nn.Flatten(), nn.Linear(32 * side * side, 128), nn.ReLU(inplace=True), nn.Linear(128, 4)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, 3, crop, crop) normalised crops -> (B, 4)."""
        return self.head(self.reduce(self.trunk(x)))  # type: ignore[no-any-return]


def gaussian_targets(
    points: torch.Tensor, valid: torch.Tensor, height: int, width: int, sigma: float
) -> torch.Tensor:
    """Gaussian heatmap targets (peak 1) at `points` (B, K, 2) in pixels of a (height, width) map.

    Channels whose `valid` (B, K) is false are all zero.
    """
    vs = torch.arange(height, dtype=torch.float32).view(1, 1, height, 1)
    us = torch.arange(width, dtype=torch.float32).view(1, 1, 1, width)
    pu = points[..., 0].unsqueeze(-1).unsqueeze(-1)
    pv = points[..., 1].unsqueeze(-1).unsqueeze(-1)
    g = torch.exp(-((us - pu) ** 2 + (vs - pv) ** 2) / (2.0 * sigma * sigma))
    return g * valid.float().unsqueeze(-1).unsqueeze(-1)
