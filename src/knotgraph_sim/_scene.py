"""The physics scene: foam-padded stage, workspace, cables as capsule chains, overhead camera.

All lengths are metres, the stage top is the plane z = 0, x points right and y away from the
robot in the overhead image.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from knotgraph import Bounds
from knotgraph._numeric import arctan2
from knotgraph.exceptions import InvalidArgumentError, UnknownReferenceError
from knotgraph_sim._geometry import (
    FloatArray,
    joint_gaps,
    quat_from_z_to,
    resample_polyline,
    segment_distances,
)

__all__ = [
    "CABLE_COLOURS",
    "CABLE_LENGTH",
    "CABLE_RADIUS",
    "FORMER_PHYSICS",
    "CableBody",
    "Camera",
    "PhysicsParams",
    "Scene",
    "StabilityReport",
    "Workspace",
]

CABLE_LENGTH = 0.15
"""Length of one cable (an elastic hair-tie cut open), metres."""

CABLE_RADIUS = 0.0025
"""Radius of one cable (5 mm thick), metres."""

CABLE_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.80, 0.08, 0.08, 1.0),
    "white": (0.93, 0.93, 0.90, 1.0),
}


_BOUNDS = Bounds(-0.12, -0.08, 0.12, 0.08)
_TERM_AREA = Bounds(0.135, -0.07, 0.29, 0.07)
_STAGE = Bounds(-0.17, -0.17, 0.31, 0.17)


@dataclass(frozen=True)
class Workspace:
    """The manipulation workspace and the termination area to its right.

    Attributes
    ----------
    bounds : Bounds
        The manipulation rectangle (what the planner sees).
    term_area : Bounds
        The termination area, right of the workspace, where extracted cables are dropped.
    stage : Bounds
        The foam pad; a cable whose link leaves it has fallen off (failure mode A).
    """

    bounds: Bounds = _BOUNDS
    term_area: Bounds = _TERM_AREA
    stage: Bounds = _STAGE

    @property
    def w_l(self) -> tuple[float, float]:
        """The point on the left bound (middle height) where Reidemeister pulls v_l."""
        return (self.bounds.xmin, 0.5 * (self.bounds.ymin + self.bounds.ymax))

    @property
    def w_r(self) -> tuple[float, float]:
        """The point on the right bound where Reidemeister pulls v_r."""
        return (self.bounds.xmax, 0.5 * (self.bounds.ymin + self.bounds.ymax))

    @property
    def w_c(self) -> tuple[float, float]:
        """The centre of the workspace (re-posing and wedge recovery target)."""
        return (
            0.5 * (self.bounds.xmin + self.bounds.xmax),
            0.5 * (self.bounds.ymin + self.bounds.ymax),
        )

    @property
    def p_term(self) -> tuple[float, float]:
        """The drop point, 2 cm in from the far (right) side of the termination area.

        Cable Extraction pulls the grasped end there, so the 15 cm cable trailing behind it
        comes to lie in the 15.5 cm wide area.
        """
        t = self.term_area
        return (t.xmax - 0.02, 0.5 * (t.ymin + t.ymax))

    def escaped(self, xy: FloatArray, margin: float) -> bool:
        """Whether any point of `xy` lies outside both the bounds (+- margin) and the
        termination area: a cable there has left the reachable workspace (failure mode A)."""
        ok = self.in_bounds(xy, margin=margin) | self.in_bounds(xy, area=self.term_area)
        return not bool(ok.all())

    def in_bounds(self, xy: FloatArray, area: Bounds | None = None, margin: float = 0.0) -> NDBool:
        """Return, per row of `xy`, whether it lies in `area` (default: the bounds) +- margin."""
        b = self.bounds if area is None else area
        pts = np.atleast_2d(xy)
        return np.asarray(
            (pts[:, 0] >= b.xmin - margin)
            & (pts[:, 0] <= b.xmax + margin)
            & (pts[:, 1] >= b.ymin - margin)
            & (pts[:, 1] <= b.ymax + margin),
            dtype=bool,
        )


NDBool = np.ndarray


@dataclass(frozen=True)
class PhysicsParams:
    """The PyBullet settings and the cable and grasp model of the simulated scene.

    Attributes
    ----------
    links_per_cable : int
        Capsule bodies per 15 cm cable (30 gives 5 mm segments).
    time_step : float
        Physics step, seconds (240 Hz); control ticks, step hooks and ``Scene.steps`` count
        these.
    sub_steps : int
        PyBullet steps per physics step, each ``time_step / sub_steps`` long (1 to 16), the
        joint springs applied before each. The constraint solver does not converge on a
        30-link chain in one 240 Hz step: a straight cable dragged by one end at the pull speed
        (9 cm/s) stretches 9.6 % at 1 sub-step, 2.1 % at 2, 0.74 % at 3 and 0.25 % at 4 (20
        solver iterations; 0.03 % at the default 4 sub-steps and 40 iterations), against
        about 0.1 % for a real hair-tie (its friction drag, about 0.02 N, over
        ``axial_stiffness``). Each sub-step costs about one step of the same solver iterations
        (``benchmarks/sim_physics.py --drag``, ``benchmarks/SIM_RESULTS.md``).
    solver_iterations : int
        Constraint solver iterations per PyBullet step. 40 by default: at 20, strands pulled
        tight against each other in a knot were squeezed to under half a diameter between their
        axes (the referee's pass-through) in 3 of 96 benchmark episodes; 40 removed all three
        at about 1.4x the cost of a step (``benchmarks/SIM_RESULTS.md``).
    joint_max_force : float
        Force limit of the point-to-point constraints joining links (N). It is never reached:
        the chain's stretch is the solver's, see `sub_steps`.
    cable_mass : float
        Mass of one cable, kg (a rubber hair-tie of this size weighs about 3 g).
    cable_friction, table_friction : float
        Lateral friction coefficients.
    rolling_friction : float
        Rolling friction on cable links (without it capsules roll and the ends creep).
    contact_breaking_threshold : float
        Contact breaking threshold (m); PyBullet's 2 cm default halves the speed.
    bending_stiffness, twisting_stiffness : float
        Linear angular springs (N m / rad) at every joint towards a straight, untwisted rest
        shape, applied as equal and opposite torques on the two joined links before every
        PyBullet step (the point-to-point constraints carry no stiffness of their own). 1e-5
        bends a link by about a radian under the weight of a few centimetres of cable; a real
        hair-tie's ``EI / segment`` is about 1e-2, which straightens a laid knot that friction
        here cannot hold (1e-4 already does; see ``benchmarks/SIM_RESULTS.md``).
        Twisting is 2/3 of bending (rubber: ``GJ / EI = 1 / (1 + nu)``, ``nu`` about 0.5).
    bend_limit : float or None
        The bend (radians) past which a joint's bending spring stiffens by
        `bend_limit_stiffness`: a 5 mm cable cannot fold tighter than a radius of about its own
        radius (2.5 mm: 2 rad, 115 degrees, over a 5 mm link), but the capsule chain's joined
        links do not collide, so without a limit a dragged cable could fold 180 degrees at one
        joint (``benchmarks/SIM_RESULTS.md``: HULK ``carrick_bend`` 1008). 105 degrees by
        default, above every joint of the laid catalogue knots (at most 98 degrees) and below
        the real fold. The joints next to a grasped link have no limit: closed jaws hold the
        cable at the angle they closed on, as a clamp's edge does. ``None``: no limit (the
        former cable).
    bend_limit_stiffness : float
        The extra bending stiffness (N m / rad) past `bend_limit`: 1e-3, 100 times
        `bending_stiffness`, presses back with about 1.3e-3 N m from a 180 degree fold (as
        much as 0.5 N, more than the grasp holds, pulling across a link) and is stable with 4
        sub-steps (PyBullet holds 1e-2).
    axial_stiffness : float
        ``EA`` (N) of the cable's force-extension law, ``tension = EA * strain``: what the
        jaws feel (see `tension_stop`). A 5 mm elastic hair-tie: rubber ``E`` about 1-1.5 MPa
        over about 20 mm^2, a fabric sleeve stiffening it, about 15-30 N; 20 N by default.
        The capsule chain's own stretch is the solver's (`sub_steps`), so the law is applied
        by the robot's sensing, not by the physics: the grasp stops or lets go before the
        chain is stretched further than the law allows at the grasp's force.
    tension_stop : float or None
        A pulling arm stops where the tension it feels (`axial_stiffness` times the strain of
        the grasped cable on the longer side of the grasp) exceeds this (N, default 0.3: 1.5 %
        strain), and its grasp slips (is released, the arm reports ``slipped``) where the
        tension exceeds `grasp_max_force`. ``None``: the former lag rule (stop where the
        grasped link trails the jaws by ``TENSION_LAG``, slip by `grasp_slip_lag`), which on a
        capsule chain never fires before the cable has stretched by up to 1.8x.
    grasp_max_force : float
        Force limit (N) of a grasp: the fixed constraint from the closed jaws to the grasped
        link (PyBullet ``changeConstraint(..., maxForce=...)``), and with `tension_stop` the
        tension at which the grasp slips. Default 1 N: a needle driver's clamp of 1-2 N at
        friction 0.6 holds about 0.6-1.2 N along the cable.
    grasp_slip_lag : float or None
        The lag rule of slipping, which applies beside the tension rule (with `tension_stop`
        a grasp also slips past `grasp_max_force`). ``None``: the grasp slips where the grasped
        link's centre is more than ``SLIP_LAG`` (25 mm, in :mod:`~knotgraph_sim._primitives`)
        from the jaws' tip. A number (m): it slips where the link has moved more than that from
        where the jaws fixed it.
    jaw_collisions : bool
        Whether the jaws are collision bodies (default): they push the cables they meet, open
        jaws straddle a cable, and a grasp closes on the links between the jaws (see
        :meth:`~knotgraph_sim._robot.Robot.between_jaws`); the links a grasp or a pin holds
        are exempt from the holding jaws' collisions until the tool is lifted away. False:
        the jaws touch nothing (the former tools).
    jaw_stiffness, jaw_damping : float or None, float
        The jaws' contact with a cable as a spring (N/m) and damper (N s/m): 300 N/m pushes
        with 0.3 N (the tension stop) at a millimetre, near-critically damped (0.3 N s/m;
        critical is 0.35 for a 0.1 g link).
        The arms are kinematic, so a rigid jaw pushes with whatever force it takes: a strand
        trapped between a moving jaw and another strand was pressed through that strand (the
        referee's pass-through, ``benchmarks/SIM_RESULTS.md``); a compliant jaw sinks into the
        trapped strand instead (a tool artefact, not a change of the cables' topology) and
        still pushes a free strand along (``tests/sim/test_jaws.py``: a strand trapped
        against a fixed one keeps 0.75 of a diameter from it at 300 N/m, 0.52 at 1000, 0.31
        rigid; a free cable swept by 2 cm moves 1.4 cm either way). ``None``: rigid
        (PyBullet's default contact).
    """

    links_per_cable: int = 30
    time_step: float = 1.0 / 240.0
    solver_iterations: int = 40
    sub_steps: int = 4
    joint_max_force: float = 20.0
    cable_mass: float = 0.003
    cable_friction: float = 0.6
    table_friction: float = 0.8
    rolling_friction: float = 1e-4
    contact_breaking_threshold: float = 0.002
    bending_stiffness: float = 1e-5
    twisting_stiffness: float = 0.67e-5
    bend_limit: float | None = math.radians(105.0)
    bend_limit_stiffness: float = 1e-3
    grasp_max_force: float = 1.0
    grasp_slip_lag: float | None = None
    axial_stiffness: float = 20.0
    tension_stop: float | None = 0.3
    jaw_collisions: bool = True
    jaw_stiffness: float | None = 300.0
    jaw_damping: float = 0.3

    def __post_init__(self) -> None:
        if not isinstance(self.jaw_collisions, bool):
            raise InvalidArgumentError(
                "PhysicsParams.jaw_collisions must be a bool, not "
                f"{type(self.jaw_collisions).__name__}"
            )
        if isinstance(self.sub_steps, bool) or not isinstance(self.sub_steps, int):
            raise InvalidArgumentError(
                f"PhysicsParams.sub_steps must be an int, not {type(self.sub_steps).__name__}"
            )
        if not 1 <= self.sub_steps <= 16:
            raise InvalidArgumentError(
                f"PhysicsParams.sub_steps must lie in [1, 16], not {self.sub_steps}"
            )
        if self.bend_limit is not None and not (
            isinstance(self.bend_limit, (int, float))
            and not isinstance(self.bend_limit, bool)
            and 0 < self.bend_limit < math.pi
        ):
            raise InvalidArgumentError(
                "PhysicsParams.bend_limit must be None or an angle in (0, pi) radians, "
                f"not {self.bend_limit!r:.100}"
            )
        for name in (
            "bend_limit_stiffness",
            "grasp_max_force",
            "grasp_slip_lag",
            "axial_stiffness",
            "tension_stop",
            "jaw_stiffness",
            "jaw_damping",
        ):
            value = getattr(self, name)
            if name in ("grasp_slip_lag", "tension_stop", "jaw_stiffness") and value is None:
                continue
            if (
                not isinstance(value, (int, float))
                or isinstance(value, bool)
                or not math.isfinite(value)
                or value <= 0
            ):
                raise InvalidArgumentError(
                    f"PhysicsParams.{name} must be a positive finite number, not {value!r:.100}"
                )


FORMER_PHYSICS = PhysicsParams(
    sub_steps=1,
    solver_iterations=20,
    tension_stop=None,
    grasp_max_force=4.0,
    jaw_collisions=False,
    bend_limit=None,
)
"""The physics before issue #14 (one PyBullet step per step, 20 iterations, a 4 N grasp stopped and
slipped by the grasped link's lag, jaws that touch nothing): kept to show what the tug test and
the benchmarks reject."""


@dataclass
class CableBody:
    """One simulated cable: its capsule link bodies (end 0 first) and joint constraints."""

    name: str
    colour: str
    links: list[int]
    joints: list[int]
    segment_length: float
    extracted: bool = False


@dataclass(frozen=True)
class Camera:
    """An overhead pinhole camera looking straight down, with its pixel <-> workspace maps.

    Pixel (u, v) has u to the right and v down; workspace x is right and y is up in the image.
    """

    width: int = 640
    height: int = 480
    centre: tuple[float, float] = (0.075, 0.0)
    eye_height: float = 0.60
    view_height: float = 0.325
    """Workspace extent (m) covered by the image's height at z = 0."""

    @property
    def fov_deg(self) -> float:
        """Vertical field of view in degrees."""
        return math.degrees(2.0 * math.atan(0.5 * self.view_height / self.eye_height))

    @property
    def metres_per_pixel(self) -> float:
        """Pixel size on the stage plane z = 0."""
        return self.view_height / self.height

    def view_matrix(self) -> list[float]:
        """The PyBullet view matrix."""
        cx, cy = self.centre
        return list(
            p.computeViewMatrix(
                cameraEyePosition=[cx, cy, self.eye_height],
                cameraTargetPosition=[cx, cy, 0.0],
                cameraUpVector=[0.0, 1.0, 0.0],
            )
        )

    def projection_matrix(self) -> list[float]:
        """The PyBullet projection matrix."""
        return list(
            p.computeProjectionMatrixFOV(
                fov=self.fov_deg,
                aspect=self.width / self.height,
                nearVal=0.1,
                farVal=self.eye_height + 0.1,
            )
        )

    def _scale(self, z: float) -> float:
        return self.metres_per_pixel * (self.eye_height - z) / self.eye_height

    @overload
    def pixel_to_workspace(self, u: float, v: float, z: float = 0.0) -> tuple[float, float]: ...

    @overload
    def pixel_to_workspace(
        self, u: NDArray[Any], v: NDArray[Any], z: float = 0.0
    ) -> tuple[NDArray[Any], NDArray[Any]]: ...

    def pixel_to_workspace(self, u: Any, v: Any, z: float = 0.0) -> tuple[Any, Any]:
        """Workspace (x, y) seen at pixel (u, v) (pixel centres at integers) on the plane `z`;
        arrays of pixels give arrays."""
        s = self._scale(z)
        x = self.centre[0] + (u + 0.5 - 0.5 * self.width) * s
        y = self.centre[1] - (v + 0.5 - 0.5 * self.height) * s
        return (x, y)

    @overload
    def workspace_to_pixel(self, x: float, y: float, z: float = 0.0) -> tuple[float, float]: ...

    @overload
    def workspace_to_pixel(
        self, x: NDArray[Any], y: NDArray[Any], z: float = 0.0
    ) -> tuple[NDArray[Any], NDArray[Any]]: ...

    def workspace_to_pixel(self, x: Any, y: Any, z: float = 0.0) -> tuple[Any, Any]:
        """Pixel (u, v) where the workspace point (x, y, z) is seen; arrays give arrays."""
        s = self._scale(z)
        u = (x - self.centre[0]) / s + 0.5 * self.width - 0.5
        v = -(y - self.centre[1]) / s + 0.5 * self.height - 0.5
        return (u, v)

    def homography(self) -> FloatArray:
        """The 3 x 3 matrix H with ``[x, y, 1] ~ H @ [u, v, 1]`` on the stage plane z = 0."""
        s = self.metres_per_pixel
        cx, cy = self.centre
        return np.array(
            [
                [s, 0.0, cx + (0.5 - 0.5 * self.width) * s],
                [0.0, -s, cy - (0.5 - 0.5 * self.height) * s],
                [0.0, 0.0, 1.0],
            ]
        )


@dataclass(frozen=True)
class StabilityReport:
    """What :meth:`Scene.check_stability` measured.

    Attributes
    ----------
    min_clearance : float
        The smallest centre-line distance between two non-adjacent links divided by the cable
        diameter (1.0 = just touching; < 1 means interpenetration).
    max_speed : float
        The largest link speed, m/s.
    max_joint_gap : float
        The largest gap between two joined link ends, m.
    finite : bool
        Whether every position is finite.
    ok : bool
        Whether all of the above are within the scene's tolerances.
    """

    min_clearance: float
    max_speed: float
    max_joint_gap: float
    finite: bool
    ok: bool


@dataclass
class Scene:
    """A PyBullet scene (DIRECT mode, headless) with the padded stage and cables.

    Parameters
    ----------
    workspace : Workspace
        Workspace bounds and termination area.
    physics : PhysicsParams
        Physics settings.
    camera : Camera
        The overhead camera.

    Examples
    --------
    >>> import numpy as np
    >>> from knotgraph_sim import Scene
    >>> scene = Scene()
    >>> line = np.array([[-0.075, 0.0, 0.0], [0.075, 0.0, 0.0]])
    >>> _ = scene.add_cable("a", line, colour="red")
    >>> scene.settle(max_time=0.5)
    >>> scene.check_stability().ok
    True
    >>> scene.close()
    """

    workspace: Workspace = field(default_factory=Workspace)
    physics: PhysicsParams = field(default_factory=PhysicsParams)
    camera: Camera = field(default_factory=Camera)
    #: Tolerated interpenetration: non-adjacent links may approach to this fraction of the
    #: diameter (0.6 = 2 mm overlap of a 5 mm cable) before a check fails.
    clearance_tolerance: float = 0.6
    #: Largest tolerated link speed (m/s) before a check calls the scene exploded.
    speed_tolerance: float = 1.5
    #: Largest tolerated gap at a link joint (m).
    joint_gap_tolerance: float = 0.003

    def __post_init__(self) -> None:
        self.client = p.connect(p.DIRECT)
        self.cables: list[CableBody] = []
        self.steps = 0
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.physics.time_step / self.physics.sub_steps,
            numSolverIterations=self.physics.solver_iterations,
            numSubSteps=0,
            erp=0.2,
            contactBreakingThreshold=self.physics.contact_breaking_threshold,
            physicsClientId=c,
        )
        self._build_stage()
        self._pair_cache: tuple[int, FloatArray, FloatArray] | None = None
        self._spring_cache: tuple[object, list[int], NDArray[np.int_]] | None = None
        self._step_hooks: list[tuple[int, Callable[[], None]]] = []
        self._owner: dict[int, CableBody] = {}
        self.clamped: set[int] = set()
        """Cable links whose orientation closed jaws fix (:meth:`ToolTip.attach`): the joints
        next to them keep the plain bending spring, without the bend limit."""

    # -- construction ---------------------------------------------------------------------

    def _build_stage(self) -> None:
        c = self.client
        s = self.workspace.stage
        half = [(s.xmax - s.xmin) / 2, (s.ymax - s.ymin) / 2, 0.01]
        centre = [(s.xmax + s.xmin) / 2, (s.ymax + s.ymin) / 2, -0.01]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=[0.16, 0.20, 0.26, 1.0], physicsClientId=c
        )
        self.stage_id = p.createMultiBody(0.0, col, vis, centre, physicsClientId=c)
        self.fixtures: list[int] = [self.stage_id]
        """The stage and its painted outlines: the scene's bodies that are not cable."""
        # Foam: high friction, a little compliance (contact stiffness / damping), no bounce.
        p.changeDynamics(
            self.stage_id,
            -1,
            lateralFriction=self.physics.table_friction,
            restitution=0.0,
            contactStiffness=2.0e4,
            contactDamping=40.0,
            physicsClientId=c,
        )
        # Painted outlines: workspace and termination area (visual only).
        for area, rgba in (
            (self.workspace.bounds, [0.30, 0.36, 0.45, 1.0]),
            (self.workspace.term_area, [0.20, 0.38, 0.25, 1.0]),
        ):
            h = [(area.xmax - area.xmin) / 2, (area.ymax - area.ymin) / 2, 0.0002]
            v = p.createVisualShape(p.GEOM_BOX, halfExtents=h, rgbaColor=rgba, physicsClientId=c)
            pos = [(area.xmax + area.xmin) / 2, (area.ymax + area.ymin) / 2, -0.0001]
            self.fixtures.append(p.createMultiBody(0.0, -1, v, pos, physicsClientId=c))

    def add_cable(
        self, name: str, centreline: FloatArray, *, colour: str = "red", lift: float = 0.0
    ) -> CableBody:
        """Add a cable along `centreline` (an (M, 3) polyline, z = height above the stage).

        The polyline is resampled to ``physics.links_per_cable`` equal segments; each becomes a
        capsule body and consecutive links are joined by point-to-point constraints. Collisions
        between joined links are disabled (their rounded ends overlap by design); all other
        pairs, within and across cables, collide.
        """
        c = self.client
        n = self.physics.links_per_cable
        pts = resample_polyline(np.asarray(centreline, dtype=float), n + 1)
        pts[:, 2] += lift
        seg = float(np.mean(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
        r = CABLE_RADIUS
        # The collision capsule's straight part is one radius shorter than the segment: joined
        # links still overlap at their joint (by half a radius each), and links two apart keep a
        # 2.5 mm gap when straight, so they can collide (stopping sharp folds) without touching.
        col = p.createCollisionShape(p.GEOM_CAPSULE, radius=r, height=seg - r, physicsClientId=c)
        rgba = list(CABLE_COLOURS[colour])
        vis = p.createVisualShape(
            p.GEOM_CAPSULE, radius=r, length=seg, rgbaColor=rgba, physicsClientId=c
        )
        mass = self.physics.cable_mass / n
        links: list[int] = []
        for i in range(n):
            a, b = pts[i], pts[i + 1]
            body = p.createMultiBody(
                mass,
                col,
                vis,
                basePosition=((a + b) / 2).tolist(),
                baseOrientation=quat_from_z_to(b - a),
                physicsClientId=c,
            )
            p.changeDynamics(
                body,
                -1,
                lateralFriction=self.physics.cable_friction,
                rollingFriction=self.physics.rolling_friction,
                spinningFriction=self.physics.rolling_friction,
                restitution=0.0,
                physicsClientId=c,
            )
            links.append(body)
        for i in range(n):
            for j in range(i + 1, min(i + 2, n)):
                p.setCollisionFilterPair(links[i], links[j], -1, -1, 0, physicsClientId=c)
        joints: list[int] = []
        for i in range(n - 1):
            cid = p.createConstraint(
                links[i],
                -1,
                links[i + 1],
                -1,
                p.JOINT_POINT2POINT,
                [0.0, 0.0, 0.0],
                [0.0, 0.0, seg / 2],
                [0.0, 0.0, -seg / 2],
                physicsClientId=c,
            )
            p.changeConstraint(cid, maxForce=self.physics.joint_max_force, physicsClientId=c)
            joints.append(cid)
        cable = CableBody(name, colour, links, joints, seg)
        self.cables.append(cable)
        self._owner.update(dict.fromkeys(links, cable))
        self._pair_cache = None
        return cable

    def lay_curves(
        self,
        curves: list[FloatArray],
        colours: list[str],
        *,
        names: list[str] | None = None,
        settle_time: float = 1.5,
    ) -> None:
        """Lay knot centrelines (catalogue curves) on the stage and let them settle.

        The curves are centred on the workspace centre, their heights are rescaled so that
        every pair of passes that overlap in the overhead view are at least one diameter apart
        (keeping the over/under order), then dropped and settled.
        """
        pts = [np.asarray(cv, dtype=float).copy() for cv in curves]
        allp = np.concatenate(pts)
        mid = (allp.min(axis=0) + allp.max(axis=0)) / 2
        shift = np.array([self.workspace.w_c[0] - mid[0], self.workspace.w_c[1] - mid[1], 0.0])
        n = self.physics.links_per_cable
        res = [resample_polyline(cv + shift, n + 1) for cv in pts]
        zmin = min(float(cv[:, 2].min()) for cv in res)
        scale = _height_scale(res, 2.0 * CABLE_RADIUS * 1.15)
        for cv in res:
            cv[:, 2] = CABLE_RADIUS + 0.0005 + (cv[:, 2] - zmin) * scale
        for k, cv in enumerate(res):
            name = names[k] if names else "abcdefgh"[k]
            self.add_cable(name, cv, colour=colours[k % len(colours)])
        self.settle(max_time=settle_time)

    # -- stepping -------------------------------------------------------------------------

    def step(self, count: int = 1) -> None:
        """Advance the physics by `count` steps, each ``physics.sub_steps`` PyBullet steps of
        ``time_step / sub_steps`` (joint springs applied before each of those, step hooks called
        after every step count that is a multiple of their interval)."""
        physics = self.physics
        stiff = (
            physics.bending_stiffness > 0
            or physics.twisting_stiffness > 0
            or physics.bend_limit is not None
        )
        hooks = self._step_hooks
        sub = self.physics.sub_steps
        for _ in range(count):
            for _ in range(sub):
                if stiff:
                    self._apply_joint_springs()
                p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            for every, hook in hooks:
                if self.steps % every == 0:
                    hook()

    def add_step_hook(self, every: int, hook: Callable[[], None]) -> None:
        """Call `hook` (which must only read the scene) after every `every`-th physics step,
        whoever steps the physics (an action, a settle, a recovery): the topology referee."""
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise InvalidArgumentError(
                f"a step hook's interval must be a positive int, not {every!r}"
            )
        self._step_hooks.append((every, hook))

    def remove_step_hook(self, hook: Callable[[], None]) -> None:
        """Stop calling `hook` (no error when it was not added)."""
        self._step_hooks = [(e, h) for e, h in self._step_hooks if h != hook]

    def _apply_joint_springs(self) -> None:
        """Torques of the joints' bending and twisting springs on the cables in play.

        Per joint, the rotation from link i to link i + 1 as a rotation vector phi in link i's
        frame (z along the capsule): torque ``k * phi`` (bending on x, y; twisting on z) on link
        i and its opposite on link i + 1. PyBullet clears external torques after every step, so
        they are recomputed and applied before each one (computing them every second step and
        holding them in between is unstable: laid knots fall apart within 2 s).
        """
        c = self.client
        key = tuple(cb.extracted for cb in self.cables), len(self.cables)
        if self._spring_cache is None or self._spring_cache[0] != key:
            chains = [cb.links for cb in self.cables if not cb.extracted and len(cb.links) > 1]
            links = [b for chain in chains for b in chain]
            starts = np.cumsum([0] + [len(chain) for chain in chains])
            first = np.array(
                [i for a, b in itertools.pairwise(starts) for i in range(a, b - 1)], dtype=int
            )
            self._spring_cache = (key, links, first)
        _, links, first = self._spring_cache
        if not links:
            return
        q = np.array([p.getBasePositionAndOrientation(b, physicsClientId=c)[1] for b in links]).T
        # Component-wise on (m,) arrays: numpy's per-call overhead dominates at these sizes.
        ux, uy, uz, uw = q[0, first], q[1, first], q[2, first], q[3, first]
        bx, by, bz, bw = q[0, first + 1], q[1, first + 1], q[2, first + 1], q[3, first + 1]
        # Relative rotation conj(qa) * qb, as a rotation vector in qa's frame.
        w = uw * bw + ux * bx + uy * by + uz * bz
        vx = uw * bx - bw * ux - uy * bz + uz * by
        vy = uw * by - bw * uy - uz * bx + ux * bz
        vz = uw * bz - bw * uz - ux * by + uy * bx
        sin = np.sqrt(vx * vx + vy * vy + vz * vz)
        angle = 2.0 * arctan2(sin, np.abs(w))
        # The shorter way round (w < 0: the same rotation with q negated).
        f = np.where(sin > 1e-12, angle / np.maximum(sin, 1e-12), 2.0) * np.where(w < 0, -1, 1)
        kb = self._bending_stiffness(f * vx, f * vy, self._clamped_joints(links, first))
        kt = self.physics.twisting_stiffness
        lx, ly, lz = kb * f * vx, kb * f * vy, kt * f * vz
        # Into the world frame with link i's rotation: l + 2 w (u x l) + 2 u x (u x l).
        tx, ty, tz = uy * lz - uz * ly, uz * lx - ux * lz, ux * ly - uy * lx
        world = np.stack(
            [
                lx + 2.0 * (uw * tx + uy * tz - uz * ty),
                ly + 2.0 * (uw * ty + uz * tx - ux * tz),
                lz + 2.0 * (uw * tz + ux * ty - uy * tx),
            ]
        )
        torque = np.zeros((3, len(links)))
        torque[:, first] += world
        torque[:, first + 1] -= world
        torque = torque.T
        for body, t in zip(links, torque.tolist(), strict=True):
            p.applyExternalTorque(body, -1, t, p.WORLD_FRAME, physicsClientId=c)

    def _clamped_joints(self, links: list[int], first: NDArray[np.int_]) -> NDArray[np.bool_]:
        """Per joint (links ``first`` and ``first + 1``), whether a grasp fixes either link."""
        if not self.clamped:
            return np.zeros(len(first), dtype=bool)
        held = np.array([b in self.clamped for b in links], dtype=bool)
        out: NDArray[np.bool_] = held[first] | held[first + 1]
        return out

    def _bending_stiffness(
        self, bend_x: FloatArray, bend_y: FloatArray, clamped: NDArray[np.bool_]
    ) -> FloatArray | float:
        """Each joint's bending stiffness, from its bend (the rotation vector's x and y parts):
        ``bending_stiffness``, plus ``bend_limit_stiffness * (bend - bend_limit) / bend`` past
        the limit, so the torque grows by ``bend_limit_stiffness`` a radian from there on; no
        limit at `clamped` joints, whose bend the jaws set (against a grasp that holds a link
        at more than the limit, the stiff spring jittered and folded the cable at the jaws:
        ``benchmarks/SIM_RESULTS.md``, figure-eight 1006)."""
        kb = self.physics.bending_stiffness
        limit = self.physics.bend_limit
        if limit is None:
            return kb
        bend = np.sqrt(bend_x * bend_x + bend_y * bend_y)
        past = np.where(clamped, 0.0, np.maximum(bend - limit, 0.0))
        out: FloatArray = kb + self.physics.bend_limit_stiffness * past / np.maximum(bend, limit)
        return out

    def settle(self, max_time: float = 2.0, speed: float = 0.003) -> None:
        """Step until the cables in play are at rest, or `max_time` seconds pass.

        At rest: 90% of the links slower than `speed` (m/s) and none faster than ten times that,
        checked every 12 steps after the first 24. At rest a few links in contact jitter at
        1-5 mm/s (up to about 13 mm/s with stiffer joint springs), so a test on the largest
        speed alone often ran a settle to `max_time`.
        """
        steps = int(max_time / self.physics.time_step)
        done = 0
        while done < steps:
            self.step(12)
            done += 12
            if done >= 24 and self.at_rest(speed):
                break

    def link_speeds(self) -> FloatArray:
        """Speeds (m/s) of the links of the cables in play."""
        c = self.client
        v = [
            p.getBaseVelocity(body, physicsClientId=c)[0]
            for cable in self.cables
            if not cable.extracted
            for body in cable.links
        ]
        out: FloatArray = np.linalg.norm(np.asarray(v, dtype=float).reshape(-1, 3), axis=1)
        return out

    def at_rest(self, speed: float = 0.003) -> bool:
        """Whether 90% of the cables' links are slower than `speed` and none exceeds 10x it."""
        v = self.link_speeds()
        return v.size == 0 or (float(np.quantile(v, 0.9)) < speed and float(v.max()) < 10.0 * speed)

    def retire(self, cable: CableBody) -> None:
        """Mark `cable` extracted and freeze it where it lies (its links become static bodies).

        An extracted cable lies in the termination area and is never touched again; frozen, it
        still collides (and renders) but costs the solver nothing (two of three cables frozen
        make a step about 2.5x cheaper).
        """
        c = self.client
        cable.extracted = True
        for body in cable.links:
            p.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=c)
            p.changeDynamics(body, -1, mass=0.0, physicsClientId=c)
        for joint in cable.joints:
            p.removeConstraint(joint, physicsClientId=c)
        cable.joints = []

    def max_speed(self) -> float:
        """The largest link speed in the scene (m/s)."""
        best = 0.0
        for cable in self.cables:
            for body in cable.links:
                v = p.getBaseVelocity(body, physicsClientId=self.client)[0]
                best = max(best, math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
        return best

    # -- reading state --------------------------------------------------------------------

    def link_frames(self, cable: CableBody) -> tuple[FloatArray, FloatArray]:
        """Per link of `cable`: its centre (n, 3) and axis direction (n, 3)."""
        c = self.client
        centres = np.empty((len(cable.links), 3))
        axes = np.empty((len(cable.links), 3))
        for i, body in enumerate(cable.links):
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
            m = p.getMatrixFromQuaternion(orn)
            centres[i] = pos
            axes[i] = (m[2], m[5], m[8])
        return centres, axes

    def link_segments(self, cable: CableBody) -> tuple[FloatArray, FloatArray]:
        """Per link of `cable`: the two ends of its capsule axis, each (n, 3)."""
        centres, axes = self.link_frames(cable)
        half = axes * (cable.segment_length / 2)
        return centres - half, centres + half

    def owner(self, body: int) -> CableBody:
        """The cable whose link `body` is; :class:`UnknownReferenceError` for another body."""
        cable = self._owner.get(body)
        if cable is None:
            raise UnknownReferenceError(f"body {body!r:.100} is not a cable link of the scene")
        return cable

    def strain(self, cable: CableBody, start: int = 0, stop: int | None = None) -> float:
        """How far `cable`'s links ``start:stop`` are stretched: the gaps at the joints between
        them over their rest length (0 at rest, ``0.05`` at 5 % longer).

        The links are rigid, so a capsule chain lengthens only at its joints.
        """
        a, b = self.link_segments(cable)
        a, b = a[start:stop], b[start:stop]
        return joint_gaps(a, b) / (cable.segment_length * max(len(a), 1))

    def centreline(self, cable: CableBody) -> FloatArray:
        """The cable's centreline from end 0 to end 1: (links + 1, 3) points.

        Inner points are the midpoints of the two link ends meeting at each joint.
        """
        a, b = self.link_segments(cable)
        inner = (b[:-1] + a[1:]) / 2
        return np.concatenate([a[:1], inner, b[-1:]])

    def centrelines(self, *, include_extracted: bool = False) -> dict[str, FloatArray]:
        """Centrelines of the cables (by name), by default only those still in play."""
        return {
            cb.name: self.centreline(cb)
            for cb in self.cables
            if include_extracted or not cb.extracted
        }

    def cable(self, name: str) -> CableBody:
        """The cable called `name`."""
        for cb in self.cables:
            if cb.name == name:
                return cb
        raise UnknownReferenceError(
            f"no cable {name!r:.100} in the scene (its cables: {[cb.name for cb in self.cables]})"
        )

    # -- checks ---------------------------------------------------------------------------

    def _pairs(self) -> tuple[FloatArray, FloatArray]:
        total = sum(len(cb.links) for cb in self.cables)
        if self._pair_cache is None or self._pair_cache[0] != total:
            ids: list[tuple[int, int]] = []
            for k, cb in enumerate(self.cables):
                ids += [(k, i) for i in range(len(cb.links))]
            idx_i, idx_j = np.triu_indices(total, k=1)
            owner = np.array([k for k, _ in ids])
            pos = np.array([i for _, i in ids])
            keep = (owner[idx_i] != owner[idx_j]) | (np.abs(pos[idx_i] - pos[idx_j]) > 2)
            self._pair_cache = (total, idx_i[keep].astype(float), idx_j[keep].astype(float))
        return self._pair_cache[1], self._pair_cache[2]

    def min_clearance(self) -> float:
        """Smallest distance between the axes of two non-adjacent links, over the diameter."""
        if not self.cables:
            return math.inf
        segs = [self.link_segments(cb) for cb in self.cables]
        a = np.concatenate([s[0] for s in segs])
        b = np.concatenate([s[1] for s in segs])
        fi, fj = self._pairs()
        if fi.size == 0:
            return math.inf
        i = fi.astype(int)
        j = fj.astype(int)
        d = segment_distances(a[i], b[i], a[j], b[j])
        return float(d.min()) / (2.0 * CABLE_RADIUS)

    def max_joint_gap(self) -> float:
        """The largest distance between two joined link ends (how far a cable stretched)."""
        best = 0.0
        for cb in self.cables:
            a, b = self.link_segments(cb)
            if len(a) > 1:
                best = max(best, float(np.linalg.norm(b[:-1] - a[1:], axis=1).max()))
        return best

    def check_stability(self) -> StabilityReport:
        """Check that nothing exploded and no cable passes through cable.

        Cheap enough to call every step in tests (about 1 ms for three 30-link cables).
        """
        lines = [self.centreline(cb) for cb in self.cables]
        finite = all(bool(np.isfinite(cl).all()) for cl in lines)
        clearance = self.min_clearance() if finite else 0.0
        speed = self.max_speed() if finite else math.inf
        gap = self.max_joint_gap() if finite else math.inf
        ok = (
            finite
            and clearance >= self.clearance_tolerance
            and speed <= self.speed_tolerance
            and gap <= self.joint_gap_tolerance
        )
        return StabilityReport(clearance, speed, gap, finite, ok)

    # -- camera ---------------------------------------------------------------------------

    def render(
        self,
        width: int | None = None,
        height: int | None = None,
        *,
        camera: Camera | None = None,
        robot: bool = True,
    ) -> FloatArray:
        """Render the overhead RGB image, (height, width, 3) uint8 (ER_TINY_RENDERER).

        `camera` (default: the scene's) sets the view and, without `width` / `height`, the size.
        ``robot=False`` leaves the robot's bodies out of the image, as a photograph taken with
        the arms moved out of view would show the stage (nothing moves).
        """
        cam = camera or self.camera
        w = width or cam.width
        h = height or cam.height
        with self.hidden(() if robot else self.robot_bodies()):
            _, _, rgba, _, _ = p.getCameraImage(
                w,
                h,
                viewMatrix=cam.view_matrix(),
                projectionMatrix=cam.projection_matrix(),
                renderer=p.ER_TINY_RENDERER,
                lightDirection=[0.3, 0.5, 1.0],
                shadow=0,
                flags=p.ER_NO_SEGMENTATION_MASK,
                physicsClientId=self.client,
            )
        img = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        return np.ascontiguousarray(img)

    def robot_bodies(self) -> tuple[int, ...]:
        """Every body that is neither a cable link nor a fixture (the robot's)."""
        c = self.client
        own = {body for cb in self.cables for body in cb.links} | set(self.fixtures)
        bodies = (
            p.getBodyUniqueId(k, physicsClientId=c)
            for k in range(p.getNumBodies(physicsClientId=c))
        )
        return tuple(b for b in bodies if b not in own)

    @contextlib.contextmanager
    def hidden(self, bodies: Iterable[int]) -> Iterator[None]:
        """Leave `bodies` (every visual shape) out of the renders made inside the block."""
        c = self.client
        old: list[tuple[int, int, list[float]]] = []
        try:
            for body in bodies:
                for shape in p.getVisualShapeData(body, physicsClientId=c):
                    old.append((body, shape[1], list(shape[7])))
                    p.changeVisualShape(body, shape[1], rgbaColor=[0, 0, 0, 0], physicsClientId=c)
            yield
        finally:
            for body, link, rgba in old:
                p.changeVisualShape(body, link, rgbaColor=rgba, physicsClientId=c)

    def render_segmentation(self) -> NDArray[np.int64]:
        """Render the overhead segmentation mask (body id per pixel, -1 = nothing)."""
        cam = self.camera
        _, _, _, _, seg = p.getCameraImage(
            cam.width,
            cam.height,
            viewMatrix=cam.view_matrix(),
            projectionMatrix=cam.projection_matrix(),
            renderer=p.ER_TINY_RENDERER,
            physicsClientId=self.client,
        )
        return np.asarray(seg, dtype=np.int64).reshape(cam.height, cam.width)

    def close(self) -> None:
        """Disconnect the physics client."""
        if p.isConnected(self.client):
            p.disconnect(self.client)


def _height_scale(curves: list[FloatArray], separation: float, cap: float = 3.0) -> float:
    """The factor by which to scale heights so that passes crossing in the overhead view are
    `separation` apart at their crossing points (at most `cap`, at least 1).

    Only segment pairs that properly cross in the plane count, with both heights interpolated
    at the crossing point. Strands lying side by side (common in dense knots) never cross and
    must not count: a near-zero height difference between them would otherwise always force
    the cap, stretching every cable up and down by centimetres (and lengthening it).
    """
    segs_a = np.concatenate([cv[:-1] for cv in curves])
    segs_b = np.concatenate([cv[1:] for cv in curves])
    owner = np.concatenate([np.full(len(cv) - 1, k) for k, cv in enumerate(curves)])
    index = np.concatenate([np.arange(len(cv) - 1) for cv in curves])
    i, j = np.triu_indices(len(segs_a), k=1)
    keep = (owner[i] != owner[j]) | (np.abs(index[i] - index[j]) > 1)
    i, j = i[keep], j[keep]
    p0, r = segs_a[i, :2], (segs_b[i] - segs_a[i])[:, :2]
    q0, sv = segs_a[j, :2], (segs_b[j] - segs_a[j])[:, :2]
    rxs = r[:, 0] * sv[:, 1] - r[:, 1] * sv[:, 0]
    qp = q0 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * sv[:, 1] - qp[:, 1] * sv[:, 0]) / rxs
        u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / rxs
    hit = (np.abs(rxs) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    if not hit.any():
        return 1.0
    za = segs_a[i[hit], 2] + t[hit] * (segs_b[i[hit], 2] - segs_a[i[hit], 2])
    zb = segs_a[j[hit], 2] + u[hit] * (segs_b[j[hit], 2] - segs_a[j[hit], 2])
    dz = np.maximum(np.abs(za - zb), 1e-6)
    return float(min(cap, max(1.0, (separation / dz).max())))
