"""The study website over real HTTP on 127.0.0.1: the participant flow, what is stored,
bad input (4xx, nothing stored), path traversal, /admin, and 50 concurrent participants."""

from __future__ import annotations

import csv
import http.client
import io
import re
import sqlite3
import threading
from pathlib import Path

import httpx
import pytest
from study_helpers import (
    SCENES,
    TOKEN,
    Live,
    answer,
    bench_run,
    invoke,
    live_server,
    next_question,
    participant,
    start,
)

from impact.study.app import draw_assignments, questions_per_participant
from impact.study.manifest import open_study
from impact.study.store import ANSWER_COLUMNS


def method_of(live: Live, video: str) -> str:
    """Which method's video `video` is, from the manifest (the server-side truth)."""
    for q in live.study.questions.values():
        if video == q.video_a:
            return q.method_a
        if video == q.video_b:
            return q.method_b
    raise KeyError(video)


def test_a_participant_answers_every_question_and_the_sides_are_stored(live: Live):
    client = participant(live.url)
    assert "Start" in client.get("/").text
    pid = start(client)
    seen, choices = [], ["left", "right", "undecided"]
    while (q := next_question(client)) is not None:
        n = len(seen)
        assert f"Question {n + 1} of 8" in q.html and f'value="{n}" max="8"' in q.html
        assert answer(client, q.question, choices[n % 3]).status_code == 303
        seen.append(q)
    assert len(seen) == 8 and len({q.question for q in seen}) == 8  # every one, no repeat
    assert client.get("/").headers["location"] == "/thanks"
    assert "Your answers are saved. You answered 8 question(s)." in client.get("/thanks").text
    rows = live.store.answers()
    assert [r.question for r in rows] == [q.question for q in seen]
    for i, (r, q) in enumerate(zip(rows, seen, strict=True)):
        assert r.participant == pid and r.position == i
        assert r.left_method == method_of(live, q.left_video)
        assert r.right_method == method_of(live, q.right_video)
        assert {r.left_method, r.right_method} == {r.method_a, r.method_b}
        assert r.choice == choices[i % 3]
        assert r.chosen_method == {"left": r.left_method, "right": r.right_method}.get(r.choice)
        assert 0 <= r.seconds < 30 and r.client_seconds is None


def test_n_is_capped_and_sides_are_random(study_dir: Path):
    with live_server(study_dir, questions=3) as live:
        ids = [start(participant(live.url)) for _ in range(40)]
    with live_server(study_dir, questions=50) as live:
        client = participant(live.url)
        start(client)
        assert "Question 1 of 8" in client.get("/question").text
    rows = sqlite3.connect(study_dir / "answers.sqlite").execute(
        "SELECT participant, question, left_method = method_a FROM assignments"
    )
    per: dict[str, list[str]] = {}
    sides = set()
    for pid, question, a_left in rows:
        per.setdefault(pid, []).append(question)
        sides.add(a_left)
    assert all(len(per[p]) == 3 == len(set(per[p])) for p in ids)
    assert sides == {0, 1}  # both orders occur (all 120 alike: chance 2**-119)
    # Participant ids: 128 random bits each, in hex.
    assert all(re.fullmatch(r"[0-9a-f]{32}", p) for p in ids) and len(set(ids)) == 40


def test_a_reload_continues_where_the_participant_left_off(live: Live):
    client = participant(live.url)
    pid = start(client)
    first = next_question(client)
    served = live.store.next_question(pid, 1e12).served_at
    assert next_question(client).question == first.question  # a reload: the same question
    assert live.store.next_question(pid, 2e12).served_at == served  # first serve time kept
    answer(client, first.question, "left")
    second = next_question(client)
    # The same cookie in a new client (the browser came back): it goes on, no new draw.
    again = participant(live.url)
    again.cookies.set("study_participant", pid)
    assert "Continue (question 2 of 8)" in again.get("/").text
    assert again.post("/start").headers["location"] == "/question"
    assert next_question(again).question == second.question
    assert live.store.participant_count() == 1


def test_answering_twice_keeps_the_first_answer(live: Live):
    client = participant(live.url)
    start(client)
    q = next_question(client)
    assert answer(client, q.question, "left", client_seconds="4.5").status_code == 303
    assert answer(client, q.question, "right").status_code == 303
    (row,) = live.store.answers()
    assert row.choice == "left" and row.client_seconds == 4.5


def test_a_guessed_or_altered_participant_id_is_nobody(live: Live):
    client = participant(live.url)
    pid = start(client)
    q = next_question(client)
    other = participant(live.url)
    altered = pid[:-1] + ("0" if pid[-1] != "0" else "1")
    for forged in (altered, "0" * 32, "1", pid.upper()):
        other.cookies.set("study_participant", forged)
        assert other.get("/question").headers["location"] == "/"
        r = answer(other, q.question, "left")
        assert r.status_code == 403 and "no participant" in r.json()["detail"]
    assert live.store.answers() == []


FORGED = [
    ({"choice": "LEFT"}, 422, "choice 'LEFT': expected left, right or undecided"),
    ({"choice": "both"}, 422, "expected left, right or undecided"),
    ({"choice": "left\x00"}, 422, "expected left, right or undecided"),
    ({"choice": ""}, 422, "has no choice"),
    ({"question": ""}, 422, "has no question"),
    ({"question": "0123456789abcdef"}, 404, "unknown question"),
    ({"question": "../manifest.json"}, 404, "unknown question"),
    ({"client_seconds": "nan"}, 422, "client_seconds"),
    ({"client_seconds": "-1"}, 422, "client_seconds"),
    ({"client_seconds": "1e9"}, 422, "client_seconds"),
    ({"client_seconds": "soon"}, 422, "client_seconds"),
    ({"method": "impact"}, 422, "unknown field 'method'"),
]


@pytest.mark.parametrize(("change", "status", "message"), FORGED)
def test_forged_answers_are_refused_and_nothing_is_stored(live: Live, change, status, message):
    client = participant(live.url)
    start(client)
    q = next_question(client)
    form = {"question": q.question, "choice": "left", **change}
    r = client.post("/answer", data=form)
    assert r.status_code == status and message in r.json()["detail"]
    assert live.store.answers() == []


def test_questions_not_given_or_not_yet_shown_are_refused(study_dir: Path):
    with live_server(study_dir, questions=2) as live:
        client = participant(live.url)
        pid = start(client)
        first = next_question(client)
        drawn = _assignments(study_dir, pid)
        not_given = next(q for q in live.study.questions if q not in drawn)
        r = answer(client, not_given, "left")
        assert r.status_code == 403 and r.json()["detail"] == "this question was not given to you"
        later = next(q for q in drawn if q != first.question)
        r = answer(client, later, "left")
        assert r.status_code == 409 and "not been shown" in r.json()["detail"]
        r = httpx.post(f"{live.url}/answer", data={"question": first.question, "choice": "left"})
        assert r.status_code == 403  # no cookie
        assert live.store.answers() == []


def _assignments(study_dir: Path, pid: str) -> list[str]:
    db = sqlite3.connect(study_dir / "answers.sqlite")
    rows = db.execute(
        "SELECT question FROM assignments WHERE participant = ? ORDER BY position", (pid,)
    )
    return [r[0] for r in rows]


def test_bodies_over_the_limit_and_other_encodings_are_refused(live: Live):
    client = participant(live.url)
    start(client)
    q = next_question(client)
    pad = "x" * 5000
    r = client.post("/answer", data={"question": q.question, "choice": "left", "pad": pad})
    assert r.status_code == 413 and r.json()["detail"] == "request body over 4096 bytes"

    def chunks():  # no Content-Length: counted as it arrives
        yield f"question={q.question}&choice=left&pad=".encode()
        for _ in range(10):
            yield b"x" * 1000

    r = client.post(
        "/answer",
        content=chunks(),
        headers={"content-type": "application/x-www-form-urlencoded"},
    )
    assert r.status_code == 413
    r = client.post("/answer", json={"question": q.question, "choice": "left"})
    assert r.status_code == 415 and "x-www-form-urlencoded" in r.json()["detail"]
    r = client.post(
        "/answer",
        content=b"question=\xff\xfe&choice=left",  # not UTF-8
        headers={"content-type": "application/x-www-form-urlencoded"},
    )
    assert r.status_code == 400
    r = client.post("/start", content=b"x" * 5000)
    assert r.status_code == 413
    assert live.store.answers() == [] and live.store.participant_count() == 1


def raw_get(url: str, target: str) -> tuple[int, bytes]:
    """GET with the request target sent exactly as given (no client-side normalising)."""
    host, port = url.removeprefix("http://").split(":")
    conn = http.client.HTTPConnection(host, int(port), timeout=10)
    try:
        conn.putrequest("GET", target, skip_host=False, skip_accept_encoding=True)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


def test_no_file_outside_the_served_ids_is_reachable(live: Live, study_dir: Path):
    video = next(iter(live.study.videos))
    status, body = raw_get(live.url, f"/video/{video}")
    assert status == 200 and body[4:8] == b"ftyp"
    assert raw_get(live.url, "/static/study.js")[0] == 200
    manifest = (study_dir / "manifest.json").resolve()
    targets = [
        "/manifest.json",
        "/answers.sqlite",
        f"/videos/{video}.mp4",
        f"/video/{video}.mp4",
        f"/video/videos%2f{video}.mp4",
        "/video/../manifest.json",
        "/video/..%2fmanifest.json",
        "/video/%2e%2e%2fmanifest.json",
        "/video/%2e%2e/manifest.json",
        "/video/%252e%252e%252fmanifest.json",
        "/video/%25252e%25252e%25252fmanifest.json",
        "/video/..%5cmanifest.json",
        "/static/../manifest.json",
        "/static/%2e%2e%2fmanifest.json",
        "/static/%2e%2e%2f%2e%2e%2fstudy%2fapp.py",
        "/static/..%2f__init__.py",
        "/static/%252e%252e%252fapp.py",
        "/static/study.js/../../manifest.json",
        f"/video/{manifest}",
        f"/video/{str(manifest).replace('/', '%2f')}",
        f"/static/{manifest}",
        "/video//etc/passwd",
        "/video/%2fetc%2fpasswd",
        "/static/%2fetc%2fpasswd",
        "/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "//etc/passwd",
        "/etc/passwd",
        "http://127.0.0.1/../manifest.json",
    ]
    secrets_on_disk = [b"method_a", b"root:", b"SQLite format", b"import "]
    for target in targets:
        status, body = raw_get(live.url, target)
        assert 400 <= status < 500, (target, status)
        assert not any(s in body for s in secrets_on_disk), target


def test_admin_needs_the_token(live: Live):
    assert httpx.get(f"{live.url}/admin").status_code == 401
    assert httpx.get(f"{live.url}/admin/answers.csv").status_code == 401
    for kw in (
        {"params": {"token": "wrong"}},
        {"headers": {"x-study-token": TOKEN + "x"}},
        {"headers": {"authorization": "Bearer " + TOKEN[:-1]}},
    ):
        r = httpx.get(f"{live.url}/admin", **kw)
        assert r.status_code == 403 and r.json()["detail"] == "admin: wrong token"
        assert "svg" not in r.text
    for kw in (
        {"params": {"token": TOKEN}},
        {"headers": {"x-study-token": TOKEN}},
        {"headers": {"authorization": "Bearer " + TOKEN}},
    ):
        r = httpx.get(f"{live.url}/admin", **kw)
        assert r.status_code == 200 and "No answers yet." in r.text


def test_admin_shows_the_chart_and_every_answer_as_csv(live: Live):
    for choice in ("left", "right", "undecided"):
        client = participant(live.url)
        start(client)
        while (q := next_question(client)) is not None:
            answer(client, q.question, choice)
    r = httpx.get(f"{live.url}/admin", params={"token": TOKEN})
    assert "<svg" in r.text and "3 participant(s), 24 answer(s), 8 question(s)" in r.text
    rows = live.store.answers()
    pairs = {(r.method_a, r.method_b) for r in rows}
    assert pairs == {("impact", "cf_astar"), ("rrt", "cf_rrt")}
    for a, b in pairs:
        mine = [r for r in rows if (r.method_a, r.method_b) == (a, b)]
        n_a = sum(r.chosen_method == a for r in mine)
        n_b = sum(r.chosen_method == b for r in mine)
        cells = f"<td>{a}</td><td>{b}</td><td>offline</td><td>{n_a}</td><td>{n_b}</td><td>4</td>"
        assert cells in r.text
    csv_link = re.search(r'id="csv" href="([^"]+)"', r.text)[1].replace("&amp;", "&")
    got = httpx.get(live.url + csv_link)
    assert got.status_code == 200 and got.headers["content-type"].startswith("text/csv")
    table = list(csv.reader(io.StringIO(got.text)))
    assert tuple(table[0]) == ANSWER_COLUMNS and len(table) == 25
    col = {c: i for i, c in enumerate(ANSWER_COLUMNS)}
    for line, row in zip(table[1:], rows, strict=True):
        assert line[col["question"]] == row.question
        assert line[col["left_method"]] == row.left_method
        assert line[col["choice"]] == row.choice
        assert line[col["chosen_method"]] == (row.chosen_method or "")


def test_every_response_carries_the_same_origin_policy(live: Live):
    for path in ("/", "/nope", "/static/study.css", "/admin"):
        r = httpx.get(live.url + path)
        policy = r.headers["content-security-policy"]
        assert "default-src 'none'" in policy and "script-src 'self'" in policy, path
        assert r.headers["x-content-type-options"] == "nosniff"


def test_videos_are_served_in_ranges(live: Live):
    video = next(iter(live.study.videos))
    r = httpx.get(f"{live.url}/video/{video}", headers={"range": "bytes=0-99"})
    assert r.status_code == 206 and len(r.content) == 100
    assert "content-disposition" not in r.headers  # no file name


PARTICIPANTS = 50


def test_fifty_concurrent_participants_lose_no_answer(live: Live):
    choices = ("left", "right", "undecided")
    barrier = threading.Barrier(PARTICIPANTS)
    sent: dict[str, list[tuple[str, str]]] = {}
    failures: list[BaseException] = []

    def take_part(i: int) -> None:
        try:
            with participant(live.url) as client:
                barrier.wait(timeout=30)
                pid = start(client)
                mine = sent.setdefault(pid, [])
                while (q := next_question(client)) is not None:
                    choice = choices[(i + len(mine)) % 3]
                    assert answer(client, q.question, choice).status_code == 303
                    mine.append((q.question, choice))
        except BaseException as exc:  # reported below, on the main thread
            failures.append(exc)

    threads = [threading.Thread(target=take_part, args=(i,)) for i in range(PARTICIPANTS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not failures, failures[0]
    assert len(sent) == PARTICIPANTS
    stored: dict[str, list[tuple[str, str]]] = {}
    for row in live.store.answers():
        stored.setdefault(row.participant, []).append((row.question, row.choice))
    assert stored == sent
    assert sum(len(v) for v in stored.values()) == PARTICIPANTS * 8


def test_a_video_removed_after_start_is_a_clean_410(
    live: Live, study_dir: Path, capfd: pytest.CaptureFixture[str]
):
    video, path = next(iter(live.study.videos.items()))
    path.unlink()
    r = httpx.get(f"{live.url}/video/{video}")
    assert r.status_code == 410 and r.json() == {"detail": "this video is no longer on the server"}
    r = httpx.get(f"{live.url}/video/{video}", headers={"accept": "text/html"})
    assert r.status_code == 410 and "no longer on the server" in r.text
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Exception" not in err, err


def test_both_videos_of_a_question_send_the_same_last_modified(live: Live):
    for q in live.study.questions.values():
        a, b = (httpx.get(f"{live.url}/video/{v}") for v in (q.video_a, q.video_b))
        assert a.status_code == b.status_code == 200
        assert a.headers["last-modified"] == b.headers["last-modified"]


def test_a_browser_gets_the_413_as_a_page(live: Live):
    client = participant(live.url)
    r = client.post("/start", content=b"x" * 5000, headers={"accept": "text/html"})
    assert r.status_code == 413 and r.headers["content-type"].startswith("text/html")
    assert "request body over 4096 bytes" in r.text and "<html" in r.text.lower()


def test_a_participant_never_gets_one_source_video_twice(tmp_path: Path):
    # cf_astar is the counterpart of impact, impact_replan and impact_descend: its video of
    # a seed is in three questions, so a participant gets one of them per seed.
    methods = ("impact", "impact_replan", "impact_descend", "cf_astar", "rrt", "cf_rrt")
    run = bench_run(tmp_path / "run", methods=methods, scenes=SCENES[:1])
    res = invoke("build", str(run), "--out", str(tmp_path / "study"))
    assert res.exit_code == 0, res.output
    study = open_study(tmp_path / "study")
    assert len(study.questions) == 8
    assert questions_per_participant(study, 20) == 4  # 2 seeds x (cf_astar, cf_rrt)
    assert questions_per_participant(study, 3) == 3
    drawn_a = set()
    for _ in range(200):
        drawn = draw_assignments(study, "p" * 32, 20)
        groups = [g for a in drawn for g in study.questions[a.question].groups]
        assert len(groups) == len(set(groups)) and len(drawn) == 4
        drawn_a.update(a.method_a for a in drawn)
    assert drawn_a == {"impact", "impact_replan", "impact_descend", "rrt"}  # each can come
    with live_server(tmp_path / "study", questions=20) as server:
        client = participant(server.url)
        start(client)
        assert "Question 1 of 4" in client.get("/question").text
        sources: list[str] = []
        while (q := next_question(client)) is not None:
            question = server.study.questions[q.question]
            sources += [question.source_a, question.source_b]
            assert answer(client, q.question, "left").status_code == 303
        assert len(sources) == 8 == len(set(sources))
