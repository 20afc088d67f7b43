"""Converters to and from the knot-theory world, cutting closed knots open, and identification.

* :func:`to_spherogram` / :func:`from_spherogram`: a configuration's overpass closure as a
  spherogram ``Link``, and a ``Link`` cut open into a configuration (needs the ``knots`` extra).
* :func:`to_gauss` / :func:`from_gauss`: signed, knotoid-style Gauss codes of open cables
  (:class:`OpenGauss`), one sequence per cable.
* :func:`gauss_code`, :func:`dt_code`, :func:`pd_from_gauss`, :func:`pd_from_dt`: Gauss and
  Dowker-Thistlethwaite codes of closed knots and links (a configuration stands for its overpass
  closure).
* :func:`cut_open`: from a closed knot or link (PD code, spherogram ``Link``, signed Gauss code or
  KnotInfo / LinkInfo name) and one edge per component, the open configuration whose overpass
  closure with ``"cable"`` stacking is that knot or link.
* :func:`identify` / :func:`identify_components`: the KnotInfo names consistent with a closure's
  invariants (needs ``database_knotinfo``; uses ``knot_floer_homology`` where installed).

Why cutting open and closing gives the knot back
------------------------------------------------
Cutting component ``i`` on edge ``e`` leaves its two ends side by side on ``e``, with no
crossing between them. The ``"cable"`` closure lays cable ``i``'s closing arc in its own height
layer above the diagram (cable 0's highest), descending monotonically, so the arc is unknotted in
its layer. Starting from the highest layer, each arc shrinks within its layer (nothing else lies
there) to a small staple over the gap on ``e``; no strand passes under the staple, since the
gap holds no crossing, so it drops onto the table and closes ``e`` again. After all ``n`` arcs
the diagram is the original one. (The ``"mirror"`` closure would give the double instead.)

Conventions
-----------
Closed PD codes follow KnotInfo / spherogram: ``(i, j, k, l)``, ``i`` the incoming under-edge,
then counter-clockwise; orientation comes from the under strands (``i`` in, ``k`` out) and, for a
component that never passes under, from its labels increasing. Edges may be numbered from any
integer (spherogram numbers from 0, KnotInfo from 1). A crossing's sign is ``+1`` when the over
strand enters at position 3 (right-handed), ``-1`` when it enters at position 1. In Gauss codes
``+i`` is an over and ``-i`` an under pass at crossing ``i`` (numbered from 1), as in KnotInfo.

Examples
--------
The trefoil from KnotInfo, cut open, is one cable with three crossings; its closure is the
trefoil again:

>>> from knotgraph import alexander_polynomial, closure_pd
>>> from knotgraph.interop import cut_open
>>> arc = cut_open([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])
>>> arc.crossing_count, alexander_polynomial(closure_pd(arc)).coefficients
(3, (1, -1, 1))
"""

from __future__ import annotations

import ast
import functools
import importlib
import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from types import ModuleType
from typing import Any, TypeAlias

from pydantic import BaseModel, ConfigDict

from knotgraph._builders import from_pass_sequences
from knotgraph._closure import PDCode, Stacking, closure_diagram
from knotgraph._disjoint import DisjointSets
from knotgraph._invariants import (
    _check_pd,
    _over_directions,
    _pd_crossings,
    alexander_polynomial,
    jones_polynomial,
)
from knotgraph._model import Configuration, HalfEdge
from knotgraph._pd import OpenPD, from_pd
from knotgraph.exceptions import InvalidCodeError, MissingDependencyError, SizeLimitError

__all__ = [
    "ClosedGauss",
    "KnotLike",
    "OpenGauss",
    "cut_open",
    "dt_code",
    "from_gauss",
    "from_spherogram",
    "gauss_code",
    "identify",
    "identify_components",
    "pd_from_dt",
    "pd_from_gauss",
    "sublink_pd",
    "to_gauss",
    "to_spherogram",
]

_EXTRA = "knots"


def _require(module: str, feature: str, package: str | None = None) -> ModuleType:
    """Import an optional dependency, or raise :class:`MissingDependencyError` with a hint."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise MissingDependencyError(feature, _EXTRA, package or module) from err


# --------------------------------------------------------------------------------------------
# Closed diagrams: orientation, components, planarity


@dataclass(frozen=True)
class ClosedGauss:
    """A signed Gauss code of a closed knot or link.

    Attributes
    ----------
    components : tuple of tuple of int
        Per component, the crossings met walking along it: ``+i`` over, ``-i`` under at
        crossing ``i`` (numbered from 1).
    signs : tuple of int
        Per crossing ``1 .. n``, its sign (``+1`` right-handed, ``-1`` left-handed).
    """

    components: tuple[tuple[int, ...], ...]
    signs: tuple[int, ...]


KnotLike: TypeAlias = "Sequence[Sequence[int]] | str | ClosedGauss | Any"
"""A closed knot or link: a PD code, a KnotInfo / LinkInfo name, a :class:`ClosedGauss`, or a
spherogram ``Link``."""


@dataclass(frozen=True)
class _Oriented:
    pd: list[tuple[int, int, int, int]]
    head: dict[int, tuple[int, int]]  # edge -> (crossing, position) where it enters
    tail: dict[int, tuple[int, int]]  # edge -> (crossing, position) where it leaves
    components: list[list[int]]  # edges in walking order, each from its smallest label


def _orient(pd: Sequence[Sequence[int]]) -> _Oriented:
    crossings = _check_pd(pd)
    where: dict[int, list[tuple[int, int]]] = {}
    for x, labels in enumerate(crossings):
        for p, e in enumerate(labels):
            where.setdefault(e, []).append((x, p))
    forward = _over_directions(crossings)

    def incoming(x: int, p: int) -> bool:
        return p == 0 or (p == 1 and forward[x]) or (p == 3 and not forward[x])

    head: dict[int, tuple[int, int]] = {}
    tail: dict[int, tuple[int, int]] = {}
    for e, places in where.items():
        ins = [place for place in places if incoming(*place)]
        if len(ins) != 1:
            raise InvalidCodeError(
                f"edge {e} {'enters' if ins else 'leaves'} both crossings it joins "
                f"({places[0][0]} and {places[1][0]}): under strands (positions 0 -> 2) must "
                "run consistently along each component",
                rule="pd-orientation",
            )
        head[e] = ins[0]
        tail[e] = next(place for place in places if place != ins[0])
    seen: set[int] = set()
    components: list[list[int]] = []
    for start in sorted(where):
        if start in seen:
            continue
        walk: list[int] = []
        e = start
        while e not in seen:
            seen.add(e)
            walk.append(e)
            x, p = head[e]
            e = crossings[x][(p + 2) % 4]
        components.append(walk)
    return _Oriented(crossings, head, tail, components)


def _relabel(pd: Sequence[Sequence[int]]) -> PDCode:
    """The same diagram with edges numbered 1, 2, ... consecutively along each component."""
    oriented = _orient(pd)
    new: dict[int, int] = {}
    for comp in oriented.components:
        for e in comp:
            new[e] = len(new) + 1
    return [(new[a], new[b], new[c], new[d]) for a, b, c, d in oriented.pd]


def _check_planar(pd: Sequence[tuple[int, int, int, int]]) -> None:
    """Raise unless the 4-valent graph of `pd` embeds in the plane with its rotations."""
    n = len(pd)
    if n == 0:
        return
    other: dict[tuple[int, int], tuple[int, int]] = {}
    first: dict[int, tuple[int, int]] = {}
    for x, labels in enumerate(pd):
        for p, e in enumerate(labels):
            if e in first:
                other[first[e]], other[(x, p)] = (x, p), first[e]
            else:
                first[e] = (x, p)
    faces = 0
    seen: set[tuple[int, int]] = set()
    for dart in other:
        if dart in seen:
            continue
        faces += 1
        d = dart
        while d not in seen:
            seen.add(d)
            y, q = other[d]
            d = (y, (q + 1) % 4)
    sets = DisjointSets(range(n))
    for (x, _), (y, _) in other.items():
        sets.union(x, y)
    pieces = len({sets.find(i) for i in range(n)})
    if n - 2 * n + faces != 2 * pieces:
        raise InvalidCodeError(
            f"the code is not planar: its {n} crossings and {2 * n} edges bound {faces} faces, "
            f"where a plane diagram of {pieces} connected piece(s) has {n + 2 * pieces} (a "
            "virtual knot, or a wrong sign or rotation)",
            rule="not-planar",
        )


# --------------------------------------------------------------------------------------------
# Closed knots from their sources


@functools.cache
def _knot_rows() -> dict[str, dict[str, str]]:
    knotinfo = _require("database_knotinfo", "KnotInfo look-up", "database-knotinfo")
    rows = knotinfo.link_list()[1:]
    return {row["name"]: row for row in rows}


@functools.cache
def _link_rows() -> dict[str, dict[str, str]]:
    knotinfo = _require("database_knotinfo", "LinkInfo look-up", "database-knotinfo")
    rows = knotinfo.link_list(proper_links=True)[1:]
    return {row["name"]: row for row in rows}


def _table_pd(name: str) -> tuple[list[tuple[int, int, int, int]], int]:
    if name == "0_1":
        return [], 1
    knots = _knot_rows()
    if name in knots:
        return _pd_crossings(ast.literal_eval(knots[name]["pd_notation"])), 0
    links = _link_rows()
    if name in links:
        text = links[name]["pd_notation_vector"].replace("{", "[").replace("}", "]")
        return _pd_crossings(ast.literal_eval(text)), 0
    raise InvalidCodeError(
        f"no knot or link named {name!r} in KnotInfo / LinkInfo (names look like '3_1', "
        "'10_132', 'L2a1{0}')",
        rule="table-name",
    )


def _closed(knot: Any, stacking: Stacking = "auto") -> tuple[list[tuple[int, int, int, int]], int]:
    """A closed PD code and the number of unknotted components without crossings."""
    if isinstance(knot, str):
        return _table_pd(knot)
    if isinstance(knot, ClosedGauss):
        return pd_from_gauss(knot), 0
    if isinstance(knot, Configuration):
        diagram = closure_diagram(knot, stacking=stacking)
        visible = {c for pair in diagram.components for c in pair}
        return _pd_crossings(diagram.pd), diagram.n_components - len(visible)
    if hasattr(knot, "PD_code"):  # a spherogram Link
        pd = _pd_crossings([tuple(c) for c in knot.PD_code()])
        return pd, int(getattr(knot, "unlinked_unknot_components", 0))
    return _pd_crossings(knot), 0


# --------------------------------------------------------------------------------------------
# Cutting open


def cut_open(
    knot: KnotLike,
    cut: Sequence[int] | None = None,
    *,
    names: Sequence[str] | None = None,
) -> Configuration:
    """Return the open configuration whose overpass closure is the closed knot or link `knot`.

    Each component is cut on one of its edges; the cable starts just after the cut (end 0) and
    walks along the component's orientation to just before it (end 1). Its ``"cable"`` closure
    (see :func:`knotgraph.closure_pd`) is the original knot or link, component ``i`` becoming
    cable ``i`` (see the module documentation for why).

    Parameters
    ----------
    knot : PD code, str, ClosedGauss or spherogram Link
        The closed diagram; a string is a KnotInfo (``"3_1"``) or LinkInfo (``"L2a1{0}"``) name,
        looked up with ``database_knotinfo``.
    cut : sequence of int, optional
        One edge label of the code per component, in the order the cables should get. By default
        each component's smallest label, components ordered by it.
    names : sequence of str, optional
        The cable names (default ``"0"``, ``"1"``, ...). Unknotted components without crossings
        (spherogram's ``unlinked_unknot_components``) become cables without passes, last.

    Returns
    -------
    Configuration
        With its planar map; crossings named ``"x0"``, ``"x1"``, ... as in the code.

    Raises
    ------
    InvalidCodeError
        If the code is not a consistent planar diagram (``rule`` names the check), a cut edge is
        unknown or two cut edges lie on one component (``"cut-edges"``), or the name is not in
        the tables (``"table-name"``).
    MissingDependencyError
        For a table name without ``database_knotinfo`` installed.

    Examples
    --------
    The Hopf link, each component cut on its smallest edge:

    >>> from knotgraph import linking_matrix
    >>> hopf = cut_open([(1, 3, 2, 4), (3, 1, 4, 2)], names=["a", "b"])
    >>> [len(c.passes) for c in hopf.cables], linking_matrix(hopf, stacking="cable")
    ([2, 2], [[0, 1], [1, 0]])

    The ``"cable"`` closure is the one that gives a link back; for several cables it is not
    the default closure (``"mirror"``, the one every simplifying move preserves), and it is
    not preserved by lifts: two ropes that were a Hopf link, once cut, come apart.
    """
    pd, unknots = _closed(knot)
    oriented = _orient(pd)
    _check_planar(oriented.pd)
    component_of = {e: i for i, comp in enumerate(oriented.components) for e in comp}
    if cut is None:
        cuts = [comp[0] for comp in oriented.components]
    else:
        cuts = list(cut)
        unknown = [e for e in cuts if e not in component_of]
        hit = [component_of[e] for e in cuts if e in component_of]
        if unknown or sorted(hit) != list(range(len(oriented.components))):
            raise InvalidCodeError(
                f"cut must give one edge of each of the {len(oriented.components)} components; "
                f"got {list(cuts)}"
                + (f" (no edge {unknown[0]})" if unknown else "")
                + f"; the components' edges are {oriented.components}",
                rule="cut-edges",
            )
    label: dict[tuple[int, int], int] = {}
    ranges: list[tuple[int, int]] = []
    offset = 1  # open PD edges are numbered from 1
    for edge in cuts:
        comp = oriented.components[component_of[edge]]
        start = comp.index(edge)
        walk = comp[start:] + comp[:start]
        m = len(walk)
        for k, e in enumerate(walk):
            label[oriented.head[e]] = offset + k
            label[oriented.tail[e]] = offset + (m if k == 0 else k)
        ranges.append((offset, offset + m))
        offset += m + 1
    for _ in range(unknots):
        ranges.append((offset, offset))
        offset += 1
    if not ranges:
        raise InvalidCodeError(
            "an empty code has no components; give the unknot as '0_1'", rule="pd-empty"
        )
    if names is not None and len(names) != len(ranges):
        raise InvalidCodeError(f"{len(names)} names for {len(ranges)} components", rule="cut-names")
    crossings = tuple(tuple(label[(x, p)] for p in range(4)) for x in range(len(oriented.pd)))
    return from_pd(
        OpenPD(
            cables=tuple(ranges),
            crossings=crossings,
            cable_names=tuple(names) if names is not None else None,
        )
    )


# --------------------------------------------------------------------------------------------
# spherogram


def to_spherogram(config: Configuration, *, stacking: Stacking = "auto") -> Any:
    """Return the overpass closure of `config` as a spherogram ``Link``.

    Cables without crossings become spherogram's ``unlinked_unknot_components``.

    Parameters
    ----------
    config : Configuration
        A configuration with a planar map.
    stacking : {"auto", "cable", "mirror"}, default "auto"
        How the closing arcs cross (see :func:`knotgraph.closure_pd`): ``"auto"`` is
        ``"cable"`` for one cable and ``"mirror"`` for several; pass ``"cable"`` for the link
        that :func:`cut_open` cut open.

    Returns
    -------
    spherogram.Link

    Raises
    ------
    MissingDependencyError
        If spherogram is not installed.

    Examples
    --------
    >>> from knotgraph.catalog import get
    >>> link = to_spherogram(get("overhand").configuration())
    >>> link.simplify("global")
    True
    >>> len(link.crossings)
    3
    """
    spherogram = _require("spherogram", "to_spherogram")
    pd, unknots = _closed(config, stacking)
    link = spherogram.Link(pd) if pd else spherogram.Link([])
    link.unlinked_unknot_components += unknots
    return link


def from_spherogram(
    link: Any, cut: Sequence[int] | None = None, *, names: Sequence[str] | None = None
) -> Configuration:
    """Cut a spherogram ``Link`` open: :func:`cut_open` of its ``PD_code()``.

    `cut` gives edge labels of ``link.PD_code()`` (one per component).

    Examples
    --------
    >>> import spherogram
    >>> from knotgraph import alexander_polynomial, closure_pd
    >>> arc = from_spherogram(spherogram.Link("4_1"))
    >>> alexander_polynomial(closure_pd(arc)).coefficients
    (1, -3, 1)
    """
    return cut_open(link, cut, names=names)


# --------------------------------------------------------------------------------------------
# Gauss codes of open cables


class OpenGauss(BaseModel):
    """A signed, knotoid-style Gauss code of open cables.

    Parameters
    ----------
    cables : tuple of tuple of int
        Per cable, from end 0 to end 1, its passes: ``+i`` over, ``-i`` under at crossing ``i``
        (crossings numbered from 1 in order of first appearance).
    signs : tuple of int or None, default None
        Per crossing ``1 .. n`` its sign (``+1`` right-handed, ``-1`` left-handed), which fixes
        the planar map; ``None`` for a configuration without one.
    cable_names : tuple of str or None, default None
        The cable names, or ``None`` for ``"0"``, ``"1"``, ...

    Examples
    --------
    >>> code = OpenGauss(cables=((1, -2, 3, -1, 2, -3),), signs=(1, 1, 1))
    >>> str(code)
    'O1+ U2+ O3+ U1+ O2+ U3+'
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    cables: tuple[tuple[int, ...], ...]
    signs: tuple[int, ...] | None = None
    cable_names: tuple[str, ...] | None = None

    def __str__(self) -> str:
        def token(v: int) -> str:
            sign = "" if self.signs is None else ("+" if self.signs[abs(v) - 1] > 0 else "-")
            return f"{'O' if v > 0 else 'U'}{abs(v)}{sign}"

        return " | ".join(" ".join(token(v) for v in cable) for cable in self.cables)


_ROTATION = {
    -1: ((1, 0), (0, 0), (1, 1), (0, 1)),  # over enters at position 1: left-handed
    1: ((1, 0), (0, 1), (1, 1), (0, 0)),  # over enters at position 3: right-handed
}


def to_gauss(config: Configuration, *, names: bool = False) -> OpenGauss:
    """Return the signed Gauss code of a configuration's cables.

    Parameters
    ----------
    config : Configuration
        Every crossing of two passes (a stack has no signed Gauss code).
    names : bool, default False
        Record the cable names.

    Raises
    ------
    InvalidCodeError
        If a crossing is stacked (``rule="gauss-stacked-crossing"``).

    Examples
    --------
    >>> from knotgraph.catalog import get
    >>> str(to_gauss(get("overhand").configuration()))
    'O1- U2- O3- U1- O2- U3-'
    """
    number = {name: i + 1 for i, name in enumerate(config.crossing_names)}
    signs: list[int] = []
    for name in config.crossing_names:
        k = len(config.stack(name))
        if k != 2:
            raise InvalidCodeError(
                f"crossing {name!r} stacks {k} passes; a signed Gauss code has crossings of "
                "two (resolve the stack into pairwise crossings first)",
                rule="gauss-stacked-crossing",
            )
        if config.planar_map is not None:
            rotation = config.planar_map[name]
            start = rotation.index(HalfEdge(1, 0))
            over_in = (rotation.index(HalfEdge(0, 0)) - start) % 4
            signs.append(-1 if over_in == 1 else 1)
    cables = tuple(
        tuple(number[p.crossing] * (1 if p.depth == 0 else -1) for p in cable.passes)
        for cable in config.cables
    )
    return OpenGauss(
        cables=cables,
        signs=tuple(signs) if config.planar_map is not None else None,
        cable_names=config.cable_names if names else None,
    )


def from_gauss(code: OpenGauss) -> Configuration:
    """Build a configuration from a signed Gauss code of open cables.

    Crossing ``i`` is named ``"x{i}"``; with signs the planar map is set, without it is not.

    Raises
    ------
    InvalidCodeError
        If a crossing number is not met exactly once over and once under (``"gauss-passes"``),
        the signs do not give one ``+1`` / ``-1`` per crossing (``"gauss-signs"``), or the names
        do not match the cables (``"gauss-names"``).
    NotPlanarError
        If the signs give a non-planar diagram.

    Examples
    --------
    >>> arc = from_gauss(OpenGauss(cables=((1, -2, 3, -1, 2, -3),), signs=(1, 1, 1)))
    >>> arc.crossing_names
    ('x1', 'x2', 'x3')
    """
    seen: dict[int, list[int]] = {}
    for cable in code.cables:
        for v in cable:
            if type(v) is not int or v == 0:
                raise InvalidCodeError(f"pass {v!r} is not a non-zero int", rule="gauss-passes")
            seen.setdefault(abs(v), []).append(v)
    n = len(seen)
    for i, vs in sorted(seen.items()):
        if sorted(vs) != [-i, i]:
            raise InvalidCodeError(
                f"crossing {i} is met as {vs}; each crossing must be met once over (+{i}) and "
                f"once under (-{i})",
                rule="gauss-passes",
            )
    if sorted(seen) != list(range(1, n + 1)):
        raise InvalidCodeError(
            f"crossings must be numbered 1..{n}, got {sorted(seen)}", rule="gauss-passes"
        )
    if code.signs is not None and (
        len(code.signs) != n or any(s not in (-1, 1) for s in code.signs)
    ):
        raise InvalidCodeError(
            f"signs must give +1 or -1 for each of the {n} crossings, got {list(code.signs)}",
            rule="gauss-signs",
        )
    names = code.cable_names
    if names is not None and len(names) != len(code.cables):
        raise InvalidCodeError(
            f"{len(names)} names for {len(code.cables)} cables", rule="gauss-names"
        )
    cables = {
        (names[c] if names is not None else str(c)): [
            (f"x{abs(v)}", 0 if v > 0 else 1) for v in cable
        ]
        for c, cable in enumerate(code.cables)
    }
    planar_map = (
        None
        if code.signs is None
        else {f"x{i + 1}": list(_ROTATION[s]) for i, s in enumerate(code.signs)}
    )
    return from_pass_sequences(cables, planar_map=planar_map)


# --------------------------------------------------------------------------------------------
# Gauss and DT codes of closed knots


def _crossing_signs(pd: Sequence[tuple[int, int, int, int]]) -> list[int]:
    return [-1 if forward else 1 for forward in _over_directions(pd)]


def gauss_code(knot: KnotLike | Configuration, *, stacking: Stacking = "auto") -> ClosedGauss:
    """Return the signed Gauss code of a closed knot or link (a configuration: its closure,
    with `stacking` as in :func:`knotgraph.closure_pd`).

    Crossings are numbered as in the PD code (from 1); each component is walked from its
    smallest edge label.

    Examples
    --------
    >>> gauss_code([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # KnotInfo's 3_1
    ClosedGauss(components=((-1, 3, -2, 1, -3, 2),), signs=(1, 1, 1))
    """
    pd, _ = _closed(knot, stacking)
    oriented = _orient(pd)
    components = tuple(
        tuple((x + 1) * (1 if p % 2 else -1) for x, p in (oriented.head[e] for e in comp))
        for comp in oriented.components
    )
    return ClosedGauss(components, tuple(_crossing_signs(oriented.pd)))


def pd_from_gauss(code: ClosedGauss) -> PDCode:
    """Return the PD code (edges numbered from 1 along each component) of a signed Gauss code.

    Raises
    ------
    InvalidCodeError
        If a crossing is not met once over and once under (``"gauss-passes"``), the signs do
        not match (``"gauss-signs"``), or the code is not planar (``"not-planar"``).

    Examples
    --------
    >>> pd_from_gauss(ClosedGauss(((-1, 3, -2, 1, -3, 2),), (1, 1, 1)))
    [(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)]
    """
    flat = [v for comp in code.components for v in comp]
    n = len(flat) // 2
    for i in range(1, n + 1):
        if sorted(v for v in flat if abs(v) == i) != [-i, i]:
            raise InvalidCodeError(
                f"crossing {i} must be met once over (+{i}) and once under (-{i})",
                rule="gauss-passes",
            )
    if len(flat) != 2 * n or len(code.signs) != n or any(s not in (-1, 1) for s in code.signs):
        raise InvalidCodeError(
            f"{len(code.signs)} signs for {len(flat)} passes; give +1 or -1 for each crossing "
            "1..n, each met twice",
            rule="gauss-signs",
        )
    under: dict[int, tuple[int, int]] = {}
    over: dict[int, tuple[int, int]] = {}
    base = 1
    for comp in code.components:
        m = len(comp)
        for t, v in enumerate(comp):
            (over if v > 0 else under)[abs(v)] = (base + t, base + (t + 1) % m)
        base += m
    pd: PDCode = []
    for i in range(1, n + 1):
        (u_in, u_out), (o_in, o_out) = under[i], over[i]
        if code.signs[i - 1] > 0:
            pd.append((u_in, o_out, u_out, o_in))
        else:
            pd.append((u_in, o_in, u_out, o_out))
    _check_planar(pd)
    return pd


def dt_code(knot: KnotLike | Configuration, *, stacking: Stacking = "auto") -> tuple[int, ...]:
    """Return the Dowker-Thistlethwaite code of a closed knot (a configuration: its closure).

    Visits are numbered ``1 .. 2n`` walking from the smallest edge label; for each odd visit, in
    order, the even visit of the same crossing, negative where the even visit passes over
    (spherogram's convention). A DT code forgets chirality: it gives the knot up to mirror image.

    Raises
    ------
    InvalidCodeError
        If the diagram has several components (``"dt-one-component"``).

    Examples
    --------
    >>> dt_code([(1, 5, 2, 4), (3, 1, 4, 6), (5, 3, 6, 2)])  # spherogram: [(-4, -6, -2)]
    (-4, -6, -2)
    """
    code = gauss_code(knot, stacking=stacking)
    if len(code.components) > 1:
        raise InvalidCodeError(
            f"a DT code describes a knot; this diagram has {len(code.components)} components",
            rule="dt-one-component",
        )
    walk = code.components[0] if code.components else ()
    visits: dict[int, list[tuple[int, bool]]] = {}
    for t, v in enumerate(walk, start=1):
        visits.setdefault(abs(v), []).append((t, v > 0))
    pairs: dict[int, int] = {}
    for (s, _), (t, t_over) in ((sorted(vs)[0], sorted(vs)[1]) for vs in visits.values()):
        odd, even = (s, t) if s % 2 else (t, s)
        even_over = t_over if even == t else not t_over
        pairs[odd] = -even if even_over else even
    return tuple(pairs[odd] for odd in sorted(pairs))


def pd_from_dt(dt: Sequence[int]) -> PDCode:
    """Return a PD code of the knot with DT code `dt` (needs spherogram to realise it).

    Examples
    --------
    >>> from knotgraph import alexander_polynomial
    >>> alexander_polynomial(pd_from_dt((4, 6, 2))).coefficients
    (1, -1, 1)
    """
    spherogram = _require("spherogram", "pd_from_dt")
    text = "DT: [(" + ",".join(str(int(v)) for v in dt) + ",)]"
    try:
        link = spherogram.Link(text)
    except Exception as err:  # spherogram raises assorted errors for unrealisable codes
        raise InvalidCodeError(f"DT code {list(dt)} describes no knot: {err}", rule="dt") from err
    return [(int(a) + 1, int(b) + 1, int(c) + 1, int(d) + 1) for a, b, c, d in link.PD_code()]


# --------------------------------------------------------------------------------------------
# Sublinks and identification


def sublink_pd(pd: Sequence[Sequence[int]], keep: Sequence[int]) -> PDCode:
    """Return the PD code of the components `keep` (indices of the components, each walked from
    its smallest label and ordered by it), deleting the others.

    Examples
    --------
    >>> sublink_pd([(1, 3, 2, 4), (3, 1, 4, 2)], [0])  # one component of the Hopf link
    []
    """
    oriented = _orient(pd)
    component_of = {e: i for i, comp in enumerate(oriented.components) for e in comp}
    kept = set(keep)
    sets = DisjointSets()
    out = []
    for a, b, c, d in oriented.pd:
        under_in, over_in = component_of[a] in kept, component_of[b] in kept
        if under_in and over_in:
            out.append((a, b, c, d))
        elif under_in:
            sets.union(a, c)
        elif over_in:
            sets.union(b, d)
    find = sets.find
    return _relabel([(find(a), find(b), find(c), find(d)) for a, b, c, d in out])


_TERM = re.compile(r"([+-]?)(\d*)(?:\*?(t)(?:\^\(?(-?\d+(?:/\d+)?)\)?)?|/(t)(?:\^\(?(\d+)\)?)?)?")


def _laurent(text: str) -> dict[Fraction, int]:
    """Parse a KnotInfo polynomial in ``t`` (``"47 + t^(-8) - 4/t^7 - 37*t"``)."""
    out: dict[Fraction, int] = {}
    for match in _TERM.finditer(text.replace(" ", "")):
        if not match.group(0):
            continue
        sign, digits, t_up, power, t_down, down = match.groups()
        coefficient = (-1 if sign == "-" else 1) * (int(digits) if digits else 1)
        if t_up:
            exponent = Fraction(power) if power else Fraction(1)
        elif t_down:
            exponent = -Fraction(int(down) if down else 1)
        else:
            exponent = Fraction(0)
        out[exponent] = out.get(exponent, 0) + coefficient
    return {e: c for e, c in out.items() if c}


def _alexander_of_row(row: dict[str, str]) -> tuple[int, ...]:
    poly = _laurent(row["alexander_polynomial"])
    low, high = int(min(poly)), int(max(poly))
    return _normalised([poly.get(Fraction(e), 0) for e in range(low, high + 1)])


def _normalised(coefficients: Sequence[int]) -> tuple[int, ...]:
    c = list(coefficients)
    while c and c[0] == 0:
        c.pop(0)
    while c and c[-1] == 0:
        c.pop()
    if c and c[0] < 0:
        c = [-v for v in c]
    return tuple(c)


def _determinant(alexander: Sequence[int]) -> int:
    return abs(sum(c * (1 if i % 2 == 0 else -1) for i, c in enumerate(alexander)))


@functools.cache
def _knot_index() -> dict[tuple[int, ...], list[str]]:
    index: dict[tuple[int, ...], list[str]] = {}
    for name, row in _knot_rows().items():
        alexander = (1,) if name == "0_1" else _alexander_of_row(row)
        index.setdefault(alexander, []).append(name)
    return index


def _split_top(text: str, separators: str) -> list[str]:
    """Split `text` before (for +/-) or at (for *) separators outside parentheses."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += (ch == "(") - (ch == ")")
        if depth == 0 and ch in separators and i > start and text[i - 1] not in "^*(":
            parts.append(text[start:i])
            start = i if ch in "+-" else i + 1
    parts.append(text[start:])
    return parts


def _monomials(text: str) -> dict[tuple[int, int], int]:
    """Parse a polynomial in ``a`` and ``m`` (KnotInfo's HFK notation) as {(a, m): coeff}."""
    total: dict[tuple[int, int], int] = {}
    for term in _split_top(text, "+-"):
        term = term.lstrip("+")
        if not term:
            continue
        sign = -1 if term.startswith("-") else 1
        product: dict[tuple[int, int], int] = {(0, 0): sign}
        for factor in _split_top(term.lstrip("-"), "*"):
            match = re.fullmatch(r"([ma])(?:\^\(?(-?\d+)\)?)?", factor)
            if match:
                power = int(match.group(2)) if match.group(2) else 1
                value = {(power, 0) if match.group(1) == "a" else (0, power): 1}
            elif factor.startswith("("):
                value = _monomials(factor[1:-1])
            else:
                value = {(0, 0): int(factor)}
            product = {
                (a1 + a2, m1 + m2): c1 * c2
                for (a1, m1), c1 in product.items()
                for (a2, m2), c2 in value.items()
            }
        for key, c in product.items():
            total[key] = total.get(key, 0) + c
    return {key: c for key, c in total.items() if c}


def _hfk_of_row(row: dict[str, str]) -> dict[tuple[int, int], int]:
    """KnotInfo's ``hfk_polynomial`` as {(Alexander grading a, Maslov grading m): rank}."""
    return _monomials(row["hfk_polynomial"].replace(" ", ""))


def _jones_of_row(row: dict[str, str]) -> dict[Fraction, int]:
    return _laurent(row["jones_polynomial"]) if row["name"] != "0_1" else {Fraction(0): 1}


def identify(
    knot: KnotLike | Configuration,
    *,
    jones_max_crossings: int = 100,
) -> list[str]:
    """Return the KnotInfo / LinkInfo names consistent with a closed knot's or link's invariants.

    A configuration stands for its ``"cable"`` overpass closure: each cable's ends joined over
    everything, the arcs stacked in cable order -- the closure that :func:`cut_open` inverts.
    One of a single cable is first reduced (:func:`knotgraph.reduce`), which keeps that
    closure. For several cables the ``"cable"`` closure is *not* kept by lifts (see
    :doc:`/model`), so the configuration is named as given, without reduction.

    **Knots** (one component): the candidates are the KnotInfo knots (prime, up to 13
    crossings, up to mirror image) with the same Alexander polynomial (hence determinant); where
    several remain, those with the same knot Floer homology (if ``knot_floer_homology`` is
    installed), then the same Jones polynomial up to mirror image.

    **Links** (several components): the candidates are the LinkInfo links (prime, non-split, up
    to 11 crossings; each orientation class its own name, ``L4a1{0}`` and ``L4a1{1}``) with the
    same number of components, determinant and Alexander polynomial (from LinkInfo's Conway
    polynomial), then whose linking matrix and Jones polynomial match ours together, up to a
    renumbering of the components and up to mirror image (mirroring negates the linking numbers
    and sends ``t`` to ``1/t``; LinkInfo lists a link and its mirror under one name). The Jones
    polynomial is oriented: it tells apart orientation classes whose linking numbers do not.
    A closure with a split unknotted component (a cable without crossings) is not in LinkInfo:
    ``[]``.

    Parameters
    ----------
    knot : Configuration, PD code, ClosedGauss, str or spherogram Link
        A closed diagram, or a configuration.
    jones_max_crossings : int, default 100
        The largest diagram whose Jones polynomial is used, after spherogram's simplification
        where spherogram is installed. A diagram past :func:`knotgraph.jones_polynomial`'s
        width limit is left out too (the answer then stays a list of every candidate the other
        invariants leave).

    Returns
    -------
    list of str
        Every consistent name, in table order; several when the invariants cannot tell the
        candidates apart (never a guess), ``[]`` when nothing in the tables matches (they list
        prime knots and links only, so a composite knot usually gives ``[]``, and a knot past
        13 or a link past 11 crossings always does).

    Raises
    ------
    MissingDependencyError
        Without ``database_knotinfo``.

    Examples
    --------
    >>> from knotgraph.catalog import get
    >>> identify(get("overhand").configuration()), identify(get("figure_eight").configuration())
    (['3_1'], ['4_1'])
    >>> identify(cut_open("L4a1{1}"))
    ['L4a1{1}']
    """
    if isinstance(knot, Configuration):
        if len(knot.cables) == 1:
            from knotgraph._reduce import reduce

            knot = reduce(knot)
        diagram = closure_diagram(knot, stacking="cable")
        pd = _pd_crossings(diagram.pd)
        visible = {c for pair in diagram.components for c in pair}
        count, unknots = diagram.n_components, diagram.n_components - len(visible)
    else:
        pd, unknots = _closed(knot)
        count = len(_orient(pd).components) + unknots
    if count == 1:
        return _identify_pd(pd, jones_max_crossings)
    if unknots:
        return []
    return _identify_link_pd(pd, jones_max_crossings)


def _conway_to_alexander(text: str) -> tuple[int, ...]:
    """Alexander coefficients (normalised) from a LinkInfo Conway polynomial in ``z``."""
    conway = _laurent(text.replace("z", "t"))
    powers: dict[int, int] = {}  # exponent of s = t^(1/2) in  sum c (s - 1/s)^k
    for k, c in conway.items():
        degree = int(k)
        for j in range(degree + 1):
            e = degree - 2 * j
            powers[e] = powers.get(e, 0) + c * math.comb(degree, j) * (-1) ** j
    if not any(powers.values()):
        return ()
    low, high = min(powers), max(powers)
    return _normalised([powers.get(e, 0) for e in range(low, high + 1, 2)])


def _linking_of(pd: PDCode) -> tuple[int, list[list[int]]]:
    """The number of components and the linking matrix of a closed PD code."""
    oriented = _orient(pd)
    component_of = {e: i for i, comp in enumerate(oriented.components) for e in comp}
    n = len(oriented.components)
    twice = [[0] * n for _ in range(n)]
    for (a, b, _, _), sign in zip(oriented.pd, _crossing_signs(oriented.pd), strict=True):
        i, j = component_of[a], component_of[b]
        if i != j:
            twice[i][j] += sign
            twice[j][i] += sign
    return n, [[v // 2 for v in row] for row in twice]


@functools.cache
def _link_index() -> dict[tuple[int, int], list[str]]:
    index: dict[tuple[int, int], list[str]] = {}
    for name, row in _link_rows().items():
        index.setdefault((int(row["components"]), int(row["determinant"])), []).append(name)
    return index


def _table_linking(row: dict[str, str]) -> list[list[int]]:
    matrix: list[list[int]] = ast.literal_eval(
        row["linking_matrix"].replace("{", "[").replace("}", "]")
    )
    return matrix


def _same_up_to_renumbering(ours: list[list[int]], table: list[list[int]], sign: int) -> bool:
    n = len(ours)
    return any(
        all(ours[order[i]][order[j]] == sign * table[i][j] for i in range(n) for j in range(n))
        for order in itertools.permutations(range(n))
    )


def _identify_link_pd(pd: PDCode, jones_max_crossings: int) -> list[str]:
    pd = _relabel(pd)
    n, linking = _linking_of(pd)
    alexander = _normalised(alexander_polynomial(pd).coefficients)
    rows = _link_rows()
    candidates = [
        name
        for name in _link_index().get((n, _determinant(alexander)), [])
        if _conway_to_alexander(rows[name]["conway_polynomial"]) == alexander
    ]
    jones: dict[Fraction, int] | None = None
    if candidates:
        small = _simplified(pd) if len(pd) > jones_max_crossings else pd
        if len(small) <= jones_max_crossings:
            jones = _jones(small)
    result = []
    for name in candidates:
        row = rows[name]
        table_jones = {
            e / 2: c for e, c in _laurent(row["jones_polynomial"].replace("x", "t")).items()
        }
        for sign in (1, -1):  # as it is, or mirrored
            if jones is not None and {sign * e: c for e, c in jones.items()} != table_jones:
                continue
            if _same_up_to_renumbering(linking, _table_linking(row), sign):
                result.append(name)
                break
    return result


def _identify_pd(pd: PDCode, jones_max_crossings: int) -> list[str]:
    pd = _relabel(pd)
    alexander = _normalised(alexander_polynomial(pd).coefficients)
    rows = _knot_rows()
    candidates = list(_knot_index().get(alexander, []))
    if len(candidates) > 1 and pd:
        try:
            hfk = importlib.import_module("knot_floer_homology")
        except ImportError:
            hfk = None
        if hfk is not None:
            ranks = {(int(a), int(m)): int(r) for (a, m), r in hfk.pd_to_hfk(pd)["ranks"].items()}
            mirror = {(-a, -m): r for (a, m), r in ranks.items()}
            candidates = [
                name
                for name in candidates
                if name != "0_1" and _hfk_of_row(rows[name]) in (ranks, mirror)
            ]
    elif len(candidates) > 1:  # no crossings: the unknot
        candidates = ["0_1"]
    if len(candidates) > 1 and len(pd) > jones_max_crossings:
        pd = _simplified(pd)
    jones = _jones(pd) if len(candidates) > 1 and len(pd) <= jones_max_crossings else None
    if jones is not None:
        mirrored = {-e: c for e, c in jones.items()}
        candidates = [name for name in candidates if _jones_of_row(rows[name]) in (jones, mirrored)]
    return candidates


def _jones(pd: PDCode) -> dict[Fraction, int] | None:
    """The Jones polynomial of `pd` by exponent, or None past its documented width limit."""
    if not pd:
        return {Fraction(0): 1}
    try:
        return jones_polynomial(pd).to_dict()
    except SizeLimitError:
        return None


def _simplified(pd: PDCode) -> PDCode:
    """`pd` simplified by spherogram (R1, R2, R3 and global moves) where it is installed."""
    try:
        spherogram = importlib.import_module("spherogram")
    except ImportError:
        return pd
    link = spherogram.Link(pd)
    link.simplify("global")
    return _relabel([tuple(int(v) for v in c) for c in link.PD_code()]) if link.crossings else []


def identify_components(
    config: Configuration, *, jones_max_crossings: int = 100
) -> tuple[list[str], ...]:
    """Return, per cable, the KnotInfo names consistent with its closure component's knot type.

    Component ``i`` of the overpass closure (either stacking: a component alone does not see
    how arcs of other cables are stacked) is the closure of cable ``i`` alone; see
    :func:`identify` for how the names are found. A cable without crossings is ``["0_1"]``.

    Examples
    --------
    >>> from knotgraph.catalog import get
    >>> identify_components(get("fishermans_knot").configuration())
    (['3_1'], ['3_1'])
    """
    diagram = closure_diagram(config, stacking="cable")
    oriented = _orient(diagram.pd)
    component_of = {e: i for i, comp in enumerate(oriented.components) for e in comp}
    by_cable: dict[int, int] = {}
    for (under, over), (a, b, _, _) in zip(diagram.components, diagram.pd, strict=True):
        by_cable[under], by_cable[over] = component_of[a], component_of[b]
    result: list[list[str]] = []
    for cable in range(diagram.n_components):
        if cable not in by_cable:
            result.append(["0_1"])
            continue
        sub = sublink_pd(oriented.pd, [by_cable[cable]])
        result.append(_identify_pd(sub, jones_max_crossings))
    return tuple(result)
