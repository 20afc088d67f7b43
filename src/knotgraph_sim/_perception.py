"""Perception: turning the simulated scene into a knotgraph configuration."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import knotgraph
from knotgraph import Bounds, Configuration
from knotgraph_sim._geometry import FloatArray
from knotgraph_sim._scene import Scene

__all__ = ["GroundTruthPerception", "Perception"]


@runtime_checkable
class Perception(Protocol):
    """Anything that observes a scene and returns the configuration of the cables still in play.

    The configuration must carry geometry (end and crossing positions, edge polylines, the
    workspace bounds) so the planner can fill in its action tuples.
    """

    def observe(self, scene: Scene) -> Configuration:
        """Return the configuration of the cables in the workspace (extracted ones left out)."""
        ...


@dataclass(frozen=True)
class GroundTruthPerception:
    """Read the simulated centrelines exactly, through :func:`knotgraph.from_polylines`.

    Parameters
    ----------
    merge_radius : float
        Passed to :func:`knotgraph.from_polylines`: crossings closer than this (m) form one
        stacked crossing. The default is the cable diameter.
    """

    merge_radius: float = 0.005

    def observe(self, scene: Scene) -> Configuration:
        """Return the configuration of the cables still in play, with geometry and bounds."""
        return self.configuration(scene.centrelines(), scene.workspace.bounds)

    def configuration(self, lines: Mapping[str, FloatArray], bounds: Bounds) -> Configuration:
        """The configuration of true 3D centrelines (by cable name) in `bounds`."""
        if not lines:
            return Configuration(cables=())
        b = bounds
        return knotgraph.from_polylines(
            list(lines.values()),
            names=list(lines),
            merge_radius=self.merge_radius,
            bounds=(b.xmin, b.ymin, b.xmax, b.ymax),
        )
