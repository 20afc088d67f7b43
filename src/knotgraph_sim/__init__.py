"""knotgraph_sim: run knotgraph's plans on a simulated two-armed surgical robot (PyBullet).

Importing this package needs the ``sim`` extra (``pip install 'knotgraph[sim]'``); without
PyBullet it raises :class:`knotgraph.exceptions.MissingDependencyError` saying so.
"""

from knotgraph.exceptions import MissingDependencyError

try:
    import pybullet as _pybullet  # noqa: F401
except ImportError as _err:
    raise MissingDependencyError("knotgraph_sim (the cable simulator)", "sim", "pybullet") from _err

from knotgraph_sim._episode import (
    BUILTIN_KNOTS,
    EpisodeResult,
    KnotSpec,
    builtin_knot,
    demo_episode,
    run_demo_episode,
    run_episode,
)
from knotgraph_sim._perception import GroundTruthPerception, Perception
from knotgraph_sim._primitives import ActionReport, ArmReport, Executor, loki_refine
from knotgraph_sim._robot import JOINT_LIMITS, PsmArm, Robot, ToolTip, psm_urdf, write_psm_urdf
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
    "BUILTIN_KNOTS",
    "CABLE_COLOURS",
    "CABLE_LENGTH",
    "CABLE_RADIUS",
    "JOINT_LIMITS",
    "ActionReport",
    "ArmReport",
    "CableBody",
    "Camera",
    "EpisodeResult",
    "Executor",
    "GroundTruthPerception",
    "KnotSpec",
    "Perception",
    "PhysicsParams",
    "PsmArm",
    "Robot",
    "Scene",
    "StabilityReport",
    "ToolTip",
    "Workspace",
    "builtin_knot",
    "demo_episode",
    "loki_refine",
    "psm_urdf",
    "run_demo_episode",
    "run_episode",
    "write_psm_urdf",
]
