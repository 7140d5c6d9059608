"""`impact capture` and the `plan --captures` body through typer: files, lines, exit codes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from typer.testing import CliRunner

from impact.capture.commands import plan_captures_command, register
from impact.errors import EXIT_BAD_INPUT, EXIT_OK, one_line_errors


def _app() -> typer.Typer:
    """`capture` as the lead registers it, and `plan` reduced to its --captures branch."""
    app = typer.Typer(add_completion=False)
    register(app)

    @app.command("plan")
    @one_line_errors(ValueError, RuntimeError)
    def plan(
        captures: Annotated[Path, typer.Option("--captures")],
        out: Annotated[Path | None, typer.Option("--out")] = None,
        costs: str = "offline",
        method: str = "impact",
        seed: int = 0,
        execute: bool = False,
        as_json: Annotated[bool, typer.Option("--json")] = False,
    ) -> None:
        plan_captures_command(captures, out, costs, method, seed, execute, as_json)

    return app


def test_capture_then_plan(tmp_path: Path) -> None:
    runner, app = CliRunner(), _app()
    folder = tmp_path / "cap"
    run = runner.invoke(
        app, ["capture", "walled_cup", "--seed", "1", "--out", str(folder), "--holes", "0.02"]
    )
    assert run.exit_code == EXIT_OK, run.output
    assert (folder / "front" / "depth.png").is_file()
    assert json.loads((folder / "objects.json").read_text())["source"]["seed"] == 1
    run = runner.invoke(
        app, ["plan", "--captures", str(folder), "--out", str(tmp_path / "out"), "--json"]
    )
    assert run.exit_code == EXIT_OK, run.output
    summary = json.loads(run.stdout.strip().splitlines()[-1])
    assert summary["status"] == "found"
    assert set(summary["depth_holes"]) == {"front", "left", "right"}
    assert (tmp_path / "out" / "trajectory.csv").is_file()


def test_bad_capture_exits_2_with_one_line(capture_copy: Path, tmp_path: Path) -> None:
    (capture_copy / "front" / "color.png").write_bytes(b"\x89PNG\r\n\x1a\nbroken")
    run = CliRunner().invoke(
        _app(), ["plan", "--captures", str(capture_copy), "--out", str(tmp_path / "o")]
    )
    assert run.exit_code == EXIT_BAD_INPUT
    lines = run.output.strip().splitlines()
    assert len(lines) == 1 and "front/color.png" in lines[0]


def test_objects_costs_need_costs_in_the_file(capture_copy: Path, tmp_path: Path) -> None:
    path = capture_copy / "objects.json"
    data = json.loads(path.read_text())
    data.pop("costs")
    path.write_text(json.dumps(data))
    run = CliRunner().invoke(
        _app(),
        ["plan", "--captures", str(capture_copy), "--out", str(tmp_path), "--costs", "objects"],
    )
    assert run.exit_code == EXIT_BAD_INPUT
    assert "objects.json" in run.output


def test_execute_refuses_a_real_capture(capture_copy: Path, tmp_path: Path) -> None:
    path = capture_copy / "objects.json"
    data = json.loads(path.read_text())
    data.pop("source")
    path.write_text(json.dumps(data))
    run = CliRunner().invoke(
        _app(), ["plan", "--captures", str(capture_copy), "--out", str(tmp_path), "--execute"]
    )
    assert run.exit_code == EXIT_BAD_INPUT
    assert "--execute needs a capture made by" in run.output
