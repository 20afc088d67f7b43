"""One-line summary reprs for the big models; ``str`` and ``model_dump`` keep the data."""

from __future__ import annotations

import pytest

from knotgraph import classify, disentangle, from_pass_sequences
from knotgraph.catalog import get, list_knots

LIMIT = 200


@pytest.mark.parametrize("name", list_knots())
def test_catalogue_reprs_are_one_bounded_line(name: str) -> None:
    config = get(name).configuration()
    trace = disentangle(config)
    shown = [config, config.geometry, *config.cables, trace, *trace.moves, classify(config)]
    for obj in shown:
        text = repr(obj)
        assert "\n" not in text and len(text) <= LIMIT, (type(obj).__name__, len(text), text)
    text = repr(config)
    assert text.startswith("<Configuration: ")
    assert f"{len(config.cables)} cables" in text or len(config.cables) == 1
    assert f"{config.crossing_count} crossings" in text
    assert f"{trace.move_count} moves" in repr(trace)
    assert len(str(config)) > 1000 and "Pass(crossing=" in str(config)  # full data in str()
    assert str(config).startswith("Configuration(cables=(Cable(name=")
    assert "HalfEdge(" in str(trace)
    assert config.model_dump()["cables"][0]["name"] == config.cables[0].name


def test_a_small_configuration_repr_names_counts_stacks_and_passes() -> None:
    config = from_pass_sequences(
        {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0), ("z", 0)], "c": [("z", 1), ("z", 2)]}
    )
    assert repr(config) == (
        "<Configuration: 3 cables, 3 crossings (1 stacked), no planar map, no geometry; "
        "a: x/0 y/1; b: x/1 y/0 z/0; c: z/1 z/2>"
    )
    assert repr(from_pass_sequences({"a": []})) == (
        "<Configuration: 1 cable, 0 crossings, no planar map, no geometry; a: ->"
    )
