"""`impact lapp train DATA --out MODEL`: fit LAPP's collision function on a data folder
(`impact lapp data`), print the held-out scenes' figures, write MODEL (.npz) and its report
MODEL with the suffix .json (e.g. lapp.npz -> lapp.json)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from impact.errors import InputError, literal, one_line_errors


@one_line_errors(RuntimeError)
def train_command(
    data: Annotated[Path, typer.Argument(help="data folder from `impact lapp data`")],
    out: Annotated[Path, typer.Option("--out", metavar="MODEL", help="model file, .npz")],
    seed: Annotated[int, typer.Option(min=0, help="split, subsample and MLP seed")] = 0,
    holdout: Annotated[
        str | None,
        typer.Option(help="comma-separated scene names to hold out; default: 20%, seeded"),
    ] = None,
    max_samples: Annotated[
        int | None,
        typer.Option("--max-samples", min=100, help="training samples kept; default 600000"),
    ] = None,
    glimpse_cameras: Annotated[
        int | None,
        typer.Option(
            "--glimpse-cameras",
            min=0,
            help="cameras (front, left, right) the head sees at each configuration; default 3",
        ),
    ] = None,
) -> None:
    """Train the LAPP collision model; report accuracy, precision and recall on held-out scenes."""
    from dataclasses import replace

    from impact.lapp.train import TrainConfig, train
    from impact.outputs import output_file, write_atomically

    model_path = output_file(out, "--out", (".npz",))
    report_path = model_path.with_suffix(".json")
    names = None
    if holdout is not None:
        names = tuple(n.strip() for n in holdout.split(",") if n.strip())
        if not names:
            raise InputError(f"--holdout {literal(holdout)!r} names no scene")
    config = TrainConfig()
    if max_samples is not None:
        config = replace(config, max_samples=max_samples)
    if glimpse_cameras is not None:
        config = replace(config, glimpse_cameras=glimpse_cameras)
    # train reads and checks the folder first: a bad one fails before the text encoder loads
    model, report = train(data, seed=seed, holdout=names, config=config)
    write_atomically(model_path, model.save)
    text = json.dumps(report.to_json(), indent=2) + "\n"
    write_atomically(report_path, lambda p: p.write_text(text, encoding="utf-8"))
    h, t = report.holdout, report.train
    print(
        f"trained on {len(report.train_scenes)} scenes ({t.samples} samples of "
        f"{report.samples_available}, base rate {t.base_rate:.3f}, accuracy {t.accuracy:.3f}) "
        f"in {report.train_seconds:.1f} s, {report.epochs} epochs (best {report.best_epoch})"
    )
    print(
        f"held-out scenes {', '.join(report.holdout_scenes)}: {h.samples} samples, base rate "
        f"{h.base_rate:.3f}, accuracy {h.accuracy:.3f}, precision {h.precision:.3f}, "
        f"recall {h.recall:.3f} (threshold {report.threshold:g})"
    )
    print(f"wrote {model_path} ({model_path.stat().st_size / 1e6:.2f} MB) and {report_path}")
