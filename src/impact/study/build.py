"""`impact study build`: pair trial videos into questions and copy them under opaque names.

For each scene and seed, each method with provider costs (`COLLISION_FREE_COUNTERPART`'s
keys) is paired with its collision-free counterpart, the paper's pairs (Sec. V-E). Only
trials that executed are paired (`execution_duration_s > 0`: a plan was found and the arm
moved), on both sides; pairs where a side did not are counted and left out. The videos are
the bench runs' clean study videos (`impact bench --videos`,
`artifact_path(run, "study_videos", key)`: only the clock, no planned path or touch
outlines, which would mark the provider-cost side); a run that has only the annotated
"videos" is refused. Each question gets its own two copies, named
`videos/<secrets.token_hex(16)>.mp4`, so a counterpart shared by several questions is not
recognisable by its name; the manifest gives each distinct source video a random group id,
so the website never shows one participant the same trial twice. Copies are remuxed by
imageio-ffmpeg's ffmpeg without any metadata (a title naming the method would reach the
browser) and with the index first, so a browser starts playing before the whole file loads;
the two copies of a question are made in random order and every copy gets the same mtime
(the manifest's creation time), so neither Last-Modified nor ETag tells the sides apart.
"""

from __future__ import annotations

import os
import secrets
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from impact.errors import InputError
from impact.eval.artifacts import artifact_path
from impact.eval.methods import COLLISION_FREE_COUNTERPART
from impact.eval.store import DB_NAME, ResultStore, TrialKey, utc_now
from impact.outputs import output_dir, write_atomically
from impact.study.manifest import (
    ANSWERS_NAME,
    FORMAT,
    MANIFEST_NAME,
    VIDEOS_DIR,
    Manifest,
    Question,
)

REMUX_TIMEOUT_S = 120.0


@dataclass(frozen=True)
class TrialVideo:
    """A stored trial of a bench run folder that has its video."""

    run: Path
    key: TrialKey
    video: Path
    executed: bool = True  # the stored result's execution_duration_s > 0 (the arm moved)


@dataclass(frozen=True)
class BuildResult:
    """What `study build` wrote."""

    manifest: Path
    questions: int
    per_pair: dict[tuple[str, str], int]  # (method A, method B) -> questions
    unpaired: list[TrialVideo] = field(default_factory=list)  # no counterpart video
    not_executed: int = 0  # pairs left out: a side's trial did not execute


STUDY_VIDEOS = "study_videos"  # the artifact kind of the clean videos (only the clock)


def study_video_path(run: Path, key: TrialKey) -> Path:
    """The clean study video of one trial: `artifact_path(run, "study_videos", key)`."""
    return artifact_path(run, STUDY_VIDEOS, key)


def _has_file(path: Path) -> bool:
    return path.is_file() and path.stat().st_size > 0


def trial_videos(runs: Sequence[Path]) -> list[TrialVideo]:
    """Every stored trial of the run folders whose study video exists, in key order.

    InputError for a run folder given twice, and for a run with annotated videos but no
    study videos (made by an `impact bench --videos` older than the study videos)."""
    out: list[TrialVideo] = []
    seen: set[Path] = set()
    for run in runs:
        run = Path(run)
        if not run.is_dir():
            raise InputError(f"{run}: no such bench run folder")
        if run.resolve() in seen:
            raise InputError(f"the run folder {run} is given twice")
        seen.add(run.resolve())
        with ResultStore(run / DB_NAME, readonly=True) as store:
            trials = store.trials()
        found: list[TrialVideo] = []
        annotated = 0
        for t in trials:
            video = study_video_path(run, t.key)
            if _has_file(video):
                executed = t.result.execution_duration_s > 0
                found.append(TrialVideo(run, t.key, video, executed))
            elif _has_file(artifact_path(run, "videos", t.key)):
                annotated += 1
        if annotated and not found:
            raise InputError(
                f"{run}: {annotated} annotated video(s) but no {STUDY_VIDEOS} (clean videos "
                "for the study); rerun `impact bench --videos` with this version of impact"
            )
        out.extend(found)
    return out


def pair_videos(
    videos: Sequence[TrialVideo],
) -> tuple[list[tuple[TrialVideo, TrialVideo]], list[TrialVideo], int]:
    """(provider-cost video, counterpart video) pairs, provider-cost videos left unpaired,
    and how many pairs were left out because a side's trial did not execute.

    The counterpart is the collision-free method's video of the same scene and seed, from
    the same run folder when it has one. Two videos for one (scene, method, seed, costs)
    make the pairing ambiguous: InputError.
    """
    by_trial: dict[tuple[str, str, int, str], list[TrialVideo]] = {}
    for v in videos:
        by_trial.setdefault((v.key.scene, v.key.method, v.key.seed, v.key.costs), []).append(v)
    pairs: list[tuple[TrialVideo, TrialVideo]] = []
    unpaired: list[TrialVideo] = []
    not_executed = 0
    for (scene, method, seed, costs), found in sorted(by_trial.items()):
        counterpart = COLLISION_FREE_COUNTERPART.get(method)
        if counterpart is None:
            continue
        (a,) = _one(found, f"{method} ({costs})", scene, seed)
        candidates = by_trial.get((scene, counterpart, seed, ""), [])
        same_run = [c for c in candidates if c.run == a.run]
        if not candidates:
            unpaired.append(a)
            continue
        (b,) = _one(same_run or candidates, counterpart, scene, seed)
        if a.executed and b.executed:
            pairs.append((a, b))
        else:
            not_executed += 1
    return pairs, unpaired, not_executed


def _one(found: list[TrialVideo], what: str, scene: str, seed: int) -> list[TrialVideo]:
    if len(found) > 1:
        where = "; ".join(f"{v.video} (config {v.key.config_hash[:8]})" for v in found[:2])
        raise InputError(
            f"scene {scene} seed {seed}: {len(found)} videos of {what}: {where}; give run "
            "folders that hold one configuration each"
        )
    return found


def check_study_out(out: Path) -> Path:
    """`out` as a new study folder: created when missing; one that holds a study is refused
    (its answers would no longer match its questions)."""
    out = output_dir(out, "--out")
    for name in (MANIFEST_NAME, ANSWERS_NAME):
        if (out / name).exists():
            raise InputError(f"--out {out}: already holds a study ({name}); choose a new folder")
    videos = out / VIDEOS_DIR
    if videos.exists() and any(videos.iterdir()):
        raise InputError(f"--out {out}: {videos} already holds files; choose a new folder")
    return out


def build_study(runs: Sequence[Path], out: Path) -> BuildResult:
    """Pair the runs' videos, copy them into `out` under opaque names, write the manifest."""
    if not runs:
        raise InputError("give at least one bench run folder")
    videos = trial_videos(runs)
    pairs, unpaired, not_executed = pair_videos(videos)
    if not pairs:
        names = ", ".join(str(r) for r in runs)
        found = f"{len(videos)} trial video(s), none in a pair" if videos else "no trial videos"
        if not_executed:
            found += f" of trials that both executed ({not_executed} pair(s) did not)"
        raise InputError(
            f"{names}: {found}; run `impact bench --videos` with a method and its "
            "collision-free counterpart (e.g. impact and cf_astar)"
        )
    created = [p for p in (Path(out), Path(out) / VIDEOS_DIR) if not p.exists()]
    out = check_study_out(out)
    (out / VIDEOS_DIR).mkdir(exist_ok=True)
    written: list[Path] = []
    created_at = utc_now()
    mtime = datetime.fromisoformat(created_at).timestamp()
    groups: dict[Path, str] = {}  # source video -> its random group id
    try:
        questions = [_question(a, b, out, written, groups, mtime) for a, b in pairs]
        manifest = Manifest(
            format=FORMAT,
            created_at=created_at,
            runs=[str(Path(r).resolve()) for r in runs],
            questions=questions,
        )
        text = manifest.model_dump_json(indent=1)
        path = write_atomically(out / MANIFEST_NAME, lambda p: p.write_text(text + "\n"))
    except BaseException:
        for p in written:
            p.unlink(missing_ok=True)
        for folder in reversed(created):  # only the folders this build made, if still empty
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        raise
    per_pair: dict[tuple[str, str], int] = {}
    for q in questions:
        per_pair[q.method_a, q.method_b] = per_pair.get((q.method_a, q.method_b), 0) + 1
    return BuildResult(path, len(questions), per_pair, unpaired, not_executed)


def _question(
    a: TrialVideo,
    b: TrialVideo,
    out: Path,
    written: list[Path],
    groups: dict[Path, str],
    mtime: float,
) -> Question:
    files = {id(v): f"{VIDEOS_DIR}/{secrets.token_hex(16)}.mp4" for v in (a, b)}
    order = [a, b]
    if secrets.randbelow(2):
        order.reverse()  # copy in random order: nothing on disk says which was first
    for v in order:
        file = out / files[id(v)]
        written.append(file)
        remux_without_metadata(v.video, file)
        os.utime(file, (mtime, mtime))
    for v in (a, b):
        groups.setdefault(v.video.resolve(), secrets.token_hex(8))
    return Question(
        id=secrets.token_hex(8),
        scene=a.key.scene,
        seed=a.key.seed,
        costs=a.key.costs,
        method_a=a.key.method,
        method_b=b.key.method,
        file_a=files[id(a)],
        file_b=files[id(b)],
        group_a=groups[a.video.resolve()],
        group_b=groups[b.video.resolve()],
        source_a=str(a.video.resolve()),
        source_b=str(b.video.resolve()),
    )


def remux_without_metadata(source: Path, target: Path) -> None:
    """Copy the video stream of `source` into a new MP4 `target`: no re-encoding, no
    metadata, no chapters, the index ('moov') first. InputError when ffmpeg cannot read it."""
    import imageio_ffmpeg

    command = [
        imageio_ffmpeg.get_ffmpeg_exe(),
        *("-nostdin", "-v", "error", "-n", "-i", str(source)),
        *("-map", "0:v:0", "-c", "copy", "-map_metadata", "-1", "-map_chapters", "-1"),
        *("-fflags", "+bitexact", "-flags:v", "+bitexact", "-movflags", "+faststart"),
        *("-f", "mp4", str(target)),
    ]
    try:
        done = subprocess.run(
            command, capture_output=True, text=True, timeout=REMUX_TIMEOUT_S, check=False
        )
    except subprocess.TimeoutExpired:
        raise InputError(f"{source}: ffmpeg took over {REMUX_TIMEOUT_S:g} s to copy it") from None
    if done.returncode != 0:
        reason = (done.stderr.strip().splitlines() or ["unknown error"])[-1]
        raise InputError(f"{source}: not a video ffmpeg can copy ({reason})")
