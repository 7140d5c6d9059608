"""One robot model: the A* and the sampling planners call the same tool poses free."""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.costmap.build import build_cost_maps
from impact.perception.fusion import EMPTY, TABLE, LabelledVoxels
from impact.perception.grid import VoxelGrid
from impact.planning.astar import objects_under
from impact.planning.config import AStarConfig
from impact.planning.gripper import yaw_of_bin
from impact.planning.layers import build_layers
from impact.planning.sampling import blocked_poses
from impact.planning.types import PlanProblem, ToolPose

CELL = 0.01
SHAPE = (65, 80, 40)  # the default workspace: x 0.20-0.85, y -0.40-0.40, z 0-0.40 m


def column_maps(columns: dict[str, tuple[tuple[int, int, int, int], int, int]]) -> object:
    """Cost maps of objects standing as columns on the default workspace grid (robot base
    at the origin): {name: ((i0, i1, j0, j1) cells, top in cells, cost)}; "target" costs -1."""
    grid = VoxelGrid((0.20, -0.40, 0.0), CELL, SHAPE)
    names = (*columns, TABLE)
    labels = np.full(SHAPE, EMPTY, dtype=np.int16)
    labels[:, :, 0] = names.index(TABLE)
    for name, ((i0, i1, j0, j1), top, _) in columns.items():
        labels[i0:i1, j0:j1, 1:top] = names.index(name)
    voxels = LabelledVoxels(grid, labels, names, {n: 100 for n in names})
    costs = {name: cost for name, (_, _, cost) in columns.items()}
    return build_cost_maps(voxels, costs, "target", np.random.default_rng(0))


def workspace_maps() -> object:
    """A target, a 0.38 m post (taller than any bundled object), a 0.14 m box and a 0.06 m
    box."""
    return column_maps(
        {
            "target": ((45, 49, 38, 42), 10, -1),
            "post": ((28, 31, 46, 49), 38, 9),
            "box": ((36, 42, 22, 30), 14, 8),
            "low": ((20, 30, 56, 64), 6, 7),
        }
    )


@pytest.mark.parametrize("travel_cells", [4, 10])
@pytest.mark.parametrize("yaw_bin", [0, 3, 7])
def test_astar_and_rrt_agree_on_every_pose_at_travel_height(travel_cells, yaw_bin):
    """Collision-free: every object is an obstacle. At the A*'s travel height and yaw, the
    A*'s invalid placements (hand, fingers, arm) equal the RRT's blocked tool positions in
    that voxel, wherever the hand stays on the map (the A* also refuses the map's edge)."""
    maps = workspace_maps()
    config = AStarConfig()
    problem = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0))
    others = tuple(n for n in maps.names if n != maps.target)
    travel = travel_cells * CELL
    # As the A* plans: what stays below the fingertips is passed over, not an obstacle.
    fixed = tuple(n for n in others if n not in objects_under(maps, travel))
    layers = build_layers(maps, maps.M_prime, (), fixed, problem.gripper, config, travel)
    yaw = yaw_of_bin(yaw_bin, config.yaw_bins)
    rrt = blocked_poses(problem, others, yaw)[:, :, travel_cells]
    astar = layers.invalid[yaw_bin]
    r = problem.gripper.kernel(yaw, CELL).shape[0] // 2
    inside = np.zeros(astar.shape, dtype=bool)
    inside[r:-r, r:-r] = True
    assert astar[inside].any() and (~astar[inside]).any()
    assert (astar[inside] == rrt[inside]).all(), np.argwhere(inside & (astar != rrt))[:5]


def test_the_arm_alone_blocks_beside_the_tall_post():
    """Some poses beside the 0.38 m post are free for the hand but not for the arm: the
    robot model, not the gripper box, decides them, and both planners see it."""
    maps = workspace_maps()
    problem = PlanProblem(maps, ToolPose(0.3, 0.0, 0.0))
    others = tuple(n for n in maps.names if n != maps.target)
    config = AStarConfig()
    hand_only = build_layers(maps, maps.M_prime, (), ("box", "low"), problem.gripper, config)
    full = build_layers(maps, maps.M_prime, (), others, problem.gripper, config)
    post = maps.footprints["post"]
    from scipy import ndimage

    far_from_post = ~ndimage.binary_dilation(post, iterations=12)
    arm_only = full.invalid[0] & ~hand_only.invalid[0] & far_from_post
    assert arm_only.any()
    rrt = blocked_poses(problem, others, 0.0)[:, :, 4]
    assert rrt[arm_only].all()


def test_the_hand_footprint_is_its_outline_not_its_box():
    """At yaw 0 the footprint covers the cell 3 cm beside the tool at the hand's middle and
    not the cell 3 cm beside it 10 cm out, where only the box's corner is. At every yaw it
    covers every cell whose centre the URDF's hand hulls cover seen from above (either way
    round), and it holds the fingers' footprint."""
    from scipy.spatial import Delaunay

    from impact.planning.gripper import GripperFootprint
    from impact.robot.hand import HAND_LINK, _in_tool_frame

    outline, box = GripperFootprint(), GripperFootprint(hand_outline=None)
    k = outline.kernel(0.0, CELL)
    r = k.shape[0] // 2
    assert k[r + 3, r] and k[r - 3, r]  # x = ±0.03 m, y = 0
    assert not k[r + 3, r + 10] and not k[r - 3, r - 10]  # x = ±0.03 m, y = ±0.10 m
    assert box.kernel(0.0, CELL)[r + 3, r + 10]
    hand = _in_tool_frame((HAND_LINK,))[:, :2]
    hulls = (Delaunay(hand), Delaunay(-hand))
    offs = (np.arange(2 * r + 1) - r) * CELL
    dx, dy = np.meshgrid(offs, offs, indexing="ij")
    for b in range(12):
        yaw = b * math.pi / 12
        c, s = math.cos(yaw), math.sin(yaw)
        local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1).reshape(-1, 2)
        real = np.logical_or.reduce([h.find_simplex(local) >= 0 for h in hulls])
        ko = outline.kernel(yaw, CELL)
        assert ko.ravel()[real].all()
        assert ko.sum() < box.kernel(yaw, CELL).sum()
        kf = outline.kernel(yaw, CELL, fingers=True)
        pad = (ko.shape[0] - kf.shape[0]) // 2
        assert not (np.pad(kf, pad) & ~ko).any()
