"""knotgraph_sim: run knotgraph's plans on a simulated two-armed surgical robot (PyBullet)."""

from knotgraph.exceptions import MissingDependencyError

try:
    import pybullet as _pybullet  # noqa: F401
except ImportError as _err:  # pragma: no cover - exercised only without the extra
    raise MissingDependencyError("knotgraph_sim (the cable simulator)", "sim", "pybullet") from _err

from knotgraph_sim._scene import (
    CABLE_COLOURS,
    CABLE_LENGTH,
    CABLE_RADIUS,
    CableBody,
    Camera,
    PhysicsParams,
    Scene,
    StabilityReport,
    Workspace,
)

__all__ = [
    "CABLE_COLOURS",
    "CABLE_LENGTH",
    "CABLE_RADIUS",
    "CableBody",
    "Camera",
    "PhysicsParams",
    "Scene",
    "StabilityReport",
    "Workspace",
]
