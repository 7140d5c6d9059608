"""Asset footprints posed on the table and searches that set them apart; metres, degrees."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from impact.scene.assets import build_asset, get_asset
from impact.scene.generate.pieces import Piece
from impact.scene.placement import footprint_in_world


class Shapes:
    """Real footprints (scale 1) of assets, posed at (x [m], y [m], yaw [deg])."""

    def __init__(self, cache_dir: Path | None) -> None:
        self._cache_dir = cache_dir
        self._local: dict[str, np.ndarray] = {}
        self._height: dict[str, float] = {}

    def _model(self, asset: str) -> None:
        model = build_asset(asset, 1.0, self._cache_dir)
        self._local[asset] = np.asarray(model.footprint_xy)
        self._height[asset] = model.height_m

    def polygon(self, asset: str, x: float, y: float, yaw: float) -> Polygon:
        if asset not in self._local:
            self._model(asset)
        return Polygon(footprint_in_world(self._local[asset], x, y, math.radians(yaw)))

    def of(self, p: Piece) -> Polygon:
        return self.polygon(p.asset, p.x, p.y, p.yaw)

    def height(self, asset: str) -> float:
        if asset not in self._height:
            self._model(asset)
        return self._height[asset]


def unit(dx: float, dy: float) -> np.ndarray:
    n = math.hypot(dx, dy)
    return np.array([dx / n, dy / n]) if n > 1e-9 else np.array([1.0, 0.0])


def bisect(gap: Callable[[float], float], want: float, lo: float, hi: float) -> float | None:
    """Smallest t in [lo, hi] (to ~1e-5 of the span) with gap(t) >= want; None if gap(hi) < want.

    gap must be non-decreasing in t (true for convex footprints drawn apart along a line).
    """
    if gap(hi) < want:
        return None
    for _ in range(18):
        mid = 0.5 * (lo + hi)
        if gap(mid) >= want:
            hi = mid
        else:
            lo = mid
    return hi


def beside(
    shapes: Shapes,
    anchor: Polygon,
    asset: str,
    yaw: float,
    origin: np.ndarray,
    direction: np.ndarray,
    clearance: float,
) -> tuple[float, float] | None:
    """Where `asset` stands `clearance` [m] from `anchor`, moved from `origin` along `direction`."""

    def gap(t: float) -> float:
        x, y = origin + t * direction
        return anchor.distance(shapes.polygon(asset, x, y, yaw))

    t = bisect(gap, clearance, 0.0, 0.8)
    if t is None:
        return None
    x, y = origin + t * direction
    return float(x), float(y)


def long_side_yaw(asset: str, along: float) -> float:
    """Yaw [deg] that puts the asset's longer footprint side along the direction `along` [deg]."""
    sx, sy, _ = get_asset(asset).size_m
    return along if sx >= sy else along - 90.0


def is_round(asset: str) -> bool:
    sx, sy, _ = get_asset(asset).size_m
    return abs(sx - sy) < 1e-6
