"""What the between-move recoveries sense: :class:`RecoverySensing` and the simulator's own.

An :class:`~knotgraph_sim.Episode` re-poses the cable mass when it nears the workspace limits
(once between moves). Whether it is time, and where to grasp the mass, is sensed by a
:class:`RecoverySensing` from the same :class:`~knotgraph_sim.Observation` the policy gets:
:class:`SceneSensing` reads the simulator's centrelines (the paper senses analytically); a
pixels-only episode is given one that reads only the camera image and the robot's state
(:class:`knotgraph_sim.learned.ImageSensing`). The wedge trigger is the robot's own jaw state
(:attr:`RobotState.wedged <knotgraph_sim.RobotState.wedged>`) either way.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from knotgraph import ArmAction
from knotgraph_sim._decision import Observation
from knotgraph_sim._primitives import loki_refine
from knotgraph_sim._referee import needs_repose
from knotgraph_sim._scene import Scene

__all__ = ["RecoverySensing", "SceneSensing"]


class RecoverySensing(Protocol):
    """Senses, between moves, what the re-posing recovery needs."""

    def needs_repose(self, observation: Observation) -> bool:
        """Whether the cable mass is far enough from w_c (or out) to re-pose it now."""
        ...

    def repose_grasp(self, observation: Observation) -> ArmAction | None:
        """Where to grasp the cable mass (x, y and jaw angle; no motion), or None: none seen."""
        ...


class SceneSensing:
    """The simulator's own sensing (privileged): the centrelines of the cables in play.

    Re-pose when :func:`~knotgraph_sim._referee.needs_repose` says so; grasp at the
    centrelines' centroid, refined onto the top strand there (:func:`loki_refine`).

    Examples
    --------
    >>> SceneSensing()
    SceneSensing()
    """

    def __repr__(self) -> str:
        return "SceneSensing()"

    def needs_repose(self, observation: Observation) -> bool:
        """:func:`~knotgraph_sim._referee.needs_repose` of the observation's scene."""
        return needs_repose(_scene(observation))

    def repose_grasp(self, observation: Observation) -> ArmAction | None:
        """The centrelines' centroid, refined onto the top strand there."""
        scene = _scene(observation)
        lines = list(scene.centrelines().values())
        if not lines:
            return None
        centroid = np.concatenate(lines)[:, :2].mean(axis=0)
        grab = ArmAction(float(centroid[0]), float(centroid[1]), 0.0, 0.0, 0.0, True)
        return loki_refine(scene, grab, prefer_top=True)


def _scene(observation: Observation) -> Scene:
    return observation.scene
