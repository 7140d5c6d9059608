"""`impact capture` (simulated scene -> capture folder) and the body of `plan --captures`.

Parse, call the library, print; bad input becomes one line and exit 2 (`one_line_errors`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from impact.errors import EXIT_FAILED, InputError, one_line_errors


@one_line_errors(ValueError, RuntimeError)
def capture(
    scene: Annotated[str, typer.Argument(help="bundled name or YAML path")],
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="the capture folder")],
    seed: Annotated[int, typer.Option(min=0, help="trial seed (pose jitter, noise)")] = 0,
    depth_noise_mm: Annotated[
        float,
        typer.Option("--depth-noise-mm", min=0, max=100, help="σ of Gaussian depth noise, mm"),
    ] = 0.0,
    holes: Annotated[
        float,
        typer.Option(min=0, max=0.99, help="share of valid depth pixels dropped (set to 0)"),
    ] = 0.0,
) -> None:
    """Render a scene in PyBullet and write it as an RGB-D capture folder (docs/captures.md)."""
    from impact.capture.writer import CaptureNoise, capture_scene
    from impact.outputs import output_dir
    from impact.scene.loader import load_scene

    load_scene(scene)  # a bad scene file fails here, with one line
    folder = output_dir(out)
    noise = CaptureNoise(depth_noise_mm=depth_noise_mm, holes=holes)
    written = capture_scene(scene, seed, folder, noise)
    for line in written.warnings:
        typer.echo(f"warning: {line}", err=True)
    cams = ", ".join(f.name for f in written.observation.frames)
    print(f"wrote {folder} ({len(written.objects)} objects; cameras {cams})")


def plan_captures_command(
    captures: Path,
    out: Path | None,
    costs: str,
    method: str,
    seed: int,
    execute: bool,
    as_json: bool,
    scene: str | None = None,
) -> None:
    """`impact plan --captures DIR --out OUT`: plan from the folder, print the summary; exit
    1 when no plan was found or the replay missed the target."""
    from impact.capture.plan import plan_from_captures

    if scene is not None:
        raise InputError("plan: give a SCENE or --captures DIR, not both")
    if out is None:
        raise InputError("plan --captures: --out DIR is required (the trajectory goes there)")
    result = plan_from_captures(captures, out, costs, method, seed, execute)
    for line in result.warnings:
        typer.echo(f"warning: {line}", err=True)
    if as_json:
        print(json.dumps(result.to_json()))
    else:
        prims = ", ".join(p.kind for p in result.primitives) or "-"
        print(f"plan: {result.status.value} ({result.method}, costs {result.cost_source})")
        print(f"primitives: {prims}")
        print(
            f"trajectory: {len(result.trajectory.points)} waypoints, "
            f"{result.trajectory.duration_s:.1f} s"
        )
        if result.replay is not None:
            r = result.replay
            print(
                f"execute: {r.end}, reach_target {r.reach_target}, success {r.success}, "
                f"path_cost {r.path_cost:g} (touched: {', '.join(r.touched) or '-'})"
            )
        for path in result.files.values():
            print(f"wrote {path}")
    if not result.found:
        typer.echo(f"error: no plan: {result.message}", err=True)
        raise typer.Exit(EXIT_FAILED)
    if result.replay is not None and not result.replay.reach_target:
        raise typer.Exit(EXIT_FAILED)


def register(app: typer.Typer) -> None:
    """Add `capture` to the `impact` app."""
    app.command("capture")(capture)
