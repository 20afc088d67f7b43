"""Small vectorised geometry helpers shared by the scene, the robot and the primitives."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from knotgraph._numeric import arctan2, dot, norm

__all__ = [
    "joint_bends",
    "joint_gaps",
    "planar_feet",
    "polyline_arc",
    "quat_from_z_to",
    "resample_polyline",
    "segment_distances",
    "segments_enter_box",
]

FloatArray = NDArray[np.float64]


def joint_bends(points: FloatArray) -> FloatArray:
    """The bend (radians, 0 straight, pi folded back) at each inner vertex of a polyline: the
    angle between the segments meeting there (what :attr:`PhysicsParams.bend_limit` limits).

    Examples
    --------
    >>> import numpy as np
    >>> joint_bends(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 1, 0]])).round(4).tolist()
    [1.5708, 1.5708]
    """
    d = np.diff(np.asarray(points, dtype=float), axis=0)
    across = np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1)
    return arctan2(across, (d[:-1] * d[1:]).sum(axis=1))


def joint_gaps(a0: FloatArray, a1: FloatArray) -> float:
    """Total distance from each link's end ``a1[i]`` to the next link's start ``a0[i + 1]``:
    how much longer than its rigid links a capsule chain is (0 for fewer than two links).

    Examples
    --------
    >>> import numpy as np
    >>> joint_gaps(np.array([[0.0, 0, 0], [1.5, 0, 0]]), np.array([[1.0, 0, 0], [2.5, 0, 0]]))
    0.5
    """
    if len(a0) < 2:
        return 0.0
    return float(np.linalg.norm(a0[1:] - a1[:-1], axis=1).sum())


def polyline_arc(points: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The segments of a polyline, their lengths and the cumulative arc length at each point.

    The numpy counterpart, for (M, D) centrelines, of :func:`knotgraph._geometry.arc_lengths`
    (pure Python, planar): the one copy the simulator's samplers and grasp refinement share.

    Parameters
    ----------
    points : (M, D) array
        The polyline, M >= 2.

    Returns
    -------
    segments : (M - 1, D) array
        ``points[k + 1] - points[k]``.
    lengths : (M - 1,) array
        Their Euclidean lengths.
    arc : (M,) array
        Arc length from the first point to each point (``arc[0] == 0``).

    Examples
    --------
    >>> import numpy as np
    >>> from knotgraph_sim._geometry import polyline_arc
    >>> polyline_arc(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]]))[2].tolist()
    [0.0, 5.0, 6.0]
    """
    segments = np.diff(np.asarray(points, dtype=float), axis=0)
    lengths = np.linalg.norm(segments, axis=1)
    return segments, lengths, np.concatenate([[0.0], np.cumsum(lengths)])


def resample_polyline(points: FloatArray, count: int) -> FloatArray:
    """Return `count` points spaced evenly by arc length along the polyline `points`.

    Parameters
    ----------
    points : (M, D) array
        The polyline, M >= 2.
    count : int
        The number of points wanted (>= 2); the first and last input points are kept.

    Returns
    -------
    (count, D) array
    """
    pts = np.asarray(points, dtype=float)
    arc = polyline_arc(pts)[2]
    targets = np.linspace(0.0, arc[-1], count)
    return np.stack([np.interp(targets, arc, pts[:, k]) for k in range(pts.shape[1])], axis=1)


def quat_from_z_to(direction: FloatArray) -> tuple[float, float, float, float]:
    """Return the (x, y, z, w) quaternion of the shortest rotation taking +z onto `direction`."""
    d = np.asarray(direction, dtype=float)
    d = d / norm(d)
    z = np.array([0.0, 0.0, 1.0])
    c = dot(z, d)
    if c < -0.999999:
        return (1.0, 0.0, 0.0, 0.0)
    axis = np.cross(z, d)
    w = 1.0 + c
    q = np.array([axis[0], axis[1], axis[2], w])
    q /= norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def planar_feet(point: FloatArray, starts: FloatArray, directions: FloatArray) -> FloatArray:
    """Where `point`'s nearest point lies on each segment, in the plane: ``t`` in [0, 1] along
    ``starts[i] + t * directions[i]``.

    Parameters
    ----------
    point : (2,) array
        The point (x, y).
    starts, directions : (K, 2) arrays
        Each segment's start and its vector to the end (a zero-length segment gives 0).

    Returns
    -------
    (K,) array of ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> starts = np.array([[0.0, 0.0], [0.0, 1.0], [2.0, 2.0]])
    >>> directions = np.array([[2.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    >>> planar_feet(np.array([0.5, 3.0]), starts, directions).tolist()
    [0.25, 1.0, 0.0]
    """
    dd = np.maximum(np.einsum("ij,ij->i", directions, directions), 1e-12)
    t = np.einsum("ij,ij->i", point[None] - starts, directions) / dd
    return np.asarray(np.clip(t, 0.0, 1.0), dtype=float)


def segment_distances(a0: FloatArray, a1: FloatArray, b0: FloatArray, b1: FloatArray) -> FloatArray:
    """Closest distances between segments ``a0[i]-a1[i]`` and ``b0[i]-b1[i]``, elementwise.

    Parameters
    ----------
    a0, a1, b0, b1 : (K, 3) arrays
        Segment end points.

    Returns
    -------
    (K,) array of distances.
    """
    d1 = a1 - a0
    d2 = b1 - b0
    r = a0 - b0
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    denom = a * e - b * b
    eps = 1e-15
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > eps, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = np.where(e > eps, (b * s + f) / e, 0.0)
        s = np.where(t < 0.0, np.where(a > eps, np.clip(-c / a, 0.0, 1.0), 0.0), s)
        s = np.where(t > 1.0, np.where(a > eps, np.clip((b - c) / a, 0.0, 1.0), 0.0), s)
    t = np.clip(t, 0.0, 1.0)
    p = a0 + d1 * s[:, None]
    q = b0 + d2 * t[:, None]
    return np.asarray(np.linalg.norm(p - q, axis=1), dtype=float)


def segments_enter_box(
    a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray
) -> NDArray[np.bool_]:
    """Whether each segment ``a[i] -> b[i]`` (both (n, 3)) meets the box ``lo <= x <= hi``.

    Liang-Barsky clipping: the part of the segment inside each slab ``lo[k] <= x[k] <= hi[k]``
    is an interval of its parameter; the segment meets the box where the three intervals and
    ``[0, 1]`` overlap. A segment touching the box's surface meets it.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[-2.0, 0.5, 0.5], [-2.0, 2.0, 0.5]])
    >>> b = np.array([[2.0, 0.5, 0.5], [2.0, 2.0, 0.5]])
    >>> segments_enter_box(a, b, np.zeros(3), np.ones(3)).tolist()
    [True, False]
    """
    d = b - a
    t0 = np.zeros(len(a))
    t1 = np.ones(len(a))
    inside = np.ones(len(a), dtype=bool)
    for k in range(3):
        dk = d[:, k]
        flat = np.abs(dk) < 1e-15
        inside &= ~flat | ((a[:, k] >= lo[k]) & (a[:, k] <= hi[k]))
        with np.errstate(divide="ignore", invalid="ignore"):
            e0 = np.where(flat, -np.inf, (lo[k] - a[:, k]) / dk)
            e1 = np.where(flat, np.inf, (hi[k] - a[:, k]) / dk)
        t0 = np.maximum(t0, np.minimum(e0, e1))
        t1 = np.minimum(t1, np.maximum(e0, e1))
    return np.asarray(inside & (t0 <= t1), dtype=bool)
