"""Placing pieces (target, clutter, stacks) and the checks every draw must pass; metres."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely import affinity
from shapely.geometry import Polygon, box

from impact.robot.hand import GRIPPER
from impact.scene.generate.costs import FRAGILE_MIN_COST, REFERENCE_COSTS
from impact.scene.generate.geometry import Shapes
from impact.scene.generate.pieces import Piece, Redraw, piece
from impact.scene.generate.pools import CLUTTER_POOLS, MAX_STACK_TOP_M, STACK_CHANCE, STACKS
from impact.scene.spec import DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y, MAX_TARGET_REACH_M

# The hand at the tool, half extents across / along the fingers: the URDF's, which the
# planners check too (`impact.robot.hand`).
HAND_HALF_M = GRIPPER.hand_half_m

START_CLEARANCE_M = 0.04  # objects keep this far from the hand at its start pose
WORKSPACE_MARGIN_M = 0.003  # footprints keep inside the workspace by this much
MIN_CLEARANCE_M = 0.003  # no two table-standing footprints closer than this (after rounding)
CLUTTER_CLEARANCE_M = (0.01, 0.04)  # clearance of clutter to its nearest neighbour
TARGET_CLEARANCE_M = 0.01  # every object keeps this far from the target
REACH_LIMIT_M = MAX_TARGET_REACH_M - 0.01  # keep the target's centre inside the reach
STACK_INSET_M = 0.01  # a top's footprint stays this far inside its support's
CORRIDOR_HALF_M = 0.06  # clutter keeps out of the hand's straight way to the target, m


def pick_asset(rng: np.random.Generator, pool: Sequence[str], exclude: Sequence[str] = ()) -> str:
    options = [a for a in pool if a not in exclude]
    return options[int(rng.integers(len(options)))]


def _clutter_asset(rng: np.random.Generator, exclude: Sequence[str]) -> str:
    """Any clutter asset but `exclude`: first a pool (a third fragile), then one of it."""
    return pick_asset(rng, CLUTTER_POOLS[int(rng.integers(len(CLUTTER_POOLS)))], exclude)


def hand_keep_out(start: tuple[float, float, float]) -> Polygon:
    """The hand at its start pose, grown by START_CLEARANCE_M: no object may stand there."""
    hx, hy = HAND_HALF_M
    hand = affinity.rotate(box(-hx, -hy, hx, hy), start[2], origin=(0, 0))
    return affinity.translate(hand, start[0], start[1]).buffer(START_CLEARANCE_M)


def check_layout(shapes: Shapes, pieces: Sequence[Piece], start) -> None:
    """Reject pieces that leave the workspace, crowd each other, the target or the start hand."""
    (x0, x1), (y0, y1) = DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y
    area = box(x0, y0, x1, y1).buffer(-WORKSPACE_MARGIN_M)
    keep_out = hand_keep_out(start)
    polys = [shapes.of(p) for p in pieces]
    target = pieces[0]
    if math.hypot(target.x, target.y) > REACH_LIMIT_M:
        raise Redraw("the target is out of reach")
    for i, (p, poly) in enumerate(zip(pieces, polys, strict=True)):
        if not area.contains(poly):
            raise Redraw(f"{p.asset} leaves the workspace")
        if p.on is not None:
            support = polys[p.on].buffer(-STACK_INSET_M)
            if not support.contains(poly):
                raise Redraw(f"{p.asset} overhangs its support")
            continue
        if poly.intersects(keep_out):
            raise Redraw(f"{p.asset} stands where the hand starts")
        for j in range(i):
            if pieces[j].on is not None:
                continue
            need = TARGET_CLEARANCE_M if j == 0 else MIN_CLEARANCE_M
            if poly.distance(polys[j]) < need:
                raise Redraw(f"{p.asset} crowds {pieces[j].asset}")


def place_target(rng, asset: str, x_range, y_range) -> Piece:
    """The target at a random pose in the given ranges [m], inside the reach."""
    x, y = rng.uniform(*x_range), rng.uniform(*y_range)
    if math.hypot(x, y) > REACH_LIMIT_M:
        raise Redraw("the target is out of reach")
    return piece(asset, x, y, rng.uniform(0.0, 360.0), "target")


def _scatter(
    rng: np.random.Generator,
    shapes: Shapes,
    pieces: list[Piece],
    asset: str,
    region: tuple[float, float, float, float],
    avoid: Polygon,
    tries: int = 30,
) -> Piece:
    """`asset` at a random pose in region (x0, x1, y0, y1) [m], apart from pieces and `avoid`."""
    (wx0, wx1), (wy0, wy1) = DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y
    x0, x1 = max(region[0], wx0), min(region[1], wx1)
    y0, y1 = max(region[2], wy0), min(region[3], wy1)
    area = box(wx0, wy0, wx1, wy1).buffer(-WORKSPACE_MARGIN_M)
    others = [shapes.of(p) for p in pieces if p.on is None]
    for _ in range(tries):
        p = piece(asset, rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(0, 360), "clutter")
        poly = shapes.of(p)
        clearance = rng.uniform(*CLUTTER_CLEARANCE_M)
        if not area.contains(poly) or poly.intersects(avoid):
            continue
        if all(poly.distance(o) >= clearance for o in others):
            return p
    raise Redraw(f"no room for the {asset}")


def stack_on(rng: np.random.Generator, shapes: Shapes, pieces: list[Piece], support: int) -> Piece:
    """Something from STACKS standing inside the footprint of pieces[support]."""
    base = pieces[support]
    top_asset = pick_asset(rng, STACKS[base.asset], exclude=(pieces[0].asset,))
    if shapes.height(base.asset) + shapes.height(top_asset) > MAX_STACK_TOP_M:
        raise Redraw(f"a {top_asset} on the {base.asset} is too tall")
    inner = shapes.of(base).buffer(-STACK_INSET_M)
    for _ in range(20):
        dx, dy = rng.uniform(-0.05, 0.05, size=2)
        top = piece(top_asset, base.x + dx, base.y + dy, rng.uniform(0, 360), "top", support)
        if inner.contains(shapes.of(top)):
            return top
    raise Redraw(f"the {top_asset} does not fit on the {base.asset}")


def scatter_clutter(
    rng: np.random.Generator,
    shapes: Shapes,
    pieces: list[Piece],
    count: int,
    region: tuple[float, float, float, float],
    avoid: Polygon,
) -> None:
    """Add `count` clutter objects to pieces; now and then the first is a support with a top."""
    stack = count > 0 and rng.uniform() < STACK_CHANCE
    target = (pieces[0].asset,)
    for k in range(count):
        support = stack and k == 0
        asset = pick_asset(rng, tuple(STACKS), target) if support else _clutter_asset(rng, target)
        pieces.append(_scatter(rng, shapes, pieces, asset, region, avoid))
        if support:
            pieces.append(stack_on(rng, shapes, pieces, len(pieces) - 1))


def pick_unsafe(
    rng: np.random.Generator, pieces: Sequence[Piece], first: Sequence[int]
) -> tuple[int, ...]:
    """1-2 fragile non-target pieces; the first from `first` (the family's fragile members)."""
    fragile = [
        i for i in range(1, len(pieces)) if REFERENCE_COSTS[pieces[i].asset] >= FRAGILE_MIN_COST
    ]
    lead = [i for i in first if i in fragile]
    if not lead:
        raise Redraw("no fragile object to protect")
    one = lead[int(rng.integers(len(lead)))]
    rest = [i for i in fragile if i != one]
    if rest and rng.uniform() < 0.5:
        return (one, rest[int(rng.integers(len(rest)))])
    return (one,)
