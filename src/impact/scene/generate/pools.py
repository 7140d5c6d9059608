"""Asset pools: which assets may be targets, blockers, clutter and stacks; heights in metres."""

from __future__ import annotations

# Pools. Blockers (ring, gap, wall and flank members that are not safe to push) are at least
# BLOCKER_MIN_HEIGHT_M tall: the hand passes over anything lower at a raised travel height
# (0.10 m tool + 0.035 m to the hand's underside), which would make the scene easy. Low fragile
# things (mug, bowls, plate) and low sturdy ones are clutter; low soft ones may be doors.
BLOCKER_MIN_HEIGHT_M = 0.14
SMALL_TARGETS = (
    *("paper_cup", "soup_can", "matcha_can", "mug", "spice_jar", "glue_bottle", "sponge"),
    *("sugar_box", "soda_bottle"),
)
REACH_TARGETS = (
    *SMALL_TARGETS,
    *("mustard_bottle", "ranch_bottle", "spray_bottle", "pudding_box", "wood_blocks"),
)
FRAGILE_BLOCKERS = ("wine_glass", "vase", "glass_bottle", "pitcher")  # cost >= 8, >= 0.21 m tall
HEAVY_BLOCKERS = ("power_drill",)  # cost 6: not fragile, still not to be pushed
SOFT_BLOCKERS = ("chips_bag", "foam_block", "toy_bear", "plush_toy", "cardboard_box")  # cost <= 2
PUSHABLE_BLOCKERS = (*SOFT_BLOCKERS, "soup_can", "matcha_can")  # cost <= 2
MIDDLE_BLOCKERS = (  # cost 3..6
    *("cereal_box", "sugar_box", "volleyball", "spray_bottle", "mustard_bottle", "ranch_bottle"),
    *("soda_bottle", "power_drill", "glue_bottle"),
)
CLUTTER_POOLS = (  # clutter draws a pool, then an asset from it: a third fragile
    (*FRAGILE_BLOCKERS, "mug", "bowl", "bowl_stack", "plate"),
    (*MIDDLE_BLOCKERS, "book_stack", "spice_jar", "wood_blocks", "pickleball"),
    (*PUSHABLE_BLOCKERS, "pudding_box", "sponge"),
)
STACKS = {  # support -> what may stand on it
    "book_stack": ("mug", "wine_glass", "bowl", "spice_jar", "soup_can", "matcha_can", "plush_toy"),
    "cardboard_box": ("mug", "bowl", "spice_jar", "soup_can", "matcha_can", "sponge", "plush_toy"),
    "pudding_box": ("spice_jar", "glue_bottle", "soup_can", "matcha_can"),
}
STACK_CHANCE = 0.25  # share of scenes that try to stand one object on another
MAX_STACK_TOP_M = 0.30  # support + top: keeps stacks within what the bundled scenes' objects reach
