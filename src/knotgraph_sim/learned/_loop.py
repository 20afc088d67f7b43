"""Closed-loop episodes driven by a policy that maps the rendered image to a move.

A policy is the simulator's :class:`~knotgraph_sim.Policy` (``policy(observation) ->
Decision``): :func:`learned_policy` from the learned perception's keypoints (it reads only
:attr:`Observation.image <knotgraph_sim.Observation.image>` and the planner state),
:func:`ground_truth_policy` (the simulator's own planner policy: the ground-truth configuration,
:func:`knotgraph.plan_next_move`, :meth:`Decision.from_move <knotgraph_sim.Decision.from_move>`).
:func:`run_policy_episode` runs either through :class:`knotgraph_sim.Episode`, the one closed
loop (same scene, robot, executor, recovery triggers, referee and budget table
:data:`knotgraph_sim.BUDGETS`), so both policies' success rates compare like for like with each
other and with ``knotgraph-sim bench``. The referee (failure modes A-D, success) reads the
simulator's ground truth; with ``pixels_only`` (the ``episodes`` command's learned policy) the
policy and the re-posing trigger read only images and the robot's state
(:class:`~knotgraph_sim.learned.ImageSensing`), otherwise the triggers read the simulator, as
the paper senses them analytically.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from knotgraph.actions import MoveKind
from knotgraph.exceptions import InvalidActionError
from knotgraph_sim._decision import Decision, Observation, Policy, ground_truth_policy
from knotgraph_sim._episode import Episode, EpisodeResult
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._referee import FailureMode
from knotgraph_sim.learned._render import cable_colour_masks
from knotgraph_sim.learned._sensing import ImageSensing

__all__ = [
    "EpisodeTask",
    "episode_key",
    "ground_truth_policy",
    "learned_policy",
    "run_episode_task",
    "run_policy_episode",
]


def learned_policy(perception: Any, *, guard: bool = True, tracer: Any = None) -> Policy:
    """A policy from a :class:`~knotgraph_sim.learned.LearnedPerception` (pixels only).

    With `guard`, every Cable Extraction is watched from the camera while it pulls: when the
    pulled cable drags another cable along, the pull stops and the next move is a Node
    Deletion whatever h says. h takes an entangled cable for a semi-disentangled one mostly on
    knot types it was not trained on; dropping such a cable in the termination area is
    failure D. Where both cable colours are in view the guard watches the other colour
    (:meth:`~knotgraph_sim.learned.LearnedPerception.drags_other_cable`); where all cables
    look alike it needs `tracer`, a :class:`~knotgraph_sim.learned.GraphPerception`: the
    traced centreline passing nearest the grasp is taken for the pulled cable, and the guard
    watches the cable away from it (:class:`~knotgraph_sim.learned.DragGuard`, colour-free).
    Without a tracer such an extraction is unguarded (recorded as ``"guard": "off"``).

    An extraction after which the in-play mask is unchanged (it touched nothing: the grasp
    landed just past the cable's tip) is retried 5 mm further in from the tip per retry
    (:meth:`~knotgraph_sim.learned.LearnedPerception.inset`); the same image would otherwise
    give the same grasp until the budget ran out.

    Each call of :func:`learned_policy` has its own memory of the stop and the retries: use a
    new policy for every episode.
    """
    stopped = [False]  # the last extraction was stopped by the guard
    touched: dict[str, Any] = {"mask": None, "retries": 0}  # the last extraction's scene

    def policy(observation: Observation) -> Decision:
        image, state = observation.image, observation.state
        pred = perception.predict(image)  # once: its mask also tells whether a move did nothing
        same = touched["mask"] is not None and perception.unchanged(touched["mask"], pred.mask)
        touched["retries"] = touched["retries"] + 1 if same else 0
        proposal = perception.propose(
            image,
            reidemeister_done=state.reidemeister_done,
            termination_point=state.termination_point,
            allow_extraction=not stopped[0],
            inset_depth=touched["retries"],
            prediction=pred,
        )
        extraction = proposal.kind == MoveKind.CABLE_EXTRACTION
        touched["mask"] = pred.mask if extraction else None
        info: dict[str, Any] = {"after_guard_stop": True} if stopped[0] else {}
        if touched["retries"]:
            info["retry"] = touched["retries"]
        stopped[0] = False
        pull_guard = None
        if guard and extraction:
            watch = _extraction_guard(perception, tracer, observation, pred)
            if watch is None:
                info["guard"] = "off"
            else:

                def pull_guard(now: FloatArray) -> bool:
                    stopped[0] = bool(watch(now))
                    return stopped[0]

        decision: Decision = proposal.to_decision()
        return dataclasses.replace(
            decision,
            pull_guard=pull_guard,
            info={
                "semi_probability": round(pred.semi_probability, 3),
                "ms": round(1000 * pred.timings["total"], 1),
                **info,
            },
        )

    return policy


def _extraction_guard(
    perception: Any, tracer: Any, observation: Observation, pred: Any
) -> Callable[[FloatArray], bool] | None:
    """The pull guard of the keypoint policy's extraction: colour where two colours are seen,
    else the colour-free :class:`DragGuard` on `tracer`'s centreline nearest the grasp."""
    image = observation.image
    grasp = pred.keypoints["right"].refined
    if two_colours(image, perception.exclude):
        return lambda now: bool(perception.drags_other_cable(image, now, grasp))
    if tracer is None:
        return None
    lines = tracer.polylines(observation.photograph(tracer.camera, robot=False))
    if not lines:
        return None
    at = np.array(perception._xy(grasp))
    nearest = min(lines, key=lambda line: float(np.hypot(*(line - at).T).min()))
    return ImageSensing(perception.camera, perception.workspace).drag_guard(image, nearest)


def two_colours(image: FloatArray, exclude: Any = None, min_pixels: int = 150) -> bool:
    """Whether `image` shows both red and white cable (at least `min_pixels` each)."""
    red, white = cable_colour_masks(image, exclude)
    return bool(red.sum() >= min_pixels and white.sum() >= min_pixels)


def run_policy_episode(
    knot: str,
    policy: Policy,
    *,
    policy_name: str = "policy",
    seed: int = 0,
    budget: int | None = None,
    colours: tuple[str, ...] = ("red", "white"),
    max_recoveries: int = 6,
    pixels_only: bool = False,
) -> EpisodeResult:
    """Run one closed-loop episode with `policy` choosing every move (:class:`Episode`).

    Parameters
    ----------
    knot : str
        A ``knotgraph.catalog`` knot name or a built-in scene (see ``resolve_knot``).
    policy : Policy
        :func:`ground_truth_policy` or :func:`learned_policy(perception) <learned_policy>`.
    policy_name : str
        Stored in the result (its ``planner``).
    seed : int
        Seeds the catalogue variant and the layout's random rotation and shift.
    budget : int, optional
        Largest number of planner moves (default by tier: :data:`knotgraph_sim.BUDGETS`).
    colours : tuple of str
        Per-cable colours, cycled.
    max_recoveries : int
        Stop (failure C) after this many recovery actions.
    pixels_only : bool
        The policy and the re-posing trigger see only images and the robot's own state
        (``Episode(..., pixels_only=True, sensing=ImageSensing())``); the referee still reads
        the simulator. For the learned policies; the ground-truth policy reads the scene.

    Returns
    -------
    EpisodeResult
        Success means every cable reached the termination area disentangled and the policy then
        said ``done``. :meth:`EpisodeResult.summary` is the compact record the ``episodes``
        command writes.
    """
    episode = Episode(
        knot,
        seed=seed,
        budget=budget,
        colours=colours,
        max_recoveries=max_recoveries,
        policy_name=policy_name,
        pixels_only=pixels_only,
        sensing=ImageSensing() if pixels_only else None,
    )
    return episode.run(policy)


#: The failure mode of an episode whose task failed on every attempt (as ``knotgraph-sim bench``).
TASK_FAILED = str(FailureMode.TASK_FAILED)

_PERCEPTIONS: dict[tuple[str, int], Any] = {}
"""Per process: (checkpoint, threads) -> its LearnedPerception (loaded once per worker)."""


@dataclass(frozen=True)
class EpisodeTask:
    """One closed-loop episode of the ``episodes`` command (a task of the executor).

    The episode is a pure function of the code version and these fields.
    """

    knot: str
    tier: int
    seed: int
    policy: str
    budget: int | None = None
    checkpoint: str | None = None
    guard: bool = True
    threads: int = 1

    def key(self) -> dict[str, Any]:
        """The fields of the episode's record that name it (resuming skips those there)."""
        out: dict[str, Any] = {
            "knot": self.knot,
            "seed": self.seed,
            "policy": self.policy,
            "budget": self.budget,
        }
        if self.policy == "learned":
            out.update(checkpoint=self.checkpoint, guard=self.guard)
        return out


_KEY_FIELDS = ("knot", "seed", "policy", "budget", "checkpoint", "guard")


def episode_key(record: dict[str, Any]) -> tuple[Any, ...]:
    """What names an episode record (its :meth:`EpisodeTask.key` fields), hashable."""
    return tuple(sorted((k, str(v)) for k, v in record.items() if k in _KEY_FIELDS))


def run_episode_task(task: EpisodeTask) -> dict[str, Any]:
    """Run one episode of the ``episodes`` command: its record (the task's key, result, tier)."""
    policy: Policy
    if task.policy == "learned":
        if task.checkpoint is None:
            raise InvalidActionError("the learned policy needs --checkpoint")
        cache = (task.checkpoint, task.threads)
        if cache not in _PERCEPTIONS:
            from knotgraph_sim.learned._infer import LearnedPerception

            _PERCEPTIONS[cache] = LearnedPerception(task.checkpoint, threads=task.threads)
        policy = learned_policy(_PERCEPTIONS[cache], guard=task.guard)  # a fresh memory
    elif task.policy == "ground-truth":
        policy = ground_truth_policy
    else:
        raise InvalidActionError(f"unknown policy {task.policy!r}: use learned or ground-truth")
    res = run_policy_episode(
        task.knot,
        policy,
        policy_name=task.policy,
        seed=task.seed,
        budget=task.budget,
        pixels_only=task.policy == "learned",
    )
    return {**res.summary(), **task.key(), "tier": task.tier}
