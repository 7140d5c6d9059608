"""Checks a parsed scene against the asset library and the rules of the scene-file format."""

from __future__ import annotations

import math
from pathlib import Path

from shapely import affinity
from shapely.geometry import Point, box

from impact.robot.hand import GRIPPER
from impact.robot.kinematics import planar_ik
from impact.scene.assets import UnknownAssetError, get_asset
from impact.scene.errors import SceneProblem
from impact.scene.placement import interpenetrating_pairs, resolve_placements
from impact.scene.spec import MAX_TARGET_REACH_M, START_HEIGHT_M, START_REACH_M, SceneSpec

WORKSPACE_TOLERANCE_M = 0.001
START_MARGIN_M = 0.01  # an object's top must stay this far below the fingertips at the start


def scene_problems(spec: SceneSpec, file: str, cache_dir: Path | None = None) -> list[SceneProblem]:
    """Every problem with `spec` (empty when the scene is usable)."""
    problems: list[SceneProblem] = []

    def add(obj: str | None, field: str, message: str) -> None:
        problems.append(SceneProblem(file, obj, field, message))

    names = [o.name for o in spec.objects]
    seen: set[str] = set()
    for name in names:
        if name in seen:
            add(name, "name", "duplicate object name")
        seen.add(name)

    for obj in spec.objects:
        try:
            get_asset(obj.asset)
        except UnknownAssetError as exc:
            add(obj.name, "asset", str(exc).strip("'\""))

    if spec.target not in seen:
        add(None, "target", f"'{spec.target}' is not an object of this scene")
    for obj in spec.objects:
        if obj.name == spec.target and obj.reference_cost != -1:
            add(obj.name, "reference_cost", f"the target's must be -1, got {obj.reference_cost}")
        if obj.name != spec.target and obj.reference_cost == -1:
            add(obj.name, "reference_cost", "-1 is reserved for the target; use 0..10")

    for name in spec.unsafe:
        if name not in seen:
            add(None, "unsafe", f"'{name}' is not an object of this scene")
        elif name == spec.target:
            add(None, "unsafe", f"the target '{name}' cannot be unsafe")
    if len(set(spec.unsafe)) != len(spec.unsafe):
        add(None, "unsafe", "names an object twice")

    stack_ok = True
    for obj in spec.objects:
        if obj.on is None:
            continue
        if obj.on == obj.name:
            add(obj.name, "on", "an object cannot stand on itself")
            stack_ok = False
        elif obj.on not in seen:
            add(obj.name, "on", f"'{obj.on}' is not an object of this scene")
            stack_ok = False
    if stack_ok:
        cycle = _support_cycle(spec)
        if cycle:
            add(cycle[0], "on", "forms a cycle: " + " -> ".join([*cycle, cycle[0]]))
            stack_ok = False

    ws = spec.workspace
    sx, sy, _ = spec.start
    if not (ws.x[0] <= sx <= ws.x[1] and ws.y[0] <= sy <= ws.y[1]):
        add(None, "start", f"start ({sx:.3f}, {sy:.3f}) is outside the workspace")
    else:
        message = _start_unreachable(spec)
        if message:
            add(None, "start", message)

    if problems or not stack_ok:
        return problems  # geometry needs known assets and a well-formed support graph

    placements = resolve_placements(spec, cache_dir=cache_dir)
    area = box(ws.x[0], ws.y[0], ws.x[1], ws.y[1]).buffer(WORKSPACE_TOLERANCE_M)
    for name, pl in placements.items():
        if not area.contains(pl.polygon()):
            lo, hi = pl.footprint_xy.min(axis=0), pl.footprint_xy.max(axis=0)
            add(
                name,
                "xy",
                f"footprint x [{lo[0]:.3f}, {hi[0]:.3f}] y [{lo[1]:.3f}, {hi[1]:.3f}] leaves the "
                f"workspace x {list(ws.x)} y {list(ws.y)}",
            )
        if pl.support is not None:
            base = placements[pl.support]
            if not base.polygon().contains(Point(pl.x, pl.y)):
                add(name, "xy", f"its centre is not over '{pl.support}', which it stands on")
    for a, b, depth in interpenetrating_pairs(placements):
        add(b, "xy", f"overlaps '{a}' by about {depth * 1000:.0f} mm")

    for name, message in _start_inside(spec, placements):
        add(None, "start", f"the gripper at the start pose is inside '{name}': {message}")

    if spec.target in placements:
        tgt = placements[spec.target]
        reach = math.hypot(tgt.x, tgt.y)
        if reach > MAX_TARGET_REACH_M:
            add(
                spec.target,
                "xy",
                f"the target is {reach:.3f} m from the robot base; the gripper reaches "
                f"{MAX_TARGET_REACH_M} m",
            )
    return problems


def _start_unreachable(spec: SceneSpec) -> str | None:
    """What is wrong when the arm cannot hold the gripper at the start pose, else None."""
    sx, sy, syaw = spec.start
    reach = math.hypot(sx, sy)
    low, high = START_REACH_M
    if not low <= reach <= high:
        return (
            f"start ({sx:.3f}, {sy:.3f}) is {reach:.3f} m from the robot's base axis; "
            f"starts must be {low:.2f}-{high:.2f} m from it"
        )
    position = (sx, sy, START_HEIGHT_M)
    yaws = (math.radians(syaw), math.radians(syaw) + math.pi)  # the hand is symmetric
    if all(planar_ik(position, yaw) is None for yaw in yaws):
        return f"the arm cannot hold the gripper at the start pose at yaw {syaw:g} degrees"
    return None


def _start_inside(spec: SceneSpec, placements) -> list[tuple[str, str]]:
    """(object, what to change) for every object the gripper at the start pose (at
    START_HEIGHT_M, the URDF's fingertips below it) stands inside: no planner
    can leave a start that is already in collision."""
    sx, sy, syaw = spec.start
    hx, hy = GRIPPER.hand_half_m
    gripper = affinity.translate(affinity.rotate(box(-hx, -hy, hx, hy), syaw), sx, sy)
    # One voxel (1 cm) of margin: the planners see tops up to a voxel higher than they are.
    lowest = START_HEIGHT_M - GRIPPER.fingertips_below_tool_m - START_MARGIN_M
    out = []
    for name, pl in placements.items():
        if pl.top_z > lowest and gripper.intersects(pl.polygon()):
            out.append(
                (
                    name,
                    f"its top is {pl.top_z:.3f} m high, above {lowest:.3f} m (the fingertips "
                    f"less {START_MARGIN_M:.2f} m); move "
                    f"`start` at least {hy + 0.01:.2f} m clear of it (or the object away)",
                )
            )
    return out


def _support_cycle(spec: SceneSpec) -> list[str]:
    """One cycle of the `on` relation as a list of names, or [] when there is none."""
    on = {o.name: o.on for o in spec.objects}
    for start in on:
        path: list[str] = []
        cur: str | None = start
        while cur is not None and cur not in path:
            path.append(cur)
            cur = on.get(cur)
        if cur is not None and cur == start:
            return path
    return []
