"""Builders from the hand-written exchange format: pass sequences per cable."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from knotgraph._model import Bounds, Cable, Configuration, Geometry, HalfEdge, Pass, Point

__all__ = ["from_pass_sequences"]

PassSequences = Mapping[str, Sequence[tuple[str, int]]] | Sequence[Sequence[tuple[str, int]]]


def from_pass_sequences(
    cables: PassSequences,
    *,
    end_positions: Mapping[str, tuple[Point, Point]] | Sequence[tuple[Point, Point]] | None = None,
    planar_map: Mapping[str, Sequence[tuple[int, int]]] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
) -> Configuration:
    """Build a configuration from each cable's passes, walking from end 0 to end 1.

    Parameters
    ----------
    cables : mapping or sequence
        Cable name to its list of ``(crossing_label, depth)`` pairs, depth 0 meaning the top pass
        of that crossing. A plain sequence names the cables ``"0"``, ``"1"``, ...
    end_positions : mapping or sequence, optional
        The workspace (x, y) of end 0 and end 1 of each cable (by name, or in cable order).
    planar_map : mapping, optional
        Crossing label to the counter-clockwise order of its half-edges ``(depth, side)``, side 0
        pointing towards end 0 of that pass's cable.
    bounds : (xmin, ymin, xmax, ymax), optional
        Workspace bounds; only used together with `end_positions`.

    Returns
    -------
    Configuration
        The validated configuration.

    Raises
    ------
    InvalidConfigurationError
        If a rule of the model is broken; the message names the cable / crossing.

    Examples
    --------
    One cable tied in an overhand knot (DESIGN's worked example):

    >>> from knotgraph import from_pass_sequences
    >>> overhand = from_pass_sequences(
    ...     {"rope": [("c1", 0), ("c2", 1), ("c3", 0), ("c1", 1), ("c2", 0), ("c3", 1)]}
    ... )
    >>> overhand.crossing_count, overhand.pass_count
    (3, 6)
    """
    named = (
        dict(cables.items())
        if isinstance(cables, Mapping)
        else {str(i): seq for i, seq in enumerate(cables)}
    )
    cable_models = tuple(
        Cable(name=name, passes=tuple(Pass(str(c), int(d)) for c, d in seq))
        for name, seq in named.items()
    )
    geometry = None
    if end_positions is not None:
        ends = (
            [end_positions[name] for name in named]
            if isinstance(end_positions, Mapping)
            else list(end_positions)
        )
        geometry = Geometry(
            ends=tuple((tuple(a), tuple(b)) for a, b in ends),  # type: ignore[misc]
            bounds=Bounds(*bounds) if bounds is not None else None,
        )
    rotation = None
    if planar_map is not None:
        rotation = {
            str(c): tuple(HalfEdge(int(d), int(s)) for d, s in order)  # type: ignore[arg-type]
            for c, order in planar_map.items()
        }
    return Configuration(cables=cable_models, planar_map=rotation, geometry=geometry)
