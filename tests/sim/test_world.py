"""The simulated world on real PyBullet: stability, cameras, execution, jitter."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from impact.perception.backproject import backproject
from impact.scene.jitter import jittered_poses
from impact.scene.loader import bundled_scene_names, load_scene, parse_scene
from impact.sim.config import SimConfig
from impact.sim.rollout import ExecutionEnd
from impact.sim.world import Waypoint, World

NO_JITTER = SimConfig(jitter_xy_m=0.0, jitter_yaw_deg=0.0)


def scene(text: str):
    return parse_scene(textwrap.dedent(text), "test.yaml")


ONE_BOX = """\
name: one_box
description: A single box of known size.
target: box
unsafe: [sponge]
objects:
  - name: box
    asset: cardboard_box
    xy: [0.55, 0.05]
    yaw: 20
    reference_cost: -1
  - name: sponge
    asset: sponge
    xy: [0.70, -0.30]
    reference_cost: 1
"""

BOOKS = """\
name: books
description: A heavy book stack to press into.
target: sponge
unsafe: [books]
objects:
  - name: books
    asset: book_stack
    xy: [0.55, 0.0]
    reference_cost: 5
  - name: sponge
    asset: sponge
    xy: [0.70, -0.30]
    reference_cost: -1
"""


@pytest.mark.parametrize("sleep_threshold", [SimConfig().sleep_threshold, None])
@pytest.mark.parametrize("name", bundled_scene_names())
def test_bundled_scene_is_stable(name, sleep_threshold):
    """Left alone for 1 s, no object moves more than 2 mm and none tips over (asleep once
    settled, and never asleep)."""
    spec = load_scene(name)
    with World.create(spec, seed=0, config=SimConfig(sleep_threshold=sleep_threshold)) as world:
        before = {n: world.object_pose(n) for n in world.object_names}
        world.step_for(1.0)
        for n in world.object_names:
            after = world.object_pose(n)
            moved = np.linalg.norm(np.subtract(after.position, before[n].position))
            assert moved < 0.002, f"{name}: {n} moved {moved * 1000:.1f} mm"
            assert after.tilt_rad() < math.radians(10), f"{name}: {n} tipped over"


@pytest.mark.parametrize("name", bundled_scene_names())
def test_masks_cover_every_object_and_only_it(name):
    """Every object is seen by some camera; its pixels back-project onto the object."""
    spec = load_scene(name)
    with World.create(spec, seed=0) as world:
        obs = world.observe()
        seen = dict.fromkeys(world.object_names, 0)
        for frame in obs.frames:
            for n in world.object_names:
                mask = frame.mask(n)
                seen[n] += int(mask.sum())
                if mask.sum() == 0:
                    continue
                points, _ = backproject(frame, mask)
                lo, hi = world.object_aabb(n)
                outside = np.any((points < lo - 0.01) | (points > hi + 0.01), axis=1)
                assert outside.mean() < 0.01, f"{frame.name}: {n} mask leaks off the object"
        missing = [n for n, count in seen.items() if count < 50]
        assert not missing, f"{name}: no camera sees {missing}"


def test_depth_backprojects_onto_the_true_box_surface():
    """On a box of known size, every back-projected pixel lies within 5 mm of its surface."""
    from impact.scene.assets import get_asset

    size = np.asarray(get_asset("cardboard_box").size_m)
    with World.create(scene(ONE_BOX), config=NO_JITTER) as world:
        obs = world.observe()
        origin = world.origin_position("box")
        yaw = world.object_yaw("box")
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    centre = origin + np.array([0, 0, size[2] / 2])
    half = size / 2
    for frame in obs.frames:
        points, _ = backproject(frame, frame.mask("box"))
        assert len(points) > 500, frame.name
        local = (points - centre) @ rot  # into the box frame
        inside = np.abs(local) - half
        # Distance to the surface of a box for points on or near it.
        outside_dist = np.linalg.norm(np.maximum(inside, 0), axis=1)
        inside_dist = np.minimum(np.max(inside, axis=1), 0)
        dist = np.abs(outside_dist + inside_dist)
        assert np.percentile(dist, 99) < 0.005, (frame.name, np.percentile(dist, 99))


def test_execute_straight_path_reaches_goal():
    with World.create(scene(ONE_BOX), config=NO_JITTER) as world:
        goal = Waypoint(0.40, -0.20, 0.10, yaw=0.5)
        rollout = world.execute([Waypoint(0.35, -0.10, 0.20), goal])
        pos, yaw = world.tool_pose()
    assert rollout.end is ExecutionEnd.COMPLETED
    assert np.linalg.norm(pos - goal.position) < 0.005
    assert abs(yaw - goal.yaw) < 0.05
    assert not rollout.contact.any()
    assert rollout.waypoints_done == 2


def test_the_arm_stays_in_the_plane_through_its_base_and_the_tool():
    """After the tool travels and turns 135° in small steps, joint 1 points at the tool,
    joints 3 and 5 stay near zero and joint 7 holds the yaw (the null-space IK: with
    PyBullet's limits given for the arm joints only it is silently off, and joint 1 drifts
    0.3 rad off the tool's bearing while the forearm swings sideways)."""
    from impact.sim._pybullet import pb
    from impact.sim.panda import ARM_JOINTS

    with World.create(scene(ONE_BOX), config=NO_JITTER) as world:
        path = [Waypoint(0.45, -0.25, 0.04, 0.0), Waypoint(0.60, -0.20, 0.04, 0.0)]
        path += [Waypoint(0.60, -0.20, 0.04, math.radians(a)) for a in (45, 90, 135)]
        rollout = world.execute(path)
        q = [
            pb.getJointState(world.robot.body, j, physicsClientId=world.client)[0]
            for j in ARM_JOINTS
        ]
        pos, yaw = world.tool_pose()
    assert rollout.end is ExecutionEnd.COMPLETED
    assert abs(q[0] - math.atan2(pos[1], pos[0])) < 0.1
    assert abs(q[2]) < 0.1 and abs(q[4]) < 0.1
    assert abs(yaw - math.radians(135)) < 0.05


def _hold_above_box(gap_m: float, config: SimConfig):
    """Lower the tool onto the box's top to `gap_m` above it; (rollout, the gripper's
    distance to the box, Bullet's contact distances robot-box at the end)."""
    from impact.scene.assets import get_asset
    from impact.sim._pybullet import pb

    height = get_asset("cardboard_box").size_m[2]
    with World.create(scene(ONE_BOX), config=config) as world:
        o = world.origin_position("box")
        top = o[2] + height
        rollout = world.execute(
            [Waypoint(o[0], o[1], top + 0.05), Waypoint(o[0], o[1], top + gap_m)]
        )
        gap = world.gripper_distance("box")
        points = pb.getContactPoints(
            bodyA=world.robot.body, bodyB=world.bodies["box"], physicsClientId=world.client
        )
    return rollout, gap, [p[8] for p in points]


def test_a_contact_point_short_of_touching_is_no_touch():
    """Bullet reports contact points before the bodies meet (here the fingers stop 0.6 mm
    above the box and it reports two points 0.8 mm apart): those carry no force and are no
    touch; lowered onto the box, the fingers touch it. A looser `touch_distance_m` counts
    the near miss."""
    rollout, gap, points = _hold_above_box(0.008, NO_JITTER)
    assert rollout.end is ExecutionEnd.COMPLETED
    assert 0.0 < gap < 0.002
    assert points and min(points) > NO_JITTER.touch_distance_m  # reported, not touching
    assert not rollout.contact.any()
    loose = NO_JITTER.model_copy(update={"touch_distance_m": 0.002})
    assert _hold_above_box(0.008, loose)[0].contact.any()
    pressed, gap, _ = _hold_above_box(0.0, NO_JITTER)
    assert gap < 0.0 and pressed.contact_seconds()["box"] > 0.05


def test_path_into_a_book_stack_gets_stuck_and_logs_contact():
    with World.create(scene(BOOKS), config=NO_JITTER) as world:
        rollout = world.execute([Waypoint(0.55, 0.0, 0.25), Waypoint(0.55, 0.0, 0.01)])
    assert rollout.end is ExecutionEnd.STUCK
    assert rollout.contact_seconds()["books"] > 1.0
    assert rollout.duration_s < 30


def test_time_limit_stops_execution():
    config = SimConfig(jitter_xy_m=0.0, jitter_yaw_deg=0.0, time_limit_s=1.0)
    with World.create(scene(ONE_BOX), config=config) as world:
        rollout = world.execute([Waypoint(0.30, 0.30, 0.20)])
    assert rollout.end is ExecutionEnd.TIME_LIMIT
    assert rollout.duration_s == pytest.approx(1.0, abs=0.01)


def test_same_seed_same_jitter_different_seed_differs():
    spec = load_scene(bundled_scene_names()[0])
    a = jittered_poses(spec, np.random.default_rng(7))
    b = jittered_poses(spec, np.random.default_rng(7))
    c = jittered_poses(spec, np.random.default_rng(8))
    assert a == b
    assert a != c
    offsets = [math.hypot(a[o.name][0] - o.xy[0], a[o.name][1] - o.xy[1]) for o in spec.objects]
    assert 0 < max(offsets) < 0.03


def test_same_seed_same_world():
    spec = load_scene(bundled_scene_names()[0])
    with World.create(spec, seed=3) as w1, World.create(spec, seed=3) as w2:
        first = w1.object_poses()
        assert first == w2.object_poses()
    with World.create(spec, seed=4) as w3:
        assert w3.object_poses() != first


def test_rollouts_join_in_time():
    """Two executions in one world join into one log: contacts and tool path stacked, the
    later pose times shifted by the earlier's duration, the later's ending kept."""
    spec = scene(ONE_BOX)
    with World.create(spec, seed=0, config=NO_JITTER) as world:
        a = world.execute([Waypoint(0.30, 0.0, 0.20, 0.0)])
        b = world.execute([Waypoint(0.32, 0.05, 0.20, 0.0)])
    both = a.then(b)
    assert both.contact.shape[0] == a.contact.shape[0] + b.contact.shape[0]
    assert both.tool_path.shape[0] == both.contact.shape[0]
    assert both.duration_s == pytest.approx(a.duration_s + b.duration_s)
    assert np.all(np.diff(both.pose_times_s) > 0)
    assert both.pose_times_s[-1] == pytest.approx(both.duration_s)
    assert both.end is b.end and both.final_pose("box") == b.final_pose("box")
    assert both.initial_pose("box") == a.initial_pose("box")


def test_a_world_without_visual_meshes_moves_bit_for_bit_alike_and_cannot_render():
    """The robot without its visual meshes (worlds whose observation is shared): the same
    execution, step for step, as with them, on a bundled scene where the tool pushes into
    the clutter; and `observe` refuses such a world in one line."""
    from impact.scene.loader import load_scene
    from impact.sim.world import Waypoint, World

    spec = load_scene("pitcher_mug")
    runs = []
    for visual in (True, False):
        with World.create(spec, seed=1, visual=visual) as world:
            assert world.robot.visual is visual
            sx, sy, _ = spec.start
            target = world.origin_position(spec.target)
            r = world.execute(
                [Waypoint(sx, sy, 0.04), Waypoint(float(target[0]), float(target[1]), 0.04)],
                stop_at=spec.target,
            )
            runs.append(r)
            if not visual:
                with pytest.raises(RuntimeError, match="without the robot's visual meshes"):
                    world.observe()
    a, b = runs
    assert a.contact.any()  # the tool did meet the clutter
    assert a.end is b.end and a.contact.shape == b.contact.shape
    assert np.array_equal(a.tool_path, b.tool_path) and np.array_equal(a.contact, b.contact)
    assert a.poses == b.poses


def test_commands_equal_to_the_last_are_not_sent_and_change_nothing(monkeypatch):
    """`Panda.command` skips targets equal to the motors' current ones (PyBullet keeps a
    target until it is set again): the same execution, step for step, as sending every
    target every step, on a bundled scene where the tool pushes into the clutter; and while
    the arm catches up, steps do repeat their targets."""
    from impact.sim import panda as panda_module

    spec = load_scene("pitcher_mug")
    sent = []
    real = panda_module.pb.setJointMotorControl2

    def counted(*args, **kwargs):
        sent.append(args[1])
        return real(*args, **kwargs)

    monkeypatch.setattr(panda_module.pb, "setJointMotorControl2", counted)
    runs, counts = [], []
    for resend in (False, True):
        with World.create(spec, seed=1, visual=False) as world:
            if resend:  # forget the last targets before every command: all are sent
                command = world.robot.command

                def every_time(q, command=command, robot=world.robot):
                    robot._commanded = None
                    command(q)

                world.robot.command = every_time
            sent.clear()
            sx, sy, _ = spec.start
            target = world.origin_position(spec.target)
            runs.append(
                world.execute(
                    [Waypoint(sx, sy, 0.04), Waypoint(float(target[0]), float(target[1]), 0.04)],
                    stop_at=spec.target,
                )
            )
            counts.append(len(sent))
    a, b = runs
    assert a.contact.any()
    assert np.array_equal(a.tool_path, b.tool_path) and np.array_equal(a.contact, b.contact)
    assert a.poses == b.poses
    steps = len(b.tool_path)
    assert counts[1] == 9 * steps  # 7 arm joints and 2 fingers, every step
    assert counts[0] < 7 * steps  # some steps repeat the last targets
