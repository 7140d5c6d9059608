"""The study manifest: which question shows which two videos. Server-side only, never served.

`STUDY_DIR/manifest.json` lists the questions; each names its scene, seed, the two methods
(A: the method with provider costs, B: its collision-free counterpart), their video files
`videos/<32 hex digits>.mp4`, and each side's group: a random id per distinct source video
(one counterpart trial can be the B side of several questions), so the website gives a
participant at most one question per source video. A video's id (its file name's stem) is
the only thing a participant's browser ever sees of it.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from impact.errors import InputError

MANIFEST_NAME = "manifest.json"
ANSWERS_NAME = "answers.sqlite"
VIDEOS_DIR = "videos"
FORMAT = 2  # 2: questions carry group_a and group_b
VIDEO_ID = re.compile(r"[0-9a-f]{32}")  # secrets.token_hex(16)
QUESTION_ID = re.compile(r"[0-9a-f]{16}")  # secrets.token_hex(8)
GROUP_ID = re.compile(r"[0-9a-f]{16}")  # secrets.token_hex(8), one per source video
VIDEO_FILE = re.compile(rf"{VIDEOS_DIR}/(?P<id>[0-9a-f]{{32}})\.mp4")


class Question(BaseModel):
    """One video pair: the same scene and seed planned by method A and by method B."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(pattern=QUESTION_ID.pattern)
    scene: str
    seed: int = Field(ge=0)
    costs: str  # the cost provider method A used (B takes none)
    method_a: str  # with provider costs (left of the Fig. 9 bar)
    method_b: str  # its collision-free counterpart (right of the bar)
    file_a: str  # videos/<id>.mp4, relative to the study folder
    file_b: str
    group_a: str = Field(pattern=GROUP_ID.pattern)  # the source video's group (opaque)
    group_b: str = Field(pattern=GROUP_ID.pattern)
    source_a: str  # the bench run's video it was copied from (provenance)
    source_b: str

    @field_validator("file_a", "file_b")
    @classmethod
    def _opaque_file(cls, value: str) -> str:
        if not VIDEO_FILE.fullmatch(value):
            raise ValueError(f"expected {VIDEOS_DIR}/<32 hex digits>.mp4, got {value!r}")
        return value

    @property
    def groups(self) -> tuple[str, str]:
        return self.group_a, self.group_b

    @property
    def video_a(self) -> str:
        return video_id(self.file_a)

    @property
    def video_b(self) -> str:
        return video_id(self.file_b)


class Manifest(BaseModel):
    """The questions of a study, and the bench runs they came from."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    format: int
    created_at: str  # ISO 8601 UTC
    runs: list[str]  # the bench run folders, as given to `study build`
    questions: list[Question]


def video_id(file: str) -> str:
    match = VIDEO_FILE.fullmatch(file)
    if match is None:
        raise ValueError(f"not a study video file: {file!r}")
    return match["id"]


@dataclass(frozen=True)
class Study:
    """A study folder checked for serving: every question's two videos exist."""

    folder: Path
    manifest: Manifest
    questions: dict[str, Question]  # by question id
    videos: dict[str, Path]  # video id -> its file inside `folder`

    @property
    def answers_path(self) -> Path:
        return self.folder / ANSWERS_NAME


def open_study(folder: Path) -> Study:
    """Read and check STUDY_DIR for `study serve`; InputError (one line) on any problem."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: no such study folder (make one with `impact study build`)")
    path = folder / MANIFEST_NAME
    if not path.is_file():
        raise InputError(f"{folder}: no {MANIFEST_NAME} (make one with `impact study build`)")
    manifest = read_manifest(path)
    if not manifest.questions:
        raise InputError(f"{path}: no questions, so no videos to show")
    root = folder.resolve()
    videos: dict[str, Path] = {}
    questions: dict[str, Question] = {}
    missing: list[str] = []
    for q in manifest.questions:
        if q.id in questions:
            raise InputError(f"{path}: question id {q.id} appears twice")
        questions[q.id] = q
        for file in (q.file_a, q.file_b):
            vid = video_id(file)
            if vid in videos:
                raise InputError(f"{path}: video {file} is named by two questions")
            target = (root / file).resolve()
            if not target.is_relative_to(root / VIDEOS_DIR) or not target.is_file():
                missing.append(file)
            videos[vid] = target
    if missing:
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        raise InputError(
            f"{path}: names missing video files: {folder / missing[0]}{more} "
            f"(rebuild the study with `impact study build`)"
        )
    return Study(folder=folder, manifest=manifest, questions=questions, videos=videos)


def read_manifest(path: Path) -> Manifest:
    """The manifest file, validated strictly; InputError naming the file otherwise."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not a study manifest ({exc})") from None
    if isinstance(data, dict) and data.get("format") not in (None, FORMAT):
        raise InputError(
            f"{path}: manifest format {data.get('format')!r}, this impact reads {FORMAT}"
        )
    try:
        return Manifest.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "manifest"
        raise InputError(f"{path}: not a study manifest: {where}: {first['msg']}") from None
