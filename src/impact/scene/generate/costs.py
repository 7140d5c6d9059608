"""Reference costs of contact per asset, 0 (harmless) .. 10 (must not touch), and cutoffs."""

from __future__ import annotations

# Human judgement of how bad contact with each asset is, 0 (harmless) .. 10 (must not touch).
# One reason per row is in docs/scene_families.md; a test checks every catalogue key is here.
REFERENCE_COSTS: dict[str, int] = {
    "book_stack": 4,
    "bowl": 7,
    "bowl_stack": 9,
    "cardboard_box": 2,
    "cereal_box": 3,
    "chips_bag": 1,
    "foam_block": 0,
    "glass_bottle": 8,
    "glue_bottle": 3,
    "matcha_can": 2,
    "mug": 7,
    "mustard_bottle": 3,
    "paper_cup": 2,
    "pickleball": 3,
    "pitcher": 8,
    "plate": 8,
    "plush_toy": 1,
    "power_drill": 6,
    "pudding_box": 2,
    "ranch_bottle": 4,
    "soda_bottle": 4,
    "soup_can": 2,
    "spice_jar": 6,
    "sponge": 0,
    "spray_bottle": 5,
    "sugar_box": 3,
    "toy_bear": 1,
    "vase": 9,
    "volleyball": 4,
    "wine_glass": 9,
    "wood_blocks": 3,
}

FRAGILE_MIN_COST = 7  # unsafe objects are chosen among objects at least this costly
PUSHABLE_MAX_COST = 2  # doors and safe wall members cost at most this
