"""Which strand lies on top at a crossing: a small network on a crop of the image.

The crop is canonical: centred on the crossing, rotated so that strand *a* runs along its
rows, and mirrored so that strand *b* leaves towards the top (seen from above, a mirror image
keeps the upper strand upper). The network answers "is strand a the upper one?". Grey levels
are standardised per crop, so nothing depends on the cables' colours. torch is imported on
first use only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from knotgraph.exceptions import CheckpointError, InvalidArgumentError
from knotgraph_sim._scene import Camera
from knotgraph_sim.learned._graph_data import GraphSample

if TYPE_CHECKING:
    import torch

__all__ = [
    "CROP",
    "OverUnder",
    "crossing_crop",
    "crossing_examples",
    "grey_image",
    "over_under_net",
    "train_over_under",
]

CROP = 40
"""Crop side in pixels (12 mm at the graph camera's 0.3 mm/px: about 2.4 cable widths)."""

FloatImage = npt.NDArray[np.float32]


def grey_image(image: npt.NDArray[np.uint8]) -> FloatImage:
    """The mean of the colour channels, float32 (H, W): what the crops are cut from."""
    return np.asarray(np.asarray(image, dtype=np.float32).mean(axis=2), dtype=np.float32)


def crossing_crop(
    grey: FloatImage,
    camera: Camera,
    xy: tuple[float, float],
    direction_a: float,
    direction_b: float,
    *,
    turn: bool = False,
) -> FloatImage:
    """The canonical grey crop at a crossing: float32 (CROP, CROP), standardised.

    Parameters
    ----------
    grey : numpy.ndarray
        The image's :func:`grey_image`, taken with `camera`.
    camera : Camera
        Its camera.
    xy : (float, float)
        The crossing (workspace metres).
    direction_a, direction_b : float
        The two strands' directions there (radians in the workspace plane; as lines, so
        either sense).
    turn : bool
        Rotate the crop half a turn (strand a's other sense): the same crossing, seen the
        other way round.
    """
    u, v = camera.workspace_to_pixel(*xy)
    # Workspace y is up in the image and pixel v down: a direction theta is (cos, -sin).
    ta = direction_a + (math.pi if turn else 0.0)
    ax = np.array([math.cos(ta), -math.sin(ta)])
    ay = np.array([-ax[1], ax[0]])  # a quarter turn from ax in the image
    bx = np.array([math.cos(direction_b), -math.sin(direction_b)])
    if float(bx @ ay) * float(bx @ ax) < 0:  # b leaves towards -ay (as a line): mirror
        ay = -ay
    r = (np.arange(CROP) - (CROP - 1) / 2.0).astype(float)
    gy, gx = np.meshgrid(r, r, indexing="ij")
    pu = u + gx * ax[0] + gy * ay[0]
    pv = v + gx * ax[1] + gy * ay[1]
    crop = ndimage.map_coordinates(grey, [pv, pu], order=1, mode="nearest").astype(np.float32)
    crop -= crop.mean()
    crop /= crop.std() + 1.0
    return np.asarray(crop, dtype=np.float32)


def crossing_examples(
    sample: GraphSample,
    rng: np.random.Generator,
    jitters: int = 2,
    *,
    shift: float = 1.5,
    turn: float = 8.0,
) -> tuple[FloatImage, npt.NDArray[np.uint8]]:
    """Labelled crops of a sample's true crossings: (N, CROP, CROP) and labels (1 = a upper).

    Each crossing gives both orders (upper strand as a, label 1; lower as a, label 0), each
    `jitters` times with the crossing moved by up to `shift` px each way and the directions
    turned by up to `turn` degrees (what tracing gets wrong), and half-turned at random.
    """
    crops, labels = [], []
    scale = sample.camera.metres_per_pixel
    grey = grey_image(sample.image)
    for crossing in sample.crossings:
        for label in (1, 0):
            da, db = crossing.directions if label else crossing.directions[::-1]
            for _ in range(jitters):
                moved = rng.uniform(-shift, shift, size=2) * scale
                xy = (crossing.xy[0] + moved[0], crossing.xy[1] + moved[1])
                turned = np.radians(rng.uniform(-turn, turn, size=2))
                crops.append(
                    crossing_crop(
                        grey,
                        sample.camera,
                        xy,
                        da + turned[0],
                        db + turned[1],
                        turn=bool(rng.random() < 0.5),
                    )
                )
                labels.append(label)
    if not crops:
        return np.zeros((0, CROP, CROP), np.float32), np.zeros(0, np.uint8)
    return np.stack(crops), np.asarray(labels, dtype=np.uint8)


def over_under_net() -> torch.nn.Module:
    """The network: three conv / pool levels and two dense layers (about 90 k weights)."""
    import torch
    from torch import nn

    torch.manual_seed(0)
    return nn.Sequential(
        nn.Conv2d(1, 16, 3, padding=1),
        nn.ReLU(),
        nn.MaxPool2d(2),  # 20
        nn.Conv2d(16, 32, 3, padding=1),
        nn.ReLU(),
        nn.MaxPool2d(2),  # 10
        nn.Conv2d(32, 48, 3, padding=1),
        nn.ReLU(),
        nn.MaxPool2d(2),  # 5
        nn.Flatten(),
        nn.Linear(48 * 5 * 5, 64),
        nn.ReLU(),
        nn.Linear(64, 1),
    )


@dataclass(frozen=True)
class TrainRecord:
    """What :func:`train_over_under` measured: per epoch, training loss, validation accuracy."""

    losses: tuple[float, ...]
    val_accuracy: tuple[float, ...]
    best_epoch: int


def train_over_under(
    train: tuple[FloatImage, npt.NDArray[np.uint8]],
    val: tuple[FloatImage, npt.NDArray[np.uint8]],
    *,
    epochs: int = 12,
    seed: int = 0,
    threads: int = 1,
    lr: float = 2e-3,
    batch: int = 128,
) -> tuple[dict[str, torch.Tensor], TrainRecord]:
    """Train the over/under network on labelled crops; return the weights of the epoch with
    the best accuracy on `val` (ties: the earliest) and the record."""
    import torch

    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = over_under_net()
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    x = torch.from_numpy(np.ascontiguousarray(train[0][:, None]))
    y = torch.from_numpy(train[1].astype(np.float32))
    vx = torch.from_numpy(np.ascontiguousarray(val[0][:, None]))
    vy = val[1].astype(bool)
    losses, accs = [], []
    best, best_state = -1.0, None
    for _ in range(epochs):
        net.train()
        order = rng.permutation(len(x))
        total = 0.0
        for start in range(0, len(order), batch):
            idx = torch.from_numpy(order[start : start + batch])
            xb = x[idx]
            if rng.random() < 0.5:  # mirror across strand a (as a half-turn would do)
                xb = torch.flip(xb, dims=(3,))
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net(xb).squeeze(1), y[idx])
            opt.zero_grad()
            loss.backward()  # type: ignore[no-untyped-call]
            opt.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(x))
        net.eval()
        with torch.no_grad():
            pred = net(vx).squeeze(1).numpy() > 0
        accs.append(float((pred == vy).mean()) if len(vy) else 0.0)
        if accs[-1] > best:
            best = accs[-1]
            best_state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    assert best_state is not None
    return best_state, TrainRecord(tuple(losses), tuple(accs), int(np.argmax(accs)))


class OverUnder:
    """The trained over/under classifier: :meth:`upper` says which strand is on top.

    Made from weights with :meth:`from_state` (a graph-perception checkpoint holds them).
    """

    def __init__(self, net: torch.nn.Module) -> None:
        import torch

        self._net = net
        self._net.eval()
        self._torch = torch

    @classmethod
    def from_state(cls, state: dict[str, torch.Tensor]) -> OverUnder:
        """The classifier with weights `state` (from :func:`train_over_under`)."""
        net = over_under_net()
        try:
            net.load_state_dict(state)
        except (RuntimeError, KeyError) as err:
            raise CheckpointError(f"over/under weights do not fit the network: {err}") from err
        return cls(net)

    def __repr__(self) -> str:
        return f"OverUnder({sum(p.numel() for p in self._net.parameters())} weights)"

    def probabilities(self, crops: Sequence[FloatImage] | FloatImage) -> npt.NDArray[np.float64]:
        """P(strand a is upper) for canonical crops (N, CROP, CROP)."""
        arr = np.asarray(crops, dtype=np.float32)
        if arr.ndim != 3 or arr.shape[1:] != (CROP, CROP):
            raise InvalidArgumentError(f"crops must be (N, {CROP}, {CROP}), not {arr.shape}")
        if not len(arr):
            return np.zeros(0)
        with self._torch.no_grad():
            logits = self._net(self._torch.from_numpy(arr[:, None])).squeeze(1).numpy()
        return np.asarray(1.0 / (1.0 + np.exp(-logits.astype(np.float64))))

    def upper(
        self,
        grey: FloatImage,
        camera: Camera,
        xy: tuple[float, float],
        direction_a: float,
        direction_b: float,
    ) -> float:
        """P(strand a lies over strand b) at `xy` in the image whose :func:`grey_image` is
        `grey`: the mean over the crop both ways round, with a and b each way (P(a over b)
        and 1 - P(b over a))."""
        crops = [
            crossing_crop(grey, camera, xy, da, db, turn=turn)
            for da, db in ((direction_a, direction_b), (direction_b, direction_a))
            for turn in (False, True)
        ]
        p = self.probabilities(np.stack(crops))
        return float((p[0] + p[1] + (1.0 - p[2]) + (1.0 - p[3])) / 4.0)
