"""The planar designs of the catalogue's knots (coordinates in cm; see :mod:`._layout`).

Every design is a diagram drawn by hand (or generated from a braid word) with the over/under
decision at each crossing; ``tests/test_catalog.py`` checks what each closes to.
"""

from __future__ import annotations

import math

from knotgraph.catalog._layout import Design, Token

__all__ = [
    "BRAID",
    "CARRICK",
    "CROWN",
    "FIGURE_EIGHT",
    "FISHERMAN",
    "OVERHAND",
    "SHEET",
    "SQUARE",
    "THREE_CABLE_CARRICK",
    "THREE_CABLE_SHEET",
    "THREE_CABLE_SQUARE",
    "TWIST",
    "TWO_CABLE_OVERHAND",
]


def _polar(degrees: float, radius: float) -> tuple[float, float]:
    a = math.radians(degrees)
    return (radius * math.cos(a), radius * math.sin(a))


# -- tier 0 ------------------------------------------------------------------------------------

#: Overhand: the trefoil's diagram opened on an outer lobe; passes a+ b- c+ a- b+ c-.
OVERHAND = Design(
    {"a": (0.58, -0.34), "b": (0.0, 0.67), "c": (-0.58, -0.34)},
    [
        [
            (0.7, -1.25),
            (0.54, -0.88),
            "a+",
            (0.29, 0.37),
            "b-",
            (-0.2, 0.81),
            (-0.85, 0.91),
            (-1.23, 0.43),
            (-0.92, -0.14),
            "c+",
            (-0.33, -0.42),
            (0.33, -0.42),
            "a-",
            (0.92, -0.13),
            (1.23, 0.43),
            (0.85, 0.91),
            (0.2, 0.81),
            "b+",
            (-0.29, 0.37),
            "c-",
            (-0.54, -0.88),
            (-0.7, -1.25),
        ]
    ],
    "c",
    scale=1.2,
    dense_scale=0.75,
)

#: Figure-eight: a loop twisted into a figure 8 (p, q), the end through its upper lobe (r, s).
FIGURE_EIGHT = Design(
    {"p": (0.0, 0.0), "q": (0.0, 1.25), "r": (0.85, 2.2), "s": (-0.85, 2.2)},
    [
        [
            (-2.6, -0.5),
            (-1.2, -0.35),
            "p+",
            (0.75, 0.7),
            "q-",
            "s+",
            (0.0, 2.95),
            "r-",
            "q+",
            (-0.75, 0.7),
            "p-",
            (0.7, -0.55),
            (1.55, 0.2),
            (1.6, 1.5),
            "r+",
            "s-",
            (-1.5, 2.0),
            (-2.3, 1.3),
        ]
    ],
    "q",
    scale=0.72,
    dense_scale=0.8,
)


# -- generated diagrams ------------------------------------------------------------------------


def _braid(word: list[int], strands: int, step: float, gap: float) -> list[list[Token]]:
    """Plane curves of a braid on `strands` strands running left to right (alternating later).

    ``word`` lists the generators (1-based: ``i`` swaps positions ``i`` and ``i + 1``).
    """
    y = [gap * ((strands - 1) / 2 - k) for k in range(strands)]
    position = list(range(strands))  # strand -> position
    cables: list[list[Token]] = [[(-step * 1.6, y[p]), (-step * 0.6, y[p])] for p in position]
    for k, generator in enumerate(word):
        x = step * k
        i = generator - 1
        for strand, p in enumerate(position):
            if p in (i, i + 1):
                cables[strand].append((x, (y[i] + y[i + 1]) / 2))
                position[strand] = i + 1 if p == i else i
            else:
                cables[strand].append((x, y[p]))
        for strand, p in enumerate(position):
            cables[strand].append((x + step / 2, y[p]))
    end = step * (len(word) - 1)
    for strand, p in enumerate(position):
        cables[strand] += [(end + step * 1.1, y[p]), (end + step * 2.1, y[p])]
    return cables


def _carrick() -> list[list[Token]]:
    """The Carrick mat (3-lead, 4-bight Turk's head: the closed 3-braid (s1 s2^-1)^4, knot
    8_18) drawn round an annulus, opened at two opposite outer bights into two ropes."""
    radii = (0.55, 1.3, 2.05)
    crossings = [(45.0 * k, 0 if k % 2 == 0 else 1) for k in range(8)]  # (angle, lower position)
    points: list[tuple[float, float]] = []  # (angle, radius) along the closed curve
    position = 2
    for turn in range(3):
        for angle, low in crossings:
            total = 360.0 * turn + angle
            if position in (low, low + 1):
                points.append((total, (radii[low] + radii[low + 1]) / 2))
                position = low + 1 if position == low else low
            else:
                points.append((total, radii[position]))
            points.append((total + 22.5, radii[position]))
    # open the outer bights at angle 0 (the start) and 180 degrees
    half = next(k for k, (a, r) in enumerate(points) if a % 360 == 180 and r == radii[2] and k > 0)
    ropes = [points[1:half], points[half + 1 :]]
    cables: list[list[Token]] = []
    for rope, (a0, a1) in zip(ropes, [(0.0, 180.0), (180.0, 360.0)], strict=True):
        start = [_polar(a0 + 14, radii[2] + 1.0), _polar(a0 + 10, radii[2] + 0.35)]
        end = [_polar(a1 - 10, radii[2] + 0.35), _polar(a1 - 14, radii[2] + 1.0)]
        cables.append([*start, *(_polar(a, r) for a, r in rope), *end])
    return cables


#: Two-cable twist: four half-twists (alternating along each cable).
TWIST = Design(
    {}, _braid([1, 1, 1, 1], 2, 1.3, 0.9), (2.6, 0.0), alternating=True, dense_scale=0.85
)

#: Three-cable plait (s1 s2^-1)^3: six crossings, alternating along every strand.
BRAID = Design(
    {}, _braid([1, 2, 1, 2, 1, 2], 3, 1.1, 0.8), (3.3, -0.4), alternating=True, dense_scale=0.85
)

#: Carrick bend: the alternating 8-crossing Carrick mat opened at two outer bights.
CARRICK = Design({}, _carrick(), _polar(90, 0.925), alternating=True, scale=0.96, dense_scale=0.75)

#: Square (reef) knot: two interlocked bights, each cable's ends leaving on its own side. Each
#: U-turn lies over the other's legs on one side and under on the other (a's turn over b's legs,
#: b's turn under a's legs, b's legs over a's legs between): the reef, not the granny.
SQUARE = Design(
    {
        "X0": (-1.54, 1.0),
        "X1": (0.13, 1.1),
        "X2": (1.49, 0.43),
        "X3": (1.49, -0.43),
        "X4": (0.13, -1.1),
        "X5": (-1.54, -1.0),
    },
    [
        [
            (-3.0, 1.0),
            "X0+",
            "X1-",
            (1.0, 1.0),
            "X2+",
            (1.6, 0.0),
            "X3+",
            (1.0, -1.0),
            "X4-",
            "X5+",
            (-3.0, -1.0),
        ],
        [
            (3.0, 0.5),
            "X2-",
            (1.0, 0.5),
            "X1+",
            (-1.0, 2.0),
            "X0-",
            (-1.7, 0.0),
            "X5-",
            (-1.0, -2.0),
            "X4+",
            (1.0, -0.5),
            "X3-",
            (3.0, -0.5),
        ],
    ],
    "X2",
)


# -- hand-drawn, explicit over/under -----------------------------------------------------------


def _crown() -> Design:
    """Crown of two cords crossed at O (b over a): four legs, each folded over the next leg's
    standing part (F) and tucked under the next leg's fold (T) -- over one, under one."""
    pts: dict[str, tuple[float, float]] = {"O": (0.0, 0.0)}
    for k in range(4):
        pts[f"F{k}"] = _polar(90.0 * k + 90, 0.9)
        pts[f"T{k}"] = _polar(90.0 * k + 125, 1.5)

    def fold(k: int) -> list[Token]:
        """Standing part k outwards, its tip, its fold, its end (in walking order)."""
        t = 90.0 * k
        return [
            _polar(t + 12, 2.05),
            f"T{(k - 1) % 4}+",
            _polar(t + 65, 1.15),
            f"F{k}+",
            _polar(t + 108, 1.1),
            f"T{k}-",
            _polar(t + 131, 2.1),
            _polar(t + 133, 2.6),
        ]

    def cable(k: int) -> list[Token]:
        t = 90.0 * k
        inner = fold(k)
        inward = [inner[-1 - i] for i in range(len(inner))]  # end k back to its tip
        # so the cable runs end k -> fold k -> standing k -> O -> standing k+2 -> fold k+2
        return [
            *inward,
            _polar(t, 1.95),
            f"F{(k - 1) % 4}-",
            "O" + ("-" if k == 0 else "+"),
            f"F{(k + 1) % 4}-",
            _polar(t + 180, 1.95),
            *fold(k + 2),
        ]

    # the dense end comes round through (1.25, 1): turning round on the spot left a bend of
    # 1.49 mm, and the stacked crossing's neighbours 4.95-4.98 mm away, both on their bounds
    return Design(
        pts, [cable(0), cable(1)], "F0", scale=1.0, dense_scale=0.75, dense_via=((1.25, 1.0),)
    )


#: Sheet bend: a's bight (legs left, turn right); b up through its eye (under the turn), over
#: the upper leg, round behind both legs, back across the front over the lower leg, under its
#: own standing part (the nip) and out over the upper leg.
SHEET = Design(
    {
        "c1": (1.6, 0.0),
        "c2": (0.2, 1.0),
        "c3": (-0.8, 1.0),
        "c4": (-0.8, -1.0),
        "c5": (1.05, -1.0),
        "c6": (1.05, 0.39),
        "c7": (1.05, 1.0),
    },
    [
        [
            (-2.4, 1.0),
            (-1.6, 1.0),
            "c3+",
            "c2-",
            "c7-",
            (1.5, 0.85),
            "c1+",
            (1.5, -0.85),
            "c5-",
            "c4+",
            (-1.6, -1.0),
            (-2.4, -1.0),
        ],
        [
            (3.0, 0.05),
            (2.4, 0.0),
            "c1-",
            "c6+",
            "c2+",
            (-0.2, 1.75),
            (-0.9, 1.6),
            "c3-",
            "c4-",
            (-0.85, -1.6),
            (0.1, -1.75),
            (0.95, -1.55),
            "c5+",
            "c6-",
            "c7+",
            (1.1, 1.7),
            (1.3, 2.4),
        ],
    ],
    "c3",
    scale=1.05,
    dense_scale=0.75,
    # b's end over the top of its own loop, then down-left across c3 (a's upper leg, b's left
    # turn; the loop's only crossing away from the packed right side)
    dense_via=((0.8, 2.3), (-0.1, 2.1)),
    dense_reach=0.9,
)


CROWN = _crown()

#: Two-cable overhand: both cables laid side by side, 6 mm apart, and tied together in one
#: overhand -- the overhand's core with short outward tails, walked backwards (so that the
#: right twin, the last cable, is the inner one), doubled. Each crossing of the overhand becomes
#: four, near 90 degrees and 6 mm apart. The outer cable gains half the spacing times the rope's
#: turning (about 2.7 pi, 2.6 cm) and fills its 15 cm almost exactly (free ends under 1 mm);
#: the inner cable's free ends are about 2.7 cm.
TWO_CABLE_OVERHAND = Design(
    OVERHAND.points,
    [[(-0.72, -1.05), *OVERHAND.cables[0][2:-2][::-1], (0.72, -1.05)]],
    "b",
    doubled=(0,),
    spacing=0.6,
    scale=1.2,
    dense_scale=0.95,
)

#: Three-cable bends: the two-cable bend with a third cable c laid through its eye, passing
#: alternately over and under the bend's strands (``woven``; its passes from its end 0).
THREE_CABLE_CARRICK = Design(
    {},
    [
        *CARRICK.cables,
        [
            _polar(22.5, 2.9),
            _polar(24, 1.675),
            _polar(45, 0.9),
            _polar(66, 1.675),
            _polar(67.5, 2.9),
        ],
    ],
    (-1.2, 1.2),
    alternating=True,
    woven=(-1, 1, 1, -1),
    scale=0.96,
    dense_scale=0.95,
    # c's end over the top of the bend, then down-left across its outer upper-left crossing,
    # away from the crowded bight where c is woven (its crossings there are 5.1 mm apart)
    dense_via=((1.05, 3.05), (0.4, 3.0), (-0.8, 2.55)),
    dense_reach=0.9,
)
THREE_CABLE_SQUARE = Design(
    SQUARE.points,
    [*SQUARE.cables, [(-0.7, -2.8), (-0.7, 0.0), (-0.7, 2.8)]],
    "X1",
    woven=(1, -1, 1, -1),
    scale=1.1,
    dense_scale=0.85,
)
THREE_CABLE_SHEET = Design(
    SHEET.points,
    [*SHEET.cables, [(-0.3, -2.6), (-0.3, 0.0), (-0.3, 2.5)]],
    "c3",
    woven=(1, -1, 1, -1),
    scale=1.05,
    dense_scale=0.8,
)


# -- tier 2 and 3 additions --------------------------------------------------------------------


def _fisherman(x0: float = 0.6) -> Design:
    """Fisherman's knot: two antiparallel ropes, each tied in an overhand round the other's
    standing part (cable b is cable a turned half a turn about the centre).

    Cable a's standing part runs right along y = -0.55; its overhand is a two-strand braid
    X0+ X1- X2+ X0- X1+ X2- (the arc form of the trefoil) whose bight arches over the top and
    is threaded by b's standing part (y = 0.55), under the bight's left side La and over its
    right side Ra -- the overhand's bight round the other rope.
    """
    pts: dict[str, tuple[float, float]] = {
        "X0": (x0, -0.25),
        "X1": (x0 + 0.7, -0.25),
        "X2": (x0 + 1.4, -0.25),
        "La": (x0 - 0.55, 0.55),
        "Ra": (x0 + 2.15, 0.55),
    }
    for name, (x, y) in list(pts.items()):  # b's knot: the half turn of a's
        pts[name.replace("X", "Y").replace("a", "b")] = (-x, -y)
    a: list[Token] = [
        (-x0 - 2.6, -0.55),
        "Rb+",
        (-x0 - 0.8, -0.55),
        "Lb-",
        (x0 - 0.45, -0.55),
        "X0+",
        (x0 + 0.35, 0.05),
        "X1-",
        (x0 + 1.05, -0.55),
        "X2+",
        (x0 + 1.75, 0.05),
        "Ra-",
        (x0 + 2.2, 1.05),
        (x0 + 1.5, 1.45),
        (x0 + 0.3, 1.45),
        (x0 - 0.5, 1.05),
        "La+",
        (x0 - 0.35, 0.05),
        "X0-",
        (x0 + 0.35, -0.55),
        "X1+",
        (x0 + 1.05, 0.05),
        "X2-",
        (x0 + 1.75, -0.55),
        (x0 + 2.3, -0.55),
    ]

    def turned(token: Token) -> Token:
        if isinstance(token, str):
            return token.replace("X", "Y").replace("a", "#").replace("b", "a").replace("#", "b")
        return (-token[0], -token[1])

    # b's end 1 leaves the knot leftwards: it turns round above and crosses Rb (a's standing
    # part under b's bight, the knot's outermost crossing) heading down-right
    return Design(
        pts,
        [a, [turned(t) for t in a]],
        "Rb",
        scale=0.92,
        dense_scale=0.8,
        dense_via=((-3.0, 0.85), (-3.6, 0.95), (-3.85, 0.65)),
        dense_reach=0.9,
    )


FISHERMAN = _fisherman()
