"""The gap family: a target behind a narrow gap between two fragile objects; metres, degrees."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString
from shapely.ops import nearest_points

from impact.scene.generate.describe import label, stack_text
from impact.scene.generate.geometry import Shapes, beside, long_side_yaw, unit
from impact.scene.generate.knobs import GapKnobs
from impact.scene.generate.layout import (
    CORRIDOR_HALF_M,
    pick_asset,
    place_target,
    scatter_clutter,
)
from impact.scene.generate.pieces import Draw, Piece, Redraw, piece
from impact.scene.generate.pools import FRAGILE_BLOCKERS, REACH_TARGETS

GAP_TARGET_X = (0.60, 0.76)  # metres
GAP_TARGET_Y = (-0.22, 0.22)
GAP_DEPTH_M = (0.12, 0.18)  # gap centre to target centre, along the base-target line
GAP_SKEW_M = 0.02  # one gap object stands up to this much nearer or farther than the other
FLANK_CLEARANCE_M = (0.01, 0.04)  # flank to gap object: too tight for the hand (6 cm)
FLANK_POOLS = (  # tall and at least 7 cm across, so that they close the row beside the gap
    FRAGILE_BLOCKERS,
    ("cereal_box", "volleyball", "spray_bottle", "mustard_bottle", "power_drill", "sugar_box"),
    ("toy_bear", "plush_toy", "cardboard_box"),
)


def draw_gap(rng: np.random.Generator, knobs: GapKnobs, shapes: Shapes) -> Draw:
    """A target behind a gap between two fragile objects, flanked and cluttered."""
    target = pick_asset(rng, REACH_TARGETS)
    pieces = [place_target(rng, target, GAP_TARGET_X, GAP_TARGET_Y)]
    tgt = np.array([pieces[0].x, pieces[0].y])
    u = unit(*tgt)  # the arm trails from the tool toward the base: its way runs through the gap
    v = np.array([-u[1], u[0]])
    centre = tgt - rng.uniform(*GAP_DEPTH_M) * u
    lo, hi = knobs.gap_m
    width = rng.uniform(lo + 0.0015, hi - 0.0015)  # rounding to 1 mm moves it by < 1.5 mm
    left, right = (pick_asset(rng, FRAGILE_BLOCKERS, (target,)) for _ in range(2))
    yaw_l, yaw_r = rng.uniform(0, 360), rng.uniform(0, 360)
    poly_l = shapes.polygon(left, 0.0, 0.0, yaw_l)
    skew = rng.uniform(-GAP_SKEW_M, GAP_SKEW_M) * u
    at = beside(shapes, poly_l, right, yaw_r, skew, -v, width)
    if at is None:
        raise Redraw("the gap objects cannot be placed apart")
    a, b = nearest_points(poly_l, shapes.polygon(right, *at, yaw_r))
    shift = centre + rng.uniform(-0.01, 0.01) * v - 0.5 * np.array([a.x + b.x, a.y + b.y])
    pieces.append(piece(left, *shift, yaw_l, "gap"))
    pieces.append(piece(right, *(np.array(at) + shift), yaw_r, "gap"))
    measured = shapes.of(pieces[1]).distance(shapes.of(pieces[2]))
    if not lo <= measured <= hi:
        raise Redraw(f"the rounded gap {measured:.4f} m left the range")

    n_clutter = int(rng.integers(knobs.clutter[0], knobs.clutter[1] + 1))
    sides = [(1, 1.0), (2, -1.0)] if rng.uniform() < 0.5 else [(2, -1.0), (1, 1.0)]
    for anchor, sign in sides[: min(2, n_clutter)]:
        pieces.append(_flank(rng, shapes, pieces, anchor, sign * v, u))
    start = np.array(knobs.start[:2])
    corridor = LineString([centre - 0.30 * u, tgt]).buffer(CORRIDOR_HALF_M)
    corridor = corridor.union(LineString([start, centre]).buffer(CORRIDOR_HALF_M))
    region = (centre[0] - 0.10, 1.0, tgt[1] - 0.35, tgt[1] + 0.35)
    scatter_clutter(rng, shapes, pieces, n_clutter - min(2, n_clutter), region, corridor)
    unsafe = (1, 2)
    description = (
        f"Reach the {label(target)} behind the {100 * measured:.0f} cm gap between the "
        f"{label(left)} and the {label(right)}, turning the gripper to fit{stack_text(pieces)}."
    )
    return Draw(tuple(pieces), unsafe, description)


def _flank(rng, shapes: Shapes, pieces, anchor: int, outward, u) -> Piece:
    """An object beside pieces[anchor], further out along `outward`, closing the next gap."""
    base = pieces[anchor]
    for _ in range(8):
        pool = FLANK_POOLS[int(rng.integers(len(FLANK_POOLS)))]
        asset = pick_asset(rng, pool, (pieces[0].asset,))
        yaw = long_side_yaw(asset, math.degrees(math.atan2(u[1], u[0])) + 90.0)
        yaw += rng.uniform(-20.0, 20.0)
        origin = np.array([base.x, base.y]) + rng.uniform(-0.03, 0.03) * u
        clearance = rng.uniform(*FLANK_CLEARANCE_M)
        at = beside(shapes, shapes.of(base), asset, yaw, origin, outward, clearance)
        if at is not None:
            return piece(asset, *at, yaw, "flank")
    raise Redraw("no flank object fits beside the gap")
