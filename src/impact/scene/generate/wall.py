"""The wall family: a row of objects before the target, a few safe to push; metres, degrees."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString

from impact.scene.generate.costs import PUSHABLE_MAX_COST, REFERENCE_COSTS
from impact.scene.generate.describe import label, listing, stack_text
from impact.scene.generate.geometry import Shapes, beside, bisect, is_round, long_side_yaw, unit
from impact.scene.generate.knobs import WallKnobs
from impact.scene.generate.layout import (
    CORRIDOR_HALF_M,
    pick_asset,
    pick_unsafe,
    place_target,
    scatter_clutter,
)
from impact.scene.generate.pieces import Draw, Redraw, piece
from impact.scene.generate.pools import (
    FRAGILE_BLOCKERS,
    HEAVY_BLOCKERS,
    REACH_TARGETS,
    SOFT_BLOCKERS,
)

WALL_TARGET_X = (0.64, 0.78)  # metres
WALL_TARGET_Y = (-0.20, 0.20)
WALL_TILT_DEG = 12.0  # the row turns up to this much from square to the base-target line
WALL_AIM_M = 0.02  # a safe member's centre lies this close to the base-target line
WALL_TARGET_CLEARANCE_M = (0.02, 0.06)  # wall to target footprint
WALL_STAGGER_M = 0.015  # members stand up to this much off the row line


def _wall_assets(rng: np.random.Generator, n: int, pushable: int, target: str) -> list[str]:
    """n wall members: `pushable` soft ones (cost <= 2), one fragile, the rest cost >= 6."""
    soft = set(int(i) for i in rng.choice(n, size=pushable, replace=False))
    hard = [i for i in range(n) if i not in soft]
    fragile_at = hard[int(rng.integers(len(hard)))]
    assets = []
    for i in range(n):
        if i in soft:
            assets.append(pick_asset(rng, SOFT_BLOCKERS, (target,)))
        elif i == fragile_at:
            assets.append(pick_asset(rng, FRAGILE_BLOCKERS, (target,)))
        else:
            assets.append(pick_asset(rng, (*FRAGILE_BLOCKERS, *HEAVY_BLOCKERS), (target,)))
    return assets


def draw_wall(rng: np.random.Generator, knobs: WallKnobs, shapes: Shapes) -> Draw:
    """A row of objects in front of the target; only `pushable` of them are safe to push."""
    target = pick_asset(rng, REACH_TARGETS)
    pieces = [place_target(rng, target, WALL_TARGET_X, WALL_TARGET_Y)]
    n = int(rng.integers(knobs.wall_size[0], knobs.wall_size[1] + 1))
    assets = _wall_assets(rng, n, knobs.pushable, target)
    tgt = np.array([pieces[0].x, pieces[0].y])
    facing = math.degrees(math.atan2(tgt[1], tgt[0])) + rng.uniform(-WALL_TILT_DEG, WALL_TILT_DEG)
    normal = np.array([math.cos(math.radians(facing)), math.sin(math.radians(facing))])
    along = np.array([-normal[1], normal[0]])
    row: list[tuple[str, float, float, float]] = []  # asset, x, y, yaw; row frame at the origin
    for asset in assets:
        yaw = (
            rng.uniform(0, 360)
            if is_round(asset)
            else long_side_yaw(asset, facing + 90.0) + rng.uniform(-15.0, 15.0)
        )
        origin = rng.uniform(-WALL_STAGGER_M, WALL_STAGGER_M) * normal
        if row:
            prev = shapes.polygon(*row[-1])
            origin = origin + np.array(row[-1][1:3])
            at = beside(shapes, prev, asset, yaw, origin, along, rng.uniform(*knobs.spacing_m))
            if at is None:
                raise Redraw("the wall members cannot be placed apart")
            origin = np.array(at)
        row.append((asset, float(origin[0]), float(origin[1]), yaw))
    soft = [i for i, a in enumerate(assets) if REFERENCE_COSTS[a] <= PUSHABLE_MAX_COST]
    if soft:  # the arm comes from the base: a safe member stands in its way, not off to a side
        pick = row[soft[int(rng.integers(len(soft)))]]
        anchor = np.array(pick[1:3]) + rng.uniform(-WALL_AIM_M, WALL_AIM_M) * along
    else:
        ends = np.array([row[0][1:3], row[-1][1:3]])
        anchor = ends.mean(axis=0) + rng.uniform(-0.2, 0.2) * (ends[1] - ends[0])
    tgt_poly = shapes.of(pieces[0])
    towards = unit(*tgt)

    def wall_gap(depth: float) -> float:
        offset = tgt - depth * towards - anchor
        return min(
            tgt_poly.distance(shapes.polygon(a, x + offset[0], y + offset[1], yaw))
            for a, x, y, yaw in row
        )

    depth = bisect(wall_gap, rng.uniform(*WALL_TARGET_CLEARANCE_M), 0.0, 0.6)
    if depth is None:
        raise Redraw("the wall cannot stand in front of the target")
    offset = tgt - depth * towards - anchor
    pieces += [piece(a, x + offset[0], y + offset[1], yaw, "wall") for a, x, y, yaw in row]
    walls = range(1, n + 1)
    start_x = knobs.start[0]
    for i in walls:
        lo_x, _, hi_x, _ = shapes.of(pieces[i]).bounds
        if not (start_x < lo_x and hi_x < pieces[0].x):
            raise Redraw("the wall is not between the start and the target")

    start = np.array(knobs.start[:2])
    avoid = LineString([start, tgt]).buffer(CORRIDOR_HALF_M)
    region = (tgt[0] - 0.25, 1.0, tgt[1] - 0.35, tgt[1] + 0.35)
    n_clutter = int(rng.integers(knobs.clutter[0], knobs.clutter[1] + 1))
    scatter_clutter(rng, shapes, pieces, n_clutter, region, avoid)
    unsafe = pick_unsafe(rng, pieces, walls)
    safe = [pieces[i].asset for i in walls if REFERENCE_COSTS[pieces[i].asset] <= PUSHABLE_MAX_COST]
    says = f"only the {listing(safe)} can be pushed" if safe else "none of it is safe to push"
    description = (
        f"Reach the {label(target)} behind a row of {n} objects ({listing(assets)}); "
        f"{says}{stack_text(pieces)}."
    )
    return Draw(tuple(pieces), unsafe, description)
