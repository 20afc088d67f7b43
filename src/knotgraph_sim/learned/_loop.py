"""Closed-loop episodes driven by a *policy* that maps the rendered image to a move.

A policy (``policy(scene, image, state) -> Step``) chooses every move: :func:`learned_policy`
from the learned perception's keypoints (pixels only), :func:`ground_truth_policy` from the
ground-truth configuration and :func:`knotgraph.plan_next_move`. :func:`run_policy_episode`
runs it through :func:`knotgraph_sim.run_episode`, the one closed loop (same scene, robot,
executor, recovery triggers and referee), so both policies' success rates compare like for like
with each other and with ``knotgraph-sim bench``. The referee (failure modes A-D, success) and
the recovery triggers (wedge, re-posing) read the simulator's ground truth, as the paper senses
them analytically.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from knotgraph import BimanualAction, PlannerState, plan_next_move
from knotgraph.exceptions import InvalidActionError
from knotgraph_sim._episode import Decision, holds_top, resolve_knot, run_episode
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._scene import Scene

__all__ = [
    "EpisodeTask",
    "LoopResult",
    "Step",
    "episode_key",
    "ground_truth_policy",
    "learned_policy",
    "run_episode_task",
    "run_policy_episode",
]

BUDGETS = {0: 20, 1: 20, 2: 30, 3: 30}
"""Tier -> action budget (the paper's: 20 for Tier 1, 30 for Tiers 2 and 3)."""


@dataclass(frozen=True)
class Step:
    """What a policy decided: the move kind, its action, and how to execute it."""

    kind: str
    action: BimanualAction | None
    refine: bool = False
    """Apply the executor's (ground-truth) LOKI refinement; only the ground-truth policy does."""
    hold_top: tuple[bool, bool] = (False, False)
    idle: frozenset[str] = frozenset()
    """Arms that stay parked."""
    pull_guard: Callable[[FloatArray], bool] | None = None
    """``pull_guard(image)``, called during the pull; True stops it (see ``Decision``)."""
    info: dict[str, Any] = field(default_factory=dict)


Policy = Callable[[Scene, FloatArray, PlannerState], Step]
"""``policy(scene, image, state) -> Step``; a learned policy must only look at `image`."""


def ground_truth_policy(scene: Scene, image: FloatArray, state: PlannerState) -> Step:
    """GroundTruthPerception + :func:`knotgraph.plan_next_move` + LOKI on the true centrelines."""
    del image
    config = GroundTruthPerception().observe(scene)
    move = plan_next_move(config, state=state)
    return Step(move.kind, getattr(move, "action", None), refine=True, hold_top=holds_top(move))


def learned_policy(perception: Any, *, guard: bool = True) -> Policy:
    """A policy from a :class:`~knotgraph_sim.learned.LearnedPerception` (pixels only).

    With `guard`, every Cable Extraction is watched from the camera while it pulls: when the
    pulled cable drags another cable along
    (:meth:`~knotgraph_sim.learned.LearnedPerception.drags_other_cable`), the pull stops and the
    next move is a Node Deletion whatever h says. h takes an entangled cable for a
    semi-disentangled one mostly on knot types it was not trained on; dropping such a cable in
    the termination area is failure D.

    An extraction after which the in-play mask is unchanged (it touched nothing: the grasp
    landed just past the cable's tip) is retried 5 mm further in from the tip per retry
    (:meth:`~knotgraph_sim.learned.LearnedPerception.inset`); the same image would otherwise
    give the same grasp until the budget ran out.

    Each call of :func:`learned_policy` has its own memory of the stop and the retries: use a
    new policy for every episode.
    """
    stopped = [False]  # the last extraction was stopped by the guard
    touched: dict[str, Any] = {"mask": None, "retries": 0}  # the last extraction's scene

    def policy(scene: Scene, image: FloatArray, state: PlannerState) -> Step:
        del scene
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
        touched["mask"] = pred.mask if proposal.kind == "cable_extraction" else None
        info: dict[str, Any] = {"after_guard_stop": True} if stopped[0] else {}
        if touched["retries"]:
            info["retry"] = touched["retries"]
        stopped[0] = False
        pull_guard = None
        if guard and proposal.kind == "cable_extraction":
            grasp = pred.keypoints["right"].refined

            def pull_guard(now: FloatArray) -> bool:
                stopped[0] = bool(perception.drags_other_cable(image, now, grasp))
                return stopped[0]

        return Step(
            proposal.kind,
            proposal.action,
            idle=proposal.idle,
            pull_guard=pull_guard,
            info={
                "semi_probability": round(pred.semi_probability, 3),
                "ms": round(1000 * pred.timings["total"], 1),
                **info,
            },
        )

    return policy


@dataclass
class LoopResult:
    """The outcome of one episode of :func:`run_policy_episode`."""

    knot: str
    seed: int
    policy: str
    success: bool
    failure_mode: str | None
    moves: int = 0
    recoveries: int = 0
    wall_time: float = 0.0
    kinds: list[str] = field(default_factory=list)
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)


def run_policy_episode(
    knot: str,
    policy: Policy,
    *,
    policy_name: str = "policy",
    seed: int = 0,
    budget: int | None = None,
    colours: tuple[str, ...] = ("red", "white"),
    max_recoveries: int = 6,
) -> LoopResult:
    """Run one closed-loop episode with `policy` choosing every move from the rendered image.

    Parameters
    ----------
    knot : str
        A ``knotgraph.catalog`` knot name or a built-in scene (see ``resolve_knot``).
    policy : callable
        :func:`ground_truth_policy` or :func:`learned_policy(perception) <learned_policy>`.
    policy_name : str
        Stored in the result.
    seed : int
        Seeds the catalogue variant and the layout's random rotation and shift.
    budget : int, optional
        Largest number of planner moves (default by tier: 20 for Tier 0-1, 30 above).
    colours : tuple of str
        Per-cable colours, cycled.
    max_recoveries : int
        Stop (failure C) after this many recovery actions.

    Returns
    -------
    LoopResult
        Success means every cable reached the termination area disentangled and the policy then
        said ``done``.
    """
    t0 = time.perf_counter()
    spec = resolve_knot(knot, seed)
    limit = budget if budget is not None else BUDGETS.get(spec.tier, 30)

    def decide(scene: Scene, state: PlannerState) -> Decision:
        step = policy(scene, scene.render(), state)
        return Decision(
            step.kind,
            step.action,
            refine=step.refine,
            hold_top=step.hold_top,
            idle=step.idle,
            pull_guard=step.pull_guard,
            info=step.info,
        )

    episode = run_episode(
        spec,
        seed=seed,
        budget=limit,
        colours=colours,
        max_recoveries=max_recoveries,
        policy=decide,
        policy_name=policy_name,
    )
    kinds = [a["kind"] for a in episode.actions if a["kind"] not in ("wedge_recovery", "repose")]
    return LoopResult(
        spec.name,
        seed,
        policy_name,
        episode.success,
        episode.failure_mode,
        moves=episode.reidemeister_actions + episode.disentangling_actions,
        recoveries=episode.recovery_actions,
        wall_time=round(time.perf_counter() - t0, 2),
        kinds=kinds,
        note=episode.note[:200],
    )


#: The failure mode of an episode whose task failed on every attempt (as ``knotgraph-sim bench``).
TASK_FAILED = "task-failed"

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
        task.knot, policy, policy_name=task.policy, seed=task.seed, budget=task.budget
    )
    return {**res.to_dict(), **task.key(), "tier": task.tier}
