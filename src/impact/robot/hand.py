"""The hand and the closed fingers as boxes in the tool frame, from the URDF's hulls.

Tool frame: `panda_grasptarget`, between the fingertips 0.105 m below the hand, z pointing
away from the hand (down, the way the executor holds it); the tool's yaw is the heading of
its x axis and the fingers close along its y axis. The boxes are symmetric about the tool
axis (half extents the larger of the two sides), grown by PyBullet's collision margin as
the simulator meets them, and they turn with the yaw, unlike the arm above them
(`impact.robot.occupancy`).

Seen from above the hand is not a box: grown by the margin it is 6.5 cm wide at its middle
and narrows to 3.8 cm at 10 cm out. Its footprint on the map is therefore its outline
(`GripperBoxes.hand_outline_m`): the convex hull of the hand's hulls projected on the tool's
xy plane together with the same turned a half turn (the planners' yaws are meaningful modulo
π and the executor picks which), grown by the collision margin. The box's corners stand
1.4 cm beyond it, where a planner would call the target touched and the real hand
passes by.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from impact.robot.kinematics import TOOL_LINK, link_transforms
from impact.robot.urdf import COLLISION_MARGIN_M, panda_urdf

HAND_LINK = "panda_hand"
FINGER_LINKS = ("panda_leftfinger", "panda_rightfinger")


@dataclass(frozen=True)
class GripperBoxes:
    """Half extents (tool x, tool y) [m] of the hand and of the closed fingers, and their
    heights relative to the tool centre [m] along the tool axis (up positive above)."""

    hand_half_m: tuple[float, float]
    hand_above_tool_m: float  # the hand's lowest point above the tool centre
    hand_top_above_tool_m: float  # its highest (where link 7 sits on it)
    fingers_half_m: tuple[float, float]
    fingertips_below_tool_m: float  # the fingertips' lowest point below the tool centre
    # The hand seen from above: counter-clockwise (x, y) [m] vertices of a convex polygon,
    # symmetric under a half turn, inside the box of hand_half_m.
    hand_outline_m: tuple[tuple[float, float], ...]


def _in_tool_frame(links: tuple[str, ...]) -> np.ndarray:
    """Hull vertices (V, 3) [m] of the links in the tool frame, fingers closed."""
    frames = link_transforms(np.zeros(7), fingers_m=0.0)
    to_tool = np.linalg.inv(frames[TOOL_LINK])
    urdf = panda_urdf()
    parts = []
    for link in links:
        t = to_tool @ frames[link]
        parts += [h.vertices @ t[:3, :3].T + t[:3, 3] for h in urdf.link_hulls(link)]
    return np.concatenate(parts)


@lru_cache(maxsize=1)
def gripper_boxes() -> GripperBoxes:
    """The boxes measured on the URDF's collision hulls (computed once)."""
    hand = _in_tool_frame((HAND_LINK,))
    fingers = _in_tool_frame(FINGER_LINKS)
    m = COLLISION_MARGIN_M
    return GripperBoxes(
        hand_half_m=tuple(float(v) + m for v in np.abs(hand[:, :2]).max(axis=0)),
        # The tool's z points down: "above the tool" is -z.
        hand_above_tool_m=float(-hand[:, 2].max()) - m,
        hand_top_above_tool_m=float(-hand[:, 2].min()) + m,
        fingers_half_m=tuple(float(v) + m for v in np.abs(fingers[:, :2]).max(axis=0)),
        fingertips_below_tool_m=float(fingers[:, 2].max()) + m,
        hand_outline_m=_outline(hand[:, :2], m),
    )


def _outline(xy: np.ndarray, margin_m: float, sides: int = 32) -> tuple[tuple[float, float], ...]:
    """The convex hull of points `xy` (N, 2) and of the same turned a half turn, grown by
    `margin_m` (Minkowski sum with a `sides`-gon circumscribing the margin's disc)."""
    from scipy.spatial import ConvexHull

    a = np.arange(sides) * 2 * np.pi / sides
    disc = margin_m / np.cos(np.pi / sides) * np.stack([np.cos(a), np.sin(a)], axis=1)
    both = np.concatenate([xy, -xy])
    grown = (both[:, None, :] + disc[None, :, :]).reshape(-1, 2)
    hull = ConvexHull(grown)  # scipy lists 2D hull vertices counter-clockwise
    return tuple((float(x), float(y)) for x, y in grown[hull.vertices])


GRIPPER = gripper_boxes()
