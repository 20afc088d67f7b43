"""Every error knotgraph raises on purpose is a KnotGraphError (and the builtin it refines).

The scan reads the source of ``src/knotgraph`` (AST, not imports) and fails on any ``raise`` of a
bare builtin exception class (``ValueError``, ``TypeError``, ``KeyError``, ``RuntimeError``,
``AssertionError``, ...), so a new one cannot slip in. ``assert`` statements are not raises:
they state invariants for the type checker and never reject input.
"""

from __future__ import annotations

import ast
import builtins
import inspect
from pathlib import Path

import pytest

import knotgraph
from knotgraph import exceptions

SOURCE = Path(knotgraph.__file__).resolve().parent

#: (file relative to src/knotgraph, function) -> why it may raise a builtin.
ALLOWED: dict[tuple[str, str], str] = {
    # pydantic's protocol: a validator raises ValueError, which pydantic wraps into its
    # ValidationError naming the field's location (the documented outcome for a field of the
    # wrong type); a KnotGraphError raised there would be wrapped just the same.
    ("_model.py", "_reject_unordered"): "pydantic field validator",
    ("_model.py", "_strict_side"): "pydantic field validator",
    ("_execute.py", "_check_done"): "pydantic model validator",
    ("_moves.py", "_hold_arm_holds"): "pydantic model validator",
    # Python's attribute protocol for an immutable value, as dataclasses.FrozenInstanceError.
    ("_laurent.py", "__setattr__"): "immutable value",
    ("_laurent.py", "__delattr__"): "immutable value",
    # An internal invariant of the bracket contraction: raised only by a bug, never by input.
    ("_invariants.py", "_divide_by_loop"): "internal invariant",
}

BUILTIN_ERRORS = {
    name
    for name, value in vars(builtins).items()
    if isinstance(value, type) and issubclass(value, BaseException)
}


def _builtin_raises(path: Path) -> list[tuple[str, int, str]]:
    """(function, line, exception name) of every raise of a builtin exception class in `path`."""
    found: list[tuple[str, int, str]] = []

    def visit(node: ast.AST, function: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(child, child.name)
                continue
            if isinstance(child, ast.Raise) and child.exc is not None:
                exc = child.exc.func if isinstance(child.exc, ast.Call) else child.exc
                if isinstance(exc, ast.Name) and exc.id in BUILTIN_ERRORS:
                    found.append((function, child.lineno, exc.id))
            visit(child, function)

    visit(ast.parse(path.read_text(), filename=str(path)), "<module>")
    return found


def test_library_raises_no_bare_builtin_exception() -> None:
    bad = []
    for path in sorted(SOURCE.rglob("*.py")):
        relative = path.relative_to(SOURCE).as_posix()
        for function, line, name in _builtin_raises(path):
            if (relative, function) not in ALLOWED:
                bad.append(f"src/knotgraph/{relative}:{line} in {function}: raise {name}")
    assert not bad, "raise a KnotGraphError from knotgraph.exceptions instead:\n" + "\n".join(bad)


def test_the_allow_list_has_no_stale_entries() -> None:
    used = {
        (path.relative_to(SOURCE).as_posix(), function)
        for path in SOURCE.rglob("*.py")
        for function, _, _ in _builtin_raises(path)
    }
    assert set(ALLOWED) <= used, sorted(set(ALLOWED) - used)


def test_the_scan_finds_a_bare_raise(tmp_path: Path) -> None:
    module = tmp_path / "m.py"
    module.write_text(
        "def f(x):\n"
        "    if x:\n"
        "        raise ValueError('bad')\n"
        "    raise AssertionError\n"
        "def g():\n"
        "    raise KnotGraphError('fine')\n"
    )
    assert _builtin_raises(module) == [("f", 3, "ValueError"), ("f", 4, "AssertionError")]


@pytest.mark.parametrize(
    "cls",
    [
        value
        for value in vars(exceptions).values()
        if inspect.isclass(value) and issubclass(value, Exception)
    ],
    ids=lambda c: c.__name__,
)
def test_every_error_class_is_a_knotgraph_error_and_refines_a_builtin(cls: type) -> None:
    assert issubclass(cls, exceptions.KnotGraphError)
    if cls is not exceptions.KnotGraphError:
        generic = (Exception, BaseException, object)
        refined = [b for b in cls.__mro__ if b.__module__ == "builtins" and b not in generic]
        assert refined, f"{cls.__name__} refines no builtin: {cls.__mro__}"
    assert cls.__name__ in exceptions.__all__


def test_no_planar_map_error_lives_in_exceptions_and_stays_where_it_was_exported() -> None:
    from knotgraph import _closure

    assert exceptions.NoPlanarMapError is knotgraph.NoPlanarMapError is _closure.NoPlanarMapError
    assert issubclass(exceptions.NoPlanarMapError, ValueError)


def _frozen_mapping() -> None:
    config = knotgraph.from_pass_sequences(
        {"a": [("x", 0)], "b": [("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    )
    config.planar_map["y"] = ()  # type: ignore[index]


def _unknown_variant() -> None:
    from knotgraph.catalog import get

    get("overhand").curves("tight")  # type: ignore[arg-type]


def _small_stack() -> None:
    from knotgraph.strategies import pass_sequence_configurations

    pass_sequence_configurations(max_stack=1)


def _unknown_stacking() -> None:
    config = knotgraph.from_pass_sequences(
        {"a": [("x", 0)], "b": [("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    )
    knotgraph.closure_pd(config, stacking="sideways")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("call", "cls", "builtin", "message"),
    [
        (_frozen_mapping, exceptions.ReadOnlyError, TypeError, "read-only"),
        (_unknown_variant, exceptions.InvalidArgumentError, ValueError, "variant must be"),
        (_small_stack, exceptions.InvalidArgumentError, ValueError, "max_stack must be"),
        (_unknown_stacking, exceptions.InvalidArgumentError, ValueError, "stacking must be"),
    ],
    ids=lambda v: getattr(v, "__name__", None),
)
def test_former_builtin_errors_are_precise_and_still_their_builtin(
    call: object, cls: type[Exception], builtin: type[Exception], message: str
) -> None:
    with pytest.raises(cls, match=message) as info:
        call()  # type: ignore[operator]
    assert isinstance(info.value, builtin)
