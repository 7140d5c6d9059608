"""The gripper's footprint on the cost map, rasterised once per yaw bin.

Measured on PyBullet's Panda (pybullet_data franka_panda) pointing down, tool yaw 0: the hand
and closed fingers cover x in [-0.030, 0.030] m and y in [-0.100, 0.105] m around the tool
centre (the hand's long side is the tool's y axis); the fingers alone x in [-0.014, 0.014],
y in [-0.030, 0.030]. The reference implementation uses 16 x 4 cells at 1 cm for its gripper.

Above the hand, the wrist and forearm trail from the tool toward the robot base. The
executor holds the arm in the vertical plane through the base axis and the tool (joint 7
takes the yaw, see `impact.sim.panda`), so they do not turn with the tool's yaw. Ray casts
up at that posture (tool at travel height 0.04 m, reaches 0.35-0.84 m, bearings 0-40°, any
yaw) find, in the tool's radial frame (d along the line from the base through the tool, l
across it, counter-clockwise positive):

- the wrist (link 7 and the top of the hand): d in [-0.12, 0.06] m, |l| <= 0.05 m, from
  0.10 m above the tool centre;
- joint 6's housing on the forearm, to one side only: d in [-0.13, -0.03] m, l in
  [0.05, 0.13] m, its underside 0.20-0.22 m above the table; modelled from 0.18 m above
  the tool because perceived tops run one voxel (1 cm) above the true ones;
- the forearm, rising toward the elbow: steeply near the base, flatter at long reach.

Each part meets only what of an object reaches above its underside
(`CostMaps.footprint_above`); `arm_kernel` rasterises it per heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HAND_HALF_X_M = 0.030
HAND_HALF_Y_M = 0.1025
FINGERS_HALF_X_M = 0.015
FINGERS_HALF_Y_M = 0.030
HAND_ABOVE_TOOL_M = 0.035  # the hand's lowest point above the tool centre (fingers go lower)


@dataclass(frozen=True)
class ArmPart:
    """A box of the arm above the hand, in the tool's radial frame (metres), for tools whose
    distance from the robot base is within `reach_m`."""

    name: str
    d_m: tuple[float, float]  # along the line from the robot base through the tool
    l_m: tuple[float, float]  # across it, counter-clockwise positive
    above_tool_m: float  # its lowest point above the tool centre
    reach_m: tuple[float, float] = (0.0, math.inf)


def _forearm(reach: tuple[float, float], steps) -> tuple[ArmPart, ...]:
    """The forearm rising toward the elbow as boxes (d0, d1, lowest point above the tool)."""
    return tuple(
        ArmPart(f"forearm {reach[0]:.2f}-{reach[1]:.2f} m", (d0, d1), (-0.05, 0.11), z, reach)
        for d0, d1, z in steps
    )


# Ray casts up at the simulated arm (see the module docstring), lowest surfaces per reach
# class; forearm boxes whose underside is above every bundled object (0.32 m) are left out.
ARM_PARTS = (
    ArmPart("wrist", (-0.12, 0.06), (-0.05, 0.05), 0.10),
    ArmPart("joint 6 housing", (-0.13, -0.03), (0.05, 0.13), 0.18),
    *_forearm((0.0, 0.60), ((-0.16, -0.13, 0.19), (-0.19, -0.16, 0.23))),
    *_forearm((0.60, 0.75), ((-0.17, -0.13, 0.19), (-0.21, -0.17, 0.23), (-0.25, -0.21, 0.26))),
    *_forearm(
        (0.75, math.inf),
        ((-0.19, -0.13, 0.17), (-0.25, -0.19, 0.19), (-0.31, -0.25, 0.21), (-0.37, -0.31, 0.23)),
    ),
)


@dataclass(frozen=True)
class GripperFootprint:
    """Rectangles (half extents, metres) of the hand and of the fingers in the tool frame."""

    hand_half: tuple[float, float] = (HAND_HALF_X_M, HAND_HALF_Y_M)
    fingers_half: tuple[float, float] = (FINGERS_HALF_X_M, FINGERS_HALF_Y_M)
    arm_parts: tuple[ArmPart, ...] = ARM_PARTS
    hand_above_tool_m: float = HAND_ABOVE_TOOL_M

    def arm_kernel(self, part: ArmPart, cell_m: float, bearing: float = 0.0) -> np.ndarray:
        """Odd-sized bool kernel of one arm part for a tool at `bearing` [rad] from the robot
        base (atan2(y, x)), centred on the tool: the cells whose centres the box covers."""
        reach = max(math.hypot(d, lat) for d in part.d_m for lat in part.l_m)
        r = math.ceil(reach / cell_m)
        offs = np.arange(-r, r + 1) * cell_m
        dx, dy = np.meshgrid(offs, offs, indexing="ij")
        c, s = math.cos(bearing), math.sin(bearing)
        radial, lateral = c * dx + s * dy, -s * dx + c * dy
        (d0, d1), (l0, l1) = part.d_m, part.l_m
        return (
            (radial >= d0 - 1e-9)
            & (radial <= d1 + 1e-9)
            & (lateral >= l0 - 1e-9)
            & (lateral <= l1 + 1e-9)
        )

    def kernel(self, yaw: float, cell_m: float, fingers: bool = False) -> np.ndarray:
        """Odd-sized bool kernel of cells whose centres the rectangle covers at this yaw."""
        hx, hy = self.fingers_half if fingers else self.hand_half
        reach = math.hypot(hx, hy)
        r = math.ceil(reach / cell_m)
        offs = np.arange(-r, r + 1) * cell_m
        dx, dy = np.meshgrid(offs, offs, indexing="ij")
        c, s = math.cos(yaw), math.sin(yaw)
        lx = c * dx + s * dy  # into the tool frame
        ly = -s * dx + c * dy
        k = (np.abs(lx) <= hx + 1e-9) & (np.abs(ly) <= hy + 1e-9)
        k[r, r] = True
        return k


def yaw_of_bin(b: int, bins: int) -> float:
    """Yaw [rad] of bin b; bins cover [0, π) because the gripper is symmetric under π."""
    return (b % bins) * math.pi / bins


def bin_of_yaw(yaw: float, bins: int) -> int:
    return round((yaw % math.pi) / (math.pi / bins)) % bins
