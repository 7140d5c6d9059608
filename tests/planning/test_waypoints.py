"""From primitives to tool waypoints: physical yaws the arm can follow."""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.planning.config import MotionConfig
from impact.planning.waypoints import arm_yaws

WINDOW = MotionConfig().yaw_window_rad


def test_every_turn_takes_the_short_way_modulo_a_half_turn():
    """Bins 90° -> 45° -> 0° -> 135°: each step turns 45° (the gripper is symmetric under
    π), never the 135° the other way round that the search did not check."""
    points = [(0.6, 0.2)] * 4
    yaws = arm_yaws(points, [math.pi / 2, math.pi / 4, 0.0, 3 * math.pi / 4], WINDOW)
    assert np.abs(np.diff(yaws)) == pytest.approx([math.pi / 4] * 3)


def test_the_sequence_is_shifted_to_stay_inside_joint_7s_window():
    """Turning from 0° down to -180° in 45° steps at bearing 0 would take yaw − bearing to
    −π, outside [-2.01, 3.58]; the same turns from 180° down to 0° stay inside."""
    points = [(0.5, 0.0)] * 5
    wanted = [0.0, -math.pi / 4, -math.pi / 2, -3 * math.pi / 4, -math.pi]
    yaws = arm_yaws(points, wanted, WINDOW)
    assert yaws == pytest.approx([y + math.pi for y in wanted])
    assert all(WINDOW[0] <= y <= WINDOW[1] for y in yaws)
