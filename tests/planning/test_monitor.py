"""Watching pushes land: perceived footprints against the plan's predicted displacement."""

from __future__ import annotations

from synthetic import disc, make_maps, rect

from impact.planning.monitor import StrayTolerance, strays
from impact.planning.types import Push

S = (60, 80)


def scene(box_at: tuple[int, int], glass_at: tuple[int, int] = (50, 60)):
    bx, by = box_at
    return make_maps(
        S,
        {
            "target": (disc(S, 52, 20, 3), -1),
            "box": (rect(S, bx, bx + 10, by, by + 8), 2),
            "glass": (disc(S, *glass_at, 4), 9),
        },
        "target",
    )


def push(dx_m: float, dy_m: float) -> Push:
    return Push((0.1, 0.3), (0.1 + dx_m, 0.3), "box", (0.2, 0.3), (1.0, 0.0), (dx_m, dy_m), 0.0)


def test_a_push_that_lands_where_predicted_triggers_nothing():
    before, after = scene((20, 30)), scene((30, 30))
    assert strays(before, after, push(0.10, 0.0)) == ()


def test_a_box_that_slid_sideways_strays_and_is_named_first():
    before, after = scene((20, 30)), scene((30, 35))  # 5 cm off the predicted line
    (stray,) = strays(before, after, push(0.10, 0.0))
    assert stray.name == "box" and stray.pushed
    assert abs(stray.off_m - 0.05) < 1e-9


def test_a_box_that_went_only_half_as_far_strays():
    before, after = scene((20, 30)), scene((25, 30))
    (stray,) = strays(before, after, push(0.10, 0.0))
    assert stray.name == "box" and abs(stray.off_m - 0.05) < 1e-9


def test_within_the_tolerance_is_landed():
    before, after = scene((20, 30)), scene((32, 31))  # 2.2 cm off: under 3 cm
    assert strays(before, after, push(0.10, 0.0)) == ()
    assert strays(before, after, push(0.10, 0.0), StrayTolerance(position_m=0.01))


def test_another_object_set_moving_strays_too():
    before, after = scene((20, 30)), scene((30, 30), glass_at=(50, 66))
    (stray,) = strays(before, after, push(0.10, 0.0))
    assert stray.name == "glass" and not stray.pushed


def test_a_box_pushed_half_off_the_map_that_landed_triggers_nothing():
    """A 20-cell box pushed 20 cm to the map's far edge: the cameras see the half left on
    the map, 5 cm short of the whole box's predicted centroid; that is where it should be."""

    def maps(x0: int):
        boxes = {"target": (disc(S, 52, 20, 3), -1), "box": (rect(S, x0, x0 + 20, 30, 38), 2)}
        return make_maps(S, boxes, "target")

    before, after = maps(30), maps(50)
    assert strays(before, after, push(0.20, 0.0)) == ()
    short = maps(40)  # 10 cm short: all of it still on the map, its centre 5 cm short
    (stray,) = strays(before, short, push(0.20, 0.0))
    assert stray.name == "box" and abs(stray.off_m - 0.05) < 1e-9
