"""Video files and overlays without a simulator: H.264 MP4s that imageio opens, written
whole or not at all; outlines only on touched objects; two videos side by side in step."""

from __future__ import annotations

import imageio.v2 as iio
import numpy as np
import pytest

from impact.scene.observation import BACKGROUND
from impact.sim.recording import RecordedFrame
from impact.viz.mp4 import Mp4Writer, VideoError
from impact.viz.publish import partial_path
from impact.viz.side_by_side import side_by_side
from impact.viz.video import (
    PATH_RGB,
    TARGET_TOUCH_RGB,
    TOUCH_RGB,
    PlanOverlay,
    draw_frame,
)

W, H = 64, 48


def solid(value: int) -> np.ndarray:
    return np.full((H, W, 3), value, dtype=np.uint8)


def write_video(path, values) -> None:
    with Mp4Writer(path, (W, H), 25) as writer:
        for v in values:
            writer.write(solid(v))


def read(path) -> list[np.ndarray]:
    reader = iio.get_reader(path, format="ffmpeg")
    try:
        return [np.asarray(f) for f in reader]
    finally:
        reader.close()


def test_a_video_opens_with_imageio_with_its_frame_count_size_and_codec(tmp_path):
    path = tmp_path / "v.mp4"
    write_video(path, range(0, 250, 25))
    reader = iio.get_reader(path, format="ffmpeg")
    meta = reader.get_meta_data()
    reader.close()
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 25 and meta["size"] == (W, H)
    frames = read(path)
    assert len(frames) == 10 and frames[0].shape == (H, W, 3)
    means = [f.mean() for f in frames]
    np.testing.assert_allclose(means, range(0, 250, 25), atol=4)  # lossy, but in order
    assert not partial_path(path).exists()


def test_a_failed_video_leaves_the_old_file_and_no_partial(tmp_path):
    path = tmp_path / "v.mp4"
    path.write_bytes(b"an older video")
    with pytest.raises(RuntimeError), Mp4Writer(path, (W, H), 25) as writer:
        writer.write(solid(10))
        raise RuntimeError("the trial failed")
    assert path.read_bytes() == b"an older video"
    assert not partial_path(path).exists()
    with pytest.raises(VideoError, match="no frames"):
        Mp4Writer(path, (W, H), 25).close()
    assert path.read_bytes() == b"an older video"
    with pytest.raises(ValueError, match="even"):
        Mp4Writer(path, (W + 1, H), 25)
    writer = Mp4Writer(tmp_path / "w.mp4", (W, H), 25)
    with pytest.raises(ValueError, match="expected"):
        writer.write(np.zeros((H, W), dtype=np.uint8))
    writer.discard()


def square_frame(touching: tuple[str, ...]) -> RecordedFrame:
    seg = np.full((H, W), BACKGROUND, dtype=np.int32)
    seg[10:30, 10:30] = 0  # "box"
    seg[10:30, 40:60] = 1  # "mug", the target
    return RecordedFrame(3, 0.12, solid(128), seg, ("box", "mug", "table"), touching)


def colour_count(image: np.ndarray, rgb) -> int:
    return int((image == np.asarray(rgb, dtype=np.uint8)).all(axis=-1).sum())


def test_objects_are_outlined_only_while_touched_the_target_in_green():
    untouched = draw_frame(square_frame(()), "mug", None, clock=False)
    assert colour_count(untouched, TOUCH_RGB) == 0 == colour_count(untouched, TARGET_TOUCH_RGB)
    box = draw_frame(square_frame(("box",)), "mug", None, clock=False)
    band = (box == TOUCH_RGB).all(axis=-1)
    assert band.sum() == 20 * 20 - 16 * 16  # a 2-pixel band inside the 20x20 square
    assert band[10:30, 10:30].sum() == band.sum()
    assert colour_count(box, TARGET_TOUCH_RGB) == 0
    both = draw_frame(square_frame(("box", "mug")), "mug", None, clock=False)
    assert colour_count(both, TARGET_TOUCH_RGB) == 20 * 20 - 16 * 16
    assert not np.array_equal(draw_frame(square_frame(()), "mug", None), untouched)  # clock


def test_the_planned_path_is_drawn_where_it_projects():
    plan = PlanOverlay(np.array([[5.5, 40.5], [58.5, 40.5]]))  # a row of pixels, v = 40
    image = draw_frame(square_frame(()), "mug", plan, clock=False)
    rows = np.nonzero((image == PATH_RGB).all(axis=-1))[0]
    assert rows.size > 50 and set(rows) <= {39, 40, 41}


def test_side_by_side_runs_in_step_and_the_shorter_holds_its_last_frame(tmp_path):
    left, right, out = tmp_path / "a.mp4", tmp_path / "b.mp4", tmp_path / "ab.mp4"
    write_video(left, [40, 80, 120])
    write_video(right, [200, 160, 120, 80, 40])
    assert side_by_side(left, right, ("impact", "cf_astar"), out, 25) == 5
    frames = read(out)
    assert len(frames) == 5 and frames[0].shape == (H, 2 * W, 3)
    body = slice(20, H)  # below the labels
    lefts = [f[body, 4 : W - 4].mean() for f in frames]
    rights = [f[body, W + 4 : 2 * W - 4].mean() for f in frames]
    np.testing.assert_allclose(lefts, [40, 80, 120, 120, 120], atol=5)
    np.testing.assert_allclose(rights, [200, 160, 120, 80, 40], atol=5)
