"""The closed loop: an :class:`Episode` observes, asks a policy, executes, referees, records.

One simulated step::

    Observation --policy--> Decision --Episode.step--> Decision.plan() --Executor.execute-->
        ActionReport --referee (A, B, D)--> action record --> between moves (A, wedge
        recovery, re-posing) --> next Observation

Failure modes are :class:`~knotgraph_sim.FailureMode` (the paper's A-D and the project's own).
Faults end an episode as a reported failure, never as an escaped exception, with the actions
so far kept in the result and the fault (its type and message) in ``note``:

``"policy"``
    The policy (or the perception or planner inside it) raised an exception that is not a
    :class:`~knotgraph.KnotGraphError`, returned something that is not a valid
    :class:`~knotgraph_sim.Decision` (not a Decision at all, an unknown kind, a non-finite
    number, a target outside the arms' reach, an unknown cable or arm, a pull speed out of
    range), its pull guard raised, or it did not return within the episode's
    ``decision_timeout`` (see :class:`Episode`).
``"perception"``
    The policy raised a :class:`~knotgraph.KnotGraphError` (the scene could not be read), or
    chose a move without an action.
``"sim"``
    The physics or the executor raised (``pybullet.error`` or any other exception) while laying
    the cables, executing, recovering, rendering or refereeing.
``"pass-through"``
    The topology referee (:class:`~knotgraph_sim._topology.TopologyReferee`, sampling every few
    physics steps from the laid knot on) saw cables pass through each other or themselves; the
    episode ends after the action (or recovery) in which it happened. Every result records the
    referee's ``pass_throughs``, ``first_pass_through``, ``min_clearance`` and ``max_stretch``.

Arguments are checked before the episode starts: a negative or non-integer seed, budget or
recovery limit, an unknown colour, or a malformed :class:`~knotgraph_sim.KnotSpec` raise
:class:`~knotgraph.exceptions.InvalidActionError`; an unknown knot name raises
:class:`~knotgraph.exceptions.UnknownReferenceError`.
"""

from __future__ import annotations

import logging
import math
import numbers
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from knotgraph import CableExtraction, KnotGraphError, PlannerState, plan_next_move
from knotgraph.actions import MoveKind
from knotgraph.exceptions import InvalidActionError, PrivilegedAccessError, SimulationError
from knotgraph_sim._adapt import LONE_CABLES, NODE_DELETIONS, loosened, soft_pinned
from knotgraph_sim._decision import (
    Decision,
    Observation,
    Policy,
    RobotState,
    camera_guard,
    planner_policy,
)
from knotgraph_sim._knots import KnotSpec, check_colours, check_spec, colours_for, jitter
from knotgraph_sim._knots import resolve_knot as resolve_knot
from knotgraph_sim._perception import Perception
from knotgraph_sim._primitives import ActionReport, Executor, GraspRefiner, loki_refine
from knotgraph_sim._recorder import Recorder, action_record
from knotgraph_sim._referee import FailureMode, dropped_entangled, escaped
from knotgraph_sim._robot import Robot
from knotgraph_sim._scene import PhysicsParams, Scene
from knotgraph_sim._sensing import RecoverySensing, SceneSensing
from knotgraph_sim._topology import TopologyReferee

_log = logging.getLogger(__name__)

__all__ = [
    "BUDGETS",
    "DECISION_TIMEOUT",
    "Episode",
    "EpisodeResult",
    "StepResult",
    "budget_for",
    "demo_episode",
    "run_demo_episode",
    "run_episode",
]

BUDGETS = {0: 20, 1: 20, 2: 30, 3: 30}
"""Tier -> action budget: the paper's 20 for Tier 1 and 30 for Tiers 2 and 3; the project's
Tier 0 (single-cable knots, simpler than Tier 1) gets Tier 1's 20. The one table for every loop
(``knotgraph-sim bench``, the learned package's episodes, :class:`Episode`)."""
DEFAULT_BUDGET = 30
"""The budget of a knot whose tier is not in :data:`BUDGETS`."""
DECISION_TIMEOUT = 60.0
"""Default seconds a policy may take for one decision before the episode ends with
``"policy"`` (see :class:`Episode`)."""


def budget_for(tier: int) -> int:
    """The action budget of a knot of `tier` (:data:`BUDGETS`).

    Examples
    --------
    >>> budget_for(0), budget_for(1), budget_for(3)
    (20, 20, 30)
    """
    return BUDGETS.get(tier, DEFAULT_BUDGET)


@dataclass
class EpisodeResult:
    """The outcome of one closed-loop episode."""

    knot: str
    seed: int
    planner: str
    """The policy's name (the planner's, for planner episodes)."""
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
    pass_throughs: int = 0
    """Pass-through events the topology referee saw (the episode ends at the first)."""
    first_pass_through: dict[str, Any] | None = None
    """The first event: its physics step, kind (``"flip"`` / ``"close"``), cables and links."""
    min_clearance: float | None = None
    """Smallest axis distance of non-adjacent links during the episode, in diameters."""
    max_stretch: dict[str, float] = field(default_factory=dict)
    """Per cable: its largest length during the episode over its rest length."""
    referee_seconds: float = 0.0
    """Wall time (s) the topology referee took."""

    def __repr__(self) -> str:
        outcome = "success" if self.success else f"failure {self.failure_mode}"
        return (
            f"EpisodeResult({self.knot!r}, seed={self.seed}, {self.planner!r}: {outcome}, "
            f"{self.total_actions} actions)"
        )

    @property
    def moves(self) -> int:
        """Planner moves made (Reidemeister, Node Deletion, Cable Extraction)."""
        return self.reidemeister_actions + self.disentangling_actions

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (the ``knotgraph-sim bench`` record)."""
        return asdict(self)

    def summary(self) -> dict[str, Any]:
        """The compact record of ``python -m knotgraph_sim.learned episodes`` (the fields of the
        former ``LoopResult``): knot, seed, policy, success, failure_mode, moves, recoveries,
        wall_time (s, 2 decimals), kinds (the planner moves' kinds), note (200 characters)."""
        return {
            "knot": self.knot,
            "seed": self.seed,
            "policy": self.planner,
            "success": self.success,
            "failure_mode": self.failure_mode,
            "moves": self.moves,
            "recoveries": self.recovery_actions,
            "wall_time": round(self.wall_time, 2),
            "kinds": [
                a["kind"] for a in self.actions if a["kind"] not in ("wedge_recovery", "repose")
            ],
            "note": self.note[:200],
        }


@dataclass(frozen=True)
class StepResult:
    """What :meth:`Episode.step` did.

    Attributes
    ----------
    observation : Observation or None
        What the next decision is made on; ``None`` once the episode is over.
    done : bool
        The episode is over (success or a failure mode).
    success : bool
    failure_mode : FailureMode or None
    report : ActionReport or None
        The executed action's report (``None`` when nothing was executed).
    """

    observation: Observation | None
    done: bool
    success: bool = False
    failure_mode: FailureMode | None = None
    report: ActionReport | None = None


class _PolicyFaultError(Exception):
    """A fault of the policy met while executing (its pull guard raised); see `__cause__`."""


class _PolicyTimeoutError(BaseException):
    """Raised into a policy that overran its time limit (a BaseException: a policy's own
    ``except Exception`` does not swallow it)."""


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


def _check_sensing(pixels_only: object, sensing: object, refiner: GraspRefiner | None) -> None:
    """Refuse a `pixels_only` / `sensing` / `refiner` combination that would read the scene."""
    if not isinstance(pixels_only, bool):
        raise InvalidActionError(f"pixels_only must be a bool, not {pixels_only!r:.100}")
    if sensing is not None and not all(
        callable(getattr(sensing, name, None)) for name in ("needs_repose", "repose_grasp")
    ):
        raise InvalidActionError(
            f"sensing must have needs_repose and repose_grasp methods, not {sensing!r:.100}"
        )
    if not pixels_only:
        return
    if sensing is None or isinstance(sensing, SceneSensing):
        raise InvalidActionError(
            "pixels_only needs a sensing that reads images (knotgraph_sim.learned.ImageSensing),"
            f" not {sensing!r:.100}"
        )
    if refiner is not None and refiner is not loki_refine:
        raise InvalidActionError(
            f"pixels_only episodes refine no grasp (refiners read the simulator): refiner "
            f"{refiner!r:.100} would not be used"
        )


def call_with_deadline(policy: Policy, observation: Observation, seconds: float | None) -> Any:
    """``policy(observation)``, raising :class:`_PolicyTimeoutError` after `seconds`.

    In the main thread (with no interval timer of its own running) a ``SIGALRM`` timer raises
    into the policy call: a pure-Python loop is interrupted at once, a single long C call
    (a rendering, a torch forward pass) when it returns to Python. Elsewhere (another thread,
    or a real-time interval timer already armed, which is left alone) the policy runs in a
    daemon thread and is abandoned after `seconds`: the episode ends, but that thread cannot be
    stopped and runs on in the background until it returns (or the process ends). ``None``:
    no limit.
    """
    if seconds is None:
        return policy(observation)
    main = threading.current_thread() is threading.main_thread()
    if main and hasattr(signal, "setitimer") and signal.getitimer(signal.ITIMER_REAL)[0] == 0:
        return _alarm_call(policy, observation, seconds)
    return _thread_call(policy, observation, seconds)


def _alarm_call(policy: Policy, observation: Observation, seconds: float) -> Any:
    def expire(signum: int, frame: Any) -> None:
        raise _PolicyTimeoutError

    previous = signal.signal(signal.SIGALRM, expire)
    try:
        signal.setitimer(signal.ITIMER_REAL, seconds)
        try:
            return policy(observation)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    finally:
        signal.signal(signal.SIGALRM, previous)


def _thread_call(policy: Policy, observation: Observation, seconds: float) -> Any:
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = policy(observation)
        except BaseException as err:  # handed to the caller's thread
            box["error"] = err

    worker = threading.Thread(target=target, name="knotgraph-sim-policy", daemon=True)
    worker.start()
    worker.join(seconds)
    if worker.is_alive():
        raise _PolicyTimeoutError
    if "error" in box:
        raise box["error"]
    return box["value"]


class Episode:
    """One closed-loop disentangling episode in simulation: ``reset`` / ``step`` / ``run``.

    The episode owns the scene, the robot, the executor, the recorder and the referee. Between
    moves: fail A if a cable left the workspace; wedge recovery for a wedged arm; re-pose when
    the cable mass nears the workspace limits (once between moves). :meth:`step` executes a
    decision: ``"done"`` ends the episode (success when no cable is left in play), a move past
    the budget is C, a jaw collision B, a cable dropped entangled in the termination area D.

    Parameters
    ----------
    knot : str or KnotSpec
        A ``knotgraph.catalog`` knot name, a built-in test scene (``"straight"``, ``"twist2"``,
        ``"overhand"``), or explicit centrelines.
    seed : int
        Seeds the catalogue variant and the layout's random rotation and shift.
    budget : int, optional
        Largest number of planner moves; by default :func:`budget_for` the knot's tier.
    colours : str or sequence of str
        ``"red-white"``, ``"white-white"`` or explicit per-cable colours (cycled).
    record : str, optional
        A directory: save the episode as a GIF and a PNG strip of key frames there.
    max_recoveries : int
        Stop (failure C) after more than this many recovery actions.
    refiner : GraspRefiner or None
        Refines grasp and pin points where a decision asks for it (:func:`loki_refine` on the
        simulator's centrelines by default); ``None``: never.
    policy_name : str
        Stored as the result's ``planner``.
    decision_timeout : float or None
        Seconds :meth:`run` waits for one decision of the policy (default
        :data:`DECISION_TIMEOUT`, 60 s); past it the episode ends with ``"policy"``. See
        :func:`call_with_deadline` for what is covered: a pure-Python loop always; in the main
        thread a long C call only when it returns; elsewhere the policy's thread is abandoned,
        not stopped. ``None``: no limit. The physics itself is not timed.
    recover : bool
        Run the between-move recoveries (wedge recovery, re-posing) and the A check; False
        (the dataset generator's pre-moves) executes decisions only.
    node_deletion : {"pull-through", "loosen"}
        ``"pull-through"`` (default): a Node Deletion runs as planned, the free end pulled
        through the crossing. ``"loosen"``: the paper's short loosening pull, by
        ``p_pull - p_hold`` (:func:`~knotgraph_sim._adapt.loosened`), for every Node Deletion
        decision with an action and a holding arm (the planned move is recorded unchanged, the
        executed motion under ``"executed"``).
    lone_cable : {"park", "soft-pin"}
        ``"park"`` (default): the extraction of the last cable leaves the left arm parked.
        ``"soft-pin"``: the left arm soft-pins that cable's other end, as the paper does
        (:func:`~knotgraph_sim._adapt.soft_pinned`; for decisions planned on a configuration
        with geometry, the others run as decided).
    physics : PhysicsParams, optional
        The scene's physics (:class:`~knotgraph_sim.PhysicsParams` defaults by default); not
        used by :meth:`reset` given a scene of its own.
    pixels_only : bool
        Run the policy and the recovery triggers on pixels only: every :class:`Observation` is
        pixels-only (its :attr:`~Observation.scene` raises
        :class:`~knotgraph.exceptions.PrivilegedAccessError`, and a policy that reads it ends
        the episode with ``"policy"``), the re-posing is sensed by `sensing` from the same
        observation, grasps and the wedge recovery's pin are not refined (the refiner reads the
        simulator), and the wedge trigger is the robot's jaw state. Only the referee (failure
        modes, success, what counts as extracted) reads the simulator. Needs `sensing`.
    sensing : RecoverySensing, optional
        Senses the re-posing recovery (:class:`~knotgraph_sim._sensing.SceneSensing`, the
        simulator's centrelines, by default; with `pixels_only` an image-reading one such as
        :class:`knotgraph_sim.learned.ImageSensing`).

    Raises
    ------
    knotgraph.exceptions.InvalidActionError
        For an argument out of range: a negative or non-integer `seed`, `budget` or
        `max_recoveries`, an unknown colour, a malformed :class:`KnotSpec`, a non-positive
        `decision_timeout`, a `node_deletion` or `lone_cable` not among the choices, a
        `physics` that is not a :class:`~knotgraph_sim.PhysicsParams`, `pixels_only` without
        an image `sensing` or with a grasp refiner other than the default.
    knotgraph.exceptions.UnknownReferenceError
        For a knot name that is neither a catalogue knot nor a built-in scene.

    Examples
    --------
    >>> from knotgraph_sim import Episode, ground_truth_policy
    >>> result = Episode("straight", budget=2).run(ground_truth_policy)  # doctest: +SKIP
    """

    def __init__(
        self,
        knot: str | KnotSpec,
        *,
        seed: int = 0,
        budget: int | None = None,
        colours: str | Sequence[str] = "red-white",
        record: str | None = None,
        max_recoveries: int = 10,
        refiner: GraspRefiner | None = loki_refine,
        policy_name: str = "policy",
        decision_timeout: float | None = DECISION_TIMEOUT,
        recover: bool = True,
        node_deletion: str = "pull-through",
        lone_cable: str = "park",
        physics: PhysicsParams | None = None,
        pixels_only: bool = False,
        sensing: RecoverySensing | None = None,
    ) -> None:
        _count(seed, "seed")
        _check_sensing(pixels_only, sensing, refiner)
        if physics is not None and not isinstance(physics, PhysicsParams):
            raise InvalidActionError(
                f"physics must be a PhysicsParams or None, not {type(physics).__name__}"
            )
        for name, value, choices in (
            ("node_deletion", node_deletion, NODE_DELETIONS),
            ("lone_cable", lone_cable, LONE_CABLES),
        ):
            if value not in choices:
                raise InvalidActionError(f"{name} must be one of {choices}, not {value!r:.100}")
        _count(budget, "budget", optional=True)
        _count(max_recoveries, "max_recoveries")
        check_colours(colours)
        if not isinstance(knot, str | KnotSpec):
            raise InvalidActionError(
                f"run_episode: knot must be a name or a KnotSpec, not {type(knot).__name__}"
            )
        if decision_timeout is not None and not (
            isinstance(decision_timeout, numbers.Real)
            and math.isfinite(decision_timeout)
            and decision_timeout > 0
        ):
            raise InvalidActionError(
                f"decision_timeout must be positive seconds or None, not {decision_timeout!r:.100}"
            )
        self.spec = resolve_knot(knot, seed)
        check_spec(self.spec)
        self.seed = int(seed)
        self.colours = colours_for(colours, len(self.spec.curves))
        self.budget = budget if budget is not None else budget_for(self.spec.tier)
        self.record = record
        self.max_recoveries = max_recoveries
        self.pixels_only = pixels_only
        self.sensing: RecoverySensing = sensing if sensing is not None else SceneSensing()
        self.refiner = None if pixels_only else refiner
        self.policy_name = policy_name
        self.decision_timeout = decision_timeout
        self.recover = recover
        self.node_deletion = node_deletion
        self.lone_cable = lone_cable
        self.physics = physics if physics is not None else PhysicsParams()
        self.scene: Scene | None = None
        self.robot: Robot | None = None
        self.executor: Executor | None = None
        self.recorder: Recorder | None = None
        self.topology: TopologyReferee | None = None
        self.state = PlannerState()
        self.result = self._fresh_result()
        self.done = True
        self._owned = False
        self._t_start = time.perf_counter()

    def __repr__(self) -> str:
        return (
            f"Episode({self.spec.name!r}, seed={self.seed}, budget={self.budget}, "
            f"moves={self.result.moves}, done={self.done})"
        )

    def _fresh_result(self) -> EpisodeResult:
        return EpisodeResult(
            self.spec.name,
            self.seed,
            self.policy_name,
            self.colours,
            False,
            None,
            budget=self.budget,
        )

    # -- lifecycle ------------------------------------------------------------------------------

    def reset(
        self, *, scene: Scene | None = None, robot: Robot | None = None
    ) -> Observation | None:
        """Start the episode afresh: lay the knot, place the robot; the first observation.

        Parameters
        ----------
        scene : Scene, optional
            An already laid scene to run on instead (the dataset generator's own layouts);
            the episode then does not close it.
        robot : Robot, optional
            The robot already placed in `scene` (with `scene` only).

        Returns
        -------
        Observation or None
            ``None`` when the episode is already over (a fault laying the cables is ``"sim"``,
            a cable outside the workspace A).
        """
        self.close()
        self._t_start = time.perf_counter()
        self.result = self._fresh_result()
        self.done = False
        self._owned = scene is None
        try:
            self.scene = scene if scene is not None else Scene(physics=self.physics)
            self.recorder = Recorder(self.scene, self.record is not None)
            if scene is None:
                rng = np.random.default_rng(self.seed)
                self.scene.lay_curves(jitter(self.spec.curves, rng), list(self.colours))
            self.robot = robot if robot is not None and scene is not None else Robot(self.scene)
            self.topology = TopologyReferee(self.scene)
            self.topology.attach()
            tick = self.recorder.tick if self.recorder.enabled else None
            self.executor = Executor(self.scene, self.robot, on_tick=tick)
            self.recorder.key()
            self.state = PlannerState(termination_point=self.scene.workspace.p_term)
            self._between_moves()
            self._passed_through()
        except Exception as err:  # the physics: a reported failure, record kept
            self._end(FailureMode.SIM, _fault(err))
        return self.observation()

    def observation(self) -> Observation | None:
        """What the next decision is made on (``None`` once the episode is over)."""
        if self.done or self.scene is None or self.robot is None or self.executor is None:
            return None
        wedged = frozenset(self.executor.wedged_arms)  # the jaws' own reading
        robot = RobotState.of(self.robot, wedged)
        return Observation(self.scene, self.state, robot, pixels_only=self.pixels_only)

    def close(self) -> None:
        """Close the scene (when the episode made it); the result stays readable."""
        if self.topology is not None:
            self.topology.detach()
        if self.scene is not None and self._owned:
            self.scene.close()
        self.scene = None
        self.robot = None
        self.executor = None

    def run(self, policy: Policy) -> EpisodeResult:
        """Reset, then ask `policy` and :meth:`step` until the episode ends; close; the result.

        A policy that raises a :class:`~knotgraph.KnotGraphError` ends the episode with
        ``"perception"``; one that reads the scene of a pixels-only observation
        (:class:`~knotgraph.exceptions.PrivilegedAccessError`), any other exception, or no
        decision within ``decision_timeout``, with ``"policy"``.
        """
        try:
            observation = self.reset()
            while observation is not None:
                decided, decision = self._decide(policy, observation)
                if not decided:
                    break
                observation = self.step(decision).observation
        finally:
            self.close()
        return self.result

    def _decide(self, policy: Policy, observation: Observation) -> tuple[bool, Any]:
        """``(True, the policy's answer)``, or ``(False, None)`` with the episode ended on the
        policy's fault."""
        try:
            return True, call_with_deadline(policy, observation, self.decision_timeout)
        except _PolicyTimeoutError:
            self._end(
                FailureMode.POLICY,
                f"the policy did not decide within {self.decision_timeout} s",
            )
        except PrivilegedAccessError as err:  # a pixels-only policy read the simulator
            self._end(FailureMode.POLICY, f"PrivilegedAccessError: {err}")
        except KnotGraphError as err:
            self._end(FailureMode.PERCEPTION, str(err)[:300])
        except Exception as err:  # any other fault of the policy: reported, not raised
            self._end(FailureMode.POLICY, _fault(err))
        return False, None

    # -- one step ---------------------------------------------------------------------------------

    def step(self, decision: Decision) -> StepResult:
        """Execute one decision, referee it and prepare the next observation.

        Parameters
        ----------
        decision : Decision
            What to do; anything else (or an invalid decision) ends the episode with
            ``"policy"``.

        Returns
        -------
        StepResult

        Raises
        ------
        knotgraph.exceptions.InvalidActionError
            When the episode is over (call :meth:`reset` first).
        """
        self._running()
        report: ActionReport | None = None
        try:
            report = self._execute(decision)
            if not self.done:
                self._between_moves()
            self._passed_through()
        except Exception as err:  # the physics or the executor: a reported failure
            self._end(FailureMode.SIM, _fault(err))
        return self._outcome(report)

    def reject(self, reason: str) -> StepResult:
        """End the episode with ``"policy"`` for an answer its caller found invalid before it
        became a :class:`Decision` (the gym wrapper's action that is no move); `reason` is the
        note.

        Raises
        ------
        knotgraph.exceptions.InvalidActionError
            When the episode is over (call :meth:`reset` first).
        """
        self._running()
        self._end(FailureMode.POLICY, reason)
        return self._outcome(None)

    def _running(self) -> None:
        if self.done:
            raise InvalidActionError("the episode is over: call reset() before step()")

    def _outcome(self, report: ActionReport | None) -> StepResult:
        result = self.result
        mode = FailureMode(result.failure_mode) if result.failure_mode is not None else None
        return StepResult(self.observation(), self.done, result.success, mode, report)

    def _execute(self, decision: Decision) -> ActionReport | None:
        """Check and execute `decision`; referee it. Faults of the physics escape."""
        problem = (
            decision.problem()
            if isinstance(decision, Decision)
            else f"the policy returned {decision!r:.200}, not a Decision"
        )
        if problem is not None:
            self._end(FailureMode.POLICY, problem[:300])
            return None
        scene, executor = self._parts()
        if decision.kind == MoveKind.DONE:
            self.result.success = not any(not cb.extracted for cb in scene.cables)
            self._end(None if self.result.success else FailureMode.EARLY_DONE)
            return None
        if self.result.moves >= self.budget:
            self._end(FailureMode.BUDGET)
            return None
        if decision.action is None:
            self._end(FailureMode.PERCEPTION, f"{decision.kind} without an action tuple")
            return None
        decision = self._primitive(decision)
        guard = _policy_guard(camera_guard(scene, decision.pull_guard))
        try:
            report = executor.execute(decision.plan(self.refiner, guard))
        except InvalidActionError as err:  # refused before anything moved
            self._end(FailureMode.POLICY, _fault(err))
            return None
        except _PolicyFaultError as err:
            self._end(FailureMode.POLICY, f"{err}: {_fault(err.__cause__ or err)}")
            return None
        self.state = decision.advance(self.state)
        self._record(decision, report)
        if not self._passed_through():  # a pass-through ends it as a simulator fault
            if report.jaw_collision:
                self._end(FailureMode.JAW_COLLISION)
            elif (entangled := dropped_entangled(scene)) is not None:
                self._end(FailureMode.DROPPED_ENTANGLED, entangled)
        self._log_progress(decision)  # after the referee has marked what was extracted
        return report

    def _primitive(self, decision: Decision) -> Decision:
        """`decision` as the episode's ``node_deletion`` and ``lone_cable`` options run it."""
        action, move, config = decision.action, decision.move, decision.config
        geometry = config.geometry if config is not None else None
        if (
            self.node_deletion == "loosen"
            and decision.kind == MoveKind.NODE_DELETION
            and action is not None
            and decision.hold_arm is not None
        ):
            bounds = geometry.bounds if geometry is not None else None
            loose = loosened(action, decision.hold_arm, bounds)
            return replace(
                decision, action=loose, info={**decision.info, "node_deletion": "loosen"}
            )
        if (
            self.lone_cable == "soft-pin"
            and isinstance(move, CableExtraction)
            and config is not None
            and geometry is not None
            and (pinned := soft_pinned(move, config)) is not None
        ):
            cables = (decision.cables[0], move.cable)
            info = {**decision.info, "lone_cable": "soft-pin"}
            return replace(decision, action=pinned, idle=frozenset(), cables=cables, info=info)
        return decision

    def _record(self, decision: Decision, report: ActionReport) -> None:
        result = self.result
        if decision.kind == MoveKind.REIDEMEISTER:
            result.reidemeister_actions += 1
        else:
            result.disentangling_actions += 1
        record = action_record(str(decision.kind), report, decision.config, decision.move)
        action = decision.action
        assert action is not None
        record["executed"] = {
            side: [round(float(v), 4) for v in arm[:5]]
            for side, arm in zip(("right", "left"), action, strict=True)
        }
        if decision.info:
            record["info"] = decision.info
        result.actions.append(record)
        if self.recorder is not None:
            self.recorder.key()

    def _log_progress(self, decision: Decision) -> None:
        """Log the action just recorded: its kind, the moves used, the cables extracted."""
        result = self.result
        scene, _ = self._parts()
        _log.info(
            "action %d: %s (%d of %d moves), %d of %d cables extracted",
            len(result.actions),
            str(decision.kind).replace("_", " "),
            result.moves,
            self.budget,
            sum(cb.extracted for cb in scene.cables),
            len(scene.cables),
        )

    def _passed_through(self) -> bool:
        """End the episode with ``"pass-through"`` if the topology referee saw an event."""
        first = self.topology.first if self.topology is not None else None
        if first is None or self.done:
            return first is not None
        self._end(
            FailureMode.PASS_THROUGH,
            f"{first.kind} of cables {first.cables[0]}/{first.cables[1]} at links "
            f"{first.links[0]}/{first.links[1]}, step {first.step}, "
            f"clearance {first.clearance:.2f} of a diameter",
        )
        return True

    def _parts(self) -> tuple[Scene, Executor]:
        if self.scene is None or self.executor is None:
            raise SimulationError("the episode has no scene: call reset()")
        return self.scene, self.executor

    # -- between moves ----------------------------------------------------------------------------

    def _between_moves(self) -> None:
        """Failure A, wedge recoveries, the recovery limit, one re-posing (see the class)."""
        if not self.recover:
            return
        scene, executor = self._parts()
        reposed = False
        while not self.done:
            if escaped(scene):  # the referee
                self._end(FailureMode.ESCAPED)
                return
            for side in executor.wedged_arms:  # the jaws' own reading (RobotState.wedged)
                if self._recovered("wedge_recovery", executor.wedge_recovery(side, self.refiner)):
                    return
            if self.result.recovery_actions > self.max_recoveries:
                self._end(FailureMode.BUDGET, "recovery limit")
                return
            seen = self.observation()  # what the policy would be given now
            assert seen is not None
            if self.state.reidemeister_done and not reposed and self.sensing.needs_repose(seen):
                reposed = True
                grab = self.sensing.repose_grasp(seen)
                if grab is not None and self._recovered("repose", executor.repose(grab)):
                    return
                continue
            return

    def _recovered(self, kind: str, report: ActionReport) -> bool:
        """Count and record a recovery action; True (failure B) if the jaws collided."""
        self.result.recovery_actions += 1
        self.result.actions.append(action_record(kind, report))
        _log.info("action %d: %s (recovery)", len(self.result.actions), kind.replace("_", " "))
        if self.recorder is not None:
            self.recorder.key()
        if report.jaw_collision:
            self._end(FailureMode.JAW_COLLISION)
        return report.jaw_collision

    def _end(self, mode: FailureMode | None, note: str | None = None) -> None:
        """End the episode (success when `mode` is None and the result says so): totals,
        simulated time, the recording, the wall time, one log line."""
        result = self.result
        self.done = True
        if mode is not None:
            result.success = False
            result.failure_mode = str(mode)
        if note is not None:
            result.note = note[:300]
        result.total_actions = result.moves + result.recovery_actions
        if self.scene is not None:
            result.sim_time = self.scene.steps * self.scene.physics.time_step
        if self.topology is not None:
            summary = self.topology.summary()
            result.pass_throughs = summary["pass_throughs"]
            result.first_pass_through = summary["first_pass_through"]
            result.min_clearance = summary["min_clearance"]
            result.max_stretch = summary["max_stretch"]
            result.referee_seconds = summary["referee_seconds"]
        if self.record is not None and self.recorder is not None:
            stem = f"{self.spec.name}-{self.policy_name}-seed{self.seed}"
            try:
                result.gif, result.strip = self.recorder.save(self.record, stem)
            except Exception as err:  # a recording that cannot be written is the sim's fault
                result.success, result.failure_mode = False, str(FailureMode.SIM)
                result.note = _fault(err)
        result.wall_time = time.perf_counter() - self._t_start
        _log.info(
            "episode %s seed %d: %s%s after %d actions, %.1f s",
            self.spec.name,
            self.seed,
            "success" if result.success else "failure ",
            "" if result.success else str(result.failure_mode),
            result.total_actions,
            result.wall_time,
        )


def run_episode(
    knot: str | KnotSpec,
    *,
    perception: Perception | None = None,
    planner: Callable[..., Any] = plan_next_move,
    policy: Policy | None = None,
    policy_name: str | None = None,
    **options: Any,
) -> EpisodeResult:
    """Run one closed-loop episode: ``Episode(knot, **options).run(policy)``.

    Parameters
    ----------
    knot : str or KnotSpec
        As for :class:`Episode`.
    perception : Perception, optional
        How the default policy reads the scene (:class:`GroundTruthPerception` by default).
    planner : callable
        ``planner(config, state=state) -> move`` of the default policy:
        :func:`knotgraph.plan_next_move` (IRON-MAN) or :func:`knotgraph.plan_next_move_hulk`.
    policy : Policy, optional
        Decides every move instead of ``planner_policy(perception, planner)`` (then
        `perception` and `planner` are not used).
    policy_name : str, optional
        Stored as the result's ``planner`` (default: the planner's name).
    **options
        The other arguments of :class:`Episode` (`seed`, `budget`, `colours`, `record`,
        `max_recoveries`, `refiner`, `decision_timeout`, `recover`, `node_deletion`,
        `lone_cable`, `physics`).

    Returns
    -------
    EpisodeResult
        Success means every cable reached the termination area disentangled and the policy then
        said ``"done"``; a policy saying ``"done"`` earlier fails with ``"early-done"``.

    Raises
    ------
    knotgraph.exceptions.InvalidActionError, knotgraph.exceptions.UnknownReferenceError
        Before the episode starts, as :class:`Episode`.

    Examples
    --------
    >>> from knotgraph_sim import run_episode
    >>> run_episode("straight", budget=2).success  # doctest: +SKIP
    True
    """
    name = policy_name if policy_name is not None else str(getattr(planner, "__name__", "planner"))
    episode = Episode(knot, policy_name=name, **options)
    return episode.run(policy or planner_policy(perception, planner))


DEMO_KNOT = "figure_eight"
"""The demo's knot: on today's physics its seed 0 needs three Node Deletions after the opening
Reidemeister pull (a knot pulled from its ends tightens instead of coming undone)."""


def demo_episode(output_dir: str, *, knot: str | None = None, seed: int = 0) -> str:
    """Run one short recorded episode and return the path of its GIF.

    Raises :class:`~knotgraph.exceptions.SimulationError` when the episode recorded no frame
    (it failed before the robot was in place).

    Uses the catalogue's figure-eight (``DEMO_KNOT``) when ``knotgraph.catalog`` is
    available, else the built-in two-cable twist. The PNG strip of key frames is written
    beside the GIF. See :func:`run_demo_episode` for the whole result (whether the episode
    succeeded).
    """
    return str(run_demo_episode(output_dir, knot=knot, seed=seed).gif)


def run_demo_episode(output_dir: str, *, knot: str | None = None, seed: int = 0) -> EpisodeResult:
    """Run one short recorded episode (12 moves at most) of `knot`; return its result.

    Parameters
    ----------
    output_dir : str
        Where the GIF and the PNG strip of key frames are written.
    knot : str, optional
        A catalogue knot or built-in scene; by default ``DEMO_KNOT``, the figure-eight (the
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

            if DEMO_KNOT in catalog.list_knots():
                name = DEMO_KNOT
        except ImportError:
            pass
    result = run_episode(name, seed=seed, record=output_dir, budget=12)
    if result.gif is None:
        raise SimulationError(
            f"the demo episode of {name!r} recorded nothing ({result.failure_mode}: {result.note})"
        )
    return result
