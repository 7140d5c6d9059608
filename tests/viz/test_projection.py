"""The planned path's projection into the video: known points land on known pixels."""

from __future__ import annotations

import numpy as np
import pytest

from impact.sim.cameras import intrinsics_of, world_from_camera
from impact.sim.config import default_cameras
from impact.sim.recording import VIDEO_SIZE, recording_camera
from impact.viz.projection import project
from impact.viz.video import plan_overlay


@pytest.mark.parametrize("size", [(640, 480), VIDEO_SIZE, (160, 120)])
def test_the_camera_target_projects_to_the_image_centre(size):
    cam = recording_camera(default_cameras(), size)
    uv, depth = project(np.array([cam.target]), intrinsics_of(cam), world_from_camera(cam))
    np.testing.assert_allclose(uv[0], (size[0] / 2, size[1] / 2), atol=1e-9)
    assert depth[0] == pytest.approx(np.linalg.norm(np.subtract(cam.target, cam.eye)))


def test_a_point_right_of_and_below_the_axis_lands_focal_length_times_offset_over_depth():
    """1 m along the optical axis, 0.1 m along the camera's right and 0.05 m along its down
    axis: fx * 0.1 right of the centre and fy * 0.05 below it (a pinhole, square pixels)."""
    cam = recording_camera(default_cameras(), (640, 480))
    K, T = intrinsics_of(cam), world_from_camera(cam)
    right, down, forward, eye = T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3]
    point = eye + 1.0 * forward + 0.1 * right + 0.05 * down
    uv, depth = project(point[None], K, T)
    fy = 240 / np.tan(np.radians(55.0) / 2)  # 55 degrees vertical field of view, 480 rows
    np.testing.assert_allclose(uv[0], (320 + 0.1 * fy, 240 + 0.05 * fy), atol=1e-9)
    assert depth[0] == pytest.approx(1.0)
    # The front camera faces the robot: the world's +y (the robot's left) is the image's right.
    left_of_robot, _ = project(np.array([[0.52, 0.1, 0.04]]), K, T)
    assert left_of_robot[0, 0] > 320


def test_points_behind_the_camera_are_not_drawn():
    cam = recording_camera(default_cameras(), VIDEO_SIZE)
    K, T = intrinsics_of(cam), world_from_camera(cam)
    behind = np.asarray(cam.eye) + (np.asarray(cam.eye) - np.asarray(cam.target))
    uv, depth = project(behind[None], K, T)
    assert depth[0] < 0 and np.isnan(uv).all()
    overlay = plan_overlay(np.array([[0.52, 0.0], [0.60, 0.0]]), [], K, T)
    assert overlay.path_uv.shape == (2, 2)
    # Nearer the camera (larger x, toward it) is lower in the image.
    assert overlay.path_uv[1, 1] > overlay.path_uv[0, 1]
