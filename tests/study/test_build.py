"""`impact study build`: the paper's pairs, opaque copies without metadata, bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path

from study_helpers import SCENES, SEEDS, bench_run, invoke, one_error_line, trial_key

from impact.eval.artifacts import artifact_path
from impact.eval.methods import COLLISION_FREE_COUNTERPART, METHODS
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
    broken = artifact_path(run, "videos", trial_key("pitcher_mug", "rrt", 0))
    broken.write_bytes(b"not an mp4 at all")
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    one_error_line(res, str(broken), "not a video ffmpeg can copy")
    assert not (tmp_path / "study").exists()  # copies made before the bad file are removed


def test_manifest_is_json_with_no_extra_keys(built_study: Path):
    data = json.loads((built_study / MANIFEST_NAME).read_text())
    assert set(data) == {"format", "created_at", "runs", "questions"}
