"""The hand and the closed fingers as boxes in the tool frame, from the URDF's hulls.

Tool frame: `panda_grasptarget`, between the fingertips 0.105 m below the hand, z pointing
away from the hand (down, the way the executor holds it); the tool's yaw is the heading of
its x axis and the fingers close along its y axis. The boxes are symmetric about the tool
axis (half extents the larger of the two sides), grown by PyBullet's collision margin as
the simulator meets them, and they turn with the yaw, unlike the arm above them
(`impact.robot.occupancy`).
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
    )


GRIPPER = gripper_boxes()
