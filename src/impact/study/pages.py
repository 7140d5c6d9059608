"""The study's HTML pages. Every value put into a page goes through `html.escape`.

Participant pages name no method, scene or file: a question page holds its opaque question
id, the two opaque video ids and the progress. Only `/admin` (behind the token) names
methods. The stylesheet and script are the package's own (`static/`), served by the app.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape

from impact.study.stats import PairTally
from impact.study.store import Assignment, Progress

TITLE = "Robot motion study"


def layout(title: str, body: str, script: bool = False) -> str:
    """A whole page around `body` (already HTML)."""
    js = '<script src="/static/study.js" defer></script>' if script else ""
    return (
        '<!doctype html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{escape(title)}</title>\n"
        '<link rel="icon" href="data:,">\n'
        '<link rel="stylesheet" href="/static/study.css">\n'
        f"{js}\n</head>\n<body>\n<main>\n{body}\n</main>\n</body>\n</html>\n"
    )


def welcome(progress: Progress | None, questions: int) -> str:
    """The first page: what the study asks, and a button to start or go on."""
    if progress is not None and progress.answered:
        action = f"Continue (question {progress.answered + 1} of {progress.total})"
    else:
        action = "Start"
        questions = progress.total if progress is not None else questions
    body = f"""<h1>{escape(TITLE)}</h1>
<p>Each question shows two videos of a robot arm reaching for an object on a cluttered
table, in the same scene. The robot may touch, push or avoid the objects on its way.</p>
<p>Watch both videos (<em>Play both</em> starts them together, in step) and choose the
motion you find <strong>more acceptable</strong>. If you cannot tell them apart, choose
<em>Cannot decide</em>. There are no right or wrong answers.</p>
<p>The study has {questions} question(s) and takes a few minutes. You can close the page and
come back later: you will continue where you left off.</p>
<form method="post" action="/start">
<button type="submit" class="primary" id="start">{escape(action)}</button>
</form>"""
    return layout(TITLE, body)


def question_page(a: Assignment, progress: Progress) -> str:
    """One question: the two videos side by side, the sync button and the three choices."""
    number = progress.answered + 1
    body = f"""<header class="progress">
<span id="progress-text">Question {number} of {progress.total}</span>
<progress id="progress" value="{progress.answered}" max="{progress.total}"></progress>
</header>
<p class="prompt">Which robot motion do you find more acceptable?</p>
<div class="videos">
<figure><video id="video-left" src="/video/{escape(a.left_video)}" muted playsinline
 preload="auto" controls></video><figcaption>Left</figcaption></figure>
<figure><video id="video-right" src="/video/{escape(a.right_video)}" muted playsinline
 preload="auto" controls></video><figcaption>Right</figcaption></figure>
</div>
<p class="sync"><button type="button" id="play-both">Play both</button>
<span id="sync-note" class="note"></span></p>
<form method="post" action="/answer" id="answer-form" class="choices">
<input type="hidden" name="question" value="{escape(a.question)}">
<input type="hidden" name="client_seconds" value="">
<button type="submit" name="choice" value="left" id="choose-left">Left is more
 acceptable</button>
<button type="submit" name="choice" value="undecided" id="choose-undecided">Cannot
 decide</button>
<button type="submit" name="choice" value="right" id="choose-right">Right is more
 acceptable</button>
</form>"""
    return layout(f"{TITLE}: question {number} of {progress.total}", body, script=True)


def thanks_page(progress: Progress | None) -> str:
    done = f" You answered {progress.answered} question(s)." if progress is not None else ""
    body = f"""<h1>Thank you</h1>
<p id="thanks">Your answers are saved.{escape(done)} You may close this page.</p>"""
    return layout(f"{TITLE}: thank you", body)


def error_page(status: int, message: str) -> str:
    body = f"""<h1>Error {status}</h1>
<p class="error">{escape(message)}</p>
<p><a href="/">Back to the start</a></p>"""
    return layout(f"{TITLE}: error {status}", body)


def _p(t: PairTally) -> str:
    p = t.p_value
    return "–" if p is None else f"{p:.4g}"


def admin_page(
    tallies: Sequence[PairTally],
    chart_svg: str,
    participants: int,
    answers: int,
    questions: int,
    csv_href: str,
) -> str:
    """The experimenter's page: Fig. 9, its numbers, and the CSV export."""
    rows = "\n".join(
        f"<tr><td>{escape(t.method_a)}</td><td>{escape(t.method_b)}</td>"
        f"<td>{escape(t.costs)}</td><td>{t.a_preferred}</td><td>{t.b_preferred}</td>"
        f"<td>{t.undecided}</td><td>{t.decided}</td><td>{_p(t)}</td></tr>"
        for t in tallies
    )
    body = f"""<h1>{escape(TITLE)}: results</h1>
<p>{participants} participant(s), {answers} answer(s), {questions} question(s) in the
manifest. <a id="csv" href="{escape(csv_href)}">Download every answer (CSV)</a></p>
<h2>Preferences per method pair (the paper's Fig. 9)</h2>
<div id="chart">{chart_svg}</div>
<table id="pairs">
<thead><tr><th>left method (A)</th><th>right method (B)</th><th>costs</th><th>A preferred</th>
<th>B preferred</th><th>cannot decide</th><th>decided</th><th>p (two-sided exact binomial,
decided answers, p = 1/2)</th></tr></thead>
<tbody>
{rows}
</tbody>
</table>"""
    return layout(f"{TITLE}: results", body)
