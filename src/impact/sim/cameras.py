"""Rendering RGB, metric depth and object masks from PyBullet cameras."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from impact.scene.observation import BACKGROUND, CameraFrame, CameraIntrinsics
from impact.sim._pybullet import pb
from impact.sim.config import CameraConfig


def intrinsics_of(cam: CameraConfig) -> CameraIntrinsics:
    """Pinhole intrinsics of a PyBullet camera (its fov is vertical, pixels square)."""
    fy = (cam.height / 2.0) / math.tan(math.radians(cam.fov_deg) / 2.0)
    return CameraIntrinsics(cam.width, cam.height, fy, fy, cam.width / 2.0, cam.height / 2.0)


def world_from_camera(cam: CameraConfig) -> np.ndarray:
    """4x4 pose of the camera in the world, OpenCV axes (x right, y down, z forward)."""
    eye = np.asarray(cam.eye, dtype=float)
    forward = np.asarray(cam.target, dtype=float) - eye
    forward /= np.linalg.norm(forward)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9:  # looking straight down
        right = np.array([0.0, -1.0, 0.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = right, down, forward, eye
    return T


def _gl_view_matrix(T: np.ndarray) -> list[float]:
    """Column-major OpenGL view matrix (camera looks down -z, y up) from an OpenCV pose."""
    cam_from_world = np.linalg.inv(T)
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV -> OpenGL camera axes
    return (flip @ cam_from_world).T.reshape(-1).tolist()


def _camera_image(client: int, cam: CameraConfig, T: np.ndarray, flags: int | None = None):
    """PyBullet's TinyRenderer image of `cam` at pose `T`: RGBA (H, W, 4) uint8, the depth
    buffer (H, W) and the raw segmentation (`flags` passed only when given)."""
    proj = pb.computeProjectionMatrixFOV(cam.fov_deg, cam.width / cam.height, cam.near_m, cam.far_m)
    extra = {} if flags is None else {"flags": flags}
    _, _, rgba, zbuf, seg = pb.getCameraImage(
        cam.width,
        cam.height,
        viewMatrix=_gl_view_matrix(T),
        projectionMatrix=proj,
        renderer=pb.ER_TINY_RENDERER,
        physicsClientId=client,
        **extra,
    )
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)
    return rgba, zbuf, seg


def render(
    client: int,
    cam: CameraConfig,
    labels_by_body: Mapping[int, str],
    label_order: tuple[str, ...],
) -> CameraFrame:
    """Render one camera: RGB, z-depth in metres, and labels from PyBullet's body ids."""
    K = intrinsics_of(cam)
    T = world_from_camera(cam)
    rgba, zbuf, seg = _camera_image(client, cam, T)
    zbuf = np.asarray(zbuf, dtype=np.float64).reshape(cam.height, cam.width)
    seg = np.asarray(seg, dtype=np.int64).reshape(cam.height, cam.width)
    near, far = cam.near_m, cam.far_m
    depth = far * near / (far - (far - near) * zbuf)
    depth = np.where(zbuf >= 1.0 - 1e-7, np.nan, depth).astype(np.float32)
    labels = np.full(seg.shape, BACKGROUND, dtype=np.int32)
    index = {name: i for i, name in enumerate(label_order)}
    body_ids = seg & ((1 << 24) - 1)
    for body, name in labels_by_body.items():
        labels[(body_ids == body) & (seg >= 0)] = index[name]
    return CameraFrame(
        name=cam.name,
        rgb=np.ascontiguousarray(rgba[..., :3]),
        depth=depth,
        segmentation=labels,
        labels=label_order,
        intrinsics=K,
        world_from_camera=T,
    )


def render_colour(
    client: int,
    cam: CameraConfig,
    label_of_body: np.ndarray,
    segmentation: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Render RGB only, and the labels when `segmentation` (skipping them saves ~15 %).

    label_of_body: (B,) int32 label index of each PyBullet body id (BACKGROUND for none).
    Returns rgb (H, W, 3) uint8 and labels (H, W) int32 or None. Nothing in the physics
    changes: PyBullet only reads the bodies' poses to draw them.
    """
    flags = 0 if segmentation else pb.ER_NO_SEGMENTATION_MASK
    rgba, _, seg = _camera_image(client, cam, world_from_camera(cam), flags)
    rgb = rgba[..., :3].copy()
    if not segmentation:
        return rgb, None
    seg = np.asarray(seg, dtype=np.int64).reshape(cam.height, cam.width)
    body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
    inside = (body >= 0) & (body < len(label_of_body))
    labels = np.full(seg.shape, BACKGROUND, dtype=np.int32)
    labels[inside] = label_of_body[body[inside]]
    return rgb, labels
