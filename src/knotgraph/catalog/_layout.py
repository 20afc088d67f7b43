"""Turn a planar knot design into smooth 3D cable centrelines lying on a table.

A *design* (:class:`Design`) gives, per cable, the waypoints of its plane curve in centimetres;
a waypoint is a free point ``(x, y)`` or the name of a *crossing point* with the pass decided
there: ``"p+"`` over, ``"p-"`` under (both strands of a crossing name the same point, so the
curves cross exactly there). The curve is a centripetal Catmull-Rom spline through the
waypoints; a *reference height* (+1 over, -1 under, 0 at free waypoints) is interpolated along
it and decides every stack. The pipeline (:func:`centrelines`):

1. spline every cable; *double* the cables listed in ``Design.doubled`` (two parallel cables a
   fixed spacing apart play one rope of the design);
2. dense variants: scale the design about its centre and re-route the last cable's free end 1
   (everything after its last crossing) on top of the diagram, through optional waypoints
   (``Design.dense_via``), straight across a chosen crossing, which then becomes a stacked
   crossing of three passes: three strands through one small disc with nothing else in it,
   every two crossing once, so that :func:`knotgraph.from_polylines` merges them;
3. extend both free ends of every cable straight along their end tangents to 15 cm;
4. seeded variants: add a smooth random planar displacement (a few low Fourier modes);
5. resample to :data:`POINTS_PER_CABLE` points and *lay* the cables: each rests on the table at
   its radius and, at each crossing, rises by one cable thickness per pass below it (flat on top
   of the strand it crosses, then a smooth cosine ramp), so the strands of a crossing are one
   thickness apart in z.

Why step 2 keeps the knot: the re-routed end lies above every strand, so it is removed again by
lifting that free end (DESIGN section 3) -- an isotopy of the overpass closure under the
``"mirror"`` stacking, and under ``"cable"`` stacking too, because the last cable's closing arc
is the lowest of the closing arcs (the end, moving between the diagram and that arc, meets
nothing on its way).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

from knotgraph._numeric import dot, norm
from knotgraph.exceptions import DesignError

__all__ = [
    "CABLE_LENGTH",
    "CABLE_THICKNESS",
    "POINTS_PER_CABLE",
    "Design",
    "Token",
    "centrelines",
    "pairwise_crossings",
]

FloatArray: TypeAlias = npt.NDArray[np.float64]
Token: TypeAlias = tuple[float, float] | str
"""A waypoint: a free point ``(x, y)`` in cm, or ``"name+"`` / ``"name-"`` (over / under at the
crossing point ``name``)."""

#: Cable length in metres.
CABLE_LENGTH = 0.15
#: Cable thickness (diameter) in metres.
CABLE_THICKNESS = 0.005
#: Points per centreline.
POINTS_PER_CABLE = 160
#: Design units (cm) in metres.
_UNIT = 0.01
#: Reference height of a re-routed dense end (above every pass of the design).
_TOP = 3.0
#: Sideways offset (cm) of the dense end from the crossing it stacks on: its three pairwise
#: crossings lie within about 0.2 mm, so the merged crossing's disc (5 mm beyond them) stays
#: clear of a strand 6 mm away, such as a doubled cable's twin.
_SIDE = 0.01
#: Half-length (cm) of the chord that estimates a tangent.
_CHORD = 0.1


@dataclass(frozen=True)
class Design:
    """A planar knot design (coordinates in cm).

    Attributes
    ----------
    points : mapping of str to (float, float)
        The crossing points.
    cables : sequence of sequence of Token
        Per rope of the design, its waypoints from end 0 to end 1.
    dense_target : str or (float, float)
        The crossing (a point's name, or a location near it) that the dense variant's
        re-routed end passes over.
    dense_reach : float
        How far (cm) the re-routed end runs on past the crossing, at least.
    scale : float
        Factor applied to every coordinate.
    alternating : bool
        Ignore the signs of the tokens: make the diagram alternate along every cable.
    doubled : tuple of int
        Ropes laid as two parallel cables (in place, in this order: the rope's cable, then its
        twin on its right).
    spacing : float
        Centre-to-centre distance of doubled cables, in cm.
    dense_scale : float
        How much the dense variant shrinks the design (doubled cables keep their `spacing`).
    woven : tuple of int
        The last cable's passes at its crossings with the other cables, in order from its end
        0: ``+1`` over, ``-1`` under (its reference height is set to +-2 there, beyond every
        other cable's). Empty: the tokens decide, as everywhere else.
    dense_via : tuple of (float, float)
        Waypoints (cm, design coordinates like `points`) that the dense variant's re-routed end
        passes on its way to `dense_target`. Empty: straight there, turning round first when the
        crossing lies behind the end.
    """

    points: Mapping[str, tuple[float, float]]
    cables: Sequence[Sequence[Token]]
    dense_target: str | tuple[float, float]
    doubled: tuple[int, ...] = ()
    spacing: float = 0.75
    dense_scale: float = 0.85
    dense_reach: float = 0.4
    scale: float = 1.0
    alternating: bool = False
    woven: tuple[int, ...] = ()
    dense_via: tuple[tuple[float, float], ...] = ()


# -- plane curves ------------------------------------------------------------------------------


def _arclength(curve: FloatArray) -> FloatArray:
    step = np.linalg.norm(np.diff(curve[:, :2], axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(step)])


def _resample(curve: FloatArray, n: int) -> FloatArray:
    """Resample a polyline to `n` points equally spaced in projected arc length."""
    s = _arclength(curve)
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, curve[:, k]) for k in range(curve.shape[1])], axis=1)


def _spline(points: FloatArray, per_span: int = 24) -> FloatArray:
    """A centripetal Catmull-Rom spline through rows of `points` (any number of columns).

    The parameter uses the planar distance of the first two columns; the ends are extended by
    reflection so the curve starts and ends at the first and last point.
    """
    p = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    out = [p[1][None, :]]
    # samples at the middles of equal parameter steps: the waypoints themselves are no vertices
    # (but the two ends), so two curves through one crossing point cross inside segments, not
    # exactly at a vertex of both, where rounding decides whether the crossing is found 0, 1 or
    # 2 times
    u = (np.arange(per_span) + 0.5) / per_span
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        d = [max(norm((b - a)[:2]) ** 0.5, 1e-9) for a, b in
             ((p0, p1), (p1, p2), (p2, p3))]  # fmt: skip
        t0, t1 = 0.0, d[0]
        t2, t3 = t1 + d[1], t1 + d[1] + d[2]
        t = (t1 + u * (t2 - t1))[:, None]
        a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1
        a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2
        a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3
        b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2
        b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3
        out.append((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2)
    out.append(p[-2][None, :])
    return np.vstack(out)


def _waypoints(design: Design, tokens: Sequence[Token]) -> FloatArray:
    rows = []
    for token in tokens:
        if isinstance(token, str):
            name, sign = token[:-1], token[-1]
            x, y = design.points[name]
            rows.append((x * design.scale, y * design.scale, {"+": 1.0, "-": -1.0}[sign]))
        else:
            rows.append((token[0] * design.scale, token[1] * design.scale, 0.0))
    return np.asarray(rows, dtype=float)


def _offset(curve: FloatArray, distance: float) -> FloatArray:
    """The parallel curve at signed `distance` (to the right of the direction of travel)."""
    tangent = np.gradient(curve[:, :2], axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    right = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)
    out = curve.copy()
    out[:, :2] += distance * right
    return out


def _extend(curve: FloatArray, total: float) -> FloatArray:
    """Extend both ends straight along their end tangents to projected length `total`."""
    extra = (total - float(_arclength(curve)[-1])) / 2
    if extra < -1e-6:
        raise DesignError(f"a designed cable is {-2 * extra:.3g} longer than the cable length")
    if extra <= 1e-6:
        return curve
    k = max(2, int(np.ceil(extra / 0.05)))
    steps = np.linspace(1.0, 0.0, k, endpoint=False)[:, None] * extra
    ends = []
    for end, before in ((curve[0], curve[1]), (curve[-1], curve[-2])):
        direction = (end[:2] - before[:2]) / norm(end[:2] - before[:2])
        piece = np.repeat(end[None, :], k, axis=0)
        piece[:, :2] = end[:2] + steps * direction
        ends.append(piece)
    return np.vstack([ends[0], curve, ends[1][::-1]])


# -- crossings ---------------------------------------------------------------------------------


def pairwise_crossings(
    curves: Sequence[FloatArray],
) -> list[tuple[tuple[int, float, float], tuple[int, float, float], FloatArray]]:
    """All proper crossings of the projections of polylines ``(N, >= 2)``.

    Returns
    -------
    list of ((cable, s, value), (cable, s, value), point)
        Per crossing its two passes -- cable index, projected arc length along the cable, and
        the third column interpolated there (or 0) -- and the crossing point.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0.0, 0.0], [2.0, 0.0]])
    >>> b = np.array([[1.0, -1.0], [1.0, 1.0]])
    >>> [(p[0], p[1]) for p in pairwise_crossings([a, b])[0][:2]]
    [(0, 1.0), (1, 1.0)]
    """
    arcs = [_arclength(c) for c in curves]
    found = []
    for i, j in itertools.combinations_with_replacement(range(len(curves)), 2):
        a, b = curves[i], curves[j]
        p, r = a[:-1, :2], a[1:, :2] - a[:-1, :2]
        q, s = b[:-1, :2], b[1:, :2] - b[:-1, :2]
        den = r[:, None, 0] * s[None, :, 1] - r[:, None, 1] * s[None, :, 0]
        qp = q[None, :, :] - p[:, None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[..., 0] * s[None, :, 1] - qp[..., 1] * s[None, :, 0]) / den
            u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / den
        ok = (np.abs(den) > 1e-15) & (t >= 0) & (t < 1) & (u >= 0) & (u < 1)
        if i == j:
            ok &= np.triu(np.ones_like(ok), 2)
        for si, sj in zip(*np.nonzero(ok), strict=True):
            ti, uj = float(t[si, sj]), float(u[si, sj])
            vi = float(a[si, 2] + ti * (a[si + 1, 2] - a[si, 2])) if a.shape[1] > 2 else 0.0
            vj = float(b[sj, 2] + uj * (b[sj + 1, 2] - b[sj, 2])) if b.shape[1] > 2 else 0.0
            ai = float(arcs[i][si] + ti * (arcs[i][si + 1] - arcs[i][si]))
            aj = float(arcs[j][sj] + uj * (arcs[j][sj + 1] - arcs[j][sj]))
            found.append(((i, ai, vi), (j, aj, vj), a[si, :2] + ti * r[si]))
    return found


# -- the pipeline ------------------------------------------------------------------------------


def _plane_curves(design: Design, dense: bool) -> list[FloatArray]:
    """Splined (and doubled) plane curves in cm, third column the reference height."""
    splined = [_spline(_waypoints(design, tokens)) for tokens in design.cables]
    if design.alternating:  # a woven last cable keeps its own over / under
        alternated = _alternate(splined[:-1] if design.woven else splined)
        splined = alternated + splined[len(alternated) :]
    if design.woven:
        splined[-1] = _weave(splined, design.woven)
    centre = np.mean(np.vstack([c[:, :2] for c in splined]), axis=0)
    if dense:  # shrink before doubling, so that doubled cables keep their spacing
        for c in splined:
            c[:, :2] = centre + design.dense_scale * (c[:, :2] - centre)
    curves: list[FloatArray] = []
    for index, curve in enumerate(splined):
        if index in design.doubled:
            half = design.spacing / 2
            curves += [_offset(curve, -half), _offset(curve, half)]
        else:
            curves.append(curve)
    if dense:
        named = design.dense_target
        target = np.asarray(design.points[named] if isinstance(named, str) else named)
        via = [np.asarray(v, dtype=float) for v in design.dense_via]
        aim, *route = (
            centre + design.dense_scale * (p * design.scale - centre) for p in [target, *via]
        )
        curves[-1] = _across(curves, aim, design.dense_reach, route)
    return curves


def _weave(curves: Sequence[FloatArray], signs: Sequence[int]) -> FloatArray:
    """The last curve with reference heights +-2 at its passes over / under the other curves."""
    last = len(curves) - 1
    found = pairwise_crossings([c[:, :2] for c in curves])
    passes = sorted(
        p[1]
        for f in found
        for p, q in ((f[0], f[1]), (f[1], f[0]))
        if p[0] == last and q[0] != last
    )
    if len(passes) != len(signs):
        raise DesignError(
            f"the woven cable crosses the others {len(passes)} times, not {len(signs)}"
        )
    curve = curves[last].copy()
    s = _arclength(curve)
    # keep the curve's own heights away from its woven passes, +-2 within 0.15 cm of each
    xs = [float(s[0])]
    zs = [float(curve[0, 2])]
    for position, sign in zip(passes, signs, strict=True):
        for ds, value in ((-0.45, None), (-0.15, 2.0 * sign), (0.15, 2.0 * sign), (0.45, None)):
            x = position + ds
            if x <= xs[-1] or x >= s[-1]:
                continue
            xs.append(x)
            zs.append(float(np.interp(x, s, curve[:, 2])) if value is None else value)
    xs.append(float(s[-1]))
    zs.append(float(curve[-1, 2]))
    curve[:, 2] = np.interp(s, xs, zs)
    return curve


def _point_at(curve: FloatArray, s: float) -> FloatArray:
    """The point of `curve` at projected arc length `s` (clamped to the curve), interpolated, so
    that it moves continuously with `s` and with the curve."""
    arc = _arclength(curve)
    t = min(max(s, 0.0), float(arc[-1]))
    return np.array([np.interp(t, arc, curve[:, k]) for k in range(curve.shape[1])])


def _tangent(curve: FloatArray, s: float) -> FloatArray:
    """Unit planar direction of `curve` at arc length `s`: the chord over 1 mm either side
    (interpolated, never snapped to a vertex, so a rounding-sized change of `s` or of the curve
    turns it by a rounding-sized angle)."""
    d = _point_at(curve, s + _CHORD)[:2] - _point_at(curve, s - _CHORD)[:2]
    result: FloatArray = d / norm(d)
    return result


def _across(
    curves: list[FloatArray], target: FloatArray, reach: float, via: Sequence[FloatArray] = ()
) -> FloatArray:
    """Re-route the last cable's free end 1 on top, through `via`, straight across the crossing
    nearest `target` (three strands through one small disc, the end on top of the other two)."""
    found = pairwise_crossings(curves)
    last = len(curves) - 1
    mine = [p for f in found for p in f[:2] if p[0] == last]
    best = int(np.argmin([norm(f[2] - target) for f in found]))
    (ca, sa, _), (cb, sb, _), aim = found[best]
    curve = curves[last]
    arc = _arclength(curve)
    # cut at an interpolated point, not the nearest vertex: snapping moved the start (and the
    # whole re-routed end) by a sample spacing whenever rounding moved the cut across a vertex
    cut = max(p[1] for p in mine) + 0.45
    cut_point = _point_at(curve, cut)
    start = cut_point[:2]
    heading = _tangent(curve, cut)
    # cross the two strands along a bisector of their angle: with `via`, the one closest to
    # the heading from the last waypoint; without, whichever of ta + tb, ta - tb is longer
    ta, tb = _tangent(curves[ca], sa), _tangent(curves[cb], sb)
    bisectors = [v / norm(v) for v in (ta + tb, ta - tb)]
    if via:
        approach = aim - via[-1]
        direction = max((s * v for v in bisectors for s in (1, -1)), key=lambda v: dot(v, approach))
    else:
        direction = max((ta + tb, ta - tb), key=norm)
        direction /= norm(direction)
        if dot(aim - start, direction) < 0:
            direction = -direction
    side = np.array([-direction[1], direction[0]])
    left = np.array([-heading[1], heading[0]])
    entry = aim - 0.7 * direction
    towards = 1.0 if dot(entry - start, left) > 0 else -1.0
    waypoints = [(*start, cut_point[2]), (*(start + 0.4 * heading), cut_point[2])]
    if via:
        waypoints += [(*v, _TOP) for v in via]
    elif dot(entry - start, heading) < 0.8:  # the crossing is behind: turn round first
        turn = towards * left * 0.55
        waypoints += [
            (*(start + 0.9 * heading + turn), _TOP),
            (*(start + 0.4 * heading + 2 * turn), _TOP),
        ]
    waypoints += [
        (*(entry + _SIDE * side), _TOP),
        (*(aim + _SIDE * side - 0.3 * direction), _TOP),
        (*(aim + _SIDE * side), _TOP),
        (*(aim + _SIDE * side + reach * direction), _TOP),
    ]
    head = curve[arc < cut - 1e-6]
    length = float(_arclength(np.vstack([head, _spline(np.asarray(waypoints))]))[-1])
    spare = CABLE_LENGTH / _UNIT - length  # run on past the crossing as far as the cable goes
    if spare < 0:
        raise DesignError(f"the dense end is {-spare:.3g} cm too short to reach its crossing")
    waypoints[-1] = (*(aim + _SIDE * side + (reach + spare / 2) * direction), _TOP)
    return np.vstack([head, _spline(np.asarray(waypoints))])


def _alternate(curves: Sequence[FloatArray]) -> list[FloatArray]:
    """Reference heights (+-1 at each pass) making the diagram alternate along every cable."""
    found = pairwise_crossings([c[:, :2] for c in curves])
    along: dict[int, list[tuple[float, int, int]]] = {}
    for x, (p, q, _) in enumerate(found):
        along.setdefault(p[0], []).append((p[1], x, 0))
        along.setdefault(q[0], []).append((q[1], x, 1))
    # value[x]: which pass of crossing x is over; consecutive passes along a cable alternate
    adjacency: dict[int, list[tuple[int, int]]] = {x: [] for x in range(len(found))}
    for passes in along.values():
        passes.sort()
        for (_, x, rx), (_, y, ry) in itertools.pairwise(passes):
            adjacency[x].append((y, 1 ^ rx ^ ry))
            adjacency[y].append((x, 1 ^ rx ^ ry))
    value: dict[int, int] = {}
    for first in range(len(found)):
        if first in value:
            continue
        value[first] = 0
        todo = [first]
        while todo:
            x = todo.pop()
            for y, flip in adjacency[x]:
                if y not in value:
                    value[y] = value[x] ^ flip
                    todo.append(y)
                elif value[y] != value[x] ^ flip:
                    raise DesignError("the design cannot be made alternating")
    out = []
    for index, c in enumerate(curves):
        s = _arclength(c)
        marks = sorted(
            (pas[1], 1.0 if value[x] == r else -1.0)
            for x, (p, q, _) in enumerate(found)
            for r, pas in enumerate((p, q))
            if pas[0] == index
        )
        z = np.interp(s, [m[0] for m in marks], [m[1] for m in marks]) if marks else 0 * s
        out.append(np.column_stack([c[:, :2], z]))
    return out


def _smooth_noise(rng: np.random.Generator, n: int, amplitude: float) -> FloatArray:
    """A smooth random planar displacement along a curve: a few low Fourier modes."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    out = np.zeros((n, 2))
    for k in range(1, 5):
        phase = rng.uniform(0, 2 * np.pi, size=2)
        weight = rng.normal(size=2) / k
        out += weight * np.sin(np.pi * k * t + phase)
    result: FloatArray = out * (amplitude / max(float(np.abs(out).max()), 1e-12))
    return result


def _lay(curves: Sequence[FloatArray], merge_radius: float) -> list[FloatArray]:
    """Heights from the stack rank of each pass at each (merged) crossing; table at z = 0."""
    found = pairwise_crossings(curves)
    parent = list(range(len(found)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for x, y in itertools.combinations(range(len(found)), 2):
        if norm(found[x][2] - found[y][2]) < merge_radius:
            parent[find(x)] = find(y)
    clusters: dict[int, list[int]] = {}
    for x in range(len(found)):
        clusters.setdefault(find(x), []).append(x)
    marks: list[list[tuple[float, int]]] = [[] for _ in curves]
    for members in clusters.values():
        passes = sorted((p for x in members for p in found[x][:2]), key=lambda p: (p[0], p[1]))
        runs: list[list[tuple[int, float, float]]] = []  # passes of one cable in one go
        for p in passes:
            if runs and runs[-1][0][0] == p[0] and p[1] - runs[-1][-1][1] < 2 * merge_radius:
                runs[-1].append(p)
            else:
                runs.append([p])
        order = sorted(runs, key=lambda run: float(np.mean([p[2] for p in run])))
        for rank, run in enumerate(order):
            for p in run:
                marks[p[0]].append((p[1], rank))
    return [
        np.column_stack([c[:, :2], CABLE_THICKNESS / 2 + _heights(_arclength(c), m)])
        for c, m in zip(curves, marks, strict=True)
    ]


def _heights(s: FloatArray, marks: Sequence[tuple[float, int]]) -> FloatArray:
    """Height above the table along a cable: flat at ``rank * thickness`` within 2.5 mm of each
    pass, cosine ramps between passes (down to the table where passes are far apart)."""
    flat, ramp = 0.0025, 0.005
    z = np.zeros(len(s))
    knots: list[tuple[float, float]] = []  # (arc length, height) corners of the profile
    for position, rank in sorted(marks):
        h = rank * CABLE_THICKNESS
        a, b = position - flat, position + flat
        if knots and a - knots[-1][0] > 2 * ramp:
            knots += [(knots[-1][0] + ramp, 0.0), (a - ramp, 0.0)]
        elif not knots:
            knots.append((a - ramp, 0.0))
        knots += [(a, h), (b, h)]
    if knots:
        knots.append((knots[-1][0] + ramp, 0.0))
    for (s0, h0), (s1, h1) in itertools.pairwise(knots):
        inside = (s >= s0) & (s <= s1)
        if s1 <= s0:
            continue
        u = (s[inside] - s0) / (s1 - s0)
        z[inside] = h0 + (h1 - h0) * 0.5 * (1 - np.cos(np.pi * u))
    return z


def centrelines(
    design: Design,
    *,
    dense: bool = False,
    seed: int | None = None,
    jitter: float = 0.001,
    merge_radius: float = 0.005,
) -> list[FloatArray]:
    """Return the laid centrelines of `design`, one ``(POINTS_PER_CABLE, 3)`` array per cable.

    Parameters
    ----------
    design : Design
        The planar design.
    dense : bool
        Scale the design by ``design.dense_scale`` and re-route the last cable's free end over
        the crossing ``design.dense_target`` (a stacked crossing).
    seed : int, optional
        With a seed, add a smooth random planar displacement of amplitude `jitter` (metres).
    jitter : float
        See `seed`.
    merge_radius : float
        Crossings closer than this are stacked together when the heights are laid.

    Returns
    -------
    list of numpy.ndarray
        Metres, x and y on the table centred on the knot, z the height of the centreline.

    Examples
    --------
    >>> d = Design({"x": (0.0, 0.0)}, [[(-1.0, -1.0), "x+", (1.0, 1.0)],
    ...                                [(-1.0, 1.0), "x-", (1.0, -1.0)]], "x")
    >>> a, b = centrelines(d)
    >>> round(float(a[:, 2].max() - b[:, 2].max()), 4)
    0.005
    """
    curves = [c * np.array([_UNIT, _UNIT, 1.0]) for c in _plane_curves(design, dense)]
    rng = np.random.default_rng(seed) if seed is not None else None
    out = []
    for c in curves:
        c = _resample(_extend(c, CABLE_LENGTH), POINTS_PER_CABLE * 4)
        if rng is not None:
            c[:, :2] += _smooth_noise(rng, len(c), jitter)
        out.append(_resample(c, POINTS_PER_CABLE))
    laid = _lay(out, merge_radius)
    centre = np.concatenate([c[:, :2] for c in laid]).mean(axis=0)
    for c in laid:
        c[:, :2] -= centre
    return laid
