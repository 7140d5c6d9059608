"""The gripper's footprint on the cost map, rasterised once per yaw bin.

The hand is its outline seen from above and the closed fingers their box, both from the
URDF's hulls with PyBullet's collision margin (`impact.robot.hand.GRIPPER`): at tool yaw 0
the hand reaches x within ±0.033 m at its middle, ±0.019 m at 0.10 m out, and y within
±0.105 m of the tool centre (the hand's long side is the tool's y axis); the fingers cover
±0.012 by ±0.027 m. The reference implementation uses 16 x 4 cells at 1 cm for its gripper.
The arm above the hand does not turn with the yaw and is not a footprint: it is
`impact.robot.occupancy`'s height field, which `planning.layers` checks per cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from impact.robot.hand import GRIPPER

# The hand and closed fingers from the Panda's URDF (`impact.robot.hand`), as PyBullet meets
# them: the A* and the sampling planners check the same gripper.
HAND_HALF_X_M, HAND_HALF_Y_M = GRIPPER.hand_half_m
FINGERS_HALF_X_M, FINGERS_HALF_Y_M = GRIPPER.fingers_half_m
HAND_ABOVE_TOOL_M = GRIPPER.hand_above_tool_m  # the hand's lowest point above the tool centre
HAND_TOP_ABOVE_TOOL_M = GRIPPER.hand_top_above_tool_m  # its top, where link 7 sits on it
FINGERTIP_BELOW_TOOL_M = GRIPPER.fingertips_below_tool_m


@dataclass(frozen=True)
class GripperFootprint:
    """Rectangles (half extents, metres) of the hand and of the fingers in the tool frame."""

    hand_half: tuple[float, float] = (HAND_HALF_X_M, HAND_HALF_Y_M)
    fingers_half: tuple[float, float] = (FINGERS_HALF_X_M, FINGERS_HALF_Y_M)
    hand_above_tool_m: float = HAND_ABOVE_TOOL_M
    # The hand's outline (counter-clockwise, tool frame) [m]; None: the box of hand_half.
    hand_outline: tuple[tuple[float, float], ...] | None = GRIPPER.hand_outline_m

    def kernel(self, yaw: float, cell_m: float, fingers: bool = False) -> np.ndarray:
        """Odd-sized bool kernel (read-only) of cells whose centres the hand's outline (or
        the fingers' rectangle) covers at this yaw. Computed once per footprint, yaw and
        cell: every layer build of every plan asks for the same 24."""
        return _kernel(self, float(yaw), float(cell_m), bool(fingers))


@lru_cache(maxsize=512)
def _kernel(fp: GripperFootprint, yaw: float, cell_m: float, fingers: bool) -> np.ndarray:
    hx, hy = fp.fingers_half if fingers else fp.hand_half
    r = math.ceil(math.hypot(hx, hy) / cell_m)
    offs = np.arange(-r, r + 1) * cell_m
    dx, dy = np.meshgrid(offs, offs, indexing="ij")
    c, s = math.cos(yaw), math.sin(yaw)
    lx = c * dx + s * dy  # into the tool frame
    ly = -s * dx + c * dy
    k = (np.abs(lx) <= hx + 1e-9) & (np.abs(ly) <= hy + 1e-9)
    if not fingers and fp.hand_outline is not None:
        k &= _inside(np.array(fp.hand_outline), lx, ly)
    k[r, r] = True
    k.setflags(write=False)
    return k


def _inside(poly: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Points (x, y) inside or on the convex counter-clockwise polygon `poly` (V, 2)."""
    out = np.ones(x.shape, dtype=bool)
    for (ax, ay), (bx, by) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        out &= (bx - ax) * (y - ay) - (by - ay) * (x - ax) >= -1e-12
    return out


def yaw_of_bin(b: int, bins: int) -> float:
    """Yaw [rad] of bin b; bins cover [0, π) because the gripper is symmetric under π."""
    return (b % bins) * math.pi / bins


def bin_of_yaw(yaw: float, bins: int) -> int:
    return round((yaw % math.pi) / (math.pi / bins)) % bins
