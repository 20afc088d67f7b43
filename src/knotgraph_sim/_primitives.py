"""Executing bilateral action tuples on the simulated robot, LOKI refinement and recovery moves.

An :class:`~knotgraph.ArmAction` ``(x, y, theta, dx, dy, grasp)`` runs in phases, both arms at
the same time: approach above (x, y) with jaw angle theta, descend onto the cable (to the named
cable's own strand), close (a grasp attaches to the cable link between the closing jaws, and
pinches any other strand between them too: a wedge; with nothing between them it misses) or
press with open jaws (a soft pin, force-bounded so cable can slip), lift grasping arms that
move, move by (dx, dy), lower, release, retreat home, then let the cable settle. Every tick a
grasping arm reads the tension it feels (:attr:`~knotgraph_sim.PhysicsParams.axial_stiffness`
times the strain of the grasped cable on the grasp's loaded side): it stops above
:attr:`~knotgraph_sim.PhysicsParams.tension_stop` and its grasp slips above
:attr:`~knotgraph_sim.PhysicsParams.grasp_max_force` (defaults 0.3 N and 1 N; the former lag
rule with ``tension_stop=None``). Where :attr:`~knotgraph_sim.PhysicsParams.jaw_collisions` is
on (the default) the jaws push the cables they meet on the way.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import pybullet as p

from knotgraph import ArmAction, BimanualAction, Bounds
from knotgraph._geometry import jaw_angle
from knotgraph._numeric import norm
from knotgraph.exceptions import InvalidActionError
from knotgraph_sim._geometry import FloatArray, planar_feet, polyline_arc
from knotgraph_sim._robot import JAW_OPEN, PARKED_JAW, Robot
from knotgraph_sim._scene import CABLE_RADIUS, PhysicsParams, Scene

__all__ = [
    "ActionReport",
    "ArmReport",
    "ExecutionPlan",
    "Executor",
    "GraspRefiner",
    "check_action",
    "loki_refine",
]

TICK_STEPS = 4
"""Physics steps per control tick (60 Hz control at 240 Hz physics)."""
TRAVEL_HEIGHT = 0.03
LIFT = 0.012
TRAVEL_SPEED = 0.15
PULL_SPEED = 0.09
"""Speed (m/s) of a Reidemeister or Node Deletion pull (the (dx, dy) motion)."""
EXTRACT_SPEED = 0.16
LIFT_SPEED = 0.12
"""Speed (m/s) of the 12 mm lift before the (dx, dy) motion and of the lowering after it."""
SETTLE_TIME = 1.0
"""Longest post-action settle (s, simulated); it ends earlier once the cables are at rest."""
"""Drag speed (m/s) of Cable Extraction: the cable is free by then, and the drag is long."""
JAW_REACH = 0.004
"""A link whose centre is this close (in the plane) to the closing jaws is touched and grasped."""
PIN_RADIUS = 0.005
PIN_FORCE = 0.35
"""Per-link force bound (N) of a soft pin: pressing with about 0.6 N at friction 0.6."""
PIN_SLIP = 0.0015
GRASP_FORCE = PhysicsParams.grasp_max_force
"""Today's grasp force limit (N), the default of :attr:`PhysicsParams.grasp_max_force`."""
TENSION_LAG = 0.008
"""A pulling arm stops where its grasped link trails the jaws by more than this (m)."""
SLIP_LAG = 0.025
"""Today's slip rule (``PhysicsParams.grasp_slip_lag = None``): a grasp slips where the grasped
link's centre is farther than this (m) from the jaws' tip."""
LOKI_RADIUS = 0.012
END_INSET = 0.005
GUARD_EVERY = 0.02
"""Metres of pull between two calls of an action's pull guard (see :meth:`Executor.execute`)."""
MIN_PULL_SPEED = 0.01
MAX_PULL_SPEED = 0.5
"""The range (m/s) of an action's pull speed: slower would take minutes of simulation per
action, faster tears the cable apart (see :func:`check_action`)."""
SIDES = ("right", "left")


def _bad(message: str) -> InvalidActionError:
    return InvalidActionError(message)


def check_action(
    action: object,
    reach: Bounds,
    *,
    idle: object = frozenset(),
    cables: object = (None, None),
    cable_names: Sequence[str] = (),
    pull_speed: object = PULL_SPEED,
    hold_arm: object = None,
) -> None:
    """Check that the robot can run `action` as asked, before anything moves.

    Both arms need finite ``x, y, theta, dx, dy`` and a boolean ``grasp``; every arm that is not
    idle needs its target ``(x, y)`` and its motion's end ``(x + dx, y + dy)`` inside `reach`
    (the stage: the arms cannot work beyond it, and a target metres away would cost minutes of
    simulated travel). Targets are never clamped: an action out of reach is refused.

    Parameters
    ----------
    action : BimanualAction
        The action to check.
    reach : Bounds
        The region the tool tips may work in (:attr:`Workspace.stage`).
    idle : set of str
        Arms that stay parked (their targets are not checked against `reach`).
    cables : (str or None, str or None)
        Per arm, the cable meant; each must be None or one of `cable_names`.
    cable_names : sequence of str
        The scene's cables.
    pull_speed : float
        Must lie in [:data:`MIN_PULL_SPEED`, :data:`MAX_PULL_SPEED`].
    hold_arm : {"right", "left"} or None
        The arm that holds (its refinement prefers the top pass), if any.

    Raises
    ------
    knotgraph.exceptions.InvalidActionError
        Naming the arm and the field that is wrong.
    """
    if not isinstance(action, tuple) or len(action) != 2:
        raise _bad(f"an action must be a BimanualAction (right, left), not {action!r:.200}")
    if not isinstance(idle, (set, frozenset)) or not set(idle) <= set(SIDES):
        raise _bad(f"idle must be a set of arms from {SIDES}, not {idle!r:.200}")
    if not isinstance(cables, tuple) or len(cables) != 2:
        raise _bad(f"cables must be a pair (right, left), not {cables!r:.200}")
    if hold_arm is not None and hold_arm not in SIDES:
        raise _bad(f"hold_arm must be None or one of {SIDES}, not {hold_arm!r:.200}")
    names = set(cable_names)
    for side, cable in zip(SIDES, cables, strict=True):
        if cable is not None and (not isinstance(cable, str) or cable not in names):
            raise _bad(
                f"the {side} arm is meant for cable {cable!r:.200}, which is not in the scene "
                f"(its cables: {sorted(names)})"
            )
    if (
        not isinstance(pull_speed, (int, float, np.integer, np.floating))
        or isinstance(pull_speed, (bool, np.bool_))
        or not MIN_PULL_SPEED <= pull_speed <= MAX_PULL_SPEED
    ):
        raise _bad(
            f"pull speed {pull_speed!r:.200} is outside [{MIN_PULL_SPEED}, {MAX_PULL_SPEED}] m/s"
        )
    for side, arm in zip(SIDES, action, strict=True):
        _check_arm(side, arm, reach, reaching=side not in idle)


def _check_arm(side: str, arm: object, reach: Bounds, *, reaching: bool) -> None:
    """One arm's part of :func:`check_action`: finite numbers, a bool grasp and, when
    `reaching`, its target and motion's end inside `reach`."""
    if not isinstance(arm, tuple) or len(arm) != 6:
        raise _bad(
            f"the {side} arm's action must be an ArmAction (x, y, theta, dx, dy, grasp), "
            f"not {arm!r:.200}"
        )
    for field_name, value in zip(("x", "y", "theta", "dx", "dy"), arm[:5], strict=True):
        if (
            not isinstance(value, (int, float, np.integer, np.floating))
            or isinstance(value, (bool, np.bool_))
            or not math.isfinite(float(value))
        ):
            raise _bad(f"the {side} arm's {field_name} is {value!r:.200}, not a finite number")
    if not isinstance(arm[5], (bool, np.bool_)):
        raise _bad(f"the {side} arm's grasp is {arm[5]!r:.200}, not a bool")
    if not reaching:
        return
    x, y, dx, dy = (float(v) for v in (arm[0], arm[1], arm[3], arm[4]))
    for what, (px, py) in (("target", (x, y)), ("motion's end", (x + dx, y + dy))):
        if not (reach.xmin <= px <= reach.xmax and reach.ymin <= py <= reach.ymax):
            raise _bad(
                f"the {side} arm's {what} ({px:.6g}, {py:.6g}) m is outside the arms' reach "
                f"x in [{reach.xmin}, {reach.xmax}], y in [{reach.ymin}, {reach.ymax}]"
            )


@dataclass
class ArmReport:
    """What one arm did during an action."""

    side: str
    mode: str
    """``"grasp"``, ``"pin"`` or ``"idle"``."""
    target: tuple[float, float]
    grasped: bool = False
    grasped_cable: str | None = None
    grasped_link: int | None = None
    """Index (from end 0) of the grasped link in its cable."""
    wedged: bool = False
    tension_stop: bool = False
    slipped: bool = False
    wedge_slipped: bool = False
    """A strand pinched between the jaws slipped out past the grasp's force."""
    max_tension: float = 0.0
    reach_error: float = 0.0


@dataclass
class ActionReport:
    """What executing one bilateral action did, and how long it took."""

    arms: dict[str, ArmReport]
    jaw_collision: bool = False
    min_jaw_clearance: float = math.inf
    sim_time: float = 0.0
    wall_time: float = 0.0
    cpu_time: float = 0.0
    """CPU seconds of this process (wall time minus waiting for a shared machine's cores)."""
    physics_steps: int = 0
    timings: dict[str, float] = field(default_factory=dict)
    guard_stop: bool = False
    """The pull guard stopped the (dx, dy) motion before its end."""


class GraspRefiner(Protocol):
    """Refines one arm's grasp or pin point on the scene before the jaws go down.

    :func:`loki_refine` is the default (on the simulator's centrelines); a refiner must return
    the action unchanged where it has nothing better.
    """

    def __call__(
        self,
        scene: Scene,
        action: ArmAction,
        *,
        prefer_top: bool = False,
        cable: str | None = None,
    ) -> ArmAction:
        """Return the refined action (same motion and grasp flag)."""
        ...


def _cable_points(scene: Scene) -> list[tuple[str, FloatArray]]:
    return [(name, line) for name, line in scene.centrelines().items()]


def loki_refine(
    scene: Scene, action: ArmAction, *, prefer_top: bool = False, cable: str | None = None
) -> ArmAction:
    """LOKI-style geometric grasp refinement: centre on the cable, jaws perpendicular to it.

    The grasp point moves to the nearest point of a cable centreline within
    :data:`LOKI_RADIUS` (kept :data:`END_INSET` in from a cable end, so an endpoint grasp closes
    on cable, not past its tip); with `prefer_top`, among the points within one diameter the
    highest wins (the top pass of a crossing). Theta becomes perpendicular to the cable there.
    With `cable`, only that cable's centreline counts (the cable the move names: at a crossing
    the nearest centreline is often another cable's). Without a cable in reach the action is
    returned unchanged.
    """
    target = np.array([action.x, action.y])
    best: tuple[float, float, FloatArray, FloatArray] | None = None
    candidates: list[tuple[float, float, FloatArray, FloatArray]] = []
    for name, line in _cable_points(scene):
        if cable is not None and name != cable:
            continue
        seg, lengths, arc = polyline_arc(line)
        a = line[:-1, :2]
        d = seg[:, :2]
        t = planar_feet(target, a, d)
        s = np.clip(arc[:-1] + t * lengths, END_INSET, arc[-1] - END_INSET)
        for k in range(len(seg)):
            sk = float(s[k])
            i = int(np.clip(np.searchsorted(arc, sk) - 1, 0, len(seg) - 1))
            u = (sk - arc[i]) / max(lengths[i], 1e-12)
            point = line[i] + u * seg[i]
            dist = norm(point[:2] - target)
            if dist <= LOKI_RADIUS:
                candidates.append((dist, float(point[2]), point, seg[i]))
    if not candidates:
        return action
    if prefer_top:
        nearest = min(c[0] for c in candidates)
        near = [c for c in candidates if c[0] <= nearest + 2 * CABLE_RADIUS]
        best = max(near, key=lambda c: c[1])
    else:
        best = min(candidates, key=lambda c: c[0])
    _, _, point, tangent = best
    theta = jaw_angle((float(tangent[0]), float(tangent[1])))
    return action._replace(x=float(point[0]), y=float(point[1]), theta=theta)


@dataclass(frozen=True)
class ExecutionPlan:
    """How the robot runs one bilateral action: the one argument of :meth:`Executor.execute`.

    :meth:`knotgraph_sim.Decision.plan` builds it from a policy's decision.

    Parameters
    ----------
    action : BimanualAction
        The right and left arm actions.
    refiner : GraspRefiner or None
        Refines each grasp or pin point first (:func:`loki_refine` by default); ``None``: the
        points are used as given.
    hold_arm : {"right", "left"} or None
        The arm that holds (a Node Deletion's hold): its refinement prefers the top pass.
    idle : frozenset of str
        Arms (``"right"``, ``"left"``) that stay parked and ignore their action.
    cables : (str or None, str or None)
        Per arm (right, left): the cable its grasp or pin is meant for; refinement and the
        closing jaws then keep to that cable.
    pull_speed : float
        Speed (m/s) of the (dx, dy) motion.
    pull_guard : callable, optional
        Called every :data:`GUARD_EVERY` metres of the (dx, dy) motion; when it returns True the
        motion stops there and the action ends as usual (lower, release, retreat), with
        ``guard_stop`` set in the report. A perception check that the pull is going wrong.

    Examples
    --------
    >>> from knotgraph import ArmAction, BimanualAction
    >>> arm = ArmAction(0.0, 0.0, 0.0, 0.02, 0.0, True)
    >>> ExecutionPlan(BimanualAction(arm, arm), refiner=None, idle=frozenset({"left"})).idle
    frozenset({'left'})
    """

    action: BimanualAction
    refiner: GraspRefiner | None = loki_refine
    hold_arm: str | None = None
    idle: frozenset[str] = frozenset()
    cables: tuple[str | None, str | None] = (None, None)
    pull_speed: float = PULL_SPEED
    pull_guard: Callable[[], bool] | None = None

    def __repr__(self) -> str:
        moving = [s for s, a in zip(SIDES, self.action, strict=True) if s not in self.idle]
        return (
            f"ExecutionPlan(arms={moving}, hold_arm={self.hold_arm!r}, cables={self.cables!r}, "
            f"pull_speed={self.pull_speed!r})"
        )


@dataclass
class Executor:
    """Runs bilateral actions on a scene's robot.

    Parameters
    ----------
    scene : Scene
        The physics scene.
    robot : Robot
        The two arms and their tool tips.
    on_tick : callable, optional
        Called every `tick_every` control ticks (for recording frames).
    """

    scene: Scene
    robot: Robot
    on_tick: Callable[[], None] | None = None
    tick_every: int = 6
    _ticks: int = 0
    _wedged: dict[str, list[tuple[int, int]]] = field(default_factory=dict)
    """Per arm: the (constraint, link) of each strand pinched between its closed jaws."""
    _pin_cable: dict[str, str | None] = field(default_factory=dict)

    # -- low-level motion -----------------------------------------------------------------

    def _tick(self, physics: bool, report: ActionReport) -> None:
        clearance = self.robot.jaw_clearance()
        report.min_jaw_clearance = min(report.min_jaw_clearance, clearance)
        if clearance < 0.0:
            report.jaw_collision = True
        if physics:
            self.scene.step(TICK_STEPS)
            report.physics_steps += TICK_STEPS
            report.sim_time += TICK_STEPS * self.scene.physics.time_step
            if self._wedged:
                self._wedges_slip(report)
        self._ticks += 1
        if self.on_tick is not None and self._ticks % self.tick_every == 0:
            self.on_tick()

    def _move(
        self,
        goals: dict[str, tuple[FloatArray, float]],
        speed: float,
        report: ActionReport,
        *,
        physics: bool,
        watch: dict[str, str] | None = None,
        guard: Callable[[], bool] | None = None,
        holds: frozenset[str] = frozenset(),
    ) -> None:
        """Move the named tips in straight lines to their goals at `speed`, simultaneously.

        `guard` is called every :data:`GUARD_EVERY` metres; when it returns True every tip stops
        where it is (``report.guard_stop``). A watched grasp that feels the tension stop stops
        its own tip; where that grasp is one of the `holds` (arms that grasp and do not move),
        every tip stops: the pull is stretching the held cable through the knot, going on would
        stretch it until the hold slips, and a hold letting go of a stretched chain at once
        whips it through the other strands (``benchmarks/SIM_RESULTS.md``).
        """
        starts = {side: self.robot.tips[side].pose()[0] for side in goals}
        dist = max(norm(goals[s][0] - starts[s]) for s in goals)
        dt = TICK_STEPS * self.scene.physics.time_step
        ticks = max(1, math.ceil(dist / speed / dt))
        guard_ticks = max(1, round(GUARD_EVERY / speed / dt))
        stopped: dict[str, FloatArray] = {}
        for k in range(1, ticks + 1):
            f = k / ticks
            for side, (goal, theta) in goals.items():
                where = stopped.get(side)
                if where is None:
                    where = starts[side] + f * (goal - starts[side])
                err = self.robot.command(side, where, theta)
                report.arms[side].reach_error = max(report.arms[side].reach_error, err)
                # A soft pin holds once the open jaws are down (the pin's first update is in
                # _grasp_and_pull): pinned on the way down, each link under the travelling
                # tool slipped at once and was never pinned again that action.
                if physics and report.arms[side].mode == "pin":
                    self._update_pin(side)
            self._tick(physics, report)
            if physics and watch:
                for side in watch:
                    tip = self.robot.tips[side]
                    lag = tip.grasp_lag()
                    tension = self._tension(side)
                    report.arms[side].max_tension = max(report.arms[side].max_tension, tension)
                    if self._slips(side, lag, tension):
                        tip.release()
                        report.arms[side].slipped = True
                        report.arms[side].grasped = False
                    elif self._taut(lag, tension) and side not in stopped:
                        report.arms[side].tension_stop = True
                        for s in goals if side in holds else (side,):
                            stopped.setdefault(s, self.robot.tips[s].pose()[0])
            if report.jaw_collision:
                return
            if guard is not None and k % guard_ticks == 0 and k < ticks and guard():
                report.guard_stop = True
                return

    def _wedges_slip(self, report: ActionReport) -> None:
        """Let go of every pinched strand whose tension exceeds the grasp's force (a pinch
        holds no better than a grasp; dragging a wedged strand on would stretch its cable
        without bound), noting it in that arm's ``wedge_slipped``."""
        limit = self.scene.physics.grasp_max_force
        for side, caught in self._wedged.items():
            slipped = [(c, k) for c, k in caught if self._tension_at(k, both_sides=True) > limit]
            for cid, link in slipped:
                p.removeConstraint(cid, physicsClientId=self.scene.client)
                caught.remove((cid, link))
                if side in report.arms:
                    report.arms[side].wedge_slipped = True

    def _tension(self, side: str) -> float:
        """The tension (N) `side`'s jaws feel at their grasp (:meth:`_tension_at`); 0 without
        a grasp."""
        grasp = self.robot.tips[side].grasp
        return 0.0 if grasp is None else self._tension_at(grasp[1])

    def _tension_at(self, link: int, both_sides: bool = False) -> float:
        """The tension (N) at cable link `link`: the strain of its cable on the longer side of
        it (a grasp's tail beyond it is not pulled), or with `both_sides` on the more strained
        side (a pinched strand can be pulled either way), times the axial stiffness
        (:attr:`PhysicsParams.axial_stiffness`)."""
        cable = self.scene.owner(link)
        i = cable.links.index(link)
        sides = [(0, i + 1), (i, None)]
        if not both_sides:
            sides = [sides[0] if 2 * i >= len(cable.links) else sides[1]]
        strain = max(self.scene.strain(cable, start, stop) for start, stop in sides)
        return self.scene.physics.axial_stiffness * strain

    def _taut(self, lag: float, tension: float) -> bool:
        """Whether a pulling arm stops for tension (see :attr:`PhysicsParams.tension_stop`)."""
        stop = self.scene.physics.tension_stop
        return lag > TENSION_LAG if stop is None else tension > stop

    def _slips(self, side: str, lag: float, tension: float = 0.0) -> bool:
        """Whether `side`'s grasp slips now (see :attr:`PhysicsParams.grasp_slip_lag` and
        :attr:`PhysicsParams.tension_stop`)."""
        tip = self.robot.tips[side]
        if tip.grasp is None:
            return False
        physics = self.scene.physics
        if physics.tension_stop is not None and tension > physics.grasp_max_force:
            return True
        slip_lag = physics.grasp_slip_lag
        if slip_lag is None:
            return lag > SLIP_LAG
        return tip.grasp_drift() > slip_lag

    def _update_pin(self, side: str) -> None:
        tip = self.robot.tips[side]
        pos, _ = tip.pose()
        near = self.robot.links_near(pos, PIN_RADIUS, pos[2] + 3 * CABLE_RADIUS)
        bodies = [body for _, body in near]
        name = self._pin_cable.get(side)
        if name is not None:
            # Only the cable meant to be pinned: the cable being extracted often runs right
            # past the pinned end, and pinning it too held it back until it tore apart.
            mine = set(self.scene.cable(name).links)
            bodies = [body for body in bodies if body in mine]
        other = self.robot.tips["left" if side == "right" else "right"].grasp
        if other is not None and name is not None and self.scene.owner(other[1]).name == name:
            # The paper's pin of the last cable's own other end: the open jaws only rest on it
            # (contact, no constraint), so the slack slides under them. A pin constraint held
            # the cable at the pulling arm's tension stop, move after move (failure C).
            bodies = []
        self.robot.hold_off(side, bodies)
        tip.update_pins(bodies, PIN_FORCE, PIN_SLIP)

    def _hold(self, seconds: float, report: ActionReport, *, pin: bool = True) -> None:
        """Let the physics run for `seconds` with the tools still, soft pins updated where
        `pin` (not after the jaws let go: a pin taken then went home with the tool)."""
        ticks = max(1, round(seconds / (TICK_STEPS * self.scene.physics.time_step)))
        for _ in range(ticks):
            for side in ("right", "left"):
                arm = report.arms.get(side)
                if pin and arm is not None and arm.mode == "pin":
                    self._update_pin(side)
            self._tick(True, report)

    def _touched(self, side: str) -> list[tuple[float, int]]:
        """The links `side`'s closing jaws take, as (height, body), highest first: those
        between the jaws (:meth:`Robot.between_jaws`) where the jaws are collision bodies, else
        (the former tools) those within :data:`JAW_REACH` of the tip in the plane."""
        if self.scene.physics.jaw_collisions:
            return self.robot.between_jaws(side)
        pos, _ = self.robot.tips[side].pose()
        return self.robot.links_near(pos, JAW_REACH, pos[2] + 2 * CABLE_RADIUS)

    def _close(self, side: str, report: ArmReport, cable: str | None = None) -> None:
        """Close the jaws: grasp the highest link between them (and note a wedge).

        With `cable`, a link of that cable wins when the jaws touch it (see :meth:`_aimed`).
        Nothing between the jaws: the grasp misses (``report.grasped`` stays False).
        """
        tip = self.robot.tips[side]
        touched = self._touched(side)
        self.robot.arm(side).set_jaw(0.0)
        if not touched:
            return
        cable_of = self.scene.owner
        if cable is not None:
            touched = self._aimed(side, touched, cable)
        top_z, body = touched[0]
        tip.attach(body, self.scene.physics.grasp_max_force)
        self.robot.hold_off(side, [b for _, b in touched])
        report.grasped = True
        cb = cable_of(body)
        report.grasped_cable = cb.name
        idx = cb.links.index(body)
        report.grasped_link = idx
        others = []
        boxed = self.scene.physics.jaw_collisions
        for z, other in touched[1:]:
            oc = cable_of(other)
            # The jaws' box holds only what they close on; the former reach, any strand near
            # the tip: only one side by side with the grasped link, not one underneath it.
            beside = boxed or abs(z - top_z) < CABLE_RADIUS
            if beside and (oc is not cb or abs(oc.links.index(other) - idx) > 3):
                others.append(other)
        if others:
            # The jaws closed on a second segment too: it is pinched between them (a wedge).
            report.wedged = True
            caught = []
            for other in others[:1]:
                helper = self.robot.tips[side]
                c = self.scene.client
                gp, go = helper.pose()
                lp = p.getBasePositionAndOrientation(other, physicsClientId=c)[0]
                inv_p, inv_o = p.invertTransform(gp.tolist(), go)
                local = p.multiplyTransforms(inv_p, inv_o, lp, [0, 0, 0, 1])[0]
                cid = p.createConstraint(
                    helper.body,
                    -1,
                    other,
                    -1,
                    p.JOINT_POINT2POINT,
                    [0, 0, 0],
                    local,
                    [0, 0, 0],
                    physicsClientId=c,
                )
                p.changeConstraint(
                    cid, maxForce=self.scene.physics.grasp_max_force, physicsClientId=c
                )
                caught.append((cid, other))
            self._wedged[side] = caught

    def _aimed(
        self, side: str, touched: list[tuple[float, int]], cable: str
    ) -> list[tuple[float, int]]:
        """`touched` with `cable`'s links first, the one whose axis passes nearest the jaws'
        centre in the plane first: the strand the jaws were sent to and went down to (as
        :meth:`_grasp_height`), not another strand of the same cable crossing the jaws' box
        above it at a self-crossing, which a Node Deletion's hold may already have in its
        jaws. A link the other arm holds comes last among them. The former tools
        (``jaw_collisions=False``) keep the highest of `cable`'s links first."""
        mine = [t for t in touched if self.scene.owner(t[1]).name == cable]
        if not mine or not self.scene.physics.jaw_collisions:
            return mine + [t for t in touched if t not in mine]
        links = self.scene.cable(cable).links
        _, gap = self._feet(self.robot.tips[side].pose()[0][:2], cable)
        held = self.robot.tips["left" if side == "right" else "right"].grasp
        held_link = None if held is None else held[1]
        mine.sort(key=lambda t: (t[1] == held_link, float(gap[links.index(t[1])])))
        return mine + [t for t in touched if t not in mine]

    # -- the action tuple -----------------------------------------------------------------

    def _checked_arms(self, plan: ExecutionPlan) -> dict[str, ArmAction]:
        """`plan`'s arm actions, refined where it asks, checked before and after refinement."""
        names = [cb.name for cb in self.scene.cables]

        def checked(act: object) -> None:
            check_action(
                act,
                self.scene.workspace.stage,
                idle=plan.idle,
                cables=plan.cables,
                cable_names=names,
                pull_speed=plan.pull_speed,
                hold_arm=plan.hold_arm,
            )

        checked(plan.action)
        arms = {"right": plan.action.right, "left": plan.action.left}
        if plan.refiner is not None:
            refine = plan.refiner
            arms = {
                side: refine(self.scene, a, prefer_top=side == plan.hold_arm, cable=name)
                for (side, a), name in zip(arms.items(), plan.cables, strict=True)
            }
            checked(BimanualAction(arms["right"], arms["left"]))
        return arms

    def execute(self, plan: ExecutionPlan) -> ActionReport:
        """Execute `plan`'s action (both arms at once) and return what happened.

        Parameters
        ----------
        plan : ExecutionPlan
            The action and how to run it (refiner, holding arm, idle arms, per-arm cables,
            pull speed, pull guard).

        Raises
        ------
        knotgraph.exceptions.InvalidActionError
            Before anything moves, where :func:`check_action` refuses the action (as given, or
            as refined): a non-finite number, a target out of reach, an unknown cable or arm, a
            pull speed out of range; or `plan` is not an :class:`ExecutionPlan`.
        """
        if not isinstance(plan, ExecutionPlan):
            raise _bad(f"Executor.execute takes an ExecutionPlan, not {plan!r:.200}")
        t0, c0 = time.perf_counter(), time.process_time()
        arms = self._checked_arms(plan)
        target_cable = dict(zip(SIDES, plan.cables, strict=True))
        self._pin_cable = target_cable
        arms = {side: a for side, a in arms.items() if side not in plan.idle}
        report = ActionReport(
            arms={
                side: ArmReport(side, "grasp" if a.grasp else "pin", (a.x, a.y))
                for side, a in arms.items()
            }
        )
        for side in plan.idle:
            report.arms[side] = ArmReport(side, "idle", (0.0, 0.0))
        timings: dict[str, float] = {}
        t = time.perf_counter()

        def mark(name: str, since: float) -> float:
            now = time.perf_counter()
            timings[name] = timings.get(name, 0.0) + now - since
            return now

        # Approach above the targets, then descend onto the cable (arms only: nothing touched).
        heights = {side: self._grasp_height(a, target_cable.get(side)) for side, a in arms.items()}
        self._approach(arms, heights, report)
        t = mark("approach", t)
        if not report.jaw_collision:
            self._grasp_and_pull(arms, heights, target_cable, plan, report)
            t = mark("pull", t)
        if report.jaw_collision:
            return self._finish(report, timings, t0, c0)
        self._release(arms, heights, report)
        t = mark("release", t)
        self.retreat(report)
        t = mark("retreat", t)
        self._settle(report)
        mark("settle", t)
        return self._finish(report, timings, t0, c0)

    def _grasp_height(self, action: ArmAction, cable: str | None) -> float:
        """The tool-tip height the jaws go down to for `action`: the top of the cables within
        :data:`JAW_REACH` of its point; where the jaws are collision bodies and `cable` is
        named, the height of that cable's axis under the point (the strand the jaws are
        centred on: jaws going for a strand under another push the upper one aside instead of
        closing above it). A pin presses on the stage."""
        xy = np.array([action.x, action.y])
        near = self.robot.links_near(xy, JAW_REACH, 1.0)
        if not (near and action.grasp):
            return CABLE_RADIUS
        if cable is not None and self.scene.physics.jaw_collisions:
            foot, gap = self._feet(xy, cable)
            i = int(np.argmin(gap))
            if float(gap[i]) <= JAW_REACH:
                return max(CABLE_RADIUS, float(foot[i, 2]))
        return near[0][0]

    def _feet(self, xy: FloatArray, cable: str) -> tuple[FloatArray, FloatArray]:
        """Per link of `cable`: the point of its axis nearest `xy` in the plane, (n, 3), and
        its distance from `xy` in the plane, (n,)."""
        a, b = self.scene.link_segments(self.scene.cable(cable))
        foot = a + planar_feet(xy, a[:, :2], b[:, :2] - a[:, :2])[:, None] * (b - a)
        return foot, np.linalg.norm(foot[:, :2] - xy[None], axis=1)

    def _grasp_and_pull(
        self,
        arms: dict[str, ArmAction],
        heights: dict[str, float],
        target_cable: dict[str, str | None],
        plan: ExecutionPlan,
        report: ActionReport,
    ) -> None:
        """Close (or pin), lift the grasping arms that will move, move everything by (dx, dy)."""
        for side, a in arms.items():
            if a.grasp:
                self._close(side, report.arms[side], target_cable.get(side))
            else:
                self._update_pin(side)
        self._hold(0.1, report)
        moving = {s for s, a in arms.items() if a.grasp and math.hypot(a.dx, a.dy) > 1e-6}
        lifted = {
            s: (np.array([a.x, a.y, heights[s] + (LIFT if s in moving else 0.0)]), a.theta)
            for s, a in arms.items()
        }
        watch = {s: "grasp" for s in arms if report.arms[s].grasped}
        holds = frozenset(s for s in watch if s not in moving)
        self._move(lifted, LIFT_SPEED, report, physics=True, watch=watch, holds=holds)
        if any(report.arms[s].tension_stop for s in holds):
            return  # the lift alone pulled the held cable taut: no pull
        goal = {s: (lifted[s][0] + np.array([a.dx, a.dy, 0.0]), a.theta) for s, a in arms.items()}
        guard = plan.pull_guard
        self._move(
            goal, plan.pull_speed, report, physics=True, watch=watch, guard=guard, holds=holds
        )

    def _release(
        self, arms: dict[str, ArmAction], heights: dict[str, float], report: ActionReport
    ) -> None:
        """Lower the tools where they are, onto what lies there (:meth:`_put_down_height`),
        open the jaws and let go."""
        lower = {}
        for s in arms:
            here = self.robot.tips[s].pose()[0]
            floor = self._put_down_height(s, heights[s])
            lower[s] = (np.array([here[0], here[1], floor]), arms[s].theta)
        self._move(lower, LIFT_SPEED, report, physics=True)
        for side in arms:
            self.robot.tips[side].release()
            self.robot.arm(side).set_jaw(JAW_OPEN)
        self._hold(0.05, report, pin=False)

    def _put_down_height(self, side: str, height: float) -> float:
        """How low `side`'s tool goes to put its grasped strand down: `height` (where it was
        grasped), or higher, so that no link of the carried strand (within 3 of the grasp) is
        pressed onto another strand under it: the strand keeps its hang from the tool as it
        goes down, so the tool stops where the lowest such link would rest a diameter above
        the link under it (never above where the tool is). A tool lowered to the grasp's
        height over another cable pressed the strand through it (HULK's figure-eight seed
        1002, in a re-posing), and one stopped on the strand under the jaws alone pressed a
        link two from the grasp through the cable's own strand beside them (HULK's
        three-cable carrick bend seed 5)."""
        tip = self.robot.tips[side]
        if tip.grasp is None:
            return height
        cable = self.scene.owner(tip.grasp[1])
        i = cable.links.index(tip.grasp[1])
        strand = range(max(0, i - 3), min(len(cable.links), i + 4))
        carried = {cable.links[k] for k in strand}
        centres = self.scene.link_frames(cable)[0]
        tool = float(tip.pose()[0][2])
        floor = height
        for k in strand:
            hang = tool - float(centres[k, 2])
            for z, body in self.robot.links_near(centres[k], 2 * CABLE_RADIUS, centres[k, 2]):
                if body not in carried:
                    floor = max(floor, z + 2 * CABLE_RADIUS + hang)
        return min(floor, max(tool, height))

    def _approach(
        self, arms: dict[str, ArmAction], heights: dict[str, float], report: ActionReport
    ) -> None:
        """Bring the tools above their targets and down onto the cable (kinematic, nothing
        touched yet), avoiding jaw collisions where moving one arm at a time does."""
        for side in arms:
            self.robot.arm(side).set_jaw(JAW_OPEN)
        above = {s: (np.array([a.x, a.y, TRAVEL_HEIGHT]), a.theta) for s, a in arms.items()}
        down = {s: (np.array([a.x, a.y, heights[s]]), a.theta) for s, a in arms.items()}
        self._kinematic_path([above, down], report)

    def _kinematic_path(
        self, stages: list[dict[str, tuple[FloatArray, float]]], report: ActionReport
    ) -> None:
        """Move the tools through `stages` of goals (no physics): both arms at once, or, where
        their straight paths would make the jaws collide, one arm after the other (either
        order). Only a collision every way is reported."""
        sides = tuple(stages[0])
        for side in sides:  # a tool travelling through the air holds no soft pin
            self.robot.tips[side].drop_pins()
        starts = {side: self.robot.tips[side].pose()[0] for side in sides}
        plans: list[tuple[tuple[str, ...], ...]] = [(sides,)]
        if len(sides) == 2:
            plans += [(("right",), ("left",)), (("left",), ("right",))]
        trial = ActionReport(arms=report.arms)
        for plan in plans:
            trial = ActionReport(arms=report.arms)
            for group in plan:
                for stage in stages:
                    self._move({s: stage[s] for s in group}, TRAVEL_SPEED, trial, physics=False)
                    if trial.jaw_collision:
                        break
                if trial.jaw_collision:
                    break
            if not trial.jaw_collision:
                report.min_jaw_clearance = min(report.min_jaw_clearance, trial.min_jaw_clearance)
                return
            for side, start in starts.items():  # back to where the tools were; try again
                self.robot.command(side, start, 0.0)
        report.min_jaw_clearance = min(report.min_jaw_clearance, trial.min_jaw_clearance)
        report.jaw_collision = True

    def retreat(self, report: ActionReport | None = None) -> None:
        """Raise both tools and take them home (kinematic; wedged cable comes along)."""
        rep = report or ActionReport(
            arms={s: ArmReport(s, "idle", (0.0, 0.0)) for s in ("right", "left")}
        )
        physics = bool(self._wedged)
        up = {}
        for side in ("right", "left"):
            pos, _ = self.robot.tips[side].pose()
            up[side] = (np.array([pos[0], pos[1], TRAVEL_HEIGHT]), 0.0)
        home = {side: (np.array(self.robot.arm(side).home), 0.0) for side in ("right", "left")}
        if physics:  # a wedged cable comes along: no retries
            self._move(up, TRAVEL_SPEED, rep, physics=True)
            self._move(home, TRAVEL_SPEED, rep, physics=True)
        else:
            self._kinematic_path([up, home], rep)
        for side in ("right", "left"):
            if not self._wedged.get(side):  # away from the cables: the jaws collide again
                self.robot.let_go(side)
                self.robot.arm(side).set_jaw(PARKED_JAW)

    def _settle(self, report: ActionReport) -> None:
        """Let the cables come to rest after an action (at most :data:`SETTLE_TIME`), counted
        in the report's physics steps and simulated time."""
        before = self.scene.steps
        self.scene.settle(max_time=SETTLE_TIME)
        steps = self.scene.steps - before
        report.physics_steps += steps
        report.sim_time += steps * self.scene.physics.time_step

    def _finish(
        self, report: ActionReport, timings: dict[str, float], t0: float, c0: float
    ) -> ActionReport:
        report.wall_time = time.perf_counter() - t0
        report.cpu_time = time.process_time() - c0
        report.timings = timings
        self._pin_cable = {}
        if report.jaw_collision:
            for side in ("right", "left"):
                self.robot.tips[side].release()
        return report

    # -- recovery -------------------------------------------------------------------------

    @property
    def wedged_arms(self) -> list[str]:
        """Arms whose jaws still have a cable segment wedged between them."""
        return [s for s, caught in self._wedged.items() if caught]

    def wedge_recovery(self, side: str, refiner: GraspRefiner | None = None) -> ActionReport:
        """SPiDERMan wedge recovery: carry the wedged cable to w_c, pin it, open, go home.

        The pin goes 3.5 cm beside w_c, refined by `refiner` when given (:func:`loki_refine`
        reads the simulator's centrelines: a pixels-only episode pins unrefined)."""
        t0, c0 = time.perf_counter(), time.process_time()
        other = "left" if side == "right" else "right"
        report = ActionReport(
            arms={
                side: ArmReport(side, "grasp", self.scene.workspace.w_c),
                other: ArmReport(other, "pin", self.scene.workspace.w_c),
            }
        )
        cx, cy = self.scene.workspace.w_c
        self._move(
            {side: (np.array([cx, cy, TRAVEL_HEIGHT]), 0.0)}, PULL_SPEED, report, physics=True
        )
        self._move({side: (np.array([cx, cy, LIFT]), 0.0)}, PULL_SPEED, report, physics=True)
        pin_at = np.array([cx - 0.035 if side == "right" else cx + 0.035, cy, CABLE_RADIUS])
        pin = ArmAction(float(pin_at[0]), float(pin_at[1]), 0.0, 0.0, 0.0, False)
        if refiner is not None:
            pin = refiner(self.scene, pin)
        self._move(
            {other: (np.array([pin.x, pin.y, CABLE_RADIUS]), pin.theta)},
            TRAVEL_SPEED,
            report,
            physics=True,
        )
        self._hold(0.2, report)
        c = self.scene.client
        for cid, _ in self._wedged.pop(side, []):
            p.removeConstraint(cid, physicsClientId=c)
        self.robot.tips[side].release()
        self.robot.arm(side).set_jaw(JAW_OPEN)
        self._move(
            {side: (np.array(self.robot.arm(side).home), 0.0)}, TRAVEL_SPEED, report, physics=True
        )
        self.robot.tips[other].release()
        self.retreat(report)
        self._settle(report)
        report.wall_time = time.perf_counter() - t0
        report.cpu_time = time.process_time() - c0
        return report

    def repose(self, grab: ArmAction) -> ActionReport:
        """SPiDERMan re-posing (translation): grasp the cable mass at `grab` (its centre, as a
        :class:`~knotgraph_sim._sensing.RecoverySensing` sees it) and move it to w_c, with the
        arm on that side of w_c."""
        cx, cy = self.scene.workspace.w_c
        side = "right" if grab.x >= cx else "left"
        other = "left" if side == "right" else "right"
        move = grab._replace(dx=cx - grab.x, dy=cy - grab.y)
        action = BimanualAction(right=move, left=move)
        return self.execute(ExecutionPlan(action, refiner=None, idle=frozenset({other})))
