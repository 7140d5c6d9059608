"""`impact study serve` on bad study folders (one line, exit 2, nothing created), and the
real command in a subprocess: it prints where it listens and the generated admin token."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
from pathlib import Path

import httpx
import pytest
from study_helpers import answer, invoke, next_question, one_error_line, participant, start

from impact.study.manifest import ANSWERS_NAME, MANIFEST_NAME

STUDY_CLI = (
    "import typer; from impact.study.commands import register; app = typer.Typer(); "
    "register(app); app.callback()(lambda: None); app()"
)


def edit_manifest(folder: Path, change) -> None:
    path = folder / MANIFEST_NAME
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def serve(folder: Path, *args: str):
    return invoke("serve", str(folder), "--port", "0", *args)


def test_a_missing_folder_or_manifest(tmp_path: Path):
    one_error_line(serve(tmp_path / "nope"), "no such study folder")
    (tmp_path / "empty").mkdir()
    one_error_line(serve(tmp_path / "empty"), "no manifest.json", "impact study build")
    assert list((tmp_path / "empty").iterdir()) == []


def test_a_folder_without_videos(study_dir: Path):
    for video in (study_dir / "videos").iterdir():
        video.unlink()
    one_error_line(serve(study_dir), "names missing video files", "and 15 more")
    assert not (study_dir / ANSWERS_NAME).exists()


def test_a_manifest_that_names_a_missing_file(study_dir: Path):
    victim = sorted((study_dir / "videos").iterdir())[3]
    victim.unlink()
    line = one_error_line(serve(study_dir), "names missing video files", victim.name)
    assert "more" not in line
    assert not (study_dir / ANSWERS_NAME).exists()


def test_a_manifest_without_questions(study_dir: Path):
    edit_manifest(study_dir, lambda d: d.update(questions=[]))
    one_error_line(serve(study_dir), "no questions, so no videos to show")


BAD_MANIFESTS = [
    (lambda d: d["questions"][0].update(file_a="videos/../../manifest.json"), "file_a"),
    (lambda d: d["questions"][0].update(file_a="/etc/passwd"), "file_a"),
    (lambda d: d["questions"][1].update(file_b=d["questions"][0]["file_a"]), "named by two"),
    (lambda d: d["questions"][1].update(id=d["questions"][0]["id"]), "appears twice"),
    (lambda d: d["questions"][0].update(id="../x"), "questions.0.id"),
    (lambda d: d.update(extra=1), "extra"),
    (lambda d: d.update(format=9), "manifest format 9"),
]


@pytest.mark.parametrize(("change", "fragment"), BAD_MANIFESTS)
def test_a_manifest_that_was_tampered_with(study_dir: Path, change, fragment: str):
    edit_manifest(study_dir, change)
    one_error_line(serve(study_dir), str(study_dir / MANIFEST_NAME), fragment)
    assert not (study_dir / ANSWERS_NAME).exists()


def test_a_manifest_that_is_not_json(study_dir: Path):
    (study_dir / MANIFEST_NAME).write_text("{not json")
    one_error_line(serve(study_dir), "not a study manifest")


def test_an_answers_file_that_is_not_sqlite_is_left_alone(study_dir: Path):
    (study_dir / ANSWERS_NAME).write_bytes(b"my notes, not a database" * 100)
    one_error_line(serve(study_dir), ANSWERS_NAME, "not an answers database")
    assert (study_dir / ANSWERS_NAME).read_bytes() == b"my notes, not a database" * 100


def test_a_short_admin_token(study_dir: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setenv("IMPACT_STUDY_TOKEN", "short")
    one_error_line(serve(study_dir), "IMPACT_STUDY_TOKEN: needs at least 16 characters")


def test_a_taken_port(study_dir: Path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        res = invoke("serve", str(study_dir), "--port", str(port))
    one_error_line(res, f"--port {port}: cannot listen")


def _start(study_dir: Path, env: dict[str, str]) -> tuple[subprocess.Popen, str, str]:
    proc = subprocess.Popen(
        [sys.executable, "-c", STUDY_CLI, "study", "serve", str(study_dir), "--port", "0"],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    first, second = proc.stderr.readline(), proc.stderr.readline()
    return proc, first, second


def _stop(proc: subprocess.Popen) -> str:
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    return err


def test_serve_prints_the_address_and_a_generated_token(study_dir: Path):
    env = {k: v for k, v in os.environ.items() if k != "IMPACT_STUDY_TOKEN"}
    proc, first, second = _start(study_dir, env)
    try:
        match = re.fullmatch(
            r"study: 8 question\(s\), 8 per participant, at (http://\S+)/\n", first
        )
        assert match, first + second
        url = match[1]
        token = re.fullmatch(rf"study: results at {re.escape(url)}/admin\?token=(\S+)\n", second)[1]
        assert len(token) >= 32
        assert httpx.get(url + "/").status_code == 200
        assert httpx.get(url + "/admin").status_code == 401
        assert httpx.get(url + "/admin", params={"token": token}).status_code == 200
    finally:
        err = _stop(proc)
    assert proc.returncode == 0, err
    assert "Traceback" not in err


def test_serve_takes_the_token_from_the_environment(study_dir: Path):
    token = "a-token-from-the-environment"
    proc, first, second = _start(study_dir, {**os.environ, "IMPACT_STUDY_TOKEN": token})
    try:
        assert second.endswith("/admin (token: IMPACT_STUDY_TOKEN)\n") and token not in second
        url = re.search(r"at (http://\S+)/\n", first)[1]
        csv = httpx.get(url + "/admin/answers.csv", headers={"x-study-token": token})
        assert csv.status_code == 200 and csv.text.startswith("participant,position,")
    finally:
        _stop(proc)


def test_a_killed_server_keeps_every_acknowledged_answer(study_dir: Path):
    proc, first, _ = _start(study_dir, {**os.environ, "IMPACT_STUDY_TOKEN": "x" * 16})
    try:
        url = re.search(r"at (http://\S+)/\n", first)[1]
        acknowledged = []
        for _ in range(3):
            client = participant(url)
            pid = start(client)
            for choice in ("left", "right", "undecided"):
                q = next_question(client)
                assert answer(client, q.question, choice).status_code == 303
                acknowledged.append((pid, q.question, choice))
    finally:
        proc.kill()  # SIGKILL: no shutdown, no checkpoint
        proc.communicate(timeout=20)
    db = sqlite3.connect(study_dir / ANSWERS_NAME)
    stored = db.execute("SELECT participant, question, choice FROM answers").fetchall()
    assert sorted(stored) == sorted(acknowledged)
