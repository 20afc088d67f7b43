"""The overpass closure of a configuration as a PD code, and its linking matrix.

The *overpass closure* (DESIGN §3) joins the two ends of each cable by a closing arc that passes
over every strand of the diagram, turning ``n`` open cables into a closed link of ``n``
components. This module builds it combinatorially from the planar map:

1. every stacked crossing of ``k`` passes is resolved into its ``k(k-1)/2`` pairwise crossings by
   a small generic perturbation consistent with the rotation (each pass becomes a chord of a small
   disk between the positions of its two half-edges, slightly shifted so no three chords meet);
2. each cable's closing arc runs parallel to the cable, just to its left, from end 1 back to
   end 0, above every strand. Near each pairwise crossing of passes ``P`` (above) and ``Q`` the
   two cables and their two arcs then meet in four crossings: ``P`` over ``Q``, the arc of ``P``
   over ``Q``, the arc of ``Q`` over ``P``, and the two arcs, stacked by the `stacking` rule.

Stacking rules for where two closing arcs cross (cables ``i`` at pass ``P``, ``j`` at ``Q``):

``"auto"`` (the default)
    ``"cable"`` for one cable, ``"mirror"`` for two or more: the closure preserved by every
    simplifying move (lift, R1, R2) for the cable count at hand. Until knotgraph 0.1.0 the
    default was ``"cable"`` whatever the cable count; for several cables that closure changes
    under lifts (below), so pass ``stacking="cable"`` explicitly where the link obtained by
    joining each cable's ends in cable order is meant (for example the link that
    :func:`knotgraph.interop.cut_open` cut open).

``"cable"``
    DESIGN's stacked closure: arcs of different cables are stacked in cable order (cable 0's arc
    highest); a cable's own arc descends monotonically from end 1 to end 0, so for one cable
    this is the standard overpass closure of a knotoid [1]_. For ``n >= 2`` cables it is *not*
    invariant under the lift move: one crossing with cable 0 on top closes to a Hopf link,
    although lifting cable 0's free end removes the crossing (see Examples).
``"mirror"``
    the arcs copy the diagram with every stack reversed (the arc of the lower pass is above): the
    closure is the *double* of the tangle, ``T`` glued to its mirror image. Each simplifying move
    (R1, R2, lift) is then a local isotopy of the closure, for any number of cables, but a single
    knotted cable ``K`` closes to ``K # -K*`` (an overhand to the square knot, not a trefoil).

Both come from arcs laid at heights (a layer per cable above the diagram for ``"cable"``, the
mirrored diagram for ``"mirror"``), so where three strands of the closure cross pairwise their
order is never cyclic: the closure does not depend on the perturbation that resolves a stack, and
an R3 move of the configuration is an R3 move of the closure. A mixed rule -- arcs of different
cables as in ``"mirror"``, a cable's own arc as in ``"cable"`` -- has no such heights: at a stack
of a pass of cable ``a``, a pass of ``b`` below it and an earlier pass of ``a`` below both, the
three arcs cross cyclically, and sliding ``b`` to one side or the other of ``a``'s crossing (an
isotopy of the cables) changes the closure, so it is not offered.

Components are numbered as the cables; a cable without crossings gives an unknotted component
without crossings, which a PD code cannot show (it is simply absent from the code).

References
----------
.. [1] V. Turaev, "Knotoids", Osaka Journal of Mathematics 49 (2012) 195-223.
.. [2] C. Livingston, A. H. Moore, "KnotInfo: Table of Knot Invariants", knotinfo.math.indiana.edu
   (the PD convention used here).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, TypeAlias

from knotgraph._disjoint import DisjointSets
from knotgraph._model import Configuration, HalfEdge
from knotgraph.exceptions import InvalidArgumentError, NoPlanarMapError

__all__ = [
    "ClosureDiagram",
    "NoPlanarMapError",
    "PDCode",
    "Stacking",
    "cable_closures",
    "closure_diagram",
    "closure_pd",
    "linking_matrix",
]

PDCode: TypeAlias = list[tuple[int, int, int, int]]
"""A PD code: one ``(i, j, k, l)`` per crossing, ``i`` the incoming under-edge, then
counter-clockwise; edges are numbered from 1, consecutively along each component."""

Stacking: TypeAlias = Literal["auto", "cable", "mirror"]
"""How closing arcs cross each other; see the module documentation."""

STACKINGS: tuple[Stacking, ...] = ("auto", "cable", "mirror")


def resolve_stacking(
    config: Configuration, stacking: Stacking = "auto"
) -> Literal["cable", "mirror"]:
    """Return the stacking rule `stacking` stands for on `config` (``"auto"`` resolved).

    ``"auto"`` is ``"cable"`` for one cable and ``"mirror"`` for several: the closure that
    every simplifying move preserves for that cable count (see :doc:`/model`).

    Raises
    ------
    knotgraph.exceptions.InvalidArgumentError
        For an unknown rule (also a ``ValueError``).

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> two = from_pass_sequences({"a": [("x", 0)], "b": [("x", 1)]})
    >>> resolve_stacking(two), resolve_stacking(two, "cable")
    ('mirror', 'cable')
    """
    if stacking not in STACKINGS:
        raise InvalidArgumentError(f"stacking must be one of {STACKINGS}, not {stacking!r}")
    if stacking == "auto":
        return "cable" if len(config.cables) == 1 else "mirror"
    return stacking


@dataclass(frozen=True)
class ClosureDiagram:
    """The overpass closure as an oriented link diagram.

    Attributes
    ----------
    pd : list of (int, int, int, int)
        The PD code (see :data:`PDCode`).
    components : tuple of int
        Per PD crossing, the closure components (cable positions) of its under and over strand.
    signs : tuple of int
        Per PD crossing, its sign (+1 right-handed, -1 left-handed).
    n_components : int
        The number of components, one per cable (also those without crossings).
    """

    pd: PDCode
    components: tuple[tuple[int, int], ...]
    signs: tuple[int, ...]
    n_components: int


@dataclass(frozen=True)
class _Strand:
    cable: int
    index: int  # pass index along the cable
    depth: int
    direction: tuple[float, float]


@dataclass(frozen=True)
class _Pairwise:
    over: _Strand
    under: _Strand


def _cross(u: tuple[float, float], v: tuple[float, float]) -> float:
    return u[0] * v[1] - u[1] * v[0]


def _resolve_stacks(
    config: Configuration,
) -> tuple[list[_Pairwise], list[list[tuple[int, bool]]]]:
    """Pairwise crossings of a generic perturbation; per cable its (crossing, is_over) events."""
    planar_map = config.planar_map
    assert planar_map is not None
    cable_pos = {name: i for i, name in enumerate(config.cable_names)}
    # per (cable position, pass index): list of (parameter along the chord, pairwise id, is_over)
    along: dict[tuple[int, int], list[tuple[float, int, bool]]] = {}
    pairwise: list[_Pairwise] = []
    for crossing in config.crossing_names:
        stack = config.stack(crossing)
        rotation = planar_map[crossing]
        k = len(stack)
        position = {half: p for p, half in enumerate(rotation)}
        chords = []
        for depth, ref in enumerate(stack):
            q0 = position[HalfEdge(depth, 0)]
            q1 = position[HalfEdge(depth, 1)]
            a = (math.cos(math.pi * q0 / k), math.sin(math.pi * q0 / k))
            b = (math.cos(math.pi * q1 / k), math.sin(math.pi * q1 / k))
            norm = math.hypot(b[0] - a[0], b[1] - a[1])
            u = ((b[0] - a[0]) / norm, (b[1] - a[1]) / norm)
            # a small shift, distinct per depth, keeps three chords from meeting in one point
            shift = 0.3 / k * (((depth * 0.6180339887498949 + 0.3819660112501051) % 1.0) - 0.5)
            mid = ((a[0] + b[0]) / 2 - shift * u[1], (a[1] + b[1]) / 2 + shift * u[0])
            chords.append((mid, u))
            along.setdefault((cable_pos[ref.cable], ref.index), [])
        for d in range(k):
            for e in range(d + 1, k):
                (md, ud), (me, ue) = chords[d], chords[e]
                det = _cross(ud, ue)
                dx, dy = me[0] - md[0], me[1] - md[1]
                s = _cross((dx, dy), ue) / det  # along chord d
                r = _cross((dx, dy), ud) / det  # along chord e
                over_ref, under_ref = stack[d], stack[e]
                pid = len(pairwise)
                pairwise.append(
                    _Pairwise(
                        _Strand(cable_pos[over_ref.cable], over_ref.index, d, ud),
                        _Strand(cable_pos[under_ref.cable], under_ref.index, e, ue),
                    )
                )
                along[(cable_pos[over_ref.cable], over_ref.index)].append((s, pid, True))
                along[(cable_pos[under_ref.cable], under_ref.index)].append((r, pid, False))
    events: list[list[tuple[int, bool]]] = []
    for i, cable in enumerate(config.cables):
        seq: list[tuple[int, bool]] = []
        for index in range(len(cable.passes)):
            seq.extend((pid, is_over) for _, pid, is_over in sorted(along[(i, index)]))
        events.append(seq)
    return pairwise, events


def _arcs_order(p: _Pairwise, stacking: Literal["cable", "mirror"]) -> bool:
    """Whether the arc of the over-pass `p.over` is above the arc of `p.under`."""
    o, u = p.over, p.under
    if stacking == "mirror":
        return False
    if o.cable != u.cable:
        return o.cable < u.cable
    return o.index > u.index  # the arc descends from end 1 to end 0


def closure_diagram(config: Configuration, *, stacking: Stacking = "auto") -> ClosureDiagram:
    """Return the overpass closure of `config` as an oriented link diagram.

    Parameters
    ----------
    config : Configuration
        A configuration with a planar map.
    stacking : {"auto", "cable", "mirror"}, default "auto"
        How the closing arcs cross each other (see the module documentation); ``"auto"`` is
        ``"cable"`` for one cable and ``"mirror"`` for several (until knotgraph 0.1.0 the
        default was ``"cable"`` for any cable count).

    Returns
    -------
    ClosureDiagram
        The PD code with the component and sign of each crossing.

    Raises
    ------
    NoPlanarMapError
        If `config` has no planar map.
    InvalidArgumentError
        If `stacking` is neither ``"cable"`` nor ``"mirror"``.

    Examples
    --------
    >>> from knotgraph import from_pass_sequences
    >>> x = from_pass_sequences(
    ...     {"a": [("x", 0)], "b": [("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    ... )
    >>> d = closure_diagram(x, stacking="cable")
    >>> len(d.pd), d.n_components, sum(d.signs)
    (4, 2, 2)
    >>> sum(closure_diagram(x).signs)  # two cables: the "mirror" closure by default
    0
    """
    if config.planar_map is None:
        raise NoPlanarMapError(
            "the overpass closure needs the planar map (rotation at each crossing); this "
            "configuration has none"
        )
    rule = resolve_stacking(config, stacking)
    pairwise, events = _resolve_stacks(config)
    # closure crossing key: (pairwise id, version of the over-pass, version of the under-pass),
    # version 0 = the cable, 1 = its closing arc. Per key: [under in, under out, over in, over out]
    slots: dict[tuple[int, int, int], list[int]] = {}
    label = 0
    for cable_events in events:
        walk: list[tuple[tuple[int, int, int], bool]] = []  # (key, our strand is the over one)
        for pid, is_over in cable_events:  # the cable, from end 0 to end 1
            walk.extend(_meet(pairwise[pid], pid, is_over, copy=False))
        for pid, is_over in reversed(cable_events):  # the arc, from end 1 back to end 0
            walk.extend(_meet(pairwise[pid], pid, is_over, copy=True))
        m = len(walk)
        for t, (key, ours_over) in enumerate(walk):
            incoming = label + 1 + (t - 1) % m
            outgoing = label + 1 + t
            entry = slots.setdefault(key, [0, 0, 0, 0])
            base = 2 if ours_over else 0
            entry[base], entry[base + 1] = incoming, outgoing
        label += m
    pd: PDCode = []
    components: list[tuple[int, int]] = []
    signs: list[int] = []
    for (pid, vo, vu), (u_in, u_out, o_in, o_out) in slots.items():
        p = pairwise[pid]
        o_dir = p.over.direction if vo == 0 else (-p.over.direction[0], -p.over.direction[1])
        u_dir = p.under.direction if vu == 0 else (-p.under.direction[0], -p.under.direction[1])
        upper_is_over = _upper_is_over(p, vo, vu, rule)
        if upper_is_over:
            top, bottom = (o_in, o_out, o_dir), (u_in, u_out, u_dir)
            comps = (p.under.cable, p.over.cable)
        else:
            top, bottom = (u_in, u_out, u_dir), (o_in, o_out, o_dir)
            comps = (p.over.cable, p.under.cable)
        turn = _cross(bottom[2], top[2])
        if turn > 0:
            pd.append((bottom[0], top[0], bottom[1], top[1]))
        else:
            pd.append((bottom[0], top[1], bottom[1], top[0]))
        components.append(comps)
        signs.append(1 if turn < 0 else -1)
    return ClosureDiagram(pd, tuple(components), tuple(signs), len(config.cables))


def _upper_is_over(p: _Pairwise, vo: int, vu: int, stacking: Literal["cable", "mirror"]) -> bool:
    """Whether the version `vo` of the over-pass is above version `vu` of the under-pass."""
    if vo == vu == 0:
        return True
    if vo != vu:
        return vo == 1  # a closing arc is above every strand of the diagram
    return _arcs_order(p, stacking)


def _meet(
    p: _Pairwise, pid: int, is_over: bool, *, copy: bool
) -> list[tuple[tuple[int, int, int], bool]]:
    """The two closure crossings met near pairwise crossing `p`, in walking order."""
    ours, other = (p.over, p.under) if is_over else (p.under, p.over)
    # walking along the cable in direction a, the other arc (left of the other cable) comes first
    # when cross(a, b) > 0; walking back along our arc, the other cable comes first then.
    arc_first = (_cross(ours.direction, other.direction) > 0) != copy
    order = (1, 0) if arc_first else (0, 1)
    v = 1 if copy else 0
    result = []
    for w in order:
        key = (pid, v, w) if is_over else (pid, w, v)
        result.append((key, is_over))
    return result


def closure_pd(config: Configuration, *, stacking: Stacking = "auto") -> PDCode:
    """Return a PD code of the overpass closure of `config` (KnotInfo / spherogram convention).

    Each crossing is ``(i, j, k, l)``: ``i`` the incoming under-edge, then the other three edges
    counter-clockwise; edges are numbered from 1, consecutively along each closed component
    (cable 0's component first, running along the cable from end 0 and back along its arc).
    Each pairwise crossing of the diagram gives four crossings of the closure.

    Parameters
    ----------
    config : Configuration
        A configuration with a planar map.
    stacking : {"auto", "cable", "mirror"}, default "auto"
        How the closing arcs cross each other (see the module documentation); ``"auto"`` is
        ``"cable"`` for one cable and ``"mirror"`` for several (until knotgraph 0.1.0 the
        default was ``"cable"`` for any cable count).

    Returns
    -------
    list of (int, int, int, int)
        The PD code; empty when no cable has a crossing.

    Raises
    ------
    NoPlanarMapError
        If `config` has no planar map.

    Examples
    --------
    A kink of one cable closes to an unknot with four crossings:

    >>> from knotgraph import from_pass_sequences
    >>> kink = from_pass_sequences(
    ...     {"a": [("x", 0), ("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    ... )
    >>> len(closure_pd(kink))
    4
    """
    return closure_diagram(config, stacking=stacking).pd


def linking_matrix(config: Configuration, *, stacking: Stacking = "auto") -> list[list[int]]:
    """Return the linking numbers of the components of the overpass closure.

    Parameters
    ----------
    config : Configuration
        A configuration with a planar map.
    stacking : {"auto", "cable", "mirror"}, default "auto"
        How the closing arcs cross each other (see the module documentation); ``"auto"`` is
        ``"cable"`` for one cable and ``"mirror"`` for several (until knotgraph 0.1.0 the
        default was ``"cable"`` for any cable count).

    Returns
    -------
    list of list of int
        The symmetric ``n x n`` matrix (``n`` cables, in cable order) with zero diagonal.

    Examples
    --------
    One crossing, cable ``a`` on top. Lifting ``a``'s free end removes it, yet with cable order
    stacking the closure is a Hopf link; the mirror closure (the default for two cables) is
    split:

    >>> from knotgraph import from_pass_sequences
    >>> x = from_pass_sequences(
    ...     {"a": [("x", 0)], "b": [("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    ... )
    >>> linking_matrix(x, stacking="cable")
    [[0, 1], [1, 0]]
    >>> linking_matrix(x)
    [[0, 0], [0, 0]]

    The mirror closure's linking numbers are always zero (it is the double of the tangle, see
    :doc:`/model`): for several cables no linking number is preserved by the simplifying
    moves, and :func:`cable_closures` gives the preserved invariant that is informative.
    """
    diagram = closure_diagram(config, stacking=stacking)
    return _linking(diagram)


def cable_closures(config: Configuration) -> tuple[PDCode, ...]:
    """Return, per cable, the PD code of its overpass closure with every other cable deleted.

    Cable ``i``'s code is the knot ``K_i`` obtained by deleting the other cables and joining
    ``i``'s ends over everything (the ``"cable"`` closure of one cable). The tuple
    ``(K_0, ..., K_{n-1})`` is preserved by every simplifying move (lift, R1, R2) and every R3
    for any number of cables, and it is informative where the preserved ``"mirror"`` closure's
    linking matrix, always zero, is not: two cables, one tied in an overhand, give a trefoil
    and an unknot; see :doc:`/model` for the definitions and the proofs.

    Parameters
    ----------
    config : Configuration
        A configuration with a planar map.

    Returns
    -------
    tuple of PD codes
        One per cable, in cable order, edges numbered from 1 along the cable from end 0 and back
        along its arc; ``[]`` for a cable without self-crossings (an unknot).

    Raises
    ------
    NoPlanarMapError
        If `config` has no planar map.

    Examples
    --------
    An overhand in cable ``a``, lying over a straight cable ``b``:

    >>> from knotgraph import alexander_polynomial, from_pass_sequences
    >>> from knotgraph.catalog import get
    >>> knots = cable_closures(get("fishermans_knot").configuration())
    >>> [alexander_polynomial(k).coefficients for k in knots]
    [(1, -1, 1), (1, -1, 1)]
    """
    diagram = closure_diagram(config, stacking="cable")
    sets = DisjointSets()

    kept: dict[int, list[tuple[int, int, int, int]]] = {}
    for (under, over), crossing in zip(diagram.components, diagram.pd, strict=True):
        if under == over:
            kept.setdefault(under, []).append(crossing)
            continue
        a, b, c, d = crossing  # another cable's strand goes: join the edges it separated
        sets.union(a, c)
        sets.union(b, d)
    result: list[PDCode] = []
    for cable in range(diagram.n_components):
        crossings = kept.get(cable, [])
        # each merged class is a cyclic run of consecutive labels; its smallest label orders it
        smallest: dict[int, int] = {}
        for crossing in crossings:
            for e in crossing:
                root = sets.find(e)
                smallest[root] = min(smallest.get(root, e), e)
        rank = {root: i + 1 for i, root in enumerate(sorted(smallest, key=smallest.__getitem__))}
        result.append(
            [
                (rank[sets.find(a)], rank[sets.find(b)], rank[sets.find(c)], rank[sets.find(d)])
                for a, b, c, d in crossings
            ]
        )
    return tuple(result)


def _linking(diagram: ClosureDiagram) -> list[list[int]]:
    n = diagram.n_components
    twice = [[0] * n for _ in range(n)]
    for (a, b), sign in zip(diagram.components, diagram.signs, strict=True):
        if a != b:
            twice[a][b] += sign
            twice[b][a] += sign
    return [[v // 2 for v in row] for row in twice]


def _components_of(pd: Sequence[tuple[int, int, int, int]]) -> int:
    """The number of components of a PD code (those with crossings)."""
    sets = DisjointSets()
    for a, b, c, d in pd:
        sets.union(a, c)
        sets.union(b, d)
    return len({sets.find(x) for x in sets})
