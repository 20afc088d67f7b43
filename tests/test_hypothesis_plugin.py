"""The hypothesis entry point: cheap ``import hypothesis``, ``st.from_type`` in both orders."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
HEAVY = ("knotgraph", "numpy", "networkx", "pydantic", "shapely")


def _site(tmp_path: Path) -> dict[str, str]:
    """An environment whose knotgraph metadata is the pyproject's, as a wheel install has it.

    A ``knotgraph`` dist-info first on the path hides the (possibly stale) installed one:
    ``importlib.metadata`` keeps the first distribution of a name.
    """
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    info = tmp_path / f"knotgraph-{project['version']}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: knotgraph\nVersion: 0.1.0\n")
    lines = [f"{k} = {v}" for k, v in project["entry-points"]["hypothesis"].items()]
    (info / "entry_points.txt").write_text("[hypothesis]\n" + "\n".join(lines) + "\n")
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_NO_PLUGINS"}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), str(ROOT / "src")])
    return env


def _run(code: str, env: dict[str, str]) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_import_hypothesis_imports_nothing_of_knotgraph(tmp_path: Path) -> None:
    env = _site(tmp_path)
    out = _run(
        "import sys, importlib.metadata as md, hypothesis\n"
        "print([e.value for e in md.entry_points(group='hypothesis') if e.name == 'knotgraph'])\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n",
        env,
    )
    declared, loaded = out.splitlines()
    assert "_knotgraph_hypothesis" in declared  # the pyproject's entry point is the one run
    assert loaded == "[]"


@pytest.mark.parametrize(
    "order", ["import hypothesis; import knotgraph", "import knotgraph; import hypothesis"]
)
def test_from_type_configuration_works_in_both_import_orders(tmp_path: Path, order: str) -> None:
    out = _run(
        f"{order}\n"
        "from hypothesis import strategies as st\n"
        "from hypothesis.strategies._internal.types import _global_type_lookup\n"
        "from knotgraph import Configuration\n"
        "print(Configuration in _global_type_lookup)\n"
        "print(type(st.from_type(Configuration).example()).__name__)\n",
        _site(tmp_path),
    )
    assert out.split() == ["True", "Configuration"]


def test_strategies_without_hypothesis_is_a_precise_import_error() -> None:
    code = (
        "import sys\n"
        "class Refuse:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.partition('.')[0] == 'hypothesis':\n"
        "            raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
        "sys.meta_path.insert(0, Refuse())\n"
        "from knotgraph.exceptions import KnotGraphError, MissingDependencyError\n"
        "try:\n"
        "    import knotgraph.strategies\n"
        "except ImportError as err:\n"
        "    assert isinstance(err, KnotGraphError) and isinstance(err, MissingDependencyError)\n"
        "    print(err)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_NO_PLUGINS"}
    env["PYTHONPATH"] = str(ROOT / "src")
    out = _run(code, env)
    assert "knotgraph.strategies needs the optional package 'hypothesis'" in out
    assert "pip install 'knotgraph[testing]'" in out
