"""`impact lapp ...`: the LAPP baseline's commands; `register(app)` adds the `lapp` group.

Parse, call the library, print; bad input becomes one line and exit 2 (`one_line_errors`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from impact.errors import one_line_errors
from impact.lapp.train_command import train_command

lapp_app = typer.Typer(
    no_args_is_help=True,
    help="The LAPP baseline (Xie et al., language-conditioned collision function): "
    "its training data and model.",
)


@one_line_errors(RuntimeError)
def data(
    scenes: Annotated[str, typer.Option(help="comma-separated bundled scene names or YAML paths")],
    count: Annotated[int, typer.Option(min=2, help="tool configurations per view")],
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="a new data folder")],
    seed: Annotated[int, typer.Option(min=0, help="seed of the configurations and texts")] = 0,
    trials: Annotated[
        int, typer.Option(min=1, help="views per scene: the worlds of trial seeds 0..T-1")
    ] = 1,
) -> None:
    """Write LAPP training data: every camera's pictures, tool configurations labelled by the
    simulator's contact test, instructions (DIR/lapp_data.npz and DIR/meta.json)."""
    from impact.lapp.data import LappDataOptions, SceneSummary, write_lapp_data

    def report(s: SceneSummary) -> None:
        print(
            f"{s.scene}: {s.views} view(s), {s.configurations} configurations "
            f"({100 * s.touching_share:.1f}% touching), {s.instructions} instructions, "
            f"{s.samples} samples, {100 * s.positive_share:.1f}% label 1, {s.seconds:.1f} s",
            flush=True,
        )

    sources = [s.strip() for s in scenes.split(",") if s.strip()]
    options = LappDataOptions(count=count, seed=seed, trials=trials)
    summary = write_lapp_data(sources, options, out, on_scene=report)
    print(
        f"lapp data: {summary.views} views, {summary.configurations} configurations, "
        f"{summary.samples} samples, {100 * summary.positive_share:.1f}% label 1; wrote "
        f"{summary.data_file} ({summary.data_bytes / 1e6:.2f} MB) and {summary.meta_file}"
    )


lapp_app.command("data")(data)
lapp_app.command("train")(train_command)  # imports scikit-learn only when it runs


def register(app: typer.Typer) -> None:
    """Add the `lapp` group to the `impact` app."""
    app.add_typer(lapp_app, name="lapp")
