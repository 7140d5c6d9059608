"""The Franka Panda from pybullet_data: joints, inverse kinematics and the tool centre."""

from __future__ import annotations

import hashlib
import math
from functools import cache
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pybullet_data

from impact.outputs import cache_folder, write_atomically
from impact.robot.kinematics import joint7, planar_ik
from impact.sim._pybullet import pb

ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS = (9, 10)
TOOL_LINK = 11  # panda_grasptarget: between the fingertips, 0.105 m below the hand
HAND_LINKS = (8, 9, 10, 11)  # hand, fingers, tool centre: "the gripper"
ARM_FORCES_NM = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)  # Panda joint torque limits
ARM_MAX_SPEED_RAD_S = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
# A comfortable elbow-up posture with the hand pointing down; IK's null space pulls toward it.
REST_POSE = (0.0, -0.35, 0.0, -2.3, 0.0, 1.95, math.pi / 4)
FINGER_OPENING_M = 0.0  # each finger's travel: closed, the way the gripper reaches


def gripper_down(yaw: float) -> tuple[float, float, float, float]:
    """Quaternion of the tool pointing down, its x axis at heading yaw [rad] (fingers along y)."""
    return tuple(pb.getQuaternionFromEuler((math.pi, 0.0, yaw)))


def _panda_urdf() -> Path:
    return Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"


@cache
def collision_only_urdf() -> Path | None:
    """pybullet_data's Panda without its visual meshes (the same links, joints, inertias and
    collision meshes, by absolute path), for worlds nobody renders: most of the time a
    world takes to build is the visual meshes (docs/architecture.md, "The simulated
    world"). PyBullet draws such links with their
    collision meshes, so renders of it differ (`World.observe` refuses). Written once to
    `$IMPACT_CACHE_DIR/robot` (else ~/.cache/impact/robot), readable by all, under a name
    from its content; None when that folder cannot be written (the full model is loaded
    instead). The answer is kept for the life of the process."""
    src = _panda_urdf()
    tree = ElementTree.parse(src)
    for link in tree.getroot().iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    for mesh in tree.getroot().iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            mesh.set("filename", str(src.parent / name.removeprefix("package://")))
    text = ElementTree.tostring(tree.getroot(), encoding="unicode")
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = cache_folder("robot") / f"panda_collision_{digest}.urdf"
    try:
        if not (path.is_file() and path.read_text() == text):
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomically(path, lambda tmp: tmp.write_text(text))
    except OSError:
        return None
    return path


def _load(client: int, urdf: Path) -> int:
    return pb.loadURDF(
        str(urdf),
        basePosition=(0.0, 0.0, 0.0),
        useFixedBase=True,
        flags=pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS,
        physicsClientId=client,
    )


def _load_collision_only(client: int) -> int | None:
    """The collision-only Panda's body, or None where it cannot be had (no cache folder to
    write, an unreadable file): the full model does the same."""
    urdf = collision_only_urdf()
    if urdf is None:
        return None
    try:
        return _load(client, urdf)
    except pb.error:
        return None


class Panda:
    """A fixed-base Panda at the world origin, commanded through its tool centre. With
    `visual=False` it has no visual meshes (its physics is the same): such a world cannot
    be rendered."""

    def __init__(self, client: int, visual: bool = True):
        self.client = client
        self.body = None if visual else _load_collision_only(client)
        self.visual = self.body is None
        if self.visual:
            self.body = _load(client, _panda_urdf())
        # PyBullet's null-space IK wants limits and rest poses for every movable joint
        # (arm and fingers); with shorter lists it silently ignores them all.
        info = [pb.getJointInfo(self.body, j, physicsClientId=client) for j in ARM_JOINTS]
        fingers = [pb.getJointInfo(self.body, j, physicsClientId=client) for j in FINGER_JOINTS]
        self.lower = [i[8] for i in info]
        self.upper = [i[9] for i in info]
        self._finger_lower = [i[8] for i in fingers]
        self._finger_upper = [i[9] for i in fingers]
        self._finger_ranges = [
            u - lo for lo, u in zip(self._finger_lower, self._finger_upper, strict=True)
        ]
        self.ranges = [u - lo for lo, u in zip(self.lower, self.upper, strict=True)]
        self.n_dof = pb.getNumJoints(self.body, physicsClientId=client)
        self._commanded: tuple[float, ...] | None = None  # the arm's last position targets

    def planar_ik(self, position, yaw: float) -> np.ndarray | None:
        """Closed-form joint angles [rad] with the arm in the vertical plane through the base
        axis and the tool: joint 1 at the tool's bearing, joints 3 and 5 at zero, the elbow
        up, joint 6 keeping the hand pointing down and joint 7 taking the yaw. None where
        that posture cannot reach the pose within the joint limits."""
        return planar_ik(position, yaw, self.lower, self.upper)

    def solve_ik(self, position, yaw: float, iterations: int = 30) -> np.ndarray:
        """Arm joint angles [rad] that put the tool centre at position [m], pointing down:
        `planar_ik` where it reaches, else PyBullet's IK with the arm held near `rest_pose`
        through the null space."""
        planar = self.planar_ik(position, yaw)
        if planar is not None:
            return planar
        q = pb.calculateInverseKinematics(
            self.body,
            TOOL_LINK,
            targetPosition=list(position),
            targetOrientation=gripper_down(yaw),
            lowerLimits=[*self.lower, *self._finger_lower],
            upperLimits=[*self.upper, *self._finger_upper],
            jointRanges=[*self.ranges, *self._finger_ranges],
            restPoses=[*self.rest_pose(position, yaw), FINGER_OPENING_M, FINGER_OPENING_M],
            maxNumIterations=iterations,
            residualThreshold=1e-5,
            physicsClientId=self.client,
        )
        return np.asarray(q[: len(ARM_JOINTS)])

    def rest_pose(self, position, yaw: float) -> tuple[float, ...]:
        """REST_POSE turned to face the tool: the arm in the vertical plane through the base
        axis and the tool, the hand's yaw taken by joint 7 alone."""
        bearing = math.atan2(position[1], position[0])
        q7 = min(max(joint7(bearing, yaw), self.lower[6]), self.upper[6])
        return (bearing, *REST_POSE[1:6], q7)

    def reset_to(self, position, yaw: float) -> None:
        """Teleport the arm to the tool pose (no dynamics), refining IK from its own result."""
        for j, q in zip(ARM_JOINTS, REST_POSE, strict=True):
            pb.resetJointState(self.body, j, q, physicsClientId=self.client)
        for _ in range(8):
            q = self.solve_ik(position, yaw, iterations=100)
            for j, qj in zip(ARM_JOINTS, q, strict=True):
                pb.resetJointState(self.body, j, qj, physicsClientId=self.client)
        for j in FINGER_JOINTS:
            pb.resetJointState(self.body, j, FINGER_OPENING_M, physicsClientId=self.client)
        self.command(q)

    def command(self, q: np.ndarray) -> None:
        """Position-control the arm toward q [rad] within torque and speed limits. PyBullet
        keeps a motor's target until it is set again, so targets equal to the last ones are
        not sent again (the executor commands every step, often the same pose while the arm
        catches up; the fingers' target never changes)."""
        targets = tuple(float(v) for v in q)
        if targets == self._commanded:
            return
        limits = zip(ARM_JOINTS, targets, ARM_FORCES_NM, ARM_MAX_SPEED_RAD_S, strict=True)
        for j, qj, f, v in limits:
            pb.setJointMotorControl2(
                self.body,
                j,
                pb.POSITION_CONTROL,
                targetPosition=qj,
                force=f,
                maxVelocity=v,
                physicsClientId=self.client,
            )
        if self._commanded is None:
            for j in FINGER_JOINTS:
                pb.setJointMotorControl2(
                    self.body,
                    j,
                    pb.POSITION_CONTROL,
                    targetPosition=FINGER_OPENING_M,
                    force=20.0,
                    physicsClientId=self.client,
                )
        self._commanded = targets

    def tool_pose(self) -> tuple[np.ndarray, float]:
        """Tool-centre position [m] and yaw [rad], the heading of the tool x axis."""
        state = pb.getLinkState(
            self.body, TOOL_LINK, computeForwardKinematics=True, physicsClientId=self.client
        )
        pos = np.asarray(state[4])
        rot = np.asarray(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        return pos, yaw
