"""What an execution produced: contacts and poses over time, and why it ended."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np


class ExecutionEnd(StrEnum):
    """Why `World.execute` stopped."""

    COMPLETED = "completed"  # the tool arrived at the last waypoint
    TOUCHED = "touched"  # the gripper came within the stop distance of the stop object
    STUCK = "stuck"  # no progress along the path for `stuck_after_s`
    TIME_LIMIT = "time_limit"  # `time_limit_s` of simulated time ran out


@dataclass(frozen=True)
class ObjectPose:
    """An object's centre-of-mass position (metres) and orientation quaternion (x, y, z, w)."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]

    def tilt_rad(self) -> float:
        """Angle between the object's +z axis and the world's +z axis."""
        x, y, _z, _w = self.orientation
        zz = 1.0 - 2.0 * (x * x + y * y)
        return float(np.arccos(np.clip(zz, -1.0, 1.0)))


@dataclass(frozen=True)
class Rollout:
    """A trajectory execution.

    contact: (T, N) bool, robot touching object j at step t; object order `object_names`.
    pose_times_s: (P,) seconds; poses: P tuples of one ObjectPose per object.
    tool_path: (T, 4) x, y, z [m], yaw [rad] of the tool centre at each step.
    """

    end: ExecutionEnd
    time_step_s: float
    object_names: tuple[str, ...]
    contact: np.ndarray
    tool_path: np.ndarray
    pose_times_s: np.ndarray
    poses: tuple[tuple[ObjectPose, ...], ...]
    waypoints_done: int  # how many of the given waypoints the command passed

    @property
    def duration_s(self) -> float:
        return self.contact.shape[0] * self.time_step_s

    def contact_seconds(self) -> dict[str, float]:
        """Simulated seconds of contact between the robot and each object."""
        per = self.contact.sum(axis=0) * self.time_step_s
        return {n: float(per[j]) for j, n in enumerate(self.object_names)}

    def then(self, later: Rollout) -> Rollout:
        """This execution followed by a later one in the same world (their logs joined, the
        later's times shifted; it says how the whole ended)."""
        if later.object_names != self.object_names or later.time_step_s != self.time_step_s:
            raise ValueError("rollouts of different worlds cannot be joined")
        return Rollout(
            end=later.end,
            time_step_s=self.time_step_s,
            object_names=self.object_names,
            contact=np.vstack([self.contact, later.contact]),
            tool_path=np.vstack([self.tool_path, later.tool_path]),
            pose_times_s=np.concatenate(
                [self.pose_times_s, later.pose_times_s[1:] + self.duration_s]
            ),
            poses=(*self.poses, *later.poses[1:]),
            waypoints_done=self.waypoints_done + later.waypoints_done,
        )

    def initial_pose(self, name: str) -> ObjectPose:
        return self.poses[0][self.object_names.index(name)]

    def final_pose(self, name: str) -> ObjectPose:
        return self.poses[-1][self.object_names.index(name)]
