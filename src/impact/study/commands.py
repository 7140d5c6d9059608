"""The `impact study build` and `impact study serve` commands; `register(app)` adds them."""

from __future__ import annotations

import os
import secrets
from pathlib import Path
from typing import Annotated

import typer

from impact.errors import InputError, one_line_errors

TOKEN_ENV = "IMPACT_STUDY_TOKEN"
MIN_TOKEN_CHARS = 16

study_app = typer.Typer(
    no_args_is_help=True,
    help="The blind pairwise user study (the paper's Sec. V-E): build it, serve it.",
)
_one_line_errors = one_line_errors()


@study_app.command("build")
@_one_line_errors
def build(
    run_dirs: Annotated[list[Path], typer.Argument(help="bench run folders (bench --videos)")],
    out: Annotated[Path, typer.Option("--out", help="new study folder")] = Path("out/study"),
) -> None:
    """Pair each provider-cost method's videos with its collision-free counterpart's."""
    from impact.study.build import build_study

    result = build_study(run_dirs, out)
    pairs = ", ".join(f"{a} vs {b}: {n}" for (a, b), n in sorted(result.per_pair.items()))
    print(f"wrote {result.manifest}: {result.questions} question(s) ({pairs})")
    if result.unpaired:
        typer.echo(
            f"study: {len(result.unpaired)} video(s) without a counterpart video left out",
            err=True,
        )
    if result.not_executed:
        typer.echo(
            f"study: {result.not_executed} pair(s) left out: a side's trial did not execute "
            "(no plan, the arm never moved)",
            err=True,
        )


def admin_token() -> tuple[str, bool]:
    """(token, whether it was generated): IMPACT_STUDY_TOKEN, or a new random one."""
    given = os.environ.get(TOKEN_ENV)
    if given is None:
        return secrets.token_urlsafe(24), True
    if len(given.strip()) < MIN_TOKEN_CHARS:
        raise InputError(f"{TOKEN_ENV}: needs at least {MIN_TOKEN_CHARS} characters")
    return given.strip(), False


@study_app.command("serve")
@_one_line_errors
def serve(
    study_dir: Annotated[Path, typer.Argument(help="a folder made by `impact study build`")],
    host: Annotated[str, typer.Option(help="address to listen on")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="TCP port (0: any free one)")] = 8000,
    questions: Annotated[
        int, typer.Option(min=1, help="questions per participant (at most the study's)")
    ] = 20,
) -> None:
    """Serve the study website; answers go to STUDY_DIR/answers.sqlite. Ctrl-C stops it."""
    from impact.study.app import StudySettings, create_app, questions_per_participant
    from impact.study.manifest import open_study
    from impact.study.server import bind, serve_forever
    from impact.study.store import AnswerStore

    study = open_study(study_dir)
    token, generated = admin_token()
    store = AnswerStore(study.answers_path)
    sock = None
    try:
        sock = bind(host, port)
        app = create_app(study, store, token, StudySettings(questions=questions))
        bound_host, bound_port = sock.getsockname()[:2]
        url = f"http://{bound_host}:{bound_port}"
        per_participant = questions_per_participant(study, questions)
        typer.echo(
            f"study: {len(study.questions)} question(s), {per_participant} per participant, "
            f"at {url}/",
            err=True,
        )
        where = f"{url}/admin?token={token}" if generated else f"{url}/admin (token: {TOKEN_ENV})"
        typer.echo(f"study: results at {where}", err=True)
        serve_forever(app, sock)
    finally:
        store.close()
        if sock is not None:
            sock.close()


def register(app: typer.Typer) -> None:
    """Add `study build` and `study serve` to the `impact` command."""
    app.add_typer(study_app, name="study")
