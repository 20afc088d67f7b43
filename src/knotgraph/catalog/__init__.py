"""A catalogue of knots of several cables, as smooth 3D centrelines (the paper's knot tiers).

Each :class:`KnotEntry` generates physically plausible centrelines (15 cm cables, 5 mm thick,
lying on the table except where they cross) in a loose and a dense variant, optionally with
seeded smooth perturbations for data augmentation, and builds its configuration with
:func:`knotgraph.from_polylines`.

References
----------
.. [1] V. Viswanath et al., "Disentangling Dense Multi-Cable Knots", IROS 2021 (the tiers).

Examples
--------
>>> from knotgraph.catalog import get, list_knots
>>> "overhand" in list_knots()
True
>>> get("overhand").n_cables
1
"""

from __future__ import annotations

from knotgraph.catalog._templates import CATALOG, KnotEntry, Variant
from knotgraph.exceptions import UnknownReferenceError

__all__ = ["KnotEntry", "Variant", "get", "list_knots"]


def list_knots(tier: int | None = None) -> list[str]:
    """Return the catalogue's knot names (of one tier, if given), by tier then name.

    Examples
    --------
    >>> list_knots(tier=0)
    ['figure_eight', 'overhand']
    """
    entries = sorted(CATALOG.values(), key=lambda e: (e.tier, e.name))
    return [e.name for e in entries if tier is None or e.tier == tier]


def get(name: str) -> KnotEntry:
    """Return the catalogue entry called `name`.

    Raises
    ------
    UnknownReferenceError
        If there is no such knot.
    """
    try:
        return CATALOG[name]
    except KeyError:
        raise UnknownReferenceError(
            f"no catalogue knot {name!r}; knots are {list_knots()}"
        ) from None
