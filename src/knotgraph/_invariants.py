"""Knot and link invariants of PD codes, computed natively (no computer-algebra dependency).

* :func:`jones_polynomial`: the Jones polynomial from Kauffman's bracket [2]_, contracted
  crossing by crossing along a good order (a *tangle contraction*): the cost grows with the
  diagram's *width* (how many strands join the crossings done to those still to do), not with
  ``2**n``.
* :func:`alexander_polynomial`: the one-variable Alexander polynomial, the determinant of a
  first minor of the Alexander matrix of the Wirtinger presentation (Fox calculus, [1]_),
  evaluated modulo a few word-sized primes at enough integer points by a frontal elimination in
  the same good order (numpy, vectorised over the points and primes), then interpolated and
  lifted by the Chinese remainder theorem, with a proven bound on the coefficients: exact.
* :func:`writhe`: the sum of the crossing signs.

All take PD codes in the KnotInfo convention (see :data:`knotgraph.PDCode`), for instance from
:func:`knotgraph.closure_pd`, simplify them first (:func:`knotgraph.simplify_pd`, R1 and R2)
and return a :class:`knotgraph.LaurentPolynomial`.

The contraction order
---------------------
Both polynomials process the crossings in one order, chosen greedily: start from a crossing,
then repeatedly take the crossing with the most edges to the crossings taken so far (ties: the
lowest index). The *width* after each step is the number of edges with one end among the
crossings taken and one among the rest; the order's width is its largest. The greedy order is
tried from several starts (every crossing up to 64 crossings, else 64 starts spread evenly) and
the one with the smallest width kept (ties: the smallest sum of ``2**width`` over the steps,
then the earliest start), so the width is known before any polynomial work starts. A
diagram's width is at least about the square root of its crossings for a grid-like diagram and
small (4 to 12) for the closures of the catalogue's knots and for braid-like diagrams.

References
----------
.. [1] R. H. Fox, "Free differential calculus. II", Annals of Mathematics 59 (1954) 196-210.
.. [2] L. H. Kauffman, "State models and the Jones polynomial", Topology 26 (1987) 395-407.
.. [3] D. Bar-Natan, "Fast Khovanov homology computations", Journal of Knot Theory and Its
   Ramifications 16 (2007) 243-255 (the contraction order of planar tangles).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from knotgraph._disjoint import DisjointSets
from knotgraph._laurent import LaurentPolynomial
from knotgraph.exceptions import InvalidCodeError, SizeLimitError

__all__ = [
    "DEFAULT_MAX_STATES",
    "DEFAULT_MAX_WIDTH",
    "alexander_polynomial",
    "contraction_width",
    "jones_polynomial",
    "writhe",
]

PD = Sequence[Sequence[int]]
Crossing = tuple[int, int, int, int]

DEFAULT_MAX_WIDTH = 24
"""The widest diagram :func:`jones_polynomial` contracts by default (see its Notes)."""

DEFAULT_MAX_STATES = 1 << 20
"""The most Temperley-Lieb states :func:`jones_polynomial` keeps at one step by default."""


def _pd_crossings(pd: PD) -> list[Crossing]:
    """`pd` as a list of 4-tuples of ints (rule ``pd-crossing-size`` otherwise)."""
    out: list[Crossing] = []
    for x, crossing in enumerate(pd):
        labels = tuple(crossing)
        if len(labels) != 4 or not all(type(v) is int for v in labels):
            raise InvalidCodeError(
                f"crossing {x} {list(labels)} of a closed PD code must be four integer edge labels",
                rule="pd-crossing-size",
            )
        out.append((labels[0], labels[1], labels[2], labels[3]))
    return out


def _check_pd(pd: PD) -> list[Crossing]:
    """`pd` as a list of 4-tuples of ints, each label on exactly two crossing positions."""
    out = _pd_crossings(pd)
    count: dict[int, int] = {}
    for labels in out:
        for e in labels:
            count[e] = count.get(e, 0) + 1
    for e, k in count.items():
        if k != 2:
            raise InvalidCodeError(
                f"edge {e} appears {k} time(s); in a closed PD code every edge joins two "
                "crossing positions",
                rule="pd-edge-twice",
            )
    return out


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


def _simplified(pd: PD) -> tuple[list[Crossing], int]:
    """`pd` checked and simplified by R1 and R2, and the number of unknotted components split
    off (which a PD code cannot show)."""
    from knotgraph._simplify import _simplify

    return _simplify(pd, free=True)


# -- the contraction order ---------------------------------------------------------------------


@dataclass(frozen=True)
class _Order:
    crossings: tuple[int, ...]  # the order
    widths: tuple[int, ...]  # the width after each step

    @property
    def width(self) -> int:
        return max(self.widths, default=0)


def _greedy(pd: Sequence[Crossing], start: int, ends: dict[int, tuple[int, int]]) -> _Order:
    n = len(pd)
    shared = [0] * n
    done = [False] * n
    heap = [(0, x) for x in range(n) if x != start]
    heapq.heapify(heap)
    heapq.heappush(heap, (-5, start))  # first, whatever it shares
    order: list[int] = []
    widths: list[int] = []
    width = 0
    while heap:
        key, x = heapq.heappop(heap)
        if done[x] or (key != -shared[x] and key != -5):
            continue
        done[x] = True
        order.append(x)
        loops = sum(1 for e in pd[x] if ends[e] == (x, x))  # slots on an edge from x to x
        width += 4 - 2 * shared[x] - loops
        widths.append(width)
        for e in pd[x]:
            a, b = ends[e]
            y = b if a == x else a
            if not done[y]:
                shared[y] += 1
                heapq.heappush(heap, (-shared[y], y))
    return _Order(tuple(order), tuple(widths))


def _edge_ends(pd: Sequence[Crossing]) -> dict[int, tuple[int, int]]:
    where: dict[int, list[int]] = {}
    for x, crossing in enumerate(pd):
        for e in crossing:
            where.setdefault(e, []).append(x)
    return {e: (xs[0], xs[1]) for e, xs in where.items()}


def _order(pd: Sequence[Crossing], starts: int = 64) -> _Order:
    """The greedy contraction order of the module documentation, tried from `starts` starts."""
    n = len(pd)
    if n == 0:
        return _Order((), ())
    ends = _edge_ends(pd)
    tried = range(n) if n <= starts else sorted({i * n // starts for i in range(starts)})
    best: tuple[tuple[int, int, int], _Order] | None = None
    for s in tried:
        order = _greedy(pd, s, ends)
        key = (order.width, sum(1 << w for w in order.widths), s)
        if best is None or key < best[0]:
            best = (key, order)
    assert best is not None
    return best[1]


def contraction_width(pd: PD) -> int:
    """Return the width of the contraction order that :func:`jones_polynomial` would use.

    The largest number of edges joining the crossings processed to the others along the greedy
    order of the module documentation, after simplifying `pd` with
    :func:`knotgraph.simplify_pd`; :func:`jones_polynomial`'s cost grows with it.

    Examples
    --------
    >>> contraction_width([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # 3_1
    4
    """
    return _order(_simplified(pd)[0]).width


# -- the Jones polynomial by tangle contraction ------------------------------------------------

# Smoothings of a crossing (a, b, c, d): A joins slots 0-1 and 2-3, B joins 0-3 and 1-2.
_SMOOTHINGS = ((1, 0, 3, 2), (3, 2, 1, 0))

_Endpoint = tuple[int, int]  # (0, i): the outer partner of closed position i; (1, j): new slot j


def _endpoint(node: tuple[str, int]) -> _Endpoint:
    return (1, node[1]) if node[0] == "n" else (0, node[1])


def _plan(
    pattern: tuple[int, ...],
    closed_slot: Sequence[int],
    slot_kind: Sequence[tuple[int, int]],
    smoothing: Sequence[int],
) -> tuple[tuple[tuple[_Endpoint, _Endpoint], ...], int]:
    """How one crossing joins a state's strands, for one smoothing.

    `pattern[i]` is the index of the closed boundary point that closed point ``i`` is matched
    to in the state, or -1 when it is matched to a point that stays on the boundary;
    `closed_slot[i]` is the crossing slot on closed point ``i``; `slot_kind[j]` is ``(0, i)``
    for a slot on closed point ``i``, ``(1, j)`` for a slot on a new boundary edge, ``(2, k)``
    for a slot on an edge that returns to slot ``k`` of the same crossing. Returns the pairs of
    endpoints now joined (``(0, i)``: the point matched to closed point ``i``, which stays;
    ``(1, j)``: the new boundary edge at slot ``j``) and the number of loops closed.
    """
    adjacent: dict[tuple[str, int], list[tuple[tuple[str, int], int]]] = {}
    count = 0

    def link(u: tuple[str, int], v: tuple[str, int]) -> None:
        nonlocal count
        adjacent.setdefault(u, []).append((v, count))
        adjacent.setdefault(v, []).append((u, count))
        count += 1

    for i, partner in enumerate(pattern):
        if partner < 0:
            link(("c", i), ("x", i))
        elif i < partner:
            link(("c", i), ("c", partner))
        link(("c", i), ("s", closed_slot[i]))
    for j in range(4):
        if j < smoothing[j]:
            link(("s", j), ("s", smoothing[j]))
        kind, v = slot_kind[j]
        if kind == 1:
            link(("s", j), ("n", j))
        elif kind == 2 and j < v:
            link(("s", j), ("s", v))
    seen: set[tuple[str, int]] = set()

    def walk(node: tuple[str, int]) -> tuple[str, int]:
        """From `node` along links never used twice, to an endpoint or back to `node`."""
        came = -1
        current = node
        while True:
            seen.add(current)
            step = next((nl for nl in adjacent[current] if nl[1] != came), None)
            if step is None:  # an endpoint, reached
                return current
            current, came = step
            if current == node or current[0] in "xn":
                seen.add(current)
                return current

    pairs: list[tuple[_Endpoint, _Endpoint]] = []
    for node in sorted(adjacent):
        if node[0] in "xn" and node not in seen:
            other = walk(node)
            pairs.append((_endpoint(node), _endpoint(other)))
    loops = 0
    for node in sorted(adjacent):
        if node not in seen:
            walk(node)
            loops += 1
    return tuple(pairs), loops


def _bracket(pd: Sequence[Crossing], order: _Order, max_states: int) -> dict[int, int]:
    """Kauffman's bracket ``<D>`` (with ``<O> = 1``) as ``{exponent of A: coefficient}``.

    The states are perfect matchings of the boundary points (positions ``0 .. width - 1``,
    reused as edges leave the boundary), a tuple holding each position's partner (-1 for a free
    position); each maps to a polynomial in ``A`` encoded as one integer, its value at
    ``A = 2**bits`` after shifting every exponent up by `offset` (Kronecker substitution):
    adding polynomials is adding integers, multiplying by ``A**k`` shifting them. Every partial
    sum has exponents in ``[-5n, 5n]`` (``|#A - #B| <= n`` smoothings and at most ``2n`` loops,
    each loop using one of the ``2n`` arcs of the smoothings, each contributing ``d**loops``
    with exponents ``-2 loops .. 2 loops``) and coefficients summing in absolute value to at
    most ``2**n * 2**(2n)``, so ``bits = 3n + 2`` keeps the balanced digits exact.
    """
    n = len(pd)
    bits = 3 * n + 2
    offset = 5 * n + 1
    ends = _edge_ends(pd)
    width = max(order.width, 1)
    free = list(range(width))
    heapq.heapify(free)
    position: dict[int, int] = {}
    states: dict[tuple[int, ...], int] = {tuple([-1] * width): 1 << (bits * offset)}
    for x in order.crossings:
        labels = pd[x]
        closed: list[int] = []  # boundary positions closed at x
        closed_slot: list[int] = []
        slot_kind: list[tuple[int, int]] = []
        new_slots: list[int] = []
        for j, e in enumerate(labels):
            if e in position:
                slot_kind.append((0, len(closed)))
                closed.append(position.pop(e))
                closed_slot.append(j)
            elif ends[e] == (x, x):
                slot_kind.append((2, next(k for k in range(4) if k != j and labels[k] == e)))
            else:
                slot_kind.append((1, j))
                new_slots.append(j)
        for c in closed:
            heapq.heappush(free, c)
        new_position = {}
        for j in new_slots:
            new_position[j] = heapq.heappop(free)
            position[labels[j]] = new_position[j]
        index_of = {c: i for i, c in enumerate(closed)}
        plans: dict[
            tuple[int, ...],
            list[tuple[tuple[tuple[_Endpoint, _Endpoint], ...], list[tuple[int, int]]]],
        ] = {}
        out: dict[tuple[int, ...], int] = {}
        for state, value in states.items():
            pattern = tuple(index_of.get(state[c], -1) for c in closed)
            plan = plans.get(pattern)
            if plan is None:
                plan = plans[pattern] = [
                    _with_factor(*_plan(pattern, closed_slot, slot_kind, smoothing), a_power, bits)
                    for smoothing, a_power in zip(_SMOOTHINGS, (1, -1), strict=True)
                ]
            for pairs, factor in plan:
                m = list(state)
                for c in closed:
                    m[c] = -1
                for (ku, u), (kv, v) in pairs:
                    pu = new_position[u] if ku else state[closed[u]]
                    pv = new_position[v] if kv else state[closed[v]]
                    m[pu] = pv
                    m[pv] = pu
                key = tuple(m)
                total = out.get(key, 0)
                for shift, coefficient in factor:
                    total += coefficient * (value << shift if shift >= 0 else value >> -shift)
                if total:
                    out[key] = total
                else:
                    out.pop(key, None)
        if len(out) > max_states:
            raise SizeLimitError(
                f"the bracket contraction reached {len(out)} states at step {len(order.crossings)}"
                f" of crossing {x}, over the budget max_states={max_states}",
                limit=max_states,
                size=len(out),
            )
        states = out
    value = sum(states.values())
    bracket: dict[int, int] = {}
    base = 1 << bits
    exponent = -offset
    while value:
        digit = value & (base - 1)
        if digit >= base >> 1:
            digit -= base
        if digit:
            bracket[exponent] = digit
        value = (value - digit) >> bits
        exponent += 1
    return _divide_by_loop(bracket)


def _with_factor(
    pairs: tuple[tuple[_Endpoint, _Endpoint], ...], loops: int, a_power: int, bits: int
) -> tuple[tuple[tuple[_Endpoint, _Endpoint], ...], list[tuple[int, int]]]:
    """`pairs` with ``A**a_power * d**loops`` as (bit shift, coefficient) terms, d = -A^2 - A^-2."""
    factor = {a_power: 1}
    for _ in range(loops):
        nxt: dict[int, int] = {}
        for e, c in factor.items():
            nxt[e + 2] = nxt.get(e + 2, 0) - c
            nxt[e - 2] = nxt.get(e - 2, 0) - c
        factor = nxt
    return pairs, [(e * bits, c) for e, c in sorted(factor.items()) if c]


def _divide_by_loop(poly: dict[int, int]) -> dict[int, int]:
    """``poly / d`` for ``d = -A**2 - A**-2``, exactly (`poly` counts every loop of a state)."""
    if not poly:
        return {}
    # poly / d = -A**2 * poly / (A**4 + 1): long division from the top exponent down.
    rest = {e + 2: -c for e, c in poly.items()}
    quotient: dict[int, int] = {}
    low = min(rest)
    top = max(rest)
    while top >= low + 4:
        c = rest.pop(top, 0)
        if c:
            quotient[top - 4] = c
            rest[top - 4] = rest.get(top - 4, 0) - c
        top -= 1
    if any(rest.values()):
        raise AssertionError(f"the bracket sum {poly} is not a multiple of the loop value")
    return quotient


def jones_polynomial(
    pd: PD,
    *,
    max_width: int = DEFAULT_MAX_WIDTH,
    max_states: int = DEFAULT_MAX_STATES,
    simplify: bool = True,
) -> LaurentPolynomial:
    """Return the Jones polynomial ``V(t)`` of an oriented PD code.

    ``V(t) = (-A**3)**(-w) <D>`` at ``A = t**(-1/4)``, with ``w`` the writhe and ``<D>``
    Kauffman's bracket; links with an even number of components have half-integer exponents.

    Parameters
    ----------
    pd : sequence of (int, int, int, int)
        The PD code (KnotInfo convention); ``[]`` is the unknot.
    max_width : int, default 24
        Refuse, before any work, a diagram whose contraction order (see the module
        documentation) is wider: see Notes.
    max_states : int, default 2**20
        Stop with :class:`~knotgraph.exceptions.SizeLimitError` when more states than this
        are alive after one step (a budget checked during the work).
    simplify : bool, default True
        Simplify the code first with :func:`knotgraph.simplify_pd` (R1, R2): the same
        polynomial, fewer crossings.

    Returns
    -------
    LaurentPolynomial

    Raises
    ------
    SizeLimitError
        If the width exceeds `max_width` (before work) or the states exceed `max_states`
        (also a ``ValueError``).
    InvalidCodeError
        If `pd` is not a closed PD code (a crossing of other than four integer labels, an edge
        label not used exactly twice).

    Notes
    -----
    The bracket is contracted crossing by crossing along the module's greedy order: after each
    step the crossings done form a tangle whose ``w`` boundary points are the edges to the
    crossings still to do, and the partial bracket is a sum over the perfect matchings of those
    points (Temperley-Lieb states) with polynomial coefficients in ``A``. Adding a crossing
    splits each state in two (its A and B smoothings), joins the strands through it and turns
    each closed loop into a factor ``d = -A**2 - A**-2``. The matchings of one boundary circle
    realised by a planar tangle do not cross, so there are at most ``Catalan(w / 2)`` of them
    (at most ``(w - 1)!!`` when the boundary points lie on several circles); the work is
    ``O(n * S * w)`` integer operations on integers of ``O(n**2)`` bits, for ``n`` crossings
    and ``S`` the largest number of states, instead of the state sum's ``2**n``. ``w`` is at most
    `max_width` (checked before work starts) and ``S`` at most `max_states` (checked after
    each step). At the default limits a step costs at most about ``2 * 2**20`` state updates;
    the 60-crossing diagrams of benchmarks/bench_invariants.py have width 8 to 10 and take under
    0.1 s.

    Examples
    --------
    >>> print(jones_polynomial([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]))  # 3_1
    t+ t^3-t^4
    >>> print(jones_polynomial([(1, 3, 2, 4), (3, 1, 4, 2)]))  # a Hopf link
    -t^(1/2)-t^(5/2)
    """
    code, free = _simplified(pd) if simplify else (_check_pd(pd), 0)
    order = _order(code)
    if order.width > max_width:
        raise SizeLimitError(
            f"the Jones contraction of this {len(code)}-crossing diagram has width "
            f"{order.width}, over the limit max_width={max_width} (its cost grows like the "
            "Catalan number of half the width); simplify the diagram or raise max_width",
            limit=max_width,
            size=order.width,
        )
    circle = LaurentPolynomial({Fraction(1, 2): -1, Fraction(-1, 2): -1})  # a split unknot
    if not code:
        return circle ** max(free - 1, 0)
    bracket = _bracket(code, order, max_states)
    w = writhe(code)
    result: dict[Fraction, int] = {}
    for e, c in bracket.items():
        # (-A^3)^(-w) A^e, then A = t^(-1/4)
        t = Fraction(-(e - 3 * w), 4)
        result[t] = result.get(t, 0) + c * (-1) ** (w % 2)
    return LaurentPolynomial(result) * circle**free


# -- the Alexander polynomial by modular frontal elimination -----------------------------------

_FRONT_BYTES = 1 << 26  # the front arrays of one chunk of evaluations stay under 64 MiB


def _is_prime(p: int) -> bool:
    """Deterministic Miller-Rabin for p < 3,215,031,751 (bases 2, 3, 5, 7)."""
    if p < 2:
        return False
    for q in (2, 3, 5, 7):
        if p % q == 0:
            return p == q
    d, r = p - 1, 0
    while d % 2 == 0:
        d, r = d // 2, r + 1
    for a in (2, 3, 5, 7):
        x = pow(a, d, p)
        if x in (1, p - 1):
            continue
        for _ in range(r - 1):
            x = x * x % p
            if x == p - 1:
                break
        else:
            return False
    return True


_PRIMES: list[int] = []


def _primes(count: int) -> list[int]:
    """The `count` largest primes below ``2**31`` (products of two fit in an int64)."""
    candidate = _PRIMES[-1] - 2 if _PRIMES else (1 << 31) - 1
    while len(_PRIMES) < count:
        if _is_prime(candidate):
            _PRIMES.append(candidate)
        candidate -= 2
    return _PRIMES[:count]


@dataclass(frozen=True)
class _AlexanderMatrix:
    """A first minor of the Alexander matrix in elimination order, and its schedule."""

    rows: tuple[tuple[tuple[int, int, int], ...], ...]  # per row: (column, a, b) for a + b*t
    schedule: tuple[tuple[int, ...], ...]  # per row: the columns fully summed after it
    row_slots: int  # the most rows in the front at once
    column_slots: int  # the most columns in the front at once
    bound_squared: int  # (a bound on every |coefficient| of the determinant) ** 2


def _alexander_matrix(pd: Sequence[Crossing], order: _Order) -> _AlexanderMatrix | None:
    """The minor without the last row in `order` and one column; None where it vanishes (a
    split diagram, a column of zeros, more columns than rows to pivot on)."""
    n = len(pd)
    forward = _over_directions(pd)
    sets = DisjointSets()
    for _, b, _, d in pd:
        sets.union(b, d)
    for a, _, c, _ in pd:
        sets.find(a), sets.find(c)
    arcs = {sets.find(e) for e in sets}
    if len(arcs) != n:  # a component without under-passes: the diagram is split
        return None
    rows: list[dict[int, tuple[int, int]]] = []
    for x in order.crossings[:-1]:
        a, b, c, _ = pd[x]
        o, i, j = sets.find(b), sets.find(a), sets.find(c)
        if forward[x]:  # negative crossing: x_c = x_o^-1 x_a x_o: (t - 1) x_o + x_a - t x_c
            entries = ((o, -1, 1), (i, 1, 0), (j, 0, -1))
        else:  # positive crossing: x_c = x_o x_a x_o^-1: (1 - t) x_o + t x_a - x_c
            entries = ((o, 1, -1), (i, 0, 1), (j, -1, 0))
        row: dict[int, tuple[int, int]] = {}
        for col, u, v in entries:
            p, q = row.get(col, (0, 0))
            row[col] = (p + u, q + v)
        rows.append(row)
    dropped = sets.find(pd[order.crossings[-1]][1])  # the columns sum to zero: drop any one
    last: dict[int, int] = {}
    for k, row in enumerate(rows):
        for col in row:
            if col != dropped:
                last[col] = k
    if len(last) != n - 1:  # a column of zeros: the minor vanishes
        return None
    column: dict[int, int] = {}  # elimination order
    schedule: list[tuple[int, ...]] = []
    for k in range(len(rows)):
        done = sorted(col for col, at in last.items() if at == k)
        for col in done:
            column[col] = len(column)
        schedule.append(tuple(column[col] for col in done))
    bound = 1
    front_rows = front_cols = 0
    rows_in = cols_in = 0
    seen: set[int] = set()
    out_rows: list[tuple[tuple[int, int, int], ...]] = []
    for k, row in enumerate(rows):
        kept = tuple(sorted((column[c], u, v) for c, (u, v) in row.items() if c != dropped))
        out_rows.append(kept)
        bound *= sum((abs(u) + abs(v)) ** 2 for _, u, v in kept)
        rows_in += 1
        cols_in += sum(1 for c, _, _ in kept if c not in seen)
        seen.update(c for c, _, _ in kept)
        front_rows, front_cols = max(front_rows, rows_in), max(front_cols, cols_in)
        rows_in -= len(schedule[k])
        cols_in -= len(schedule[k])
        if rows_in < 0:  # more columns fully summed than rows to pivot on: singular
            return None
    return _AlexanderMatrix(tuple(out_rows), tuple(schedule), front_rows, front_cols, bound)


def _modpow(base: np.ndarray, exponent: np.ndarray, modulus: np.ndarray) -> np.ndarray:
    """``base ** exponent % modulus`` elementwise (int64, moduli below ``2**31``)."""
    result = np.ones_like(base)
    base = base % modulus
    exponent = exponent.copy()
    while np.any(exponent):
        odd = (exponent & 1).astype(bool)
        result = np.where(odd, result * base % modulus, result)
        base = base * base % modulus
        exponent >>= 1
    return result


def _front_determinants(matrix: _AlexanderMatrix, t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The minor's determinant at ``t[b]`` modulo ``p[b]`` for each b, by frontal elimination.

    Rows enter the front in the order's sequence; a column is eliminated as soon as every row
    using it is in, pivoting (per evaluation) on the first front row with a non-zero entry, so
    a zero pivot never stops it; the sign of each pivot's position is tracked in the global
    (entry order of rows, elimination order of columns) matrix. Each update touches only the
    rows that may be non-zero in the column and the columns they may use (a structure shared
    by every evaluation: the union over the possible pivots).
    """
    batch = len(t)
    big = np.iinfo(np.int64).max
    # evaluations last: every entry of the front is a contiguous vector over the evaluations
    front = np.zeros((max(matrix.row_slots, 1), max(matrix.column_slots, 1), batch), np.int64)
    ids = np.full(front.shape[:1], big, dtype=np.int64)[:, None].repeat(batch, axis=1)
    det = np.ones(batch, dtype=np.int64)
    scale = np.ones(batch, dtype=np.int64)
    parity = np.zeros(batch, dtype=np.int64)
    everyone = np.arange(batch)
    free_rows = list(range(front.shape[0] - 1, -1, -1))
    free_cols = list(range(front.shape[1] - 1, -1, -1))
    active: list[int] = []
    structure: dict[int, set[int]] = {}  # row slot -> column slots that may be non-zero
    column_slot: dict[int, int] = {}
    for k, (row, eliminate) in enumerate(zip(matrix.rows, matrix.schedule, strict=True)):
        s = free_rows.pop()
        active.append(s)
        ids[s] = k
        structure[s] = set()
        for col, u, v in row:
            if col not in column_slot:
                column_slot[col] = free_cols.pop()
            front[s, column_slot[col]] = (u + v * t) % p
            structure[s].add(column_slot[col])
        for col in eliminate:
            cc = column_slot.pop(col)
            rows = [r for r in active if cc in structure[r]]
            if not rows:  # a column of zeros
                return np.zeros(batch, dtype=np.int64)
            used = sorted(set().union(*(structure[r] for r in rows)))
            index = np.ix_(rows, used)
            block = front[index]  # (rows, used, batch)
            entries = block[:, used.index(cc)]  # (rows, batch)
            pick = np.argmax(entries != 0, axis=0)
            pivot = entries[pick, everyone]
            det = det * pivot % p
            pivot_id = ids[np.array(rows)[pick], everyone]
            parity ^= np.sum(ids[active] < pivot_id, axis=0) & 1
            # fraction-free: row <- pivot * row - entry * pivot_row scales each other row by
            # the pivot; the scales are divided out once, at the end
            for _ in range(len(rows) - 1):
                scale = scale * pivot % p
            pivot_row = block[pick, :, everyone].T  # (used, batch)
            block = (block * pivot - entries[:, None, :] * pivot_row) % p
            # the pivot row is now zero: the last of `rows` moves into its slot, freeing it
            last = len(rows) - 1
            block[pick, :, everyone] = block[last].T
            block[last] = 0
            front[index] = block
            freed = rows[-1]
            slots = np.array(rows)[pick]
            ids[slots, everyone] = ids[freed]
            ids[freed] = big
            active.remove(freed)
            free_rows.append(freed)
            free_cols.append(cc)
            rest = set(used) - {cc}
            for r in rows:
                structure[r] = set(rest)
            del structure[freed]
    det = det * _modpow(scale, p - 2, p) % p  # 0 where a pivot was 0: the determinant is 0
    signed: np.ndarray = np.where(parity == 1, (p - det) % p, det)
    return signed


def _interpolate(values: np.ndarray, primes: np.ndarray) -> np.ndarray:
    """Coefficients (low first) of the polynomials through ``(x, values[:, x - 1])``, x = 1..N,
    modulo ``primes`` (one row each): Newton's divided differences, then the monomial basis."""
    count, points = values.shape
    pc = primes[:, None]
    a = values.copy()
    for j in range(1, points):
        inverse = np.array([pow(j, int(q) - 2, int(q)) for q in primes], dtype=np.int64)
        a[:, j:] = (a[:, j:] - a[:, j - 1 : -1]) % pc * inverse[:, None] % pc
    coefficients = np.zeros((count, points), dtype=np.int64)
    for j in range(points - 1, -1, -1):  # c = c * (t - x_j) + a_j, x_j = j + 1
        shifted = np.zeros_like(coefficients)
        shifted[:, 1:] = coefficients[:, :-1]
        coefficients = (shifted - (j + 1) * coefficients % pc) % pc
        coefficients[:, 0] = (coefficients[:, 0] + a[:, j]) % primes
    return coefficients


def alexander_polynomial(pd: PD, *, simplify: bool = True) -> LaurentPolynomial:
    """Return the Alexander polynomial of a PD code, normalised up to the units ``+-t**k``.

    The canonical representative of :meth:`LaurentPolynomial.normalised`: lowest exponent 0,
    positive coefficient there (KnotInfo's form). A split link gives the zero polynomial, an
    empty code (the unknot) 1.

    Parameters
    ----------
    pd : sequence of (int, int, int, int)
        The PD code (KnotInfo convention).
    simplify : bool, default True
        Simplify the code first with :func:`knotgraph.simplify_pd` (R1, R2).

    Returns
    -------
    LaurentPolynomial

    Raises
    ------
    InvalidCodeError
        If `pd` is not a closed PD code.

    Notes
    -----
    Exact, and polynomial in the size, so it has no size limit. For ``n`` crossings the
    determinant ``D(t)`` of a first minor of the Alexander matrix has degree below ``n`` and,
    by Hadamard's inequality on the unit circle, coefficients at most
    ``B = prod_rows ||row||`` (each row's entries bounded by the sums of their coefficients'
    absolute values, so ``B <= 6**((n - 1) / 2)``). It is evaluated at ``t = 1 .. n`` modulo
    the ``P`` largest primes below ``2**31`` whose product exceeds ``2 B`` (``P`` about
    ``n / 24``), by a frontal elimination along the contraction order of the module
    documentation (numpy, all ``P * n`` evaluations at once; a zero pivot is stepped over by
    pivoting, so no evaluation fails), then interpolated and lifted by the Chinese remainder
    theorem. The work is ``O(n * P * n * r * c)`` for fronts of at most ``r`` rows and ``c``
    columns (about the contraction width), and the memory ``P * n * r * c`` words, computed in
    chunks of at most 64 MiB; the sizes are known before any array is allocated.

    Examples
    --------
    >>> print(alexander_polynomial([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]))  # 3_1
    1-t+ t^2
    >>> alexander_polynomial([(4, 2, 5, 1), (8, 6, 1, 5), (6, 3, 7, 4), (2, 7, 3, 8)])  # 4_1
    LaurentPolynomial('1-3*t+ t^2')
    >>> alexander_polynomial([(1, 3, 2, 4), (3, 1, 4, 2)]).coefficients  # the Hopf link
    (1, -1)
    """
    code, free = _simplified(pd) if simplify else (_check_pd(pd), 0)
    if free and (code or free > 1):  # a component split off by the simplification
        return LaurentPolynomial()
    if not code:
        return LaurentPolynomial({0: 1})
    matrix = _alexander_matrix(code, _order(code, starts=8))
    if matrix is None:
        return LaurentPolynomial()
    if not matrix.rows:  # one crossing: a 0 x 0 minor
        return LaurentPolynomial({0: 1})
    points = len(code)  # degree < n
    count = 1
    while math.prod(_primes(count)) ** 2 <= 4 * matrix.bound_squared:
        count += 1
    primes = np.array(_primes(count), dtype=np.int64)
    t_all = np.tile(np.arange(1, points + 1, dtype=np.int64), count)
    p_all = np.repeat(primes, points)
    per_evaluation = 8 * max(matrix.row_slots, 1) * max(matrix.column_slots, 1)
    chunk = max(1, _FRONT_BYTES // per_evaluation)
    values = np.concatenate(
        [
            _front_determinants(matrix, t_all[i : i + chunk], p_all[i : i + chunk])
            for i in range(0, len(t_all), chunk)
        ]
    ).reshape(count, points)
    residues = _interpolate(values, primes)
    modulus = math.prod(int(q) for q in primes)
    lifts = [modulus // int(q) for q in primes]
    weights = [m * pow(m, -1, int(q)) for m, q in zip(lifts, primes, strict=True)]
    coefficients = []
    for k in range(points):
        value = sum(int(residues[i, k]) * weights[i] for i in range(count)) % modulus
        coefficients.append(value - modulus if value > modulus // 2 else value)
    return LaurentPolynomial.from_coefficients(coefficients).normalised()
