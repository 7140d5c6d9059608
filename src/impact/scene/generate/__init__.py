"""Procedural scene families (ring, gap, wall, mixed) for tuning planner parameters.

Scene k of (family, seed, knobs) draws only from `numpy.random.default_rng([seed, k])`, places
objects by their real footprints, is written as deterministic YAML and must pass the loader's
validation; a draw that fails is redrawn from the same stream. Lengths in metres, yaws in
degrees. The families, knobs and the cost table are documented in docs/scene_families.md.
"""

from __future__ import annotations

from impact.scene.generate.costs import FRAGILE_MIN_COST, PUSHABLE_MAX_COST, REFERENCE_COSTS
from impact.scene.generate.knobs import (
    FAMILIES,
    KNOB_MODELS,
    GapKnobs,
    Knobs,
    RingKnobs,
    WallKnobs,
    knob_text,
    make_knobs,
    parse_knob_args,
)
from impact.scene.generate.pools import (
    BLOCKER_MIN_HEIGHT_M,
    CLUTTER_POOLS,
    FRAGILE_BLOCKERS,
    HEAVY_BLOCKERS,
    MAX_STACK_TOP_M,
    MIDDLE_BLOCKERS,
    PUSHABLE_BLOCKERS,
    REACH_TARGETS,
    SMALL_TARGETS,
    SOFT_BLOCKERS,
    STACK_CHANCE,
    STACKS,
)
from impact.scene.generate.scenes import MAX_ATTEMPTS, MIXED_CYCLE, generate, generate_scene
from impact.scene.generate.writer import (
    GeneratedScene,
    check_out_dir,
    scene_name,
    scene_yaml,
    write_scenes,
)

__all__ = [
    "BLOCKER_MIN_HEIGHT_M",
    "CLUTTER_POOLS",
    "FAMILIES",
    "FRAGILE_BLOCKERS",
    "FRAGILE_MIN_COST",
    "HEAVY_BLOCKERS",
    "KNOB_MODELS",
    "MAX_ATTEMPTS",
    "MAX_STACK_TOP_M",
    "MIDDLE_BLOCKERS",
    "MIXED_CYCLE",
    "PUSHABLE_BLOCKERS",
    "PUSHABLE_MAX_COST",
    "REACH_TARGETS",
    "REFERENCE_COSTS",
    "SMALL_TARGETS",
    "SOFT_BLOCKERS",
    "STACKS",
    "STACK_CHANCE",
    "GapKnobs",
    "GeneratedScene",
    "Knobs",
    "RingKnobs",
    "WallKnobs",
    "check_out_dir",
    "generate",
    "generate_scene",
    "knob_text",
    "make_knobs",
    "parse_knob_args",
    "scene_name",
    "scene_yaml",
    "write_scenes",
]
