"""Geometric builders: configurations from cable centrelines.

:func:`from_polylines` reads 3D centrelines (x, y on the table, z height) and decides every stack
from the heights; :func:`from_stacked_polylines` reads 2D centrelines plus an explicit stack at
each crossing, which is what a perception system outputs. Both share one implementation:

1. validate the polylines (shape, finite coordinates, no zero-length segment);
2. find every proper crossing of two segments of the projection: candidate pairs from a
   shapely ``STRtree`` over the segments' bounding boxes, exact tests in vectorised numpy,
   rejecting touching and overlapping segments (``degenerate="raise"``) or deciding them by a
   symbolic perturbation of the input (``degenerate="perturb"``);
3. merge crossings closer than `merge_radius` into stacked crossings (connected components,
   vectorised), cut each
   cable into *runs* through each merged crossing (one run = one pass);
4. order each crossing's passes (by height, or from the given stack) and assemble the
   :class:`~knotgraph.Configuration` with its geometry and planar map.

The rules for degenerate geometry and for merging are documented in :func:`from_polylines`.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import heapq
import math
import numbers
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from itertools import chain
from typing import Any, Literal, TypeAlias, TypeVar

import numpy as np
import numpy.typing as npt
import shapely

from knotgraph._model import (
    COORDINATE_LIMIT,
    Bounds,
    Configuration,
    HalfEdge,
    Point,
    _construct_parts,
    _gather,
    _Parts,
    _unique_sorted,
    check_coordinates,
)
from knotgraph._numeric import arctan2, dot
from knotgraph.exceptions import GeometryError

__all__ = [
    "DEFAULT_MERGE_RADIUS",
    "HEIGHT_TOLERANCE",
    "TOUCH_TOLERANCE",
    "StackEntry",
    "Stacks",
    "from_polylines",
    "from_stacked_polylines",
]

#: Default merge radius in metres: the cable diameter (5 mm).
DEFAULT_MERGE_RADIUS = 0.005

#: Distance (metres) under which a polyline point counts as lying on a segment, under which
#: a segment counts as having zero length, and under which two pairwise crossings are at one
#: point (one stacked crossing).
TOUCH_TOLERANCE = 1e-9

#: Default tolerance (metres) under which two passes of a crossing have equal heights.
HEIGHT_TOLERANCE = 1e-6

FloatArray: TypeAlias = npt.NDArray[np.float64]
IntArray: TypeAlias = npt.NDArray[np.int64]
BoolArray: TypeAlias = npt.NDArray[np.bool_]
_T = TypeVar("_T")

StackEntry: TypeAlias = str | tuple[str, int]
"""One pass in a stack: a cable name, or ``(cable name, occurrence)`` with occurrence 0 for the
first time that cable passes the crossing walking from its end 0."""

Stacks: TypeAlias = (
    Mapping[tuple[float, float], Sequence[StackEntry]]
    | Iterable[tuple[tuple[float, float], Sequence[StackEntry]]]
)
"""Crossing location (x, y) to its passes, top to bottom (a mapping or a sequence of pairs)."""


def _fail(message: str, rule: str) -> GeometryError:
    return GeometryError(message, rule=rule)


def _fmt(point: Any) -> str:
    return "(" + ", ".join(f"{float(v):.6g}" for v in point) + ")"


# -- input -------------------------------------------------------------------------------------


def _read_polylines(
    polylines: Sequence[npt.ArrayLike], dim: int, names: Sequence[str] | None
) -> tuple[list[str], list[FloatArray]]:
    """Validate the polylines' shape and values; return names and float arrays."""
    try:
        count = len(polylines)
    except TypeError:
        raise _fail(
            "polylines must be a sequence of arrays, one per cable", "polyline-shape"
        ) from None
    if count == 0:
        raise _fail("no polylines given; a configuration has at least one cable", "polyline-shape")
    if names is None:
        labels = [str(i) for i in range(count)]
    else:
        labels = [str(name) for name in names]
        if len(labels) != count:
            raise _fail(f"{len(labels)} names given for {count} polylines", "polyline-shape")
    arrays: list[FloatArray] = []
    for label, line in zip(labels, polylines, strict=True):
        try:
            array = np.asarray(line, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise _fail(
                f"cable {label!r}: polyline is not an array of numbers ({err})", "polyline-shape"
            ) from None
        if array.ndim != 2 or array.shape[1] != dim:
            raise _fail(
                f"cable {label!r}: polyline has shape {array.shape}; expected (N, {dim})",
                "polyline-shape",
            )
        if array.shape[0] < 2:
            raise _fail(
                f"cable {label!r}: polyline has {array.shape[0]} points; a cable needs two or more",
                "polyline-two-points",
            )
        finite = np.isfinite(array).all(axis=1)
        if not finite.all():
            bad = int(np.flatnonzero(~finite)[0])
            raise _fail(
                f"cable {label!r} point {bad} has a non-finite coordinate {_fmt(array[bad])}",
                "finite-coordinates",
            )
        far = np.abs(array).max(axis=1) > COORDINATE_LIMIT
        if far.any():  # the model's range, checked before any arithmetic can overflow
            bad = int(np.flatnonzero(far)[0])
            check_coordinates(tuple(float(v) for v in array[bad]), f"cable {label!r} point {bad}")
        arrays.append(array)
    return labels, arrays


@dataclass
class _Segments:
    """All segments of all cables, concatenated in cable order."""

    names: list[str]
    xy: list[FloatArray]  # per cable (n_i, 2)
    start: FloatArray  # (M, 2)
    end: FloatArray  # (M, 2)
    cable: IntArray  # (M,)
    local: IntArray  # (M,) index of the segment within its cable
    length: FloatArray  # (M,) projected length
    arc0: FloatArray  # (M,) arc length of the cable from end 0 to the segment's start

    def where(self, g: int) -> str:
        return f"cable {self.names[int(self.cable[g])]!r} segment {int(self.local[g])}"


def _segments(names: list[str], xy: list[FloatArray]) -> _Segments:
    starts = np.concatenate([line[:-1] for line in xy])
    ends = np.concatenate([line[1:] for line in xy])
    cable = np.concatenate([np.full(len(line) - 1, i, dtype=np.int64) for i, line in enumerate(xy)])
    local = np.concatenate([np.arange(len(line) - 1, dtype=np.int64) for line in xy])
    length = np.hypot(ends[:, 0] - starts[:, 0], ends[:, 1] - starts[:, 1])
    short = np.flatnonzero(length <= TOUCH_TOLERANCE)
    if short.size:
        g = int(short[0])
        raise _fail(
            f"cable {names[int(cable[g])]!r} segment {int(local[g])} has zero length: it joins "
            f"points {int(local[g])} and {int(local[g]) + 1} at "
            f"{_fmt(starts[g])} (projected length {length[g]:.3g} m <= {TOUCH_TOLERANCE:g} m); "
            f"remove repeated points",
            "zero-length-segment",
        )
    cumulative = np.cumsum(length)
    arc0 = cumulative - length
    first = np.flatnonzero(np.r_[True, cable[1:] != cable[:-1]])
    arc0 -= np.repeat(arc0[first], np.diff(np.r_[first, len(cable)]))
    return _Segments(names, xy, starts, ends, cable, local, length, arc0)


# -- candidate pairs ---------------------------------------------------------------------------


def _overlapping_boxes(
    x0: FloatArray, y0: FloatArray, x1: FloatArray, y1: FloatArray
) -> tuple[IntArray, IntArray]:
    """Each pair ``i < j`` of overlapping (closed) boxes once, from a shapely ``STRtree``.

    An R-tree query costs about ``log N`` per box plus its overlaps, however the boxes crowd:
    unlike a uniform grid it does not degrade when many boxes share one small spot.
    """
    empty = np.zeros(0, dtype=np.int64)
    if len(x0) < 2:
        return empty, empty
    boxes = shapely.box(x0, y0, x1, y1)
    found = shapely.STRtree(boxes).query(boxes)
    a, b = found[0].astype(np.int64), found[1].astype(np.int64)
    keep = a < b
    return a[keep], b[keep]


def _segment_pairs(seg: _Segments) -> tuple[IntArray, IntArray]:
    """Candidate pairs ``i < j`` of segments whose (slightly inflated) boxes overlap, sorted.

    Segments longer than the mean segment extent are cut into pieces no longer than that, so
    that a long diagonal segment's box does not cover a whole crowded spot it passes by.
    """
    s, e = seg.start, seg.end
    extent = np.maximum(np.abs(e[:, 0] - s[:, 0]), np.abs(e[:, 1] - s[:, 1]))
    span = float(
        max(
            np.ptp(np.r_[s[:, 0], e[:, 0]]),
            np.ptp(np.r_[s[:, 1], e[:, 1]]),
            TOUCH_TOLERANCE,
        )
    )
    cell = max(float(extent.mean()), span / 2.0**20, 4 * TOUCH_TOLERANCE)
    pieces = np.maximum(1, np.ceil(extent / cell)).astype(np.int64)
    if int(pieces.max()) == 1:
        parent, p0, p1 = np.arange(len(extent), dtype=np.int64), s, e
    else:
        parent = np.repeat(np.arange(len(extent), dtype=np.int64), pieces)
        k = np.arange(len(parent), dtype=np.int64) - np.repeat(np.cumsum(pieces) - pieces, pieces)
        m = pieces[parent].astype(np.float64)
        d = e[parent] - s[parent]
        p0 = s[parent] + d * (k / m)[:, None]
        p1 = s[parent] + d * ((k + 1) / m)[:, None]
    tol = 2 * TOUCH_TOLERANCE
    a, b = _overlapping_boxes(
        np.minimum(p0[:, 0], p1[:, 0]) - tol,
        np.minimum(p0[:, 1], p1[:, 1]) - tol,
        np.maximum(p0[:, 0], p1[:, 0]) + tol,
        np.maximum(p0[:, 1], p1[:, 1]) + tol,
    )
    a, b = parent[a], parent[b]
    # drop a segment against itself and against its neighbours along the same cable (they share
    # a vertex; folding back is checked separately)
    keep = (b - a > 1) | (seg.cable[a] != seg.cable[b])
    a, b = a[keep], b[keep]
    # one pair per two segments (pieces of one segment give repeats), in a fixed order whatever
    # order the tree reports them in
    key = _unique_sorted(a * len(extent) + b)
    return key // len(extent), key % len(extent)


# -- exact tests -------------------------------------------------------------------------------


def _cross(ux: FloatArray, uy: FloatArray, vx: FloatArray, vy: FloatArray) -> FloatArray:
    return ux * vy - uy * vx


def _point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    d = b - a
    t = np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d)
    foot = a + np.clip(t, 0.0, 1.0)[:, None] * d
    distance: FloatArray = np.hypot(p[:, 0] - foot[:, 0], p[:, 1] - foot[:, 1])
    return distance


def _check_folds(seg: _Segments) -> None:
    """Raise if a cable folds straight back onto itself at a vertex."""
    if len(seg.cable) < 2:
        return
    same = np.flatnonzero(seg.cable[1:] == seg.cable[:-1])
    if not same.size:
        return
    first, second = same, same + 1
    a0, a1 = seg.start[first], seg.end[first]
    b1 = seg.end[second]
    folded = (_point_segment_distance(b1, a0, a1) <= TOUCH_TOLERANCE) | (
        _point_segment_distance(a0, seg.start[second], b1) <= TOUCH_TOLERANCE
    )
    if folded.any():
        g = int(first[np.flatnonzero(folded)[0]])
        raise _fail(
            f"{seg.where(g)} and segment {int(seg.local[g]) + 1} overlap collinearly: the cable "
            f"folds straight back onto itself at point {int(seg.local[g]) + 1} "
            f"{_fmt(seg.end[g])}",
            "collinear-overlap",
        )


@dataclass
class _Events:
    """Pairwise crossings: segment ``i`` at parameter ``ti`` meets segment ``j`` at ``tj``."""

    i: IntArray
    j: IntArray
    ti: FloatArray
    tj: FloatArray
    point: FloatArray  # (E, 2)
    #: ti and tj in the perturbed input, as ratios num / den of polynomials in its eps (``(E, 3)``
    #: coefficients, den's leading one positive): they order crossings at one point along a
    #: segment as the perturbed input orders them (see `_order_at_one_point`)
    ti_num: FloatArray
    ti_den: FloatArray
    tj_num: FloatArray
    tj_den: FloatArray
    #: per event: 0, or where the two segments are parallel before the perturbation (a collinear
    #: overlap), the sign of cross(direction i, direction j) after it, which the tangents of the
    #: unperturbed segments cannot give
    turn: FloatArray


#: The degenerate-geometry modes of the builders (see :func:`from_polylines`, Notes).
Degenerate: TypeAlias = Literal["raise", "perturb"]

_DEGENERATE_MODES = ("raise", "perturb")


def _check_degenerate(degenerate: Any) -> Degenerate:
    """`degenerate` if it is one of the modes; a precise error naming the argument otherwise."""
    if isinstance(degenerate, str) and degenerate in _DEGENERATE_MODES:
        return "perturb" if degenerate == "perturb" else "raise"
    raise _fail(
        f"degenerate must be one of {', '.join(map(repr, _DEGENERATE_MODES))}, not {degenerate!r}",
        "degenerate-mode",
    )


def _mix(x: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """The splitmix64 finaliser: a fixed, platform-independent scrambling of 64-bit integers."""
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def _perturbation(n: int) -> FloatArray:
    """The directions ``w_0 .. w_n-1`` in which the symbolic perturbation moves the points.

    Points are numbered in cable order, then by their index along the cable (point ``k`` of
    cable ``c`` is number ``k`` plus the earlier cables' point counts). ``w_m``'s coordinates
    are ``h(2m) / 2**53 - 1/2`` and ``h(2m + 1) / 2**53 - 1/2`` with ``h`` the top 53 bits of
    the splitmix64 finaliser: fixed, in ``[-1/2, 1/2)``, exactly the same on every platform,
    and free of the linear relations (such as ``w_m-1 + w_m+1 = 2 w_m``) that would leave the
    ties of collinear pixel runs undecided.
    """
    k = np.arange(2 * n, dtype=np.uint64)
    with np.errstate(over="ignore"):
        h = _mix(k + np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(11)
    return (h.astype(np.float64) * 2.0**-53 - 0.5).reshape(n, 2)


def _orientation(
    s: FloatArray,
    e: FloatArray,
    r: FloatArray,
    ws: FloatArray | None = None,
    we: FloatArray | None = None,
    wr: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Orientation of point `r` against the directed segment ``s -> e``, as an expansion in eps.

    Returns ``(o0, o1, o2)`` with ``cross(e' - s', r' - s') = o0 + o1 eps + o2 eps**2`` for the
    points moved to ``p + eps w`` (`ws`, `we`, `wr` their directions). Without directions, only
    ``o0`` is meaningful (the others are zero). With them, ``o0`` is set to 0 when the triangle
    ``s e r`` is thinner than :data:`TOUCH_TOLERANCE` (its smallest height: ``|o0|`` over its
    longest side), so a near-touch is decided as an exact one. The test is symmetric in the
    triangle, so every way of computing one orientation agrees on whether it is degenerate.
    """
    d = e - s
    q = r - s
    o0 = _cross(d[:, 0], d[:, 1], q[:, 0], q[:, 1])
    if ws is None or we is None or wr is None:
        zero = np.zeros_like(o0)
        return o0, zero, zero
    f = r - e
    # (squares and sqrt, correctly rounded everywhere, rather than libm's hypot)
    longest = np.sqrt(
        np.maximum(
            np.maximum(
                d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1], q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1]
            ),
            f[:, 0] * f[:, 0] + f[:, 1] * f[:, 1],
        )
    )
    o0 = np.where(np.abs(o0) <= TOUCH_TOLERANCE * longest, 0.0, o0)
    dw, qw = we - ws, wr - ws
    o1 = _cross(d[:, 0], d[:, 1], qw[:, 0], qw[:, 1]) + _cross(dw[:, 0], dw[:, 1], q[:, 0], q[:, 1])
    o2 = _cross(dw[:, 0], dw[:, 1], qw[:, 0], qw[:, 1])
    return o0, o1, o2


def _sign(o: tuple[FloatArray, FloatArray, FloatArray]) -> FloatArray:
    """Sign of ``o0 + o1 eps + o2 eps**2`` for every small enough ``eps > 0``."""
    o0, o1, o2 = o
    sign: FloatArray = np.where(o0 != 0, np.sign(o0), np.where(o1 != 0, np.sign(o1), np.sign(o2)))
    return sign


def _take(
    o: tuple[FloatArray, FloatArray, FloatArray], mask: BoolArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    return o[0][mask], o[1][mask], o[2][mask]


def _limit_ratio(
    u: tuple[FloatArray, FloatArray, FloatArray], v: tuple[FloatArray, FloatArray, FloatArray]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The limit ``t0`` of ``u / (u - v)`` as eps -> 0, where `u` and `v` have opposite signs.

    ``t0`` is the ratio at the lowest order at which `u` and `v` are not both zero; without a
    perturbation (``u1 = v1 = 0``) it is ``u0 / (u0 - v0)``, the usual crossing parameter. Also
    returns the ratio's numerator and denominator as ``(n, 3)`` coefficients in eps, signed so
    that the denominator is positive for small eps.
    """
    first = (u[0] != 0) | (v[0] != 0)
    second = ~first & ((u[1] != 0) | (v[1] != 0))
    uk = np.where(first, u[0], np.where(second, u[1], u[2]))
    vk = np.where(first, v[0], np.where(second, v[1], v[2]))
    den = uk - vk
    with np.errstate(divide="ignore", invalid="ignore"):
        t0: FloatArray = np.clip(np.where(den != 0, uk / den, 0.5), 0.0, 1.0)
    num_poly = np.column_stack(u)
    den_poly = num_poly - np.column_stack(v)
    flip = np.where(den < 0, -1.0, 1.0)[:, None]
    return t0, num_poly * flip, den_poly * flip


#: Relative size under which a tie-breaking coefficient is rounding noise around zero.
_ROUNDING = 64 * float(np.finfo(np.float64).eps)


def _order_at_one_point(num: FloatArray, den: FloatArray, members: list[int]) -> list[int]:
    """`members` (crossings at one point of one segment) in their order along it once perturbed.

    Crossing ``k`` lies at parameter ``num[k](eps) / den[k](eps)``; two are compared by the sign
    of the leading coefficient of ``num_a den_b - num_b den_a`` beyond order 0 (at order 0 they
    tie: they are at one point), where a coefficient within rounding of zero (``_ROUNDING``
    times the size of its terms) counts as zero. A complete tie keeps the given order.
    """

    def product(p: list[float], q: list[float], k: int) -> float:
        # coefficient k of p * q, summed in a fixed order (deterministic on every platform)
        total = 0.0
        for m in range(max(0, k - 2), min(k, 2) + 1):
            total += p[m] * q[k - m]
        return total

    def compare(a: int, b: int) -> int:
        na, da, nb, db = num[a].tolist(), den[a].tolist(), num[b].tolist(), den[b].tolist()
        for k in range(1, 5):
            left, right = product(na, db, k), product(nb, da, k)
            size = abs(left) + abs(right)
            if abs(left - right) > _ROUNDING * size:  # (one that cancels to rounding is zero)
                return -1 if left < right else 1
        return 0

    return sorted(members, key=functools.cmp_to_key(compare))


def _find_events(seg: _Segments, degenerate: Degenerate = "raise") -> _Events:
    """Every proper crossing of two segments.

    With ``degenerate="raise"``, raise on touching or overlapping segments; with ``"perturb"``
    decide every degenerate orientation by the symbolic perturbation (see `_perturbation`).
    """
    perturb = degenerate == "perturb"
    if not perturb:
        _check_folds(seg)
    i, j = _segment_pairs(seg)
    a0, a1, b0, b1 = seg.start[i], seg.end[i], seg.start[j], seg.end[j]
    if not perturb:
        tol = TOUCH_TOLERANCE
        touch = np.zeros(len(i), dtype=np.int64) - 1  # touching endpoint: 0 b0, 1 b1, 2 a0, 3 a1
        for code, (p, s, e) in enumerate(((b0, a0, a1), (b1, a0, a1), (a0, b0, b1), (a1, b0, b1))):
            if len(i):
                hit = (_point_segment_distance(p, s, e) <= tol) & (touch < 0)
                touch[hit] = code
        bad = np.flatnonzero(touch >= 0)
        if bad.size:
            bad = bad[np.lexsort((j[bad], i[bad]))]
            for b in bad.tolist():  # an overlap is the more telling error; report it first
                _raise_overlap(seg, int(i[b]), int(j[b]))
            _raise_touch(seg, int(i[bad[0]]), int(j[bad[0]]), int(touch[bad[0]]))
        w: tuple[FloatArray | None, ...] = (None, None, None, None)
    else:
        # segment g joins points g + cable[g] and g + cable[g] + 1 (numbered as in _perturbation)
        directions = _perturbation(len(seg.cable) + len(seg.xy))
        pi, pj = i + seg.cable[i], j + seg.cable[j]
        w = (directions[pi], directions[pi + 1], directions[pj], directions[pj + 1])
    wa0, wa1, wb0, wb1 = w
    o_b0 = _orientation(a0, a1, b0, wa0, wa1, wb0)
    o_b1 = _orientation(a0, a1, b1, wa0, wa1, wb1)
    o_a0 = _orientation(b0, b1, a0, wb0, wb1, wa0)
    o_a1 = _orientation(b0, b1, a1, wb0, wb1, wa1)
    if perturb:
        hit = (_sign(o_b0) * _sign(o_b1) < 0) & (_sign(o_a0) * _sign(o_a1) < 0)
    else:
        hit = (o_b0[0] * o_b1[0] < 0) & (o_a0[0] * o_a1[0] < 0)
    i, j = i[hit], j[hit]
    ti, ti_num, ti_den = _limit_ratio(_take(o_a0, hit), _take(o_a1, hit))
    tj, tj_num, tj_den = _limit_ratio(_take(o_b0, hit), _take(o_b1, hit))
    point = a0[hit] + ti[:, None] * (a1[hit] - a0[hit])
    # cross(a1 - a0, b1 - b0) = o_b1 - o_b0 term by term: zero at order 0 when b lies on a's line
    turn = np.zeros(len(i))
    if perturb:
        b_on_a = (o_b0[0][hit] == 0) & (o_b1[0][hit] == 0)
        a_on_b = (o_a0[0][hit] == 0) & (o_a1[0][hit] == 0)
        parallel = b_on_a | a_on_b
        if parallel.any():
            u, v = _take(o_b1, hit), _take(o_b0, hit)
            turn_b = _sign((u[0] * 0, u[1] - v[1], u[2] - v[2]))
            u, v = _take(o_a1, hit), _take(o_a0, hit)
            turn_a = -_sign((u[0] * 0, u[1] - v[1], u[2] - v[2]))  # cross(db, da) = -cross(da, db)
            turn = np.where(b_on_a, turn_b, np.where(a_on_b, turn_a, 0.0))
    return _Events(i, j, ti, tj, point, ti_num, ti_den, tj_num, tj_den, turn)


def _raise_overlap(seg: _Segments, i: int, j: int) -> None:
    """Raise if segments `i` and `j` overlap collinearly along more than a point."""
    a0, a1, b0, b1 = seg.start[i], seg.end[i], seg.start[j], seg.end[j]
    da, db = a1 - a0, b1 - b0
    la, lb = float(np.hypot(*da)), float(np.hypot(*db))

    def line_dist(p: FloatArray, o: FloatArray, d: FloatArray, length: float) -> float:
        return abs(float(d[0] * (p[1] - o[1]) - d[1] * (p[0] - o[0]))) / length

    collinear = max(line_dist(b0, a0, da, la), line_dist(b1, a0, da, la)) <= TOUCH_TOLERANCE or (
        max(line_dist(a0, b0, db, lb), line_dist(a1, b0, db, lb)) <= TOUCH_TOLERANCE
    )
    if not collinear:
        return
    u = da / la
    s = sorted([dot(b0 - a0, u), dot(b1 - a0, u)])
    start, stop = max(0.0, s[0]), min(la, s[1])
    if stop - start > TOUCH_TOLERANCE:
        raise _fail(
            f"{seg.where(i)} and {seg.where(j)} overlap collinearly from "
            f"{_fmt(a0 + start * u)} to {_fmt(a0 + stop * u)}",
            "collinear-overlap",
        )


def _raise_touch(seg: _Segments, i: int, j: int, code: int) -> None:
    point_seg, other = (j, i) if code < 2 else (i, j)
    index = int(seg.local[point_seg]) + code % 2
    xy = seg.end[point_seg] if code % 2 else seg.start[point_seg]
    cable = seg.names[int(seg.cable[point_seg])]
    raise _fail(
        f"cable {cable!r} point {index} {_fmt(xy)} lies on {seg.where(other)}: the cables touch "
        f"rather than cross (within {TOUCH_TOLERANCE:g} m); move the point off the segment",
        "vertex-on-segment",
    )


# -- clusters and runs -------------------------------------------------------------------------


def _clusters(points: FloatArray, radius: float) -> IntArray:
    """Label each point with its cluster: the components of 'closer than `radius`'.

    Points within :data:`TOUCH_TOLERANCE` of each other (strands through one point) are always
    joined, whatever `radius` (even 0). A cluster's label is its lowest point index.
    """
    n = len(points)
    labels = np.arange(n, dtype=np.int64)
    if n < 2:
        return labels
    x, y = points[:, 0], points[:, 1]
    a, b = _near_pairs(x, y, max(radius, TOUCH_TOLERANCE))
    distance = np.hypot(x[a] - x[b], y[a] - y[b])
    close = (distance < radius) | (distance <= TOUCH_TOLERANCE)
    if not close.any():
        return labels
    return _components(n, a[close], b[close])


def _near_pairs(x: FloatArray, y: FloatArray, reach: float) -> tuple[IntArray, IntArray]:
    """Pairs ``i < j`` of points that may be closer than `reach`: a superset of those pairs.

    The points are sorted by the cell of a grid of side a little over `reach` (so that rounding
    cannot put two such points two cells apart) and each is paired with the points of its own
    cell and of four of its eight neighbours (each pair of cells once), looked up by sorted
    search: ``O(N log N + K)`` for ``K`` pairs found, however the points crowd (the points of
    one cell are all within ``sqrt(2)`` times `reach` of each other). No geometry objects are
    built, which an ``STRtree`` query of one box per point spent most of its time on. A grid
    too fine for an int64 cell key (a span over about 1e9 times `reach`) falls back to that
    query.
    """
    side = reach * (1 + 1e-6)
    cx = np.floor((x - x.min()) / side)
    cy = np.floor((y - y.min()) / side)
    rows = float(cy.max()) + 3  # one spare row above and below: neighbours never alias
    if (float(cx.max()) + 2) * rows >= 2.0**62:
        return _overlapping_boxes(x, y, x + reach, y + reach)
    key = cx.astype(np.int64) * int(rows) + cy.astype(np.int64)
    by_key = np.argsort(key, kind="stable")
    sorted_key = key[by_key]
    found_a: list[IntArray] = []
    found_b: list[IntArray] = []
    for offset in (0, 1, int(rows) - 1, int(rows), int(rows) + 1):  # cells (0, 0), (0, 1),
        target = sorted_key + offset  # (1, -1), (1, 0), (1, 1) away; sorted, as sorted_key is
        lo = np.searchsorted(sorted_key, target, "left")
        count = np.searchsorted(sorted_key, target, "right") - lo
        total = int(count.sum())
        step = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
        a = np.repeat(by_key, count)
        b = by_key[np.repeat(lo, count) + step]
        if offset == 0:  # within one cell: each pair once
            keep = a < b
            a, b = a[keep], b[keep]
        found_a.append(a)
        found_b.append(b)
    a, b = np.concatenate(found_a), np.concatenate(found_b)
    return np.minimum(a, b), np.maximum(a, b)


def _components(n: int, a: IntArray, b: IntArray) -> IntArray:
    """Connected components of the graph on ``0 .. n-1`` with edges ``(a[k], b[k])``.

    Vectorised hooking and pointer jumping (Shiloach-Vishkin style): each round hooks, for every
    edge whose ends lie in different trees, the larger root onto the smaller, then flattens the
    trees; a component's label is its lowest vertex (the only vertex never hooked).
    """
    labels = np.arange(n, dtype=np.int64)
    while len(a):
        la, lb = labels[a], labels[b]
        differ = la != lb
        if not differ.any():
            break
        a, b, la, lb = a[differ], b[differ], la[differ], lb[differ]
        np.minimum.at(labels, np.maximum(la, lb), np.minimum(la, lb))
        while True:  # pointer jumping until every vertex points at its root
            jumped = labels[labels]
            if np.array_equal(jumped, labels):
                break
            labels = jumped
    return labels


@dataclass
class _Detection:
    """Crossings found in the projection, before their passes are ordered."""

    seg: _Segments
    events: _Events
    #: per event: the run of side i and of side j
    run_i: IntArray
    run_j: IntArray
    #: per run: cable, first and last cable parameter (segment index + t), first segment
    run_cable: IntArray
    run_s_in: FloatArray
    run_s_out: FloatArray
    run_segment: IntArray
    #: the crossing clusters (>= 2 runs): cluster c's kept events are
    #: ``cluster_kept[cluster_start[c] : cluster_start[c] + cluster_size[c]]`` (flat arrays, not
    #: a Python list per cluster: at 1e5 points there are 1e5 or more clusters)
    cluster_kept: IntArray
    cluster_start: IntArray
    cluster_size: IntArray
    cluster_point: FloatArray  # (C, 2)
    #: per merged crossing c, its (run, side) half-edges counter-clockwise as the cables leave it
    cluster_exits: dict[int, list[tuple[int, int]]]

    def events_of(self, c: int) -> list[int]:
        """Cluster `c`'s kept events."""
        start = int(self.cluster_start[c])
        events: list[int] = self.cluster_kept[start : start + int(self.cluster_size[c])].tolist()
        return events

    def runs_of(self, c: int) -> list[int]:
        """Cluster `c`'s runs, ascending (in run order)."""
        events = self.events_of(c)
        return sorted(set(self.run_i[events].tolist()) | set(self.run_j[events].tolist()))


@dataclass
class _Stacked:
    """Every crossing's runs top to bottom, flat: crossing c's are
    ``runs[start[c] : start[c] + sizes[c]]``."""

    runs: IntArray
    sizes: IntArray

    @functools.cached_property
    def start(self) -> IntArray:
        start = np.zeros(len(self.sizes), dtype=np.int64)
        np.cumsum(self.sizes[:-1], out=start[1:])
        return start

    def of(self, c: int) -> list[int]:
        """Crossing `c`'s runs, top to bottom."""
        start = int(self.start[c])
        runs: list[int] = self.runs[start : start + int(self.sizes[c])].tolist()
        return runs

    @classmethod
    def from_lists(cls, stacks: Sequence[Sequence[int]]) -> _Stacked:
        sizes = np.fromiter(map(len, stacks), dtype=np.int64, count=len(stacks))
        runs = np.fromiter(chain.from_iterable(stacks), dtype=np.int64, count=int(sizes.sum()))
        return cls(runs, sizes)


def _improper_clusters(
    cluster: IntArray, run_i: IntArray, run_j: IntArray, kept: IntArray
) -> list[int]:
    """Clusters whose runs are not a stack: some two runs cross there other than exactly once.

    Collapsed to one vertex, every two passes of a stacked crossing cross once; two runs that
    cross there twice (a tight bigon or twist) or not at all (a hairpin, a cable coming back)
    would change the diagram, so such clusters are not merged.
    """
    if len(kept) < 2:
        return []
    labels = cluster[kept]
    multi = np.flatnonzero(np.bincount(labels - labels.min()) > 1) + labels.min()
    if not multi.size:
        return []
    pairs: dict[int, list[tuple[int, int]]] = {}
    chosen = kept[np.isin(labels, multi)]
    for c, a, b in zip(
        cluster[chosen].tolist(), run_i[chosen].tolist(), run_j[chosen].tolist(), strict=True
    ):
        pairs.setdefault(c, []).append((min(a, b), max(a, b)))
    improper = []
    for c, found in pairs.items():
        runs = {r for pair in found for r in pair}
        distinct = set(found)
        if len(distinct) != len(found) or len(distinct) != len(runs) * (len(runs) - 1) // 2:
            improper.append(c)
    return improper


def _raise_concurrent(seg: _Segments, events: _Events, members: IntArray) -> None:
    """Raise for strands through one point that cannot be read as one stack of passes."""
    segments = np.unique(np.r_[events.i[members], events.j[members]])
    where = [seg.where(int(g)) for g in segments]
    listed = ", ".join(where[:-1]) + " and " + where[-1]
    raise _fail(
        f"{listed} pass through one point {_fmt(events.point[members].mean(axis=0))} (within "
        f"{TOUCH_TOLERANCE:g} m) but their passes there form no stack: a cable crosses itself "
        f"at that point (a kink shorter than merge_radius) or two of the strands do not cross "
        f"there, so which strand crosses which is undecidable; move one strand off the point",
        "concurrent-crossings",
    )


def _exit_angle(
    seg: _Segments, cable: int, s: float, centre: FloatArray, radius: float, step: int
) -> float:
    """Angle (about `centre`) at which the cable, from parameter `s`, first leaves the disc."""
    xy = seg.xy[cable]
    k = min(math.floor(s), len(xy) - 2)
    prev = xy[k] + (s - k) * (xy[k + 1] - xy[k])
    vertices = range(k + 1, len(xy)) if step > 0 else range(k, -1, -1)
    for v in vertices:
        q = xy[v]
        if math.dist(q, centre) > radius:
            d, f = q - prev, prev - centre
            a, b, c = dot(d, d), 2 * dot(f, d), dot(f, f) - radius * radius
            u = (-b + math.sqrt(max(b * b - 4 * a * c, 0.0))) / (2 * a)
            prev = prev + min(max(u, 0.0), 1.0) * d
            break
        prev = q
    return math.atan2(float(prev[1] - centre[1]), float(prev[0] - centre[0])) % (2 * math.pi)


def _exit_orders(
    seg: _Segments,
    events: _Events,
    cluster: IntArray,
    kept: IntArray,
    run_i: IntArray,
    run_j: IntArray,
    run_cable: IntArray,
    run_s_in: FloatArray,
    run_s_out: FloatArray,
    merge_radius: float,
    exits: dict[int, list[tuple[int, int]]],
    perturb: bool = False,
) -> list[int]:
    """Fill `exits` with the CCW order of the runs' exits around each merged cluster.

    A merged crossing's planar map is the order in which its cables leave a disc around it (so
    the map stays the drawing's); when that order does not put each pass's two exits opposite,
    the cluster is returned as improper and left unmerged. With `perturb`, so is a cluster whose
    disc test ties (two exits through one point of the rim, or a polyline point on the rim):
    the tie is not decided, the cluster's crossings are kept apart instead.
    """
    labels = cluster[kept]
    if len(kept) < 2:
        return []
    counts = np.bincount(labels - labels.min())
    members: dict[int, list[int]] = {}
    for e in kept[counts[labels - labels.min()] > 1].tolist():
        members.setdefault(int(cluster[e]), []).append(e)
    improper = []
    discs = []
    for evs in members.values():
        centre = events.point[evs].mean(axis=0)
        discs.append(
            (centre, float(np.hypot(*(events.point[evs] - centre).T).max()) + merge_radius)
        )
    # what each disc's tests need to look at, from one query per kind: only what lies in the
    # disc's bounding box can be in the disc or cross its rim (testing everything for every
    # cluster cost clusters x segments)
    near_segments = _in_discs(
        shapely.box(*np.minimum(seg.start, seg.end).T, *np.maximum(seg.start, seg.end).T),
        discs,
        TOUCH_TOLERANCE,
    )
    near_events = _in_discs(shapely.points(events.point), discs, TOUCH_TOLERANCE)
    # (with perturb) every polyline point and crossing, for the rim-tie test
    rim_points = np.concatenate([*seg.xy, events.point]) if perturb else np.zeros((0, 2))
    near_rim = _in_discs(shapely.points(rim_points), discs, TOUCH_TOLERANCE) if perturb else []
    for k_disc, (c, evs) in enumerate(members.items()):
        centre, radius = discs[k_disc]
        runs = sorted({int(run_i[e]) for e in evs} | {int(run_j[e]) for e in evs})
        clean = _disc_is_clean(
            seg, events, evs, centre, radius, len(runs), near_segments[k_disc],
            near_events[k_disc],
        )  # fmt: skip
        if not clean or (perturb and _on_rim(rim_points[near_rim[k_disc]], centre, radius)):
            improper.append(c)
            continue
        ends = []
        for r in runs:
            cable = int(run_cable[r])
            ends.append((_exit_angle(seg, cable, float(run_s_in[r]), centre, radius, -1), r, 0))
            ends.append((_exit_angle(seg, cable, float(run_s_out[r]), centre, radius, 1), r, 1))
        ends.sort()
        k = len(runs)
        angles = np.array([angle for angle, _, _ in ends])
        gaps = np.diff(np.r_[angles, angles[0] + 2 * math.pi])
        if any(ends[p][1] != ends[p + k][1] for p in range(k)) or (
            perturb and float(gaps.min()) * radius <= TOUCH_TOLERANCE
        ):
            improper.append(c)
        else:
            exits[c] = [(r, side) for _, r, side in ends]
    return improper


def _on_rim(points: FloatArray, centre: FloatArray, radius: float) -> bool:
    """Whether one of `points` lies within :data:`TOUCH_TOLERANCE` of the circle's rim."""
    distance = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1])
    return bool(np.any(np.abs(distance - radius) <= TOUCH_TOLERANCE))


def _in_discs(
    geometries: npt.NDArray[Any], discs: Sequence[tuple[FloatArray, float]], pad: float
) -> list[IntArray]:
    """Per disc ``(centre, radius)``, the indices of `geometries` whose boxes meet the disc's
    bounding box grown by `pad` (ascending): a superset of what meets the disc."""
    if not discs:
        return []
    lo = np.array([c - r - pad for c, r in discs])
    hi = np.array([c + r + pad for c, r in discs])
    disc, found = shapely.STRtree(geometries).query(shapely.box(*lo.T, *hi.T))
    order = np.lexsort((found, disc))
    disc, found = disc[order], found[order].astype(np.int64)
    bounds = np.searchsorted(disc, np.arange(len(discs) + 1))
    return [found[bounds[k] : bounds[k + 1]] for k in range(len(discs))]


def _disc_is_clean(
    seg: _Segments,
    events: _Events,
    members: list[int],
    centre: FloatArray,
    radius: float,
    k: int,
    near_segments: IntArray,
    near_events: IntArray,
) -> bool:
    """Whether the disc holds only the cluster: its k runs cross the rim 2k times, nothing else.

    Collapsing a cluster to its centre moves the runs inside the disc; any other strand or
    crossing in there (a hairpin's far arm, a crossing just outside the cluster, a cable end)
    would be swept over and the merged planar map would not be the drawing's. `near_segments`
    and `near_events` hold at least every segment and crossing that meets the disc.
    """
    others = near_events[~np.isin(near_events, members)]
    if np.any(np.hypot(*(events.point[others] - centre).T) <= radius):
        return False
    for line in seg.xy:
        if min(math.dist(line[0], centre), math.dist(line[-1], centre)) <= radius:
            return False
    # Rim crossings of every segment: roots in [0, 1] of |a + t (b - a) - centre|^2 = radius^2.
    d = seg.end[near_segments] - seg.start[near_segments]
    f = seg.start[near_segments] - centre
    a = np.einsum("ij,ij->i", d, d)
    b = 2 * np.einsum("ij,ij->i", f, d)
    c = np.einsum("ij,ij->i", f, f) - radius * radius
    disc = b * b - 4 * a * c
    near = disc > 0
    root = np.sqrt(disc[near])
    t1 = (-b[near] - root) / (2 * a[near])
    t2 = (-b[near] + root) / (2 * a[near])
    rim = int(np.count_nonzero((t1 >= 0) & (t1 < 1)) + np.count_nonzero((t2 >= 0) & (t2 < 1)))
    return rim == 2 * k


def _genuine_kinks(
    seg: _Segments,
    events: _Events,
    order: IntArray,
    inc_s: FloatArray,
    inc_arc: FloatArray,
    reach: float,
) -> BoolArray:
    """Which pairwise crossings are genuine isolated kinks, removable by a Reidemeister I move.

    A self-crossing of a cable is a genuine kink when the loop between its two incidences is no
    longer than `reach` (arc length), meets no other incidence (nothing crosses the loop, and
    the loop crosses nothing: its two incidences are consecutive along the cable) and encloses
    no cable end (so no strand lies inside it: anything inside would have to cross it or lie
    there whole, ends included). `order` sorts the incidences (events' side i, then side j)
    along the cables; `inc_s` and `inc_arc` are their cable parameters and arc lengths in that
    order.
    """
    n = len(events.i)
    genuine = np.zeros(n, dtype=bool)
    if n == 0:
        return genuine
    position = np.empty(2 * n, dtype=np.int64)
    position[order] = np.arange(2 * n, dtype=np.int64)
    pi, pj = position[:n], position[n:]
    lo, hi = np.minimum(pi, pj), np.maximum(pi, pj)
    candidate = np.flatnonzero(
        (seg.cable[events.i] == seg.cable[events.j])
        & (hi - lo == 1)
        & (inc_arc[hi] - inc_arc[lo] <= reach)
    )
    if not candidate.size:
        return genuine
    ends = np.concatenate([np.stack([line[0], line[-1]]) for line in seg.xy])
    by_x = np.argsort(ends[:, 0], kind="stable")
    ex, ey = ends[by_x, 0], ends[by_x, 1]
    for e in candidate.tolist():
        cable = int(seg.cable[events.i[e]])
        xy = seg.xy[cable]
        s0, s1 = float(inc_s[lo[e]]), float(inc_s[hi[e]])
        point = events.point[e]
        loop = np.concatenate([point[None], xy[math.floor(s0) + 1 : math.ceil(s1)], point[None]])
        x0, y0 = loop.min(axis=0)
        x1, y1 = loop.max(axis=0)
        a, b = int(np.searchsorted(ex, x0, "left")), int(np.searchsorted(ex, x1, "right"))
        inside = (ey[a:b] >= y0) & (ey[a:b] <= y1)
        genuine[e] = not any(_inside(loop, q) for q in np.column_stack([ex[a:b], ey[a:b]])[inside])
    return genuine


def _inside(polygon: FloatArray, q: FloatArray) -> bool:
    """Whether `q` lies inside the closed `polygon` (crossing number; its first point = last)."""
    p0, p1 = polygon[:-1], polygon[1:]
    straddle = (p0[:, 1] > q[1]) != (p1[:, 1] > q[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x = p0[:, 0] + (q[1] - p0[:, 1]) * (p1[:, 0] - p0[:, 0]) / (p1[:, 1] - p0[:, 1])
    return bool(np.count_nonzero(straddle & (x > q[0])) % 2)


def _detect(seg: _Segments, merge_radius: float, degenerate: Degenerate = "raise") -> _Detection:
    events = _find_events(seg, degenerate)
    perturb = degenerate == "perturb"
    n_events = len(events.i)
    cluster = _clusters(events.point, merge_radius)
    # two incidences per event, walked along the cables
    inc_seg = np.r_[events.i, events.j]
    inc_t = np.r_[events.ti, events.tj]
    inc_event = np.r_[np.arange(n_events), np.arange(n_events)].astype(np.int64)
    inc_cable = seg.cable[inc_seg]
    inc_s = seg.local[inc_seg] + inc_t
    # along the cables (segments are numbered in cable order)
    order = np.lexsort((inc_t, inc_seg))
    if perturb and len(order) > 1:
        # crossings at one point of a segment (within TOUCH_TOLERANCE) are apart in the perturbed
        # input: put them in its order
        g, t = inc_seg[order], inc_t[order]
        tied = (g[1:] == g[:-1]) & ((t[1:] - t[:-1]) * seg.length[g[1:]] <= TOUCH_TOLERANCE)
        if tied.any():
            num = np.r_[events.ti_num, events.tj_num]
            den = np.r_[events.ti_den, events.tj_den]
            starts = np.flatnonzero(np.diff(np.r_[0, tied.astype(np.int64)]) == 1)
            for start in starts.tolist():
                stop = start + 1
                while stop < len(tied) and tied[stop]:
                    stop += 1
                members = order[start : stop + 1].tolist()
                order[start : stop + 1] = _order_at_one_point(num, den, members)
    inc_seg, inc_t, inc_event = inc_seg[order], inc_t[order], inc_event[order]
    inc_cable, inc_s = inc_cable[order], inc_s[order]
    inc_arc = seg.arc0[inc_seg] + inc_t * seg.length[inc_seg]
    inc_point = events.point[inc_event]
    if len(inc_s):
        gap = np.diff(inc_arc)
        dist = np.hypot(*(np.diff(inc_point, axis=0).T))
        # (the tolerance keeps incidences at one point together whatever their rounding)
        slack = merge_radius + TOUCH_TOLERANCE
        straight = (inc_cable[1:] == inc_cable[:-1]) & (gap <= slack + dist)
    # A run crossing itself is dropped (an R1 move) only for a genuine isolated kink; the two
    # incidences of any other self-crossing never form one run.
    genuine = _genuine_kinks(seg, events, order, inc_s, inc_arc, merge_radius + TOUCH_TOLERANCE)
    if len(inc_s):
        twice = inc_event[1:] == inc_event[:-1]
        straight &= ~twice | genuine[inc_event[:-1]]
    # A cluster is *exact* when it only joins pairwise crossings at one point (within
    # TOUCH_TOLERANCE): strands through one point, whose order along each cable is below the
    # float precision, so they can only be one stacked crossing. Every cluster is exact without
    # merging; an unmerged cluster leaves exact ones behind (labels >= n_events).
    all_exact = merge_radius <= TOUCH_TOLERANCE
    if perturb and all_exact:  # no merging: the perturbed input's crossings are all apart
        cluster = np.arange(n_events, dtype=np.int64)
    while True:  # each round unmerges at least one inexact cluster, so this ends
        if len(inc_s):
            inc_cluster = cluster[inc_event]
            same = straight & (inc_cluster[1:] == inc_cluster[:-1])
            run = np.r_[0, np.cumsum(~same)].astype(np.int64)
        else:
            run = np.zeros(0, dtype=np.int64)
        run_of = np.empty(2 * n_events, dtype=np.int64)
        run_of[order] = run
        run_i, run_j = run_of[:n_events], run_of[n_events:]
        kept = np.flatnonzero(run_i != run_j)
        improper = _improper_clusters(cluster, run_i, run_j, kept)
        # a run that crosses itself other than in a genuine kink (its loop holds other passes
        # of the cluster): collapsing it would drop crossings that hold the knot
        bad_kinks = np.flatnonzero((run_i == run_j) & ~genuine)
        if bad_kinks.size:
            improper = sorted(set(improper) | set(np.unique(cluster[bad_kinks]).tolist()))
        exact = [c for c in improper if all_exact or c >= n_events]
        if exact:
            _raise_concurrent(seg, events, np.flatnonzero(cluster == exact[0]))
        exits: dict[int, list[tuple[int, int]]] = {}
        if not improper:
            n_runs = int(run[-1]) + 1 if len(run) else 0
            first = np.flatnonzero(np.r_[True, run[1:] != run[:-1]]) if len(run) else run
            last = np.r_[first[1:] - 1, len(run) - 1] if len(run) else run
            # an exact cluster's planar map is its strands' tangents: no disc around it
            inexact = kept if all_exact else kept[cluster[kept] < n_events]
            improper = [] if all_exact else _exit_orders(
                seg, events, cluster, inexact, run_i, run_j, inc_cable[first], inc_s[first],
                inc_s[last], merge_radius, exits, perturb,
            )  # fmt: skip
        if not improper:
            break
        # leave those clusters unmerged: each of their pairwise crossings is its own crossing,
        # except that crossings at one point stay together (an exact cluster)
        members = np.flatnonzero(np.isin(cluster, np.array(improper, dtype=np.int64)))
        if perturb:  # in the perturbed input, crossings at one point are apart
            cluster[members] = n_events + members
        else:
            cluster[members] = n_events + members[_clusters(events.point[members], 0.0)]
    if perturb:
        # a crossing of two collinear segments (a perturbed overlap): its planar map from the
        # perturbed directions, as the tangents of the segments tie
        sizes = np.bincount(cluster[kept], minlength=2 * n_events)
        for e in kept[(events.turn[kept] != 0) & (sizes[cluster[kept]] == 1)].tolist():
            ri, rj = int(run_i[e]), int(run_j[e])
            left = events.turn[e] > 0  # j's direction lies counter-clockwise of i's
            exits[int(cluster[e])] = [
                (ri, 1),
                (rj, 1 if left else 0),
                (ri, 0),
                (rj, 0 if left else 1),
            ]
    kept = kept[np.argsort(cluster[kept], kind="stable")]
    label = cluster[kept]
    starts = np.flatnonzero(np.r_[True, label[1:] != label[:-1]]) if len(kept) else kept
    sizes = np.diff(np.r_[starts, len(kept)])
    cluster_point = (
        np.add.reduceat(events.point[kept], starts, axis=0) / sizes[:, None]
        if len(kept)
        else np.zeros((0, 2))
    )
    # a merged crossing's exits, by its index among the clusters (ascending labels)
    exit_labels = sorted(exits)
    at = np.searchsorted(label[starts], np.array(exit_labels, dtype=np.int64)).tolist()
    cluster_exits = {k: exits[c] for k, c in zip(at, exit_labels, strict=True)}
    # the segment each pass crosses on: a run's first incidence may be a dropped kink on an
    # earlier segment, whose direction says nothing about the crossing's planar map
    run_segment = inc_seg[first].copy() if n_runs else np.zeros(0, dtype=np.int64)
    run_segment[run_i[kept]] = events.i[kept]
    run_segment[run_j[kept]] = events.j[kept]
    return _Detection(
        seg=seg,
        events=events,
        run_i=run_i,
        run_j=run_j,
        run_cable=inc_cable[first] if n_runs else np.zeros(0, dtype=np.int64),
        run_s_in=inc_s[first],
        run_s_out=inc_s[last],
        run_segment=run_segment,
        cluster_kept=kept,
        cluster_start=starts,
        cluster_size=sizes,
        cluster_point=cluster_point,
        cluster_exits=cluster_exits,
    )


# -- assembly ----------------------------------------------------------------------------------


def _rotation(runs: Sequence[int], tangent_angle: Sequence[float]) -> tuple[HalfEdge, ...]:
    """Counter-clockwise half-edges of a crossing whose passes (top to bottom) are `runs`."""
    lower: list[tuple[float, int, Literal[0, 1]]] = []
    for depth, r in enumerate(runs):
        phi = tangent_angle[r]  # direction towards end 1, in (-pi, pi]
        if 0.0 <= phi < math.pi:
            lower.append((phi, depth, 1))
        else:
            lower.append((phi + math.pi if phi < 0 else 0.0, depth, 0))
    lower.sort()
    first = [HalfEdge(d, s) for _, d, s in lower]
    second = [HalfEdge(d, 1 if s == 0 else 0) for _, d, s in lower]
    return tuple(first + second)


def _rotations(stacks: list[list[int]], tangent_angle: FloatArray) -> list[tuple[HalfEdge, ...]]:
    """Per crossing, the counter-clockwise half-edges of passes (top to bottom) `stacks[c]`."""
    return _rotations_flat(_Stacked.from_lists(stacks), tangent_angle)


def _rotations_flat(stacks: _Stacked, tangent_angle: FloatArray) -> list[tuple[HalfEdge, ...]]:
    """Per crossing, the counter-clockwise half-edges of its passes (`stacks`, top to bottom)."""
    sizes = stacks.sizes
    k_max = int(sizes.max()) if len(sizes) else 0
    table = [HalfEdge(d, s) for d in range(k_max) for s in (0, 1)]  # shared: tuples are immutable
    return _gather(table, _rotation_codes(stacks, tangent_angle), 2 * sizes)


def _rotation_codes(stacks: _Stacked, tangent_angle: FloatArray) -> IntArray:
    """:func:`_rotation` for every crossing at once, each half-edge as its code 2 depth + side.

    Crossing after crossing (``2 k`` half-edges each), each pass contributes the half-edge whose
    direction lies in ``[0, pi)`` (its side towards end 1 when the tangent does), sorted by that
    angle (ties by depth), followed by the opposite half-edges in the same order.
    """
    sizes, runs, start = stacks.sizes, stacks.runs, stacks.start
    total = len(runs)
    cluster = np.repeat(np.arange(len(sizes)), sizes)
    depth = np.arange(total) - start[cluster]
    phi = tangent_angle[runs]
    towards_one = (phi >= 0.0) & (phi < math.pi)
    key = np.where(towards_one, phi, np.where(phi < 0, phi + math.pi, 0.0))
    order = _order_in_clusters(key, sizes, start)  # cluster, then angle, then depth
    code = 2 * depth[order] + towards_one[order]  # half-edge (depth, side) as 2 * depth + side
    slot = 2 * start[cluster] + depth  # the j-th smallest of cluster c goes to 2 start_c + j
    out = np.empty(2 * total, dtype=np.int64)
    out[slot] = code
    out[slot + sizes[cluster]] = code ^ 1  # the opposite half-edge, k places on
    return out


def _order_in_clusters(key: FloatArray, sizes: IntArray, start: IntArray) -> IntArray:
    """The positions of `key` sorted by cluster, then key, then position (ties).

    Cluster ``c`` holds positions ``start[c] : start[c] + sizes[c]``. ``np.lexsort((position,
    key, cluster))``, with the clusters of two (nearly all of them) ordered by one comparison.
    """
    order = np.arange(len(key), dtype=np.int64)
    pair = start[sizes == 2]
    swap = pair[key[pair + 1] < key[pair]]  # a tie keeps the first position first
    order[swap], order[swap + 1] = swap + 1, swap
    others = np.flatnonzero(np.repeat(sizes != 2, sizes))  # whole clusters, in cluster order
    if len(others):
        cluster = np.repeat(np.arange(len(sizes)), sizes)[others]
        order[others] = others[np.lexsort((others, key[others], cluster))]
    return order


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector, if it runs, for the duration; then resume it.

    Assembling a configuration makes a million or so small tuples, none in a reference cycle
    (reference counting frees them all); each full collection the allocations trigger walks
    every object of the process, which cost about a third of the assembly at 1e5 points.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _assemble(
    det: _Detection, stacks: _Stacked, bounds: tuple[float, float, float, float] | None
) -> Configuration:
    """Build the configuration; `stacks` lists each cluster's runs top to bottom."""
    with _gc_paused():
        return _assemble_unpaused(det, stacks, bounds)


def _assemble_unpaused(
    det: _Detection, stacks: _Stacked, bounds: tuple[float, float, float, float] | None
) -> Configuration:
    seg = det.seg
    n_runs = len(det.run_cable)
    sizes, stacked = stacks.sizes, stacks.runs
    n_clusters = len(sizes)
    run_cluster = np.full(n_runs, -1, dtype=np.int64)
    run_depth = np.zeros(n_runs, dtype=np.int64)
    run_cluster[stacked] = np.repeat(np.arange(n_clusters), sizes)
    run_depth[stacked] = np.arange(len(stacked)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    passes = np.flatnonzero(run_cluster >= 0)  # in cable / arc order
    # crossing names by first appearance
    first_seen = np.full(n_clusters, len(passes), dtype=np.int64)
    np.minimum.at(first_seen, run_cluster[passes], np.arange(len(passes)))
    by_rank = np.argsort(first_seen, kind="stable")
    rank = np.empty(n_clusters, dtype=np.int64)
    rank[by_rank] = np.arange(n_clusters)
    crossing_name = [f"x{r}" for r in rank.tolist()]  # per cluster

    # the planar map: per cluster (in cluster order) its half-edges 2 depth + side
    d = seg.end[det.run_segment] - seg.start[det.run_segment]
    tangent: FloatArray = arctan2(d[:, 1], d[:, 0]) if n_runs else np.zeros(0)
    rotation = _rotation_codes(stacks, tangent)
    rotation_lengths = 2 * sizes
    if det.cluster_exits:
        rotation, rotation_lengths = _with_exits(stacks, rotation, det.cluster_exits)

    passes = passes[np.argsort(det.run_cable[passes], kind="stable")]  # by cable (no-op)
    n_passes, n_cables = len(passes), len(seg.names)
    per_cable = np.bincount(det.run_cable[passes], minlength=n_cables).astype(np.int64)
    first_pass = np.zeros(n_cables, dtype=np.int64)
    np.cumsum(per_cable[:-1], out=first_pass[1:])
    # Points: every input point, then every cluster's crossing point. Line j of a cable runs
    # from its pass j - 1 (or end 0) through the input points the runs leave between them (a
    # run enters after point floor(s_in) and leaves before point floor(s_out) + 1) to its pass
    # j (or end 1); a line is a run of indices into the points.
    n_points = np.fromiter((len(xy) for xy in seg.xy), dtype=np.int64, count=n_cables)
    point_start = np.zeros(n_cables, dtype=np.int64)
    np.cumsum(n_points[:-1], out=point_start[1:])
    points = np.concatenate([*seg.xy, det.cluster_point.reshape(-1, 2)])
    vertex_count = int(n_points.sum())
    pass_point = vertex_count + run_cluster[passes]  # the point of each pass's crossing
    n_lines = n_passes + n_cables
    line_cable = np.repeat(np.arange(n_cables), per_cable + 1)
    j = np.arange(n_lines) - (first_pass + np.arange(n_cables))[line_cable]
    first, last = j == 0, j == per_cable[line_cable]
    before = np.arange(n_lines) - line_cable - 1  # the pass a line starts at (when not first)
    after = before + 1  # the pass a line ends at (when not last)
    lo = np.ones(n_lines, dtype=np.int64)
    lo[~first] = np.floor(det.run_s_out[passes][before[~first]]).astype(np.int64) + 1
    hi = n_points[line_cable] - 1
    hi[~last] = np.ceil(det.run_s_in[passes][after[~last]]).astype(np.int64)
    inner = np.maximum(hi - lo, 0)
    length = inner + 2
    start = np.zeros(n_lines, dtype=np.int64)
    np.cumsum(length[:-1], out=start[1:])
    flat = np.empty(int(length.sum()), dtype=np.int64)
    line_first = point_start[line_cable]  # end 0, or the pass the line starts at
    line_first[~first] = pass_point[before[~first]]
    line_last = point_start[line_cable] + n_points[line_cable] - 1  # end 1, or its next pass
    line_last[~last] = pass_point[after[~last]]
    flat[start] = line_first
    flat[start + length - 1] = line_last
    step = np.arange(int(inner.sum())) - np.repeat(np.cumsum(inner) - inner, inner)
    flat[np.repeat(start + 1, inner) + step] = np.repeat(point_start[line_cable] + lo, inner) + step
    # Every object is made from these arrays with its exact type (str names, int depths and
    # sides, float points, tuples), without pydantic's per-value type checks, and every rule
    # of the model is checked on the same arrays (_model._construct_parts);
    # tests/test_fast_validation.py checks built configurations against full validation.
    return _construct_parts(
        _Parts(
            cable_names=seg.names,
            crossing_names=crossing_name,
            per_cable=per_cable,
            crossing=run_cluster[passes],
            depth=run_depth[passes],
            rotation=rotation,
            rotation_lengths=rotation_lengths,
            points=points,
            end_point=np.c_[point_start, point_start + n_points - 1],
            placed=by_rank,  # geometry.crossings by name, x0, x1, ...
            placed_point=vertex_count + by_rank,
            line_point=flat,
            line_lengths=length,
            bounds=None if bounds is None else _bounds(bounds),
        )
    )


def _with_exits(
    stacks: _Stacked, rotation: IntArray, exits: Mapping[int, list[tuple[int, int]]]
) -> tuple[IntArray, IntArray]:
    """`rotation` (codes, ``2 k`` per cluster) with each merged cluster's half-edges replaced by
    the order its cables leave it (`exits`: per cluster its (run, side) exits, CCW)."""
    lengths = 2 * stacks.sizes
    pieces: dict[int, list[int]] = {}
    for c, order in exits.items():
        depth = {r: d for d, r in enumerate(stacks.of(c))}
        pieces[c] = [2 * depth[r] + (1 if side else 0) for r, side in order]
    if all(len(codes) == lengths[c] for c, codes in pieces.items()):
        rotation = rotation.copy()
        for c, codes in pieces.items():
            rotation[2 * stacks.start[c] : 2 * stacks.start[c] + len(codes)] = codes
        return rotation, lengths
    split = np.split(rotation, 2 * stacks.start[1:])  # (never seen: then the lengths change)
    for c, codes in pieces.items():
        split[c] = np.array(codes, dtype=np.int64)
    new_lengths = np.fromiter(map(len, split), dtype=np.int64, count=len(split))
    return np.concatenate([np.zeros(0, dtype=np.int64), *split]), new_lengths


def _bounds(bounds: Any) -> Bounds:
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    except (TypeError, ValueError):
        raise _fail(
            f"bounds must be (xmin, ymin, xmax, ymax), not {bounds!r}", "bounds-format"
        ) from None
    return Bounds(xmin, ymin, xmax, ymax)


def _describe_runs(det: _Detection, runs: Iterable[int]) -> str:
    names = det.seg.names
    return ", ".join(
        f"cable {names[int(det.run_cable[r])]!r} near its segment {int(det.run_s_in[r])}"
        for r in runs
    )


def _order_by_height(det: _Detection, z: list[FloatArray], tolerance: float) -> _Stacked:
    """Stack each crossing cluster by the heights of its passes (higher = top)."""
    with _gc_paused():  # a list per crossing, none in a cycle
        return _order_by_height_unpaused(det, z, tolerance)


def _order_by_height_unpaused(det: _Detection, z: list[FloatArray], tolerance: float) -> _Stacked:
    seg, ev = det.seg, det.events
    zi = _height(seg, z, ev.i, ev.ti)
    zj = _height(seg, z, ev.j, ev.tj)
    equal = np.flatnonzero(np.abs(zi - zj) <= tolerance)
    if equal.size:
        e = int(equal[0])
        raise _fail(
            f"{seg.where(int(ev.i[e]))} and {seg.where(int(ev.j[e]))} cross at "
            f"{_fmt(ev.point[e])} at equal heights ({zi[e]:.6g} m and {zj[e]:.6g} m, within "
            f"{tolerance:g} m): which is on top is undecided",
            "equal-heights",
        )
    # a cluster of one pairwise crossing: the higher run on top
    # (the first event of every cluster: the stacks of the others are overwritten below)
    single = det.cluster_kept[det.cluster_start]
    i_on_top = zi[single] > zj[single]
    top = np.where(i_on_top, det.run_i[single], det.run_j[single])
    bottom = np.where(i_on_top, det.run_j[single], det.run_i[single])
    merged = {
        c: _order_cluster(det, det.events_of(c), det.runs_of(c), zi, zj)
        for c in np.flatnonzero(det.cluster_size > 1).tolist()
    }
    sizes = np.full(len(single), 2, dtype=np.int64)
    sizes[list(merged)] = list(map(len, merged.values()))
    stacks = _Stacked(np.empty(int(sizes.sum()), dtype=np.int64), sizes)
    pair = np.flatnonzero(det.cluster_size == 1)
    stacks.runs[stacks.start[pair]] = top[pair]
    stacks.runs[stacks.start[pair] + 1] = bottom[pair]
    for c, order in merged.items():
        stacks.runs[stacks.start[c] : stacks.start[c] + len(order)] = order
    return stacks


def _height(seg: _Segments, z: list[FloatArray], g: IntArray, t: FloatArray) -> FloatArray:
    if not len(g):
        return np.zeros(0)
    zs = np.concatenate([line[:-1] for line in z])
    ze = np.concatenate([line[1:] for line in z])
    height: FloatArray = zs[g] + t * (ze[g] - zs[g])
    return height


def _order_cluster(
    det: _Detection, events: list[int], runs: list[int], zi: FloatArray, zj: FloatArray
) -> list[int]:
    above: dict[int, set[int]] = {int(r): set() for r in runs}
    indegree = dict.fromkeys(above, 0)
    heights: dict[int, list[float]] = {int(r): [] for r in runs}
    for e in events:
        ri, rj = int(det.run_i[e]), int(det.run_j[e])
        heights[ri].append(float(zi[e]))
        heights[rj].append(float(zj[e]))
        top, bottom = (ri, rj) if zi[e] > zj[e] else (rj, ri)
        if top in above[bottom]:
            raise _fail(
                f"merged crossing near {_fmt(det.events.point[e])}: two passes ("
                f"{_describe_runs(det, (ri, rj))}) cross there more than once with opposite "
                f"over/under (a twist tighter than merge_radius); use a smaller merge_radius",
                "merge-ambiguous",
            )
        if bottom not in above[top]:
            above[top].add(bottom)
            indegree[bottom] += 1
    mean = {r: sum(h) / len(h) for r, h in heights.items()}
    ready = [(-mean[r], r) for r, d in indegree.items() if d == 0]
    heapq.heapify(ready)
    order: list[int] = []
    while ready:
        _, r = heapq.heappop(ready)
        order.append(r)
        for lower in sorted(above[r]):
            indegree[lower] -= 1
            if indegree[lower] == 0:
                heapq.heappush(ready, (-mean[lower], lower))
    if len(order) != len(above):
        stuck = sorted(set(above) - set(order))
        raise _fail(
            f"merged crossing near {_fmt(det.events.point[int(events[0])])}: its passes "
            f"({_describe_runs(det, stuck)}) lie cyclically over one another, so they form no "
            f"stack; use a smaller merge_radius",
            "merge-ambiguous",
        )
    return order


def _non_negative(value: float, name: str, rule: str) -> float:
    """`value` as a float, if it is a real number (not a bool or a string), finite and >= 0.

    One check for every tolerance and radius: a negative height tolerance would let equal
    heights through and pick an order silently; a string or a bool is never taken for a number.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _fail(f"{name} must be a number, not {value!r}", rule)
    result = float(value)
    if not math.isfinite(result) or result < 0:
        raise _fail(f"{name} must be finite and >= 0, not {value!r}", rule)
    return result


def _check_radius(merge_radius: float) -> float:
    return _non_negative(merge_radius, "merge_radius", "merge-radius")


def from_polylines(
    polylines: Sequence[npt.ArrayLike],
    *,
    merge_radius: float = DEFAULT_MERGE_RADIUS,
    names: Sequence[str] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    height_tolerance: float = HEIGHT_TOLERANCE,
    degenerate: Degenerate = "raise",
) -> Configuration:
    """Build a configuration from 3D cable centrelines, stacking each crossing by height.

    Parameters
    ----------
    polylines : sequence of array_like
        One ``(N, 3)`` array per cable, in workspace metres: x, y on the table, z the height,
        from end 0 to end 1. ``N >= 2``.
    merge_radius : float, default 0.005
        Pairwise crossings closer than this (metres; default the cable diameter) are merged into
        one stacked crossing; 0 disables merging. See Notes for the exact rule.
    names : sequence of str, optional
        Cable names; ``"0"``, ``"1"``, ... by default.
    bounds : (xmin, ymin, xmax, ymax), optional
        Workspace bounds, stored in the geometry.
    height_tolerance : float, default 1e-6
        Two passes whose heights at their crossing (z interpolated linearly along each segment)
        differ by at most this are an error rather than a guess.
    degenerate : {"raise", "perturb"}, default "raise"
        What to do with touching geometry (a point on a segment, collinear overlaps, strands
        through one point, near-touches within :data:`TOUCH_TOLERANCE`): ``"raise"`` refuses it
        with the rules listed in Notes; ``"perturb"`` decides it by a fixed symbolic
        perturbation of the input (Notes, **Symbolic perturbation**), as perception output on
        integer pixel coordinates needs. Any other value raises ``[degenerate-mode]``.

    Returns
    -------
    Configuration
        Passes, planar map and geometry (ends, crossing positions, one polyline per edge that
        starts and ends exactly at its vertices). Crossings are named ``"x0"``, ``"x1"``, ... in
        order of first appearance walking cable 0 from end 0, then cable 1, ...

    Raises
    ------
    GeometryError
        On degenerate geometry (Notes list the rules); the message names the cable,
        segment and point.

    See Also
    --------
    from_stacked_polylines : 2D centrelines with explicit stacks.

    Notes
    -----
    **Degenerate geometry.** Every rule below raises :class:`~knotgraph.exceptions.GeometryError`;
    its ``rule`` attribute is the identifier in brackets and its message names the cable, segment
    (segment ``i`` joins points ``i`` and ``i + 1`` of the cable's polyline) and point. Nothing is
    repaired silently.

    * ``[polyline-shape]`` a polyline that is not an ``(N, 3)`` (``(N, 2)`` for 2D input) array of
      numbers, or no cable at all, or `names` of the wrong length;
    * ``[polyline-two-points]`` fewer than two points;
    * ``[finite-coordinates]`` a NaN or infinite coordinate;
    * ``[zero-length-segment]`` two consecutive points whose projections are closer than
      :data:`TOUCH_TOLERANCE` (a vertical segment is also zero-length on the table);
    * ``[collinear-overlap]`` two segments whose projections overlap along a stretch longer than
      :data:`TOUCH_TOLERANCE` (including a cable folding straight back onto itself);
    * ``[vertex-on-segment]`` a polyline point within :data:`TOUCH_TOLERANCE` of a segment of the
      projection other than the (at most two) segments it ends: the curves touch rather than cross,
      so whether they cross is undecidable;
    * ``[equal-heights]`` (:func:`from_polylines`) two passes of a crossing whose interpolated
      heights differ by at most `height_tolerance`;
    * ``[merge-ambiguous]`` a merged crossing whose passes lie cyclically over one another;
    * ``[concurrent-crossings]`` strands through one point (pairwise crossings within
      :data:`TOUCH_TOLERANCE` of each other) that are no stack there, such as a cable whose kink,
      shorter than `merge_radius`, crosses itself exactly on another strand;
    * ``[stack-*]`` (:func:`from_stacked_polylines`) a detected crossing without a stack, a stack
      without a detected crossing, or a stack that does not list the crossing's passes;
    * ``[coordinate-range]`` a coordinate beyond :data:`~knotgraph._model.COORDINATE_LIMIT`;
      ``[height-tolerance]`` a negative, non-finite or non-numeric `height_tolerance`;
    * ``[merge-radius]`` a negative, non-finite or non-numeric `merge_radius`;
      ``[bounds-format]`` bounds that are not four numbers (inverted bounds fail the model's own
      ``[bounds-order]``);
    * ``[degenerate-mode]`` a `degenerate` other than ``"raise"`` or ``"perturb"``.

    With ``degenerate="perturb"`` the touching rules (``[collinear-overlap]``,
    ``[vertex-on-segment]`` and ``[concurrent-crossings]`` for strands through one point) do not
    apply; the input rules (shape, two points, finite coordinates, zero-length segments,
    coordinate range) and the stacking rules still do.

    **Symbolic perturbation** (``degenerate="perturb"``). Number the points in cable order, then
    along each cable (point ``k`` of cable ``c`` is number ``n = k`` plus the earlier cables'
    point counts), and move point ``n`` on the table to ``p_n + eps * w_n``, where ``w_n`` is a
    fixed direction with coordinates in ``[-1/2, 1/2)`` from an integer hash of ``n`` (splitmix64;
    the same bits on every platform). Every orientation test -- on which side of a segment's
    line a point lies -- is the sign of ``o0 + o1 eps + o2 eps**2``; ``o0`` counts as 0 when the
    three points' triangle is thinner than :data:`TOUCH_TOLERANCE` (a near-touch is an exact
    touch), and a zero is then decided by the first non-zero of ``o1``, ``o2``: the sign for
    every small enough ``eps > 0``. So a point on another segment crosses it or not as the moved
    input does, collinear overlapping segments cross where (and as often as) their moved copies
    cross, a cable folding straight back turns by an infinitesimal angle, and strands through one
    point cross pairwise as the moved strands do. Crossings at one point of a segment are ordered
    along it as in the moved input (their parameters compared as ratios of polynomials in
    ``eps``), and a crossing of two collinear segments takes its planar map from their moved
    directions. In the moved input, pairwise crossings at one point are apart, so strands through
    one point are one stacked crossing only by the merging rule (``merge_radius > 0``), never
    with ``merge_radius=0``; where they form no stack, each pairwise crossing is its own crossing
    (crossings may then share a position in the geometry).

    Guarantee: when the touches are exact (the points lie on the lines up to float rounding, as
    on a pixel grid) and ``merge_radius = 0``, the result is the configuration that
    ``degenerate="raise"`` builds from the moved input for every small enough ``eps > 0``. With
    merging, the same holds except that a cluster whose merge test ties in the unmoved input (two
    of its strands leaving its disc through one point, or a polyline point or crossing within
    :data:`TOUCH_TOLERANCE` of the disc's rim) is left unmerged; merging never changes the knot,
    so the result is still a valid diagram of the moved input's cables. Near-touches within
    :data:`TOUCH_TOLERANCE` are decided as exact touches: the result is then that of a
    perturbation of at most about :data:`TOUCH_TOLERANCE` per point, provided the near-touches,
    moved onto their lines, are consistent with one another (as they are when each point touches
    at most one line). Not guaranteed: a coefficient ``o1`` that cancels to within rounding of
    zero without being zero (which a hash direction makes vanishingly rare) may be decided by
    ``o2``. The merging rule's own errors are as with ``"raise"``: a self-crossing run shorter
    than `merge_radius` that is no genuine isolated kink can still raise
    ``[concurrent-crossings]``, and ``[merge-ambiguous]`` and ``[equal-heights]`` apply.

    **Merging.** Two pairwise crossings closer than `merge_radius` (strictly) are joined; the
    connected groups of this relation are the *clusters* (union-find). Walking a cable from end 0,
    consecutive pairwise crossings in the same cluster belong to the same *run* when the cable's arc
    length between them is at most ``merge_radius`` plus their straight-line distance (the cable
    goes straight through); a cable that leaves the cluster and comes back makes a new run. Each run
    is one pass. A run crossing itself (a kink tighter than `merge_radius`) loses that pairwise
    crossing only when the kink is a genuine isolated kink: nothing crosses its loop (the two
    incidences are consecutive along the cable) and the loop encloses no cable end, so that
    dropping it is a Reidemeister I move, which does not change the knot. Any other run crossing
    itself -- a whole knot smaller than `merge_radius`, whose strands all run into one another --
    leaves its cluster unmerged, so merging never changes the knot type. A cluster becomes
    one stacked crossing, at the mean position of its pairwise crossings, only when it is a true
    stack: every two of its runs cross there exactly once, and the cables leave a disc around it
    with each pass's two exits opposite; the planar map is then that exit order, so it is the
    drawing's. Otherwise -- two runs crossing there twice (a tight bigon or twist) or not at all (a
    hairpin, a cable coming back), which collapsing would change into a different diagram -- the
    cluster is left unmerged: each of its pairwise crossings is its own crossing. The stack of a
    merged crossing is the order of the pairwise "above" relations (higher = above); if they are
    cyclic a ``[merge-ambiguous]`` error is raised, suggesting a smaller `merge_radius`.
    ``merge_radius=0`` disables merging, except for strands through one point: pairwise crossings
    within :data:`TOUCH_TOLERANCE` of each other have no order along the cables, so they are
    always one stacked crossing (also inside a cluster left unmerged), whose planar map is the
    order of the strands' directions there.

    **Stacks and planar map.** The higher pass at a crossing is its top (depth 0). Each crossing's
    planar map is the counter-clockwise order of its half-edges taken from the tangents of the
    segments the passes cross on (for a merged crossing, the order the cables leave it), so a
    pass's two half-edges are exactly opposite. Edge polylines are the input points between two
    vertices, with the crossing point inserted where the cable is cut (the merged point for a
    merged crossing; input points inside a merged pass, such as a dropped kink, are left out).

    Complexity: candidate pairs of segments come from a shapely ``STRtree`` over their
    bounding boxes (segments longer than the mean are cut into pieces first), so the crossing
    search costs ``O(N log N + K)`` for ``N`` points and ``K`` pairs of overlapping boxes
    (about the crossings plus each segment's neighbours), however the segments crowd: many
    strands through one small spot cost what their crossings cost, not the square of their
    count. Merging finds the pairs of crossings closer than `merge_radius` from a sorted grid
    of cells of that side (``O(C log C + K')`` for ``C`` crossings and ``K'`` pairs in
    neighbouring cells) and joins them by vectorised hooking and pointer jumping. The assembly
    is ``O(N + P)`` work for ``P`` passes, mostly making the passes, half-edges and edge
    polylines as Python tuples;
    every rule of the :class:`~knotgraph.Configuration` is then checked in numpy, in
    ``O((N + P) log P)`` (the faces of the planar map are traced by pointer doubling).

    Examples
    --------
    A two-cable twist: cable "a" runs left to right at height 1 cm, "b" zig-zags across it at
    under it, then back over it.

    >>> from knotgraph import from_polylines
    >>> a = [(0.0, 0.0, 0.01), (0.3, 0.0, 0.01)]
    >>> b = [(0.0, -0.1, 0.0), (0.1, 0.1, 0.01), (0.2, -0.1, 0.03)]
    >>> twist = from_polylines([a, b], names=["a", "b"])
    >>> [c.passes for c in twist.cables]
    [(Pass(crossing='x0', depth=0), Pass(crossing='x1', depth=1)),
     (Pass(crossing='x0', depth=1), Pass(crossing='x1', depth=0))]
    >>> [round(v, 9) for v in twist.geometry.crossings["x0"]]
    [0.05, 0.0]
    >>> twist.planar_map["x0"]
    (HalfEdge(depth=0, side=1), HalfEdge(depth=1, side=1), HalfEdge(depth=0, side=0),
     HalfEdge(depth=1, side=0))

    Pixel coordinates touch: here "b" has a vertex exactly on "a" and goes on across it, and
    "c" touches "a" at a vertex and turns back. By default that is an error; "perturb" decides
    each touch as an infinitesimally moved input would (b crosses a once, c not at all).

    >>> a = [(0.0, 0.0, 0.0), (4.0, 0.0, 0.0)]
    >>> b = [(1.0, -1.0, 1.0), (1.0, 0.0, 1.0), (2.0, 1.0, 1.0)]
    >>> c = [(2.5, 1.0, 2.0), (3.0, 0.0, 2.0), (3.5, 1.0, 2.0)]
    >>> from_polylines([a, b, c], names=["a", "b", "c"])
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.GeometryError: cable 'b' point 1 (1, 0) lies on cable 'a' segment 0: \
the cables touch rather than cross (within 1e-09 m); move the point off the segment \
[rule: vertex-on-segment]
    >>> touching = from_polylines([a, b, c], names=["a", "b", "c"], degenerate="perturb")
    >>> [len(cable.passes) for cable in touching.cables]
    [1, 1, 0]
    """
    radius = _check_radius(merge_radius)
    mode = _check_degenerate(degenerate)
    labels, arrays = _read_polylines(polylines, 3, names)
    seg = _segments(labels, [np.ascontiguousarray(a[:, :2]) for a in arrays])
    det = _detect(seg, radius, mode)
    stacks = _order_by_height(
        det,
        [a[:, 2] for a in arrays],
        _non_negative(height_tolerance, "height_tolerance", "height-tolerance"),
    )
    return _assemble(det, stacks, bounds)


def _parse_entry(entry: Any, where: str) -> tuple[str, int | None]:
    if isinstance(entry, str):
        return entry, None
    if (
        isinstance(entry, tuple | list)
        and len(entry) == 2
        and isinstance(entry[0], str)
        and isinstance(entry[1], int)
        and not isinstance(entry[1], bool)
    ):
        return entry[0], int(entry[1])
    raise _fail(
        f"{where}: stack entry {entry!r} is neither a cable name nor (cable name, occurrence)",
        "stack-format",
    )


def _order_by_stacks(det: _Detection, stacks: Stacks, match_radius: float) -> _Stacked:
    items = list(stacks.items()) if isinstance(stacks, Mapping) else list(stacks)
    names = det.seg.names
    points = det.cluster_point
    owner: dict[int, int] = {}
    result: list[list[int] | None] = [None] * len(points)
    for position, item in enumerate(items):
        try:
            location, order = item
            x, y = (float(v) for v in location)
        except (TypeError, ValueError):
            raise _fail(
                f"stack {position} is not ((x, y), [cables top to bottom]): {item!r}",
                "stack-format",
            ) from None
        where = f"stack at {_fmt((x, y))}"
        if isinstance(order, str):
            raise _fail(
                f"{where}: give a list of cable names, not the string {order!r}", "stack-format"
            )
        if not (math.isfinite(x) and math.isfinite(y)):
            raise _fail(f"{where} has a non-finite location", "stack-format")
        dist = np.hypot(points[:, 0] - x, points[:, 1] - y) if len(points) else np.zeros(0)
        near = np.flatnonzero(dist <= match_radius)
        if not near.size:
            closest = (
                f"; the nearest detected crossing is at {_fmt(points[int(np.argmin(dist))])}"
                if len(points)
                else "; no crossing was detected"
            )
            raise _fail(
                f"{where} matches no detected crossing within {match_radius:g} m{closest}",
                "stack-without-crossing",
            )
        closest = near[dist[near] == dist[near].min()]
        free = [int(k) for k in closest if int(k) not in owner]  # crossings at one point
        c = free[0] if free else int(closest[0])  # (perturb) are matched in detection order
        if c in owner:
            raise _fail(
                f"{where} and stack {owner[c]} both match the crossing detected at "
                f"{_fmt(points[c])}",
                "stack-duplicate",
            )
        owner[c] = position
        runs = det.runs_of(c)
        occurrences: dict[str, list[int]] = {}
        for r in runs:
            occurrences.setdefault(names[int(det.run_cable[r])], []).append(r)
        expected = sorted(
            f"({n!r}, {i})" if len(rs) > 1 else repr(n)
            for n, rs in occurrences.items()
            for i in range(len(rs))
        )
        chosen: list[int] = []
        for entry in order:
            cable, occurrence = _parse_entry(entry, where)
            candidates = occurrences.get(cable, [])
            if occurrence is None:
                if len(candidates) != 1:
                    raise _fail(
                        f"{where}: cable {cable!r} passes the crossing at {_fmt(points[c])} "
                        f"{len(candidates)} times; name each pass as (cable, occurrence); "
                        f"expected passes {expected}",
                        "stack-passes",
                    )
                occurrence = 0
            if not 0 <= occurrence < len(candidates):
                raise _fail(
                    f"{where}: cable {cable!r} occurrence {occurrence} does not pass the "
                    f"crossing detected at {_fmt(points[c])}; expected passes {expected}",
                    "stack-passes",
                )
            chosen.append(candidates[occurrence])
        if len(set(chosen)) != len(chosen) or len(chosen) != len(runs):
            raise _fail(
                f"{where}: the stack {list(order)} does not list each pass of the crossing "
                f"detected at {_fmt(points[c])} exactly once; expected passes {expected}",
                "stack-passes",
            )
        result[c] = chosen
    missing = [c for c, s in enumerate(result) if s is None]
    if missing:
        c = missing[0]
        raise _fail(
            f"the crossing detected at {_fmt(points[c])} (passes: "
            f"{_describe_runs(det, det.runs_of(c))}) has no stack; "
            f"{len(missing)} detected crossing(s) lack one",
            "stack-missing",
        )
    return _Stacked.from_lists([s for s in result if s is not None])


def from_stacked_polylines(
    polylines2d: Sequence[npt.ArrayLike],
    stacks: Stacks | Callable[[Point, Sequence[tuple[str, int]]], Sequence[StackEntry]],
    *,
    names: Sequence[str] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    merge_radius: float = DEFAULT_MERGE_RADIUS,
    match_radius: float | None = None,
    degenerate: Degenerate = "raise",
) -> Configuration:
    """Build a configuration from 2D cable centrelines and an explicit stack at each crossing.

    This is the shape of a perception system's output: centrelines in the image (as workspace
    x, y) and, at each crossing it saw, which cable lies on top of which.

    Parameters
    ----------
    polylines2d : sequence of array_like
        One ``(N, 2)`` array per cable, workspace metres, from end 0 to end 1; ``N >= 2``.
    stacks : mapping, sequence of pairs, or callable
        Each detected crossing's passes, top to bottom. As a mapping (or a sequence of
        ``((x, y), order)`` pairs), ``(x, y)`` is the crossing's location, matched to the nearest
        detected crossing within `match_radius`, and ``order`` lists its passes top to bottom:
        a cable name, or ``(cable name, occurrence)`` where the cable passes the crossing more
        than once (occurrence 0 = the first pass walking from that cable's end 0). As a callable,
        ``stacks(point, passes)`` is called for each detected crossing with its (x, y) and its
        passes as ``(cable name, occurrence)`` pairs in cable order, and returns the order.
    names : sequence of str, optional
        Cable names; ``"0"``, ``"1"``, ... by default.
    bounds : (xmin, ymin, xmax, ymax), optional
        Workspace bounds, stored in the geometry.
    merge_radius : float, default 0.005
        Pairwise crossings closer than this are one stacked crossing (as in
        :func:`from_polylines`; inside a merged crossing only the given stack counts).
    match_radius : float, optional
        How far (metres) a stack's location may lie from its detected crossing; defaults to
        `merge_radius` (and to 1e-6 if that is 0).
    degenerate : {"raise", "perturb"}, default "raise"
        As for :func:`from_polylines`. With ``"perturb"`` several crossings may share one
        location; stacks given at that location are matched to them in order of detection
        (a callable `stacks` is told each one's passes).

    Returns
    -------
    Configuration
        As :func:`from_polylines` returns it.

    Raises
    ------
    GeometryError
        On degenerate geometry, and with rule ``stack-missing`` for a detected crossing without
        a stack, ``stack-without-crossing`` for a stack no crossing matches,
        ``stack-duplicate`` for two stacks on one crossing, ``stack-passes`` for a stack that
        does not list the crossing's passes exactly, ``stack-format`` for a malformed entry.

    See Also
    --------
    from_polylines : 3D centrelines, stacked by height.

    Notes
    -----
    Detection and merging are the same code as :func:`from_polylines`; only the stacking
    differs. Complexity as for :func:`from_polylines`, plus ``O(S * C)`` vectorised work to match
    ``S`` stacks to ``C`` detected crossings.

    Examples
    --------
    >>> from knotgraph import from_stacked_polylines
    >>> a = [(0.0, 0.0), (0.3, 0.0)]
    >>> b = [(0.0, -0.1), (0.1, 0.1), (0.2, -0.1)]
    >>> twist = from_stacked_polylines(
    ...     [a, b], {(0.05, 0.0): ["a", "b"], (0.15, 0.0): ["b", "a"]}, names=["a", "b"]
    ... )
    >>> [c.passes for c in twist.cables]
    [(Pass(crossing='x0', depth=0), Pass(crossing='x1', depth=1)),
     (Pass(crossing='x0', depth=1), Pass(crossing='x1', depth=0))]

    A callable decides each stack from the crossing's location and passes:

    >>> def a_on_top(point, passes):
    ...     return sorted(passes, key=lambda p: p[0] != "a")
    >>> from_stacked_polylines([a, b], a_on_top, names=["a", "b"]).stack("x1")
    (PassRef(cable='a', index=1), PassRef(cable='b', index=1))
    """
    radius = _check_radius(merge_radius)
    if match_radius is None:
        match = radius if radius > 0 else 1e-6
    else:
        match = _non_negative(match_radius, "match_radius", "merge-radius")
    mode = _check_degenerate(degenerate)
    labels, arrays = _read_polylines(polylines2d, 2, names)
    det = _detect(_segments(labels, arrays), radius, mode)
    if callable(stacks):
        stacks = _call_stacks(det, stacks)
    return _assemble(det, _order_by_stacks(det, stacks, match), bounds)


def _call_stacks(
    det: _Detection,
    decide: Callable[[Point, Sequence[tuple[str, int]]], Sequence[StackEntry]],
) -> list[tuple[tuple[float, float], Sequence[StackEntry]]]:
    names = det.seg.names
    result: list[tuple[tuple[float, float], Sequence[StackEntry]]] = []
    for c, point in enumerate(det.cluster_point.tolist()):
        runs = det.runs_of(c)
        seen: dict[str, int] = {}
        passes: list[tuple[str, int]] = []
        for r in runs:
            cable = names[int(det.run_cable[r])]
            passes.append((cable, seen.get(cable, 0)))
            seen[cable] = seen.get(cable, 0) + 1
        location = (float(point[0]), float(point[1]))
        result.append((location, list(decide(location, passes))))
    return result
