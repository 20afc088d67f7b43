"""A bilateral da Vinci PSM-style robot: URDF written here, IK through PyBullet, tool-tip grasps.

Each patient-side manipulator (PSM) is a serial chain whose first two revolute axes intersect at
the remote centre of motion (RCM), so the instrument shaft always passes through that point:

=====================  ===========  ============================  ======================
joint                  type         axis (parent frame)           limits
=====================  ===========  ============================  ======================
``outer_yaw``          revolute     y (swings the shaft in x-z)   -1.5707 .. 1.5707 rad
``outer_pitch``        revolute     x                             -0.7854 .. 0.7854 rad
``outer_insertion``    prismatic    -z (along the shaft)          0 .. 0.240 m
``outer_roll``         revolute     z (shaft axis)                -2.2689 .. 2.2689 rad
``outer_wrist_pitch``  revolute     x                             -1.5707 .. 1.5707 rad
``outer_wrist_yaw``    revolute     y, 9.1 mm below the pitch     -1.3963 .. 1.3963 rad
``jaw_1``, ``jaw_2``   revolute     +x / -x, 10.2 mm jaws         0 .. 0.7854 rad each
=====================  ===========  ============================  ======================

The limits are those of the dVRK PSM with a large needle driver (yaw +-90 deg, pitch +-45 deg,
insertion 0-240 mm, roll +-130 deg, wrist +-90 / +-80 deg, jaw opening up to 90 deg); the jaws
are 10.2 mm long and the pitch-to-yaw offset is 9.1 mm, as on that instrument.

The arms are kinematic: each control tick solves IK for the wanted tool-tip pose, sets the joints
(clamped to their limits) and reads the tool tip back by forward kinematics. The cable is driven
through a mass-0, collision-free *tool-tip body* that follows that forward-kinematics tip: a grasp
is a fixed constraint from it to the cable link between the closing jaws
(:meth:`Robot.between_jaws`); a soft pin is a set of force-bounded point constraints to the
links under the open jaws, re-anchored as they slip. The jaws themselves are collision bodies
(with :attr:`~knotgraph_sim.PhysicsParams.jaw_collisions`): moved kinematically, they push the
cables they meet, except the links they hold (:meth:`Robot.hold_off`).
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from knotgraph._numeric import dot, matmul, norm
from knotgraph_sim._geometry import FloatArray, segment_distances, segments_enter_box
from knotgraph_sim._scene import CABLE_RADIUS, Scene

__all__ = [
    "JOINT_LIMITS",
    "PsmArm",
    "Robot",
    "ToolTip",
    "psm_urdf",
    "write_psm_urdf",
]

WRIST_OFFSET = 0.0091
JAW_LENGTH = 0.0102
JAW_RADIUS = 0.0025
"""Half the width of the closed jaws (m): two tools closer than twice this collide."""
JAW_WIDTH = 0.0035
"""Width of one jaw (m), across its closing direction (along a cable grasped square)."""
JAW_THICKNESS = 0.0012
JAW_OPEN = 0.84
"""Total jaw opening (rad) of open jaws: their tips 8.3 mm apart, 7 mm inside, so that a 5 mm
cable fits between them with a millimetre to spare on each side (and two cables side by side
do not)."""
PARKED_JAW = 0.6
"""Jaw opening (rad) of a tool parked at home, as the learned perception's images show it (its
tool mask is rendered with the arms in this pose); tools open to :data:`JAW_OPEN` on their way
down to the cable."""
TOOL_GROUP = 4
"""Collision group bit of the jaws; their mask is the cables' (PyBullet's default dynamic
group 1), so they collide with cables only: not with the stage, nor with the other arm (met
arms are failure B, checked geometrically by :meth:`Robot.jaw_clearance`)."""
CABLE_GROUP = 1

JOINT_LIMITS: dict[str, tuple[float, float]] = {
    "outer_yaw": (-1.5707, 1.5707),
    "outer_pitch": (-0.7854, 0.7854),
    "outer_insertion": (0.0, 0.240),
    "outer_roll": (-2.2689, 2.2689),
    "outer_wrist_pitch": (-1.5707, 1.5707),
    "outer_wrist_yaw": (-1.3963, 1.3963),
    "jaw_1": (0.0, 0.7854),
    "jaw_2": (0.0, 0.7854),
}

_ARM_JOINTS = (
    "outer_yaw",
    "outer_pitch",
    "outer_insertion",
    "outer_roll",
    "outer_wrist_pitch",
    "outer_wrist_yaw",
)


def _inertial(mass: float = 0.02) -> str:
    return (
        f'<inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        '<inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>'
    )


def _link(
    name: str, visual: str = "", rgba: str = "0.75 0.75 0.78 1", *, collide: bool = False
) -> str:
    vis = col = ""
    if visual:
        material = f'<material name="m_{name}"><color rgba="{rgba}"/></material>'
        vis = f"<visual>{visual}{material}</visual>"
        if collide:
            col = f"<collision>{visual}</collision>"
    return f'<link name="{name}">{_inertial()}{vis}{col}</link>'


def _joint(name: str, kind: str, parent: str, child: str, axis: str, xyz: str = "0 0 0") -> str:
    limit = ""
    if name in JOINT_LIMITS:
        lo, hi = JOINT_LIMITS[name]
        limit = f'<limit lower="{lo}" upper="{hi}" effort="10" velocity="2"/>'
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def psm_urdf(name: str = "psm") -> str:
    """Return the URDF text of one PSM-style arm whose base frame is its remote centre of motion.

    At zero joint angles the shaft points straight down (-z) from the RCM.
    """
    cyl = '<origin xyz="0 0 {z}"/><geometry><cylinder radius="{r}" length="{h}"/></geometry>'
    box = '<origin xyz="0 0 {z}"/><geometry><box size="{sx} {sy} {sz}"/></geometry>'
    parts = [
        f'<?xml version="1.0"?><robot name="{name}">',
        _link("rcm", cyl.format(z=0.02, r=0.007, h=0.04), "0.25 0.25 0.28 1"),
        _link("yaw_link"),
        _link("pitch_link"),
        _link("shaft_link", cyl.format(z=0.1, r=0.003, h=0.2), "0.82 0.82 0.84 1"),
        _link("roll_link"),
        _link(
            "wrist_pitch_link",
            box.format(z=-0.0045, sx=0.006, sy=0.006, sz=0.009),
            "0.35 0.35 0.38 1",
        ),
        _link(
            "wrist_yaw_link", box.format(z=0.0, sx=0.005, sy=0.004, sz=0.003), "0.35 0.35 0.38 1"
        ),
        *(
            _link(
                f"jaw_{k}_link",
                box.format(z=-JAW_LENGTH / 2, sx=JAW_WIDTH, sy=JAW_THICKNESS, sz=JAW_LENGTH),
                "0.55 0.55 0.58 1",
                collide=True,
            )
            for k in (1, 2)
        ),
        _link("tool_tip_link"),
        _joint("outer_yaw", "revolute", "rcm", "yaw_link", "0 1 0"),
        _joint("outer_pitch", "revolute", "yaw_link", "pitch_link", "1 0 0"),
        _joint("outer_insertion", "prismatic", "pitch_link", "shaft_link", "0 0 -1"),
        _joint("outer_roll", "revolute", "shaft_link", "roll_link", "0 0 1"),
        _joint("outer_wrist_pitch", "revolute", "roll_link", "wrist_pitch_link", "1 0 0"),
        _joint(
            "outer_wrist_yaw",
            "revolute",
            "wrist_pitch_link",
            "wrist_yaw_link",
            "0 1 0",
            f"0 0 {-WRIST_OFFSET}",
        ),
        _joint("jaw_1", "revolute", "wrist_yaw_link", "jaw_1_link", "1 0 0"),
        _joint("jaw_2", "revolute", "wrist_yaw_link", "jaw_2_link", "-1 0 0"),
        _joint(
            "tool_tip", "fixed", "wrist_yaw_link", "tool_tip_link", "0 0 1", f"0 0 {-JAW_LENGTH}"
        ),
        "</robot>",
    ]
    return "\n".join(parts)


def write_psm_urdf(directory: str | None = None) -> str:
    """Write :func:`psm_urdf` to ``psm.urdf`` in `directory` (a temporary one by default).

    Without `directory` the new ``knotgraph-sim-*`` temporary folder is the caller's to remove;
    :class:`Robot` (without a ``urdf_path``) writes into a folder it removes itself.
    """
    folder = directory or tempfile.mkdtemp(prefix="knotgraph-sim-")
    path = os.path.join(folder, "psm.urdf")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(psm_urdf())
    return path


def tip_orientation(theta: float) -> tuple[float, float, float, float]:
    """Tool-tip quaternion for a top-down grasp whose jaws close along angle `theta`.

    The jaws point straight down (tip frame +z up) and open along the tip frame's y axis, which
    is set to ``(cos theta, sin theta, 0)``.
    """
    y = np.array([math.cos(theta), math.sin(theta), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    x = np.array([y[1], -y[0], 0.0])  # y x z
    m = np.stack([x, y, z], axis=1)
    return _quat_from_matrix(m)


def _quat_from_matrix(m: FloatArray) -> tuple[float, float, float, float]:
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return (float(x), float(y), float(z), float(w))


@dataclass
class PsmArm:
    """One PSM-style arm loaded in a scene, with IK and forward kinematics of its tool tip.

    Parameters
    ----------
    scene : Scene
        The scene to load into.
    name : str
        ``"right"`` or ``"left"``.
    rcm : (x, y, z)
        Where the remote centre of motion sits.
    home : (x, y, z)
        The tool-tip position the arm parks at, out of the camera's way.
    urdf_path : str
        The PSM URDF (see :func:`write_psm_urdf`).
    """

    scene: Scene
    name: str
    rcm: tuple[float, float, float]
    home: tuple[float, float, float]
    urdf_path: str
    body: int = field(init=False)
    joint_index: dict[str, int] = field(init=False)
    tip_link: int = field(init=False)
    wrist_link: int = field(init=False)
    jaw_links: tuple[int, int] = field(init=False)

    def __post_init__(self) -> None:
        c = self.scene.client
        self.body = p.loadURDF(
            self.urdf_path, basePosition=self.rcm, useFixedBase=True, physicsClientId=c
        )
        self.joint_index = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, j, physicsClientId=c)
            self.joint_index[info[1].decode()] = j
            # Kinematic arm: only the jaws touch anything, and only cables.
            p.setCollisionFilterGroupMask(self.body, j, 0, 0, physicsClientId=c)
            p.setJointMotorControl2(self.body, j, p.VELOCITY_CONTROL, force=0.0, physicsClientId=c)
            # Mass 0: the physics never integrates the (kinematic) arm; about 30% faster steps.
            p.changeDynamics(self.body, j, mass=0.0, physicsClientId=c)
        p.setCollisionFilterGroupMask(self.body, -1, 0, 0, physicsClientId=c)
        self.jaw_links = (self.joint_index["jaw_1"], self.joint_index["jaw_2"])
        if self.scene.physics.jaw_collisions:
            for j in self.jaw_links:
                p.setCollisionFilterGroupMask(
                    self.body, j, TOOL_GROUP, CABLE_GROUP, physicsClientId=c
                )
                physics = self.scene.physics
                if physics.jaw_stiffness is not None:
                    p.changeDynamics(
                        self.body,
                        j,
                        contactStiffness=physics.jaw_stiffness,
                        contactDamping=physics.jaw_damping,
                        physicsClientId=c,
                    )
        self.tip_link = self.joint_index["tool_tip"]
        self.wrist_link = self.joint_index["outer_wrist_pitch"]
        self._movable = [
            j
            for j in range(p.getNumJoints(self.body, physicsClientId=c))
            if p.getJointInfo(self.body, j, physicsClientId=c)[2] != p.JOINT_FIXED
        ]
        names = [p.getJointInfo(self.body, j, physicsClientId=c)[1].decode() for j in self._movable]
        self._lower = [JOINT_LIMITS[n][0] for n in names]
        self._upper = [JOINT_LIMITS[n][1] for n in names]
        self._ranges = [hi - lo for lo, hi in zip(self._lower, self._upper, strict=True)]
        self._rest = [0.0, 0.0, 0.10, 0.0, 0.0, 0.0, PARKED_JAW / 2, PARKED_JAW / 2]
        # Bumped whenever a joint is set: a repeated move_tip to the same target with no joint
        # set in between (a holding or stopped arm, every control tick) skips the IK.
        self._version = 0
        self._solved: tuple[tuple[float, float, float, float], int] | None = None
        self.set_joints(self._rest)
        self.jaw = PARKED_JAW
        self.last_error = 0.0
        self.move_tip(self.home, 0.0)

    def set_joints(self, q: list[float]) -> None:
        """Set the movable joints (clamped to their limits)."""
        c = self.scene.client
        self._version += 1
        for j, v, lo, hi in zip(self._movable, q, self._lower, self._upper, strict=True):
            p.resetJointState(self.body, j, min(hi, max(lo, v)), physicsClientId=c)

    def joints(self) -> list[float]:
        """The movable joints' current values."""
        c = self.scene.client
        return [p.getJointState(self.body, j, physicsClientId=c)[0] for j in self._movable]

    def set_jaw(self, opening: float) -> None:
        """Open the jaws to `opening` radians in total (0 = closed)."""
        self.jaw = opening
        self._version += 1
        c = self.scene.client
        half = min(0.7854, max(0.0, opening / 2))
        p.resetJointState(self.body, self.joint_index["jaw_1"], half, physicsClientId=c)
        p.resetJointState(self.body, self.joint_index["jaw_2"], half, physicsClientId=c)

    def tip_pose(self) -> tuple[FloatArray, tuple[float, float, float, float]]:
        """The tool tip's position and orientation by forward kinematics."""
        c = self.scene.client
        state = p.getLinkState(
            self.body, self.tip_link, computeForwardKinematics=True, physicsClientId=c
        )
        return np.array(state[4]), tuple(state[5])

    def tool_segment(self) -> tuple[FloatArray, FloatArray]:
        """The wrist (pitch joint) and tool-tip points: the span checked for jaw collisions."""
        c = self.scene.client
        wrist = p.getLinkState(
            self.body, self.wrist_link, computeForwardKinematics=True, physicsClientId=c
        )[4]
        return np.array(wrist), self.tip_pose()[0]

    def solve(self, position: FloatArray, theta: float) -> list[float] | None:
        """Closed-form IK of the RCM chain for a top-down tip pose; ``None`` if out of limits.

        The wrist yaw axis is the jaws' opening axis, so the wrist point, the shaft and the
        RCM are coplanar with it; that fixes the wrist pitch point on the shaft, from which
        yaw, pitch and insertion follow, and the wrist angles from the remaining rotation.
        Both jaw angles `theta` and ``theta + pi`` (the same grasp) are tried.
        """
        rcm = np.array(self.rcm)
        best: list[float] | None = None
        best_excess = math.inf
        for th in (theta, theta + math.pi):
            rot = np.array(p.getMatrixFromQuaternion(tip_orientation(th))).reshape(3, 3)
            y_t, z_t = rot[:, 1], rot[:, 2]
            wrist = np.asarray(position, dtype=float) + JAW_LENGTH * z_t
            a = z_t
            b = np.array(
                [
                    y_t[1] * a[2] - y_t[2] * a[1],
                    y_t[2] * a[0] - y_t[0] * a[2],
                    y_t[0] * a[1] - y_t[1] * a[0],
                ]
            )
            d = rcm - wrist
            phi = math.atan2(dot(d, b), dot(d, a))
            n = math.cos(phi) * a + math.sin(phi) * b
            if dot(n, d) < 0:
                n = -n
            wp = wrist + WRIST_OFFSET * n
            shaft = wp - rcm
            q3 = norm(shaft)
            s = shaft / q3
            q2 = math.asin(max(-1.0, min(1.0, float(s[1]))))
            q1 = math.atan2(-float(s[0]), -float(s[2]))
            r_shaft = matmul(_rot_y(q1), _rot_x(q2))
            m = matmul(r_shaft.T, rot)
            q5 = math.asin(max(-1.0, min(1.0, float(m[2, 1]))))
            q6 = math.atan2(-float(m[2, 0]), float(m[2, 2]))
            q4 = math.atan2(-float(m[0, 1]), float(m[1, 1]))
            q = [q1, q2, q3, q4, q5, q6]
            excess = sum(
                max(0.0, lo - v, v - hi)
                for v, (lo, hi) in zip(q, (JOINT_LIMITS[n_] for n_ in _ARM_JOINTS), strict=True)
            )
            if excess < best_excess:
                best, best_excess = q, excess
        if best is None:
            return None
        return best

    def move_tip(self, position: tuple[float, float, float] | FloatArray, theta: float) -> float:
        """Drive the tip to `position` with jaw angle `theta`; return the position error (m).

        Closed-form IK (:meth:`solve`), clamped to the joint limits; where clamping moved the
        tip, PyBullet's damped-least-squares IK refines from there. The error is measured by
        PyBullet's forward kinematics.
        """
        target = np.asarray(position, dtype=float)
        key = (float(target[0]), float(target[1]), float(target[2]), float(theta))
        if self._solved == (key, self._version):
            return self.last_error
        q = self.solve(target, theta)
        if q is not None:
            self.set_joints([*q, self.jaw / 2, self.jaw / 2])
        err = norm(self.tip_pose()[0] - target)
        if err > 5e-4:
            c = self.scene.client
            qs = p.calculateInverseKinematics(
                self.body,
                self.tip_link,
                target.tolist(),
                lowerLimits=self._lower,
                upperLimits=self._upper,
                jointRanges=self._ranges,
                restPoses=self.joints(),
                maxNumIterations=30,
                physicsClientId=c,
            )
            keep = self.joints()
            trial = list(qs)
            trial[6] = trial[7] = self.jaw / 2
            self.set_joints(trial)
            err2 = norm(self.tip_pose()[0] - target)
            if err2 < err:
                err = err2
            else:
                self.set_joints(keep)
        self.last_error = err
        self._solved = (key, self._version)
        return err


def _rot_x(a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_y(a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass
class ToolTip:
    """The mass-0, collision-free body that carries an arm's grasps and pins into the physics."""

    scene: Scene
    body: int = field(init=False)
    grasp: tuple[int, int] | None = None
    """(constraint id, cable link body) while the jaws hold a link."""
    anchor: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Where the grasp fixed the grasped link's centre, in the tool-tip frame."""
    pins: dict[int, tuple[int, FloatArray]] = field(default_factory=dict)
    """Per pinned link body: (constraint id, anchor in tool-tip frame)."""
    slipped: set[int] = field(default_factory=set)
    """Links that slipped out of the soft pin during this action (not pinned again)."""

    def __post_init__(self) -> None:
        c = self.scene.client
        self.body = p.createMultiBody(0.0, -1, -1, [0.0, 0.0, 0.5], physicsClientId=c)

    def place(self, position: FloatArray, orientation: tuple[float, float, float, float]) -> None:
        """Move the tool tip (teleport; constraints pull attached links along)."""
        p.resetBasePositionAndOrientation(
            self.body, position.tolist(), orientation, physicsClientId=self.scene.client
        )

    def pose(self) -> tuple[FloatArray, tuple[float, float, float, float]]:
        """Current tool-tip pose."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.scene.client)
        return np.array(pos), tuple(orn)

    def attach(self, link: int, max_force: float) -> None:
        """Grasp: fix `link` to the tool tip where it is now."""
        c = self.scene.client
        gp, go = p.getBasePositionAndOrientation(self.body, physicsClientId=c)
        lp, lo = p.getBasePositionAndOrientation(link, physicsClientId=c)
        inv_p, inv_o = p.invertTransform(gp, go)
        rel_p, rel_o = p.multiplyTransforms(inv_p, inv_o, lp, lo)
        cid = p.createConstraint(
            self.body,
            -1,
            link,
            -1,
            p.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            rel_p,
            [0.0, 0.0, 0.0],
            parentFrameOrientation=rel_o,
            physicsClientId=c,
        )
        p.changeConstraint(cid, maxForce=max_force, physicsClientId=c)
        self.grasp = (cid, link)
        self.scene.clamped.add(link)
        self.anchor = (float(rel_p[0]), float(rel_p[1]), float(rel_p[2]))

    def grasp_lag(self) -> float:
        """How far the grasped link trails the jaws (m); 0 without a grasp."""
        if self.grasp is None:
            return 0.0
        c = self.scene.client
        tip, _ = self.pose()
        link_pos = np.array(p.getBasePositionAndOrientation(self.grasp[1], physicsClientId=c)[0])
        return norm(link_pos - tip)

    def grasp_drift(self) -> float:
        """How far the grasped link has moved from where the grasp fixed it (m); 0 without."""
        if self.grasp is None:
            return 0.0
        c = self.scene.client
        gp, go = p.getBasePositionAndOrientation(self.body, physicsClientId=c)
        want = p.multiplyTransforms(gp, go, self.anchor, [0.0, 0.0, 0.0, 1.0])[0]
        link_pos = p.getBasePositionAndOrientation(self.grasp[1], physicsClientId=c)[0]
        return norm(np.array(link_pos) - np.array(want))

    def release(self) -> None:
        """Open the jaws: drop the grasp and every pin."""
        c = self.scene.client
        if self.grasp is not None:
            p.removeConstraint(self.grasp[0], physicsClientId=c)
            self.scene.clamped.discard(self.grasp[1])
            self.grasp = None
        self.drop_pins()

    def drop_pins(self) -> None:
        """Lift the open jaws off what they pin: drop every pin (the grasp stays)."""
        for cid, _ in self.pins.values():
            p.removeConstraint(cid, physicsClientId=self.scene.client)
        self.pins.clear()
        self.slipped.clear()

    def update_pins(self, candidates: list[int], max_force: float, slip: float) -> None:
        """Soft pin: hold the links under the open jaws with force-bounded constraints.

        Links that left the footprint are let go; a link pulled more than `slip` metres from its
        anchor has overcome the (force-bounded) static friction and slides freely through the
        jaws for the rest of the action.
        """
        c = self.scene.client
        gp, go = p.getBasePositionAndOrientation(self.body, physicsClientId=c)
        inv_p, inv_o = p.invertTransform(gp, go)
        for link in list(self.pins):
            if link not in candidates:
                p.removeConstraint(self.pins[link][0], physicsClientId=c)
                del self.pins[link]
        for link in candidates:
            lp = p.getBasePositionAndOrientation(link, physicsClientId=c)[0]
            local = np.array(p.multiplyTransforms(inv_p, inv_o, lp, [0, 0, 0, 1])[0])
            if link in self.slipped:
                continue
            if link in self.pins:
                cid, anchor = self.pins[link]
                if norm(local - anchor) <= slip:
                    continue
                # Slipped: static friction is overcome; the link slides through the open jaws.
                p.removeConstraint(cid, physicsClientId=c)
                del self.pins[link]
                self.slipped.add(link)
                continue
            cid = p.createConstraint(
                self.body,
                -1,
                link,
                -1,
                p.JOINT_POINT2POINT,
                [0.0, 0.0, 0.0],
                local.tolist(),
                [0.0, 0.0, 0.0],
                physicsClientId=c,
            )
            p.changeConstraint(cid, maxForce=max_force, physicsClientId=c)
            self.pins[link] = (cid, local)


@dataclass
class Robot:
    """The bilateral robot: two PSM arms, each with a tool-tip body, placed over the stage.

    The right arm's RCM is right of the workspace centre and the left arm's left of it, 10 cm
    up, so that each reaches the whole workspace and the right one also the termination area.
    """

    scene: Scene
    urdf_path: str = ""
    right: PsmArm = field(init=False)
    left: PsmArm = field(init=False)
    tips: dict[str, ToolTip] = field(init=False)
    exempt: dict[str, set[int]] = field(init=False)
    """Per arm: the cable links its jaws do not collide with now (see :meth:`hold_off`)."""

    def __post_init__(self) -> None:
        if self.urdf_path:
            self._load_arms(self.urdf_path)
        else:
            # PyBullet reads the URDF once, on loading; the folder goes when the arms are in.
            with tempfile.TemporaryDirectory(prefix="knotgraph-sim-") as folder:
                self._load_arms(write_psm_urdf(folder))
        self.tips = {"right": ToolTip(self.scene), "left": ToolTip(self.scene)}
        self.exempt = {"right": set(), "left": set()}
        for side in ("right", "left"):
            self.sync(side)

    def _load_arms(self, path: str) -> None:
        cy = self.scene.workspace.w_c[1]
        self.right = PsmArm(self.scene, "right", (0.07, cy, 0.10), (0.12, cy - 0.07, 0.05), path)
        self.left = PsmArm(self.scene, "left", (-0.07, cy, 0.10), (-0.12, cy - 0.07, 0.05), path)

    def arm(self, side: str) -> PsmArm:
        """The arm on `side` (``"right"`` or ``"left"``)."""
        return self.right if side == "right" else self.left

    def sync(self, side: str) -> None:
        """Put the tool-tip body where the arm's forward kinematics puts the tip.

        The jaws are symmetric under a half turn about the tool axis, so of the two equivalent
        orientations the one nearer the tip's current one is taken: the wrist's solution may
        flip by a half turn between two ticks, which would spin a grasped link with it.
        """
        pos, orn = self.arm(side).tip_pose()
        tip = self.tips[side]
        _, now = tip.pose()
        x, y, z, w = orn
        # orn * (0, 0, 1, 0): the same jaws turned by pi about their own z axis.
        turned = (y, -x, w, -z)
        if abs(dot(now, turned)) > abs(dot(now, orn)):
            orn = turned
        tip.place(pos, orn)

    def command(self, side: str, position: FloatArray, theta: float) -> float:
        """Drive `side`'s tip toward `position` by IK; return the remaining position error."""
        err = self.arm(side).move_tip(position, theta)
        self.sync(side)
        return err

    def jaw_clearance(self) -> float:
        """Distance between the two tools' wrist-to-tip axes minus their widths (m)."""
        a0, a1 = self.right.tool_segment()
        b0, b1 = self.left.tool_segment()
        d = segment_distances(a0[None], a1[None], b0[None], b1[None])[0]
        return float(d) - 2.0 * JAW_RADIUS

    def between_jaws(self, side: str) -> list[tuple[float, int]]:
        """Cable links (of cables in play) whose axis passes between `side`'s open jaws.

        The jaws sweep, as they close, a box in the tool-tip frame: :data:`JAW_WIDTH` wide
        along the jaws' hinge axis (x), as far as the open tips reach along the closing
        direction (y, ``JAW_LENGTH * sin(JAW_OPEN / 2)`` either side), and from one cable
        radius below the tips up to the wrist (z). A link is between the jaws where its
        capsule axis enters that box. Returns (height, body) pairs, highest first.
        """
        pos, orn = self.arm(side).tip_pose()
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        reach = JAW_LENGTH * math.sin(JAW_OPEN / 2)
        lo = np.array([-JAW_WIDTH / 2, -reach, -CABLE_RADIUS])
        hi = np.array([JAW_WIDTH / 2, reach, JAW_LENGTH])
        out: list[tuple[float, int]] = []
        for cable in self.scene.cables:
            if cable.extracted:
                continue
            a, b = self.scene.link_segments(cable)
            # Tool-tip frame: rows of (point - tip) @ rot are the points' local coordinates.
            hits = segments_enter_box(matmul(a - pos, rot), matmul(b - pos, rot), lo, hi)
            centres = (a + b) / 2
            for i in np.nonzero(hits)[0]:
                out.append((float(centres[i, 2]), cable.links[int(i)]))
        out.sort(reverse=True)
        return out

    def hold_off(self, side: str, links: list[int]) -> None:
        """Exempt `links` (and their neighbours in the cable) from `side`'s jaw collisions.

        The closed jaws overlap what they hold: a link fixed to the tool would otherwise be
        pushed out of the jaws it is fixed to. :meth:`let_go` ends the exemption.
        """
        if not self.scene.physics.jaw_collisions:
            return
        arm = self.arm(side)
        c = self.scene.client
        for link in links:
            cable = self.scene.owner(link)
            i = cable.links.index(link)
            for other in cable.links[max(0, i - 1) : i + 2]:
                if other in self.exempt[side]:
                    continue
                for jaw in arm.jaw_links:
                    p.setCollisionFilterPair(arm.body, other, jaw, -1, 0, physicsClientId=c)
                self.exempt[side].add(other)

    def let_go(self, side: str) -> None:
        """End every :meth:`hold_off` exemption of `side` (the tool is away from the cable)."""
        arm = self.arm(side)
        c = self.scene.client
        for other in self.exempt[side]:
            for jaw in arm.jaw_links:
                p.setCollisionFilterPair(arm.body, other, jaw, -1, 1, physicsClientId=c)
        self.exempt[side].clear()

    def links_near(
        self, xy: FloatArray, radius: float, max_height: float
    ) -> list[tuple[float, int]]:
        """Cable links (of cables in play) whose centre is within `radius` of `xy` in the plane.

        Returns (height, body) pairs, highest first.
        """
        out: list[tuple[float, int]] = []
        for cable in self.scene.cables:
            if cable.extracted:
                continue
            centres, _ = self.scene.link_frames(cable)
            d = np.linalg.norm(centres[:, :2] - xy[None, :2], axis=1)
            for i in np.nonzero((d <= radius) & (centres[:, 2] <= max_height))[0]:
                out.append((float(centres[i, 2]), cable.links[int(i)]))
        out.sort(reverse=True)
        return out


def default_grasp_height() -> float:
    """The tool-tip height that closes the jaws on a cable lying on the stage."""
    return CABLE_RADIUS
