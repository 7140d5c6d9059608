"""The `impact costs` and `impact export-replay` commands; `register(app)` adds them."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, TypeVar

import typer

from impact.errors import one_line_errors
from impact.semantics.errors import CostError

EXIT_FAILED, EXIT_BAD_INPUT = 1, 2
F = TypeVar("F", bound=Callable)


_one_line_errors = one_line_errors(CostError)


def _fmt(x: float, pattern: str = "{:.2f}") -> str:
    return "n/a" if math.isnan(x) else pattern.format(x)


@_one_line_errors
def costs(
    scene: Annotated[str, typer.Argument(help="bundled name or YAML path")],
    costs: Annotated[
        str,
        typer.Option(
            "--costs",
            help="offline | openai[:MODEL] | anthropic[:MODEL] | ollama[:MODEL] | "
            "manual:FILE | replay:FILE",
        ),
    ] = "offline",
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    prompt: Annotated[
        Path | None, typer.Option(help="prompt template file with {object_list}")
    ] = None,
    base_url: Annotated[
        str | None, typer.Option(help="OpenAI-compatible server, Anthropic endpoint, Ollama host")
    ] = None,
    api_key_env: Annotated[
        str | None, typer.Option(help="environment variable holding the API key")
    ] = None,
    samples: Annotated[int, typer.Option(min=1, max=50, help="ask K times, take medians")] = 1,
    fallback: Annotated[
        str, typer.Option(help="on a provider failure: 'none' (fail) or 'offline'")
    ] = "none",
    timeout: Annotated[
        float, typer.Option(min=0.001, help="seconds per HTTP attempt, connect to last byte")
    ] = 60.0,
    cache: Annotated[Path | None, typer.Option(help="answer cache folder")] = None,
    no_cache: Annotated[bool, typer.Option("--no-cache", help="neither read nor write")] = False,
    seed: Annotated[
        int, typer.Option(min=0, help="trial seed (pose jitter of the rendered view)")
    ] = 0,
    image_out: Annotated[
        Path | None,
        typer.Option(help="also write the marked image the model sees (.png, .jpg)"),
    ] = None,
) -> None:
    """Object costs (0..10, target -1) beside the scene's reference costs, and the agreement."""
    from rich.console import Console
    from rich.table import Table

    from impact.outputs import IMAGE_SUFFIXES, output_file, write_atomically
    from impact.scene.loader import load_scene
    from impact.semantics.agreement import scene_agreement
    from impact.semantics.config import CostConfig
    from impact.semantics.errors import CostInputError
    from impact.semantics.prompt import load_template
    from impact.semantics.providers import make_provider
    from impact.semantics.rating import build_request, rate_scene

    if fallback not in ("none", "offline"):
        raise CostInputError(f"--fallback {fallback!r}: expected 'none' or 'offline'")
    if image_out is not None:  # before the scene is rendered or a model is paid
        output_file(image_out, "--image-out", IMAGE_SUFFIXES)
    config = CostConfig(
        timeout_s=timeout,
        samples=samples,
        fallback=fallback,
        base_url=base_url,
        api_key_env=api_key_env,
        use_cache=not no_cache,
        cache_dir=cache,
    )
    template = load_template(prompt)
    spec = load_scene(scene)
    provider = make_provider(costs, config)
    from impact.sim.world import World  # after the input checks: pybullet prints a banner

    with World.create(spec, seed=seed) as world:
        observation = world.observe()
    if image_out is not None:
        from PIL import Image

        _, marked = build_request(spec, observation, template)
        write_atomically(image_out, lambda tmp: Image.fromarray(marked.image).save(tmp))
    result = rate_scene(spec, observation, provider, config, template)
    for warning in result.warnings:
        typer.echo(f"warning: {warning}", err=True)
    if as_json:
        typer.echo(json.dumps(result.to_json()))
        return
    out = Console()
    table = Table(
        "#", "object", "cost", "reference", "diff", title=f"{spec.name}: {result.provider}"
    )
    for name, cost in result.costs.items():
        ref = result.reference[name]
        number = result.numbers.get(name)
        diff = "" if name == result.target else f"{cost - ref:+d}"
        table.add_row(str(number) if number else "target", name, str(cost), str(ref), diff)
    out.print(table)
    a = scene_agreement(result.costs, result.reference)
    high = "n/a" if a.high_total == 0 else f"{round(a.high_recall * a.high_total)}/{a.high_total}"
    out.print(
        f"agreement over {a.n} objects: MAE {_fmt(a.mae)}, Spearman {_fmt(a.spearman)}, "
        f"high-cost recall {high}, same low/high side {_fmt(a.split_agreement * 100, '{:.0f}%')}",
        markup=False,
        highlight=False,
    )


@_one_line_errors
def export_replay(
    out: Annotated[Path, typer.Option("--out", help="replay file to write (JSON)")],
    cache: Annotated[Path | None, typer.Option(help="answer cache folder")] = None,
    provider: Annotated[
        str | None, typer.Option(help="only this provider's answers, e.g. openai:gpt-4o")
    ] = None,
) -> None:
    """Turn cached VLM answers into a `replay:FILE` for `--costs`, usable with no API access."""
    from impact.outputs import output_file
    from impact.semantics.cache import AnswerCache
    from impact.semantics.config import default_cache_dir
    from impact.semantics.errors import CostInputError
    from impact.semantics.replay import replay_entries, write_replay

    output_file(out, "--out")
    root = cache if cache is not None else default_cache_dir()
    entries = replay_entries(AnswerCache(root), secrets=_keys_in_environment())
    if not entries:  # nothing is written, so an existing --out file stays as it was
        raise CostInputError(f"--cache {root}: no cached answers there")
    if provider is not None:
        entries = [e for e in entries if e.source == provider]
        if not entries:
            raise CostInputError(f"--provider {provider}: no cached answers of that provider")
    write_replay(entries, out)
    count = len(entries)
    typer.echo(f"wrote {count} answer{'s' if count != 1 else ''} to {out}")


def _keys_in_environment() -> tuple[str, ...]:
    """The providers' API keys set here: redacted once more from exported replies (a cache
    written by an older version may hold a key a server echoed)."""
    import os

    names = ("OPENAI_API_KEY", "ANTHROPIC_API_KEY", "OLLAMA_API_KEY", "GEMINI_API_KEY")
    return tuple(v.strip() for n in names if (v := os.environ.get(n, "")).strip())


def register(app: typer.Typer) -> None:
    """Add `costs` and `export-replay` to the `impact` app."""
    app.command("costs")(costs)
    app.command("export-replay")(export_replay)
