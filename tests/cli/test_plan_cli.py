"""`impact plan` as users call it: one TrialResult on stdout with --json, exit codes."""

from __future__ import annotations

import json


def test_plan_json_is_one_trial_result(impact):
    result = impact("plan", "pitcher_mug", "--json", "--seed", "1")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)  # nothing else on stdout
    for key in (
        "scene",
        "method",
        "seed",
        "status",
        "ended",
        "reach_target",
        "path_cost",
        "contact_duration",
        "displacement",
        "unsafe_displacement",
        "success",
        "planning_time_s",
        "plan_cost",
        "primitives",
        "stage_times_s",
    ):
        assert key in record, key
    assert record["method"] == "impact" and record["seed"] == 1
    assert record["status"] == "found"
    again = json.loads(impact("plan", "pitcher_mug", "--json", "--seed", "1").stdout)
    for key in ("path_cost", "contact_duration", "displacement", "primitives", "success"):
        assert again[key] == record[key], key


def test_plan_without_a_plan_exits_1(impact):
    result = impact("plan", "walled_soup", "--method", "cf_astar", "--json")
    assert result.returncode == 1
    assert json.loads(result.stdout)["ended"] == "no_plan"


def test_plan_bad_input_is_one_line_exit_2(impact, tmp_path):
    for args in (
        ("no_such_scene",),
        ("pitcher_mug", "--method", "nope"),
        ("pitcher_mug", "--costs", "gpt4"),
    ):
        result = impact("plan", *args)
        assert result.returncode == 2, args
        assert result.stdout == ""
        lines = result.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr


def video_frames(path) -> tuple[int, tuple[int, int]]:
    import imageio.v2 as iio

    reader = iio.get_reader(path, format="ffmpeg")
    try:
        return reader.count_frames(), reader.get_meta_data()["size"]
    finally:
        reader.close()


def one_error_line(result) -> str:
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


def test_bad_video_and_figure_paths_are_one_line_exit_2_before_the_trial(impact, tmp_path):
    (tmp_path / "old.mp4").write_bytes(b"kept")
    for args, words in (
        (("--video", str(tmp_path / "x.avi")), "expected a .mp4 file"),
        (("--video", str(tmp_path / "no" / "x.mp4")), "does not exist"),
        (("--figure", str(tmp_path / "x.jpg")), "expected a .png file"),
        (("--video", str(tmp_path / "old.mp4"), "--figure", "x.gif"), "--figure"),
    ):
        assert words in one_error_line(impact("plan", "pitcher_mug", *args)), args
    assert (tmp_path / "old.mp4").read_bytes() == b"kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.mp4"]


def test_plan_writes_the_video_and_the_figure(impact, tmp_path, short_reach):
    from PIL import Image

    from impact.sim.recording import VIDEO_SIZE
    from impact.viz.trial_figure import FIGURE_SIZE_PX

    scene = short_reach
    video, figure = tmp_path / "trial.mp4", tmp_path / "trial.png"
    result = impact("plan", str(scene), "--json", "--video", str(video), "--figure", str(figure))
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)  # still nothing else on stdout
    assert record["execution_duration_s"] > 1.0
    expected = int(record["execution_duration_s"] * 25 + 1e-9) + 1
    assert video_frames(video) == (expected, VIDEO_SIZE)
    assert video.read_bytes()[4:8] == b"ftyp"  # an MP4
    with Image.open(figure) as png:
        assert png.format == "PNG" and png.size == FIGURE_SIZE_PX
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([video.name, figure.name])


def test_a_trial_stopped_at_its_time_limit_leaves_no_video(impact, tmp_path):
    video = tmp_path / "trial.mp4"
    result = impact("plan", "pitcher_mug", "--video", str(video), "--time-limit", "4")
    assert result.returncode == 1
    assert "wall-clock limit of 4 s reached" in result.stderr
    assert list(tmp_path.iterdir()) == []  # neither the video nor its partial file


def test_render_puts_two_methods_side_by_side_in_step(impact, tmp_path, short_reach):
    from impact.eval.result import TrialRequest
    from impact.eval.trial import run_trial
    from impact.sim.recording import VIDEO_SIZE

    scene = short_reach
    out = tmp_path / "both.mp4"
    result = impact(
        "render", str(scene), "--methods", "impact,cf_astar", "--seed", "2", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    durations = [
        run_trial(TrialRequest(scene=str(scene), method=m, seed=2)).execution_duration_s
        for m in ("impact", "cf_astar")
    ]
    expected = int(max(durations) * 25 + 1e-9) + 1
    assert video_frames(out) == (expected, (2 * VIDEO_SIZE[0], VIDEO_SIZE[1]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["both.mp4"]
    for args in (
        ("--methods", "impact"),
        ("--methods", "impact,impact"),
        ("--out", str(tmp_path / "both.avi")),
    ):
        argv = ["render", str(scene), "--out", str(tmp_path / "again.mp4"), *args]
        one_error_line(impact(*argv))
    assert not (tmp_path / "again.mp4").exists()
