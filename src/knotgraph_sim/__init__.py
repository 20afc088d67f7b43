"""knotgraph_sim: run knotgraph's plans on a simulated two-armed surgical robot (PyBullet).

Importing this package needs the ``sim`` extra (``pip install 'knotgraph[sim]'``); without
PyBullet it raises :class:`knotgraph.exceptions.MissingDependencyError` saying so.
"""

from knotgraph.exceptions import MissingDependencyError

try:
    import pybullet as _pybullet  # noqa: F401
except ImportError as _err:
    raise MissingDependencyError("knotgraph_sim (the cable simulator)", "sim", "pybullet") from _err

from knotgraph_sim._decision import (
    Decision,
    Observation,
    Policy,
    RobotState,
    ground_truth_policy,
    planner_policy,
)
from knotgraph_sim._episode import (
    BUDGETS,
    DECISION_TIMEOUT,
    Episode,
    EpisodeResult,
    StepResult,
    budget_for,
    demo_episode,
    run_demo_episode,
    run_episode,
)
from knotgraph_sim._knots import BUILTIN_KNOTS, KnotSpec, builtin_knot, resolve_knot
from knotgraph_sim._perception import GroundTruthPerception, Perception
from knotgraph_sim._primitives import (
    ActionReport,
    ArmReport,
    ExecutionPlan,
    Executor,
    GraspRefiner,
    loki_refine,
)
from knotgraph_sim._referee import FailureMode, dropped_entangled, referee_extractions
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
from knotgraph_sim._sensing import RecoverySensing, SceneSensing

__all__ = [
    "BUDGETS",
    "BUILTIN_KNOTS",
    "CABLE_COLOURS",
    "CABLE_LENGTH",
    "CABLE_RADIUS",
    "DECISION_TIMEOUT",
    "JOINT_LIMITS",
    "ActionReport",
    "ArmReport",
    "CableBody",
    "Camera",
    "Decision",
    "Episode",
    "EpisodeResult",
    "ExecutionPlan",
    "Executor",
    "FailureMode",
    "GraspRefiner",
    "GroundTruthPerception",
    "KnotSpec",
    "Observation",
    "Perception",
    "PhysicsParams",
    "Policy",
    "PsmArm",
    "RecoverySensing",
    "Robot",
    "RobotState",
    "Scene",
    "SceneSensing",
    "StabilityReport",
    "StepResult",
    "ToolTip",
    "Workspace",
    "budget_for",
    "builtin_knot",
    "demo_episode",
    "dropped_entangled",
    "ground_truth_policy",
    "loki_refine",
    "planner_policy",
    "psm_urdf",
    "referee_extractions",
    "resolve_knot",
    "run_demo_episode",
    "run_episode",
    "write_psm_urdf",
]
