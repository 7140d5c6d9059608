"""The arm's reach is part of the one robot model: no planner sends the tool where the
executor's planar posture cannot hold it (`MotionConfig.arm_reach`)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_one_robot_model import column_maps, workspace_maps

from impact.planning.config import AStarConfig, MotionConfig
from impact.planning.layers import build_layers, reachable_cells
from impact.planning.sampling import blocked_poses, unreachable_voxels
from impact.planning.types import PlanProblem, ToolPose
from impact.planning.waypoints import approach_point
from impact.robot.kinematics import (
    planar_ik,
    planar_reach_between_m,
    planar_reach_m,
    planar_reachable,
)


@pytest.mark.parametrize("z", [0.0, 0.02, 0.04, 0.07, 0.10, 0.1165, 0.20, 0.30, 0.35, 0.45])
def test_the_reach_band_is_where_planar_ik_holds_the_tool(z: float):
    """A 1 mm scan of reaches at bearing 0 and 0.7 rad: planar IK holds the tool exactly
    inside the band (to its 0.1 mm tolerance), so the band is one interval."""
    near, far = planar_reach_m(z)
    assert 0.0 <= near < 0.30 and 0.70 < far < 0.85
    for bearing in (0.0, 0.7):
        for r in np.arange(0.05, 0.90, 0.001):
            if min(abs(r - near), abs(r - far)) < 2e-4:
                continue
            x, y = r * math.cos(bearing), r * math.sin(bearing)
            holds = planar_ik((x, y, z), bearing + math.pi / 4) is not None
            assert holds == (near <= r <= far), (z, bearing, r)
            assert bool(planar_reachable(np.array([x, y]), z)) == holds


def test_nothing_reaches_above_the_arm():
    assert planar_reach_m(0.95) == (math.inf, -math.inf)


def test_the_astar_refuses_cells_the_arm_cannot_reach_and_only_those():
    maps = workspace_maps()
    problem = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0))
    config = AStarConfig()
    others = tuple(n for n in maps.names if n != maps.target)
    with_reach = build_layers(maps, maps.M_prime, (), others, problem.gripper, config, 0.10)
    without = build_layers(
        maps, maps.M_prime, (), others, problem.gripper, config, 0.10, arm_reach=False
    )
    reach = reachable_cells(maps, 0.10)
    x0 = maps.grid.origin[0] + 0.5 * maps.grid.cell_m
    near = planar_reach_m(0.10)[0]
    # the row x = 0.205 m at y = 0 is 0.205 m from the base axis, inside the fold
    assert x0 < near and not reach[0, 40]
    assert reach.sum() > 0.8 * reach.size  # the band covers most of the workspace
    for a, b in zip(with_reach.invalid, without.invalid, strict=True):
        assert np.array_equal(a, b | ~reach)


def test_the_sampling_planners_refuse_the_same_poses():
    """Tool voxels are refused where the A* refuses cells at the voxel's bottom or top
    height, and the A* layer at 0.10 m is the sampler's voxel that starts there."""
    maps = workspace_maps()
    problem = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0))
    out = unreachable_voxels(problem)
    g = maps.grid
    kz = round((0.10 - g.origin[2]) / g.cell_m)
    expected = ~(reachable_cells(maps, 0.10) & reachable_cells(maps, 0.11))
    assert np.array_equal(out[:, :, kz], expected)
    assert (blocked_poses(problem, (), 0.0)[out]).all()
    off = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0), motion=MotionConfig(arm_reach=False))
    assert not unreachable_voxels(off).any()


def test_a_descent_is_held_only_where_every_height_on_it_is():
    """The near edge is not monotone in height (largest near 0.1165 m): 0.25 m from the
    axis the tool is held at 0.04 m and at 0.30 m but not between (0.047-0.195 m)."""
    assert planar_reachable(np.array([0.25, 0.0]), 0.04)
    assert planar_reachable(np.array([0.25, 0.0]), 0.30)
    assert not planar_reachable(np.array([0.25, 0.0]), 0.12)
    near, far = planar_reach_between_m(0.04, 0.30)
    assert near == pytest.approx(planar_reach_m(0.115)[0], abs=2e-3) and near > 0.25
    assert far == planar_reach_m(0.30)[1]  # the far edge shrinks with height up there


def _far_target_maps():
    """A target 0.80-0.84 m out along y = 0, past the arm's far edge at touch height."""
    return column_maps({"target": ((60, 64, 38, 42), 6, -1)})


def test_the_last_approach_stops_where_the_arm_still_holds_the_tool():
    """The last move of at most 3 cm toward the target's nearest cell (0.805 m out) ends
    inside the far edge at touch height, on the same line; without the reach check it
    ends at the cell centre."""
    maps = _far_target_maps()
    z = 0.04
    far = planar_reach_m(z)[1]
    assert far < 0.805
    held = approach_point(PlanProblem(maps, ToolPose(0.3, 0.0, 0.0)), 0.79, 0.0015, z)
    assert bool(planar_reachable(np.array(held), z))
    assert far - 2e-4 < math.hypot(*held) <= far
    # on the line from the tool toward the nearest cell centre (0.805, 0.005), not beyond it
    (ax, ay), (bx, by) = (held[0] - 0.79, held[1] - 0.0015), (0.805 - 0.79, 0.005 - 0.0015)
    assert abs(ax * by - ay * bx) < 1e-12 and 0 < ax < bx
    unchecked = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0), motion=MotionConfig(arm_reach=False))
    assert approach_point(unchecked, 0.79, 0.0015, z) == pytest.approx((0.805, 0.005))
