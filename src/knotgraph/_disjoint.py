"""Disjoint sets (union-find) over integer labels: the one copy the core's modules share.

Private. Used wherever edges, arcs, cables or crossings are grouped into connected classes
(closure components, Alexander arcs, PD relabelling and simplification, cable pieces, planarity
checks, canonical-form parts).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

__all__ = ["DisjointSets"]


class DisjointSets:
    """Union-find with path halving; an item is a class of its own until it is joined.

    Items given at construction (or first met by :meth:`find` or :meth:`union`) are kept in the
    order they were first seen, which is the order of iteration.

    Examples
    --------
    >>> sets = DisjointSets(range(4))
    >>> sets.union(0, 1)
    >>> sets.union(3, 1)
    >>> sets.find(0) == sets.find(3) == 1, sets.find(2)
    (True, 2)
    >>> len({sets.find(x) for x in sets})
    2
    """

    __slots__ = ("_parent",)

    def __init__(self, items: Iterable[int] = ()) -> None:
        self._parent: dict[int, int] = {x: x for x in items}

    def find(self, x: int) -> int:
        """The representative of `x`'s class (`x` is added as a class of its own if new)."""
        parent = self._parent
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(self, a: int, b: int) -> None:
        """Join the classes of `a` and `b`: `a`'s representative goes under `b`'s."""
        self._parent[self.find(a)] = self.find(b)

    def __iter__(self) -> Iterator[int]:
        return iter(self._parent)

    def __repr__(self) -> str:
        return f"<DisjointSets: {len(self._parent)} items>"
