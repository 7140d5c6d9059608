"""A trial's video: the front camera as the robot moves, with what happened drawn over it.

Every frame (`sim.recording.RecordedFrame`, 25 per simulated second) gets, in this order:

- the planned path: the plan's tool waypoints at table height (z = 2 mm), projected through
  the camera's intrinsics and pose (`viz/projection.py`), a cyan line, its pushes orange and
  thicker; after a re-plan (closed loop) the new plan is drawn from then on;
- the outline (from the segmentation) of every object the robot touched since the previous
  frame, magenta, the target's green;
- the simulated clock, top left.

Nothing names the method: not the pixels, not the file's metadata, so the videos of
`bench --videos` can go to a blind study as they are. The side-by-side render
(`viz/side_by_side.py`, a debugging tool) labels its halves.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from scipy import ndimage

from impact.scene.observation import CameraIntrinsics
from impact.viz.mp4 import Mp4Writer
from impact.viz.projection import project

if TYPE_CHECKING:
    from impact.sim.recording import RecordedFrame

PATH_HEIGHT_M = 0.002  # the planned path is drawn this far above the table top
PATH_RGB = (0, 200, 255)
PUSH_RGB = (255, 140, 0)
TOUCH_RGB = (255, 0, 255)  # a touched object's outline
TARGET_TOUCH_RGB = (0, 230, 0)  # the target's, once the gripper touches it
OUTLINE_PX = 2  # outline width, pixels inside the object's mask
CLOCK_RGB, CLOCK_BOX_RGB = (255, 255, 255), (30, 30, 30)


@dataclass(frozen=True)
class PlanOverlay:
    """A plan as drawn: the path (K, 2) and each push (2, 2) in image coordinates [px]."""

    path_uv: np.ndarray
    pushes_uv: tuple[np.ndarray, ...] = field(default=())


def plan_overlay(
    path_xy: np.ndarray,
    pushes_xy: Sequence[tuple[Sequence[float], Sequence[float]]],
    intrinsics: CameraIntrinsics,
    world_from_camera: np.ndarray,
) -> PlanOverlay:
    """Project a planned tool path (K, 2) and its pushes ((start, end) x, y) [m], lying on
    the table, into the image."""

    def on_table(xy) -> np.ndarray:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return np.column_stack([xy, np.full(len(xy), PATH_HEIGHT_M)])

    def visible(xy) -> np.ndarray:
        uv, _ = project(on_table(xy), intrinsics, world_from_camera)
        return uv[~np.isnan(uv).any(axis=1)]

    return PlanOverlay(visible(path_xy), tuple(visible([a, b]) for a, b in pushes_xy))


@functools.lru_cache(maxsize=8)
def _font(height: int) -> ImageFont.ImageFont:
    return ImageFont.load_default(size=max(10, height // 24))


def _line(draw: ImageDraw.ImageDraw, uv: np.ndarray, rgb, width: int) -> None:
    if len(uv) >= 2:
        # PIL puts pixel (i, j)'s centre at (i, j); image coordinates put it at (i + .5, j + .5)
        draw.line([(u - 0.5, v - 0.5) for u, v in uv], fill=rgb, width=width, joint="curve")


def label_box(image: Image.Image, text: str, corner: str = "left") -> None:
    """Write `text` on a dark box in the top-left (or top-right) corner of `image`."""
    draw = ImageDraw.Draw(image)
    font = _font(image.height)
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    pad = 3
    w, h = right - left + 2 * pad, bottom - top + 2 * pad
    x = 4 if corner == "left" else image.width - w - 4
    draw.rectangle((x, 4, x + w, 4 + h), fill=CLOCK_BOX_RGB)
    draw.text((x + pad - left, 4 + pad - top), text, fill=CLOCK_RGB, font=font)


def touch_outline(segmentation: np.ndarray, index: int) -> np.ndarray:
    """(H, W) bool: the band OUTLINE_PX wide along the inside of label `index`'s mask."""
    mask = segmentation == index
    return mask & ~ndimage.binary_erosion(mask, iterations=OUTLINE_PX)


def draw_frame(
    frame: RecordedFrame,
    target: str,
    plan: PlanOverlay | None,
    clock: bool = True,
    outlines: bool = True,
) -> np.ndarray:
    """The frame's RGB with the overlays of the module docstring: (H, W, 3) uint8."""
    pil = Image.fromarray(frame.rgb)
    if plan is not None:
        draw = ImageDraw.Draw(pil)
        _line(draw, plan.path_uv, PATH_RGB, 2)
        for push in plan.pushes_uv:
            _line(draw, push, PUSH_RGB, 4)
    image = np.array(pil)
    if outlines and frame.segmentation is not None:
        for name in frame.touching:
            rgb = TARGET_TOUCH_RGB if name == target else TOUCH_RGB
            image[touch_outline(frame.segmentation, frame.labels.index(name))] = rgb
    if clock:
        pil = Image.fromarray(image)
        label_box(pil, f"t = {frame.time_s:5.2f} s")
        image = np.asarray(pil)
    return image


class TrialVideo:
    """A `FrameSink` that draws the overlays on each frame and encodes the MP4 at `path`
    (written under a partial name, moved there by `close()`); with `clean_path`, also the
    same frames with nothing but the clock (the blind study's video: the plan and touch
    overlays would tell which methods plan pushes)."""

    def __init__(
        self,
        path: Path,
        size: tuple[int, int],
        intrinsics: CameraIntrinsics,
        world_from_camera: np.ndarray,
        target: str,
        fps: int,
        clean_path: Path | None = None,
    ):
        self.intrinsics, self.world_from_camera = intrinsics, world_from_camera
        self.target = target
        self._plan: PlanOverlay | None = None
        self._writer = Mp4Writer(path, size, fps)
        self._clean = Mp4Writer(clean_path, size, fps) if clean_path is not None else None

    def show_plan(
        self, path_xy: np.ndarray, pushes_xy: Sequence[tuple[Sequence[float], Sequence[float]]]
    ) -> None:
        """Draw this plan (tool path x, y [m] and its pushes) from the next frame on."""
        self._plan = plan_overlay(path_xy, pushes_xy, self.intrinsics, self.world_from_camera)

    def add(self, frame: RecordedFrame) -> None:
        self._writer.write(draw_frame(frame, self.target, self._plan))
        if self._clean is not None:
            self._clean.write(draw_frame(frame, self.target, None, outlines=False))

    @property
    def frames(self) -> int:
        return self._writer.frames

    def close(self) -> Path:
        if self._clean is not None:
            self._clean.close()
        return self._writer.close()

    def discard(self) -> None:
        self._writer.discard()
        if self._clean is not None:
            self._clean.discard()
