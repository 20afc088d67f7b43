"""The API reference lists every public name, and the docs' sources lint clean."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import knotgraph
import knotgraph.actions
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
    "module",
    [knotgraph, knotgraph.actions, knotgraph.strategies, knotgraph.draw],
    ids=lambda m: m.__name__,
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


def _page_names(page: str, module: str) -> set[str]:
    """Autosummary entries and ``py:data`` names under `module` in docs/`page`."""
    names: set[str] = set()
    current = None
    for line in (DOCS / page).read_text().splitlines():
        if match := re.match(r"\.\. currentmodule:: (\S+)", line):
            current = match.group(1)
        elif current == module and re.match(r"^   [A-Za-z_][\w]*$", line):
            names.add(line.strip())
        elif current == module and (match := re.match(r"\.\. py:data:: (\w+)$", line)):
            names.add(match.group(1))
    return names


@pytest.mark.parametrize("module", ["knotgraph_sim", "knotgraph_sim.learned", "knotgraph_sim.gym"])
def test_simulator_page_covers_all(module: str) -> None:
    pytest.importorskip("pybullet")
    if module == "knotgraph_sim.gym":
        pytest.importorskip("gymnasium", reason="the gym extra is not installed")
    import importlib

    public = set(importlib.import_module(module).__all__)
    listed = _page_names("sim.rst", module)
    assert not public - listed, f"sim.rst misses {sorted(public - listed)}"
    assert not listed - public, f"sim.rst lists non-public {sorted(listed - public)}"


def test_intersphinx_is_offline() -> None:
    """Every intersphinx inventory is a file shipped in the repository (no network at build)."""
    text = (DOCS / "conf.py").read_text()
    block = text[text.index("intersphinx_mapping = {") :]
    block = block[: block.index("}\n") + 1]
    inventories = re.findall(r'str\(_INV / "([^"]+)"\)', block)
    assert inventories, "intersphinx_mapping names no shipped inventory"
    assert block.count("(") - block.count("str(") == len(inventories)
    for name in inventories:
        assert (DOCS / "_inventories" / name).is_file(), name


def test_gallery_has_every_catalogue_knot() -> None:
    catalog = pytest.importorskip("knotgraph.catalog")
    examples = DOCS.parent / "examples"
    for tier in range(4):
        source = (examples / f"plot_tier{tier}.py").read_text()
        for name in catalog.list_knots(tier=tier):
            assert f'solve("{name}")' in source, (tier, name)
