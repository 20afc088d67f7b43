"""Knot and link invariants of PD codes, computed natively (no computer-algebra dependency).

* :func:`alexander_polynomial`: the one-variable Alexander polynomial from the Alexander matrix
  of the Wirtinger presentation (Fox calculus, [1]_), whose determinant is evaluated exactly at
  one large power of two and read back digit by digit (Kronecker substitution): fast for
  diagrams of hundreds of crossings.
* :func:`jones_polynomial`: the Jones polynomial from Kauffman's bracket state sum [2]_, for small
  diagrams (``2**n`` states; simplify a large diagram first).

Both take PD codes in the KnotInfo convention (see :data:`knotgraph.PDCode`), for instance
from :func:`knotgraph.closure_pd`.

References
----------
.. [1] R. H. Fox, "Free differential calculus. II", Annals of Mathematics 59 (1954) 196-210.
.. [2] L. H. Kauffman, "State models and the Jones polynomial", Topology 26 (1987) 395-407.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from knotgraph.exceptions import SizeLimitError

__all__ = ["alexander_polynomial", "jones_polynomial", "writhe"]

PD = Sequence[Sequence[int]]


def _over_directions(pd: PD) -> list[bool]:
    """Per crossing, whether its over strand runs from position 1 to position 3.

    Orientations follow the under strands (position 0 in, 2 out) along each component; a
    component that only passes over is oriented by its labels (increasing along it).
    """
    occurrences: dict[int, list[tuple[int, int]]] = {}
    for x, crossing in enumerate(pd):
        for pos, edge in enumerate(crossing):
            occurrences.setdefault(edge, []).append((x, pos))
    into: set[tuple[int, int]] = set()

    def walk(x: int, p: int) -> None:
        while (x, p) not in into:
            into.add((x, p))
            q = (p + 2) % 4
            slots = list(occurrences[pd[x][q]])
            slots.remove((x, q))
            x, p = slots[0] if slots else (x, q)

    for x in range(len(pd)):
        walk(x, 0)
    for x, (_, b, _, d) in enumerate(pd):
        if (x, 1) not in into and (x, 3) not in into:
            walk(x, 1 if d == b + 1 or b > d + 1 else 3)
    return [(x, 1) in into for x in range(len(pd))]


def writhe(pd: PD) -> int:
    """Return the writhe (sum of crossing signs) of an oriented PD code.

    Examples
    --------
    >>> writhe([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # KnotInfo's 3_1
    3
    """
    return sum(-1 if forward else 1 for forward in _over_directions(pd))


def _det(matrix: list[list[int]]) -> int:
    """Exact integer determinant (Bareiss fraction-free elimination)."""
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


def alexander_polynomial(pd: PD) -> tuple[int, ...]:
    """Return the Alexander polynomial of a PD code, as coefficients from ``t**0`` up.

    It is normalised up to the units ``+-t**k`` of ``Z[t, 1/t]``: the lowest coefficient is
    positive and non-zero. A split link gives ``()`` (the zero polynomial), an empty code (the
    unknot) ``(1,)``.

    Notes
    -----
    Polynomial, so it has no size limit: one fraction-free (Bareiss) determinant of an
    ``(n - 1) x (n - 1)`` integer matrix, ``O(n**3)`` exact operations on integers of
    ``O(n**2)`` bits, about ``O(n**5)`` bit operations with Python's multiplication. In
    practice the time grows about 50x per doubling of the crossings (0.2 s at 60 crossings,
    10 s at 120 on a loaded 2-core machine): simplify a large diagram first.

    Examples
    --------
    >>> alexander_polynomial([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # 3_1
    (1, -1, 1)
    >>> alexander_polynomial([(4, 2, 5, 1), (8, 6, 1, 5), (6, 3, 7, 4), (2, 7, 3, 8)])  # 4_1
    (1, -3, 1)
    >>> alexander_polynomial([(1, 3, 2, 4), (3, 1, 4, 2)])  # the Hopf link
    (1, -1)
    """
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
    if len(arcs) != n:  # a component without under-passes: the diagram is split
        return ()
    base = 1 << (2 * n + 8)  # |coefficient| <= 4**n, so balanced base-B digits are exact
    matrix = [[0] * n for _ in range(n)]
    for x, (a, b, c, _) in enumerate(pd):
        o, i, j = column[find(b)], column[find(a)], column[find(c)]
        if forward[x]:  # negative crossing: x_c = x_o^-1 x_a x_o, row times t
            entries = ((o, base - 1), (i, 1), (j, -base))
        else:  # positive crossing: x_c = x_o x_a x_o^-1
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


def _find(parent: list[int], e: int) -> int:
    while parent[e] != e:
        parent[e] = parent[parent[e]]
        e = parent[e]
    return e


def jones_polynomial(pd: PD, *, max_crossings: int = 16) -> dict[Fraction, int]:
    """Return the Jones polynomial of an oriented PD code, as ``{exponent of t: coefficient}``.

    Computed from Kauffman's bracket, ``V(t) = (-A**3)**(-w) <D>`` with ``A = t**(-1/4)``; links
    with an even number of components have half-integer exponents.

    Parameters
    ----------
    pd : sequence of (int, int, int, int)
        The PD code.
    max_crossings : int, default 16
        Refuse larger diagrams, before any work: the state sum has ``2**n`` terms for ``n``
        crossings (16 crossings take about a second; each one more doubles it).

    Raises
    ------
    SizeLimitError
        If the diagram has more than `max_crossings` crossings (also a ``ValueError``).

    Examples
    --------
    >>> v = jones_polynomial([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # 3_1: t + t^3 - t^4
    >>> sorted((str(e), c) for e, c in v.items())
    [('1', 1), ('3', 1), ('4', -1)]
    """
    n = len(pd)
    if n > max_crossings:
        raise SizeLimitError(
            f"the Jones state sum of a diagram with {n} crossings has 2**{n} terms, over the "
            f"limit max_crossings={max_crossings}; simplify the diagram first (for instance "
            "with knotgraph.reduce) or raise max_crossings",
            limit=max_crossings,
            size=n,
        )
    edges = sorted({e for crossing in pd for e in crossing})
    index = {e: i for i, e in enumerate(edges)}
    # bracket as {exponent of A: coefficient}
    loops_hist: dict[tuple[int, int], int] = {}
    for state in range(1 << n):
        parent = list(range(len(edges)))
        a_count = 0
        for x, (a, b, c, d) in enumerate(pd):
            if state >> x & 1:  # B-smoothing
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
        # (-A^2 - A^-2)^(loops - 1)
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
            # (-A^3)^(-w) A^e, then A = t^(-1/4)
            exponent_a = e - 3 * w
            coefficient = c * (-1) ** (w % 2)
            t = Fraction(-exponent_a, 4)
            result[t] = result.get(t, 0) + coefficient
    return {e: c for e, c in sorted(result.items()) if c}
