"""The catalogue's golden file: every variant's canonical form, so a change is a visible diff.

Regenerate it (after a deliberate change to the catalogue or to ``from_polylines``) with::

    .venv/bin/python tests/_golden.py

and read the diff of ``tests/catalog_golden.json`` before committing it.
"""

from __future__ import annotations

import json
import pathlib

from knotgraph import Configuration, canonical_form
from knotgraph.catalog import get, list_knots

PATH = pathlib.Path(__file__).with_name("catalog_golden.json")
#: The seeds the golden file (and the catalogue's margin checks) cover; None = unperturbed.
SEEDS = (None, 1, 2, 3)
VARIANTS = ("loose", "dense")


def key(name: str, variant: str, seed: int | None) -> str:
    return f"{name}/{variant}/{seed}"


def encode(config: Configuration) -> dict[str, object]:
    """A compact, diff-friendly text of the canonical form: per cable its passes as
    ``crossing.depth`` from end 0, per crossing its rotation (counter-clockwise) as
    ``depth.side`` half-edges."""
    c = canonical_form(config)
    rotations = c.planar_map or {}
    return {
        "cables": [" ".join(f"{p.crossing}.{p.depth}" for p in cable.passes) for cable in c.cables],
        "planar_map": {x: " ".join(f"{h.depth}.{h.side}" for h in r) for x, r in rotations.items()},
    }


def compute() -> dict[str, dict[str, object]]:
    return {
        key(name, variant, seed): encode(get(name).configuration(variant, seed=seed))  # type: ignore[arg-type]
        for name in list_knots()
        for variant in VARIANTS
        for seed in SEEDS
    }


def load() -> dict[str, dict[str, object]]:
    result: dict[str, dict[str, object]] = json.loads(PATH.read_text())
    return result


if __name__ == "__main__":
    PATH.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {PATH}")
