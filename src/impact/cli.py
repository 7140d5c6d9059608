"""The `impact` command: parses, calls the library, prints. Bad input -> one line, exit 2."""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from impact.capture.commands import register as register_capture
from impact.errors import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    InputError,
    one_line_errors,
)
from impact.eval.bench_commands import CONFIG_OPTION, LAPP_MODEL_OPTION, use_lapp_model
from impact.eval.bench_commands import register as register_bench
from impact.lapp.commands import register as register_lapp
from impact.outputs import output_dir
from impact.semantics.commands import register as register_semantics
from impact.study.commands import register as register_study

DEFAULT_DEMO_SCENE = "cardboard_vase"  # a push matters: the collision-free A* has no way in
VOXEL_RANGE_M = (0.002, 0.05)  # `costmap --voxel`: finer costs minutes and GBs; coarser blurs

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Contact-aware motion planning in clutter (IMPACT).",
    pretty_exceptions_enable=False,
)
scenes_app = typer.Typer(no_args_is_help=True, help="The bundled scenes and scene files.")
app.add_typer(scenes_app, name="scenes")
register_semantics(app)
register_bench(app)
register_study(app)
register_capture(app)
register_lapp(app)

out = Console()
err = Console(stderr=True)


handles_bad_input = one_line_errors()


@scenes_app.command("list")
@handles_bad_input
def scenes_list() -> None:
    """One bundled scene a line: its name, then its description."""
    from impact.scene.loader import bundled_scene_names, load_scene

    for name in bundled_scene_names():
        spec = load_scene(name)
        print(f"{spec.name}\t{spec.description}")


@scenes_app.command("show")
@handles_bad_input
def scenes_show(name: Annotated[str, typer.Argument(help="bundled name or YAML path")]) -> None:
    """A scene's objects, costs and roles."""
    from rich.text import Text

    from impact.scene.assets import get_asset
    from impact.scene.loader import load_scene

    spec = load_scene(name)
    # Scene text is printed literally (Text, markup=False): `[/bold]` in a label is text.
    out.print(Text.assemble((spec.name, "bold"), ": ", spec.description))
    columns = ("object", "asset", "label", "x [m]", "y [m]", "yaw [deg]", "on", "ref. cost", "role")
    table = Table(*columns)
    table.columns[2].overflow = "fold"  # a long label wraps whole, never cut with "…"
    for o in spec.objects:
        role = "target" if o.name == spec.target else ("unsafe" if o.name in spec.unsafe else "")
        table.add_row(
            o.name,
            o.asset,
            Text(spec.label_of(o.name, get_asset(o.asset).label)),
            f"{o.xy[0]:.3f}",
            f"{o.xy[1]:.3f}",
            f"{o.yaw:g}",
            o.on or "",
            str(o.reference_cost),
            role,
        )
    out.print(table)
    if spec.notes:
        out.print(spec.notes.strip(), markup=False)


@scenes_app.command("check")
def scenes_check(files: Annotated[list[str], typer.Argument(help="scene names or files")]) -> None:
    """Print nothing but problems, one a line; exit 2 when there are any."""
    from impact.errors import literal
    from impact.scene.loader import check_scene

    failed = False
    for f in files:  # each file on its own: one file's problems never hide another's
        try:
            problems = [str(p) for p in check_scene(f)]
        except Exception as exc:  # a bug, not the file's fault: still one line, and go on
            problems = [f"{literal(f)}: cannot be checked ({type(exc).__name__}: {exc})"]
        for line in problems:
            print(line)
        failed = failed or bool(problems)
    if failed:
        raise typer.Exit(EXIT_BAD_INPUT)


@scenes_app.command("generate")
@handles_bad_input
def scenes_generate(
    family: Annotated[str, typer.Argument(help="ring, gap, wall or mixed")],
    count: Annotated[int, typer.Option(help="how many scenes")] = 10,
    seed: Annotated[int, typer.Option(help="scene k depends on the seed and k only")] = 0,
    out_dir: Annotated[Path, typer.Option("--out", help="folder, created if missing")] = Path(
        "out/scenes"
    ),
    knob: Annotated[
        list[str] | None,
        typer.Option(
            "--knob", "-k", help="KEY=VALUE, repeatable; ranges LOW-HIGH, e.g. gap_m=0.07-0.12"
        ),
    ] = None,
) -> None:
    """Write generated scene files (docs/scene_families.md); never overwrites a differing file."""
    from impact.scene.generate import check_out_dir, generate, parse_knob_args, write_scenes

    knobs = parse_knob_args(knob or [])
    check_out_dir(out_dir)
    for path in write_scenes(generate(family, count, seed, **knobs), out_dir):
        print(f"wrote {path}")


@app.command()
@one_line_errors(ValueError, RuntimeError)
def costmap(
    scene: Annotated[str, typer.Argument(help="bundled name or YAML path")],
    out_dir: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/costmap"),
    costs: Annotated[str, typer.Option(help="object costs: 'reference' (the scene's)")] = (
        "reference"
    ),
    seed: Annotated[int, typer.Option(min=0, help="trial seed (jitter and push samples)")] = 0,
    voxel: Annotated[float, typer.Option(help="voxel edge, metres")] = 0.01,
) -> None:
    """The maps V, M and M' of a scene as PNG figures."""
    import numpy as np

    from impact.eval.pipeline import perceive, reference_costs
    from impact.perception.fusion import FusionConfig
    from impact.scene.loader import load_scene
    from impact.sim.world import World
    from impact.viz.costmap_figure import costmap_figure, voxel_figure

    if costs != "reference":
        raise InputError(f"--costs {costs!r}: only 'reference' exists so far")
    low, high = VOXEL_RANGE_M
    if not low <= voxel <= high:  # NaN fails this too
        raise InputError(f"--voxel {voxel:g}: must be {low:g}-{high:g} m")
    spec = load_scene(scene)
    output_dir(out_dir)
    with World.create(spec, seed=seed) as world:
        obs = world.observe()
    rng = np.random.default_rng(seed)
    seen = perceive(spec, obs, reference_costs(spec), rng, FusionConfig(cell_m=voxel))
    for warning in seen.voxels.warnings:
        typer.echo(f"warning: {warning}", err=True)
    title = f"{spec.name} (costs: {costs}, seed {seed})"
    for path in (
        costmap_figure(seen.maps, out_dir / f"{spec.name}_M_Mprime.png", title),
        voxel_figure(seen.maps, out_dir / f"{spec.name}_V.png", title),
    ):
        print(f"wrote {path}")


@app.command()
@handles_bad_input
def plan(
    scene: Annotated[
        str | None, typer.Argument(help="bundled name or YAML path (or give --captures)")
    ] = None,
    method: Annotated[str, typer.Option(help="method id (see docs: impact, cf_astar, ...)")] = (
        "impact"
    ),
    costs: Annotated[str, typer.Option(help="cost provider: offline, openai:gpt-4o, ...")] = (
        "offline"
    ),
    seed: Annotated[int, typer.Option(min=0, help="trial seed")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print one TrialResult object")] = False,
    time_limit: Annotated[
        float,
        typer.Option(
            "--time-limit",
            metavar="SECONDS",
            help="wall-clock seconds the trial may take; then it is stopped (ended=time_limit)",
        ),
    ] = 600.0,
    video: Annotated[
        Path | None,
        typer.Option(
            "--video",
            metavar="FILE.mp4",
            help="record the front camera during execution: H.264, 25 frames per simulated "
            "second, the planned path and touched objects drawn on it",
        ),
    ] = None,
    figure: Annotated[
        Path | None,
        typer.Option(
            "--figure",
            metavar="FILE.png",
            help="write the trial figure: marked image, M', planned and executed path, "
            "objects at start and end",
        ),
    ] = None,
    captures: Annotated[
        Path | None,
        typer.Option(
            "--captures",
            metavar="DIR",
            help="plan from an RGB-D capture folder (docs/captures.md), without the simulator",
        ),
    ] = None,
    out_dir: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="with --captures: trajectory.json/.csv, figure.png, summary.json go here",
        ),
    ] = None,
    execute: Annotated[
        bool,
        typer.Option(
            "--execute",
            help="with --captures: replay the trajectory in the simulator (folders made by "
            "`impact capture`)",
        ),
    ] = False,
    config: Annotated[Path | None, CONFIG_OPTION] = None,
    lapp_model: Annotated[Path | None, LAPP_MODEL_OPTION] = None,
) -> None:
    """Plan and execute one trial in PyBullet and print its metrics; or, with --captures,
    plan from RGB-D images on disk and export the trajectory."""
    use_lapp_model(lapp_model)
    if captures is not None:
        from impact.capture.commands import plan_captures_command

        if video is not None or figure is not None:
            raise InputError(
                "--video and --figure are for simulated scenes; with --captures "
                "the figure is written to --out"
            )
        if config is not None:
            raise InputError("--config is for simulated scenes; --captures plans with the defaults")
        plan_captures_command(captures, out_dir, costs, method, seed, execute, as_json, scene)
        return
    if scene is None:
        raise InputError("plan: give a SCENE, or --captures DIR")
    if out_dir is not None or execute:
        raise InputError("--out and --execute are for --captures DIR")
    from impact.eval.artifacts import FilesTrial, TrialFiles
    from impact.eval.deadline import check_time_limit, run_trial_limited
    from impact.eval.methods import resolve_methods
    from impact.eval.result import WALL_CLOCK_LIMIT, TrialRequest
    from impact.eval.trial_config import load_config
    from impact.scene.loader import load_scene
    from impact.semantics.providers import make_provider

    check_time_limit(time_limit, "--time-limit")
    trial_config = load_config(config)
    ids = resolve_methods(method, "--method", cameras=trial_config.sim.cameras)
    if len(ids) != 1:
        raise InputError(f"--method {method!r}: name one method, not a group")
    (method_id,) = ids
    load_scene(scene)  # bad scene files fail here, with one line
    make_provider(costs)  # a bad --costs or a missing key fails here, exit 2
    for path, flag, suffix in ((video, "--video", ".mp4"), (figure, "--figure", ".png")):
        if path is not None:
            _picture_path(path, flag, suffix)
    files = TrialFiles(video=video, figure=figure)
    request = TrialRequest(
        scene=scene, method=method_id, seed=seed, costs=costs, config=trial_config
    )
    result = run_trial_limited(request, time_limit, FilesTrial(files) if files.paths() else None)
    if as_json:
        print(result.model_dump_json())
    else:
        from rich.text import Text

        title = Text(f"{result.scene} / {result.method} / seed {seed}")  # literal, no markup
        table = Table("metric", "value", title=title)
        rows = [
            ("plan", f"{result.status} in {result.planning_time_s:.2f} s"),
            ("ended", result.ended.value),
            ("reach_target", str(result.reach_target)),
            ("path_cost", f"{result.path_cost:g} (touched: {', '.join(result.touched) or '-'})"),
            ("contact_duration", f"{result.contact_duration:.2f} s"),
            ("unsafe_displacement", f"{result.unsafe_displacement * 100:.1f} cm"),
            ("success", str(result.success)),
        ]
        for k, v in rows:
            table.add_row(k, v)
        out.print(table)
        if result.error:
            typer.echo(f"error: {result.error}", err=True)
        unwritten = [w for w in result.warnings if " was not written " in w]
        for warning in unwritten:
            typer.echo(f"warning: {warning}", err=True)
        if result.measured and not unwritten:  # (a trial that failed wrote nothing)
            for path in files.paths():
                print(f"wrote {path}")
    if result.status == WALL_CLOCK_LIMIT:
        typer.echo(f"error: {result.plan_message}", err=True)
    if result.status != "found" or result.error:
        raise typer.Exit(EXIT_FAILED)


def _picture_path(path: Path, flag: str, suffix: str) -> Path:
    """Check a picture's path, and the partial name it is written under first (9
    characters longer: `viz/publish.py`), before any trial runs."""
    from impact.outputs import output_file
    from impact.viz.publish import partial_path

    output_file(path, flag, (suffix,))
    try:
        output_file(partial_path(path), flag, (suffix,))
    except InputError:
        raise InputError(
            f"{flag} {path}: the name is too long for this file system (the file is written "
            "under a name 9 characters longer first)"
        ) from None
    return path


@app.command()
@handles_bad_input
def render(
    scene: Annotated[str, typer.Argument(help="bundled name or YAML path")],
    out_file: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="FILE.mp4",
            help="the side-by-side video [default: out/render/SCENE_LEFT_vs_RIGHT_sSEED.mp4]",
        ),
    ] = None,
    methods: Annotated[
        str, typer.Option(help="two method ids, comma-separated: left,right")
    ] = "impact,cf_astar",
    seed: Annotated[int, typer.Option(min=0, help="trial seed (the same for both)")] = 0,
    costs: Annotated[str, typer.Option(help="cost provider: offline, openai:gpt-4o, ...")] = (
        "offline"
    ),
    time_limit: Annotated[
        float,
        typer.Option(
            "--time-limit", metavar="SECONDS", help="wall-clock seconds each trial may take"
        ),
    ] = 600.0,
) -> None:
    """Two methods' trial videos side by side, in step and labelled (for debugging)."""
    from impact.eval.artifacts import render_side_by_side
    from impact.eval.deadline import check_time_limit
    from impact.eval.methods import resolve_methods
    from impact.eval.result import TrialRequest
    from impact.scene.loader import load_scene
    from impact.semantics.providers import make_provider

    check_time_limit(time_limit, "--time-limit")
    ids = resolve_methods(methods, "--methods")
    if len(ids) != 2 or ids[0] == ids[1]:
        raise InputError(f"--methods {methods!r}: name two different methods, left,right")
    load_scene(scene)
    make_provider(costs)
    if out_file is None:
        left, right = ids
        out_file = Path("out/render") / f"{Path(scene).stem}_{left}_vs_{right}_s{seed}.mp4"
        output_dir(out_file.parent)
    _picture_path(out_file, "--out", ".mp4")
    requests = tuple(TrialRequest(scene=scene, method=m, seed=seed, costs=costs) for m in ids)
    done = render_side_by_side(requests, out_file, time_limit)  # type: ignore[arg-type]
    for r in done.results:
        outcome = r.error or r.plan_message or ("success" if r.success else "failure")
        print(f"{r.method}: {r.ended.value} ({outcome})")
    if not done.frames:
        typer.echo("error: a trial wrote no video (see above); nothing written", err=True)
        raise typer.Exit(EXIT_FAILED)
    print(f"wrote {done.out} ({done.frames} frames)")


@app.command()
@one_line_errors(ValueError, RuntimeError)
def demo(
    scene: Annotated[str, typer.Option(help="bundled name or YAML path")] = DEFAULT_DEMO_SCENE,
    out_dir: Annotated[Path, typer.Option("--out", help="output folder")] = Path("out/demo"),
    seed: Annotated[int, typer.Option(min=0, help="trial seed")] = 0,
    gui: Annotated[bool, typer.Option(help="open PyBullet's window for the camera views")] = False,
) -> None:
    """The main job: offline costs, IMPACT vs collision-free A* on a bundled scene."""
    from impact.eval.demo import run_demo
    from impact.scene.loader import load_scene

    load_scene(scene)
    run_demo(scene, output_dir(out_dir), seed, gui, out)


def _click_exceptions():
    """The click exceptions typer raises (recent typer vendors its own copy of click)."""
    try:
        from typer._click import exceptions
    except ImportError:  # older typer: plain click
        from click import exceptions
    return exceptions


def main() -> None:
    """Entry point: usage errors too become one line and exit 2."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    exc_types = _click_exceptions()
    try:
        code = app(standalone_mode=False)
    except exc_types.UsageError as exc:
        if type(exc).__name__ == "NoArgsIsHelpError" and exc.ctx is not None:
            print(exc.ctx.get_help())
            sys.exit(EXIT_OK)
        where = f"{exc.ctx.command_path}: " if exc.ctx else ""
        message = " ".join(exc.format_message().split())
        print(f"error: {where}{message} (see --help)", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    except (KeyboardInterrupt, getattr(exc_types, "Abort", KeyboardInterrupt)):
        print("error: interrupted", file=sys.stderr)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else EXIT_OK)


if __name__ == "__main__":
    main()
