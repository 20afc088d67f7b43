"""The tug: lay a knot as an episode does, pull its opening Reidemeister move to the end, and
compare the closure invariants of the simulated centrelines before and after.

A physically faithful cable keeps its topology under that pull (both ends are held above the
knot, as the overpass closure's arc runs above it), so each cable's own closure
(:func:`knotgraph.cable_closures`), the linking matrix and the closure's Alexander polynomial
are unchanged, and the topology referee sees no pass-through. ``tests/sim/test_tug.py`` runs it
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

__all__ = ["TugResult", "opening_pull"]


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

    def held_cables(self) -> list[int]:
        """Indices (in :attr:`names`) of the cables the move holds at both ends: their own
        closures cannot change without a pass-through (a free end may legitimately slip under a
        strand, which changes the overpass closure of its cable)."""
        both = [name for name, _ in self.held if (name, 0) in self.held and (name, 1) in self.held]
        return sorted({self.names.index(name) for name in both})

    @property
    def clean(self) -> bool:
        """Unchanged invariants and no pass-through event."""
        return self.unchanged and self.referee["pass_throughs"] == 0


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
        )
    finally:
        scene.close()
