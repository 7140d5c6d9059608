"""The study in a real browser: Debian's Chromium driven by Playwright (no browser download).

One participant completes the study; the tests then check what the database holds against
what the browser showed (each method's synthetic video has its own colour, read back from
the page's pixels), that no response named a method, and that nothing came from another
host. Then the sync button, and /admin.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
from study_helpers import COLOURS, TOKEN, Live, live_server

from impact.eval.methods import METHODS
from impact.study.store import AnswerRow

CHROMIUM = "/usr/bin/chromium"
CHOICES = ("choose-left", "choose-right", "choose-undecided")
READ_PIXEL = """(id) => {
  const v = document.getElementById(id);
  const c = document.createElement("canvas");
  c.width = v.videoWidth; c.height = v.videoHeight;
  const g = c.getContext("2d");
  g.drawImage(v, 0, 0);
  return Array.from(g.getImageData(c.width >> 1, c.height >> 1, 1, 1).data.slice(0, 3));
}"""


def method_ids_in(text: bytes) -> list[str]:
    """Method ids in `text` as whole identifiers ("rrt" in "sorrt" does not count)."""
    return [
        m
        for m in METHODS
        if re.search(rb"(?<![A-Za-z0-9_])" + re.escape(m.encode()) + rb"(?![A-Za-z0-9_])", text)
    ]


def colour_method(rgb: list[int]) -> str:
    """The method whose synthetic video has the colour nearest `rgb`."""
    return min(
        COLOURS, key=lambda m: sum((a - b) ** 2 for a, b in zip(COLOURS[m], rgb, strict=True))
    )


@dataclass
class Seen:
    """One response the browser got."""

    url: str
    status: int
    headers: dict[str, str]
    body: bytes | None  # None: the browser kept no body (media ranges)


@dataclass
class Session:
    live: Live
    responses: list[Seen]
    requests: list[str]
    sides: list[tuple[str, str]]  # (left, right) method by colour, per question, in order
    clicked: list[str]
    rows: list[AnswerRow]
    console_errors: list[str]  # script errors and Content-Security-Policy violations


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing: apt-get install chromium"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def live_module(built_study: Path, tmp_path_factory) -> Iterator[Live]:
    folder = Path(shutil.copytree(built_study, tmp_path_factory.mktemp("browser") / "study"))
    with live_server(folder, questions=6) as live:
        yield live


@pytest.fixture(scope="module")
def session(browser, live_module: Live) -> Iterator[Session]:
    """A participant who answers every question in Chromium."""
    context = browser.new_context()
    page = context.new_page()
    responses: list[Seen] = []
    requests: list[str] = []

    def record(response) -> None:
        try:
            body = response.body()
        except Exception:  # media ranges: Chromium keeps no body to hand back
            body = None
        responses.append(Seen(response.url, response.status, response.headers, body))

    page.on("response", record)
    page.on("request", lambda request: requests.append(request.url))
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(live_module.url + "/")
    page.click("#start")
    sides, clicked = [], []
    for i in range(6):
        page.wait_for_selector("#video-left")
        assert page.inner_text("#progress-text") == f"Question {i + 1} of 6"
        page.wait_for_function(
            "() => ['video-left', 'video-right'].every(id => "
            "document.getElementById(id).readyState >= 2)"
        )
        sides.append(
            tuple(
                colour_method(page.evaluate(READ_PIXEL, v)) for v in ("video-left", "video-right")
            )
        )
        if i == 0:
            page.click("#play-both")
            page.wait_for_function("() => document.getElementById('video-left').currentTime > 0.3")
        clicked.append(CHOICES[i % 3])
        with page.expect_navigation():
            page.click(f"#{CHOICES[i % 3]}")
    page.wait_for_selector("#thanks")
    context.close()
    rows = live_module.store.answers()
    yield Session(live_module, responses, requests, sides, clicked, rows, errors)


def test_a_participant_completes_the_study_and_the_sides_shown_are_stored(session: Session):
    rows = session.rows
    assert len(rows) == 6 and len({r.question for r in rows}) == 6
    assert len({r.participant for r in rows}) == 1
    for row, (left, right), clicked in zip(rows, session.sides, session.clicked, strict=True):
        assert (row.left_method, row.right_method) == (left, right)  # what the pixels showed
        assert row.choice == clicked.removeprefix("choose-")
        assert row.chosen_method == {"left": left, "right": right}.get(row.choice)
        assert row.client_seconds is not None and 0 < row.client_seconds < 60


def test_no_page_script_or_response_names_a_method(session: Session):
    live = session.live
    assert {r.url.rsplit("/", 1)[-1] for r in session.responses} >= {"study.css", "study.js"}
    for seen in session.responses:
        assert method_ids_in(seen.url.encode()) == [], seen.url
        headers = "\n".join(f"{k}: {v}" for k, v in seen.headers.items()).encode()
        assert method_ids_in(headers) == [], (seen.url, headers)
        body = seen.body
        if body is None:  # fetch it again, whole
            body = httpx.get(seen.url).content
        assert method_ids_in(body) == [], seen.url
    # The files themselves, whatever the browser fetched of them.
    for name in ("study.css", "study.js"):
        assert method_ids_in(httpx.get(f"{live.url}/static/{name}").content) == []
    for video in live.study.videos:
        assert method_ids_in(httpx.get(f"{live.url}/video/{video}").content) == []


def test_every_request_stays_on_the_study_server(session: Session):
    origin = session.live.url + "/"
    assert session.requests and all(u.startswith(origin) for u in session.requests), [
        u for u in session.requests if not u.startswith(origin)
    ]
    videos = [u for u in session.requests if "/video/" in u]
    assert len({u.rsplit("/", 1)[-1] for u in videos}) == 12  # 6 questions, 2 videos each


def test_the_pages_run_without_script_errors_or_policy_violations(session: Session):
    assert session.console_errors == []


def test_the_sync_button_starts_both_videos_in_step(browser, live_module: Live):
    context = browser.new_context()
    page = context.new_page()
    page.goto(live_module.url + "/")
    page.click("#start")
    page.wait_for_function(
        "() => ['video-left', 'video-right'].every(id => "
        "document.getElementById(id).readyState >= 1)"
    )
    # Functions, not expressions: the page's CSP forbids eval, which Playwright uses for those.
    both = "['video-left', 'video-right'].map(id => document.getElementById(id))"
    assert page.evaluate(f"() => {both}.every(v => v.paused && v.currentTime === 0)")
    page.click("#play-both")
    page.wait_for_function(
        f"() => {both}.every(v => !v.paused && v.currentTime > 0.5)", timeout=10000
    )
    state = page.evaluate(f"() => {both}.map(v => [v.paused, v.currentTime])")
    assert [paused for paused, _ in state] == [False, False]
    assert abs(state[0][1] - state[1][1]) < 0.25, state
    # Knocked out of step, the right video is brought back to the left one's time.
    page.evaluate(f"() => {both}[1].currentTime = 2.5")
    page.wait_for_function(
        f"() => {both}.every(v => !v.paused) && "
        f"Math.abs({both}[0].currentTime - {both}[1].currentTime) < 0.2"
    )
    # Pressed again later: both start over from the beginning, together.
    page.wait_for_function(f"() => {both}[0].currentTime > 1.2")
    page.click("#play-both")
    page.wait_for_function(
        f"() => {both}.every(v => !v.paused && v.currentTime > 0 && v.currentTime < 1.0)"
    )
    state = page.evaluate(f"() => {both}.map(v => v.currentTime)")
    assert abs(state[0] - state[1]) < 0.25, state
    context.close()


def test_admin_in_the_browser_needs_the_token_and_shows_the_chart(browser, session: Session):
    context = browser.new_context()
    page = context.new_page()
    response = page.goto(session.live.url + "/admin")
    assert response.status == 401 and "give the token" in page.inner_text("body")
    assert page.locator("svg").count() == 0
    page.goto(f"{session.live.url}/admin?token={TOKEN}")
    assert page.locator("#chart svg rect").count() >= 4
    assert "6 answer(s)" in page.inner_text("body")
    csv = page.request.get(session.live.url + page.get_attribute("#csv", "href"))
    assert csv.status == 200 and csv.text().count("\n") == 1 + 6
    context.close()
