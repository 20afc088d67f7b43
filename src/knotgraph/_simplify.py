"""Simplification of closed PD codes by Reidemeister I and II moves: :func:`simplify_pd`."""

from __future__ import annotations

from collections.abc import Sequence

from knotgraph._disjoint import DisjointSets
from knotgraph.exceptions import InvalidCodeError

__all__ = ["simplify_pd"]

PDList = list[tuple[int, int, int, int]]

End = tuple[int, int]  # (crossing, position)


def simplify_pd(pd: Sequence[Sequence[int]]) -> list[tuple[int, int, int, int]]:
    """Return `pd` with every Reidemeister I and II move that removes crossings done.

    Repeats, until none is left: an R1 kink (an edge joining two neighbouring positions of one
    crossing) is untwisted, removing the crossing; an R2 bigon (two crossings joined by two
    edges that bound a face, one strand over at both) is pulled apart, removing both. The result
    is the same oriented link: every edge keeps its direction, and the edges are numbered
    1, 2, ... consecutively along each component in its direction (components by their smallest
    label in `pd`), so that a component passing only over keeps its orientation too. Crossings
    keep their relative order and their positions.

    A move that would leave a component with no crossing at all (a one-crossing curl, a
    two-crossing unlinked pair) is not done, since a PD code cannot show such a component: the
    result always describes the same link, components included. The crossing count never
    grows. Local moves only (no R3, no global search): a diagram may stay non-minimal.

    Parameters
    ----------
    pd : sequence of (int, int, int, int)
        A closed PD code (KnotInfo convention).

    Returns
    -------
    list of (int, int, int, int)

    Raises
    ------
    InvalidCodeError
        If `pd` is not a closed PD code (four integer labels per crossing, each label used
        twice, under strands running consistently).

    Notes
    -----
    ``O(n)`` checks after the first pass, each move looking only at the crossings next to
    those it removed.

    Examples
    --------
    KnotInfo's trefoil with a kink added on edge 6 (crossing 3) loses the kink:

    >>> simplify_pd([(1, 5, 2, 4), (3, 1, 4, 8), (5, 3, 6, 2), (6, 7, 7, 8)])
    [(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]

    A one-crossing curl is an unknot whose crossing cannot go:

    >>> simplify_pd([(1, 1, 2, 2)])
    [(1, 1, 2, 2)]
    """
    return _simplify(pd, free=False)[0]


def _simplify(pd: Sequence[Sequence[int]], *, free: bool) -> tuple[PDList, int]:
    """`simplify_pd`, and with ``free=True`` also the moves that leave a component without
    crossings: such a component (an unknot split from the rest) is counted, not shown. Returns
    the code and that count."""
    from knotgraph._invariants import _check_pd, _over_directions

    code = _check_pd(pd)
    freed = 0
    crossings: dict[int, list[int]] = {x: list(c) for x, c in enumerate(code)}
    forward = _over_directions(code)
    ends: dict[int, list[End]] = {}
    for x, c in crossings.items():
        for p, e in enumerate(c):
            ends.setdefault(e, []).append((x, p))
    head: dict[int, End] = {}  # where each edge enters a crossing
    for x, c in crossings.items():
        incoming = (0, 1 if forward[x] else 3)
        for p in incoming:
            if c[p] in head:
                raise InvalidCodeError(
                    f"edge {c[p]} enters both crossings it joins ({head[c[p]][0]} and {x}): "
                    "under strands (positions 0 -> 2) must run consistently along each component",
                    rule="pd-orientation",
                )
            head[c[p]] = (x, p)
    first_label = {e: e for e in ends}  # smallest original label merged into each edge
    touched: list[int] = []  # crossings next to those removed, to look at again

    def other_end(e: int, end: End) -> End:
        a, b = ends[e]
        return b if a == end else a

    def remove(doomed: set[int], joins: list[tuple[int, int]]) -> bool:
        """Remove crossings `doomed`, joining the edges of each pair through them."""
        nonlocal freed
        sets = DisjointSets(e for pair in joins for e in pair)
        for u, v in joins:
            sets.union(u, v)
        classes: dict[int, list[int]] = {}
        for e in sets:
            classes.setdefault(sets.find(e), []).append(e)
        plan: list[tuple[int, list[End], End]] = []
        loops = 0
        for members in classes.values():
            outer = [end for e in set(members) for end in ends[e] if end[0] not in doomed]
            if not outer:
                loops += 1  # a component loses all its crossings
                continue
            plan.append((min(members), outer, outer[0]))
        if loops and not free:
            return False
        freed += loops
        for k, (label, outer, _) in enumerate(plan):
            heads = [end for end in outer if head.get(crossings[end[0]][end[1]]) == end]
            plan[k] = (label, outer, heads[0])
        touched.extend(x for _, outer, _ in plan for x, _ in outer)
        for x in doomed:
            for e in crossings[x]:
                ends.pop(e, None)
                head.pop(e, None)
            del crossings[x]
        for label, outer, entering in plan:
            for x, p in outer:
                old = crossings[x][p]
                first_label[label] = min(first_label.get(label, label), first_label.pop(old, old))
                crossings[x][p] = label
            ends[label] = outer
            head[label] = entering
        return True

    def try_r1(x: int) -> bool:
        c = crossings[x]
        for p in range(4):
            if c[p] == c[(p + 1) % 4]:
                return remove({x}, [(c[(p + 2) % 4], c[(p + 3) % 4])])
        return False

    def try_r2(x: int) -> bool:
        c = crossings[x]
        for pe in range(4):
            e = c[pe]
            y, qe = other_end(e, (x, pe))
            if y == x:
                continue
            if qe % 2 != pe % 2:  # e over at one crossing and under at the other
                continue
            d = crossings[y]
            for pf, qf in (((pe - 1) % 4, (qe + 1) % 4), ((pe + 1) % 4, (qe - 1) % 4)):
                f = c[pf]
                if f == e or d[qf] != f or other_end(f, (x, pf)) != (y, qf):
                    continue
                joins = [(c[(pe + 2) % 4], d[(qe + 2) % 4]), (c[(pf + 2) % 4], d[(qf + 2) % 4])]
                if remove({x, y}, joins):
                    return True
        return False

    work = sorted(crossings, reverse=True)
    queued = set(work)
    while work:
        x = work.pop()
        queued.discard(x)
        if x not in crossings:
            continue
        if try_r1(x) or try_r2(x):
            for y in sorted(set(touched), reverse=True):
                if y in crossings and y not in queued:
                    work.append(y)
                    queued.add(y)
            touched.clear()
    return _renumber(crossings, ends, head, first_label), freed


def _renumber(
    crossings: dict[int, list[int]],
    ends: dict[int, list[End]],
    head: dict[int, End],
    first_label: dict[int, int],
) -> list[tuple[int, int, int, int]]:
    """Edges numbered 1, 2, ... along each component in its direction, crossings in order."""
    new: dict[int, int] = {}
    for start in sorted(ends, key=lambda e: first_label[e]):
        if start in new:
            continue
        component = [start]
        e = start
        while True:
            x, p = head[e]
            e = crossings[x][(p + 2) % 4]
            if e == start:
                break
            component.append(e)
        if not any(head[e][1] == 0 for e in component):
            # only over passes: start at the edge entering the component's first crossing, so
            # that reading the direction from the labels (consecutive, with one wrap) is right
            # even for a component of two edges
            entering = {head[e][0]: e for e in component}
            first = entering[min(entering)]
            k = component.index(first)
            component = component[k:] + component[:k]
        for e in component:
            new[e] = len(new) + 1
    return [(new[c[0]], new[c[1]], new[c[2]], new[c[3]]) for _, c in sorted(crossings.items())]
