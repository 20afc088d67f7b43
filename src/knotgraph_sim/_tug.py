"""The tug: lay a knot as an episode does, pull its opening Reidemeister move to the end, and
compare the closure invariants of the simulated centrelines before and after.

A physically faithful cable keeps its topology under that pull: the topology referee sees no
pass-through, and the arc of a cable between the move's two grasps on it keeps its closure
invariants (:func:`~knotgraph_sim._topology.closure_invariants`: each cable's own closure, the
linking matrix and the closure's Alexander polynomial). The whole scene's invariants are
recorded too, but may change legitimately: a tail beyond a grasp, or a cable's free end, can
slip out under a strand. ``tests/sim/test_tug.py`` runs it
on every catalogue knot; ``benchmarks/sim_physics.py`` on candidate physics settings.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from knotgraph import KnotGraphError
from knotgraph.actions import MoveKind
from knotgraph_sim._decision import ground_truth_policy
from knotgraph_sim._episode import Episode
from knotgraph_sim._knots import colours_for, jitter, resolve_knot
from knotgraph_sim._scene import PhysicsParams, Scene
from knotgraph_sim._topology import closure_invariants

__all__ = ["TUG_CASES", "TugResult", "opening_pull"]

#: The tug test's cases: one seed per catalogue knot and variant, (knot, variant, seed). The
#: comment: the smallest clearance (diameters) under the pull on the physics before issue #14,
#: "fails" where it passed cables through each other.
TUG_CASES: list[tuple[str, Literal["loose", "dense"], int]] = [
    ("figure_eight", "loose", 0),  # 0.00, unties: fails
    ("figure_eight", "dense", 1),  # 0.07, unties: fails
    ("overhand", "loose", 0),  # 0.03, unties: fails
    ("overhand", "dense", 0),  # 0.40: fails
    ("carrick_bend", "loose", 1),  # 0.67
    ("carrick_bend", "dense", 1),  # 0.43: fails
    ("sheet_bend", "loose", 0),  # 0.73
    ("sheet_bend", "dense", 0),  # 0.10, an a/b flip: fails
    ("square_knot", "loose", 1),  # 0.83
    ("square_knot", "dense", 0),  # 0.74
    ("two_cable_twist", "loose", 0),  # 0.83
    ("two_cable_twist", "dense", 1),  # 0.80
    ("crown_knot", "loose", 0),  # 0.62
    ("crown_knot", "dense", 2),  # 0.66
    ("fishermans_knot", "loose", 0),  # 0.76
    ("fishermans_knot", "dense", 0),  # 0.79
    ("two_cable_overhand", "loose", 1),  # 0.58
    ("two_cable_overhand", "dense", 1),  # 0.40: fails
    ("three_cable_braid", "loose", 0),  # 0.86
    ("three_cable_braid", "dense", 0),  # 0.86
    ("three_cable_carrick_bend", "loose", 1),  # 0.75
    ("three_cable_carrick_bend", "dense", 0),  # 0.66
    ("three_cable_sheet_bend", "loose", 0),  # 0.63
    ("three_cable_sheet_bend", "dense", 1),  # 0.60
    ("three_cable_square_knot", "loose", 1),  # 0.69
    ("three_cable_square_knot", "dense", 1),  # 0.82
]


@dataclass(frozen=True)
class TugResult:
    """What :func:`opening_pull` saw.

    Attributes
    ----------
    knot, variant : str
    seed : int
    kind : str
        The first decision's kind (``"reidemeister"`` for every catalogue knot).
    before, after : dict or None
        :func:`~knotgraph_sim._topology.closure_invariants` of the laid knot and after the
        pull; ``None`` where the centrelines could not be read (the error in `note`).
    referee : dict
        The topology referee's summary (``pass_throughs``, ``first_pass_through``,
        ``min_clearance``, ``max_stretch``, ...).
    action_seconds : float
        Wall time of the pull (the executed action, settle included).
    failure_mode : str or None
        The episode's, if the pull ended it.
    names : tuple of str
        The cables, in the order of the invariants' entries.
    held : tuple of (str, int)
        The cable ends the move grasps (right arm's, left arm's).
    note : str
    slipped : tuple of str
        The arms whose grasp slipped during the pull (see
        :attr:`~knotgraph_sim.PhysicsParams.grasp_slip_lag`).
    held_before, held_after : tuple of dict
        Per cable the pull grasps twice (a one-cable knot's two ends): the closure invariants
        of its arc between the two grasped links, before and after the pull. The tails beyond
        the grasps may legitimately slip out of the knot (which changes ``before`` /
        ``after``); the held arc cannot change without a pass-through.
    """

    knot: str
    variant: str
    seed: int
    kind: str
    before: dict[str, Any] | None
    after: dict[str, Any] | None
    referee: dict[str, Any]
    action_seconds: float
    failure_mode: str | None
    names: tuple[str, ...] = ()
    held: tuple[tuple[str, int], ...] = ()
    note: str = ""
    slipped: tuple[str, ...] = ()
    held_before: tuple[dict[str, Any], ...] = ()
    held_after: tuple[dict[str, Any], ...] = ()

    def __repr__(self) -> str:
        return (
            f"TugResult({self.knot!r}, {self.variant}, seed={self.seed}: "
            f"{'clean' if self.clean else 'changed'}, "
            f"{self.referee['pass_throughs']} pass-throughs)"
        )

    @property
    def unchanged(self) -> bool:
        """Whether the invariants were read before and after and are equal."""
        return self.before is not None and self.before == self.after

    @property
    def clean(self) -> bool:
        """No pass-through event and every held arc's invariants unchanged."""
        return self.referee["pass_throughs"] == 0 and self.held_before == self.held_after


def _held_arcs(
    lines: dict[str, np.ndarray], grasps: dict[str, tuple[str | None, int | None]]
) -> tuple[dict[str, Any], ...]:
    """Closure invariants of each cable's arc between its two grasped links (see TugResult)."""
    out = []
    for name in sorted({c for c, _ in grasps.values() if c is not None}):
        links = sorted(i for c, i in grasps.values() if c == name and i is not None)
        if len(links) == 2 and links[1] - links[0] >= 3:
            out.append(closure_invariants([lines[name][links[0] : links[1] + 2]]))
    return tuple(out)


def _invariants(scene: Scene) -> tuple[dict[str, Any] | None, str]:
    try:
        return closure_invariants(list(scene.centrelines().values())), ""
    except KnotGraphError as err:
        return None, f"{type(err).__name__}: {err}"[:300]


def opening_pull(
    knot: str,
    *,
    variant: Literal["loose", "dense"] = "loose",
    seed: int = 0,
    physics: PhysicsParams | None = None,
) -> TugResult:
    """Lay `knot` as an episode of `seed` does and execute the ground-truth planner's first
    move (the opening Reidemeister pull) to its end, the topology referee watching.

    Parameters
    ----------
    knot : str
        A catalogue knot (or built-in scene).
    variant : str
        The catalogue variant, ``"loose"`` (the episodes') or ``"dense"``.
    seed : int
        The catalogue variant's seed and the layout jitter's, as :class:`Episode` uses it.
    physics : PhysicsParams, optional
        The scene's physics (the default settings by default).

    Returns
    -------
    TugResult
    """
    spec = resolve_knot(knot, seed, variant=variant)
    scene = Scene(physics=physics or PhysicsParams())
    try:
        rng = np.random.default_rng(seed)
        scene.lay_curves(jitter(spec.curves, rng), list(colours_for("red-white", len(spec.curves))))
        episode = Episode(spec, seed=seed, decision_timeout=None)
        observation = episode.reset(scene=scene)
        before, note = _invariants(scene)
        lines_before = scene.centrelines()
        kind, seconds = "none", 0.0
        held: tuple[tuple[str, int], ...] = ()
        if observation is not None:
            decision = ground_truth_policy(observation)
            kind = str(decision.kind)
            ends = [getattr(decision.move, side, None) for side in ("right", "left")]
            held = tuple((e.cable, int(e.end)) for e in ends if e is not None)
            t0 = time.perf_counter()
            if decision.kind == MoveKind.REIDEMEISTER:
                episode.step(decision)
            seconds = time.perf_counter() - t0
        after, after_note = _invariants(scene)
        referee = episode.topology.summary() if episode.topology is not None else {}
        pulls = [a for a in episode.result.actions if a["kind"] == MoveKind.REIDEMEISTER]
        slipped = tuple(s for s, v in pulls[0]["slipped"].items() if v) if pulls else ()
        first = pulls[0] if pulls else {"grasped_cable": {}, "grasped_link": {}}
        grasps = {s: (c, first["grasped_link"][s]) for s, c in first["grasped_cable"].items()}
        held_before = _held_arcs(lines_before, grasps)
        held_after = _held_arcs(scene.centrelines(), grasps)
        episode.close()
        return TugResult(
            spec.name,
            variant,
            seed,
            kind,
            before,
            after,
            referee,
            seconds,
            episode.result.failure_mode,
            tuple(cb.name for cb in scene.cables),
            held,
            note or after_note or episode.result.note,
            slipped,
            held_before,
            held_after,
        )
    finally:
        scene.close()
