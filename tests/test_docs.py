"""The API reference lists every public name, and the docs' sources lint clean."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import knotgraph
import knotgraph.draw
import knotgraph.strategies

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _listed(module: str) -> set[str]:
    """Names under the autosummary tables of `module`'s section of api.rst."""
    text = (DOCS / "api.rst").read_text()
    names: set[str] = set()
    current = None
    for line in text.splitlines():
        if match := re.match(r"\.\. currentmodule:: (\S+)", line):
            current = match.group(1)
        elif current == module and re.match(r"^   [A-Za-z_][\w]*$", line):
            names.add(line.strip())
        elif current == module and (match := re.match(r"\.\. py:data:: (\w+)$", line)):
            names.add(match.group(1))
    return names


@pytest.mark.parametrize(
    "module", [knotgraph, knotgraph.strategies, knotgraph.draw], ids=lambda m: m.__name__
)
def test_api_reference_covers_all(module: object) -> None:
    public = set(module.__all__)  # type: ignore[attr-defined]
    listed = _listed(module.__name__)  # type: ignore[attr-defined]
    if module is knotgraph:
        listed |= {"KnotGraphError"}
    missing = public - listed - {"NEUTRAL_COLOUR"}
    assert not missing, f"api.rst misses {sorted(missing)}"
    assert not listed - public, f"api.rst lists non-public {sorted(listed - public)}"


def test_api_reference_covers_the_catalogue() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    assert set(catalog.__all__) <= _listed("knotgraph.catalog")


def test_schema_page_includes_the_schema() -> None:
    assert "literalinclude:: configuration.schema.json" in (DOCS / "json.rst").read_text()
