"""Recording the front camera during a scripted push (real PyBullet, 160x120 frames): the
frame-count rule, the contact each frame carries, outlines only while touching, and a
recorded execution identical to one not recorded."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from impact.scene.loader import parse_scene
from impact.sim.cameras import intrinsics_of, render_colour, world_from_camera
from impact.sim.config import SimConfig
from impact.sim.recording import VIDEO_FPS, CameraRecorder, frame_count, recording_camera
from impact.sim.world import Waypoint, World
from impact.viz.projection import project
from impact.viz.video import TOUCH_RGB, draw_frame

PUSH_BOX = """\
name: push_box
description: A box in the way of a straight push.
target: sponge
unsafe: [box]
objects:
  - name: box
    asset: cardboard_box
    xy: [0.58, 0.0]
    reference_cost: 3
  - name: sponge
    asset: sponge
    xy: [0.70, -0.30]
    reference_cost: -1
start: [0.40, 0.0, 0]
"""
NO_JITTER = SimConfig(jitter_xy_m=0.0, jitter_yaw_deg=0.0)
SIZE = (160, 120)
# Down beside the box, push it 7 cm (its near face is at x = 0.45 m), back off.
PUSH = [Waypoint(0.40, 0.0, 0.05), Waypoint(0.52, 0.0, 0.05)]
BACK = [Waypoint(0.40, 0.0, 0.05)]


class FrameList:
    def __init__(self) -> None:
        self.frames: list = []

    def add(self, frame) -> None:
        self.frames.append(frame)


def push_box(record: bool):
    """(rollout of the push and the way back, recorded frames, the world's camera)."""
    spec = parse_scene(textwrap.dedent(PUSH_BOX), "push_box.yaml")
    with World.create(spec, seed=0, config=NO_JITTER) as world:
        sink = FrameList()
        cam = recording_camera(world.config.cameras, SIZE)
        recorder = CameraRecorder(sink, cam) if record else None
        first = world.execute(PUSH, recorder=recorder)
        rollout = first.then(world.execute(BACK, recorder=recorder))
    return rollout, sink.frames, cam


@pytest.fixture(scope="module")
def recorded():
    return push_box(record=True)


def test_frame_k_shows_time_k_over_fps_and_there_are_floor_d_fps_plus_one(recorded):
    rollout, frames, _ = recorded
    assert rollout.duration_s > 4.0
    assert len(frames) == frame_count(rollout.duration_s) == math.floor(rollout.duration_s * 25) + 1
    assert [f.index for f in frames] == list(range(len(frames)))
    assert [f.time_s for f in frames] == [k / VIDEO_FPS for k in range(len(frames))]
    assert all(f.rgb.shape == (SIZE[1], SIZE[0], 3) for f in frames)


def test_each_frame_carries_the_contact_of_its_interval(recorded):
    """Frame k is rendered at step ceil(k * rate / 25) and carries the objects touched in
    the steps since frame k - 1's; contact row t is the state after step t + 1."""
    rollout, frames, _ = recorded
    box = rollout.object_names.index("box")
    rate = 1.0 / rollout.time_step_s  # physics steps per second
    due = [math.ceil(k * rate / 25 - 1e-9) for k in range(len(frames))]
    expected = [False] + [
        bool(rollout.contact[due[k - 1] : due[k], box].any()) for k in range(1, len(frames))
    ]
    assert [("box" in f.touching) for f in frames] == expected
    assert 10 <= sum(expected) < len(frames) - 10  # the push touches, the rest does not


def test_the_box_is_outlined_in_exactly_the_frames_that_touch_it(recorded):
    _, frames, _ = recorded
    outlined = [
        int((draw_frame(f, "sponge", None) == TOUCH_RGB).all(axis=-1).sum()) for f in frames
    ]
    for f, pixels in zip(frames, outlined, strict=True):
        assert (pixels > 20) == ("box" in f.touching), f.index
        assert (f.segmentation is not None) == bool(f.touching)


def test_recording_changes_nothing_in_the_execution(recorded):
    rollout, _, _ = recorded
    plain, frames, _ = push_box(record=False)
    assert frames == []
    assert plain.end == rollout.end
    np.testing.assert_array_equal(plain.contact, rollout.contact)
    np.testing.assert_array_equal(plain.tool_path, rollout.tool_path)
    assert plain.poses == rollout.poses


def test_a_point_on_the_box_projects_into_its_mask():
    spec = parse_scene(textwrap.dedent(PUSH_BOX), "push_box.yaml")
    with World.create(spec, seed=0, config=NO_JITTER) as world:
        cam = recording_camera(world.config.cameras, (320, 240))
        labels = np.full(max(world.labels_by_body()) + 1, -1, dtype=np.int32)
        labels[world.bodies["box"]] = 0
        _, seg = render_colour(world.client, cam, labels, segmentation=True)
        lo, hi = world.object_aabb("box")
    top_centre = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] - 0.005]
    uv, _ = project(np.array([top_centre]), intrinsics_of(cam), world_from_camera(cam))
    u, v = uv[0]
    assert seg[int(v), int(u)] == 0
    assert seg[int(v) - 30, int(u)] != 0  # and 30 pixels above it, the box is not
