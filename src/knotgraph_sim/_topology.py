"""The topology referee: pass-through events, clearance and stretch, independent of the physics.

Every :data:`SAMPLE_EVERY` physics steps the referee reads the capsule axes of every cable and
follows each cable's centreline as the ground-truth perception reads it (one segment per link,
from joint to joint, a joint being the midpoint of the gap between the two link ends that meet
there: a strand passing through a stretched joint's gap crosses that segment). Over every pair
of non-adjacent segments (within one cable: links at least 2 apart; across cables: every pair)
it measures

* the closest distance (the clearance; a fraction of the cable diameter),
* the over/under order of each pair whose overhead (xy) projections cross: the sign of the
  height difference at the crossing,

and each cable's chain length (links plus the gaps at their joints) over its rest length.

A *pass-through event* is

* a **flip**: a pair of segments whose projections cross at two consecutive samples while the
  sign of its height difference at the crossing changes (the two strands swapped over and
  under), confirmed at the physics step's resolution: some pair of its group (below) must
  cross at two consecutive physics steps between the samples with its order swapped. A cable
  sliding along itself through a wrap around another brings the wrap's other crossing, of the
  other order, onto the same pair of links within one sampling interval without passing
  through anything (untouched seed ``three_cable_carrick_bend`` 1301 in
  ``benchmarks/SIM_RESULTS.md``); the referee keeps every step's link axes between samples
  for this (reading them costs far less than a sample), or
* a **contact loss**: a pair whose axes come closer than :data:`CLOSE_FRACTION` of a
  diameter (two capsules overlapping by more than a radius, a pass-through in progress),
  counted once until the pair separates past :data:`RELEASE_FRACTION` again.

Several pairs of neighbouring links flagged at the same sample (within :data:`GROUP_LINKS`
links on both cables) are one event. The referee is geometry only: it reads the link poses
through the scene and never changes the simulation.

Thresholds have margins so that no event depends on the last bit of a float: a flip needs a
height difference of at least :data:`FLIP_MIN_DZ` at both samples (a smaller one means the axes
are within that distance, which the contact-loss rule already catches), and projections count
as crossing with their parameters inside ``[-CROSS_SLACK, 1 + CROSS_SLACK]`` (a crossing near a
joint belongs to both pairs beside it, so a crossing sliding across a joint keeps its pair).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p
from numpy.typing import NDArray

import knotgraph
from knotgraph.exceptions import InvalidArgumentError
from knotgraph_sim._geometry import FloatArray, joint_gaps, segment_distances
from knotgraph_sim._scene import CABLE_RADIUS, Scene

__all__ = [
    "CLOSE_FRACTION",
    "CROSS_SLACK",
    "FLIP_MIN_DZ",
    "GROUP_LINKS",
    "RELEASE_FRACTION",
    "SAMPLE_EVERY",
    "PairTable",
    "PassThrough",
    "TopologyReferee",
    "TopologySample",
    "chain_stretch",
    "closure_invariants",
    "link_axes",
    "measure",
]

SAMPLE_EVERY = 8
"""Physics steps between two samples of the referee (every second control tick at 240 Hz):
about 6 % of an episode's wall time (``benchmarks/sim_physics.py --cost``)."""
CLOSE_FRACTION = 0.5
"""Axes closer than this fraction of the diameter are a pass-through event (contact loss)."""
RELEASE_FRACTION = 0.75
"""A pair flagged as too close counts again only after its axes were this far apart."""
FLIP_MIN_DZ = 2.0e-4
"""Least height difference (m) at a crossing, at both samples, for its flip to count."""
CROSS_SLACK = 0.25
"""Projections cross when both segment parameters lie in ``[-slack, 1 + slack]``."""
GROUP_LINKS = 2
"""Flagged pairs this many links apart (on both cables) at one sample are one event."""

IntArray = NDArray[np.int_]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class PassThrough:
    """One pass-through event: when, which kind, which cables and links.

    Attributes
    ----------
    step : int
        The scene's physics step count at the sample that detected it.
    kind : str
        ``"flip"`` (over/under swapped at a persisting crossing) or ``"close"`` (axes closer
        than :data:`CLOSE_FRACTION` of a diameter).
    cables : tuple of str
        The two cables (the same name twice for a cable passing through itself).
    links : tuple of int
        The two links (indices from end 0 of each cable).
    clearance : float
        The pair's axis distance at that sample, as a fraction of the diameter.
    """

    step: int
    kind: str
    cables: tuple[str, str]
    links: tuple[int, int]
    clearance: float

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "step": self.step,
            "kind": self.kind,
            "cables": list(self.cables),
            "links": list(self.links),
            "clearance": round(self.clearance, 4),
        }


@dataclass(frozen=True)
class PairTable:
    """The link pairs a referee watches, over segments stacked cable after cable.

    Attributes
    ----------
    owner : (L,) int array
        The cable index of each stacked segment.
    index : (L,) int array
        The link index of each segment within its cable.
    i, j : (K,) int arrays
        The watched pairs (``i < j``, stacked indices).
    """

    owner: IntArray
    index: IntArray
    i: IntArray
    j: IntArray

    @classmethod
    def of(cls, sizes: list[int]) -> PairTable:
        """The pairs of chains of `sizes` links: links >= 2 apart within one, all across two.

        Examples
        --------
        >>> table = PairTable.of([4, 2])
        >>> [(int(a), int(b)) for a, b in zip(table.i, table.j)][:4]
        [(0, 2), (0, 3), (0, 4), (0, 5)]
        """
        owner = np.repeat(np.arange(len(sizes)), sizes)
        index = np.concatenate([np.arange(n) for n in sizes]) if sizes else np.zeros(0, int)
        i, j = np.triu_indices(int(owner.size), k=1)
        keep = (owner[i] != owner[j]) | (np.abs(index[i] - index[j]) >= 2)
        return cls(owner, index, i[keep], j[keep])


@dataclass(frozen=True)
class TopologySample:
    """What one sample measured over the pairs of a :class:`PairTable`.

    Attributes
    ----------
    distance : (K,) array
        Closest axis distance of each pair (m).
    crossing : (K,) bool array
        Whether the pair's projections cross (with :data:`CROSS_SLACK`).
    dz : (K,) array
        Height of segment i minus segment j at the projected crossing (0 where none).
    """

    distance: FloatArray
    crossing: BoolArray
    dz: FloatArray


def measure(a0: FloatArray, a1: FloatArray, table: PairTable) -> TopologySample:
    """Clearance and projected crossings of `table`'s pairs of segments ``a0[k]-a1[k]``.

    Parameters
    ----------
    a0, a1 : (L, 3) arrays
        The segments' end points, stacked in `table`'s order.
    table : PairTable
        The pairs to measure.

    Returns
    -------
    TopologySample

    Examples
    --------
    >>> import numpy as np
    >>> a0 = np.array([[-1.0, 0, 0], [0, -1, 1], [5, 5, 5]])
    >>> a1 = np.array([[1.0, 0, 0], [0, 1, 1], [6, 5, 5]])
    >>> s = measure(a0, a1, PairTable.of([1, 1, 1]))
    >>> s.crossing.tolist(), float(s.dz[0])
    ([True, False, False], -1.0)
    """
    i, j = table.i, table.j
    p0, p1, q0, q1 = a0[i], a1[i], a0[j], a1[j]
    dist = segment_distances(p0, p1, q0, q1)
    r = p1 - p0
    s = q1 - q0
    qp = q0 - p0
    rxs = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    ok = np.abs(rxs) > 1e-12
    den = np.where(ok, rxs, 1.0)
    t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / den
    u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / den
    lo, hi = -CROSS_SLACK, 1.0 + CROSS_SLACK
    crossing = ok & (t >= lo) & (t <= hi) & (u >= lo) & (u <= hi)
    # Heights on the segments themselves (clamped): near a joint, the joint's height.
    tc, uc = np.clip(t, 0.0, 1.0), np.clip(u, 0.0, 1.0)
    dz = np.where(crossing, (p0[:, 2] + tc * r[:, 2]) - (q0[:, 2] + uc * s[:, 2]), 0.0)
    return TopologySample(dist, crossing, dz)


def chain_stretch(a0: FloatArray, a1: FloatArray, rest: float) -> float:
    """A chain's length (its links' axes plus the gaps at the joints) over `rest`.

    Examples
    --------
    >>> import numpy as np
    >>> a0 = np.array([[0.0, 0, 0], [1.5, 0, 0]])
    >>> a1 = np.array([[1.0, 0, 0], [2.5, 0, 0]])
    >>> chain_stretch(a0, a1, 2.0)
    1.25
    """
    links = float(np.linalg.norm(a1 - a0, axis=1).sum())
    return (links + joint_gaps(a0, a1)) / rest


def link_axes(pos: FloatArray, q: FloatArray, half: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Capsule axes' ends ``(a0, a1)`` from centres `pos` (n, 3), quaternions `q` (n, 4,
    x y z w) and half-lengths `half` (n,): the axis is each body's local z, from its
    quaternion (no per-link matrix calls)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    axis = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)
    off = axis * half[:, None]
    return pos - off, pos + off


@dataclass
class TopologyReferee:
    """Watches cables for pass-through events, clearance and stretch (see the module).

    On a scene: :meth:`attach` samples now (the baseline) and then every `every` physics steps
    (a step hook of the scene: actions, settles and recoveries alike), :meth:`detach` stops.
    Without one, :meth:`observe` takes samples given as arrays (hand-made chains in tests).

    Parameters
    ----------
    scene : Scene, optional
        The scene whose cables are watched (every cable, extracted ones included: a cable
        may pass through one lying in the termination area).
    every : int
        Physics steps between samples.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(-0.02, 0.02, 9)
    >>> a = np.stack([x, 0 * x, 0 * x + 0.005], axis=1)   # over
    >>> b = np.stack([0 * x, x, 0 * x], axis=1)           # under
    >>> chains = lambda dz: [("a", a[:-1], a[1:]), ("b", b[:-1] + [0, 0, dz], b[1:] + [0, 0, dz])]
    >>> ref = TopologyReferee()
    >>> ref.observe(chains(0.0), step=0); ref.observe(chains(0.010), step=8)
    >>> [(e.kind, e.cables) for e in ref.events]
    [('flip', ('a', 'b'))]
    """

    scene: Scene | None = None
    every: int = SAMPLE_EVERY
    events: list[PassThrough] = field(default_factory=list)
    min_clearance: float = math.inf
    """Smallest centreline distance of a watched pair seen so far, over the diameter."""
    max_stretch: dict[str, float] = field(default_factory=dict)
    """Per cable: its largest chain length over rest length seen so far."""
    samples: int = 0
    seconds: float = 0.0
    """Wall time (s) spent sampling."""
    _key: tuple[tuple[str, int], ...] = ()
    _table: PairTable | None = None
    _prev: TopologySample | None = None
    _engaged: BoolArray = field(default_factory=lambda: np.zeros(0, bool))
    _segments: tuple[FloatArray, FloatArray] | None = None
    """The last sample's segments (starts, ends), stacked in the pair table's order."""
    _between: list[list[tuple[Any, Any]]] = field(default_factory=list)
    """The links' PyBullet poses at each physics step since the last sample (scene mode),
    turned into chains only to confirm a flip."""

    def __repr__(self) -> str:
        return (
            f"TopologyReferee(every={self.every}, samples={self.samples}, "
            f"events={len(self.events)}, min_clearance={self.min_clearance:.3f})"
        )

    def attach(self) -> None:
        """Sample the scene now (the baseline) and then every :attr:`every` physics steps,
        keeping the link axes of the steps between (to confirm a flip)."""
        scene = self._scene()
        self.sample()
        scene.add_step_hook(1, self._on_step)

    def detach(self) -> None:
        """Stop sampling the scene."""
        if self.scene is not None:
            self.scene.remove_step_hook(self._on_step)

    def _on_step(self) -> None:
        scene = self._scene()
        if scene.steps % self.every == 0:
            self.sample()
            return
        t0 = time.perf_counter()
        self._between.append(_poses(scene))
        self.seconds += time.perf_counter() - t0

    def _scene(self) -> Scene:
        if self.scene is None:
            raise InvalidArgumentError("this TopologyReferee watches no scene: use observe()")
        return self.scene

    @property
    def first(self) -> PassThrough | None:
        """The first event, if any."""
        return self.events[0] if self.events else None

    def sample(self) -> None:
        """Read every cable's link axes from the scene and :meth:`observe` them."""
        t0 = time.perf_counter()
        scene = self._scene()
        poses, self._between = self._between, []
        if scene.cables:
            self._observe(
                _chains(scene, _poses(scene)),
                scene.steps,
                lambda: [_chains(scene, s) for s in poses],
            )
        self.seconds += time.perf_counter() - t0

    def observe(
        self,
        chains: Sequence[tuple[str, FloatArray, FloatArray]],
        step: int,
        between: Sequence[Sequence[tuple[str, FloatArray, FloatArray]]] = (),
    ) -> None:
        """Take one sample of capsule chains: clearance, stretch, events since the last sample.

        Parameters
        ----------
        chains : sequence of (name, a0, a1)
            Per cable, its links' axis ends from end 0: ``a0[k]`` to ``a1[k]``, each (n, 3).
            The cable is the centreline through the links and the midpoints of the gaps at
            their joints (as the ground-truth perception reads it); its rest length is the
            links' own (rigid) length.
        step : int
            The physics step the sample is taken at (recorded with an event).
        between : sequence of chains, optional
            The same chains at each physics step since the previous sample, in order: a flip
            counts only where it shows between two consecutive ones (see the module). Empty:
            the two samples are consecutive.
        """
        self._observe(chains, step, lambda: between)

    def _observe(
        self,
        chains: Sequence[tuple[str, FloatArray, FloatArray]],
        step: int,
        between: Callable[[], Sequence[Sequence[tuple[str, FloatArray, FloatArray]]]],
    ) -> None:
        key = tuple((name, len(a0)) for name, a0, _ in chains)
        if self._table is None or key != self._key:
            self._key, self._table, self._prev = key, PairTable.of([n for _, n in key]), None
            self._engaged = np.zeros(self._table.i.size, bool)
        table = self._table
        for name, a0, a1 in chains:
            rest = float(np.linalg.norm(a1 - a0, axis=1).sum())
            stretch = chain_stretch(a0, a1, rest)
            self.max_stretch[name] = max(self.max_stretch.get(name, 0.0), stretch)
        segments, last = _stacked(chains), self._segments
        self.samples += 1
        if table.i.size:
            now = measure(*segments, table)

            def fine() -> list[tuple[FloatArray, FloatArray]]:
                assert last is not None
                return [last, *(_stacked(c) for c in between()), segments]

            self._judge(table, now, [name for name, _ in key], step, fine)
            self._prev = now
        self._segments = segments

    def _judge(
        self,
        table: PairTable,
        now: TopologySample,
        names: list[str],
        step: int,
        fine: Callable[[], list[tuple[FloatArray, FloatArray]]],
    ) -> None:
        """Clearance, contact losses, and flips confirmed on the `fine` steps (this sample's
        and the previous one's segments and those of the steps between)."""
        diameter = 2.0 * CABLE_RADIUS
        self.min_clearance = min(self.min_clearance, float(now.distance.min()) / diameter)
        close = now.distance < CLOSE_FRACTION * diameter
        onset = close & ~self._engaged
        self._engaged = (self._engaged | close) & (now.distance < RELEASE_FRACTION * diameter)
        flip = np.zeros_like(close)
        if self._prev is not None:
            flip = _flipped(self._prev, now)
            if flip.any() and len(steps := fine()) > 2:
                for k in np.flatnonzero(flip).tolist():
                    flip[k] = _flips_between(table, k, steps)
        self._record(table, now, (flip, onset & ~flip), names, step)

    def _record(
        self,
        table: PairTable,
        now: TopologySample,
        masks: tuple[BoolArray, BoolArray],
        names: list[str],
        step: int,
    ) -> None:
        """Group the flagged pairs of one sample into events (flips first) and keep them."""
        flagged: list[tuple[int, int, int, int]] = []
        for kind, mask in zip(("flip", "close"), masks, strict=True):
            for k in np.flatnonzero(mask).tolist():
                i, j = int(table.i[k]), int(table.j[k])
                ci, cj = int(table.owner[i]), int(table.owner[j])
                li, lj = int(table.index[i]), int(table.index[j])
                near = any(
                    (ci, cj) == (a, b) and abs(li - x) <= GROUP_LINKS and abs(lj - y) <= GROUP_LINKS
                    for a, b, x, y in flagged
                )
                flagged.append((ci, cj, li, lj))  # pairs chain into one event along the cables
                if near:
                    continue
                clearance = float(now.distance[k]) / (2.0 * CABLE_RADIUS)
                self.events.append(
                    PassThrough(step, kind, (names[ci], names[cj]), (li, lj), clearance)
                )

    def summary(self) -> dict[str, Any]:
        """The episode record's fields: ``pass_throughs``, ``first_pass_through``,
        ``min_clearance`` (diameters), ``max_stretch`` (per cable), ``referee_samples``,
        ``referee_seconds``."""
        first = self.first
        return {
            "pass_throughs": len(self.events),
            "first_pass_through": first.to_dict() if first is not None else None,
            "min_clearance": None if math.isinf(self.min_clearance) else self.min_clearance,
            "max_stretch": dict(self.max_stretch),
            "referee_samples": self.samples,
            "referee_seconds": self.seconds,
        }


def _poses(scene: Scene) -> list[tuple[Any, Any]]:
    """Every cable's links' PyBullet poses (position, quaternion), cable after cable
    (extracted cables too)."""
    c = scene.client
    return [
        p.getBasePositionAndOrientation(b, physicsClientId=c)
        for cb in scene.cables
        for b in cb.links
    ]


def _chains(
    scene: Scene, poses: Sequence[tuple[Any, Any]]
) -> list[tuple[str, FloatArray, FloatArray]]:
    """The cables' link axes (as :meth:`TopologyReferee.observe` takes them) from the links'
    PyBullet poses (:func:`_poses`)."""
    half = np.concatenate([np.full(len(cb.links), cb.segment_length / 2) for cb in scene.cables])
    a0, a1 = link_axes(np.array([s[0] for s in poses]), np.array([s[1] for s in poses]), half)
    bounds = np.cumsum([0] + [len(cb.links) for cb in scene.cables])
    return [
        (cb.name, a0[lo:hi], a1[lo:hi])
        for cb, lo, hi in zip(scene.cables, bounds[:-1], bounds[1:], strict=True)
    ]


def _stacked(chains: Sequence[tuple[str, FloatArray, FloatArray]]) -> tuple[FloatArray, FloatArray]:
    """The chains' centreline segments (starts, ends), cable after cable: each link's axis
    with its ends moved to the midpoints of the gaps at its joints."""
    starts, ends = [], []
    for _, a0, a1 in chains:
        joint = (a1[:-1] + a0[1:]) / 2
        starts.append(np.concatenate([a0[:1], joint]))
        ends.append(np.concatenate([joint, a1[-1:]]))
    return np.concatenate(starts), np.concatenate(ends)


def _flipped(prev: TopologySample, now: TopologySample) -> BoolArray:
    """Pairs crossing at both samples with their order swapped (|dz| >= FLIP_MIN_DZ at both)."""
    out: BoolArray = (
        prev.crossing
        & now.crossing
        & (np.sign(prev.dz) != np.sign(now.dz))
        & (np.abs(prev.dz) >= FLIP_MIN_DZ)
        & (np.abs(now.dz) >= FLIP_MIN_DZ)
    )
    return out


def _flips_between(
    table: PairTable, k: int, steps: Sequence[tuple[FloatArray, FloatArray]]
) -> bool:
    """Whether pair `k`'s flip shows at the steps' resolution: a pair of its group (within
    :data:`GROUP_LINKS` links of it on both cables) whose projections cross at every one of a
    run of consecutive `steps` while its order (the sign of dz where ``|dz| >=``
    :data:`FLIP_MIN_DZ`; steps nearer level keep the last order) changes."""
    i, j = table.i[k], table.j[k]
    group = np.flatnonzero(
        (table.owner[table.i] == table.owner[i])
        & (table.owner[table.j] == table.owner[j])
        & (np.abs(table.index[table.i] - table.index[i]) <= GROUP_LINKS)
        & (np.abs(table.index[table.j] - table.index[j]) <= GROUP_LINKS)
    )
    sub = PairTable(table.owner, table.index, table.i[group], table.j[group])
    order = np.zeros(group.size)
    for a0, a1 in steps:
        sample = measure(a0, a1, sub)
        sure = sample.crossing & (np.abs(sample.dz) >= FLIP_MIN_DZ)
        now = np.where(sure, np.sign(sample.dz), 0.0)
        if np.any((order != 0) & (now != 0) & (now != order)):
            return True
        order = np.where(sample.crossing, np.where(sure, now, order), 0.0)
    return False


def closure_invariants(lines: Sequence[FloatArray], merge_radius: float = 0.005) -> dict[str, Any]:
    """The closure invariants of cable centrelines (as :class:`GroundTruthPerception` reads
    them, through :func:`knotgraph.from_polylines`), to compare before and after a pull.

    Parameters
    ----------
    lines : sequence of (M, 3) arrays
        The centrelines, in cable order.
    merge_radius : float
        As for :func:`knotgraph.from_polylines` (the ground-truth perception's default).

    Returns
    -------
    dict
        ``"cable_knots"``: the Alexander polynomial of each cable's own closure
        (:func:`knotgraph.cable_closures`); ``"linking"``: the linking matrix of the closure
        that joins each cable's ends (``stacking="cable"``); ``"closure"``: the Alexander
        polynomial of the default (``"auto"``) closure, preserved by every simplifying move.
        Polynomials as coefficient tuples (``LaurentPolynomial.coefficients``).

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[0.0, 0, 0], [0.1, 0, 0]])
    >>> closure_invariants([line])["cable_knots"]
    [(1,)]
    """
    config = knotgraph.from_polylines(list(lines), merge_radius=merge_radius)
    return {
        "cable_knots": [
            knotgraph.alexander_polynomial(pd).coefficients
            for pd in knotgraph.cable_closures(config)
        ],
        "linking": knotgraph.linking_matrix(config, stacking="cable"),
        "closure": knotgraph.alexander_polynomial(knotgraph.closure_pd(config)).coefficients,
    }
