"""World points into a camera image: the pinhole model of `scene.observation` (OpenCV
axes: x right, y down, z forward; pixel (u, v) spans [u, u + 1) x [v, v + 1))."""

from __future__ import annotations

import numpy as np

from impact.scene.observation import CameraIntrinsics


def project(
    points: np.ndarray, intrinsics: CameraIntrinsics, world_from_camera: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(uv (N, 2) continuous image coordinates [px], depth (N,) [m] along the optical axis)
    of world points (N, 3) [m]. A point with depth <= 0 is behind the camera; its uv is NaN.

    The camera's target lies on the optical axis, so it projects to (cx, cy) = (W/2, H/2)
    for the simulated cameras: the image centre.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    camera_from_world = np.linalg.inv(np.asarray(world_from_camera, dtype=float))
    cam = pts @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
    depth = cam[:, 2]
    uv = np.full((len(pts), 2), np.nan)
    ahead = depth > 1e-9
    uv[ahead, 0] = intrinsics.fx * cam[ahead, 0] / depth[ahead] + intrinsics.cx
    uv[ahead, 1] = intrinsics.fy * cam[ahead, 1] / depth[ahead] + intrinsics.cy
    return uv, depth
