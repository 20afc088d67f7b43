"""Smooth 3D centreline templates of the knots of the IRON-MAN paper's tiers.

Each knot is designed as a planar diagram -- a smooth plane curve per cable (a parametrisation or
a spline through waypoints) plus the over/under decision at each crossing (from a reference
height of the parametrisation, or the alternating rule) -- and then *laid on the table*: the
cable is resampled to 15 cm, rests at its radius (2.5 mm) and rises smoothly by one cable
thickness (5 mm) per pass below it at each crossing, so the strands at a crossing are at least
5 mm apart in z. Dense variants pack the core and lay cable 0's free end across a crossing (a
stacked crossing); seeded variants add smooth random planar perturbations of about 1 mm.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from knotgraph._model import Configuration

__all__ = ["CABLE_LENGTH", "CABLE_THICKNESS", "CATALOG", "POINTS_PER_CABLE", "KnotEntry", "Variant"]

FloatArray: TypeAlias = npt.NDArray[np.float64]
Variant: TypeAlias = Literal["loose", "dense"]

#: Cable length in metres.
CABLE_LENGTH = 0.15
#: Cable thickness (diameter) in metres.
CABLE_THICKNESS = 0.005
#: Points per centreline.
POINTS_PER_CABLE = 160


# -- geometry helpers ---------------------------------------------------------------------------


def _arclength(curve: FloatArray) -> FloatArray:
    step = np.linalg.norm(np.diff(curve[:, :2], axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(step)])


def _resample(curve: FloatArray, n: int) -> FloatArray:
    """Resample a polyline to `n` points equally spaced in projected arc length."""
    s = _arclength(curve)
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, curve[:, k]) for k in range(curve.shape[1])], axis=1)


def _length(curve: FloatArray) -> float:
    return float(_arclength(curve)[-1])


def _spline(waypoints: Sequence[tuple[float, float]], per_span: int = 40) -> FloatArray:
    """A Catmull-Rom spline through 2D waypoints (ends extended by reflection)."""
    p = np.asarray(waypoints, dtype=float)
    p = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    u = np.linspace(0.0, 1.0, per_span, endpoint=False)[:, None]
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        out.append(
            0.5
            * (
                2 * p1
                + (-p0 + p2) * u
                + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2
                + (-p0 + 3 * p1 - 3 * p2 + p3) * u**3
            )
        )
    out.append(p[-2][None, :])
    return np.vstack(out)


def _extend(curve: FloatArray, total: float) -> FloatArray:
    """Extend both ends of a curve straight along their end tangents to projected length `total`."""
    extra = (total - _length(curve)) / 2
    if extra <= 0:
        return curve
    start_dir = curve[0, :2] - curve[1, :2]
    end_dir = curve[-1, :2] - curve[-2, :2]
    start_dir = start_dir / np.linalg.norm(start_dir)
    end_dir = end_dir / np.linalg.norm(end_dir)
    k = 12
    steps = np.linspace(1.0, 0.0, k, endpoint=False)[:, None] * extra
    head = np.repeat(curve[:1], k, axis=0)
    head[:, :2] = curve[0, :2] + steps * start_dir
    tail = np.repeat(curve[-1:], k, axis=0)
    tail[:, :2] = curve[-1, :2] + steps[::-1] * end_dir
    return np.vstack([head, curve, tail])


def _segment_crossings(
    a: FloatArray, b: FloatArray, same: bool
) -> list[tuple[int, float, int, float]]:
    """Proper crossings of two 2D polylines: (segment of a, t, segment of b, u)."""
    p, r = a[:-1], a[1:] - a[:-1]
    q, s = b[:-1], b[1:] - b[:-1]
    den = r[:, None, 0] * s[None, :, 1] - r[:, None, 1] * s[None, :, 0]
    qp = q[None, :, :] - p[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[None, :, 1] - qp[..., 1] * s[None, :, 0]) / den
        u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / den
    ok = (np.abs(den) > 1e-15) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    if same:
        i, j = np.indices(ok.shape)
        ok &= j > i + 1
    rows, cols = np.nonzero(ok)
    return [
        (int(i), float(t[i, j]), int(j), float(u[i, j]))
        for i, j in zip(rows.tolist(), cols.tolist(), strict=True)
    ]


@dataclass
class _Pass:
    cable: int
    s: float  # projected arc-length position along the cable
    ref: float  # reference height deciding the stack


def _crossings(curves: Sequence[FloatArray]) -> list[tuple[_Pass, _Pass, FloatArray]]:
    """All pairwise crossings of the projections, each with its two passes and its point."""
    arcs = [_arclength(c) for c in curves]
    found = []
    for i, ci in enumerate(curves):
        for j in range(i, len(curves)):
            cj = curves[j]
            for si, t, sj, u in _segment_crossings(ci[:, :2], cj[:, :2], i == j):
                zi = ci[si, 2] + t * (ci[si + 1, 2] - ci[si, 2])
                zj = cj[sj, 2] + u * (cj[sj + 1, 2] - cj[sj, 2])
                ai = arcs[i][si] + t * (arcs[i][si + 1] - arcs[i][si])
                aj = arcs[j][sj] + u * (arcs[j][sj + 1] - arcs[j][sj])
                point = ci[si, :2] + t * (ci[si + 1, :2] - ci[si, :2])
                found.append((_Pass(i, ai, zi), _Pass(j, aj, zj), point))
    return found


def _alternate(curves: Sequence[FloatArray]) -> list[FloatArray]:
    """Give plane curves reference heights making the diagram alternating along every cable."""
    flat = [np.column_stack([c[:, :2], np.zeros(len(c))]) for c in curves]
    found = _crossings(flat)
    along: dict[int, list[tuple[float, int, int]]] = {}
    for x, (p, q, _) in enumerate(found):
        along.setdefault(p.cable, []).append((p.s, x, 0))
        along.setdefault(q.cable, []).append((q.s, x, 1))
    # value[x] = which pass of crossing x is over; consecutive passes along a cable alternate
    adjacency: dict[int, list[tuple[int, int]]] = {x: [] for x in range(len(found))}
    for passes in along.values():
        passes.sort()
        for (_, x, rx), (_, y, ry) in itertools.pairwise(passes):
            adjacency[x].append((y, 1 ^ rx ^ ry))
            adjacency[y].append((x, 1 ^ rx ^ ry))
    value: dict[int, int] = {}
    for start in range(len(found)):
        if start in value:
            continue
        value[start] = 0
        todo = [start]
        while todo:
            x = todo.pop()
            for y, flip in adjacency[x]:
                want = value[x] ^ flip
                if y not in value:
                    value[y] = want
                    todo.append(y)
                elif value[y] != want:
                    raise ValueError("the design cannot be made alternating")
    out = []
    for index, c in enumerate(flat):
        s = _arclength(c)
        marks = sorted(
            (pas.s, 1.0 if value[x] == r else -1.0)
            for x, (p, q, _) in enumerate(found)
            for r, pas in enumerate((p, q))
            if pas.cable == index
        )
        z = np.interp(s, [m[0] for m in marks], [m[1] for m in marks]) if marks else s * 0
        out.append(np.column_stack([c[:, :2], z]))
    return out


def _lay(curves: Sequence[FloatArray], merge_radius: float) -> list[FloatArray]:
    """Lay 3D reference curves on the table: heights by stack rank at each crossing."""
    found = _crossings(curves)
    parent = list(range(len(found)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    points = np.array([f[2] for f in found]).reshape(-1, 2)
    for x in range(len(found)):
        for y in range(x + 1, len(found)):
            if np.linalg.norm(points[x] - points[y]) < merge_radius:
                parent[find(x)] = find(y)
    clusters: dict[int, list[int]] = {}
    for x in range(len(found)):
        clusters.setdefault(find(x), []).append(x)
    marks: list[list[tuple[float, int]]] = [[] for _ in curves]
    for members in clusters.values():
        passes = [p for x in members for p in found[x][:2]]
        runs: list[list[_Pass]] = []  # passes of one cable close along it: one pass of the stack
        for p in sorted(passes, key=lambda p: (p.cable, p.s)):
            if runs and runs[-1][0].cable == p.cable and p.s - runs[-1][-1].s < 2 * merge_radius:
                runs[-1].append(p)
            else:
                runs.append([p])
        order = sorted(runs, key=lambda run: float(np.mean([p.ref for p in run])))
        for rank, run in enumerate(order):
            for p in run:
                marks[p.cable].append((p.s, rank))
    laid = []
    for c, cable_marks in zip(curves, marks, strict=True):
        s = _arclength(c)
        z = np.zeros(len(c))
        for position, rank in cable_marks:
            if rank:
                bump = rank * CABLE_THICKNESS * np.exp(-(((s - position) / 0.004) ** 2) / 2)
                z = np.maximum(z, bump)
        for position, rank in cable_marks:  # a bottom pass stays on the table
            if rank == 0:
                z *= 1 - np.exp(-(((s - position) / 0.002) ** 2) / 2)
        laid.append(np.column_stack([c[:, :2], CABLE_THICKNESS / 2 + z]))
    return laid


def _smooth_noise(rng: np.random.Generator, n: int, amplitude: float) -> FloatArray:
    """A smooth random planar displacement along a curve (a few low Fourier modes)."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    out = np.zeros((n, 2))
    for k in range(1, 5):
        phase = rng.uniform(0, 2 * np.pi, size=2)
        weight = rng.normal(size=2) / k
        out += weight * np.sin(np.pi * k * t + phase)
    scale = amplitude / max(float(np.abs(out).max()), 1e-12)
    result: FloatArray = out * scale
    return result


# -- designs ------------------------------------------------------------------------------------

Design = Callable[[bool], list[FloatArray]]
"""A design: ``dense -> reference curves`` (arbitrary units; z is a reference height)."""


def _outer_cut(closed: FloatArray, gap: float) -> FloatArray:
    """Open a closed curve ``(n, 3)`` at its point farthest from the centroid, with a gap."""
    pts = closed[:-1]
    centre = pts[:, :2].mean(axis=0)
    k = int(np.argmax(np.linalg.norm(pts[:, :2] - centre, axis=1)))
    rolled = np.roll(pts, -k, axis=0)
    m = max(1, int(len(rolled) * gap))
    result: FloatArray = rolled[m : len(rolled) - m]
    return result


def _overhand(dense: bool) -> list[FloatArray]:
    # the trefoil (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t), opened on an outer lobe
    t = np.linspace(0.0, 2 * np.pi, 801)
    closed = np.stack(
        [np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1
    )
    return [_outer_cut(closed, 0.02)]


def _figure_eight(dense: bool) -> list[FloatArray]:
    # the figure-eight knot ((2 + cos 2t) cos 3t, (2 + cos 2t) sin 3t, sin 4t), opened outside
    t = np.linspace(0.0, 2 * np.pi, 1201)
    r = 2 + np.cos(2 * t)
    closed = np.stack([r * np.cos(3 * t), r * np.sin(3 * t), np.sin(4 * t)], axis=1)
    return [_outer_cut(closed, 0.01)]


def _twist(half_twists: int) -> Design:
    def design(dense: bool) -> list[FloatArray]:
        period = 1.6 if dense else 2.4
        x = np.linspace(-0.8, period * half_twists / 2 + 0.8, 600)
        phase = np.pi / 2 + np.clip(x, 0.0, period * half_twists / 2) * 2 * np.pi / period
        amplitude = 0.35 if dense else 0.5
        a = np.stack([x, amplitude * np.sin(phase), np.cos(phase)], axis=1)
        b = np.stack([x, -amplitude * np.sin(phase), -np.cos(phase)], axis=1)
        return [a, b]

    return design


def _two_cable_overhand(dense: bool) -> list[FloatArray]:
    (core,) = _overhand(dense)
    xy = core[:, :2]
    tangent = np.gradient(xy, axis=0)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    offset = 2.4  # core units (about 1 cm); the core is about 25 units long
    a = np.column_stack([xy + offset / 2 * normal, core[:, 2]])
    b = np.column_stack([xy - offset / 2 * normal, core[:, 2]])
    return [a, b]


def _braid(dense: bool) -> list[FloatArray]:
    # a three-strand plait (sigma_1 sigma_2^-1 repeated: alternating along every strand)
    x = np.linspace(-0.6, 4 * np.pi + 0.6, 900)
    t = np.clip(x, 0.0, 4 * np.pi)
    amp = 0.7 if dense else 1.0
    curves = [np.stack([x, amp * np.sin(t + 2 * np.pi * k / 3)], axis=1) for k in range(3)]
    return _alternate(curves)


def _square(dense: bool) -> list[FloatArray]:
    # two interlocked bights, each cable's two ends leaving on its own side (reef knot)
    a = _spline([(-4.0, 1.0), (-1.0, 1.0), (1.0, 1.0), (1.6, 0.0), (1.0, -1.0), (-1.0, -1.0),
                 (-4.0, -1.0)])  # fmt: skip
    b = _spline([(4.0, 0.5), (1.0, 0.5), (0.0, 1.2), (-1.0, 2.0), (-1.7, 0.0), (-1.0, -2.0),
                 (0.0, -1.2), (1.0, -0.5), (4.0, -0.5)])  # fmt: skip
    return _alternate([a, b])


def _across_crossing(curves: list[FloatArray]) -> FloatArray:
    """Re-route the last 3.5 cm of cable 0 on top, so its free end lies across a crossing."""
    found = _crossings(curves)
    first = curves[0]
    s = _arclength(first)
    cut = int(np.searchsorted(s, s[-1] - 0.035))
    start = first[cut, :2]
    heading = first[cut, :2] - first[cut - 1, :2]
    points = np.array([f[2] for f in found])

    def score(x: int) -> float:
        # prefer an isolated crossing ahead of the cut point (no fold, no extra merging)
        others = np.delete(points, x, axis=0)
        isolation = float(np.linalg.norm(others - points[x], axis=1).min()) if len(others) else 1.0
        ahead = float(np.dot(points[x] - start, heading)) > 0
        return isolation + (1.0 if ahead else 0.0)

    candidates = [x for x, f in enumerate(found) if f[0].cable != 0 or f[0].s < s[cut] - 0.01]
    target = points[max(candidates, key=score)]
    direction = (target - start) / float(np.linalg.norm(target - start))
    steps = np.linspace(0.0, s[-1] - s[cut], 40)[1:, None]
    top = float(max(c[:, 2].max() for c in curves)) + 1.0
    tail = np.column_stack([start + steps * direction, np.full(len(steps), top)])
    return np.vstack([first[: cut + 1], tail])


@dataclass(frozen=True)
class KnotEntry:
    """One catalogue knot: its metadata and a generator of its centrelines.

    Attributes
    ----------
    name : str
        Catalogue key (see :func:`knotgraph.catalog.list_knots`).
    tier : int
        The paper's difficulty tier (1-3); 0 for the single-cable knots.
    n_cables : int
        Number of cables.
    crossings : int
        Crossings of the loose variant (each with two passes).
    description : str
        What the knot is, and the type of its overpass closure.
    """

    name: str
    tier: int
    n_cables: int
    crossings: int
    description: str
    _design: Design = field(repr=False, compare=False)

    def curves(
        self, variant: Variant = "loose", *, seed: int | None = None, jitter: float = 0.001
    ) -> list[FloatArray]:
        """Return the centrelines, one ``(N, 3)`` array in metres per cable (table at z = 0).

        Parameters
        ----------
        variant : {"loose", "dense"}
            ``"dense"`` packs the strands and lays cable 0's free end 1 across a crossing: a
            stacked crossing under the default 5 mm merge radius.
        seed : int, optional
            With a seed, add a smooth random planar perturbation (reproducible).
        jitter : float
            Amplitude in metres of that perturbation (ignored without `seed`).

        Examples
        --------
        >>> from knotgraph.catalog import get
        >>> curves = get("overhand").curves()
        >>> len(curves), curves[0].shape
        (1, (160, 3))
        """
        if variant not in ("loose", "dense"):
            raise ValueError(f"variant must be 'loose' or 'dense', not {variant!r}")
        dense = variant == "dense"
        reference = self._design(dense)
        longest = max(_length(c) for c in reference)
        core = 0.11 if dense else 0.125
        scaled = []
        for c in reference:
            c = c.copy()
            c[:, :2] *= core / longest
            scaled.append(_extend(c, CABLE_LENGTH))
        if dense:
            scaled[0] = _across_crossing(scaled)
        rng = np.random.default_rng(seed) if seed is not None else None
        out = []
        for c in scaled:
            c = _resample(c, POINTS_PER_CABLE * 4)
            if rng is not None:
                c[:, :2] += _smooth_noise(rng, len(c), jitter)
            out.append(_resample(c, POINTS_PER_CABLE))
        laid = _lay(out, 0.005)
        centre = np.concatenate([c[:, :2] for c in laid]).mean(axis=0)
        for c in laid:
            c[:, :2] -= centre
        return laid

    def configuration(
        self,
        variant: Variant = "loose",
        *,
        seed: int | None = None,
        jitter: float = 0.001,
        merge_radius: float = 0.005,
    ) -> Configuration:
        """Build the knot's configuration with :func:`knotgraph.from_polylines`.

        Examples
        --------
        >>> from knotgraph.catalog import get
        >>> get("overhand").configuration().crossing_count
        4
        """
        from knotgraph._polylines import from_polylines

        return from_polylines(
            self.curves(variant, seed=seed, jitter=jitter),
            merge_radius=merge_radius,
            names=[chr(ord("a") + i) for i in range(self.n_cables)],
        )


CATALOG: dict[str, KnotEntry] = {
    e.name: e
    for e in [
        KnotEntry(
            "overhand",
            0,
            1,
            4,
            "Single-cable overhand knot (its tails add one crossing); closes to the trefoil 3_1.",
            _overhand,
        ),
        KnotEntry(
            "figure_eight",
            0,
            1,
            5,
            "Single-cable figure-eight knot (a 5-crossing projection); closes to 4_1.",
            _figure_eight,
        ),
        KnotEntry(
            "two_cable_twist",
            1,
            2,
            4,
            "Two cables twisted with four half-twists; lifting free ends undoes a twist, so its "
            "(hybrid or mirror) closure is the trivial link.",
            _twist(4),
        ),
        KnotEntry(
            "square_knot",
            1,
            2,
            6,
            "Square (reef) knot: two interlocked bights, each cable's two ends leaving on its own "
            "side; an alternating weave.",
            _square,
        ),
        KnotEntry(
            "three_cable_braid",
            3,
            3,
            12,
            "Three-cable plait (sigma_1 sigma_2^-1 repeated); lifting free ends undoes it, so its "
            "(hybrid or mirror) closure is the trivial link.",
            _braid,
        ),
    ]
}
