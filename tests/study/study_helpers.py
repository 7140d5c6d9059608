"""Study test helpers: tiny bench runs with synthetic videos (a solid colour per method, so a
browser test can tell which method's video it sees; a length per trial, so a test can tell
which trial a copy came from), a live server, the command line."""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx
import numpy as np
import typer
from typer.testing import CliRunner

from impact.eval.artifacts import artifact_path
from impact.eval.methods import METHODS, CostSource
from impact.eval.result import TrialEnd, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey
from impact.study.app import StudySettings, create_app
from impact.study.build import study_video_path
from impact.study.commands import register
from impact.study.manifest import Study, open_study
from impact.study.server import ServerThread
from impact.study.store import AnswerStore

TOKEN = "test-token-0123456789abcdef"
COLOURS = {  # RGB of each method's synthetic video
    "impact": (220, 30, 30),
    "cf_astar": (30, 200, 30),
    "rrt": (30, 30, 220),
    "cf_rrt": (230, 220, 30),
    "rrtstar": (200, 30, 200),
    "impact_replan": (230, 120, 30),
    "impact_descend": (30, 200, 220),
}
SCENES = ("pitcher_mug", "walled_cup")
SEEDS = (0, 1)
PAIRED = ("impact", "cf_astar", "rrt", "cf_rrt")  # 2 pairs x 2 scenes x 2 seeds: 8 questions
FPS, FRAMES, SIZE = 10, 30, (64, 48)  # videos of about 3 s


def trial_frames(scene: str, method: str, seed: int) -> int:
    """The synthetic study video's length of one trial [frames]: one per trial."""
    index = (SCENES.index(scene) * len(COLOURS) + list(COLOURS).index(method)) * 4 + seed
    return FRAMES + index


def write_video(path: Path, rgb: tuple[int, int, int], frames: int = FRAMES, title: str = ""):
    """A tiny H.264 MP4 of one solid colour (imageio-ffmpeg's ffmpeg, yuv420p)."""
    import imageio_ffmpeg

    path.parent.mkdir(parents=True, exist_ok=True)
    extra = ["-metadata", f"title={title}"] if title else []
    writer = imageio_ffmpeg.write_frames(
        str(path),
        SIZE,
        fps=FPS,
        codec="libx264",
        pix_fmt_out="yuv420p",
        output_params=extra,
        macro_block_size=16,
    )
    writer.send(None)
    frame = np.empty((SIZE[1], SIZE[0], 3), np.uint8)
    frame[...] = rgb
    for _ in range(frames):
        writer.send(frame)
    writer.close()
    return path


def trial_key(scene: str, method: str, seed: int, h: str = "0123456789abcdef") -> TrialKey:
    costs = "offline" if METHODS[method].costs is CostSource.PROVIDER else ""
    return TrialKey(scene, method, seed, costs, h)


def bench_run(
    folder: Path,
    methods=PAIRED,
    scenes=SCENES,
    seeds=SEEDS,
    videos: bool = True,
    title: str = "",
    config_hash: str = "0123456789abcdef",
    study_videos: bool = True,
    not_executed: frozenset[tuple[str, str, int]] = frozenset(),
) -> Path:
    """A bench run folder: results.sqlite rows and, per row unless `videos=False`, an
    annotated video ("videos", one frame) and a clean study video ("study_videos", unless
    `study_videos=False`; `trial_frames` long). The trials in `not_executed` (scene,
    method, seed) found no plan (execution_duration_s 0); the others executed."""
    folder.mkdir(parents=True, exist_ok=True)
    with ResultStore(folder / DB_NAME) as store:
        for scene in scenes:
            for method in methods:
                for seed in seeds:
                    key = trial_key(scene, method, seed, config_hash)
                    moved = (scene, method, seed) not in not_executed
                    result = TrialResult(
                        scene=scene,
                        method=method,
                        seed=seed,
                        costs=key.costs,
                        status="found" if moved else "no_plan",
                        ended=TrialEnd.REACHED if moved else TrialEnd.NO_PLAN,
                        reach_target=moved,
                        execution_duration_s=1.5 if moved else 0.0,
                    )
                    store.add(key, result, git_revision="test", versions={})
                    if videos:
                        path = artifact_path(folder, "videos", key)
                        write_video(path, COLOURS[method], frames=1, title=title or method)
                    if videos and study_videos:
                        write_video(
                            study_video_path(folder, key),
                            COLOURS[method],
                            frames=trial_frames(scene, method, seed),
                            title=title or method,
                        )
    return folder


@dataclass
class Live:
    url: str
    study: Study
    store: AnswerStore


@contextmanager
def live_server(folder: Path, questions: int = 20, **settings) -> Iterator[Live]:
    """The study website of `folder` on 127.0.0.1 (a free port), in a thread."""
    study = open_study(folder)
    store = AnswerStore(study.answers_path)
    app = create_app(study, store, TOKEN, StudySettings(questions=questions, **settings))
    try:
        with ServerThread(app) as server:
            yield Live(server.url, study, store)
    finally:
        store.close()


def invoke(*args: str):
    """`impact study ...` in process (typer's CliRunner)."""
    app = typer.Typer()
    register(app)
    app.callback()(lambda: None)
    return CliRunner().invoke(app, ["study", *args])


def one_error_line(res, *fragments: str) -> str:
    """The single `error: ...` line of a failed command, holding every fragment."""
    assert res.exit_code == 2, res.output
    assert isinstance(res.exception, SystemExit), res.exception  # no traceback
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


QUESTION_ID = re.compile(r'name="question" value="([0-9a-f]{16})"')
VIDEO_SRC = re.compile(r'id="video-(left|right)" src="/video/([0-9a-f]{32})"')


@dataclass(frozen=True)
class Shown:
    """A question page as a participant got it."""

    question: str
    left_video: str
    right_video: str
    html: str


def shown(html: str) -> Shown:
    (question,) = QUESTION_ID.findall(html)
    videos = dict(VIDEO_SRC.findall(html))
    return Shown(question, videos["left"], videos["right"], html)


def participant(url: str) -> httpx.Client:
    """A browser-like HTTP client of the study at `url` (its own cookie jar)."""
    return httpx.Client(base_url=url, follow_redirects=False, timeout=30.0)


def start(client: httpx.Client) -> str:
    """Join the study; the participant id (the cookie)."""
    r = client.post("/start")
    assert r.status_code == 303 and r.headers["location"] == "/question", r.text
    return client.cookies["study_participant"]


def next_question(client: httpx.Client) -> Shown | None:
    """The question the server shows now; None once it sends the participant to /thanks."""
    r = client.get("/question")
    if r.status_code == 303:
        assert r.headers["location"] == "/thanks"
        return None
    assert r.status_code == 200, r.text
    return shown(r.text)


def answer(client: httpx.Client, question: str, choice: str, **extra) -> httpx.Response:
    return client.post("/answer", data={"question": question, "choice": choice, **extra})
