"""``benchmarks/ood_calibration.py`` on a few renders: it reports the ranges, the held-out
false alarms and each made-up image's problems."""

from __future__ import annotations

import pathlib
from types import ModuleType

import numpy as np
import pytest

from _scripts import load_benchmark

pytest.importorskip("pybullet")

from knotgraph_sim import Scene
from knotgraph_sim.learned import random_style, render_styled

pytestmark = pytest.mark.sim


def _module() -> ModuleType:
    return load_benchmark("ood_calibration")


def test_the_calibration_reports_ranges_false_alarms_and_made_up_images(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from knotgraph_sim._episode import resolve_knot

    scene = Scene()
    try:
        scene.lay_curves(list(resolve_knot("carrick_bend").curves), ["red", "white"])
        rng = np.random.default_rng(3)
        images = [render_styled(scene, random_style(scene, rng)) for _ in range(4)]
    finally:
        scene.close()
    fit, held = tmp_path / "fit.npz", tmp_path / "held.npz"
    np.savez_compressed(fit, images=np.stack(images[:2]))
    np.savez_compressed(held, images=np.stack(images[2:]))
    assert _module().main(["--images", str(fit), str(held)]) == 0
    out = capsys.readouterr().out
    assert "fit set: 2 images" in out and "foreground_fraction:" in out
    assert "held-out set: 0 of 2 flagged" in out
    made_up = [line for line in out.splitlines() if line.startswith("made up, ")]
    assert len(made_up) == 6 and not any("NOT FLAGGED" in line for line in made_up), made_up
