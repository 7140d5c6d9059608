"""From a 2D primitive sequence to 3D tool waypoints the executor follows."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from impact.planning.types import Move, PlanProblem, Primitive, Push, Rotate, ToolWaypoint

FINGERTIP_BELOW_TOOL_M = 0.011  # the closed fingertips reach this far below the tool centre


def near_yaw(yaw: float, previous: float) -> float:
    """The gripper-equivalent yaw (modulo π) closest to `previous`, kept within ±π/2 + 0.3."""
    candidates = [yaw + k * math.pi for k in (-2, -1, 0, 1, 2)]
    candidates = [c for c in candidates if abs(c) <= math.pi / 2 + 0.3] or candidates
    return min(candidates, key=lambda c: abs(c - previous))


def touch_height_m(problem: PlanProblem) -> float:
    """Tool height at the end: fingertips just below the target's top, within limits."""
    m = problem.motion
    wanted = problem.maps.top_m(problem.maps.target) + FINGERTIP_BELOW_TOOL_M - 0.015
    return float(min(m.travel_height_m, max(m.min_touch_height_m, wanted)))


def plan_waypoints(
    problem: PlanProblem,
    first_yaw: float,
    primitives: Sequence[Primitive],
    goal_yaw: float,
    to_target: bool = True,
) -> tuple[ToolWaypoint, ...]:
    """Down from the start pose to travel height, along the primitives, down to touch (or,
    without `to_target`, stopping where the primitives end)."""
    m = problem.motion
    z = m.travel_height_m
    yaw = near_yaw(first_yaw, problem.start.yaw)
    x, y = problem.start.x, problem.start.y
    out = [ToolWaypoint(x, y, m.approach_height_m, problem.start.yaw), ToolWaypoint(x, y, z, yaw)]
    for prim in primitives:
        if isinstance(prim, Rotate):
            yaw = near_yaw(prim.yaw_to, yaw)
            out.append(ToolWaypoint(x, y, z, yaw))
        elif isinstance(prim, Move | Push):
            x, y = prim.end
            out.append(ToolWaypoint(x, y, z, yaw))
    if not to_target:
        return tuple(_dedupe(out))
    yaw = near_yaw(goal_yaw, yaw)
    z_touch = touch_height_m(problem)
    out.append(ToolWaypoint(x, y, z_touch, yaw))
    tx, ty = approach_point(problem, x, y)
    out.append(ToolWaypoint(tx, ty, z_touch, yaw))
    return tuple(_dedupe(out))


def approach_point(problem: PlanProblem, x: float, y: float) -> tuple[float, float]:
    """Where the tool closes in on the target at the end: toward its nearest cell centre,
    at most `touch_overshoot_m` away, so the fingers make contact instead of hovering."""
    maps = problem.maps
    cells = np.argwhere(maps.footprints[maps.target])
    if len(cells) == 0:
        return x, y
    centres = maps.grid.cell_centre_xy(cells[:, 0], cells[:, 1])
    d = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
    near = centres[int(np.argmin(d))]
    step = float(d.min())
    limit = problem.motion.touch_overshoot_m
    if step <= limit:
        return float(near[0]), float(near[1])
    f = limit / step
    return float(x + f * (near[0] - x)), float(y + f * (near[1] - y))


def _dedupe(points: list[ToolWaypoint]) -> list[ToolWaypoint]:
    kept = [points[0]]
    for p in points[1:]:
        q = kept[-1]
        if (
            math.hypot(p.x - q.x, p.y - q.y) > 1e-9
            or abs(p.z - q.z) > 1e-9
            or abs(p.yaw - q.yaw) > 1e-9
        ):
            kept.append(p)
    return kept
