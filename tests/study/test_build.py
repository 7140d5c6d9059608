"""`impact study build`: the paper's pairs, opaque copies without metadata, bad input."""

from __future__ import annotations

import json
import re
from datetime import datetime
from pathlib import Path

import imageio_ffmpeg
from study_helpers import (
    SCENES,
    SEEDS,
    bench_run,
    invoke,
    one_error_line,
    trial_frames,
    trial_key,
)

from impact.eval.methods import COLLISION_FREE_COUNTERPART, METHODS
from impact.study.build import study_video_path
from impact.study.manifest import MANIFEST_NAME, open_study, read_manifest

OPAQUE = re.compile(r"videos/[0-9a-f]{32}\.mp4")


def method_id_in(data: bytes) -> list[str]:
    """Method ids that occur in `data` as whole identifiers."""
    return [
        m
        for m in METHODS
        if re.search(rb"(?<![A-Za-z0-9_])" + m.encode() + rb"(?![A-Za-z0-9_])", data)
    ]


def test_each_provider_method_is_paired_with_its_counterpart_per_scene_and_seed(built_study):
    manifest = read_manifest(built_study / MANIFEST_NAME)
    got = sorted((q.scene, q.seed, q.method_a, q.method_b) for q in manifest.questions)
    want = sorted(
        (scene, seed, m, COLLISION_FREE_COUNTERPART[m])
        for scene in SCENES
        for seed in SEEDS
        for m in ("impact", "rrt")
    )
    assert got == want
    for q in manifest.questions:
        assert q.costs == "offline"
        # Each side's copy comes from that method's own video of that scene and seed.
        assert Path(q.source_a).name.startswith(f"{q.method_a}__offline__s{q.seed}__")
        assert Path(q.source_b).name.startswith(f"{q.method_b}__s{q.seed}__")
        assert Path(q.source_a).parent.name == q.scene == Path(q.source_b).parent.name


def test_copies_have_opaque_names_one_per_question_and_no_metadata(built_study):
    manifest = read_manifest(built_study / MANIFEST_NAME)
    files = [f for q in manifest.questions for f in (q.file_a, q.file_b)]
    assert all(OPAQUE.fullmatch(f) for f in files)
    assert len(set(files)) == len(files) == 16  # a shared counterpart is copied per question
    assert sorted(p.name for p in (built_study / "videos").iterdir()) == sorted(
        Path(f).name for f in files
    )
    for q in manifest.questions:
        source = Path(q.source_a).read_bytes()
        assert method_id_in(source) == [q.method_a]  # the source's title names its method
        assert method_id_in((built_study / q.file_a).read_bytes()) == []
        assert method_id_in((built_study / q.file_b).read_bytes()) == []
    assert len(open_study(built_study).videos) == 16


def test_cli_build_prints_the_pairs(tmp_path: Path):
    run = bench_run(tmp_path / "run", scenes=("pitcher_mug",), seeds=(0,))
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    assert res.exit_code == 0, res.output
    assert "2 question(s) (impact vs cf_astar: 1, rrt vs cf_rrt: 1)" in res.output
    assert (tmp_path / "study" / MANIFEST_NAME).is_file()


def test_a_video_without_its_counterpart_is_left_out(tmp_path: Path):
    run = bench_run(tmp_path / "run", methods=("impact", "cf_astar", "rrtstar"), scenes=SCENES[:1])
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    assert res.exit_code == 0, res.output
    assert "2 video(s) without a counterpart video left out" in res.output
    questions = read_manifest(tmp_path / "study" / MANIFEST_NAME).questions
    assert {(q.method_a, q.method_b) for q in questions} == {("impact", "cf_astar")}


def test_the_counterpart_may_come_from_another_run_folder(tmp_path: Path):
    a = bench_run(tmp_path / "a", methods=("impact",), scenes=SCENES[:1], seeds=(0,))
    b = bench_run(tmp_path / "b", methods=("cf_astar",), scenes=SCENES[:1], seeds=(0,))
    res = invoke("build", str(a), str(b), "--out", str(tmp_path / "study"))
    assert res.exit_code == 0, res.output
    (q,) = read_manifest(tmp_path / "study" / MANIFEST_NAME).questions
    assert Path(q.source_a).is_relative_to(a) and Path(q.source_b).is_relative_to(b)


def test_runs_without_videos_are_refused_and_nothing_is_written(tmp_path: Path):
    run = bench_run(tmp_path / "run", videos=False, scenes=SCENES[:1], seeds=(0,))
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, "no trial videos", "impact bench --videos")
    assert not (tmp_path / "study").exists()


def test_videos_that_make_no_pair_are_refused(tmp_path: Path):
    run = bench_run(tmp_path / "run", methods=("impact", "cf_rrt"), scenes=SCENES[:1])
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, "4 trial video(s), none in a pair")


def test_a_folder_without_results_is_refused(tmp_path: Path):
    (tmp_path / "empty").mkdir()
    one_error_line(
        invoke("build", str(tmp_path / "empty"), "--out", str(tmp_path / "s")), "no results"
    )
    one_error_line(invoke("build", str(tmp_path / "nope"), "--out", str(tmp_path / "s")), "no such")


def test_an_existing_study_is_never_overwritten(built_study: Path, tmp_path: Path):
    run = bench_run(tmp_path / "run", scenes=SCENES[:1], seeds=(0,))
    before = (built_study / MANIFEST_NAME).read_bytes()
    one_error_line(invoke("build", str(run), "--out", str(built_study)), "already holds a study")
    assert (built_study / MANIFEST_NAME).read_bytes() == before


def test_two_videos_of_one_trial_are_ambiguous(tmp_path: Path):
    a = bench_run(tmp_path / "a", scenes=SCENES[:1], seeds=(0,))
    b = bench_run(tmp_path / "b", scenes=SCENES[:1], seeds=(0,), config_hash="fedcba9876543210")
    res = invoke("build", str(a), str(b), "--out", str(tmp_path / "study"))
    one_error_line(res, "scene pitcher_mug seed 0: 2 videos of", "one configuration each")
    assert not (tmp_path / "study").exists()


def test_a_file_that_is_not_a_video_is_refused_and_copies_are_removed(tmp_path: Path):
    run = bench_run(tmp_path / "run", scenes=SCENES[:1], seeds=(0,))
    broken = study_video_path(run, trial_key("pitcher_mug", "rrt", 0))
    broken.write_bytes(b"not an mp4 at all")
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, str(broken), "not a video ffmpeg can copy")
    assert not (tmp_path / "study").exists()  # copies made before the bad file are removed


def frames_of(path: Path) -> int:
    return imageio_ffmpeg.count_frames_and_secs(str(path))[0]


def test_only_pairs_whose_trials_both_executed_are_built(tmp_path: Path):
    # impact seed 0 and cf_rrt seed 1 found no plan: their pairs are left out, and so is
    # rrt seed 1 though it executed; the copies are the executed trials' study videos.
    run = bench_run(
        tmp_path / "run",
        scenes=SCENES[:1],
        not_executed=frozenset({("pitcher_mug", "impact", 0), ("pitcher_mug", "cf_rrt", 1)}),
    )
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    assert res.exit_code == 0, res.output
    assert "2 question(s) (impact vs cf_astar: 1, rrt vs cf_rrt: 1)" in res.stdout
    assert res.stderr.strip().splitlines() == [
        "study: 2 pair(s) left out: a side's trial did not execute (no plan, the arm never moved)"
    ]
    questions = read_manifest(tmp_path / "study" / MANIFEST_NAME).questions
    assert sorted((q.method_a, q.seed) for q in questions) == [("impact", 1), ("rrt", 0)]
    for q in questions:
        assert frames_of(tmp_path / "study" / q.file_a) == trial_frames(q.scene, q.method_a, q.seed)
        assert frames_of(tmp_path / "study" / q.file_b) == trial_frames(q.scene, q.method_b, q.seed)


def test_pairs_none_of_which_executed_are_refused(tmp_path: Path):
    run = bench_run(
        tmp_path / "run",
        methods=("impact", "cf_astar"),
        scenes=SCENES[:1],
        seeds=(0,),
        not_executed=frozenset({("pitcher_mug", "cf_astar", 0)}),
    )
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, "none in a pair of trials that both executed (1 pair(s) did not)")
    assert not (tmp_path / "study").exists()


def test_the_copies_are_the_clean_study_videos_not_the_annotated_ones(built_study: Path):
    for q in read_manifest(built_study / MANIFEST_NAME).questions:
        for source, file in ((q.source_a, q.file_a), (q.source_b, q.file_b)):
            assert Path(source).parts[-3] == "study_videos"
            assert frames_of(built_study / file) > 1  # the annotated synthetic videos have 1


def test_a_run_with_annotated_videos_only_is_refused(tmp_path: Path):
    run = bench_run(tmp_path / "run", scenes=SCENES[:1], seeds=(0,), study_videos=False)
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, str(run), "no study_videos", "rerun `impact bench --videos`")
    assert not (tmp_path / "study").exists()


def test_the_same_run_folder_twice_is_refused(tmp_path: Path):
    run = bench_run(tmp_path / "run", scenes=SCENES[:1], seeds=(0,))
    res = invoke("build", str(run), str(tmp_path / "." / "run"), "--out", str(tmp_path / "s"))
    one_error_line(res, f"the run folder {tmp_path / '.' / 'run'} is given twice")
    assert not (tmp_path / "s").exists()


def test_one_source_video_has_one_opaque_group_in_every_question(tmp_path: Path):
    methods = ("impact", "impact_replan", "impact_descend", "cf_astar", "rrt", "cf_rrt")
    run = bench_run(tmp_path / "run", methods=methods, scenes=SCENES[:1])
    build = invoke("build", str(run), "--out", str(tmp_path / "study"))
    assert build.exit_code == 0, build.output
    manifest = read_manifest(tmp_path / "study" / MANIFEST_NAME)
    questions = manifest.questions
    assert len(questions) == 8  # 4 provider methods x 2 seeds
    group_of: dict[str, set[str]] = {}
    for q in questions:
        group_of.setdefault(q.source_a, set()).add(q.group_a)
        group_of.setdefault(q.source_b, set()).add(q.group_b)
    assert all(len(g) == 1 for g in group_of.values())  # one group per source video
    groups = [next(iter(g)) for g in group_of.values()]
    assert len(set(groups)) == len(groups) == 4 * 2 + 2 * 2  # distinct sources, distinct ids
    shared = [q for q in questions if q.method_b == "cf_astar" and q.seed == 0]
    assert len(shared) == 3 and len({q.group_b for q in shared}) == 1
    text = (tmp_path / "study" / MANIFEST_NAME).read_text()
    for g in groups:  # opaque: random, not derived from a method or scene name
        assert re.fullmatch(r"[0-9a-f]{16}", g) and not method_id_in(g.encode())
    again = invoke("build", str(run), "--out", str(tmp_path / "study2"))
    assert again.exit_code == 0, again.output
    assert not set(groups) & {
        g for q in read_manifest(tmp_path / "study2" / MANIFEST_NAME).questions for g in q.groups
    }
    assert text.count(shared[0].group_b) == 3


def test_both_copies_of_a_question_have_the_same_mtime(built_study: Path):
    manifest = read_manifest(built_study / MANIFEST_NAME)
    mtimes = {
        (built_study / f).stat().st_mtime for q in manifest.questions for f in (q.file_a, q.file_b)
    }
    assert len(mtimes) == 1  # every copy: the manifest's creation time
    (mtime,) = mtimes
    assert abs(mtime - datetime.fromisoformat(manifest.created_at).timestamp()) < 1e-3


def test_manifest_is_json_with_no_extra_keys(built_study: Path):
    data = json.loads((built_study / MANIFEST_NAME).read_text())
    assert set(data) == {"format", "created_at", "runs", "questions"}
