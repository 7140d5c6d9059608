"""The study website (FastAPI): welcome, N questions per participant, thank-you, `/admin`.

Routes: `GET /` (welcome), `POST /start` (draw the questions, set the participant cookie),
`GET /question` (the first unanswered one), `POST /answer` (form: question, choice,
client_seconds), `GET /thanks`, `GET /video/{id}` (by opaque id, looked up in the manifest;
never a path from the request), `GET /static/{name}` (the package's CSS and JS, by name),
`GET /admin` and `GET /admin/answers.csv` (token by `X-Study-Token`, `Authorization:
Bearer`, or `?token=`). Bad input is a 4xx with a one-line message, and nothing is stored;
a video file gone since the server started is a 410, not a traceback.

A participant gets at most one question per source video (the manifest's groups): one
counterpart trial can be the B side of several questions, and seeing it twice would tell.

Handlers are `async` and call the answers store directly: each call is a few statements on
one SQLite connection (well under a millisecond), cheaper than a hop to a worker thread.
"""

from __future__ import annotations

import csv
import hmac
import io
import math
import os
import re
import secrets
import time
from dataclasses import astuple, dataclass
from importlib import resources
from urllib.parse import parse_qsl, quote

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, RedirectResponse, Response
from starlette.exceptions import HTTPException

from impact.study import pages
from impact.study.chart import preference_chart
from impact.study.manifest import Study
from impact.study.middleware import BodyLimit, SecurityHeaders
from impact.study.stats import tally_pairs
from impact.study.store import ANSWER_COLUMNS, CHOICES, AnswerStore, Assignment, Outcome

COOKIE = "study_participant"
PARTICIPANT_ID = re.compile(r"[0-9a-f]{32}")  # secrets.token_hex(16): 128 random bits
TOKEN_HEADER = "x-study-token"
STATIC_TYPES = {".css": "text/css; charset=utf-8", ".js": "text/javascript; charset=utf-8"}
ANSWER_FIELDS = {"question", "choice", "client_seconds"}
MAX_CLIENT_SECONDS = 86400.0  # a day; a larger value is not a measurement


@dataclass(frozen=True)
class StudySettings:
    """How the website runs a study."""

    questions: int = 20  # questions per participant (N), capped at the manifest's count
    body_limit_bytes: int = 4096  # larger request bodies get 413, unread
    cookie_max_age_s: int = 60 * 24 * 3600  # how long a participant can come back

    def __post_init__(self) -> None:
        if self.questions < 1:
            raise ValueError(f"questions per participant: {self.questions}, need at least 1")
        if self.body_limit_bytes < 256:
            raise ValueError(f"body limit: {self.body_limit_bytes} bytes, need at least 256")


def _static_files() -> dict[str, tuple[bytes, str]]:
    """The package's static files by name: the only files `/static/` serves."""
    folder = resources.files("impact.study") / "static"
    out = {}
    for entry in folder.iterdir():
        suffix = "." + entry.name.rsplit(".", 1)[-1] if "." in entry.name else ""
        if entry.is_file() and suffix in STATIC_TYPES:
            out[entry.name] = (entry.read_bytes(), STATIC_TYPES[suffix])
    return out


def _wants_html(request: Request) -> bool:
    return "text/html" in request.headers.get("accept", "")


def _error(request: Request, status: int, message: str) -> Response:
    if _wants_html(request):
        return HTMLResponse(pages.error_page(status, message), status_code=status)
    return JSONResponse({"detail": message}, status_code=status)


def _page(html: str) -> HTMLResponse:
    return HTMLResponse(html, headers={"cache-control": "no-store"})


def _see(url: str) -> RedirectResponse:
    return RedirectResponse(url, status_code=303, headers={"cache-control": "no-store"})


def parse_answer_form(body: bytes) -> tuple[str, str, float | None]:
    """(question id, choice, client seconds) from an urlencoded form; HTTPException (400,
    422) for anything else: unknown or repeated fields, a forged choice, a bad number."""
    try:
        fields = parse_qsl(
            body.decode("utf-8"),
            keep_blank_values=True,
            strict_parsing=bool(body),
            max_num_fields=len(ANSWER_FIELDS),
        )
    except (UnicodeDecodeError, ValueError) as exc:
        raise HTTPException(400, f"the answer form cannot be read ({exc})") from None
    form: dict[str, str] = {}
    for name, value in fields:
        if name not in ANSWER_FIELDS:
            raise HTTPException(422, f"unknown field {name[:40]!r} in the answer form")
        if name in form:
            raise HTTPException(422, f"field {name!r} given twice")
        form[name] = value
    for name in ("question", "choice"):
        if not form.get(name):
            raise HTTPException(422, f"the answer form has no {name}")
    choice = form["choice"]
    if choice not in CHOICES:
        raise HTTPException(422, f"choice {choice[:40]!r}: expected left, right or undecided")
    seconds = None
    if form.get("client_seconds"):
        try:
            seconds = float(form["client_seconds"])
        except ValueError:
            seconds = math.nan
        if not 0.0 <= seconds <= MAX_CLIENT_SECONDS:  # NaN fails too
            raise HTTPException(
                422, f"client_seconds must be a number of seconds in 0-{MAX_CLIENT_SECONDS:g}"
            )
    return form["question"], choice, seconds


def questions_per_participant(study: Study, n: int) -> int:
    """N capped at what every draw reaches: the number of groups of questions linked by a
    shared source video (a random draw without reusing a group takes at least one of each)."""
    parent: dict[str, str] = {}

    def root(g: str) -> str:
        while parent.setdefault(g, g) != g:
            g = parent[g] = parent[parent[g]]
        return g

    for q in study.questions.values():
        parent[root(q.group_a)] = root(q.group_b)
    components = {root(q.group_a) for q in study.questions.values()}
    return min(n, len(components))


def draw_assignments(study: Study, participant: str, n: int) -> list[Assignment]:
    """N questions at random without repeats and without reusing a source video (a group),
    each with its sides in random order; fewer when the groups run out."""
    rng = secrets.SystemRandom()
    candidates = sorted(study.questions)
    rng.shuffle(candidates)
    drawn: list[str] = []
    used: set[str] = set()
    for qid in candidates:
        if len(drawn) == n:
            break
        groups = study.questions[qid].groups
        if used.isdisjoint(groups):
            drawn.append(qid)
            used.update(groups)
    out = []
    for position, qid in enumerate(drawn):
        q = study.questions[qid]
        sides = [(q.method_a, q.video_a), (q.method_b, q.video_b)]
        if rng.random() < 0.5:
            sides.reverse()
        (left, left_video), (right, right_video) = sides
        out.append(
            Assignment(
                participant=participant,
                position=position,
                question=qid,
                scene=q.scene,
                seed=q.seed,
                costs=q.costs,
                method_a=q.method_a,
                method_b=q.method_b,
                left_method=left,
                right_method=right,
                left_video=left_video,
                right_video=right_video,
                served_at=None,
            )
        )
    return out


def create_app(study: Study, store: AnswerStore, token: str, settings: StudySettings) -> FastAPI:
    """The website of one study; `token` guards /admin."""
    app = FastAPI(docs_url=None, redoc_url=None, openapi_url=None)
    static = _static_files()
    per_participant = questions_per_participant(study, settings.questions)
    expected_token = token.encode("utf-8")

    def participant_of(request: Request) -> str | None:
        pid = request.cookies.get(COOKIE, "")
        return pid if PARTICIPANT_ID.fullmatch(pid) else None

    def require_token(request: Request) -> str:
        given = request.headers.get(TOKEN_HEADER) or request.query_params.get("token")
        auth = request.headers.get("authorization", "")
        if not given and auth.lower().startswith("bearer "):
            given = auth[7:].strip()
        if not given:
            raise HTTPException(401, "admin: give the token (header X-Study-Token or ?token=)")
        if not hmac.compare_digest(given.encode("utf-8"), expected_token):
            raise HTTPException(403, "admin: wrong token")
        return given

    @app.exception_handler(HTTPException)
    async def http_error(request: Request, exc: HTTPException) -> Response:
        return _error(request, exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def validation_error(request: Request, exc: RequestValidationError) -> Response:
        return _error(request, 422, "the request is malformed")

    @app.get("/")
    async def welcome(request: Request) -> Response:
        pid = participant_of(request)
        progress = store.progress(pid) if pid else None
        if progress is not None and progress.done:
            return _see("/thanks")
        return _page(pages.welcome(progress, per_participant))

    @app.post("/start")
    async def start(request: Request) -> Response:
        pid = participant_of(request)
        if pid is not None and store.progress(pid) is not None:
            return _see("/question")  # a participant who comes back goes on
        pid = secrets.token_hex(16)
        store.add_participant(pid, draw_assignments(study, pid, per_participant))
        response = _see("/question")
        response.set_cookie(
            COOKIE, pid, max_age=settings.cookie_max_age_s, httponly=True, samesite="lax"
        )
        return response

    @app.get("/question")
    async def question(request: Request) -> Response:
        pid = participant_of(request)
        progress = store.progress(pid) if pid else None
        if pid is None or progress is None:
            return _see("/")
        current = store.next_question(pid, time.time())
        if current is None:
            return _see("/thanks")
        return _page(pages.question_page(current, progress))

    @app.post("/answer")
    async def answer(request: Request) -> Response:
        kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if kind != "application/x-www-form-urlencoded":
            raise HTTPException(415, "send the answer as an application/x-www-form-urlencoded form")
        qid, choice, client_seconds = parse_answer_form(await request.body())
        pid = participant_of(request)
        if pid is None or store.progress(pid) is None:
            raise HTTPException(403, "no participant: start the study at /")
        if qid not in study.questions:
            raise HTTPException(404, "unknown question")
        outcome = store.answer(pid, qid, choice, client_seconds, time.time())
        if outcome is Outcome.NOT_ASSIGNED:
            raise HTTPException(403, "this question was not given to you")
        if outcome is Outcome.NOT_SHOWN:
            raise HTTPException(409, "this question has not been shown to you yet")
        return _see("/question")

    @app.get("/thanks")
    async def thanks(request: Request) -> Response:
        pid = participant_of(request)
        return _page(pages.thanks_page(store.progress(pid) if pid else None))

    @app.get("/video/{video_id}")
    async def video(video_id: str) -> Response:
        path = study.videos.get(video_id)
        if path is None:
            raise HTTPException(404, "unknown video")
        try:
            stat = os.stat(path)
        except OSError:
            raise HTTPException(410, "this video is no longer on the server") from None
        # Last-Modified and ETag come from the mtime (the same for every copy) and the size.
        return FileResponse(
            path,
            media_type="video/mp4",
            stat_result=stat,
            headers={"cache-control": "private, max-age=86400"},
        )

    @app.get("/static/{name}")
    async def static_file(name: str) -> Response:
        if name not in static:
            raise HTTPException(404, "unknown file")
        content, media_type = static[name]
        return Response(content, media_type=media_type, headers={"cache-control": "no-cache"})

    @app.get("/admin")
    async def admin(request: Request) -> Response:
        given = require_token(request)
        answers = store.answers()
        tallies = tally_pairs(answers)
        html = pages.admin_page(
            tallies,
            preference_chart(tallies),
            participants=store.participant_count(),
            answers=len(answers),
            questions=len(study.questions),
            csv_href=f"/admin/answers.csv?token={quote(given, safe='')}",
        )
        return _page(html)

    @app.get("/admin/answers.csv")
    async def answers_csv(request: Request) -> Response:
        require_token(request)
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(ANSWER_COLUMNS)
        for row in store.answers():
            writer.writerow(["" if v is None else v for v in astuple(row)])
        return Response(
            buffer.getvalue(),
            media_type="text/csv; charset=utf-8",
            headers={
                "content-disposition": 'attachment; filename="answers.csv"',
                "cache-control": "no-store",
            },
        )

    app.add_middleware(BodyLimit, limit=settings.body_limit_bytes)
    app.add_middleware(SecurityHeaders)
    return app
