"""A :class:`gymnasium.Env` over :class:`~knotgraph_sim.Episode`, for RL code (the ``gym`` extra).

Importing this module needs gymnasium (``pip install 'knotgraph[sim,gym]'``); without it it
raises :class:`knotgraph.exceptions.MissingDependencyError` saying so. Importing
:mod:`knotgraph_sim` never imports gymnasium. Importing this module registers
:data:`ENV_ID` (``gymnasium.make("knotgraph/Disentangle-v0", knot="twist2")``; or, without
importing it first, ``gymnasium.make("knotgraph_sim.gym:knotgraph/Disentangle-v0", ...)``).
"""

from __future__ import annotations

import functools
import string
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from knotgraph.exceptions import MissingDependencyError

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as _err:
    raise MissingDependencyError(
        "knotgraph_sim.gym (the gymnasium environment)", "gym", "gymnasium"
    ) from _err

from knotgraph import (
    CableExtraction,
    Configuration,
    Done,
    KnotGraphError,
    NodeDeletion,
    Reidemeister,
    move_from_json,
)
from knotgraph.exceptions import InvalidActionError, SimulationError
from knotgraph_sim._decision import Decision
from knotgraph_sim._episode import Episode, EpisodeResult, _fault
from knotgraph_sim._knots import KnotSpec
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._primitives import GraspRefiner, loki_refine
from knotgraph_sim._referee import FailureMode
from knotgraph_sim._scene import Camera

__all__ = [
    "ACTION_CHARSET",
    "ENV_ID",
    "MAX_ACTION_LENGTH",
    "KnotgraphEnv",
    "StepTimings",
]

ENV_ID = "knotgraph/Disentangle-v0"
"""The id :class:`KnotgraphEnv` is registered under (when this module is imported)."""
MAX_ACTION_LENGTH = 2048
"""Longest action text of the action space (a planned move's JSON is about 350 characters)."""
ACTION_CHARSET = string.printable
"""The action space's characters: printable ASCII (a move's JSON with ASCII cable names)."""

_MOVES = (Reidemeister, NodeDeletion, CableExtraction, Done)
Action = str | bytes | Reidemeister | NodeDeletion | CableExtraction | Done | Decision
"""What :meth:`KnotgraphEnv.step` takes."""
Image = NDArray[np.uint8]


@dataclass(frozen=True)
class StepTimings:
    """How long one step (or a reset) took: ``info["timings"]``.

    Attributes
    ----------
    sim_time : float
        Simulated seconds the physics advanced (a function of the seed and the actions).
    physics_steps : int
        Physics steps taken.
    wall_time : float
        Wall-clock seconds: a measurement of the machine, not of the episode, so it is left out
        of ``==`` and the infos of two runs of the same seed and actions compare equal
        (gymnasium's determinism check compares them).

    Examples
    --------
    >>> StepTimings(0.5, 120, wall_time=1.0) == StepTimings(0.5, 120, wall_time=2.0)
    True
    """

    sim_time: float
    physics_steps: int
    wall_time: float = field(compare=False)


class KnotgraphEnv(gymnasium.Env[Image, Action]):
    """A disentangling episode as a :class:`gymnasium.Env`: each step executes one knotgraph move.

    ``reset`` is :meth:`Episode.reset <knotgraph_sim.Episode.reset>` of a fresh
    :class:`~knotgraph_sim.Episode`, ``step`` is :meth:`Episode.step
    <knotgraph_sim.Episode.step>`: the budget, the referee, the recoveries between moves and
    the failure modes are the episode's own.

    **Observation**: the overhead camera image, ``Box(0, 255, (480, 640, 3), uint8)`` (the
    scene's :class:`~knotgraph_sim.Camera`). With ``privileged=True`` the ground truth is in
    ``info`` rather than in the observation (see below).

    **Action**: one knotgraph move. The action space is ``Text(MAX_ACTION_LENGTH,
    charset=ACTION_CHARSET)``, for a move's JSON (``move.model_dump_json()``, read back with
    :func:`knotgraph.move_from_json`); ``step`` also takes the move itself
    (:class:`~knotgraph.Reidemeister`, :class:`~knotgraph.NodeDeletion`,
    :class:`~knotgraph.CableExtraction`, :class:`~knotgraph.Done`), executed as the
    simulator's planner does (:meth:`Decision.from_move <knotgraph_sim.Decision.from_move>`),
    or a :class:`~knotgraph_sim.Decision` (with its execution hints). A move is executed by its
    action tuples, so a move other than ``Done`` must carry them (be planned on a
    configuration with geometry). ``Done`` ends the episode: success if no cable is left in
    play. An invalid action (text that is no move's JSON, a move without action tuples, any
    other object, or a decision :class:`~knotgraph_sim.Episode` refuses) is not raised: the
    episode ends with failure ``"policy"``, the reason in ``info["note"]``.

    **Reward**: sparse, 1.0 on the step that ends the episode in success, else 0.0.

    **Termination**: ``truncated`` when the episode ends in failure C
    (:attr:`FailureMode.BUDGET <knotgraph_sim.FailureMode.BUDGET>`: a move asked for past the
    budget, which is not executed, or the recovery limit); ``terminated`` when it ends in any
    other way (success, or failure A, B, D, ``"policy"``, ``"perception"``, ``"sim"``,
    ``"early-done"``). After the budget's last move only ``Done`` can still succeed.

    **info** (after ``reset`` and every ``step``): ``failure_mode`` (:class:`FailureMode
    <knotgraph_sim.FailureMode>` or None), ``note``, ``success``, ``timings``
    (:class:`StepTimings` of this step), ``reidemeister_actions``, ``disentangling_actions``,
    ``recovery_actions``, ``moves`` and ``budget`` (the episode's counts so far), ``seed`` (the
    episode's), ``planner_state`` (:class:`knotgraph.PlannerState`, which the planner needs)
    and ``robot`` (:class:`~knotgraph_sim.RobotState`; None once the episode is over). With
    ``privileged=True`` also ``configuration``: the ground-truth
    :class:`~knotgraph.Configuration` of the cables in play (:class:`GroundTruthPerception
    <knotgraph_sim.GroundTruthPerception>`), or None with the reason in
    ``configuration_error`` when the centrelines cannot be read. It is in ``info``, not in a
    ``Dict`` observation, because a ``Text`` space would need a length bound that a
    configuration's JSON (with its geometry) does not have, a sample of it is no
    configuration, image RL libraries do not take text observations, and a privileged
    baseline wants the configuration itself, not its JSON (:func:`knotgraph.to_json` gives it).

    **Seeding**: ``reset(seed=s)`` runs the episode of seed ``s`` (``Episode(knot, seed=s)``:
    the catalogue variant, the layout's rotation and shift), so the same seed and the same
    actions give the same observations, rewards and infos (wall times aside), on one machine.
    ``reset()`` without a seed draws the episode seed from :attr:`np_random`, so it is
    deterministic after one seeded reset too.

    Parameters
    ----------
    knot : str or KnotSpec
        As for :class:`~knotgraph_sim.Episode`.
    colours : str or sequence of str
        As for :class:`~knotgraph_sim.Episode`.
    budget : int, optional
        Largest number of moves; by default :func:`~knotgraph_sim.budget_for` the knot's tier.
    privileged : bool
        Add the ground-truth configuration to ``info``.
    render_mode : {"rgb_array"} or None
        ``render()`` returns the last observation's image (a copy), or None.
    max_recoveries : int
        As for :class:`~knotgraph_sim.Episode`.
    refiner : GraspRefiner or None
        As for :class:`~knotgraph_sim.Episode`.

    Raises
    ------
    knotgraph.exceptions.InvalidActionError, knotgraph.exceptions.UnknownReferenceError
        For an argument :class:`~knotgraph_sim.Episode` refuses, a `privileged` that is not a
        bool or an unknown `render_mode`; from ``step`` before ``reset`` or after the episode
        ended (gymnasium leaves that undefined), from ``render`` before ``reset``, from
        ``reset`` given options (it takes none).
    knotgraph.exceptions.SimulationError
        From ``reset``, when the episode ended before its first decision (the cables could not
        be laid: ``"sim"``, or one lies outside the workspace: A); no observation exists.

    Examples
    --------
    The ground-truth planner, driven through the environment:

    >>> import knotgraph
    >>> from knotgraph_sim.gym import KnotgraphEnv
    >>> env = KnotgraphEnv("straight", privileged=True)
    >>> image, info = env.reset(seed=0)
    >>> image.shape, image.dtype
    ((480, 640, 3), dtype('uint8'))
    >>> terminated = truncated = False
    >>> while not (terminated or truncated):
    ...     move = knotgraph.plan_next_move(info["configuration"], state=info["planner_state"])
    ...     image, reward, terminated, truncated, info = env.step(move.model_dump_json())
    >>> reward, info["failure_mode"], info["moves"]
    (1.0, None, 2)
    >>> env.close()
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 2}  # noqa: RUF012

    def __init__(
        self,
        knot: str | KnotSpec,
        *,
        colours: str | Sequence[str] = "red-white",
        budget: int | None = None,
        privileged: bool = False,
        render_mode: str | None = None,
        max_recoveries: int = 10,
        refiner: GraspRefiner | None = loki_refine,
    ) -> None:
        if not isinstance(privileged, bool):
            raise InvalidActionError(f"KnotgraphEnv: privileged must be a bool, not {privileged!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidActionError(
                f"KnotgraphEnv: render_mode must be None or one of "
                f"{self.metadata['render_modes']}, not {render_mode!r:.100}"
            )
        self._make = functools.partial(
            Episode,
            knot,
            budget=budget,
            colours=colours,
            max_recoveries=max_recoveries,
            refiner=refiner,
            policy_name="gym",
        )
        self.episode = self._make(seed=0)  # checks the arguments now; reset() replaces it
        self.privileged = privileged
        self.render_mode = render_mode
        camera = Camera()
        self.observation_space = spaces.Box(0, 255, (camera.height, camera.width, 3), np.uint8)
        self.action_space = spaces.Text(MAX_ACTION_LENGTH, charset=ACTION_CHARSET)
        self._image: Image | None = None
        self._config: Configuration | None = None

    def __repr__(self) -> str:
        return f"KnotgraphEnv({self.episode!r}, privileged={self.privileged})"

    @property
    def result(self) -> EpisodeResult:
        """The current episode's :class:`~knotgraph_sim.EpisodeResult` (every action's record)."""
        return self.episode.result

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Image, dict[str, Any]]:
        """Start the episode of seed `seed` (drawn from :attr:`np_random` when None)."""
        super().reset(seed=seed)
        if options:
            raise InvalidActionError(f"KnotgraphEnv.reset takes no options, not {options!r:.100}")
        self.episode.close()
        self.episode = self._make(seed=seed if seed is not None else self._next_seed())
        started = self._clock()
        if self.episode.reset() is None:
            self.episode.close()
            result = self.episode.result
            raise SimulationError(
                f"KnotgraphEnv.reset: the episode of {result.knot!r}, seed {result.seed}, "
                f"ended before its first decision ({result.failure_mode}: {result.note})"
            )
        return self._observe(), self._info(started)

    def step(self, action: Action) -> tuple[Image, float, bool, bool, dict[str, Any]]:
        """Execute `action` (a move, its JSON or a Decision; see the class) for one step."""
        started = self._clock()
        decision = self._decision(action)
        episode = self.episode
        out = episode.step(decision) if isinstance(decision, Decision) else episode.reject(decision)
        truncated = out.failure_mode is FailureMode.BUDGET
        terminated = out.done and not truncated
        return self._observe(), float(out.success), terminated, truncated, self._info(started)

    def render(self) -> Image | None:
        """The last observation's image (for ``render_mode="rgb_array"``), else None."""
        if self.render_mode is None:
            return None
        if self._image is None:
            raise InvalidActionError("KnotgraphEnv: call reset() before render()")
        return self._image.copy()

    def close(self) -> None:
        """Release the PyBullet client (the episode's scene); safe to call twice."""
        self.episode.close()
        super().close()

    # -- helpers ------------------------------------------------------------------------------

    def _next_seed(self) -> int:
        return int(self.np_random.integers(2**31 - 1))

    def _decision(self, action: object) -> Decision | str:
        """`action` as a Decision, or why it is no valid action."""
        if isinstance(action, Decision):
            return action
        if isinstance(action, str | bytes):
            try:
                move = move_from_json(action)
            except Exception as err:  # pydantic's ValidationError, or anything else: invalid
                return f"the action is not a knotgraph move's JSON: {_fault(err)}"
        elif isinstance(action, _MOVES):
            move = action
        else:
            return f"the action {action!r:.100} is not a knotgraph move, its JSON or a Decision"
        if not isinstance(move, Done) and move.action is None:
            return (
                f"the {move.kind} move has no action tuples (plan it on a configuration "
                "with geometry)"
            )
        try:
            return Decision.from_move(move, self._config)
        except Exception as err:  # a move the simulator cannot turn into a decision
            return f"the move cannot be executed: {_fault(err)}"

    def _clock(self) -> tuple[float, int]:
        scene = self.episode.scene
        return time.perf_counter(), scene.steps if scene is not None else 0

    def _observe(self) -> Image:
        scene = self.episode.scene
        if scene is None:
            raise SimulationError("KnotgraphEnv: the episode has no scene: call reset()")
        self._image = np.asarray(scene.render(), dtype=np.uint8)
        return self._image.copy()

    def _info(self, started: tuple[float, int]) -> dict[str, Any]:
        episode, result = self.episode, self.episode.result
        scene = episode.scene
        assert scene is not None  # _observe checked it
        steps = scene.steps - started[1]
        observation = episode.observation()
        mode = None if result.failure_mode is None else FailureMode(result.failure_mode)
        info: dict[str, Any] = {
            "failure_mode": mode,
            "note": result.note,
            "success": result.success,
            "timings": StepTimings(
                steps * scene.physics.time_step, steps, time.perf_counter() - started[0]
            ),
            "reidemeister_actions": result.reidemeister_actions,
            "disentangling_actions": result.disentangling_actions,
            "recovery_actions": result.recovery_actions,
            "moves": result.moves,
            "budget": episode.budget,
            "seed": episode.seed,
            "planner_state": episode.state,
            "robot": None if observation is None else observation.robot,
        }
        if self.privileged:
            try:
                self._config, error = GroundTruthPerception().observe(scene), None
            except KnotGraphError as err:
                self._config, error = None, str(err)[:300]
            info["configuration"], info["configuration_error"] = self._config, error
        return info


if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="knotgraph_sim.gym:KnotgraphEnv")
