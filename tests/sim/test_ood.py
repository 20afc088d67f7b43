"""The out-of-distribution check of learned perception: renders pass, made-up images do not."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from knotgraph.exceptions import InvalidArgumentError, KnotGraphError
from knotgraph_sim import Scene
from knotgraph_sim.learned import OutOfDistributionError, check_image, random_style, render_styled

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def renders() -> list[np.ndarray]:
    """A two-cable knot laid on the stage: its nominal render and three randomised ones."""
    from knotgraph_sim._episode import resolve_knot

    scene = Scene()
    try:
        scene.lay_curves(list(resolve_knot("carrick_bend").curves), ["red", "white"])
        rng = np.random.default_rng(20261225)
        styled = [render_styled(scene, random_style(scene, rng)) for _ in range(3)]
        return [scene.render(), *styled]
    finally:
        scene.close()


def test_renders_of_the_simulator_pass(renders: list[np.ndarray]) -> None:
    for image in renders:
        check = check_image(image)
        assert check.ok, (check.stats, check.problems)
        check.raise_if_unlike()  # nothing to raise


def test_a_stage_without_cable_is_no_scene() -> None:
    scene = Scene()
    try:
        check = check_image(scene.render())
    finally:
        scene.close()
    assert check.problems == ("no cable in view",)


@pytest.mark.parametrize(
    ("make", "problem"),
    [
        (lambda img: np.zeros_like(img), "stage colour"),
        (lambda img: np.full_like(img, 128), "no cable in view"),
        (
            lambda img: np.random.default_rng(0).integers(0, 256, img.shape, dtype=np.uint8),
            "noisier",
        ),
        (
            lambda img: np.clip(
                img.astype(np.int16) + np.random.default_rng(1).normal(0, 40, img.shape), 0, 255
            ).astype(np.uint8),
            "noisier",
        ),
        (lambda img: img[..., ::-1].copy(), "of a colour neither stage, cable nor tool has"),
    ],
    ids=["black", "grey", "uniform noise", "render plus noise", "channels swapped"],
)
def test_made_up_images_are_flagged_with_the_reason(
    renders: list[np.ndarray], make: object, problem: str
) -> None:
    image = make(renders[0])  # type: ignore[operator]
    check = check_image(image)
    assert not check.ok and any(problem in p for p in check.problems), check
    with pytest.raises(OutOfDistributionError, match="unlike the training images") as caught:
        check.raise_if_unlike()
    assert isinstance(caught.value, KnotGraphError) and isinstance(caught.value, ValueError)


@pytest.mark.parametrize(
    "image",
    [np.zeros((480, 640), np.uint8), np.zeros((240, 320, 3), np.uint8), np.zeros((480, 640, 3))],
    ids=["grey channel", "wrong size", "float"],
)
def test_an_image_of_the_wrong_shape_or_type_is_an_error(image: np.ndarray) -> None:
    with pytest.raises(InvalidArgumentError, match=r"uint8 of shape \(480, 640, 3\)"):
        check_image(image)
