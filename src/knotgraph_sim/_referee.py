"""The referee: the failure modes of an episode and the checks that detect them.

The paper's failure modes are A-D (:class:`FailureMode`); the project adds its own for faults
of perception, policy and physics, a policy that stops too early, and a task of a batch run that
failed on every attempt. The referee and the recovery triggers read the simulator's ground
truth (the cables' centrelines), as the paper senses them analytically.
"""

from __future__ import annotations

import enum

import numpy as np

import knotgraph
from knotgraph import KnotGraphError
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Scene

__all__ = [
    "ESCAPE_MARGIN",
    "REPOSE_CENTROID",
    "REPOSE_OUTSIDE",
    "FailureMode",
    "dropped_entangled",
    "escaped",
    "needs_repose",
    "referee_extractions",
]


class FailureMode(enum.StrEnum):
    """Why an episode failed; each value is the string the episode records have always held.

    Examples
    --------
    >>> FailureMode.BUDGET == "C", FailureMode("early-done").name
    (True, 'EARLY_DONE')
    """

    ESCAPED = "A"
    """A cable left the workspace (the paper's A)."""
    JAW_COLLISION = "B"
    """The jaws collided (B)."""
    BUDGET = "C"
    """The action budget (or the recovery limit) ran out (C)."""
    DROPPED_ENTANGLED = "D"
    """An entangled cable was dropped in the termination area (D)."""
    PERCEPTION = "perception"
    """The scene could not be read into a configuration: the policy raised a
    :class:`~knotgraph.KnotGraphError`, or chose a move without an action."""
    POLICY = "policy"
    """The policy raised another exception, returned something that is not a valid
    :class:`~knotgraph_sim.Decision`, overran its time limit, or its pull guard raised."""
    SIM = "sim"
    """The physics or the executor raised."""
    PASS_THROUGH = "pass-through"
    """The simulated cables passed through each other or themselves (the topology referee,
    :mod:`knotgraph_sim._topology`, saw an over/under flip or capsules overlapping by more than
    a radius): a fault of the simulator, never a success."""
    EARLY_DONE = "early-done"
    """The policy said ``"done"`` with a cable still in play."""
    TASK_FAILED = "task-failed"
    """A batch task (``python -m knotgraph_sim.learned episodes``) failed on every attempt."""
    ERROR = "error"
    """A ``knotgraph-sim bench`` trial that raised outside the episode."""


ESCAPE_MARGIN = 0.03
#: Re-pose when the cable mass's centroid is this far from w_c, or a link is this far out.
REPOSE_CENTROID = 0.05
REPOSE_OUTSIDE = 0.012


def escaped(scene: Scene, margin: float = ESCAPE_MARGIN) -> bool:
    """Whether a cable link lies further than `margin` outside the workspace bounds (A)."""
    ws = scene.workspace
    return any(ws.escaped(line[:, :2], margin) for line in scene.centrelines().values())


def needs_repose(scene: Scene) -> bool:
    """Whether the cable mass's centroid is :data:`REPOSE_CENTROID` from w_c or a link is
    :data:`REPOSE_OUTSIDE` outside the bounds (time for a re-posing)."""
    lines = list(scene.centrelines().values())
    if not lines:
        return False
    pts = np.concatenate(lines)[:, :2]
    cx, cy = scene.workspace.w_c
    far = float(np.hypot(*(pts.mean(axis=0) - np.array([cx, cy])))) > REPOSE_CENTROID
    return far or escaped(scene, REPOSE_OUTSIDE)


def _crosses(a: FloatArray, b: FloatArray) -> bool:
    """Whether two planar polylines cross (a proper segment intersection)."""
    p, r = a[:-1, None, :2], (a[1:] - a[:-1])[:, None, :2]
    q, s = b[None, :-1, :2], (b[1:] - b[:-1])[None, :, :2]
    rxs = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / rxs
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / rxs
    hit = (np.abs(rxs) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return bool(hit.any())


def referee_extractions(scene: Scene) -> bool:
    """Mark cables lying in the termination area extracted; True if one was dropped entangled.

    A cable counts as dropped there when at least 70% of it lies in the area (1 cm margin).
    Failure D: a dropped cable still holds a knot, crosses a cable left in the workspace, or
    pulled another cable (over 30% of it) into the area with it. :func:`dropped_entangled`
    says which.

    Parameters
    ----------
    scene : Scene
        The scene, after an action.

    Returns
    -------
    bool
        Whether a cable was dropped entangled (failure D).
    """
    return dropped_entangled(scene) is not None


def dropped_entangled(scene: Scene) -> str | None:
    """:func:`referee_extractions`, saying why: None when no cable was dropped entangled, else
    each reason of failure D (which cable held a knot, crossed or dragged which), joined by
    ``"; "``."""
    ws = scene.workspace
    reasons: list[str] = []
    for cable in scene.cables:
        if cable.extracted:
            continue
        line = scene.centreline(cable)
        if ws.in_bounds(line[:, :2], area=ws.term_area, margin=0.01).mean() < 0.7:
            continue  # the pull did not get it there; it is still in play
        scene.retire(cable)
        if _self_entangled(line):
            reasons.append(f"cable {cable.name} was dropped holding a knot")
        for other in scene.cables:
            if other.extracted:
                continue
            oline = scene.centreline(other)
            dragged = float(ws.in_bounds(oline[:, :2], area=ws.term_area, margin=0.0).mean())
            if dragged > 0.3:
                reasons.append(
                    f"cable {cable.name} pulled {dragged:.0%} of cable {other.name} into the "
                    "termination area"
                )
            elif _crosses(line, oline):
                reasons.append(f"cable {cable.name} was dropped across cable {other.name}")
    return "; ".join(reasons) if reasons else None


def _self_entangled(line: FloatArray) -> bool:
    """Whether a dropped cable still holds a knot: exact crossings (no merging), then the
    reduction; any crossing the reduction keeps means it was dropped entangled."""
    try:
        config = knotgraph.from_polylines([line], merge_radius=0.0)
    except KnotGraphError:
        return True
    return knotgraph.reduce(config).crossing_count > 0
