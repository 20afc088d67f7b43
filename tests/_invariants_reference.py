"""The invariants as they were before issue #16: references for the cross-checks.

``jones_state_sum`` is the ``2**n`` Kauffman state sum and ``alexander_kronecker`` the dense
Bareiss determinant at one power of two; both are slow and independent of the new code's
contraction order, modular arithmetic and simplification.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from knotgraph._invariants import _over_directions, writhe

PD = Sequence[Sequence[int]]


def _find(parent: list[int], e: int) -> int:
    while parent[e] != e:
        parent[e] = parent[parent[e]]
        e = parent[e]
    return e


def jones_state_sum(pd: PD) -> dict[Fraction, int]:
    """The Jones polynomial ``{exponent of t: coefficient}`` by the full state sum."""
    n = len(pd)
    edges = sorted({e for crossing in pd for e in crossing})
    index = {e: i for i, e in enumerate(edges)}
    loops_hist: dict[tuple[int, int], int] = {}
    for state in range(1 << n):
        parent = list(range(len(edges)))
        a_count = 0
        for x, (a, b, c, d) in enumerate(pd):
            if state >> x & 1:
                pairs = ((a, d), (b, c))
            else:
                pairs = ((a, b), (c, d))
                a_count += 1
            for p, q in pairs:
                parent[_find(parent, index[p])] = _find(parent, index[q])
        loops = len({_find(parent, i) for i in range(len(edges))})
        key = (2 * a_count - n, loops)
        loops_hist[key] = loops_hist.get(key, 0) + 1
    bracket: dict[int, int] = {}
    for (exponent, loops), count in loops_hist.items():
        poly = {0: 1}
        for _ in range(loops - 1):
            nxt: dict[int, int] = {}
            for e, c in poly.items():
                nxt[e + 2] = nxt.get(e + 2, 0) - c
                nxt[e - 2] = nxt.get(e - 2, 0) - c
            poly = nxt
        for e, c in poly.items():
            bracket[e + exponent] = bracket.get(e + exponent, 0) + count * c
    w = writhe(pd) if n else 0
    result: dict[Fraction, int] = {}
    for e, c in bracket.items():
        if c:
            t = Fraction(-(e - 3 * w), 4)
            result[t] = result.get(t, 0) + c * (-1) ** (w % 2)
    return {e: c for e, c in sorted(result.items()) if c}


def _det(matrix: list[list[int]]) -> int:
    m = [row[:] for row in matrix]
    n = len(m)
    sign, previous = 1, 1
    for k in range(n - 1):
        if m[k][k] == 0:
            swap = next((i for i in range(k + 1, n) if m[i][k] != 0), None)
            if swap is None:
                return 0
            m[k], m[swap] = m[swap], m[k]
            sign = -sign
        pivot = m[k][k]
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                m[i][j] = (m[i][j] * pivot - m[i][k] * m[k][j]) // previous
        previous = pivot
    return sign * m[n - 1][n - 1] if n else 1


def alexander_kronecker(pd: PD) -> tuple[int, ...]:
    """The Alexander polynomial's coefficients from ``t**0`` up, lowest positive (or ``()``)."""
    n = len(pd)
    if n == 0:
        return (1,)
    forward = _over_directions(pd)
    parent: dict[int, int] = {}

    def find(e: int) -> int:
        while parent.setdefault(e, e) != e:
            parent[e] = parent[parent[e]]
            e = parent[e]
        return e

    for _, b, _, d in pd:
        parent[find(b)] = find(d)
    for a, _, c, _ in pd:
        find(a), find(c)
    arcs = sorted({find(e) for e in parent})
    column = {arc: i for i, arc in enumerate(arcs)}
    if len(arcs) != n:
        return ()
    base = 1 << (2 * n + 8)
    matrix = [[0] * n for _ in range(n)]
    for x, (a, b, c, _) in enumerate(pd):
        o, i, j = column[find(b)], column[find(a)], column[find(c)]
        if forward[x]:
            entries = ((o, base - 1), (i, 1), (j, -base))
        else:
            entries = ((o, 1 - base), (i, base), (j, -1))
        for col, value in entries:
            matrix[x][col] += value
    value = _det([row[1:] for row in matrix[1:]])
    coefficients: list[int] = []
    while value:
        digit = value % base
        if digit > base // 2:
            digit -= base
        coefficients.append(digit)
        value = (value - digit) // base
    while coefficients and coefficients[0] == 0:
        coefficients.pop(0)
    if coefficients and coefficients[0] < 0:
        coefficients = [-c for c in coefficients]
    return tuple(coefficients)
