"""The ranges of :mod:`knotgraph_sim.learned._ood`'s image statistics on training renders.

Usage::

    .venv/bin/python benchmarks/ood_calibration.py [--count 60] [--fit-seed 71] [--held-seed 72]
    .venv/bin/python benchmarks/ood_calibration.py --images FIT.npz HELD.npz

Renders `count` training-like images (``make_sample`` of the data generator: every catalogue
knot, laid and mid-episode, with the domain randomisation) from each of two seeds, or loads
them (``images`` arrays of ``.npz`` files), and prints: the range of each statistic on the fit
set (the one ``LIMITS`` was widened from), how many images of the held-out set ``LIMITS``
flags (the false alarms), and what it says of made-up images (a blank stage, noise, the cables
in other colours, a black and a grey frame).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from knotgraph_sim.learned._dataset import TRAIN_KNOTS, UNSEEN_KNOTS, GenerateConfig, make_sample
from knotgraph_sim.learned._ood import check_image, image_stats
from knotgraph_sim.learned._render import cable_colour_masks


def _render(seed: int, count: int) -> np.ndarray:
    cfg = GenerateConfig(
        out="unused", count=count, knots=TRAIN_KNOTS + UNSEEN_KNOTS, seed=seed, progress=False
    )
    images = [s[1] for i in range(count) if (s := make_sample(i, cfg)) is not None]
    return np.stack(images)


def _made_up(real: np.ndarray) -> dict[str, np.ndarray]:
    """Images unlike the training renders, derived from a real one or from nothing."""
    rng = np.random.default_rng(0)
    stage = np.median(real.reshape(-1, 3), axis=0).astype(np.uint8)
    noisy = np.clip(real.astype(np.int16) + rng.normal(0, 40, real.shape), 0, 255)
    return {
        "blank stage (the image's median colour)": np.broadcast_to(stage, real.shape).copy(),
        "uniform noise": rng.integers(0, 256, real.shape, dtype=np.uint8),
        "a render with noise sigma 40": noisy.astype(np.uint8),
        "channels swapped (red cables blue)": real[..., ::-1].copy(),
        "black": np.zeros_like(real),
        "grey": np.full_like(real, 128),
    }


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=60)
    parser.add_argument("--fit-seed", type=int, default=71)
    parser.add_argument("--held-seed", type=int, default=72)
    parser.add_argument("--images", nargs=2, metavar=("FIT", "HELD"))
    args = parser.parse_args(argv)
    if args.images:
        fit, held = (np.load(path)["images"] for path in args.images)
    else:
        fit, held = _render(args.fit_seed, args.count), _render(args.held_seed, args.count)
    stats = [image_stats(img) for img in fit]
    rgb = np.array([s.stage_rgb for s in stats])
    print(f"fit set: {len(fit)} images")
    print(f"  stage colour low {rgb.min(axis=0).round(1)} high {rgb.max(axis=0).round(1)}")
    for name in ("stage_noise", "foreground_fraction", "stray_fraction"):
        values = [getattr(s, name) for s in stats]
        print(f"  {name}: {min(values):.5f} - {max(values):.5f}")
    flagged = [(k, c.problems) for k, img in enumerate(held) if not (c := check_image(img)).ok]
    print(f"held-out set: {len(flagged)} of {len(held)} flagged")
    for k, problems in flagged:
        print(f"  image {k}: {'; '.join(problems)}")
    red = max(range(len(held)), key=lambda k: int(cable_colour_masks(held[k])[0].sum()))
    for name, img in _made_up(held[red]).items():  # the held-out render with most red cable
        check = check_image(img)
        print(f"made up, {name}: {'; '.join(check.problems) or 'NOT FLAGGED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
