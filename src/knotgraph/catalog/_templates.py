"""The catalogue's entries: metadata plus a generator of 3D centrelines (see :mod:`._layout`).

Each knot is a planar diagram (:mod:`._designs`, a plane curve per cable through its crossing
points with the over/under decided at each) that :func:`._layout.centrelines` smooths, lengthens
to 15 cm and lays on the table (strands at a crossing one cable thickness, 5 mm, apart in z).
Dense variants shrink the design and lay the last cable's free end on top across a crossing (a
stacked crossing of three passes); seeded variants add a smooth random displacement.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from knotgraph._model import Configuration
from knotgraph.catalog import _designs as designs
from knotgraph.catalog._layout import (
    CABLE_LENGTH,
    CABLE_THICKNESS,
    POINTS_PER_CABLE,
    Design,
    centrelines,
)
from knotgraph.exceptions import InvalidArgumentError

__all__ = ["CABLE_LENGTH", "CABLE_THICKNESS", "CATALOG", "POINTS_PER_CABLE", "KnotEntry", "Variant"]

FloatArray: TypeAlias = npt.NDArray[np.float64]
Variant: TypeAlias = Literal["loose", "dense"]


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
            ``"dense"`` packs the strands and lays the last cable's free end 1 on top across a
            crossing: a stacked crossing under the default 5 mm merge radius.
        seed : int, optional
            With a seed, add a smooth random planar perturbation (reproducible). Loose variants
            keep their crossings and closure under it; dense ones usually, not always (the
            stacked crossing can split or grow).
        jitter : float
            Amplitude in metres of that perturbation (ignored without `seed`).

        Raises
        ------
        InvalidArgumentError
            For a `variant` other than ``"loose"`` and ``"dense"``.
        DesignError
            If the design cannot be laid out with this `seed` and `jitter`.

        Examples
        --------
        >>> from knotgraph.catalog import get
        >>> curves = get("overhand").curves()
        >>> len(curves), curves[0].shape
        (1, (160, 3))
        """
        if variant not in ("loose", "dense"):
            raise InvalidArgumentError(f"variant must be 'loose' or 'dense', not {variant!r}")
        return centrelines(self._design, dense=variant == "dense", seed=seed, jitter=jitter)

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
        3
        """
        from knotgraph._polylines import from_polylines

        return from_polylines(
            self.curves(variant, seed=seed, jitter=jitter),
            merge_radius=merge_radius,
            names=[chr(ord("a") + i) for i in range(self.n_cables)],
        )


def _entry(name: str, tier: int, cables: int, crossings: int, text: str, d: Design) -> KnotEntry:
    return KnotEntry(name, tier, cables, crossings, text, d)


CATALOG: dict[str, KnotEntry] = {
    e.name: e
    for e in [
        _entry(
            "overhand",
            0,
            1,
            3,
            "Single-cable overhand knot (the trefoil's diagram opened on "
            "an outer lobe); closes to the left-handed trefoil 3_1.",
            designs.OVERHAND,
        ),
        _entry(
            "figure_eight",
            0,
            1,
            4,
            "Single-cable figure-eight knot: a loop twisted into an "
            "8, the end through its upper lobe; closes to 4_1.",
            designs.FIGURE_EIGHT,
        ),
        _entry(
            "two_cable_twist",
            1,
            2,
            4,
            "Two cables twisted with four half-twists "
            "(alternating). Joining each cable's ends (cable stacking) gives the (2, 4) torus "
            "link; lifting free ends undoes it (its mirror closure is split).",
            designs.TWIST,
        ),
        _entry(
            "carrick_bend",
            1,
            2,
            8,
            "Carrick bend: the alternating 8-crossing Carrick mat "
            "(3-lead 4-bight Turk's head, 8_18) opened at two outer bights; each cable alone "
            "is unknotted, each cable's ends joined give the link L8a8 (linking number 1).",
            designs.CARRICK,
        ),
        _entry(
            "sheet_bend",
            1,
            2,
            7,
            "Sheet bend: cable b up through cable a's bight, round "
            "behind both legs, back over the front under itself (the nip); each cable alone "
            "is unknotted, each cable's ends joined give the Hopf link.",
            designs.SHEET,
        ),
        _entry(
            "square_knot",
            1,
            2,
            6,
            "Square (reef) knot: two interlocked bights, each "
            "cable's ends on its own side. Joining the two top ends and the two bottom ends "
            "gives the square knot 3_1 # 3_1* (a granny would give 3_1 # 3_1); joining each "
            "cable's own ends gives the unlink.",
            designs.SQUARE,
        ),
        _entry(
            "crown_knot",
            2,
            2,
            9,
            "Crown knot of two crossed cords: four legs, each folded "
            "over the next leg and tucked under the next fold (b over a at the centre); each "
            "cable's ends joined give the link L7a1.",
            designs.CROWN,
        ),
        _entry(
            "three_cable_braid",
            3,
            3,
            6,
            "Three-cable plait (s1 s2^-1)^3, alternating along "
            "every cable; each cable's ends joined give the Borromean rings, and lifting "
            "free ends undoes it (its mirror closure is split).",
            designs.BRAID,
        ),
        _entry(
            "fishermans_knot",
            2,
            2,
            10,
            "Fisherman's knot: two antiparallel cables, each tied in an overhand (drawn as a "
            "two-strand braid of three crossings, its bight arched over) whose bight the other "
            "cable's standing part threads. Each cable alone closes to the left-handed trefoil "
            "(Jones -t^-4 + t^-3 + t^-1; b is a turned by half a turn, so both overhands have "
            "the same handedness); each cable's ends joined give a non-split link of two "
            "trefoils with linking number -2.",
            designs.FISHERMAN,
        ),
        _entry(
            "two_cable_overhand",
            2,
            2,
            12,
            "Two cables laid parallel (6 mm apart) and tied together in one overhand knot: "
            "each crossing of the overhand becomes four. Each cable alone closes to the "
            "left-handed trefoil (Jones -t^-4 + t^-3 + t^-1); each cable's ends joined give "
            "a non-split link of two parallel trefoils with linking number -3 (the writhe).",
            designs.TWO_CABLE_OVERHAND,
        ),
        _entry(
            "three_cable_carrick_bend",
            3,
            3,
            12,
            "Carrick bend (cables a, b) with a third cable c laid through it: in across the "
            "outer and middle strands, round the inner band, out again (under, over, over, "
            "under). Each cable alone is unknotted; each cable's ends joined give a non-split "
            "3-component link, linking numbers ab = 1, ac = 1, bc = -1.",
            designs.THREE_CABLE_CARRICK,
        ),
        _entry(
            "three_cable_sheet_bend",
            3,
            3,
            11,
            "Sheet bend (cables a, b) with a third cable c straight through its eye, across "
            "both legs of a's bight and both turns of b (over, under, over, under). Each cable "
            "alone is unknotted; each cable's ends joined give a non-split 3-component link, "
            "every linking number -1.",
            designs.THREE_CABLE_SHEET,
        ),
        _entry(
            "three_cable_square_knot",
            3,
            3,
            10,
            "Square (reef) knot (cables a, b) with a third cable c straight through its eye, "
            "across b's two turns and a's two legs (over, under, over, under). Each cable alone "
            "is unknotted; each cable's ends joined give a chain: a and b unlinked, each linked "
            "once with c (linking number -1).",
            designs.THREE_CABLE_SQUARE,
        ),
    ]
}
