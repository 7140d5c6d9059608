"""Load on the study website: 50 concurrent participants, each answering every question.

Run: .venv/bin/python benchmarks/study_load.py [--participants 50] [--questions 20]
     [--think 1.0] [--seed 0] [--study STUDY_DIR] [--no-videos] [--json out.json]

Without --study, a synthetic study is built first (tiny solid-colour H.264 videos through
the real `study build`). The server is the real `study serve` command in its own process
on 127.0.0.1; the participants are threads here, each with its own HTTP client and cookie,
released together. Each one loads the welcome page, starts, and for every question loads the
page, fetches both videos (unless --no-videos), watches for a think time drawn uniformly
from 0.5-1.5 x --think seconds (a person takes 10 s or more; `--think 0` is a stress test in
which 50 clients send requests back to back), and answers. Prints the median and p95
latency of page loads (GET /, /question, /thanks), answers (POST /answer) and videos, the
answers lost (sent and acknowledged, but not in the CSV export), and the host's cores.
Targets (issue 13): median page latency < 50 ms, 0 answers lost.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np

from impact.eval.artifacts import artifact_path
from impact.eval.provenance import provenance
from impact.eval.result import TrialEnd, TrialResult
from impact.eval.store import DB_NAME, ResultStore, TrialKey
from impact.study.build import build_study

TOKEN = "load-benchmark-token-0123456789"
SERVE = (
    "import typer; from impact.study.commands import register; app = typer.Typer(); "
    "register(app); app.callback()(lambda: None); app()"
)
QUESTION = re.compile(r'name="question" value="([0-9a-f]{16})"')
VIDEO = re.compile(r'src="(/video/[0-9a-f]{32})"')
CHOICES = ("left", "right", "undecided")


def synthetic_study(root: Path, questions: int) -> Path:
    """A study of `questions` impact-vs-cf_astar pairs (one scene name per pair)."""
    import imageio_ffmpeg

    run = root / "run"
    with ResultStore(run / DB_NAME) as store:
        for i in range(questions):
            for method, costs, rgb in (("impact", "offline", 200), ("cf_astar", "", 60)):
                key = TrialKey(f"scene{i:03d}", method, 0, costs, "0123456789abcdef")
                result = TrialResult(
                    scene=key.scene,
                    method=method,
                    seed=0,
                    costs=costs,
                    status="found",
                    ended=TrialEnd.REACHED,
                    execution_duration_s=3.0,  # study build pairs only trials that moved
                )
                store.add(key, result, git_revision="bench", versions={})
                path = artifact_path(run, "study_videos", key)
                path.parent.mkdir(parents=True, exist_ok=True)
                writer = imageio_ffmpeg.write_frames(
                    str(path), (64, 48), fps=10, codec="libx264", pix_fmt_out="yuv420p"
                )
                writer.send(None)
                for _ in range(30):
                    writer.send(np.full((48, 64, 3), rgb, np.uint8))
                writer.close()
    build_study([run], root / "study")
    return root / "study"


class Participant(threading.Thread):
    """One participant's whole visit; latencies in seconds by kind."""

    def __init__(
        self,
        url: str,
        index: int,
        start: threading.Barrier,
        videos: bool,
        think_s: float,
        rng: np.random.Generator,
    ):
        super().__init__()
        self.url, self.index, self.start_together, self.videos = url, index, start, videos
        self.think_s, self.rng = think_s, rng
        self.latency: dict[str, list[float]] = {"page": [], "answer": [], "video": []}
        self.sent: list[tuple[str, str]] = []
        self.pid = ""
        self.error: BaseException | None = None

    def _timed(self, kind: str, client: httpx.Client, method: str, path: str, **kw):
        t0 = time.perf_counter()
        response = client.request(method, path, **kw)
        self.latency[kind].append(time.perf_counter() - t0)
        return response

    def run(self) -> None:
        try:
            with httpx.Client(base_url=self.url, timeout=60.0) as client:
                self.start_together.wait(timeout=60)
                self._timed("page", client, "GET", "/")
                client.post("/start", follow_redirects=False)
                self.pid = client.cookies["study_participant"]
                while True:
                    page = self._timed("page", client, "GET", "/question")
                    if page.status_code == 303:
                        self._timed("page", client, "GET", "/thanks")
                        return
                    (qid,) = QUESTION.findall(page.text)
                    if self.videos:
                        for src in VIDEO.findall(page.text):
                            self._timed("video", client, "GET", src)
                    if self.think_s > 0:
                        time.sleep(self.think_s * self.rng.uniform(0.5, 1.5))
                    choice = CHOICES[(self.index + len(self.sent)) % 3]
                    r = self._timed(
                        "answer",
                        client,
                        "POST",
                        "/answer",
                        data={"question": qid, "choice": choice},
                    )
                    if r.status_code != 303:
                        raise RuntimeError(f"answer refused: {r.status_code} {r.text}")
                    self.sent.append((qid, choice))
        except BaseException as exc:  # reported by main()
            self.error = exc


def _ms(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) * 1000 if values else float("nan")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=50)
    parser.add_argument("--questions", type=int, default=20, help="per participant")
    parser.add_argument("--think", type=float, default=1.0, help="mean seconds per question")
    parser.add_argument("--seed", type=int, default=0, help="seeds the think times")
    parser.add_argument("--study", type=Path, help="a built study folder (default: synthetic)")
    parser.add_argument("--no-videos", action="store_true", help="do not fetch the videos")
    parser.add_argument("--json")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="study-load-") as tmp:
        if args.study is None:
            study = synthetic_study(Path(tmp), args.questions)
        else:  # serve a copy: the benchmark's answers must not join a real study's
            import shutil

            study = Path(shutil.copytree(args.study, Path(tmp) / "study"))
            (study / "answers.sqlite").unlink(missing_ok=True)
        server = subprocess.Popen(
            [
                sys.executable,
                "-c",
                SERVE,
                "study",
                "serve",
                str(study),
                "--port",
                "0",
                "--questions",
                str(args.questions),
            ],
            stdin=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "IMPACT_STUDY_TOKEN": TOKEN},
        )
        try:
            line = server.stderr.readline()
            server.stderr.readline()
            url = re.search(r"at (http://\S+)/$", line.strip())
            if url is None:
                raise SystemExit(f"the server did not start: {line}{server.stderr.read()}")
            url = url[1]
            barrier = threading.Barrier(args.participants)
            people = [
                Participant(
                    url,
                    i,
                    barrier,
                    not args.no_videos,
                    args.think,
                    np.random.default_rng([args.seed, i]),
                )
                for i in range(args.participants)
            ]
            t0 = time.perf_counter()
            for p in people:
                p.start()
            for p in people:
                p.join()
            wall = time.perf_counter() - t0
            export = httpx.get(f"{url}/admin/answers.csv", headers={"x-study-token": TOKEN})
        finally:
            server.send_signal(signal.SIGINT)
            server.communicate(timeout=30)

    errors = [p.error for p in people if p.error is not None]
    stored = {
        (r["participant"], r["question"], r["choice"])
        for r in csv.DictReader(io.StringIO(export.text))
    }
    sent = {(p.pid, q, c) for p in people for q, c in p.sent}
    lost = len(sent - stored)
    lat = {k: [x for p in people for x in p.latency[k]] for k in ("page", "answer", "video")}
    print(
        f"{args.participants} participants x {args.questions} questions, think time "
        f"{args.think:g} s, in {wall:.1f} s; "
        f"{len(sent)} answers acknowledged, {len(stored)} stored, {lost} lost; "
        f"{len(errors)} participant(s) failed"
    )
    print(f"{'requests':8} {'count':>6} {'median ms':>10} {'p95 ms':>8} {'max ms':>8}")
    for kind, values in lat.items():
        if values:
            print(
                f"{kind:8} {len(values):6d} {statistics.median(values) * 1000:10.1f} "
                f"{_ms(values, 95):8.1f} {max(values) * 1000:8.1f}"
            )
    meta = provenance()
    print(f"cores: {meta['host']['cores']}, revision: {meta['git_revision']}")
    if errors:
        print(f"first failure: {errors[0]!r}", file=sys.stderr)
    if args.json:
        record = {
            "participants": args.participants,
            "questions": args.questions,
            "videos": not args.no_videos,
            "think_s": args.think,
            "seed": args.seed,
            "wall_s": wall,
            "answers_sent": len(sent),
            "answers_stored": len(stored),
            "answers_lost": lost,
            "failed_participants": len(errors),
            "latency_ms": {
                k: {"median": statistics.median(v) * 1000, "p95": _ms(v, 95)}
                for k, v in lat.items()
                if v
            },
            **meta,
        }
        Path(args.json).write_text(json.dumps(record, indent=2))
    return 1 if lost or errors else 0


if __name__ == "__main__":
    sys.exit(main())
