"""What a policy sees and what it decides: :class:`Observation`, :class:`Decision`, :class:`Policy`.

One decision path: a policy turns an :class:`Observation` into a :class:`Decision`;
:meth:`Episode.step <knotgraph_sim.Episode.step>` checks it, turns it into the executor's
:class:`~knotgraph_sim._primitives.ExecutionPlan` (:meth:`Decision.plan`), executes it and
advances the planner state with :meth:`knotgraph.PlannerState.advance`. The ground-truth
planner's decision is one function, :meth:`Decision.from_move`, whichever loop runs it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from pydantic import BaseModel

from knotgraph import (
    BimanualAction,
    CableExtraction,
    Configuration,
    Done,
    KnotGraphError,
    NodeDeletion,
    PlannerState,
    Reidemeister,
    plan_next_move,
)
from knotgraph.actions import Arm, MoveKind
from knotgraph.exceptions import PrivilegedAccessError, SimulationError
from knotgraph_sim._adapt import arm_cables, idle_arms
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception, Perception
from knotgraph_sim._primitives import (
    EXTRACT_SPEED,
    PULL_SPEED,
    SIDES,
    ExecutionPlan,
    GraspRefiner,
)
from knotgraph_sim._robot import Robot
from knotgraph_sim._scene import Camera, Scene

__all__ = [
    "Decision",
    "Observation",
    "Policy",
    "RobotState",
    "camera_guard",
    "ground_truth_policy",
    "planner_policy",
]

Move = Reidemeister | NodeDeletion | CableExtraction | Done
"""A typed knotgraph move."""


@dataclass(frozen=True)
class RobotState:
    """The robot's own state, as its encoders and jaws report it (no cable ground truth).

    Attributes
    ----------
    tips : dict
        Per arm (``"right"``, ``"left"``): the tool tip's position (x, y, z), metres.
    grasping : dict
        Per arm: whether its jaws hold a cable link.
    wedged : frozenset of str
        Arms whose jaws still hold a second cable segment (a wedge, recovered before the next
        decision).
    """

    tips: dict[str, tuple[float, float, float]]
    grasping: dict[str, bool]
    wedged: frozenset[str] = frozenset()

    @classmethod
    def of(cls, robot: Robot, wedged: frozenset[str] = frozenset()) -> RobotState:
        """Read `robot`'s tool tips and jaws."""
        tips = {}
        grasping = {}
        for side in SIDES:
            tip = robot.tips[side]
            pos = tip.pose()[0]
            tips[side] = (float(pos[0]), float(pos[1]), float(pos[2]))
            grasping[side] = tip.grasp is not None
        return cls(tips, grasping, wedged)


def pull_speed_of(kind: MoveKind) -> float:
    """The speed (m/s) a move of `kind` pulls at: :data:`EXTRACT_SPEED` for a Cable Extraction
    (its cable drags behind it to the termination area), else :data:`PULL_SPEED`; for every
    policy's decisions alike."""
    return EXTRACT_SPEED if kind == MoveKind.CABLE_EXTRACTION else PULL_SPEED


class Observation:
    """What a policy is given before each decision.

    Parameters
    ----------
    scene : Scene or None
        The simulated scene: **privileged ground truth**, and what the cameras render. A
        pixels-only policy (a learned perception, a baseline that must not cheat) reads only
        :attr:`image`, :meth:`photograph`, :attr:`robot` and :attr:`state`; the ground-truth
        planner policy reads the cables' centrelines from :attr:`scene`. ``None``: images only
        (given as `image` / `photographs`).
    state : PlannerState
        The planner state (Reidemeister move made, move counts, termination point).
    robot : RobotState
        The robot's own state.
    image : numpy.ndarray, optional
        The camera image, when the caller already has it (else rendered from `scene` on first
        access of :attr:`image`).
    photographs : dict, optional
        Images other cameras took, by ``(camera, robot)`` (see :meth:`photograph`), when the
        caller already has them.
    pixels_only : bool
        Hide the scene: the cameras still render it, but reading :attr:`scene` raises
        :class:`~knotgraph.exceptions.PrivilegedAccessError` (a pixels-only episode's
        observations; see :class:`~knotgraph_sim.Episode`).

    Attributes
    ----------
    image : numpy.ndarray
        The overhead camera's RGB image (H, W, 3) uint8, rendered on first access and kept.

    Examples
    --------
    >>> import numpy as np
    >>> from knotgraph import PlannerState
    >>> robot = RobotState({"right": (0, 0, 0), "left": (0, 0, 0)}, {"right": False, "left": False})
    >>> seen = Observation(None, PlannerState(), robot, image=np.zeros((4, 4, 3), np.uint8),
    ...                    pixels_only=True)
    >>> seen.image.shape
    (4, 4, 3)
    >>> seen.scene
    Traceback (most recent call last):
    ...
    knotgraph.exceptions.PrivilegedAccessError: a pixels-only observation has no scene ...
    """

    def __init__(
        self,
        scene: Scene | None,
        state: PlannerState,
        robot: RobotState,
        image: FloatArray | None = None,
        photographs: dict[tuple[Camera, bool], FloatArray] | None = None,
        *,
        pixels_only: bool = False,
    ) -> None:
        self._scene = scene
        self.pixels_only = bool(pixels_only)
        self.state = state
        self.robot = robot
        if image is not None:
            self.__dict__["image"] = image
        self._photographs = dict(photographs or {})

    @property
    def scene(self) -> Scene:
        """The simulated scene (privileged); raises in a pixels-only observation."""
        if self.pixels_only:
            raise PrivilegedAccessError(
                "a pixels-only observation has no scene (the simulator's ground truth): read "
                "image, photograph(), robot and state"
            )
        return self._camera_scene()

    def _camera_scene(self) -> Scene:
        if self._scene is None:
            raise SimulationError("this observation was made without a scene: only its images")
        return self._scene

    @functools.cached_property
    def image(self) -> FloatArray:
        """The camera image, rendered once (on first access)."""
        return self._camera_scene().render()

    def photograph(self, camera: Camera, *, robot: bool = True) -> FloatArray:
        """What another camera (a sensor of the robot's, such as a zoomed survey camera) sees
        now: (H, W, 3) uint8, rendered once per camera. ``robot=False``: taken with the arms
        out of view (:meth:`Scene.render <knotgraph_sim.Scene.render>`). A pixels-only policy
        may read this, as it may :attr:`image`.
        """
        key = (camera, robot)
        if key not in self._photographs:
            self._photographs[key] = self._camera_scene().render(camera=camera, robot=robot)
        return self._photographs[key]

    def __repr__(self) -> str:
        rendered = "image" in self.__dict__
        pixels = ", pixels_only=True" if self.pixels_only else ""
        return f"Observation(state={self.state!r}, rendered={rendered}{pixels})"


@dataclass(frozen=True)
class Decision:
    """What a policy decided the episode executes next: a move kind, its action, how to run it.

    Parameters
    ----------
    kind : MoveKind
        ``"reidemeister"``, ``"node_deletion"``, ``"cable_extraction"`` or ``"done"``.
    action : BimanualAction or None
        The action tuples (``None`` only for ``"done"``; otherwise the episode fails with
        ``"perception"``).
    hold_arm : {"right", "left"} or None
        The arm that holds (a Node Deletion's top pass): stated by the policy, never inferred
        from a zero motion. Its grasp refinement prefers the top pass.
    move : Reidemeister, NodeDeletion, CableExtraction, Done or None
        The typed knotgraph move when the policy planned on a graph (recorded; the planner
        state advances by it).
    config : Configuration or None
        The perceived configuration the move was planned on (recorded).
    refine : bool
        Apply the episode's grasp refiner to both arms' points.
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
    info : dict
        Anything else to record with the action.

    Examples
    --------
    >>> Decision("done")
    Decision(kind='done', action=False, hold_arm=None, move=None)
    """

    kind: MoveKind | str
    action: BimanualAction | None = None
    hold_arm: Arm | None = None
    move: Move | None = None
    config: Configuration | None = None
    refine: bool = True
    idle: frozenset[str] = frozenset()
    cables: tuple[str | None, str | None] = (None, None)
    pull_speed: float = PULL_SPEED
    pull_guard: Callable[[FloatArray], bool] | None = None
    info: dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        move = None if self.move is None else type(self.move).__name__
        return (
            f"Decision(kind={str(self.kind)!r}, action={self.action is not None}, "
            f"hold_arm={self.hold_arm!r}, move={move})"
        )

    @classmethod
    def from_move(cls, move: Move, config: Configuration | None = None) -> Decision:
        """The decision executing a planned knotgraph move as the simulator does.

        A Node Deletion's holding arm is the move's ``hold_arm``; each arm keeps to the cable
        the move names; an extraction without a pin parks the left arm and drags at
        :data:`~knotgraph_sim._primitives.EXTRACT_SPEED`. Both the simulator's planner policy
        and the learned package's ground-truth policy are this function on the ground truth.

        Examples
        --------
        >>> from knotgraph import Done
        >>> Decision.from_move(Done()).kind
        <MoveKind.DONE: 'done'>
        """
        if isinstance(move, Done):
            return cls(MoveKind.DONE, config=config, move=move)
        action = move.action
        hold_arm = move.hold_arm if isinstance(move, NodeDeletion) else None
        return cls(
            MoveKind(move.kind),
            action,
            hold_arm=hold_arm,
            move=move,
            config=config,
            idle=idle_arms(move),
            cables=arm_cables(move, hold_arm) if action is not None else (None, None),
            pull_speed=pull_speed_of(MoveKind(move.kind)),
        )

    def plan(
        self, refiner: GraspRefiner | None, pull_guard: Callable[[], bool] | None = None
    ) -> ExecutionPlan:
        """The executor's plan for this decision: `refiner` where :attr:`refine` asks for it,
        and `pull_guard` (the episode's wrapping of :attr:`pull_guard` on the camera)."""
        if self.action is None:
            raise KnotGraphError(f"a {self.kind} decision without an action has no plan")
        return ExecutionPlan(
            self.action,
            refiner=refiner if self.refine else None,
            hold_arm=self.hold_arm,
            idle=self.idle,
            cables=self.cables,
            pull_speed=self.pull_speed,
            pull_guard=pull_guard,
        )

    def advance(self, state: PlannerState) -> PlannerState:
        """The planner state after this decision's move (:meth:`PlannerState.advance` of its
        kind, which a pixels-only decision has without a graph move)."""
        return state.advance(MoveKind(self.kind))

    def problem(self) -> str | None:
        """What is wrong with this decision, or None; the action's numbers, reach, arms and
        cables are checked by the executor (:func:`~knotgraph_sim._primitives.check_action`)."""
        if self.kind not in tuple(MoveKind):
            return f"the policy returned a decision of unknown kind {self.kind!r:.100}"
        if not isinstance(self.refine, bool):
            return f"the decision's refine is {self.refine!r:.100}, not a bool"
        if self.hold_arm is not None and self.hold_arm not in SIDES:
            return f"the decision's hold_arm is {self.hold_arm!r:.100}, not one of {SIDES}"
        if self.pull_guard is not None and not callable(self.pull_guard):
            return f"the decision's pull_guard {self.pull_guard!r:.100} is not callable"
        if self.config is not None and not isinstance(self.config, Configuration):
            return f"the decision's config is {type(self.config).__name__}, not a Configuration"
        if self.move is not None and not isinstance(self.move, BaseModel):
            return f"the decision's move is {type(self.move).__name__}, not a knotgraph move"
        if not isinstance(self.info, dict):
            return f"the decision's info is {type(self.info).__name__}, not a dict"
        speed = self.pull_speed
        if isinstance(speed, float) and not math.isfinite(speed):
            return f"the decision's pull speed is {speed!r}"
        return None


class Policy(Protocol):
    """``policy(observation) -> Decision``: what the episode does next.

    A policy that must not see the simulator's ground truth reads only
    :attr:`Observation.image`, :attr:`Observation.robot` and :attr:`Observation.state`; the
    referee and the recovery triggers use the ground truth either way. A policy may keep memory
    between calls (use a fresh one per episode then).
    """

    def __call__(self, observation: Observation) -> Decision:
        """Decide the next move."""
        ...


def camera_guard(
    scene: Scene, guard: Callable[[FloatArray], bool] | None
) -> Callable[[], bool] | None:
    """The executor's pull guard for an image check: `guard` on a fresh rendering of `scene`."""
    if guard is None:
        return None
    return lambda: guard(scene.render())


def planner_policy(
    perception: Perception | None = None, planner: Callable[..., Any] = plan_next_move
) -> Policy:
    """The policy that perceives a configuration and plans with a knotgraph planner.

    Parameters
    ----------
    perception : Perception, optional
        :class:`GroundTruthPerception` by default (it reads the privileged
        :attr:`Observation.scene`). A scene that cannot be read is read again after a short
        settle; a second failure raises (the episode ends with ``"perception"``).
    planner : callable
        ``planner(config, state=state) -> move``.

    Returns
    -------
    Policy
        Its decisions are :meth:`Decision.from_move` of the planned move.

    Examples
    --------
    >>> policy = planner_policy()
    >>> callable(policy)
    True
    """
    perceive = perception or GroundTruthPerception()

    def policy(observation: Observation) -> Decision:
        scene = observation.scene
        try:
            config = perceive.observe(scene)
        except KnotGraphError:
            scene.settle(max_time=0.3)
            config = perceive.observe(scene)
        return Decision.from_move(planner(config, state=observation.state), config)

    return policy


def ground_truth_policy(observation: Observation) -> Decision:
    """The ground-truth planner: :class:`GroundTruthPerception` + :func:`knotgraph.plan_next_move`
    (the default :func:`planner_policy`), LOKI refinement on the true centrelines.

    Examples
    --------
    >>> ground_truth_policy.__name__
    'ground_truth_policy'
    """
    return _GROUND_TRUTH(observation)


_GROUND_TRUTH = planner_policy()
