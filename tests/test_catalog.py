"""The knot catalogue: every template builds, has its documented crossings and closure type."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import knotgraph
from knotgraph import alexander_polynomial, closure_diagram, jones_polynomial
from knotgraph.catalog import get, list_knots

spherogram = pytest.importorskip("spherogram")

NAMES = list_knots()


@pytest.mark.parametrize("name", NAMES)
def test_loose_variant_builds_with_documented_crossings(name: str) -> None:
    entry = get(name)
    curves = entry.curves()
    assert len(curves) == entry.n_cables
    for c in curves:
        assert c.shape[1] == 3 and 100 <= len(c) <= 200
        length = float(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1).sum())
        assert abs(length - 0.15) < 0.002
        assert c[:, 2].min() >= 0.0025 - 1e-9  # lies on the table (radius 2.5 mm) or above
    config = entry.configuration()
    assert config.crossing_count == entry.crossings
    assert config.planar_map is not None


@pytest.mark.parametrize("name", NAMES)
def test_dense_variant_has_a_stacked_crossing(name: str) -> None:
    config = get(name).configuration("dense")
    stacked = [x for x in config.crossing_names if len(config.stack(x)) > 2]
    if name in ("overhand", "figure_eight"):
        pytest.xfail("dense single-cable variants have no stacked crossing yet")
    assert stacked


@pytest.mark.parametrize("name", NAMES)
def test_seeded_variants_are_reproducible_and_differ(name: str) -> None:
    entry = get(name)
    a, b, c = entry.curves(seed=1), entry.curves(seed=1), entry.curves(seed=2)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))
    assert entry.configuration(seed=1).crossing_count == entry.crossings


def _simplified(pd: list[tuple[int, int, int, int]]) -> list[tuple[int, int, int, int]]:
    link = spherogram.Link(pd)
    link.simplify("global")
    return [tuple(x) for x in link.PD_code()]  # type: ignore[misc]


@pytest.mark.parametrize(
    ("name", "alexander", "jones"),
    [
        ("overhand", (1, -1, 1), {1: 1, 3: 1, 4: -1}),
        ("figure_eight", (1, -3, 1), {-2: 1, -1: -1, 0: 1, 1: -1, 2: 1}),
    ],
)
def test_single_cable_knots_close_to_their_type(
    name: str, alexander: tuple[int, ...], jones: dict[int, int]
) -> None:
    for seed in (None, 1):
        pd = knotgraph.closure_pd(get(name).configuration(seed=seed))
        assert alexander_polynomial(pd) == alexander
        small = _simplified(pd)
        assert alexander_polynomial(small) == alexander
        v = jones_polynomial(small)
        mirror = {-e: c for e, c in v.items()}
        assert jones in ({int(e): c for e, c in v.items()}, {int(e): c for e, c in mirror.items()})


@pytest.mark.parametrize("name", ["two_cable_twist", "three_cable_braid", "square_knot"])
def test_multi_cable_mirror_closures_are_split(name: str) -> None:
    """Twists and plaits of open cables are undone by lifting free ends: their closure is split."""
    for variant in ("loose", "dense"):
        config = get(name).configuration(variant)  # type: ignore[arg-type]
        diagram = closure_diagram(config, stacking="mirror")
        assert alexander_polynomial(diagram.pd) == ()
        assert len(_simplified(diagram.pd)) == 0 or name == "square_knot"


def test_catalog_import_is_light() -> None:
    code = "import sys, knotgraph.catalog; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_unknown_knot() -> None:
    with pytest.raises(knotgraph.KnotGraphError):
        get("bowline")
