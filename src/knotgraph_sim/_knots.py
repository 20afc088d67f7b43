"""Knot scenes: the centrelines an episode lays, by catalogue name, built-in name or as given.

Also the checks of an episode's knot and colour arguments and the layout's seeded jitter.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from knotgraph._numeric import exp, matmul, norm
from knotgraph.exceptions import InvalidActionError, UnknownReferenceError
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import CABLE_COLOURS, CABLE_LENGTH

__all__ = [
    "BUILTIN_KNOTS",
    "MAX_CABLES",
    "KnotSpec",
    "builtin_knot",
    "check_colours",
    "check_spec",
    "colours_for",
    "jitter",
    "resolve_knot",
]

#: Most cables a scene holds (they are named ``"a"`` to ``"h"``).
MAX_CABLES = 8


@dataclass(frozen=True)
class KnotSpec:
    """Centrelines to lay: one (N, 3) array per cable, 15 cm long, z = height order."""

    name: str
    curves: tuple[FloatArray, ...]
    tier: int = 1


def _scaled(curve: FloatArray, length: float = CABLE_LENGTH) -> FloatArray:
    steps = np.linalg.norm(np.diff(curve, axis=0), axis=1).sum()
    out = curve * (length / steps)
    return np.asarray(out - np.array([*out[:, :2].mean(axis=0), 0.0]), dtype=float)


def _to_length(
    curves: Sequence[FloatArray], length: float = CABLE_LENGTH
) -> tuple[FloatArray, ...]:
    """Scale a layout in the plane, about its centre, so its longest cable is `length` long.

    The catalogue's curves come out a few per cent longer than its nominal 15 cm (tails are
    extended after a seeded perturbation); the simulated cable is `length`. One factor for all
    cables keeps their relative placement (and so every crossing).
    """
    longest = max(float(np.linalg.norm(np.diff(c[:, :2], axis=0), axis=1).sum()) for c in curves)
    centre = np.concatenate(curves)[:, :2].mean(axis=0)
    out = []
    for c in curves:
        scaled = np.asarray(c, dtype=float).copy()
        scaled[:, :2] = centre + (c[:, :2] - centre) * (length / longest)
        out.append(scaled)
    return tuple(out)


def builtin_knot(name: str) -> KnotSpec:
    """One of the simple built-in test scenes (see :data:`BUILTIN_KNOTS`)."""
    t = np.linspace(0.0, 1.0, 120)
    if name == "straight":
        a = np.stack([0.15 * t - 0.075, 0 * t, 0 * t], axis=1)
        return KnotSpec(name, (a,), 1)
    if name == "twist2":
        # b crosses a twice: over a at the first crossing, under it at the second.
        a = np.stack([0.15 * t - 0.075, 0 * t, 0.004 + 0 * t], axis=1)
        bx = 0.12 * t - 0.06
        by = 0.035 * np.sin(2 * np.pi * t + 0.3)
        bz = 0.004 + 0.006 * exp(-(((t - 0.45) / 0.08) ** 2))
        bz = bz - 0.008 * exp(-(((t - 0.95) / 0.06) ** 2))
        b = _scaled(np.stack([bx, by, bz], axis=1))
        b[:, 2] = bz
        return KnotSpec(name, (a, b), 1)
    if name == "overhand":
        # An open trefoil (overhand knot) with straight tails.
        s = np.linspace(0.35, 2 * np.pi - 0.35, 200)
        knot = np.stack(
            [np.sin(s) + 2 * np.sin(2 * s), np.cos(s) - 2 * np.cos(2 * s), -np.sin(3 * s)],
            axis=1,
        )
        d0 = knot[0] - knot[1]
        d1 = knot[-1] - knot[-2]
        d0 /= norm(d0)
        d1 /= norm(d1)
        d0[2] = d1[2] = 0.0
        tail0 = knot[0] + np.outer(np.linspace(2.5, 0.0, 20, endpoint=False), d0)
        tail1 = knot[-1] + np.outer(np.linspace(0.0, 2.5, 21)[1:], d1)
        curve = np.concatenate([tail0, knot, tail1])
        out = _scaled(curve)
        out[:, 2] = (curve[:, 2] + 1.0) * 0.004
        return KnotSpec(name, (out,), 1)
    raise UnknownReferenceError(f"no built-in knot {name!r}; built-ins are {BUILTIN_KNOTS}")


BUILTIN_KNOTS = ("straight", "twist2", "overhand")


def resolve_knot(
    knot: str | KnotSpec, seed: int = 0, *, variant: Literal["loose", "dense"] = "loose"
) -> KnotSpec:
    """A knot by catalogue name (``knotgraph.catalog``), built-in name, or as given.

    A name in both (``"overhand"``) means the catalogue's knot; :func:`builtin_knot` gives the
    built-in scene. `variant` is the catalogue variant (``"loose"``, the episodes' default, or
    ``"dense"``); built-in scenes have one.
    """
    if isinstance(knot, KnotSpec):
        return knot
    try:
        from knotgraph import catalog  # type: ignore[attr-defined,unused-ignore]
    except ImportError as err:
        if knot in BUILTIN_KNOTS:
            return builtin_knot(knot)
        raise UnknownReferenceError(
            f"no built-in knot {knot!r} and knotgraph.catalog is not available"
        ) from err
    if knot in BUILTIN_KNOTS and knot not in catalog.list_knots():
        return builtin_knot(knot)
    entry = catalog.get(knot)
    curves = _to_length(
        [np.asarray(c, dtype=float) for c in entry.curves(variant=variant, seed=seed)]
    )
    return KnotSpec(knot, curves, int(getattr(entry, "tier", 1)))


def colours_for(setting: str | Sequence[str], count: int) -> tuple[str, ...]:
    """Per-cable colours of a setting (``"red-white"``, ``"white-white"``, one colour or a
    sequence), cycled over `count` cables."""
    if isinstance(setting, str):
        if setting == "red-white":
            base = ["red", "white"]
        elif setting == "white-white":
            base = ["white"]
        else:
            base = [setting]
    else:
        base = list(setting)
    return tuple(base[k % len(base)] for k in range(count))


def jitter(
    curves: Sequence[FloatArray],
    rng: np.random.Generator,
    *,
    turn: float = 0.3,
    shift: float = 0.01,
) -> list[FloatArray]:
    """A random rotation about z (+-`turn` rad) and shift (+-`shift` m in x and y) of the whole
    layout; an episode's default is +-0.3 rad and +-1 cm."""
    angle = float(rng.uniform(-turn, turn))
    offset = rng.uniform(-shift, shift, size=2)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return [matmul(cv, rot.T) + np.array([*offset, 0.0]) for cv in curves]


def check_colours(colours: object) -> None:
    """Check an episode's colour setting (see :func:`colours_for`)."""
    if isinstance(colours, str):
        if colours not in ("red-white", "white-white", *CABLE_COLOURS):
            raise InvalidActionError(
                f"run_episode: unknown colour setting {colours!r:.100}; use 'red-white', "
                f"'white-white' or one of {sorted(CABLE_COLOURS)}"
            )
        return
    names = list(colours) if isinstance(colours, Sequence) else None
    if not names or any(not isinstance(c, str) or c not in CABLE_COLOURS for c in names):
        raise InvalidActionError(
            f"run_episode: colours must be a setting or a non-empty sequence of colours from "
            f"{sorted(CABLE_COLOURS)}, not {colours!r:.100}"
        )


def check_spec(spec: KnotSpec) -> None:
    """Check a knot's centrelines: 1 to :data:`MAX_CABLES` finite (N, 3) polylines, N >= 2."""
    curves = spec.curves
    if not isinstance(curves, tuple | list) or not 1 <= len(curves) <= MAX_CABLES:
        raise InvalidActionError(
            f"knot {spec.name!r}: curves must be 1 to {MAX_CABLES} polylines, not {curves!r:.100}"
        )
    for k, curve in enumerate(curves):
        try:
            arr = np.asarray(curve, dtype=float)
        except (TypeError, ValueError) as err:
            raise InvalidActionError(
                f"knot {spec.name!r}: curve {k} is not an array of numbers ({err})"
            ) from err
        if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 2:
            raise InvalidActionError(
                f"knot {spec.name!r}: curve {k} has shape {arr.shape}, not (N >= 2, 3)"
            )
        if not np.isfinite(arr).all():
            raise InvalidActionError(f"knot {spec.name!r}: curve {k} has a non-finite point")
