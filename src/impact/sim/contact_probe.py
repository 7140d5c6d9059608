"""Which objects the arm touches at a tool configuration, without moving anything.

The LAPP baseline (Xie et al., "Language-Conditioned Path Planning") learns a collision
function from labelled configurations; this module is where the labels come from. The arm is
put at the executor's closed-form posture (`impact.robot.kinematics.planar_ik`) by resetting
joint states: no physics step runs, so the objects stay exactly where they stand. A link
touches an object when PyBullet's closest-point distance between them is at most
`ProbeOptions.touch_distance_m` (0: touching or penetrating).

Configurations are the planners' tool poses: x, y, z of the tool centre (panda_grasptarget,
link 11) in the world frame, whose z = 0 is the table top and whose origin is the robot base,
and the yaw of the tool's x axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from impact.robot.kinematics import planar_ik
from impact.sim._pybullet import pb
from impact.sim.panda import ARM_JOINTS, FINGER_JOINTS, FINGER_OPENING_M

if TYPE_CHECKING:
    from impact.sim.world import World


@dataclass(frozen=True)
class ProbeOptions:
    """How a configuration is probed."""

    touch_distance_m: float = 0.0  # closest-point distance [m] at or below which a link touches
    finger_opening_m: float = FINGER_OPENING_M  # each finger's travel [m], as the executor's

    def __post_init__(self) -> None:
        if self.touch_distance_m < 0:
            raise ValueError(f"touch_distance_m must be >= 0, got {self.touch_distance_m:g}")
        if self.finger_opening_m < 0:
            raise ValueError(f"finger_opening_m must be >= 0, got {self.finger_opening_m:g}")


def touched_objects(
    world: World, configs: np.ndarray, options: ProbeOptions | None = None
) -> list[tuple[str, ...]]:
    """The names of the objects (in `world.object_names` order) that any robot link touches
    at each tool configuration.

    configs: (N, 4) x, y, z [m] of the tool centre in the world frame (z above the table
    top) and yaw [rad]. Every row must be in reach of the planar posture (`planar_ik` not
    None; ValueError otherwise). The table is not an object. The arm's joint states are put
    back afterwards, so probing changes nothing the world does next.
    """
    options = options or ProbeOptions()
    configs = np.asarray(configs, dtype=float)
    if configs.ndim != 2 or configs.shape[1] != 4:
        raise ValueError(f"configs must have shape (N, 4) (x, y, z, yaw), got {configs.shape}")
    if not np.all(np.isfinite(configs)):
        raise ValueError("configs hold NaN or infinite values; give finite x, y, z, yaw")
    robot = world.robot
    client = world.client
    bodies = [(n, world.bodies[n]) for n in world.object_names]
    joints = (*ARM_JOINTS, *FINGER_JOINTS)
    saved = [pb.getJointState(robot.body, j, physicsClientId=client)[:2] for j in joints]
    for j in FINGER_JOINTS:
        pb.resetJointState(robot.body, j, options.finger_opening_m, physicsClientId=client)
    out: list[tuple[str, ...]] = []
    try:
        for i, (x, y, z, yaw) in enumerate(configs):
            q = planar_ik((x, y, z), float(yaw))
            if q is None:
                raise ValueError(
                    f"configuration {i} ({x:.3f}, {y:.3f}, {z:.3f} m, {yaw:.3f} rad) is out of "
                    "the planar posture's reach; filter configs with "
                    "impact.robot.kinematics.planar_ik first"
                )
            for j, qj in zip(ARM_JOINTS, q, strict=True):
                pb.resetJointState(robot.body, j, float(qj), physicsClientId=client)
            out.append(
                tuple(
                    name
                    for name, body in bodies
                    if _touches(robot.body, body, options.touch_distance_m, client)
                )
            )
    finally:
        for j, (pos, vel) in zip(joints, saved, strict=True):
            pb.resetJointState(robot.body, j, pos, vel, physicsClientId=client)
    return out


def _touches(robot: int, body: int, distance_m: float, client: int) -> bool:
    """Whether any link of `robot` is within `distance_m` [m] of `body`."""
    points = pb.getClosestPoints(robot, body, distance_m, physicsClientId=client)
    return any(p[8] <= distance_m for p in points)
