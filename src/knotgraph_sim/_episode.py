"""The closed loop: perceive, plan with knotgraph, execute on the simulated robot, detect failures.

Failure modes (the paper's): ``"A"`` a cable left the workspace, ``"B"`` the jaws collided,
``"C"`` the action budget ran out, ``"D"`` an entangled cable was dropped in the termination
area. ``"perception"`` marks an episode whose scene could not be read into a configuration
(the policy raised a :class:`~knotgraph.KnotGraphError`).

Faults end an episode as a reported failure, never as an escaped exception, with the actions
so far kept in the result and the fault (its type and message) in ``note``:

``"policy"``
    The policy (or the perception or planner inside it) raised an exception that is not a
    :class:`~knotgraph.KnotGraphError`, or returned something that is not a valid
    :class:`Decision`: not a Decision at all (``None``), an unknown kind, a non-finite number,
    a target outside the arms' reach (the stage, see
    :func:`~knotgraph_sim._primitives.check_action`; targets are refused, never clamped), an
    unknown cable or arm, a pull speed out of range; or its pull guard raised.
``"sim"``
    The physics or the executor raised (``pybullet.error`` or any other exception) while laying
    the cables, executing, recovering, rendering or refereeing.

Arguments passed to :func:`run_episode` directly are checked before the episode starts: a
negative or non-integer seed, budget or recovery limit, an unknown colour, or a malformed
:class:`KnotSpec` raise :class:`~knotgraph.exceptions.InvalidActionError`; an unknown knot name
raises :class:`~knotgraph.exceptions.UnknownReferenceError`.
"""

from __future__ import annotations

import logging
import math
import numbers
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from pydantic import BaseModel

import knotgraph
from knotgraph import (
    BimanualAction,
    CableExtraction,
    Configuration,
    Done,
    KnotGraphError,
    NodeDeletion,
    PlannerState,
    plan_next_move,
)
from knotgraph.exceptions import InvalidActionError, SimulationError, UnknownReferenceError
from knotgraph_sim._adapt import arm_cables, idle_arms
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception, Perception
from knotgraph_sim._primitives import (
    EXTRACT_SPEED,
    PULL_SPEED,
    ActionReport,
    Executor,
    GraspRefiner,
    loki_refine,
)
from knotgraph_sim._robot import Robot
from knotgraph_sim._scene import CABLE_COLOURS, CABLE_LENGTH, Scene

_log = logging.getLogger(__name__)

__all__ = [
    "BUILTIN_KNOTS",
    "Decision",
    "EpisodeResult",
    "KnotSpec",
    "Policy",
    "builtin_knot",
    "demo_episode",
    "planner_decision",
    "planner_policy",
    "referee_extractions",
    "resolve_knot",
    "run_demo_episode",
    "run_episode",
]

#: Tier -> action budget (the paper's: 20 for Tier 1, 30 for Tiers 2 and 3).
BUDGETS = {1: 20, 2: 30, 3: 30}
#: A cable link further than this outside the workspace bounds has left the workspace (A).
ESCAPE_MARGIN = 0.03
#: Re-pose when the cable mass's centroid is this far from w_c, or a link is this far out.
REPOSE_CENTROID = 0.05
REPOSE_OUTSIDE = 0.012


@dataclass(frozen=True)
class KnotSpec:
    """Centrelines to lay: one (N, 3) array per cable, 15 cm long, z = height order."""

    name: str
    curves: tuple[FloatArray, ...]
    tier: int = 1


def _line(points: Sequence[Sequence[float]], count: int = 80) -> FloatArray:
    from knotgraph_sim._geometry import resample_polyline

    return resample_polyline(np.asarray(points, dtype=float), count)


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
        bz = 0.004 + 0.006 * np.exp(-(((t - 0.45) / 0.08) ** 2))
        bz = bz - 0.008 * np.exp(-(((t - 0.95) / 0.06) ** 2))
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
        d0 /= np.linalg.norm(d0)
        d1 /= np.linalg.norm(d1)
        d0[2] = d1[2] = 0.0
        tail0 = knot[0] + np.outer(np.linspace(2.5, 0.0, 20, endpoint=False), d0)
        tail1 = knot[-1] + np.outer(np.linspace(0.0, 2.5, 21)[1:], d1)
        curve = np.concatenate([tail0, knot, tail1])
        out = _scaled(curve)
        out[:, 2] = (curve[:, 2] + 1.0) * 0.004
        return KnotSpec(name, (out,), 1)
    raise UnknownReferenceError(f"no built-in knot {name!r}; built-ins are {BUILTIN_KNOTS}")


BUILTIN_KNOTS = ("straight", "twist2", "overhand")


def resolve_knot(knot: str | KnotSpec, seed: int = 0) -> KnotSpec:
    """A knot by catalogue name (``knotgraph.catalog``), built-in name, or as given.

    A name in both (``"overhand"``) means the catalogue's knot; :func:`builtin_knot` gives the
    built-in scene.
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
        [np.asarray(c, dtype=float) for c in entry.curves(variant="loose", seed=seed)]
    )
    return KnotSpec(knot, curves, int(getattr(entry, "tier", 1)))


@dataclass
class EpisodeResult:
    """The outcome of one closed-loop episode."""

    knot: str
    seed: int
    planner: str
    colours: tuple[str, ...]
    success: bool
    failure_mode: str | None
    reidemeister_actions: int = 0
    disentangling_actions: int = 0
    """Node Deletions and Cable Extractions (the paper's disentangling actions)."""
    recovery_actions: int = 0
    """Wedge recoveries and re-posings."""
    total_actions: int = 0
    budget: int = 20
    wall_time: float = 0.0
    sim_time: float = 0.0
    actions: list[dict[str, Any]] = field(default_factory=list)
    gif: str | None = None
    strip: str | None = None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)


def _colours_for(setting: str | Sequence[str], count: int) -> tuple[str, ...]:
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


def _jitter(curves: Sequence[FloatArray], rng: np.random.Generator) -> list[FloatArray]:
    """A random rotation about z (+-0.3 rad) and shift (+-1 cm) of the whole layout."""
    angle = float(rng.uniform(-0.3, 0.3))
    shift = rng.uniform(-0.01, 0.01, size=2)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return [np.asarray(cv, dtype=float) @ rot.T + np.array([*shift, 0.0]) for cv in curves]


class _Recorder:
    def __init__(self, scene: Scene, enabled: bool) -> None:
        self.scene = scene
        self.enabled = enabled
        self.frames: list[FloatArray] = []
        self.keyframes: list[FloatArray] = []

    def tick(self) -> None:
        if self.enabled:
            self.frames.append(self.scene.render(320, 240))

    def key(self) -> None:
        if self.enabled:
            img = self.scene.render(320, 240)
            self.frames.extend([img] * 3)
            self.keyframes.append(img)

    def save(self, directory: str, stem: str) -> tuple[str | None, str | None]:
        if not self.enabled or not self.frames:
            return None, None
        import imageio.v3 as iio

        os.makedirs(directory, exist_ok=True)
        gif = os.path.join(directory, f"{stem}.gif")
        iio.imwrite(gif, np.stack(self.frames), duration=80, loop=0)
        keys = self.keyframes[:12]
        per_row = 6
        rows = []
        for k in range(0, len(keys), per_row):
            row = keys[k : k + per_row]
            row += [np.full_like(keys[0], 255)] * (per_row - len(row))
            rows.append(np.concatenate(row, axis=1))
        strip = os.path.join(directory, f"{stem}.png")
        iio.imwrite(strip, np.concatenate(rows, axis=0))
        return gif, strip


def _outside(scene: Scene, margin: float) -> bool:
    ws = scene.workspace
    return any(ws.escaped(line[:, :2], margin) for line in scene.centrelines().values())


def _needs_repose(scene: Scene) -> bool:
    lines = list(scene.centrelines().values())
    if not lines:
        return False
    pts = np.concatenate(lines)[:, :2]
    cx, cy = scene.workspace.w_c
    far = float(np.hypot(*(pts.mean(axis=0) - np.array([cx, cy])))) > REPOSE_CENTROID
    return far or _outside(scene, REPOSE_OUTSIDE)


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


def _action_record(
    kind: str, report: ActionReport, config: Configuration | None = None, move: Any = None
) -> dict[str, Any]:
    """One action's record: timing, arm outcomes and, for planner moves, what was perceived
    before it (crossings, crossings the reduction keeps) and what was planned."""
    out: dict[str, Any] = {
        "kind": kind,
        "wall_time": round(report.wall_time, 4),
        "cpu_time": round(report.cpu_time, 4),
        "sim_time": round(report.sim_time, 4),
        "physics_steps": report.physics_steps,
        "timings": {k: round(v, 4) for k, v in report.timings.items()},
        "grasped": {s: a.grasped for s, a in report.arms.items()},
        "tension_stop": {s: a.tension_stop for s, a in report.arms.items()},
        "jaw_collision": report.jaw_collision,
        "guard_stop": report.guard_stop,
        "wedged": {s: a.wedged for s, a in report.arms.items()},
        "slipped": {s: a.slipped for s, a in report.arms.items()},
        "grasped_cable": {s: a.grasped_cable for s, a in report.arms.items()},
        "targets": {s: [round(v, 4) for v in a.target] for s, a in report.arms.items()},
    }
    if config is not None:
        out["crossings_before"] = config.crossing_count
        out["reduced_before"] = knotgraph.reduce(config).crossing_count
        out["cables_before"] = len(config.cables)
    if move is not None:
        out["move"] = move.model_dump(mode="json", exclude={"action"})
        planned = getattr(move, "action", None)
        if planned is not None:
            out["action"] = {
                side: [round(float(v), 4) for v in arm[:5]] + [bool(arm[5])]
                for side, arm in zip(("right", "left"), planned, strict=True)
            }
    return out


@dataclass(frozen=True)
class Decision:
    """What a policy decided the loop executes next: a move kind, its action, how to run it.

    Parameters
    ----------
    kind : str
        ``"reidemeister"``, ``"node_deletion"``, ``"cable_extraction"`` or ``"done"``.
    action : BimanualAction or None
        The action tuples (``None`` only for ``"done"``; otherwise the episode fails with
        ``"perception"``).
    refine : bool
        Apply the episode's grasp refiner to both arms' points.
    hold_top : (bool, bool)
        Per arm (right, left): refine towards the top pass (a Node Deletion's hold).
    idle : frozenset of str
        Arms that stay parked.
    cables : (str or None, str or None)
        Per arm: the cable its grasp or pin is meant for (refinement and jaws keep to it).
    pull_speed : float
        Speed (m/s) of the (dx, dy) motion.
    pull_guard : callable, optional
        ``pull_guard(image) -> bool``, called on a fresh rendering every
        :data:`~knotgraph_sim._primitives.GUARD_EVERY` metres of the pull; True stops the pull
        there (a perception check that the move is going wrong).
    config, move
        The perceived configuration and planned move, when the policy has them (recorded).
    info : dict
        Anything else to record with the action.
    """

    kind: str
    action: BimanualAction | None = None
    refine: bool = True
    hold_top: tuple[bool, bool] = (False, False)
    idle: frozenset[str] = frozenset()
    cables: tuple[str | None, str | None] = (None, None)
    pull_speed: float = PULL_SPEED
    pull_guard: Callable[[FloatArray], bool] | None = None
    config: Configuration | None = None
    move: Any = None
    info: dict[str, Any] = field(default_factory=dict)


Policy = Callable[[Scene, PlannerState], Decision]
"""``policy(scene, state) -> Decision``: what the closed loop does next.

A policy that must not see the simulator's ground truth reads only what it renders from `scene`
(``scene.render()``); the referee and the recovery triggers use the ground truth either way.
"""


def camera_guard(
    scene: Scene, guard: Callable[[FloatArray], bool] | None
) -> Callable[[], bool] | None:
    """The executor's pull guard for an image check: `guard` on a fresh rendering of `scene`."""
    if guard is None:
        return None
    return lambda: guard(scene.render())


def holds_top(move: Any) -> tuple[bool, bool]:
    """Per arm (right, left): whether it holds a Node Deletion's top pass (its zero-motion
    grasp); ``(False, False)`` for every other move."""
    action = getattr(move, "action", None)
    if not isinstance(move, NodeDeletion) or action is None:
        return (False, False)
    return (
        action.right.dx == 0 and action.right.dy == 0,
        action.left.dx == 0 and action.left.dy == 0,
    )


def planner_decision(move: Any, config: Configuration | None = None) -> Decision:
    """The :class:`Decision` executing a planned knotgraph move as the simulator does.

    The arm with a zero-motion grasp in a Node Deletion holds the top pass; each arm keeps to the
    cable the move names; an extraction without a pin parks the left arm and drags at
    :data:`~knotgraph_sim._primitives.EXTRACT_SPEED`.
    """
    if isinstance(move, Done):
        return Decision("done", config=config, move=move)
    action = move.action
    return Decision(
        move.kind,
        action,
        hold_top=holds_top(move),
        idle=idle_arms(move),
        cables=arm_cables(move, action) if action is not None else (None, None),
        pull_speed=EXTRACT_SPEED if isinstance(move, CableExtraction) else PULL_SPEED,
        config=config,
        move=move,
    )


def planner_policy(
    perception: Perception | None = None, planner: Callable[..., Any] = plan_next_move
) -> Policy:
    """The policy that perceives a configuration and plans with a knotgraph planner.

    Parameters
    ----------
    perception : Perception, optional
        :class:`GroundTruthPerception` by default. A scene that cannot be read is read again
        after a short settle; a second failure raises (the episode ends with ``"perception"``).
    planner : callable
        ``planner(config, state=state) -> move``.

    Returns
    -------
    Policy
    """
    perceive = perception or GroundTruthPerception()

    def policy(scene: Scene, state: PlannerState) -> Decision:
        try:
            config = perceive.observe(scene)
        except KnotGraphError:
            scene.settle(max_time=0.3)
            config = perceive.observe(scene)
        return planner_decision(planner(config, state=state), config)

    return policy


def _advance(state: PlannerState, kind: str) -> PlannerState:
    """The planner state after a move of `kind` (as :meth:`PlannerState.advance`)."""
    return state.model_copy(
        update={
            "reidemeister_done": state.reidemeister_done or kind == "reidemeister",
            "moves": state.moves + 1,
            "node_deletions": state.node_deletions + (kind == "node_deletion"),
            "extractions": state.extractions + (kind == "cable_extraction"),
        }
    )


#: The kinds a :class:`Decision` may have.
DECISION_KINDS = ("reidemeister", "node_deletion", "cable_extraction", "done")
#: Most cables a scene holds (they are named ``"a"`` to ``"h"``).
MAX_CABLES = 8


class _PolicyFaultError(Exception):
    """A fault of the policy met while executing (its pull guard raised); see `__cause__`."""


def _fault(err: BaseException) -> str:
    """An exception as one line for an episode's note: its type and message."""
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text}"[:300]


def _count(value: object, name: str, *, optional: bool = False) -> None:
    """Check that an episode argument is a non-negative integer (or None, if `optional`)."""
    if optional and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < 0:
        raise InvalidActionError(
            f"run_episode: {name} must be a non-negative integer"
            f"{' or None' if optional else ''}, not {value!r:.100}"
        )


def _check_colours(colours: object) -> None:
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


def _check_spec(spec: KnotSpec) -> None:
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


def _decision_problem(decision: object) -> str | None:
    """What is wrong with a policy's return value, or None; the action's numbers, reach, arms
    and cables are checked by the executor (:func:`~knotgraph_sim._primitives.check_action`)."""
    if not isinstance(decision, Decision):
        return f"the policy returned {decision!r:.200}, not a Decision"
    if decision.kind not in DECISION_KINDS:
        return f"the policy returned a decision of unknown kind {decision.kind!r:.100}"
    if not isinstance(decision.refine, bool):
        return f"the decision's refine is {decision.refine!r:.100}, not a bool"
    if decision.pull_guard is not None and not callable(decision.pull_guard):
        return f"the decision's pull_guard {decision.pull_guard!r:.100} is not callable"
    if decision.config is not None and not isinstance(decision.config, Configuration):
        return f"the decision's config is {type(decision.config).__name__}, not a Configuration"
    if decision.move is not None and not isinstance(decision.move, BaseModel):
        return f"the decision's move is {type(decision.move).__name__}, not a knotgraph move"
    if not isinstance(decision.info, dict):
        return f"the decision's info is {type(decision.info).__name__}, not a dict"
    return None


def _policy_guard(guard: Callable[[], bool] | None) -> Callable[[], bool] | None:
    """`guard`, with an exception it raises marked as the policy's (:class:`_PolicyFaultError`)."""
    if guard is None:
        return None

    def checked() -> bool:
        try:
            return bool(guard())
        except Exception as err:
            raise _PolicyFaultError("the decision's pull guard raised") from err

    return checked


def run_episode(
    knot: str | KnotSpec,
    *,
    perception: Perception | None = None,
    seed: int = 0,
    budget: int | None = None,
    planner: Callable[..., Any] = plan_next_move,
    colours: str | Sequence[str] = "red-white",
    record: str | None = None,
    max_recoveries: int = 10,
    policy: Policy | None = None,
    refiner: GraspRefiner | None = loki_refine,
    policy_name: str | None = None,
) -> EpisodeResult:
    """Run one closed-loop disentangling episode in simulation.

    Every step: fail A if a cable left the workspace; wedge recovery for a wedged arm; re-pose
    when the cable mass nears the workspace limits (once between moves); ask the policy; stop
    on ``"done"`` (success when no cable is left in play) or when the budget is spent (C);
    execute the action; referee the termination area (D). Jaw collisions are B.

    Parameters
    ----------
    knot : str or KnotSpec
        A ``knotgraph.catalog`` knot name, a built-in test scene (``"straight"``, ``"twist2"``,
        ``"overhand"``), or explicit centrelines.
    perception : Perception, optional
        How the scene is read; :class:`GroundTruthPerception` by default.
    seed : int
        Seeds the catalogue variant and the layout's random rotation and shift.
    budget : int, optional
        Largest number of planner moves (Reidemeister, Node Deletion, Cable Extraction); by
        default 20 for Tier 1 and 30 for Tiers 2 and 3.
    planner : callable
        ``planner(config, state=state) -> move``: :func:`knotgraph.plan_next_move` (IRON-MAN)
        or :func:`knotgraph.plan_next_move_hulk`.
    colours : str or sequence of str
        ``"red-white"``, ``"white-white"`` or explicit per-cable colours (cycled).
    record : str, optional
        A directory: save the episode as a GIF and a PNG strip of key frames there.
    max_recoveries : int
        Stop (failure C) after this many recovery actions.
    policy : Policy, optional
        Decides every move instead of ``planner_policy(perception, planner)`` (then
        `perception` and `planner` are not used).
    refiner : GraspRefiner or None
        Refines grasp and pin points where a decision asks for it (:func:`loki_refine` on the
        simulator's centrelines by default); ``None``: never.
    policy_name : str, optional
        Stored as the result's ``planner`` (default: the planner's name).

    Returns
    -------
    EpisodeResult
        Success means every cable reached the termination area disentangled and the policy then
        said ``"done"``; a policy saying ``"done"`` earlier fails with ``"early-done"``. A fault
        of the policy, its perception or the physics ends the episode with failure
        ``"perception"``, ``"policy"`` or ``"sim"`` (see the module docs), the actions so far
        kept.

    Raises
    ------
    knotgraph.exceptions.InvalidActionError
        Before the episode starts, for an argument out of range: a negative or non-integer
        `seed`, `budget` or `max_recoveries`, an unknown colour, a malformed :class:`KnotSpec`
        (no curve, over :data:`MAX_CABLES`, not finite (N, 3) polylines).
    knotgraph.exceptions.UnknownReferenceError
        Before the episode starts, for a knot name that is neither a catalogue knot nor a
        built-in scene.
    """
    t_start = time.perf_counter()
    _count(seed, "seed")
    _count(budget, "budget", optional=True)
    _count(max_recoveries, "max_recoveries")
    _check_colours(colours)
    if not isinstance(knot, str | KnotSpec):
        raise InvalidActionError(
            f"run_episode: knot must be a name or a KnotSpec, not {type(knot).__name__}"
        )
    spec = resolve_knot(knot, seed)
    _check_spec(spec)
    rng = np.random.default_rng(seed)
    cols = _colours_for(colours, len(spec.curves))
    limit = budget if budget is not None else BUDGETS.get(spec.tier, 30)
    decide = policy or planner_policy(perception, planner)
    name = policy_name if policy_name is not None else str(getattr(planner, "__name__", "planner"))
    result = EpisodeResult(spec.name, int(seed), name, cols, False, None, budget=limit)
    scene: Scene | None = None
    try:
        rec: _Recorder | None = None
        try:
            scene = Scene()
            rec = _Recorder(scene, record is not None)
            _episode_loop(scene, spec, rng, cols, result, decide, refiner, rec, max_recoveries)
        except Exception as err:  # the physics or the executor: a reported failure, record kept
            result.success = False
            result.failure_mode = "sim"
            result.note = _fault(err)
        result.total_actions = (
            result.reidemeister_actions + result.disentangling_actions + result.recovery_actions
        )
        if scene is not None:
            result.sim_time = scene.steps * scene.physics.time_step
        if record is not None and rec is not None:
            stem = f"{spec.name}-{name}-seed{seed}"
            result.gif, result.strip = rec.save(record, stem)
    finally:
        if scene is not None:
            scene.close()
    result.wall_time = time.perf_counter() - t_start
    _log.info(
        "episode %s seed %d: %s%s after %d actions, %.1f s",
        spec.name,
        seed,
        "success" if result.success else "failure ",
        "" if result.success else str(result.failure_mode),
        result.total_actions,
        result.wall_time,
    )
    return result


def _episode_loop(
    scene: Scene,
    spec: KnotSpec,
    rng: np.random.Generator,
    cols: tuple[str, ...],
    result: EpisodeResult,
    decide: Policy,
    refiner: GraspRefiner | None,
    rec: _Recorder,
    max_recoveries: int,
) -> None:
    """The body of :func:`run_episode`: lay the knot, then loop until the episode ends.

    Faults of the policy end the loop with failure ``"policy"`` or ``"perception"``; an
    exception from anything else (the physics) escapes to :func:`run_episode`.
    """
    limit = result.budget
    scene.lay_curves(_jitter(spec.curves, rng), list(cols))
    robot = Robot(scene)
    executor = Executor(scene, robot, on_tick=rec.tick if rec.enabled else None)
    rec.key()
    state = PlannerState(termination_point=scene.workspace.p_term)
    repose_streak = 0

    def recovered(kind: str, rep: ActionReport) -> bool:
        """Count and record a recovery action; True (failure B) if the jaws collided."""
        result.recovery_actions += 1
        result.actions.append(_action_record(kind, rep))
        _log.info("action %d: %s (recovery)", len(result.actions), kind.replace("_", " "))
        rec.key()
        if rep.jaw_collision:
            result.failure_mode = "B"
        return rep.jaw_collision

    while True:
        if _outside(scene, ESCAPE_MARGIN):
            result.failure_mode = "A"
            break
        for side in executor.wedged_arms:
            if recovered("wedge_recovery", executor.wedge_recovery(side)):
                break
        if result.failure_mode is not None:
            break
        if result.recovery_actions > max_recoveries:
            result.failure_mode = "C"
            result.note = "recovery limit"
            break
        if state.reidemeister_done and repose_streak == 0 and _needs_repose(scene):
            repose_streak = 1
            if recovered("repose", executor.repose()):
                break
            continue
        try:
            decision = decide(scene, state)
        except KnotGraphError as err:
            result.failure_mode = "perception"
            result.note = str(err)[:300]
            break
        except Exception as err:  # any other fault of the policy: reported, not raised
            result.failure_mode = "policy"
            result.note = _fault(err)
            break
        problem = _decision_problem(decision)
        if problem is not None:
            result.failure_mode = "policy"
            result.note = problem[:300]
            break
        if decision.kind == "done":
            result.success = not any(not cb.extracted for cb in scene.cables)
            if not result.success:
                result.failure_mode = "early-done"
            break
        if result.reidemeister_actions + result.disentangling_actions >= limit:
            result.failure_mode = "C"
            break
        action = decision.action
        if action is None:
            result.failure_mode = "perception"
            result.note = f"{decision.kind} without an action tuple"
            break
        try:
            rep = executor.execute(
                action,
                refine=refiner if decision.refine and refiner is not None else False,
                hold_top=decision.hold_top,
                cables=decision.cables,
                pull_speed=decision.pull_speed,
                idle=decision.idle,
                pull_guard=_policy_guard(camera_guard(scene, decision.pull_guard)),
            )
        except InvalidActionError as err:  # refused before anything moved
            result.failure_mode = "policy"
            result.note = _fault(err)
            break
        except _PolicyFaultError as err:
            result.failure_mode = "policy"
            result.note = f"{err}: {_fault(err.__cause__ or err)}"[:300]
            break
        state = _advance(state, decision.kind)
        repose_streak = 0
        if decision.kind == "reidemeister":
            result.reidemeister_actions += 1
        else:
            result.disentangling_actions += 1
        record_ = _action_record(decision.kind, rep, decision.config, decision.move)
        record_["executed"] = {
            side: [round(float(v), 4) for v in arm[:5]]
            for side, arm in zip(("right", "left"), action, strict=True)
        }
        if decision.info:
            record_["info"] = decision.info
        result.actions.append(record_)
        rec.key()
        if rep.jaw_collision:
            result.failure_mode = "B"
            break
        dropped = referee_extractions(scene)
        _log.info(
            "action %d: %s (%d of %d moves), %d of %d cables extracted",
            len(result.actions),
            decision.kind.replace("_", " "),
            result.reidemeister_actions + result.disentangling_actions,
            limit,
            sum(cb.extracted for cb in scene.cables),
            len(scene.cables),
        )
        if dropped:
            result.failure_mode = "D"
            break


def referee_extractions(scene: Scene) -> bool:
    """Mark cables lying in the termination area extracted; True if one was dropped entangled.

    A cable counts as dropped there when at least 70% of it lies in the area (1 cm margin).
    Failure D: a dropped cable still holds a knot, crosses a cable left in the workspace, or
    pulled another cable (over 30% of it) into the area with it.

    Parameters
    ----------
    scene : Scene
        The scene, after an action.

    Returns
    -------
    bool
        Whether a cable was dropped entangled (failure D).
    """
    ws = scene.workspace
    failed = False
    for cable in scene.cables:
        if cable.extracted:
            continue
        line = scene.centreline(cable)
        if ws.in_bounds(line[:, :2], area=ws.term_area, margin=0.01).mean() < 0.7:
            continue  # the pull did not get it there; it is still in play
        scene.retire(cable)
        if _self_entangled(line):
            failed = True
        for other in scene.cables:
            if other.extracted:
                continue
            oline = scene.centreline(other)
            dragged = ws.in_bounds(oline[:, :2], area=ws.term_area, margin=0.0).mean() > 0.3
            if dragged or _crosses(line, oline):
                failed = True
    return failed


def _self_entangled(line: FloatArray) -> bool:
    """Whether a dropped cable still holds a knot: exact crossings (no merging), then the
    reduction; any crossing the reduction keeps means it was dropped entangled."""
    try:
        config = knotgraph.from_polylines([line], merge_radius=0.0)
    except KnotGraphError:
        return True
    return knotgraph.reduce(config).crossing_count > 0


def demo_episode(output_dir: str, *, knot: str | None = None, seed: int = 0) -> str:
    """Run one short recorded episode and return the path of its GIF.

    Raises :class:`~knotgraph.exceptions.SimulationError` when the episode recorded no frame
    (it failed before the robot was in place).

    Uses a Tier 1 catalogue knot when ``knotgraph.catalog`` is available, else the built-in
    two-cable twist. The PNG strip of key frames is written beside the GIF. See
    :func:`run_demo_episode` for the whole result (whether the episode succeeded).
    """
    return str(run_demo_episode(output_dir, knot=knot, seed=seed).gif)


def run_demo_episode(output_dir: str, *, knot: str | None = None, seed: int = 0) -> EpisodeResult:
    """Run one short recorded episode (12 moves at most) of `knot`; return its result.

    Parameters
    ----------
    output_dir : str
        Where the GIF and the PNG strip of key frames are written.
    knot : str, optional
        A catalogue knot or built-in scene; by default the first Tier 1 catalogue knot (the
        built-in two-cable twist without the catalogue).
    seed : int
        The episode's seed.

    Returns
    -------
    EpisodeResult
        With ``gif`` and ``strip`` set. Each action is logged at INFO as it ends (logger
        ``knotgraph_sim._episode``), which the ``knotgraph demo`` command shows as progress.

    Raises
    ------
    knotgraph.exceptions.SimulationError
        When the episode recorded no frame (it failed before the robot was in place).
    """
    name = knot
    if name is None:
        name = "twist2"
        try:
            from knotgraph import catalog  # type: ignore[attr-defined,unused-ignore]

            tier1 = [k for k in catalog.list_knots() if catalog.get(k).tier == 1]
            if tier1:
                name = tier1[0]
        except ImportError:
            pass
    result = run_episode(name, seed=seed, record=output_dir, budget=12)
    if result.gif is None:
        raise SimulationError(
            f"the demo episode of {name!r} recorded nothing ({result.failure_mode}: {result.note})"
        )
    return result
