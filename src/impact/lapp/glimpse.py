"""What the front camera sees where the robot would be: the colours of the thumbnail at the
projections of fixed points on the hand and the arm at a tool configuration.

A global image code (`model.Projection`) says which scene this is, not where its objects
stand, and a few dozen training layouts are too few for a head to learn the second from the
first. The glimpse gives the head the image *at* the configuration: points on the hand's box
and fingers (in the tool frame, turned with the yaw) and on the arm above and behind the tool
(toward the base, as the executor's posture holds it), projected with the front camera's
calibration into the thumbnail. It is part of the image encoder (the documented departure
from LAPP's CLIP embedding, docs/architecture.md) and reads nothing but the picture and the
camera's calibration; what it sees in front of an object is not told apart from the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

THUMBNAIL_SCALE = 0.25  # thumbnail pixels per camera pixel (impact.lapp.data.thumbnail, 4x4)


# The fingers and the hand's box in the tool frame [m]: x across the hand, y along the finger
# opening, z up from the tool centre; (M_h, 3).
HAND_POINTS = np.array(
    [
        (x, y, z)
        for z in (0.0, 0.05, 0.10)
        for y in (-0.09, -0.03, 0.03, 0.09)
        for x in (-0.025, 0.025)
    ],
    dtype=np.float64,
)


# The arm over and behind the tool: (distance back toward the base [m], height above the
# tool [m]); the wrist stands over the tool, the forearm climbs toward the elbow.
ARM_POINTS = ((0.0, 0.20), (0.08, 0.26), (0.16, 0.32))


def front_projection(intrinsics: np.ndarray, world_from_camera: np.ndarray) -> np.ndarray:
    """(3, 4) thumbnail-pixel projection of world points [m] for a camera with 3x3
    `intrinsics` (camera pixels) and 4x4 `world_from_camera` (OpenCV axes)."""
    scale = np.diag([THUMBNAIL_SCALE, THUMBNAIL_SCALE, 1.0])
    camera_from_world = np.linalg.inv(np.asarray(world_from_camera, dtype=np.float64))
    return scale @ np.asarray(intrinsics, dtype=np.float64) @ camera_from_world[:3]


@dataclass(frozen=True)
class Glimpse:
    """Tool configurations (N, 4) and a thumbnail -> (N, 3 M) colours in [-0.5, 0.5] at M
    points (zeros where a point falls outside the picture)."""

    projection: np.ndarray  # (3, 4) float64: world [m] -> homogeneous thumbnail pixels

    @property
    def points(self) -> int:
        return len(HAND_POINTS) + len(ARM_POINTS)

    @property
    def size(self) -> int:
        return 3 * self.points

    def world_points(self, configs: np.ndarray) -> np.ndarray:
        """(N, 4) [x, y, z m, yaw rad] -> (N, M, 3) world points [m]."""
        c = np.asarray(configs, dtype=np.float64)
        hand = HAND_POINTS
        cos, sin = np.cos(c[:, 3])[:, None], np.sin(c[:, 3])[:, None]
        hx = c[:, None, 0] + cos * hand[None, :, 0] - sin * hand[None, :, 1]
        hy = c[:, None, 1] + sin * hand[None, :, 0] + cos * hand[None, :, 1]
        hz = c[:, None, 2] + hand[None, :, 2]
        bearing = np.arctan2(c[:, 1], c[:, 0])[:, None]
        back = np.array([d for d, _ in ARM_POINTS])[None, :]
        up = np.array([h for _, h in ARM_POINTS])[None, :]
        ax = c[:, None, 0] - back * np.cos(bearing)
        ay = c[:, None, 1] - back * np.sin(bearing)
        az = c[:, None, 2] + up
        xs = np.concatenate([hx, ax], axis=1)
        ys = np.concatenate([hy, ay], axis=1)
        zs = np.concatenate([hz, az], axis=1)
        return np.stack([xs, ys, zs], axis=-1)

    def pixels(self, configs: np.ndarray) -> np.ndarray:
        """(N, 4) -> (N, M, 3) homogeneous thumbnail pixels of `world_points`, computed
        without them: the projection is linear, so each point's image is the tool centre's
        plus cos/sin-weighted images of its offset (a tenth of the time, the same pixels)."""
        c = np.asarray(configs, dtype=np.float64)
        p3, p4 = self.projection[:, :3], self.projection[:, 3]
        hand = HAND_POINTS
        along_cos = hand[:, 0:1] * p3[:, 0] + hand[:, 1:2] * p3[:, 1]  # (M_h, 3)
        along_sin = hand[:, 0:1] * p3[:, 1] - hand[:, 1:2] * p3[:, 0]
        lift = hand[:, 2:3] * p3[:, 2]
        back = np.array([d for d, _ in ARM_POINTS])[:, None]
        up = np.array([h for _, h in ARM_POINTS])[:, None]
        centre = (c[:, :3] @ p3.T + p4)[:, None]  # (N, 1, 3)
        yaw, bearing = c[:, 3, None, None], np.arctan2(c[:, 1], c[:, 0])[:, None, None]
        hand_px = centre + np.cos(yaw) * along_cos + np.sin(yaw) * along_sin + lift
        arm_px = centre - np.cos(bearing) * (back * p3[:, 0]) - np.sin(bearing) * (back * p3[:, 1])
        return np.concatenate([hand_px, arm_px + up * p3[:, 2]], axis=1)

    def __call__(self, thumbnail: np.ndarray, configs: np.ndarray) -> np.ndarray:
        """thumbnail: (H, W, 3) uint8; configs (N, 4) -> (N, 3 M) float32."""
        h, w = thumbnail.shape[:2]
        homogeneous = self.pixels(configs)
        n, m = homogeneous.shape[:2]
        depth = homogeneous[..., 2]
        safe = np.where(depth > 1e-6, depth, 1.0)
        u = np.floor(homogeneous[..., 0] / safe).astype(np.int64)
        v = np.floor(homogeneous[..., 1] / safe).astype(np.int64)
        inside = (depth > 1e-6) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        colours = thumbnail[np.clip(v, 0, h - 1), np.clip(u, 0, w - 1)].astype(np.float32)
        colours = np.where(inside[..., None], colours / np.float32(255.0) - 0.5, 0.0)
        return colours.reshape(n, 3 * m).astype(np.float32)


def default_front_glimpse() -> Glimpse:
    """The glimpse of the simulator's default front camera (every LAPP data view's)."""
    from impact.sim.cameras import intrinsics_of, world_from_camera
    from impact.sim.config import SimConfig

    cam = SimConfig().cameras[0]
    return Glimpse(front_projection(intrinsics_of(cam).matrix, world_from_camera(cam)))
