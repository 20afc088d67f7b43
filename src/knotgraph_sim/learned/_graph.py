"""Graph perception: the graph camera's image to a :class:`knotgraph.Configuration`.

Layers, each its own function: the learned link detector finds the cable links the camera
sees (:func:`~._linknet.detect_links`), the tracer chains them from tip to tip
(:func:`~._trace.chain_links`), the over/under network decides each crossing's order from a
crop (:class:`~._overunder.OverUnder`), and :func:`knotgraph.from_stacked_polylines` builds the
configuration. :func:`knotgraph.plan_next_move` then plans from pixels with the analytic
planner. One checkpoint holds both networks (:func:`save_graph_checkpoint`).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

import knotgraph
from knotgraph import ArmAction, CableExtraction, Configuration, Move
from knotgraph.exceptions import CheckpointError, InvalidArgumentError, MissingDependencyError
from knotgraph_sim._decision import Decision, Observation, Policy
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._perception import GroundTruthPerception
from knotgraph_sim._primitives import END_INSET
from knotgraph_sim._scene import Camera, Workspace
from knotgraph_sim.learned._graph_data import GRAPH_CAMERA
from knotgraph_sim.learned._ood import GRAPH_LIMITS, _checked, check_image
from knotgraph_sim.learned._overunder import grey_image
from knotgraph_sim.learned._sensing import ImageSensing, unchanged
from knotgraph_sim.learned._trace import Traced, TraceSettings, cable_pixels, chain_links

if TYPE_CHECKING:
    import torch

__all__ = ["GraphPerception", "graph_policy", "save_graph_checkpoint"]

MERGE_RADIUS = GroundTruthPerception.merge_radius
"""Crossings closer than this (m, a cable diameter) are one stacked crossing (as the ground
truth's :class:`~knotgraph_sim.GroundTruthPerception` merges them)."""


def save_graph_checkpoint(
    path: str | Path,
    links: dict[str, torch.Tensor],
    over_under: dict[str, torch.Tensor],
    record: dict[str, Any],
) -> None:
    """Write both networks' weights and a JSON record to `path` (weights-only loadable),
    with its ``.sha256`` file."""
    import torch

    from knotgraph_sim.learned._infer import write_checkpoint_sha256
    from knotgraph_sim.learned._overunder import CROP

    settings = {"format": 1, "kind": "graph-perception", "crop": CROP}
    blob = {
        "settings": json.dumps(settings),
        "record": json.dumps(record, default=str),
        "links": {k: v.float().cpu() for k, v in links.items()},
        "over_under": {k: v.float().cpu() for k, v in over_under.items()},
    }
    torch.save(blob, str(path))
    write_checkpoint_sha256(path)


class GraphPerception:
    """Turn a graph-camera image into the crossing graph the planner reads.

    Parameters
    ----------
    checkpoint : str or Path
        A file written by :func:`save_graph_checkpoint` (read with ``weights_only=True``,
        checked against its ``.sha256`` file where there is one).
    camera : Camera
        The camera the images come from (its pixel <-> workspace map); by default
        :data:`~knotgraph_sim.learned.GRAPH_CAMERA`.
    settings : TraceSettings
        The tracer's sizes.
    threads : int
        torch CPU threads.
    check_inputs : bool
        Refuse images unlike the survey photographs the networks were trained on
        (:func:`~knotgraph_sim.learned.check_image` with
        :data:`~knotgraph_sim.learned._ood.GRAPH_LIMITS`): :meth:`observe` then raises
        :class:`~knotgraph_sim.learned.OutOfDistributionError` naming what is off, instead of
        returning a confident graph.

    Examples
    --------
    >>> path = "models/graph-perception/graph-perception.pt"
    >>> perception = GraphPerception(path)  # doctest: +SKIP
    >>> config = perception.observe(image)  # doctest: +SKIP
    >>> knotgraph.plan_next_move(config)  # doctest: +SKIP
    """

    def __init__(
        self,
        checkpoint: str | Path,
        *,
        camera: Camera = GRAPH_CAMERA,
        settings: TraceSettings | None = None,
        threads: int = 1,
        check_inputs: bool = True,
    ) -> None:
        try:
            import torch
        except ImportError as err:
            raise MissingDependencyError(
                "knotgraph_sim.learned.GraphPerception", "perception", "torch"
            ) from err

        from knotgraph_sim.learned._infer import safe_load
        from knotgraph_sim.learned._linknet import link_net
        from knotgraph_sim.learned._overunder import CROP, OverUnder

        blob = safe_load(checkpoint)
        try:
            settings_blob = json.loads(blob["settings"])
            links, over_under = blob["links"], blob["over_under"]
        except (KeyError, TypeError, ValueError) as err:
            raise CheckpointError(
                f"checkpoint {str(checkpoint)!r} is not a graph-perception checkpoint"
            ) from err
        if settings_blob.get("kind") != "graph-perception" or settings_blob.get("crop") != CROP:
            raise CheckpointError(
                f"checkpoint {str(checkpoint)!r} is not a graph-perception checkpoint of this "
                f"version (settings {settings_blob})"
            )
        torch.set_num_threads(threads)
        self.path = str(checkpoint)
        self.camera = camera
        self.settings = settings or TraceSettings()
        self.check_inputs = check_inputs
        self.record: dict[str, Any] = json.loads(blob.get("record", "{}"))
        self._links = link_net()
        self._links.load_state_dict(links)
        self._links.eval()
        self.over_under = OverUnder.from_state(over_under)

    def __repr__(self) -> str:
        return f"GraphPerception({self.path!r})"

    # -- layers -----------------------------------------------------------------------------

    def _checked(self, image: object) -> npt.NDArray[np.uint8]:
        return _checked(image, self.camera)  # the OOD check's own dtype and size check

    def trace(self, image: npt.NDArray[Any]) -> Traced:
        """The traced cables in pixels (links found by the network, chained tip to tip)."""
        from knotgraph_sim.learned._linknet import detect_links

        img = self._checked(image)
        mask = cable_pixels(img, self.camera, self.settings)
        links, axes, _ = detect_links(self._links, img)
        return chain_links(links, axes, mask, self.settings)

    def polylines(self, image: npt.NDArray[Any]) -> list[FloatArray]:
        """Each traced cable's centreline in workspace metres (N, 2), in trace order."""
        cam = self.camera
        return [
            np.array([cam.pixel_to_workspace(float(u), float(v)) for u, v in path])
            for path in self.trace(image).paths
        ]

    def configuration(self, image: npt.NDArray[Any], lines: Sequence[FloatArray]) -> Configuration:
        """The configuration of `lines` (from :meth:`polylines`), each crossing's order
        decided on `image` by the over/under network."""
        img = self._checked(image)
        names = [str(k) for k in range(len(lines))]
        if not lines:
            return Configuration(cables=())
        by_name = dict(zip(names, lines, strict=True))
        grey = grey_image(img)

        def stacks(
            point: tuple[float, float], passes: Sequence[tuple[str, int]]
        ) -> list[tuple[str, int]]:
            dirs = [_direction_at(by_name[name], point, occ) for name, occ in passes]
            wins = [0.0] * len(passes)
            for i in range(len(passes)):
                for j in range(i + 1, len(passes)):
                    p = self.over_under.upper(grey, self.camera, point, dirs[i], dirs[j])
                    wins[i] += p
                    wins[j] += 1.0 - p
            order = sorted(range(len(passes)), key=lambda k: (-wins[k], k))
            return [tuple(passes[k]) for k in order]  # type: ignore[misc]

        b = Workspace().bounds
        return knotgraph.from_stacked_polylines(
            list(lines),
            stacks,
            names=names,
            bounds=(b.xmin, b.ymin, b.xmax, b.ymax),
            merge_radius=MERGE_RADIUS,
            degenerate="perturb",
        )

    def observe(self, image: npt.NDArray[Any]) -> Configuration:
        """The crossing graph of the cables in `image` (uint8 (H, W, 3) from the camera).

        Raises
        ------
        knotgraph.exceptions.InvalidArgumentError
            The image is not the camera's size or not uint8.
        OutOfDistributionError
            With `check_inputs`, the image is unlike the survey photographs trained on.
        knotgraph.exceptions.GeometryError
            The traced centrelines cannot form a configuration.
        """
        img = self._checked(image)
        if self.check_inputs:
            no_tools = np.zeros(img.shape[:2], dtype=bool)  # photographed with the arms away
            check_image(img, self.camera, limits=GRAPH_LIMITS, tools=no_tools).raise_if_unlike()
        return self.configuration(img, self.polylines(img))


def _direction_at(line: FloatArray, point: tuple[float, float], occurrence: int) -> float:
    """The direction (radians) of `line`'s `occurrence`-th pass near `point` (counted from
    end 0): runs of consecutive segments within a diameter of the point are its passes."""
    a, b = line[:-1], line[1:]
    d = b - a
    t = np.clip(
        ((np.asarray(point) - a) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-18), 0, 1
    )
    dist = np.hypot(*(a + t[:, None] * d - np.asarray(point)).T)
    near = np.nonzero(dist < MERGE_RADIUS * 1.5)[0]
    if not len(near):
        near = np.array([int(np.argmin(dist))])
    runs = np.split(near, np.nonzero(np.diff(near) > 1)[0] + 1)
    run = runs[min(occurrence, len(runs) - 1)]
    k = int(run[np.argmin(dist[run])])
    return math.atan2(float(d[k, 1]), float(d[k, 0]))


def graph_policy(
    perception: GraphPerception,
    planner: Callable[..., Move] = knotgraph.plan_next_move,
    *,
    guard: bool = True,
) -> Policy:
    """A pixels-only policy: graph perception on the survey photograph, then the planner.

    Each decision photographs the workspace with the perception's camera, the arms out of view
    (:meth:`Observation.photograph <knotgraph_sim.Observation.photograph>`), builds the crossing
    graph from that image alone and plans on it with `planner` (``planner(config,
    state=state)``, IRON-MAN's :func:`knotgraph.plan_next_move` by default). Grasps go where
    the perceived centrelines put them: no refinement on the true centrelines, and no arm is
    told which simulated cable it is meant for.

    With `guard`, a Cable Extraction is watched by the overhead camera as it pulls
    (:class:`~knotgraph_sim.learned.DragGuard`, colour-free): the pull stops when cable away
    from the pulled cable's perceived centreline moves along with it. The next decision plans
    afresh on a new photograph.

    An extraction after which the overhead image's cable is unchanged (the jaws closed on
    nothing: a perceived end a little off the cable's) is planned again from the same image;
    the retry grasps :data:`~knotgraph_sim._primitives.END_INSET` (5 mm) further along the
    perceived centreline from that end per retry, the pull ending where planned (recorded as
    ``"retry"``; the keypoint policy's rule). Each call has its own memory: use a new policy
    per episode.
    """
    sensing = ImageSensing()
    last: dict[str, Any] = {"mask": None, "retries": 0}  # the last extraction's scene

    def policy(observation: Observation) -> Decision:
        image = observation.photograph(perception.camera, robot=False)
        config = perception.observe(image)
        move = planner(config, state=observation.state)
        decision = Decision.from_move(move, config)
        extraction = isinstance(move, CableExtraction)
        now = sensing.cable(observation.image) if extraction or last["mask"] is not None else None
        same = last["mask"] is not None and now is not None and unchanged(last["mask"], now)
        last["retries"] = last["retries"] + 1 if same and extraction else 0
        last["mask"] = now if extraction else None
        pull_guard, info = None, dict(decision.info)
        if isinstance(move, CableExtraction) and decision.action is not None:
            line = cable_line(config, move.cable)
            if last["retries"]:
                right = inset_along(decision.action.right, line, last["retries"] * END_INSET)
                decision = dataclasses.replace(
                    decision, action=decision.action._replace(right=right)
                )
                info["retry"] = last["retries"]
            if guard:
                pull_guard = sensing.drag_guard(observation.image, line)
        return dataclasses.replace(
            decision, refine=False, cables=(None, None), pull_guard=pull_guard, info=info
        )

    return policy


def inset_along(grasp: ArmAction, line: FloatArray, depth: float) -> ArmAction:
    """`grasp` moved `depth` metres along `line` (N, 2) from the line's end nearer it, the
    motion's end kept (a retried extraction still pulls to the termination point).

    Examples
    --------
    >>> import numpy as np
    >>> from knotgraph import ArmAction
    >>> line = np.array([[0.0, 0.0], [0.1, 0.0]])
    >>> moved = inset_along(ArmAction(0.1, 0.0, 0.0, 0.05, 0.0, True), line, 0.01)
    >>> round(moved.x, 9), round(moved.x + moved.dx, 9)  # 1 cm in; the pull ends as before
    (0.09, 0.15)
    """
    pts = np.asarray(line, dtype=float)
    if np.hypot(*(pts[-1] - (grasp.x, grasp.y))) < np.hypot(*(pts[0] - (grasp.x, grasp.y))):
        pts = pts[::-1]
    steps = np.hypot(*np.diff(pts, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    s = min(depth, float(arc[-1]))
    x, y = np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])
    end = (grasp.x + grasp.dx, grasp.y + grasp.dy)
    return grasp._replace(x=float(x), y=float(y), dx=end[0] - float(x), dy=end[1] - float(y))


def cable_line(config: Configuration, cable: str) -> FloatArray:
    """`cable`'s centreline (N, 2) in `config`'s geometry: its segments end to end."""
    names = [cb.name for cb in config.cables]
    geometry = config.geometry
    if cable not in names or geometry is None or geometry.edges is None:
        raise InvalidArgumentError(f"the configuration has no centreline for cable {cable!r}")
    segments = [np.asarray(e, dtype=float) for e in geometry.edges[names.index(cable)] if e]
    if not segments:
        raise InvalidArgumentError(f"the configuration has no centreline for cable {cable!r}")
    return np.concatenate(segments)
