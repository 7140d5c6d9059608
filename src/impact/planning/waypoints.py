"""From a 2D primitive sequence to 3D tool waypoints the executor follows."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from impact.planning.gripper import FINGERTIP_BELOW_TOOL_M
from impact.planning.types import (
    Move,
    PlanProblem,
    Primitive,
    Push,
    Rotate,
    ToolWaypoint,
    Transit,
)
from impact.robot.kinematics import planar_reachable


def _short_turn(yaw: float, previous: float) -> float:
    """The gripper-equivalent yaw (modulo π) closest to `previous`: the short way round."""
    return previous + (yaw - previous + math.pi / 2) % math.pi - math.pi / 2


def arm_yaws(points: Sequence[tuple[float, float]], yaws: Sequence[float], window) -> list[float]:
    """Physical yaws [rad] for gripper yaws (each meaningful modulo π) at tool positions
    [m]: every turn takes the short way, and the whole sequence is shifted by the multiple
    of π that keeps yaw − bearing deepest inside the arm's `window` (lo, hi)."""
    if not yaws:
        return []
    out = [float(yaws[0])]
    for yaw in yaws[1:]:
        out.append(_short_turn(yaw, out[-1]))
    rel = np.asarray(out) - np.arctan2([p[1] for p in points], [p[0] for p in points])
    lo, hi = window

    def margin(k: int) -> float:
        shifted = rel + k * math.pi
        return float(min((shifted - lo).min(), (hi - shifted).min()))

    best = max(range(-3, 4), key=lambda k: (margin(k), -abs(k)))
    return [y + best * math.pi for y in out]


def touch_height_wanted_m(target_top_m: float) -> float:
    """Tool height [m] that puts the fingertips 1.5 cm below the target's perceived top."""
    return target_top_m + FINGERTIP_BELOW_TOOL_M - 0.015


def touch_height_m(problem: PlanProblem) -> float:
    """Tool height at the end: fingertips just below the target's top, within limits."""
    m = problem.motion
    wanted = touch_height_wanted_m(problem.maps.top_m(problem.maps.target))
    return float(min(m.travel_height_m, max(m.min_touch_height_m, wanted)))


def plan_waypoints(
    problem: PlanProblem,
    first_yaw: float,
    primitives: Sequence[Primitive],
    goal_yaw: float,
    through: int | None = None,
) -> tuple[ToolWaypoint, ...]:
    """Down from the start pose to travel height (after a transit to the descent point when
    the plan begins with one), along the primitives, down to touch. With `through`, only the
    waypoints up to the end of primitive `through` (yaws are still chosen for the whole
    plan, so the two agree)."""
    m = problem.motion
    z = m.travel_height_m
    x, y = problem.start.x, problem.start.y
    rows = []  # (x, y, z, gripper yaw modulo π)
    ends = []
    transit = primitives[0] if primitives and isinstance(primitives[0], Transit) else None
    if transit is not None:
        if transit.height_m > m.approach_height_m + 1e-9:
            # Up first, clear of what is near, at the start's yaw: turn only once up there.
            rows.append((x, y, transit.height_m, problem.start.yaw))
        x, y = transit.end
        rows.append((x, y, max(transit.height_m, m.approach_height_m), first_yaw))
    rows.append((x, y, z, first_yaw))
    if transit is not None:
        ends.append(len(rows))
    for prim in primitives:
        if isinstance(prim, Transit):
            continue
        if isinstance(prim, Rotate):
            rows.append((x, y, z, prim.yaw_to))
        elif isinstance(prim, Move | Push):
            x, y = prim.end
            rows.append((x, y, z, rows[-1][3]))
        ends.append(len(rows))
    z_touch = touch_height_m(problem)
    rows.append((x, y, z_touch, goal_yaw))
    tx, ty = approach_point(problem, x, y, z_touch)
    rows.append((tx, ty, z_touch, goal_yaw))
    yaws = arm_yaws([(r[0], r[1]) for r in rows], [r[3] for r in rows], m.yaw_window_rad)
    start = ToolWaypoint(problem.start.x, problem.start.y, m.approach_height_m, problem.start.yaw)
    out = [start, *(ToolWaypoint(r[0], r[1], r[2], w) for r, w in zip(rows, yaws, strict=True))]
    if through is not None:
        out = out[: 1 + ends[through]]
    return tuple(_dedupe(out))


def approach_point(problem: PlanProblem, x: float, y: float, z_m: float) -> tuple[float, float]:
    """Where the tool closes in on the target at the end, at height `z_m` [m]: toward its
    nearest cell centre, at most `touch_overshoot_m` away, so the fingers make contact
    instead of hovering; and, with `MotionConfig.arm_reach`, no farther along that line
    than the executor's posture holds the tool (`robot.kinematics.planar_reachable`)."""
    maps = problem.maps
    cells = np.argwhere(maps.footprints[maps.target])
    if len(cells) == 0:
        return x, y
    centres = maps.grid.cell_centre_xy(cells[:, 0], cells[:, 1])
    d = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
    near = centres[int(np.argmin(d))]
    step = float(d.min())
    limit = problem.motion.touch_overshoot_m
    f = 1.0 if step <= limit else limit / step

    def at(t: float) -> tuple[float, float]:
        return float(x + t * (near[0] - x)), float(y + t * (near[1] - y))

    if problem.motion.arm_reach:
        f = _held_fraction(at, f, z_m)
    return at(f)


def _held_fraction(at, f: float, z_m: float) -> float:
    """The largest fraction in [0, f] (to 0.1 mm over 3 cm) whose point `at(t)` the arm holds
    at `z_m`, found by bisection from the start (fraction 0), which the plan holds."""
    if planar_reachable(np.asarray(at(f)), z_m):
        return f
    good, bad = 0.0, f
    for _ in range(9):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if planar_reachable(np.asarray(at(mid)), z_m) else (good, mid)
    return good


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
