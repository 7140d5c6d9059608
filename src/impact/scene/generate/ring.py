"""The ring family: a small target inside a closed ring of objects; metres, degrees."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely.geometry import Polygon, box

from impact.scene.generate.describe import label, listing, stack_text
from impact.scene.generate.geometry import Shapes, bisect
from impact.scene.generate.knobs import RingKnobs
from impact.scene.generate.layout import (
    REACH_LIMIT_M,
    WORKSPACE_MARGIN_M,
    hand_keep_out,
    pick_asset,
    pick_unsafe,
    stack_on,
)
from impact.scene.generate.pieces import Draw, Redraw, piece
from impact.scene.generate.pools import (
    FRAGILE_BLOCKERS,
    MIDDLE_BLOCKERS,
    PUSHABLE_BLOCKERS,
    SMALL_TARGETS,
    STACK_CHANCE,
)
from impact.scene.spec import DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y

RING_RADIAL_JITTER_M = 0.015  # each member's own offset from the ring radius
RING_YAW_JITTER_DEG = 25.0  # each member's turn from tangential
RING_TARGET_X = (0.45, 0.72)  # metres
RING_TARGET_Y = (-0.25, 0.25)  # metres


def _ring_assets(
    rng: np.random.Generator, n: int, share: float, target: str
) -> tuple[list[str], int | None]:
    """n members in ring order (fragile ones, one pushable door, the rest mixed) and the
    position of the one to stack something on (None: no stack this time)."""
    n_fragile = min(n, max(1, math.floor(share * n + 0.5)))
    assets = [pick_asset(rng, FRAGILE_BLOCKERS, (target,)) for _ in range(n_fragile)]
    if n_fragile < n:
        assets.append(pick_asset(rng, PUSHABLE_BLOCKERS, (target,)))
    support = None
    if len(assets) < n and rng.uniform() < STACK_CHANCE:
        support = len(assets)
        assets.append(pick_asset(rng, ("book_stack", "cardboard_box"), (target,)))
    while len(assets) < n:
        pool = PUSHABLE_BLOCKERS if rng.uniform() < 0.5 else MIDDLE_BLOCKERS
        assets.append(pick_asset(rng, pool, (target,)))
    order = [int(i) for i in rng.permutation(n)]
    return [assets[i] for i in order], (None if support is None else order.index(support))


class _Ring:
    """Members on a circle round the origin; member i at angle a has yaw a + 90 + twist_i."""

    def __init__(self, shapes: Shapes, assets, radial, twist) -> None:
        self.shapes, self.assets, self.radial, self.twist = shapes, assets, radial, twist

    def pose(self, i: int, radius: float, angle: float) -> tuple[float, float, float]:
        r = radius + self.radial[i]
        yaw = math.degrees(angle) + 90.0 + self.twist[i]
        return r * math.cos(angle), r * math.sin(angle), yaw

    def polygon(self, i: int, radius: float, angle: float) -> Polygon:
        return self.shapes.polygon(self.assets[i], *self.pose(i, radius, angle))

    def step(self, i: int, radius: float, gap: float) -> float:
        """Angle [rad] from member i to member i+1 that leaves `gap` [m] between them."""
        j = (i + 1) % len(self.assets)
        first = self.polygon(i, radius, 0.0)
        turn = bisect(lambda a: first.distance(self.polygon(j, radius, a)), gap, 0.0, math.pi)
        return math.pi if turn is None else turn

    def total(self, radius: float, gaps) -> float:
        return sum(self.step(i, radius, g) for i, g in enumerate(gaps))

    def solve(self, gaps, r_lo: float, r_hi: float) -> float:
        """The radius [m] in [r_lo, r_hi] at which the members close the circle."""
        if self.total(r_hi, gaps) > 2 * math.pi:
            raise Redraw("the members do not fit on a ring of the largest radius")
        if self.total(r_lo, gaps) < 2 * math.pi:
            raise Redraw("the members are too few or small to close a ring of the least radius")
        for _ in range(16):
            mid = 0.5 * (r_lo + r_hi)
            if self.total(mid, gaps) > 2 * math.pi:
                r_lo = mid
            else:
                r_hi = mid
        return r_hi


def draw_ring(rng: np.random.Generator, knobs: RingKnobs, shapes: Shapes) -> Draw:
    """A small target inside a closed ring of mixed-cost objects."""
    target = pick_asset(rng, SMALL_TARGETS)
    n = int(rng.integers(knobs.objects[0], knobs.objects[1] + 1))
    assets, support = _ring_assets(rng, n, knobs.fragile_share, target)
    gaps = rng.uniform(*knobs.gap_m, size=n)
    radial = rng.uniform(-RING_RADIAL_JITTER_M, RING_RADIAL_JITTER_M, size=n)
    twist = rng.uniform(-RING_YAW_JITTER_DEG, RING_YAW_JITTER_DEG, size=n)
    ring = _Ring(shapes, assets, radial, twist)
    radius = ring.solve(gaps, *knobs.radius_m)
    angles = [0.0]
    for i in range(n - 1):
        angles.append(angles[-1] + ring.step(i, radius, gaps[i]))
    local = [ring.pose(i, radius, a) for i, a in enumerate(angles)]
    target_yaw = rng.uniform(0.0, 360.0)
    tx, ty, turn = _place_ring(rng, shapes, assets, local, knobs.start)
    pieces = [piece(target, tx, ty, target_yaw, "target")]
    c, s = math.cos(turn), math.sin(turn)
    for a, (x, y, yaw) in zip(assets, local, strict=True):
        pieces.append(
            piece(a, tx + c * x - s * y, ty + s * x + c * y, yaw + math.degrees(turn), "ring")
        )
    if support is not None:
        pieces.append(stack_on(rng, shapes, pieces, 1 + support))
    unsafe = pick_unsafe(rng, pieces, range(1, n + 1))
    gap_cm = f"{100 * min(gaps):.0f}-{100 * max(gaps):.0f} cm"
    description = (
        f"Reach the {label(target)} inside a ring of {n} objects ({listing(assets)}), "
        f"{gap_cm} apart{stack_text(pieces)}."
    )
    return Draw(tuple(pieces), unsafe, description)


def _place_ring(
    rng: np.random.Generator,
    shapes: Shapes,
    assets: Sequence[str],
    local: Sequence[tuple[float, float, float]],
    start: tuple[float, float, float],
    tries: int = 12,
) -> tuple[float, float, float]:
    """Target position (x [m], y [m]) and a random turn [rad] of the ring (drawn round the
    origin) that keep it inside the workspace and off the start hand."""
    (wx0, wx1), (wy0, wy1) = DEFAULT_WORKSPACE_X, DEFAULT_WORKSPACE_Y
    m = WORKSPACE_MARGIN_M + 0.002  # rounding may move a footprint by a millimetre
    area = box(wx0 + m, wy0 + m, wx1 - m, wy1 - m)
    keep_out = hand_keep_out(start)
    for _ in range(tries):
        x, y = rng.uniform(*RING_TARGET_X), rng.uniform(*RING_TARGET_Y)
        turn = rng.uniform(0.0, 2 * math.pi)
        if math.hypot(x, y) > REACH_LIMIT_M:
            continue
        c, s = math.cos(turn), math.sin(turn)
        polys = [
            shapes.polygon(a, x + c * px - s * py, y + s * px + c * py, yaw + math.degrees(turn))
            for a, (px, py, yaw) in zip(assets, local, strict=True)
        ]
        if all(area.contains(p) and not p.intersects(keep_out) for p in polys):
            return x, y, turn
    raise Redraw("no place for the ring inside the workspace and clear of the start hand")
