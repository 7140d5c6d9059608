"""Where a bench run keeps each trial's pictures: RUN_DIR/videos/... and RUN_DIR/figures/...

One path per stored row (its TrialKey), so a figure or video always belongs to the row it
shows. The layout is `RUN_DIR/KIND/SCENE/METHOD[__COSTS]__sSEED__HASH8.EXT`: the scene,
the method id, the requested cost provider (a file-name slug; absent for methods that take
none), the seed and the first 8 digits of the config hash. The user-study website copies
videos under opaque names, so these names never reach a participant.

Also the trial functions that write those pictures (`PictureTrial`): the bench's
(`BenchPictures`) and one trial's at given paths (`FilesTrial`, `impact plan`, `render`).
Pictures change no metric: they are not part of the config hash, and a resumed bench does
not run a stored trial again to add its pictures.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from impact.eval.result import TrialRequest, TrialResult
from impact.eval.store import TrialKey

# videos: the front camera with the planned path and touch outlines drawn (for debugging);
# study_videos: the same frames with nothing but the clock, for the blind user study (the
# overlays would mark the methods that plan pushes); figures: the per-trial PNG.
ArtifactKind = Literal["videos", "study_videos", "figures"]
SUFFIX: dict[str, str] = {"videos": ".mp4", "study_videos": ".mp4", "figures": ".png"}


def slug(text: str) -> str:
    """`text` as a file-name part: runs of other characters become one '-'."""
    return re.sub(r"[^A-Za-z0-9_.]+", "-", text).strip("-.") or "-"


def artifact_path(run_dir: Path, kind: ArtifactKind, key: TrialKey) -> Path:
    """The file of one trial's video or figure in a bench run folder."""
    if kind not in SUFFIX:
        raise ValueError(f"artifact kind {kind!r}: expected one of {', '.join(SUFFIX)}")
    costs = f"__{slug(key.costs)}" if key.costs else ""
    name = f"{key.method}{costs}__s{key.seed}__{key.config_hash[:8]}{SUFFIX[kind]}"
    return Path(run_dir) / kind / slug(key.scene) / name


@dataclass(frozen=True)
class TrialFiles:
    """The pictures one trial writes (None: not wanted). Each is written under a partial
    name and renamed onto its path when complete (`viz/publish.py`)."""

    video: Path | None = None  # H.264 MP4 of the front camera (`viz/video.py`)
    figure: Path | None = None  # PNG (`viz/trial_figure.py`)
    study_video: Path | None = None  # the same frames without overlays (needs `video`)
    video_size: tuple[int, int] | None = None  # width, height [px]; None: VIDEO_SIZE

    def paths(self) -> tuple[Path, ...]:
        return tuple(p for p in (self.video, self.figure, self.study_video) if p is not None)


class PictureTrial:
    """A trial function for `run_trial_limited` and the executors: `run_trial` that also
    writes the request's pictures (`files_for`). Picklable (a pool ships it to workers).

    `abandoned(request)` removes what a child killed mid-trial left under the partial
    names; `run_trial_limited` calls it after a kill or a crash.
    """

    def files_for(self, request: TrialRequest) -> TrialFiles:
        raise NotImplementedError

    def __call__(self, request: TrialRequest) -> TrialResult:
        from impact.eval.trial import run_trial

        return run_trial(request, self.files_for(request))

    def abandoned(self, request: TrialRequest) -> None:
        from impact.viz.publish import discard

        for path in self.files_for(request).paths():
            discard(path)


@dataclass(frozen=True)
class FilesTrial(PictureTrial):
    """One trial's pictures at given paths (`impact plan --video/--figure`, `impact render`)."""

    files: TrialFiles

    def files_for(self, request: TrialRequest) -> TrialFiles:
        return self.files


@dataclass(frozen=True)
class BenchPictures(PictureTrial):
    """A bench run's pictures at `artifact_path(run_dir, kind, key)` for every trial.

    keys: (request.scene, request.method) -> (scene name, requested costs, config hash),
    the rest of the trial's TrialKey (its seed is the request's).
    """

    run_dir: Path
    videos: bool
    figures: bool
    keys: dict[tuple[str, str], tuple[str, str, str]]

    def key_of(self, request: TrialRequest) -> TrialKey:
        scene, costs, digest = self.keys[request.scene, request.method]
        return TrialKey(scene, request.method, request.seed, costs, digest)

    def files_for(self, request: TrialRequest) -> TrialFiles:
        key = self.key_of(request)
        return TrialFiles(
            video=artifact_path(self.run_dir, "videos", key) if self.videos else None,
            figure=artifact_path(self.run_dir, "figures", key) if self.figures else None,
            study_video=artifact_path(self.run_dir, "study_videos", key) if self.videos else None,
        )


@dataclass(frozen=True)
class SideBySide:
    """What `render_side_by_side` did: each trial's result, and the file's frame count."""

    results: tuple[TrialResult, TrialResult]
    frames: int  # 0 when a trial wrote no video (an error or its time limit)
    out: Path


def render_side_by_side(
    requests: tuple[TrialRequest, TrialRequest], out: Path, time_limit_s: float
) -> SideBySide:
    """Run two trials (each in a child under the wall-clock limit, one after the other),
    record each, and put their videos side by side in `out`, labelled with their methods
    (`viz/side_by_side.py`). `out` is written only when both trials wrote their video."""
    import tempfile

    from impact.eval.deadline import run_trial_limited
    from impact.sim.recording import VIDEO_FPS
    from impact.viz.side_by_side import side_by_side

    out = Path(out)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=".impact-render-") as tmp:
        videos = (Path(tmp) / "left.mp4", Path(tmp) / "right.mp4")
        results = tuple(
            run_trial_limited(r, time_limit_s, FilesTrial(TrialFiles(video=v)))
            for r, v in zip(requests, videos, strict=True)
        )
        if not all(v.is_file() for v in videos):
            return SideBySide(results, 0, out)  # type: ignore[arg-type]
        labels = (requests[0].method, requests[1].method)
        frames = side_by_side(videos[0], videos[1], labels, out, VIDEO_FPS)
    return SideBySide(results, frames, out)  # type: ignore[arg-type]
