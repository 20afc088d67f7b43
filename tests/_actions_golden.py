"""The planner's golden actions: every move of a catalogue subset's traces, as JSON.

Each knot of the catalogue, loose and dense, unperturbed, without bounds and inside bounds 12 mm
outside its curves (so that pulls are shortened), run to the end by IRON-MAN; one line per
move, its ``model_dump_json()``. (HULK's moves differ only in their targets; the builders are the
same.) Regenerate it (after a deliberate change to the
planner, the action builders or the catalogue) with::

    PYTHONPATH=src .venv/bin/python tests/_actions_golden.py

and read the diff of ``tests/actions_golden.json`` before committing it.
"""

from __future__ import annotations

import json
import pathlib

from knotgraph import Configuration, disentangle, from_polylines
from knotgraph.catalog import get, list_knots

PATH = pathlib.Path(__file__).with_name("actions_golden.json")
VARIANTS = ("loose", "dense")
#: How far outside the knot's curves the tight bounds lie (metres).
TIGHT = 0.012


def configurations() -> dict[str, Configuration]:
    out: dict[str, Configuration] = {}
    for name in list_knots():
        entry = get(name)
        for variant in VARIANTS:
            config = entry.configuration(variant)  # type: ignore[arg-type]
            out[f"{name}/{variant}/no-bounds"] = config
            curves = entry.curves(variant)  # type: ignore[arg-type]
            xs = [float(x) for c in curves for x in c[:, 0]]
            ys = [float(y) for c in curves for y in c[:, 1]]
            bounds = (min(xs) - TIGHT, min(ys) - TIGHT, max(xs) + TIGHT, max(ys) + TIGHT)
            out[f"{name}/{variant}/tight"] = from_polylines(
                curves, names=list(config.cable_names), bounds=bounds
            )
    return out


def compute() -> dict[str, list[str]]:
    return {
        key: [m.model_dump_json() for m in disentangle(config).moves]
        for key, config in configurations().items()
    }


def load() -> dict[str, list[str]]:
    result: dict[str, list[str]] = json.loads(PATH.read_text())
    return result


if __name__ == "__main__":
    PATH.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {PATH}")
