"""Scenes of a family: draws from `default_rng([seed, index])`, redrawn until one is valid."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from impact.errors import InputError
from impact.scene.errors import SceneError
from impact.scene.generate.gap import draw_gap
from impact.scene.generate.geometry import Shapes
from impact.scene.generate.knobs import KNOB_MODELS, Knobs, knob_text, make_knobs
from impact.scene.generate.layout import check_layout
from impact.scene.generate.pieces import Draw, Redraw
from impact.scene.generate.ring import draw_ring
from impact.scene.generate.wall import draw_wall
from impact.scene.generate.writer import (
    GeneratedScene,
    object_names,
    scene_name,
    scene_notes,
    scene_yaml,
)
from impact.scene.loader import parse_scene

MIXED_CYCLE = ("ring", "gap", "wall")  # `mixed` scene k is a MIXED_CYCLE[k % 3] scene
MAX_ATTEMPTS = 300  # draws per scene before giving up on the knobs

_DRAWERS: dict[str, Callable[[np.random.Generator, Any, Shapes], Draw]] = {
    "ring": draw_ring,
    "gap": draw_gap,
    "wall": draw_wall,
}


def generate_scene(
    family: str, seed: int, index: int, *, cache_dir: Path | None = None, **knobs: Any
) -> GeneratedScene:
    """Scene `index` of (family, seed, knobs), validated by the loader; InputError if none fits."""
    return _generate_one(family, make_knobs(family, knobs), _check_seed(seed), index, cache_dir)


def generate(
    family: str, count: int, seed: int, *, cache_dir: Path | None = None, **knobs: Any
) -> list[GeneratedScene]:
    """Scenes 0..count-1 of a family; scene k depends on (family, seed, k, knobs) only."""
    model = make_knobs(family, knobs)
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise InputError(f"--count must be a whole number >= 1, got {count!r}")
    seed = _check_seed(seed)
    return [_generate_one(family, model, seed, k, cache_dir) for k in range(count)]


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"--seed must be a whole number >= 0, got {seed!r}")
    return seed


def _generate_one(
    family: str, knobs: Knobs, seed: int, index: int, cache_dir: Path | None
) -> GeneratedScene:
    drawn = MIXED_CYCLE[index % len(MIXED_CYCLE)] if family == "mixed" else family
    sub_knobs = KNOB_MODELS[drawn](start=knobs.start) if family == "mixed" else knobs
    name = scene_name(family, seed, index)
    rng = np.random.default_rng([seed, index])
    shapes = Shapes(cache_dir)
    last = "none"
    for _ in range(MAX_ATTEMPTS):
        try:
            draw = _DRAWERS[drawn](rng, sub_knobs, shapes)
            check_layout(shapes, draw.pieces, sub_knobs.start)
            text = scene_yaml(
                name, draw, sub_knobs.start, scene_notes(family, drawn, seed, index, knobs, draw)
            )
            parse_scene(text, f"{name}.yaml", cache_dir)
        except Redraw as exc:
            last = str(exc)
            continue
        except SceneError as exc:
            last = str(exc.problems[0])
            continue
        names = object_names(draw.pieces)
        roles: dict[str, list[str]] = {}
        for p, n in zip(draw.pieces, names, strict=True):
            roles.setdefault(p.role, []).append(n)
        return GeneratedScene(name, drawn, text, {k: tuple(v) for k, v in roles.items()})
    raise InputError(
        f"{family}: no valid layout for scene {index} (seed {seed}) in {MAX_ATTEMPTS} draws with "
        f"knobs {knob_text(knobs)}; last problem: {last}; widen the ranges"
    )
