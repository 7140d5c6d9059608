"""Front-camera frames during execution, at a fixed rate of simulated time (trial videos).

Frame k shows the world at simulated time k / fps, counted from the start of the trial's
first execution: it is rendered at the first physics step at or after that time (at most
one step, `SimConfig.time_step_s`, later). An execution lasting D seconds in all
(`Rollout.duration_s`, closed-loop parts joined) therefore has `frame_count(D) =
floor(D * fps) + 1` frames: frame 0 is the scene before the robot moves, and a trial
without a plan has that one frame.

Each frame carries the objects any robot link touched in a physics step since the previous
frame (the execution's contact rows, ORed over the frame's interval), so a contact shorter
than a frame interval still shows. Rendering reads the bodies' poses and draws; it steps
nothing and changes no state the physics uses, so a trial recorded has the same metrics as
one that is not (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from impact.scene.observation import BACKGROUND
from impact.sim.cameras import render_colour
from impact.sim.config import CameraConfig
from impact.sim.world import ROBOT_LABEL, TABLE_LABEL

if TYPE_CHECKING:
    from impact.sim.world import World

VIDEO_FPS = 25  # frames per simulated second
VIDEO_SIZE = (480, 360)  # width, height [px]: see benchmarks/render_speed.py
FRONT_CAMERA = "front"


@dataclass(frozen=True)
class RecordedFrame:
    """One video frame as rendered.

    rgb: (H, W, 3) uint8. segmentation: (H, W) int32 index into `labels` or BACKGROUND; it is
    rendered only when something was touched (None otherwise: outlines need it, and leaving
    it out saves about 15 % of the render time).
    """

    index: int  # k
    time_s: float  # k / fps: simulated seconds since the first execution began
    rgb: np.ndarray
    segmentation: np.ndarray | None
    labels: tuple[str, ...]
    touching: tuple[str, ...]  # objects touched in a physics step since the previous frame


class FrameSink(Protocol):
    """Takes the frames of a recording, in order (a video encoder, a list in tests)."""

    def add(self, frame: RecordedFrame) -> None: ...


def frame_count(duration_s: float, fps: int = VIDEO_FPS) -> int:
    """Frames of a recording of `duration_s` simulated seconds: floor(D * fps) + 1."""
    return math.floor(duration_s * fps + 1e-9) + 1


def recording_camera(
    cameras: tuple[CameraConfig, ...], size: tuple[int, int] = VIDEO_SIZE
) -> CameraConfig:
    """The front camera (the VLM's view) at the video's size (width, height) [px]: the same
    pose and vertical field of view, so the picture is the same, smaller."""
    front = next((c for c in cameras if c.name == FRONT_CAMERA), cameras[0])
    width, height = size
    return front.model_copy(update={"width": width, "height": height})


class CameraRecorder:
    """Renders a camera every 1/fps simulated seconds of execution and hands each frame to a
    sink. `World.execute(..., recorder=)` calls `start` before its first step and `stepped`
    after every step; one recorder follows every execution of a trial, on one clock."""

    def __init__(self, sink: FrameSink, camera: CameraConfig, fps: int = VIDEO_FPS):
        if fps < 1:
            raise ValueError(f"fps must be at least 1, got {fps}")
        self.sink, self.camera, self.fps = sink, camera, fps
        self.frames = 0  # frames handed to the sink so far
        self._steps = 0  # physics steps since the first execution began
        self._started = False
        self._touched: np.ndarray | None = None
        self._due = 0  # the step frame `self.frames` is rendered at
        self._labels: tuple[str, ...] = ()
        self._label_of_body = np.zeros(0, dtype=np.int32)
        self._objects: tuple[str, ...] = ()

    def start(self, world: World) -> None:
        """Before an execution's first step: the first time, render frame 0."""
        if self._started:
            return
        if not world.robot.visual:
            raise RuntimeError("this world was built without the robot's visual meshes")
        self._started = True
        self._objects = world.object_names
        self._labels = (*world.object_names, TABLE_LABEL, ROBOT_LABEL)
        by_body = world.labels_by_body()
        self._label_of_body = np.full(max(by_body) + 1, BACKGROUND, dtype=np.int32)
        index = {name: i for i, name in enumerate(self._labels)}
        for body, name in by_body.items():
            self._label_of_body[body] = index[name]
        self._touched = np.zeros(len(self._objects), dtype=bool)
        self._due = 0
        self._emit(world)

    def stepped(self, world: World, contact_row: np.ndarray) -> None:
        """After a physics step: `contact_row` (N,) bool, the objects touched in it."""
        if not self._started:
            self.start(world)
        self._steps += 1
        self._touched |= contact_row
        if self._steps >= self._due:
            self._emit(world)

    def _emit(self, world: World) -> None:
        dt = world.config.time_step_s
        touching = tuple(n for n, t in zip(self._objects, self._touched, strict=True) if t)
        rgb, seg = render_colour(world.client, self.camera, self._label_of_body, bool(touching))
        while self._steps >= self._due:  # more than one frame per step only when fps > 1/dt
            k = self.frames
            self.sink.add(RecordedFrame(k, k / self.fps, rgb, seg, self._labels, touching))
            self.frames += 1
            self._due = math.ceil(self.frames / (self.fps * dt) - 1e-9)
        self._touched[:] = False
