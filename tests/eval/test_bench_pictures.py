"""`bench --videos --figures`: one video and one figure per trial at artifact_path, no
method name in a video, pictures outside the config hash and never a reason to rerun a
stored trial; the report links failed trials to their figures."""

from __future__ import annotations

import imageio.v2 as iio
import pytest
from PIL import Image

from impact.eval.artifacts import artifact_path
from impact.eval.bench import BenchSpec, plan_trials, run_bench
from impact.eval.report import write_report
from impact.eval.store import DB_NAME, ResultStore
from impact.sim.recording import VIDEO_SIZE
from impact.viz.trial_figure import FIGURE_SIZE_PX

METHODS = ("impact", "cf_astar")


@pytest.fixture(scope="module")
def run(tmp_path_factory, short_reach, descent_off):
    """glass_gap (no plan for either method without the checked last descent: failures)
    and a short reach (successes)."""
    root = tmp_path_factory.mktemp("pictures")
    spec = BenchSpec(
        scenes=("glass_gap", str(short_reach)),
        methods=",".join(METHODS),
        trials=1,
        workers=2,
        out=root / "run",
        videos=True,
        figures=True,
        config=descent_off,
    )
    summary = run_bench(spec)
    write_report(spec.out)  # as `impact bench` does after the run
    with ResultStore(spec.out / DB_NAME, readonly=True) as store:
        stored = store.trials()
    return spec, summary, stored


def test_every_trial_has_its_video_and_figure_at_artifact_path(run):
    spec, summary, stored = run
    assert summary.ran == len(stored) == 4 and summary.errors == 0
    for t in stored:
        video = artifact_path(spec.out, "videos", t.key)
        reader = iio.get_reader(video, format="ffmpeg")
        try:
            frames, size = reader.count_frames(), reader.get_meta_data()["size"]
        finally:
            reader.close()
        assert frames == int(t.result.execution_duration_s * 25 + 1e-9) + 1
        assert size == VIDEO_SIZE
        data = video.read_bytes()
        for method in METHODS:  # not in the file's metadata (nor drawn: only the clock is)
            assert method.encode() not in data
        with Image.open(artifact_path(spec.out, "figures", t.key)) as figure:
            assert figure.size == FIGURE_SIZE_PX
    names = {p.name for p in spec.out.rglob("*") if p.is_file()}
    assert not [n for n in names if ".partial" in n]


def test_the_study_copy_has_the_same_frames_without_the_overlays(run):
    spec, _, stored = run
    moved = [t for t in stored if t.result.execution_duration_s > 0]
    assert moved, "the short reach executes"
    for t in moved:
        annotated = iio.mimread(artifact_path(spec.out, "videos", t.key), memtest=False)
        clean = iio.mimread(artifact_path(spec.out, "study_videos", t.key), memtest=False)
        assert len(clean) == len(annotated)
        # The clock (top left) is in both; the planned path below it only in the annotated.
        body = (slice(40, None), slice(None))
        differs = [
            abs(a[body].astype(int) - c[body].astype(int)).max()
            for a, c in zip(annotated, clean, strict=True)
        ]
        assert max(differs) > 100  # the cyan path / orange push / outlines
        assert clean[0].shape == annotated[0].shape


def test_the_report_links_each_failed_trial_to_its_figure(run):
    spec, _, stored = run
    text = (spec.out / "table.md").read_text()
    failed = [t for t in stored if not t.result.success]
    assert {t.key.scene for t in failed} == {"glass_gap"}
    assert "## Failed trials" in text
    for t in stored:
        link = artifact_path(spec.out, "figures", t.key).relative_to(spec.out).as_posix()
        assert (f"]({link})" in text) == (not t.result.success)
    assert (spec.out / link).is_file()  # relative to the run folder
    for t in failed:  # without figures, no section
        artifact_path(spec.out, "figures", t.key).unlink()
    write_report(spec.out)
    assert "Failed trials" not in (spec.out / "table.md").read_text()


def test_pictures_are_not_in_the_config_hash_and_a_rerun_does_not_redo_trials(run):
    spec, _, _ = run
    plain = BenchSpec(
        scenes=spec.scenes, methods=spec.methods, trials=1, out=spec.out, config=spec.config
    )
    assert [t.key for t in plan_trials(plain)] == [t.key for t in plan_trials(spec)]
    videos = {p: p.stat().st_mtime_ns for p in (spec.out / "videos").rglob("*.mp4")}
    again = run_bench(spec)
    assert again.ran == 0 and again.skipped == 4
    assert {p: p.stat().st_mtime_ns for p in (spec.out / "videos").rglob("*.mp4")} == videos
