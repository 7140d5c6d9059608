"""A trial's video and figure: written by the trial, changing none of its numbers; and a
trial child killed at its time limit leaves no file behind."""

from __future__ import annotations

import math
import time

import imageio.v2 as iio
import pytest
from PIL import Image

from impact.eval.artifacts import FilesTrial, PictureTrial, TrialFiles
from impact.eval.deadline import run_trial_limited
from impact.eval.result import WALL_CLOCK_LIMIT, TrialEnd, TrialRequest
from impact.eval.trial import run_trial
from impact.viz.publish import partial_path
from impact.viz.trial_figure import FIGURE_SIZE_PX

TIMING = {"planning_time_s", "stage_times_s"}
SIZE = (160, 120)


def frames_of(path) -> tuple[int, tuple[int, int]]:
    reader = iio.get_reader(path, format="ffmpeg")
    try:
        return reader.count_frames(), reader.get_meta_data()["size"]
    finally:
        reader.close()


@pytest.mark.parametrize(
    ("scene", "method"),
    [("short_reach", "cf_astar"), ("walled_cup", "impact")],  # walled_cup: a push
)
def test_a_recorded_trial_has_the_same_metrics_and_writes_its_video_and_figure(
    tmp_path, scene, method, short_reach, descent_off
):
    config = descent_off  # walled_cup's plan then pushes the bag of chips
    if scene == "short_reach":
        scene = str(short_reach)
    request = TrialRequest(scene=scene, method=method, seed=1, config=config)
    plain = run_trial(request)
    files = TrialFiles(tmp_path / "t.mp4", tmp_path / "t.png", video_size=SIZE)
    pictured = run_trial(request, files)
    assert plain.error is None and plain.ended is TrialEnd.REACHED
    assert pictured.model_dump(exclude=TIMING) == plain.model_dump(exclude=TIMING)
    count, size = frames_of(files.video)
    assert count == math.floor(plain.execution_duration_s * 25) + 1 and size == SIZE
    with Image.open(files.figure) as figure:
        assert figure.format == "PNG" and figure.size == FIGURE_SIZE_PX
    assert not partial_path(files.video).exists() and not partial_path(files.figure).exists()
    if method == "impact":
        assert plain.touched and any(p["kind"] == "push" for p in plain.primitives)


def test_a_trial_without_a_plan_gets_a_one_frame_video_and_its_figure(tmp_path, descent_off):
    files = TrialFiles(tmp_path / "t.mp4", tmp_path / "t.png", video_size=SIZE)
    request = TrialRequest(scene="glass_gap", method="cf_astar", seed=0, config=descent_off)
    result = run_trial(request, files)
    assert result.ended is TrialEnd.NO_PLAN and result.execution_duration_s == 0
    assert frames_of(files.video) == (1, SIZE)
    with Image.open(files.figure) as figure:
        assert figure.size == FIGURE_SIZE_PX


class HangsWhileWriting(PictureTrial):
    """Starts its video (the partial file exists) and never finishes."""

    def __init__(self, files: TrialFiles):
        self.files = files

    def files_for(self, request):
        return self.files

    def __call__(self, request):
        partial_path(self.files.video).write_bytes(b"half a video")
        time.sleep(60)


def test_a_child_killed_at_the_time_limit_leaves_no_file(tmp_path):
    files = TrialFiles(video=tmp_path / "v.mp4")
    (tmp_path / "v.mp4").write_bytes(b"an older video")
    request = TrialRequest(scene="glass_gap", method="cf_astar", seed=0)
    result = run_trial_limited(request, 1.0, HangsWhileWriting(files))
    assert result.status == WALL_CLOCK_LIMIT
    assert not partial_path(files.video).exists()
    assert (tmp_path / "v.mp4").read_bytes() == b"an older video"
    # A trial that raises writes nothing either (and the request's files stay as they were).
    bad = TrialRequest(scene="no_such_scene", method="cf_astar", seed=0)
    failed = run_trial_limited(bad, 60.0, FilesTrial(files))
    assert failed.ended is TrialEnd.ERROR
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.mp4"]


def test_a_picture_that_cannot_be_written_is_a_warning_not_a_changed_result(
    tmp_path, monkeypatch, short_reach
):
    from impact.viz import mp4

    scene = str(short_reach)
    request = TrialRequest(scene=scene, method="impact", seed=0)
    plain = run_trial(request)

    def full_disk(self):
        self.discard()
        raise mp4.VideoError(f"{self.path}: the video could not be written (No space left)")

    monkeypatch.setattr(mp4.Mp4Writer, "close", full_disk)
    files = TrialFiles(video=tmp_path / "v.mp4")
    seen = run_trial(request, files)
    assert seen.ended is plain.ended and seen.success == plain.success
    assert seen.path_cost == plain.path_cost and seen.error is None
    assert any("the video was not written" in w for w in seen.warnings)
    assert not (tmp_path / "v.mp4").exists()
