"""Following 3D tool waypoints with IK and position control, logging contacts and poses.

A commanded point (the "carrot") moves along the waypoint polyline under the speed limits
and waits whenever the real tool falls more than `tracking_tolerance_m` behind, so a blocked
arm stops advancing its own command. No advance for `stuck_after_s` means stuck.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from impact.planning.trajectory import segment_durations
from impact.planning.trajectory import wrap_angle as _wrap
from impact.sim._pybullet import pb
from impact.sim.rollout import ExecutionEnd, Rollout

if TYPE_CHECKING:
    from impact.sim.recording import CameraRecorder
    from impact.sim.world import Waypoint, World


STOP_CHECK_EVERY = 4  # steps between closest-point checks against the stop object (60 Hz)


def run_waypoints(
    world: World,
    waypoints: list[Waypoint],
    stop_at: str | None = None,
    stop_distance_m: float = 0.01,
    recorder: CameraRecorder | None = None,
) -> Rollout:
    """Execute and record; see the module docstring for the stopping rules. A `recorder`
    renders the camera as the execution goes (`sim/recording.py`); it changes nothing."""
    cfg = world.config
    dt = cfg.time_step_s
    client = world.client
    robot = world.robot
    tool_pos, tool_yaw = robot.tool_pose()
    points = np.vstack([tool_pos, *[w.position for w in waypoints]])
    yaws = np.array([tool_yaw, *[w.yaw for w in waypoints]])
    # Waypoint yaws are physical: the tool turns by their differences (a planner picks
    # the way round). Only the turn from where the tool is now to the first waypoint, whose
    # yaw may be given modulo a full turn, takes the short way.
    if waypoints:
        yaws[1] = yaws[0] + _wrap(yaws[1] - yaws[0])
        yaws[2:] += yaws[1] - waypoints[0].yaw
    durations = segment_durations(points, yaws, cfg.tool_speed_m_s, cfg.yaw_rate_rad_s)
    n_seg = len(durations)

    bodies = [world.bodies[n] for n in world.object_names]
    body_index = {b: j for j, b in enumerate(bodies)}
    max_steps = round(cfg.time_limit_s / dt)
    stuck_steps = round(cfg.stuck_after_s / dt)
    log_every = max(1, round(cfg.pose_log_interval_s / dt))

    touch_m = cfg.touch_distance_m  # a contact point farther apart is no touch
    contact_rows: list[np.ndarray] = []
    tool_rows: list[tuple[float, float, float, float]] = []
    pose_times = [0.0]
    poses = [world.object_poses()]

    seg, frac = 0, 0.0  # the carrot: segment index and fraction along it
    last_progress, last_progress_step = -1.0, 0
    best_gap = math.inf
    end = ExecutionEnd.TIME_LIMIT
    step = 0
    if recorder is not None:
        recorder.start(world)
    while step < max_steps:
        if seg < n_seg:
            carrot = points[seg] + frac * (points[seg + 1] - points[seg])
            carrot_yaw = yaws[seg] + frac * (yaws[seg + 1] - yaws[seg])
        else:
            carrot, carrot_yaw = points[-1], yaws[-1]
        # tool_pos, tool_yaw: where the last step left the tool (read once a step)
        lag = np.linalg.norm(carrot - tool_pos)
        yaw_lag = abs(_wrap(carrot_yaw - tool_yaw))
        if seg < n_seg and lag < cfg.tracking_tolerance_m and yaw_lag < 0.15:
            frac += dt / durations[seg]
            while seg < n_seg and frac >= 1.0:
                frac = (frac - 1.0) * durations[seg] / durations[min(seg + 1, n_seg - 1)]
                seg += 1
            if seg >= n_seg:
                frac = 0.0
        robot.command(robot.solve_ik(carrot, carrot_yaw, cfg.ik_iterations))
        pb.stepSimulation(physicsClientId=client)
        world.time_s += dt
        step += 1

        row = np.zeros(len(bodies), dtype=bool)
        for c in pb.getContactPoints(bodyA=robot.body, physicsClientId=client):
            j = body_index.get(c[2])
            if j is not None and c[8] <= touch_m:  # c[8]: the point's signed distance
                row[j] = True
        contact_rows.append(row)
        if recorder is not None:
            recorder.stepped(world, row)
        pos, yaw = robot.tool_pose()
        tool_pos, tool_yaw = pos, yaw
        tool_rows.append((float(pos[0]), float(pos[1]), float(pos[2]), float(yaw)))
        if step % log_every == 0:
            pose_times.append(step * dt)
            poses.append(world.object_poses())

        check = stop_at is not None and step % STOP_CHECK_EVERY == 0
        if check and world.gripper_distance(stop_at, stop_distance_m) < stop_distance_m:
            end = ExecutionEnd.TOUCHED
            break
        if seg < n_seg:
            progress = seg + frac
            if progress > last_progress + 1e-6:
                last_progress, last_progress_step = progress, step
        else:  # the command is at the goal: progress is the tool closing in on it
            gap = float(np.linalg.norm(pos - points[-1]))
            if gap < cfg.goal_tolerance_m:
                end = ExecutionEnd.COMPLETED
                break
            if gap < best_gap - 5e-4:
                best_gap, last_progress_step = gap, step
        if step - last_progress_step >= stuck_steps:
            end = ExecutionEnd.STUCK
            break

    if pose_times[-1] != step * dt:
        pose_times.append(step * dt)
        poses.append(world.object_poses())
    n_obj = len(bodies)
    contact = np.vstack(contact_rows) if contact_rows else np.zeros((0, n_obj), dtype=bool)
    return Rollout(
        end=end,
        time_step_s=dt,
        object_names=world.object_names,
        contact=contact,
        tool_path=np.asarray(tool_rows, dtype=float).reshape(-1, 4),
        pose_times_s=np.asarray(pose_times),
        poses=tuple(poses),
        waypoints_done=min(seg, n_seg),
    )
