"""The simulator's code structure: short functions, no import cycle, one error hierarchy."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "src" / "knotgraph_sim"
#: Longest function (lines, decorators and docstring included) in knotgraph_sim.
MAX_LINES = 80


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = ast.parse(path.read_text(encoding="utf-8"), str(path))
    return out


def long_functions(modules: dict[str, ast.Module], limit: int = MAX_LINES) -> list[str]:
    """``module.function (N lines)`` for every function longer than `limit` lines."""
    found = []
    for name, tree in modules.items():
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                first = min([node.lineno, *(d.lineno for d in node.decorator_list)])
                lines = (node.end_lineno or node.lineno) - first + 1
                if lines > limit:
                    found.append(f"{name}.{node.name} ({lines} lines)")
    return found


def _optional_imports(tree: ast.Module) -> set[int]:
    """Ids of the import nodes in a ``try`` that catches ImportError: an optional dependency's
    dispatch (``knotgraph_sim.cli.main`` loading the typer application), not a dependency."""
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(
            isinstance(h.type, ast.Name) and h.type.id == "ImportError" for h in node.handlers
        ):
            out |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    return out


def import_graph(modules: dict[str, ast.Module]) -> dict[str, set[str]]:
    """Module -> the knotgraph_sim modules it imports anywhere (module level or in a function),
    imports guarded by ``except ImportError`` aside (see :func:`_optional_imports`)."""
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, tree in modules.items():
        package = name if name in modules and _is_package(name) else name.rpartition(".")[0]
        optional = _optional_imports(tree)
        for node in ast.walk(tree):
            if id(node) in optional:
                continue
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1])
                    base = f"{base}.{node.module}" if node.module else base
                targets = [base]
                targets += [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules]
            for target in targets:
                if target in modules and target != name:
                    graph[name].add(target)
    return graph


def _is_package(name: str) -> bool:
    return (ROOT.parent / Path(*name.split(".")) / "__init__.py").is_file()


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_function_in_the_simulator_is_over_80_lines() -> None:
    assert long_functions(_modules()) == []


def test_the_length_check_can_fail() -> None:
    body = "\n".join(f"    x{k} = {k}" for k in range(MAX_LINES))
    tree = ast.parse(f"def long():\n{body}\n")
    assert long_functions({"m": tree}) == [f"m.long ({MAX_LINES + 1} lines)"]


def test_no_import_cycle_among_the_simulator_modules() -> None:
    graph = import_graph(_modules())
    assert graph["knotgraph_sim.learned._infer"], "the import graph found no edge"
    assert cycles(graph) == []


def test_the_cycle_check_can_fail() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]


def test_image_geometry_is_a_leaf_of_the_learned_package() -> None:
    graph = import_graph(_modules())
    learned = {m for m in graph["knotgraph_sim.learned._image"] if ".learned" in m}
    assert learned <= {"knotgraph_sim.learned._render"}


@pytest.mark.parametrize("builtin", ["ValueError", "TypeError", "KeyError", "RuntimeError"])
def test_the_simulator_raises_only_the_librarys_errors(builtin: str) -> None:
    raising = []
    for name, tree in _modules().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.Raise) and node.exc is not None:
                call = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if isinstance(call, ast.Name) and call.id == builtin:
                    raising.append(f"{name}:{node.lineno}")
    assert raising == []


def test_the_package_ships_its_type_marker() -> None:
    assert (ROOT / "py.typed").is_file()
