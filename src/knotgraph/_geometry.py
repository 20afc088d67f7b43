"""The one copy of the planar polyline formulas: jaw angles, arc length, clipping to bounds.

Private, shared by the planner (:mod:`knotgraph._planner`), the public action builders
(:mod:`knotgraph.actions`) and the simulator and learned perception (``knotgraph_sim``), so that
the same grasp or the same pull is computed the same way, to the last bit, wherever it is made.
Pure Python on ``(x, y)`` pairs of floats (numpy scalars are converted with ``float``); every
function is deterministic and works in metres and radians.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Iterable, Sequence
from typing import NamedTuple

from knotgraph.exceptions import GeometryError

__all__ = [
    "TANGENT_HALF_SPAN",
    "CableArc",
    "arc_lengths",
    "clip_motion",
    "clip_point",
    "jaw_angle",
    "wrap_jaw",
]

Vec = tuple[float, float]
"""A point or a direction in the plane, in metres."""

#: Half the chord (metres, along the cable) over which :meth:`CableArc.tangent_at` measures the
#: cable's direction: 1.5 mm either side, so one short polyline segment does not set the jaws.
TANGENT_HALF_SPAN = 0.0015

_HALF_PI = math.pi / 2


def wrap_jaw(theta: float) -> float:
    """The jaw angle equal to `theta` up to a half turn, in (-pi/2, pi/2].

    Two jaws closing at `theta` and at ``theta + pi`` grip the same way, so every jaw angle is
    stated in that one range.

    Parameters
    ----------
    theta : float
        An angle in radians.

    Returns
    -------
    float
        ``theta + k pi`` for the integer ``k`` that puts it in (-pi/2, pi/2].

    Raises
    ------
    GeometryError
        With rule ``"finite-coordinates"``, if `theta` is NaN or infinite.

    Examples
    --------
    >>> import math
    >>> from knotgraph._geometry import wrap_jaw
    >>> round(wrap_jaw(3.0), 6), wrap_jaw(-math.pi / 2) == math.pi / 2
    (-0.141593, True)
    """
    if not math.isfinite(theta):
        raise GeometryError(f"jaw angle {theta!r} is not finite", rule="finite-coordinates")
    if abs(theta) > 4 * math.pi:  # exact, and keeps the loops below to a few steps
        theta = math.fmod(theta, math.pi)
    while theta > _HALF_PI:
        theta -= math.pi
    while theta <= -_HALF_PI:
        theta += math.pi
    return theta


def jaw_angle(direction: Sequence[float]) -> float:
    """The jaw angle closing across a cable that runs along `direction`, in (-pi/2, pi/2].

    The jaws close perpendicular to the cable: ``atan2(dy, dx) + pi/2``, wrapped by
    :func:`wrap_jaw`. Either sense of `direction` gives the same angle. A zero direction has no
    angle; like ``atan2(0, 0) = 0`` it gives ``pi/2``, the angle for a cable along x.

    Parameters
    ----------
    direction : (dx, dy)
        The cable's direction; any length.

    Raises
    ------
    GeometryError
        With rule ``"finite-coordinates"``, if a component is NaN or infinite.

    Examples
    --------
    >>> import math
    >>> from knotgraph._geometry import jaw_angle
    >>> jaw_angle((1.0, 0.0)) == math.pi / 2, jaw_angle((0.0, 1.0)), jaw_angle((0.0, -1.0))
    (True, 0.0, 0.0)
    """
    dx, dy = float(direction[0]), float(direction[1])
    if not (math.isfinite(dx) and math.isfinite(dy)):
        raise GeometryError(
            f"direction ({dx!r}, {dy!r}) has a non-finite component", rule="finite-coordinates"
        )
    return wrap_jaw(math.atan2(dy, dx) + _HALF_PI)


def arc_lengths(points: Sequence[Sequence[float]]) -> list[float]:
    """Cumulative arc length along a polyline: 0 at its first point, the total at its last.

    Examples
    --------
    >>> from knotgraph._geometry import arc_lengths
    >>> arc_lengths([(0.0, 0.0), (3.0, 4.0), (3.0, 5.0)])
    [0.0, 5.0, 6.0]
    """
    arc = [0.0]
    for a, b in itertools.pairwise(points):
        arc.append(arc[-1] + math.dist(a, b))
    return arc


class CableArc(NamedTuple):
    """A polyline (a cable from end 0 to end 1) parametrised by arc length.

    Build it with :meth:`through`; `arc` is :func:`arc_lengths` of `points`.

    Examples
    --------
    >>> from knotgraph._geometry import CableArc
    >>> line = CableArc.through([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])
    >>> line.arc, line.point_at(1.5), line.point_at(5.0)
    ([0.0, 1.0, 2.0], (1.0, 0.5), (1.0, 1.0))
    >>> [round(v, 9) for v in line.tangent_at(0.5)]
    [0.003, 0.0]
    """

    points: list[Vec]
    arc: list[float]

    @classmethod
    def through(cls, points: Iterable[Sequence[float]]) -> CableArc:
        """The arc through `points` (at least two, finite; repeated points are allowed).

        Raises
        ------
        GeometryError
            With rule ``"polyline-points"`` for fewer than two points, or
            ``"finite-coordinates"`` for a NaN or infinite coordinate.
        """
        pts = [(float(p[0]), float(p[1])) for p in points]
        if len(pts) < 2:
            raise GeometryError(
                f"a cable arc needs at least two points, got {len(pts)}", rule="polyline-points"
            )
        for k, (x, y) in enumerate(pts):
            if not (math.isfinite(x) and math.isfinite(y)):
                raise GeometryError(
                    f"cable arc point {k} ({x!r}, {y!r}) is not finite", rule="finite-coordinates"
                )
        return cls(pts, arc_lengths(pts))

    @property
    def total(self) -> float:
        """The whole arc length."""
        return self.arc[-1]

    def point_at(self, s: float) -> Vec:
        """The point at arc length `s`, clamped to [0, :attr:`total`] (the cable's ends).

        Raises
        ------
        GeometryError
            With rule ``"finite-coordinates"``, if `s` is NaN.
        """
        if math.isnan(s):
            raise GeometryError("arc length s is NaN", rule="finite-coordinates")
        s = min(self.total, max(0.0, s))
        k = min(len(self.arc) - 1, max(1, bisect.bisect_left(self.arc, s)))
        a, b = self.points[k - 1], self.points[k]
        span = self.arc[k] - self.arc[k - 1]
        t = (s - self.arc[k - 1]) / span if span > 0 else 0.0
        return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))

    def tangent_at(self, s: float) -> Vec:
        """The cable's direction (towards end 1, not normalised) at arc length `s`.

        The chord from ``s - TANGENT_HALF_SPAN`` to ``s + TANGENT_HALF_SPAN`` (clamped to the
        cable); ``(1, 0)`` where that chord has no length (all its points coincide).
        """
        a = self.point_at(s - TANGENT_HALF_SPAN)
        b = self.point_at(s + TANGENT_HALF_SPAN)
        d = (b[0] - a[0], b[1] - a[1])
        return d if math.hypot(*d) > 0 else (1.0, 0.0)


def clip_motion(x: float, d: float, lo: float, hi: float) -> float:
    """Shorten a motion by `d` from `x` along one axis so that it stays inside [lo, hi].

    The result has the sign of `d` or is zero: a motion is shortened, never reversed. From a
    start inside [lo, hi] it ends inside; from a start outside it never goes further out.

    Examples
    --------
    >>> from knotgraph._geometry import clip_motion
    >>> clip_motion(0.0, 0.5, -1.0, 0.2), clip_motion(0.0, -0.5, -1.0, 0.2)
    (0.2, -0.5)
    >>> clip_motion(0.3, 0.5, -1.0, 0.2)  # already past hi: no further
    0.0
    """
    if d > 0:
        return max(0.0, min(x + d, hi) - x)
    if d < 0:
        return min(0.0, max(x + d, lo) - x)
    return 0.0


def clip_point(point: Sequence[float], lo: Sequence[float], hi: Sequence[float]) -> Vec:
    """The point of the rectangle [lo, hi] (corners ``(xmin, ymin)``, ``(xmax, ymax)``)
    nearest to `point`: each coordinate clamped.

    Examples
    --------
    >>> from knotgraph._geometry import clip_point
    >>> clip_point((0.5, -2.0), (0.0, 0.0), (0.3, 1.0))
    (0.3, 0.0)
    """
    return (
        min(float(hi[0]), max(float(lo[0]), float(point[0]))),
        min(float(hi[1]), max(float(lo[1]), float(point[1]))),
    )
