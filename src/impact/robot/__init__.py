"""The Franka Panda as geometry: its URDF, forward and planar inverse kinematics, and the
occupancy of hand and arm that the planners check objects against.

The lowest-level package of the robot: numpy, scipy, numba, trimesh and the files of pybullet_data,
never PyBullet itself (only `impact.sim` imports PyBullet). Frames: robot base at the
origin, x forward, y left, z up, table top z = 0; metres and radians.

- `urdf`: joints and convex collision hulls of pybullet_data's `franka_panda/panda.urdf`;
- `kinematics`: `link_transforms(q)`, `planar_ik(position, yaw)` (the executor's posture);
- `envelope`: the lower surface of a convex polytope over a horizontal square;
- `hand`: `GRIPPER`, the hand and closed fingers as boxes in the tool frame;
- `occupancy`: `arm_field(reach, tool_z)` (links 1-6 as a height field), `arm_meets`, and
  link 7 per yaw (`wrist_cells`, `wrist_meets`);
- `compiled`: the loops of `arm_meets` and `wrist_meets` over tool cells and columns,
  compiled with numba.
"""
