"""PD-style codes (planar diagram codes) for configurations of open cables.

The format (:class:`OpenPD`)
----------------------------
- **Edges** are numbered ``1, 2, 3, ...`` (from 1, as in a closed KnotInfo PD code)
  consecutively along each cable from its end 0, cable 0 first, then cable 1, and so on: a
  cable with ``m`` passes owns ``m + 1`` consecutive numbers.
  ``cables`` gives each cable's range ``(first, last)``, both included. Edge ``first`` starts at
  the cable's end 0 and edge ``last`` ends at its end 1; a pass joins edge ``e`` (in) to edge
  ``e + 1`` (out).
- **Crossings** list, for a crossing of ``k`` passes, the ``2k`` edge labels met going
  counter-clockwise around it, starting at the incoming edge (side 0) of the *bottom* pass.
  A pass's two edges are opposite: positions ``p`` and ``p + k``. For ``k = 2`` this is the
  KnotInfo / spherogram convention ``X[i, j, k, l]``: ``i`` the incoming under-strand, then
  counter-clockwise; position 0 and 2 hold the under pass, 1 and 3 the over pass.
- **Depths**, needed only for stacked crossings (``k > 2``): the depth (0 = top) of the pass at
  positions ``0 .. k-1``; position 0 is the bottom pass, depth ``k - 1``. ``depths`` is either
  empty (every crossing has ``k = 2``) or has one entry per crossing, ``()`` standing for the
  ``k = 2`` convention ``(1, 0)``.
- **Cable names** are optional; without them the cables are named ``"0"``, ``"1"``, ...

Up to knotgraph 0.1.0 the edges were numbered from 0. :func:`from_pd` never reads such a code as
if it were numbered from 1: a code whose first edge is 0 is refused with rule
``pd-zero-based``, naming the old convention; :func:`from_zero_based_pd` converts it (it adds 1
to every edge label).

Unlike a closed link's PD code, an end edge appears once (or, for a cable with no passes, not at
all) and interior edges twice; there is no wrap-around, so a pass's direction is read from its
labels (``e`` in, ``e + 1`` out) rather than from the cyclic numbering.

Examples
--------
>>> from knotgraph import from_pass_sequences
>>> twist = from_pass_sequences(
...     {"a": [("x", 0), ("y", 1)], "b": [("x", 1), ("y", 0)]},
...     planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)], "y": [(0, 0), (1, 1), (0, 1), (1, 0)]},
... )
>>> pd = to_pd(twist)
>>> pd.cables, pd.crossings
(((1, 3), (4, 6)), ((4, 2, 5, 1), (2, 5, 3, 6)))
>>> from knotgraph import canonical_form
>>> canonical_form(from_pd(pd)) == canonical_form(twist)
True
"""

from __future__ import annotations

import bisect

from pydantic import BaseModel, ConfigDict

from knotgraph._model import Cable, Configuration, HalfEdge, Pass
from knotgraph.exceptions import NotPlanarError

__all__ = ["OpenPD", "from_pd", "from_zero_based_pd", "to_pd"]


class OpenPD(BaseModel):
    """A PD-style code of open cables; see the module documentation for the convention.

    Parameters
    ----------
    cables : tuple of (int, int)
        Per cable, the first and last of its consecutively numbered edges.
    crossings : tuple of tuple of int
        Per crossing, its ``2k`` edge labels counter-clockwise from the bottom pass's incoming
        edge.
    depths : tuple of tuple of int, default ()
        Empty, or per crossing the depths of the passes at positions ``0 .. k-1`` (``()`` for a
        ``k = 2`` crossing).
    cable_names : tuple of str or None, default None
        The cable names, or ``None`` for ``"0"``, ``"1"``, ...
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    cables: tuple[tuple[int, int], ...]
    crossings: tuple[tuple[int, ...], ...]
    depths: tuple[tuple[int, ...], ...] = ()
    cable_names: tuple[str, ...] | None = None


def to_pd(config: Configuration, *, names: bool = False) -> OpenPD:
    """Return the PD-style code of a configuration with a planar map.

    Parameters
    ----------
    config : Configuration
        A configuration whose ``planar_map`` is known.
    names : bool, default False
        Record the cable names in the code.

    Returns
    -------
    OpenPD
        Crossings in the order of :attr:`Configuration.crossing_names`.

    Raises
    ------
    NotPlanarError
        If the configuration has no planar map.

    Notes
    -----
    ``O(n + P)`` for ``n`` cables and ``P`` passes.

    Examples
    --------
    A kink: the cable's only crossing, met twice in a row; its middle edge is a self-loop.

    >>> from knotgraph import from_pass_sequences
    >>> kink = from_pass_sequences(
    ...     {"a": [("x", 0), ("x", 1)]}, planar_map={"x": [(0, 0), (1, 0), (0, 1), (1, 1)]}
    ... )
    >>> to_pd(kink).crossings
    ((2, 2, 3, 1),)
    """
    if config.planar_map is None:
        raise NotPlanarError(
            "a PD code needs the planar map (cyclic order of half-edges at each crossing); this "
            "configuration has none",
            rule="pd-needs-planar-map",
        )
    offsets: dict[str, int] = {}
    ranges: list[tuple[int, int]] = []
    next_edge = 1
    for cable in config.cables:
        offsets[cable.name] = next_edge
        ranges.append((next_edge, next_edge + len(cable.passes)))
        next_edge += len(cable.passes) + 1
    crossings: list[tuple[int, ...]] = []
    depths: list[tuple[int, ...]] = []
    for name in config.crossing_names:
        stack = config.stack(name)
        k = len(stack)
        rotation = config.planar_map[name]
        start = rotation.index(HalfEdge(k - 1, 0))
        ordered = rotation[start:] + rotation[:start]
        labels = []
        for depth, side in ordered:
            ref = stack[depth]
            labels.append(offsets[ref.cable] + ref.index + side)
        crossings.append(tuple(labels))
        depths.append(tuple(h.depth for h in ordered[:k]) if k > 2 else ())
    return OpenPD(
        cables=tuple(ranges),
        crossings=tuple(crossings),
        depths=tuple(depths) if any(depths) else (),
        cable_names=config.cable_names if names else None,
    )


def _bad(message: str, rule: str) -> NotPlanarError:
    return NotPlanarError(message, rule=rule)


def from_pd(pd: OpenPD) -> Configuration:
    """Build a configuration (with its planar map, no geometry) from a PD-style code.

    Crossings are named ``"x0"``, ``"x1"``, ... in the order of ``pd.crossings``.

    Raises
    ------
    NotPlanarError
        If the code is inconsistent; the message names the crossing (by index) or the edge, and
        ``rule`` is one of ``pd-zero-based`` (a code in the old convention, numbered from 0:
        convert it with :func:`from_zero_based_pd`), ``pd-edge-ranges``, ``pd-crossing-size``,
        ``pd-depths``, ``pd-opposite-edges``, ``pd-bottom-incoming``, ``pd-edge-use``,
        ``pd-cable-names``.
    InvalidConfigurationError
        If the resulting configuration breaks a rule of the model.

    Notes
    -----
    ``O(n + P log n)`` time and ``O(n + P)`` memory for ``n`` cables and ``P`` passes listed in
    the crossings, whatever sizes the edge ranges declare: nothing is allocated per declared
    edge, and a range longer than its listed passes fails (``pd-edge-use``) at its first edge
    that ends at no crossing, so a short code cannot declare a huge cable.

    Examples
    --------
    KnotInfo's PD code of a trefoil, cut open on edge 1 (its second occurrence becomes 7):

    >>> trefoil = from_pd(OpenPD(cables=((1, 7),), crossings=((6, 3, 7, 4), (4, 1, 5, 2),
    ...                                                         (2, 5, 3, 6))))
    >>> [tuple(p) for p in trefoil.cables[0].passes]
    [('x1', 0), ('x2', 1), ('x0', 0), ('x1', 1), ('x2', 0), ('x0', 1)]
    """
    names = pd.cable_names
    if names is not None and len(names) != len(pd.cables):
        raise _bad(f"{len(names)} cable names for {len(pd.cables)} cables", rule="pd-cable-names")
    if pd.cables and pd.cables[0][0] == 0:
        raise _bad(
            f"cable 0 has edge range {tuple(pd.cables[0])}: edges are numbered from 1 (as in "
            "a closed KnotInfo PD code); this code numbers them from 0, the convention up to "
            "knotgraph 0.1.0 -- convert it with knotgraph.from_zero_based_pd",
            rule="pd-zero-based",
        )
    expected_first = 1
    for index, (first, last) in enumerate(pd.cables):
        if first != expected_first or last < first:
            raise _bad(
                f"cable {index} has edge range ({first}, {last}); edges must be numbered "
                f"consecutively from 1, cable after cable (expected a range starting at "
                f"{expected_first})",
                rule="pd-edge-ranges",
            )
        expected_first = last + 1
    # Which cable owns an edge, by bisection over the ranges' starts: nothing is allocated per
    # declared edge, so a short code declaring a cable of 10**8 edges costs no memory.
    firsts = [first for first, _ in pd.cables]

    def owner(edge: int) -> int | None:
        if not 1 <= edge < expected_first:
            return None
        return bisect.bisect_right(firsts, edge) - 1

    if pd.depths and len(pd.depths) != len(pd.crossings):
        raise _bad(
            f"depths has {len(pd.depths)} entries for {len(pd.crossings)} crossings",
            rule="pd-depths",
        )
    starts: dict[int, Pass] = {}
    rotations: dict[str, tuple[HalfEdge, ...]] = {}
    for index, labels in enumerate(pd.crossings):
        name = f"x{index}"
        where = f"crossing {index} {list(labels)}"
        if len(labels) < 4 or len(labels) % 2:
            raise _bad(
                f"{where} lists {len(labels)} edges; a crossing of k >= 2 passes lists 2k",
                rule="pd-crossing-size",
            )
        k = len(labels) // 2
        given = pd.depths[index] if pd.depths else ()
        if not given and k == 2:
            depths: tuple[int, ...] = (1, 0)
        else:
            depths = given
        if len(depths) != k or sorted(depths) != list(range(k)) or depths[0] != k - 1:
            raise _bad(
                f"{where}: pass depths {list(given)} must list the depths 0..{k - 1} of the "
                f"passes at positions 0..{k - 1}, starting with the bottom pass ({k - 1})",
                rule="pd-depths",
            )
        half: list[HalfEdge | None] = [None] * (2 * k)
        for position in range(k):
            a, b = labels[position], labels[position + k]
            for edge in (a, b):
                if owner(edge) is None:
                    raise _bad(f"{where}: no edge {edge} in any cable's range", rule="pd-edge-use")
            low, high = min(a, b), max(a, b)
            if high != low + 1 or owner(low) != owner(high):
                raise _bad(
                    f"{where}: the edges {a} and {b} at opposite positions {position} and "
                    f"{position + k} must be consecutive edges e, e + 1 of one cable",
                    rule="pd-opposite-edges",
                )
            if position == 0 and a != low:
                raise _bad(
                    f"{where}: position 0 must hold the incoming edge of the bottom pass, but "
                    f"edge {a} is its outgoing edge",
                    rule="pd-bottom-incoming",
                )
            if low in starts:
                raise _bad(
                    f"{where}: edge {low} enters two passes (also at crossing "
                    f"{starts[low].crossing[1:]})",
                    rule="pd-edge-use",
                )
            depth = depths[position]
            starts[low] = Pass(name, depth)
            in_side: HalfEdge = HalfEdge(depth, 0)
            out_side: HalfEdge = HalfEdge(depth, 1)
            half[position], half[position + k] = (
                (in_side, out_side) if a == low else (out_side, in_side)
            )
        rotations[name] = tuple(h for h in half if h is not None)
    cables = []
    for index, (first, last) in enumerate(pd.cables):
        passes = []
        for edge in range(first, last):
            if edge not in starts:
                raise _bad(
                    f"edge {edge} of cable {index} ends at no crossing, but it is not the "
                    f"cable's last edge ({last})",
                    rule="pd-edge-use",
                )
            passes.append(starts[edge])
        name = names[index] if names is not None else str(index)
        cables.append(Cable(name=name, passes=tuple(passes)))
    return Configuration(cables=tuple(cables), planar_map=rotations)


def from_zero_based_pd(pd: OpenPD) -> OpenPD:
    """Convert a PD-style code in the old convention (edges numbered from 0) to the current one.

    Every edge label, in the cable ranges and the crossings, goes up by 1; depths and names are
    kept. Only for codes known to be numbered from 0 (those written by knotgraph up to 0.1.0, whose
    first range starts at 0); :func:`from_pd` refuses such codes rather than guess.

    Raises
    ------
    NotPlanarError
        If `pd` does not number its edges from 0 (rule ``pd-edge-ranges``).

    Examples
    --------
    >>> old = OpenPD(cables=((0, 2),), crossings=((1, 1, 2, 0),))
    >>> from_zero_based_pd(old).crossings
    ((2, 2, 3, 1),)
    >>> len(from_pd(from_zero_based_pd(old)).crossing_names)
    1
    """
    if not pd.cables or pd.cables[0][0] != 0:
        raise _bad(
            "from_zero_based_pd converts codes whose edges are numbered from 0; this one's first "
            f"range is {tuple(pd.cables[0]) if pd.cables else 'missing'}",
            rule="pd-edge-ranges",
        )
    return OpenPD(
        cables=tuple((a + 1, b + 1) for a, b in pd.cables),
        crossings=tuple(tuple(e + 1 for e in labels) for labels in pd.crossings),
        depths=pd.depths,
        cable_names=pd.cable_names,
    )
