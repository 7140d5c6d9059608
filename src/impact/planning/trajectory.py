"""Time-parametrising tool waypoints at the executor's speed limits, and naming each segment.

The rule is the executor's (`sim/execution.py` follows it): each segment takes the longer of
its length over the tool speed and its yaw turn over the yaw rate. Units: metres, radians,
seconds, in the robot base frame (the simulator's world frame, z = 0 the table top).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from impact.planning.types import Move, Primitive, Push, Rotate, ToolWaypoint, Transit

MIN_SEGMENT_S = 1e-9  # a zero-length segment still takes a tick, so times strictly increase
START, DESCEND, TOUCH = "start", "descend", "touch"  # rows that are no planned primitive


def wrap_angle(angle: float) -> float:
    """`angle` [rad] in [-π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def segment_durations(
    points: np.ndarray, yaws: np.ndarray, speed: float, yaw_rate: float
) -> np.ndarray:
    """Seconds each segment takes at the speed limits [m/s, rad/s]; points (N, 3) -> (N-1,)."""
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    turns = np.abs(np.array([wrap_angle(b - a) for a, b in itertools.pairwise(yaws)]))
    return np.maximum(np.maximum(lengths / speed, turns / yaw_rate), MIN_SEGMENT_S)


@dataclass(frozen=True)
class TrajectoryPoint:
    """The tool centre at time t [s]: x, y, z [m], yaw [rad]; `primitive` names the segment
    that ends here (`start` for the first point, `descend` between primitives, `touch` last)."""

    t: float
    x: float
    y: float
    z: float
    yaw: float
    primitive: str


@dataclass(frozen=True)
class Trajectory:
    """Timed tool waypoints; speeds [m/s, rad/s] are the limits it was timed at."""

    points: tuple[TrajectoryPoint, ...]
    tool_speed_m_s: float
    yaw_rate_rad_s: float

    @property
    def duration_s(self) -> float:
        return self.points[-1].t if self.points else 0.0

    def waypoints(self) -> tuple[ToolWaypoint, ...]:
        return tuple(ToolWaypoint(p.x, p.y, p.z, p.yaw) for p in self.points)


def _ends_at(prim: Primitive, a: ToolWaypoint, b: ToolWaypoint, tol: float = 1e-6) -> bool:
    if isinstance(prim, Rotate):
        same_place = math.hypot(b.x - prim.at[0], b.y - prim.at[1]) < tol
        return same_place and abs(b.yaw - a.yaw) > tol
    if isinstance(prim, Move | Push | Transit):
        return math.hypot(b.x - prim.end[0], b.y - prim.end[1]) < tol
    return False


def segment_primitives(
    waypoints: Sequence[ToolWaypoint], primitives: Sequence[Primitive]
) -> list[str]:
    """For each waypoint, the kind of the primitive whose segment ends there (in plan order),
    `start` first, `descend` for the vertical steps between, `touch` after the last one."""
    names = [START] if waypoints else []
    k = 0
    for a, b in itertools.pairwise(waypoints):
        if k < len(primitives) and _ends_at(primitives[k], a, b):
            names.append(primitives[k].kind)
            k += 1
        else:
            names.append(TOUCH if k >= len(primitives) else DESCEND)
    return names


def time_parametrise(
    waypoints: Sequence[ToolWaypoint],
    primitives: Sequence[Primitive],
    tool_speed_m_s: float,
    yaw_rate_rad_s: float,
) -> Trajectory:
    """Timestamps for the waypoints at the speed limits (the executor's rule, above)."""
    if not waypoints:
        return Trajectory((), tool_speed_m_s, yaw_rate_rad_s)
    points = np.array([[w.x, w.y, w.z] for w in waypoints], dtype=float)
    yaws = np.array([w.yaw for w in waypoints], dtype=float)
    times = np.concatenate(
        [[0.0], np.cumsum(segment_durations(points, yaws, tool_speed_m_s, yaw_rate_rad_s))]
    )
    kinds = segment_primitives(waypoints, primitives)
    rows = tuple(
        TrajectoryPoint(float(t), w.x, w.y, w.z, w.yaw, kind)
        for t, w, kind in zip(times, waypoints, kinds, strict=True)
    )
    return Trajectory(rows, tool_speed_m_s, yaw_rate_rad_s)
