"""Contact-aware A* and its variants on hand-made maps with known answers."""

from __future__ import annotations

import dataclasses
import heapq
import math

import numpy as np
import pytest
from astar_oracle import PythonLoopSearch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from synthetic import disc, make_maps, rect

from impact.planning.astar import AStarOptions, ContactAwareAStar, _Search
from impact.planning.config import AStarConfig, Budget, MotionConfig
from impact.planning.descent import start_states
from impact.planning.layers import _blocked_shifts, build_layers, penalised_cost_to_go
from impact.planning.types import (
    MapKind,
    PlanProblem,
    PlanStatus,
    Push,
    Rotate,
    ToolPose,
    Transit,
)

IMPACT = AStarOptions("impact")
NODIR = AStarOptions("astar_nodir", map_kind=MapKind.M, directional=False)
CF = AStarOptions("cf_astar", allow_push=False, collision_free=True)


# Hand-made maps lie in no robot's frame (their origin is the base axis): the arm's reach
# is not checked on them (`MotionConfig.arm_reach`; tests/planning/test_reach.py checks it).
HAND_MADE = MotionConfig(arm_reach=False)
# The hand-made objects stand 0.09 m tall: at the raised travel height (0.10 m) the
# fingertips pass over them. Tests of the planar search plan at the base height only.
BASE_ONLY = MotionConfig(raised_travel_heights_m=(), arm_reach=False)


def solve(maps, start, options=IMPACT, config=None, motion=BASE_ONLY, budget=None):
    problem = PlanProblem(
        maps, start, config=config or AStarConfig(), motion=motion, budget=budget or Budget()
    )
    return ContactAwareAStar(options).plan(problem, np.random.default_rng(0))


def cells_on_path(maps, result) -> set[tuple[int, int]]:
    """Grid cells the tool centre passes through (waypoints densely interpolated)."""
    cells = set()
    pts = result.path_xy()
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        for t in np.linspace(0, 1, 50):
            x, y = a + t * (b - a)
            cells.add(maps.grid.cell_of_xy(x, y))
    return cells


# A soft box fills the gap of a high-cost wall; a detour round the wall's end exists.
S = (60, 120)
WALL = {
    "target": (disc(S, 54, 30, 3), -1),
    "wall_a": (rect(S, 26, 30, 0, 48), 9),
    "wall_b": (rect(S, 26, 30, 72, 110), 9),  # the detour: round its end, y 110..120
    "box": (rect(S, 23, 33, 48, 72), 2),
}
WALL_START = ToolPose(0.08, 0.60, 0.0)


@pytest.fixture(scope="module")
def wall_maps():
    return make_maps(S, WALL, "target")


@pytest.mark.parametrize("move_contact", ["brush", "no_deeper"])
def test_pushes_the_soft_box_when_the_detour_costs_more(wall_maps, move_contact: str):
    result = solve(wall_maps, WALL_START, config=AStarConfig(move_contact=move_contact))
    assert result.status is PlanStatus.FOUND
    pushes = [p for p in result.primitives if isinstance(p, Push)]
    assert [p.object for p in pushes] == ["box"]
    assert pushes[0].displacement[0] > 0.10  # driven forward, out of the gap


def test_detours_when_pushing_costs_more(wall_maps):
    result = solve(wall_maps, WALL_START, config=AStarConfig(lambda_p=300.0))
    assert result.status is PlanStatus.FOUND
    assert not any(isinstance(p, Push) for p in result.primitives)
    box = wall_maps.footprints["box"]
    assert not any(box[c] for c in cells_on_path(wall_maps, result) if 0 <= c[0] < S[0])


def test_collision_free_takes_the_detour_and_costs_no_less(wall_maps):
    free = solve(wall_maps, WALL_START, CF)
    contact = solve(wall_maps, WALL_START)
    assert free.status is PlanStatus.FOUND
    assert not any(isinstance(p, Push) for p in free.primitives)
    assert contact.cost.total <= free.cost.total + 1e-9


# A soft box closes the only way to the target; a wine glass stands right behind it.
G = (70, 90)
GLASS = {
    "target": (disc(G, 62, 45, 3), -1),
    "box": (rect(G, 25, 33, 30, 60), 2),
    "glass": (disc(G, 40, 45, 4), 9),
    "wall_l": (rect(G, 20, 36, 0, 28), 9),
    "wall_r": (rect(G, 20, 36, 62, 90), 9),
}


def pushed_into(maps, result, obstacle: str) -> bool:
    """Does a push in the plan sweep its object over `obstacle`'s footprint?"""
    hit = False
    for p in result.primitives:
        if not isinstance(p, Push):
            continue
        fp = maps.footprints[p.object]
        cells = np.argwhere(fp)
        dx, dy = (np.asarray(p.displacement) / maps.grid.cell_m).round().astype(int)
        for t in np.linspace(0, 1, 20):
            moved = cells + np.round([t * dx, t * dy]).astype(int)
            ok = (moved >= 0).all(axis=1) & (moved < maps.footprints[obstacle].shape).all(axis=1)
            if maps.footprints[obstacle][tuple(moved[ok].T)].any():
                hit = True
    return hit


def test_impact_refuses_the_push_into_the_glass_that_nodir_takes():
    """The only way in is pushing the box, and every push drives it into the glass: the
    planner without directional safety pushes; IMPACT, on the same map, refuses."""
    maps = make_maps(G, GLASS, "target")
    start = ToolPose(0.08, 0.45, 0.0)
    assert solve(maps, start, CF).status is PlanStatus.NO_PATH  # contact is unavoidable
    nodir = solve(maps, start, NODIR)  # 83,000 expansions
    assert nodir.status is PlanStatus.FOUND
    assert [p.object for p in nodir.primitives if isinstance(p, Push)] == ["box"]
    assert pushed_into(maps, nodir, "glass")
    unchecked = AStarOptions("unchecked", directional=False)  # on M'
    assert pushed_into(maps, solve(maps, start, unchecked), "glass")
    result = solve(maps, start)
    assert result.status is PlanStatus.NO_PATH
    assert not pushed_into(maps, result, "glass")


# Two high-cost objects leave a gap wider than the hand's thin side, narrower than its long one.
N = (60, 80)
GAP = {
    "target": (disc(N, 52, 40, 3), -1),
    "left": (rect(N, 25, 33, 0, 34), 9),
    "right": (rect(N, 25, 33, 46, 80), 9),  # gap: y 34..45 = 12 cells
}


def test_narrow_gap_is_passed_only_by_rotating():
    maps = make_maps(N, GAP, "target")
    result = solve(maps, ToolPose(0.08, 0.40, 0.0))
    assert result.status is PlanStatus.FOUND
    assert any(isinstance(p, Rotate) for p in result.primitives)
    no_turning = solve(maps, ToolPose(0.08, 0.40, 0.0), config=AStarConfig(yaw_bins=1))
    assert no_turning.status is PlanStatus.NO_PATH


def test_walled_in_target_has_no_path_quickly():
    walls = {
        "target": (disc(N, 45, 40, 3), -1),
        "ring": (disc(N, 45, 40, 14) & ~disc(N, 45, 40, 9), 8),
    }
    maps = make_maps(N, walls, "target")
    for options in (IMPACT, NODIR, CF):
        result = solve(maps, ToolPose(0.08, 0.40, 0.0), options)
        assert result.status is PlanStatus.NO_PATH, options.name
        assert result.expansions < 200_000


def test_soft_wall_blocks_collision_free_but_impact_pushes_through():
    """A U of high-cost objects around the target, its mouth blocked by a soft box that can
    be pushed aside onto free table: no contact-free way in, one safe push."""
    u = rect(N, 34, 58, 22, 28) | rect(N, 34, 58, 52, 58) | rect(N, 52, 58, 22, 58)
    walls = {
        "target": (disc(N, 44, 40, 3), -1),
        "u": (u, 8),
        "soft": (rect(N, 22, 34, 20, 60), 1),  # across the mouth, overhanging both arms
    }
    maps = make_maps(N, walls, "target")
    assert solve(maps, ToolPose(0.08, 0.40, 0.0), CF).status is PlanStatus.NO_PATH
    result = solve(maps, ToolPose(0.08, 0.40, 0.0))
    assert result.status is PlanStatus.FOUND
    assert [p.object for p in result.primitives if isinstance(p, Push)]
    assert not pushed_into(maps, result, "u")


def test_with_no_push_left_the_arrangement_is_its_own_cost_to_go():
    """h relaxes the pushable objects away; once no push is left they cannot move, so the
    arrangement's own cost-to-go is used: infinite where the soft box plugs the only way
    in, never below h, and the plan still pushes the box (one push, within max_pushes)."""
    u = rect(N, 34, 58, 22, 28) | rect(N, 34, 58, 52, 58) | rect(N, 52, 58, 22, 58)
    walls = {
        "target": (disc(N, 44, 40, 3), -1),
        "u": (u, 8),
        "soft": (rect(N, 22, 34, 20, 60), 1),
    }
    maps = make_maps(N, walls, "target")
    problem = PlanProblem(maps, ToolPose(0.08, 0.40, 0.0), motion=HAND_MADE)
    layers = build_layers(
        maps, maps.M_prime, ("soft",), ("u",), problem.gripper, problem.config, arm_reach=False
    )
    search = _Search(layers, problem, IMPACT, 0.0)
    start = search.state(*maps.grid.cell_of_xy(0.08, 0.40), 0, ((0, 0),))
    at = start[0] * search.ny + start[1]
    final = search.cost_to_go(start[3])
    assert math.isfinite(search.h[at]) and math.isinf(final[at])
    finite = [(f, h) for f, h in zip(final, search.h, strict=True) if math.isfinite(f)]
    assert finite and all(f >= h - 1e-9 for f, h in finite)
    for max_pushes in (1, 2):
        config = AStarConfig(max_pushes=max_pushes)
        result = solve(maps, ToolPose(0.08, 0.40, 0.0), config=config)
        assert result.status is PlanStatus.FOUND
    config = AStarConfig(max_pushes=0)
    no_push = solve(maps, ToolPose(0.08, 0.40, 0.0), config=config)
    assert no_push.status is PlanStatus.NO_PATH


def test_an_object_under_the_start_is_passed_by_a_transit_first():
    """The start stands over "left" (8 cm tall, far below the 0.30 m start height): the
    plan flies from the start to the nearest free descent point, comes down there, and
    goes on; the transit is priced λ_m per cell flown."""
    maps = make_maps(N, GAP, "target")
    start = ToolPose(0.29, 0.10, 0.0)  # over "left"
    result = solve(maps, start)
    assert result.status is PlanStatus.FOUND
    transit = result.primitives[0]
    assert isinstance(transit, Transit)
    assert transit.start == pytest.approx((0.29, 0.10))
    assert transit.height_m == pytest.approx(0.30)
    flown = math.hypot(transit.end[0] - 0.29, transit.end[1] - 0.10) / maps.grid.cell_m
    assert result.cost.transit >= AStarConfig().lambda_m * (flown - 1)
    # The waypoints fly at the transit height, then descend at the descent point.
    w = result.waypoints
    assert (w[0].x, w[0].y, w[0].z) == pytest.approx((0.29, 0.10, 0.30))
    assert (w[1].x, w[1].y, w[1].z) == pytest.approx((*transit.end, 0.30))
    assert (w[2].x, w[2].y) == pytest.approx(transit.end) and w[2].z < 0.30
    # No transit where the start is free.
    free = solve(maps, ToolPose(0.10, 0.40, 0.0))
    assert free.status is PlanStatus.FOUND
    assert not any(isinstance(p, Transit) for p in free.primitives)


def test_a_start_at_the_edge_of_the_map_descends_inside_it():
    """At x = 0.01 m the hand reaches off the map at every yaw: still a plan."""
    maps = make_maps(N, GAP, "target")
    result = solve(maps, ToolPose(0.01, 0.40, 0.0))
    assert result.status is PlanStatus.FOUND
    assert isinstance(result.primitives[0], Transit)
    assert result.primitives[0].end[0] > 0.02


def test_a_start_inside_a_tall_object_is_refused_with_its_reason():
    maps = make_maps(N, GAP, "target", height_cells=35)  # 0.36 m tall walls
    result = solve(maps, ToolPose(0.29, 0.10, 0.0))
    assert result.status is PlanStatus.INVALID_START
    assert "inside 'left'" in result.message


def test_waypoints_start_at_the_start_pose_and_end_at_the_target(wall_maps):
    result = solve(wall_maps, WALL_START)
    first, last = result.waypoints[0], result.waypoints[-1]
    assert (first.x, first.y) == pytest.approx((WALL_START.x, WALL_START.y))
    assert first.z == pytest.approx(0.30)
    target = np.argwhere(wall_maps.footprints["target"])
    centres = wall_maps.grid.cell_centre_xy(target[:, 0], target[:, 1])
    gap = np.hypot(centres[:, 0] - last.x, centres[:, 1] - last.y).min()
    assert gap <= math.hypot(0.03, 0.1025) + 0.01  # the gripper reaches it from there


def test_same_problem_same_plan(wall_maps):
    a = solve(wall_maps, WALL_START)
    b = solve(wall_maps, WALL_START)
    assert a.primitives == b.primitives and a.waypoints == b.waypoints


def dijkstra_cost(search: PythonLoopSearch, start, g0: float = 0.0) -> float:
    """Optimal cost to any goal state, by plain Dijkstra over the same successor graph."""
    dist = {start: g0}
    heap = [(g0, 0, start)]
    tie = 0
    pushes = (0,) * search.n_obj
    while heap:
        d, _, s = heapq.heappop(heap)
        if d > dist[s] + 1e-12:
            continue
        if search.L.goal[s[2]][s[0], s[1]]:
            return d
        for s2, c, _, _ in search.successors(s, pushes):
            if d + c < dist.get(s2, math.inf) - 1e-12:
                dist[s2] = d + c
                tie += 1
                heapq.heappush(heap, (d + c, tie, s2))
    return math.inf


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    blocks=st.lists(
        st.tuples(st.integers(8, 30), st.integers(0, 36), st.integers(2, 8), st.integers(2, 10)),
        max_size=4,
    ),
    bins=st.sampled_from([1, 4]),
)
def test_astar_cost_equals_dijkstra_without_pushes(blocks, bins):
    shape = (40, 44)
    objects = {"target": (disc(shape, 34, 22, 2), -1)}
    for k, (x, y, w, h) in enumerate(blocks):
        objects[f"b{k}"] = (rect(shape, x, x + w, y, y + h) & ~disc(shape, 34, 22, 4), 7)
    objects = {n: v for n, v in objects.items() if v[0].any()}
    maps = make_maps(shape, objects, "target")
    config = AStarConfig(yaw_bins=bins)
    problem = PlanProblem(maps, ToolPose(0.05, 0.22, 0.0), config=config, motion=BASE_ONLY)
    result = ContactAwareAStar(CF).plan(problem, np.random.default_rng(0))
    others = tuple(n for n in maps.names if n != "target")
    layers = build_layers(maps, maps.M_prime, (), others, problem.gripper, config, arm_reach=False)
    search = PythonLoopSearch(layers, problem, CF, 0.0)
    sources, _ = start_states(search, *maps.grid.cell_of_xy(0.05, 0.22), 0)
    best = min((dijkstra_cost(search, s, g0) for s, g0 in sources), default=math.inf)
    if math.isinf(best):
        assert result.status is PlanStatus.NO_PATH
    else:
        assert result.status is PlanStatus.FOUND
        assert result.cost.total == pytest.approx(best, abs=1e-6)


def test_tall_objects_also_block_the_wrist():
    """Link 7 sits 0.104 m above the tool: a gap the hand fits through sideways stops it
    only when the objects on either side are tall enough to meet link 7."""
    narrow = {  # 8 cells: wider than the hand's thin side (7), narrower than link 7 (9)
        "target": (disc(N, 52, 40, 3), -1),
        "left": (rect(N, 25, 33, 0, 36), 9),
        "right": (rect(N, 25, 33, 44, 80), 9),
    }
    short = make_maps(N, narrow, "target", height_cells=8)
    tall = make_maps(N, narrow, "target", height_cells=20)
    assert solve(short, ToolPose(0.08, 0.40, 0.0)).status is PlanStatus.FOUND
    assert solve(tall, ToolPose(0.08, 0.40, 0.0)).status is PlanStatus.NO_PATH


def test_the_hand_passes_over_low_objects_where_only_the_fingers_meet_them():
    """A 5-cell gap is narrower than the hand's thin side (7) and wider than the fingers (3):
    between objects lower than the hand (0.035 m above the tool at travel height 0.04 m) the
    fingers pass it; between objects that reach the hand, nothing does."""
    gap = {
        "target": (disc(N, 52, 40, 3), -1),
        "left": (rect(N, 25, 33, 0, 38), 9),
        "right": (rect(N, 25, 33, 43, 80), 9),
    }
    low = make_maps(N, gap, "target", height_cells=4)  # top 0.05 m
    high = make_maps(N, gap, "target", height_cells=8)  # top 0.09 m
    assert solve(low, ToolPose(0.08, 0.40, 0.0)).status is PlanStatus.FOUND
    assert solve(high, ToolPose(0.08, 0.40, 0.0)).status is PlanStatus.NO_PATH


@pytest.mark.parametrize("graze", [0, 1], ids=["overlap", "graze"])
@pytest.mark.parametrize("shift", [(0, 0), (0, 9), (-4, -13), (7, 3)])
def test_tabulated_placements_equal_the_per_state_penalty(wall_maps, shift, graze):
    """The search prices moves from a table per arrangement D and pushes with `penalty`:
    both must give the same P(s), and agree on which placements are invalid."""
    config = AStarConfig(graze_margin_cells=graze)
    problem = PlanProblem(wall_maps, WALL_START, config=config, motion=HAND_MADE)
    layers = build_layers(
        wall_maps, wall_maps.M_prime, ("box",), ("wall_a", "wall_b"), problem.gripper,
        problem.config, arm_reach=False,
    )  # fmt: skip
    search = _Search(layers, problem, IMPACT, 0.0)
    disp = (shift,)
    table, _ = search.placements(search.state(0, 0, 0, disp)[3])
    rng = np.random.default_rng(0)
    nx, ny = layers.shape
    seen = set()
    for _ in range(3000):
        i, j, b = int(rng.integers(1, nx - 1)), int(rng.integers(1, ny - 1)), int(rng.integers(12))
        p = search.penalty(i, j, b, disp)
        tabulated = table[b][i * ny + j]
        seen.add((p is None, p is not None and p > 0))
        if p is None:
            assert math.isinf(tabulated)
        else:
            assert tabulated == pytest.approx(p, abs=1e-12)
    assert seen == {(True, False), (False, False), (False, True)}  # invalid, free, priced


def _invalid_at(maps, tool_cell, bins=12):
    layers = build_layers(
        maps,
        maps.M_prime,
        (),
        ("post",),
        PlanProblem(maps, ToolPose(0.1, 0.1, 0)).gripper,
        AStarConfig(yaw_bins=bins),
        arm_reach=False,
    )
    return [bool(inv[tool_cell]) for inv in layers.invalid]


@pytest.mark.parametrize(
    ("side", "height_cells", "blocked"),
    [(+1, 30, True), (-1, 30, False), (+1, 8, False)],
)
def test_joint_6_housing_meets_tall_objects_on_one_side_only(side, height_cells, blocked):
    """A 2 cm post 8 cm behind the tool and 9 cm to its left (counter-clockwise of the line
    from the robot base) stands under joint 6's housing (0.20-0.22 m up): it blocks the
    tool there when it is 0.31 m tall, not when it is on the right or 0.09 m tall. The hand
    itself (0.03 m across its thin side, 0.10 m along) is clear of it at every yaw."""
    shape = (90, 60)
    tool = (60, 20)  # x 0.605 m, y 0.205 m: bearing 18.7° from the base at the origin
    b = math.atan2(0.205, 0.605)
    u, n = np.array([math.cos(b), math.sin(b)]), np.array([-math.sin(b), math.cos(b)])
    px, py = np.array([0.605, 0.205]) - 0.08 * u + side * 0.09 * n
    post = disc(shape, round(px / 0.01 - 0.5), round(py / 0.01 - 0.5), 1)
    objects = {"target": (disc(shape, 80, 50, 2), -1), "post": (post, 9)}
    maps = make_maps(shape, objects, "target", height_cells=height_cells)
    bins = _invalid_at(maps, tool)
    assert all(bins) if blocked else not any(bins)


def _with_low_wall(height_cells_wall: int):
    """A target 0.12 m tall behind a high-cost wall across the whole map, the wall cut
    down to `height_cells_wall` cells."""
    shape = (60, 60)
    objects = {"target": (disc(shape, 48, 30, 4), -1), "wall": (rect(shape, 28, 32, 0, 60), 9)}
    maps = make_maps(shape, objects, "target", height_cells=11)
    wall = objects["wall"][0]
    empty = maps.labels[0, 0, 20]
    maps.labels[wall, 1 + height_cells_wall :] = empty
    return maps


def test_the_gripper_passes_over_what_stays_below_its_fingertips_at_a_raised_height():
    """A 0.05 m wall closes the map at the base travel height (0.04 m); at the raised
    height (0.10 m, which the 0.12 m target reaches) the fingertips pass 4 cm over it, so
    the plan goes there. Without raised heights there is no path."""
    from impact.planning.astar import objects_under, travel_heights

    maps = _with_low_wall(4)
    start = ToolPose(0.10, 0.30, 0.0)
    assert travel_heights(PlanProblem(maps, start)) == [0.10, 0.04]
    assert objects_under(maps, 0.10) == {"wall"} and objects_under(maps, 0.04) == set()
    raised = solve(maps, start, motion=HAND_MADE)
    assert raised.status is PlanStatus.FOUND
    assert {round(w.z, 3) for w in raised.waypoints[1:]} == {0.10}
    assert solve(maps, start).status is PlanStatus.NO_PATH  # the base height only


def _low_target_behind_a_low_wall(beside: bool):
    """A 0.06 m target behind a 0.05 m high-cost wall across the map; with `beside`, a
    0.09 m high-cost ring stands round the target, closer than the fingers' half-length."""
    shape = (60, 60)
    objects = {"target": (disc(shape, 46, 30, 1), -1), "wall": (rect(shape, 28, 32, 0, 60), 9)}
    if beside:
        objects["ring"] = (disc(shape, 46, 30, 12) & ~disc(shape, 46, 30, 2), 9)
    maps = make_maps(shape, objects, "target", height_cells=8)
    empty = maps.labels[0, 0, 20]
    maps.labels[objects["wall"][0], 1 + 4 :] = empty
    maps.labels[objects["target"][0], 1 + 5 :] = empty
    return maps


def test_a_low_target_is_reached_from_a_raised_height_by_a_checked_last_descent():
    """A 0.06 m target behind a 0.05 m wall: the base height meets the wall; the raised
    height (0.10 m) passes over it and comes straight down over the target at the end.
    Where a post beside the target would meet the gripper on its way down, the descent is
    refused and there is no plan; without the checked descent (`descend_to_target` off) a
    raised height is not tried for a target this low."""
    from impact.planning.astar import travel_heights

    maps = _low_target_behind_a_low_wall(beside=False)
    start = ToolPose(0.10, 0.30, 0.0)
    off = AStarConfig(descend_to_target=False)
    assert travel_heights(PlanProblem(maps, start, config=off)) == [0.04]
    assert travel_heights(PlanProblem(maps, start)) == [0.10, 0.04]
    assert solve(maps, start, config=off, motion=HAND_MADE).status is PlanStatus.NO_PATH
    found = solve(maps, start, motion=HAND_MADE)
    assert found.status is PlanStatus.FOUND
    zs = [round(w.z, 3) for w in found.waypoints[1:]]
    assert zs[0] == 0.10 and zs[-1] < 0.06  # travels raised, ends down at touch height
    assert all(z == 0.10 for z in zs[: zs.index(zs[-1])])  # only the last leg comes down
    x, y = found.waypoints[-1].x, found.waypoints[-1].y
    assert maps.grid.cell_of_xy(x, y)[0] >= 38  # came down beyond the wall
    walled = _low_target_behind_a_low_wall(beside=True)
    assert solve(walled, start, motion=HAND_MADE).status is PlanStatus.NO_PATH


def _cells_under_gripper(maps, footprint, x: float, y: float, yaw: float) -> int:
    """How many cells of `footprint` the hand covers with the tool at (x, y, yaw)."""
    from impact.planning.gripper import GripperFootprint

    k = GripperFootprint().kernel(yaw, maps.grid.cell_m)
    r = k.shape[0] // 2
    i, j = maps.grid.cell_of_xy(x, y)
    padded = np.pad(footprint, r)
    return int((padded[i : i + 2 * r + 1, j : j + 2 * r + 1] & k).sum())


def test_moves_that_may_not_press_deeper_never_brush_a_pushable_object():
    """The only way to the target runs between a high-cost wall and a soft box, 20 cells
    apart (a second wall closes the way round the box): the hand, 21 cells long across the
    way (one yaw bin: it cannot turn; no pushes), passes only by brushing the box (allowed:
    at most 12 cells). With `move_contact: no_deeper` (and "leave") no Move may put more of
    the box under the hand, so no plan exists."""
    shape = (60, 120)
    box = rect(shape, 24, 31, 69, 80)
    objects = {
        "target": (disc(shape, 54, 60, 3), -1),
        "box": (box, 2),
        "wall": (rect(shape, 20, 36, 0, 49), 9),
        "wall_beyond": (rect(shape, 20, 36, 80, 120), 9),
    }
    maps = make_maps(shape, objects, "target")
    start = ToolPose(0.08, 0.60, 0.0)
    one_yaw = AStarConfig(yaw_bins=1, max_pushes=0)

    def worst(result) -> int:
        assert result.status is PlanStatus.FOUND
        assert not any(isinstance(p, Push) for p in result.primitives)
        return _near_cells(maps, box, result, 0)

    assert worst(solve(maps, start, config=one_yaw)) > 0  # brushes the box on the way
    for rule in ("no_deeper", "leave"):
        strict = one_yaw.model_copy(update={"move_contact": rule})
        assert solve(maps, start, config=strict).status is PlanStatus.NO_PATH


@pytest.mark.parametrize("motion", [BASE_ONLY, HAND_MADE], ids=["base", "raised"])
def test_an_avoided_object_is_neither_pushed_nor_passed_over(wall_maps, motion):
    """The soft box in the wall's gap (0.09 m tall: at the raised height of 0.10 m the
    fingertips pass over it) is a fixed obstacle with `avoid` at either height: the plan
    takes the detour round the wall's end, and the tool never crosses the box."""
    problem = PlanProblem(wall_maps, WALL_START, motion=motion, avoid=frozenset({"box"}))
    result = ContactAwareAStar(IMPACT).plan(problem, np.random.default_rng(0))
    assert result.status is PlanStatus.FOUND
    assert not any(isinstance(p, Push) for p in result.primitives)
    box = wall_maps.footprints["box"]
    crossed = [c for c in cells_on_path(wall_maps, result) if 0 <= c[0] < S[0] and box[c]]
    assert crossed == []


def test_the_budget_message_names_the_limit_that_ended_the_search(wall_maps):
    budget = Budget(steps=50, arrangement_steps=0)
    problem = PlanProblem(wall_maps, WALL_START, motion=BASE_ONLY, budget=budget)
    result = ContactAwareAStar(IMPACT).plan(problem, np.random.default_rng(0))
    assert result.status is PlanStatus.BUDGET_EXHAUSTED and result.expansions == 50
    assert result.message == "the 50-step budget ran out after 50 expansions and 1 arrangement"


def test_each_arrangement_built_counts_against_the_step_budget(wall_maps):
    """The wall's box is pushable: the search builds a table per arrangement it pops,
    each `arrangement_steps` of the budget, so the same budget ends it after fewer
    expansions."""

    def run(arrangement_steps):
        budget = Budget(steps=3000, arrangement_steps=arrangement_steps)
        problem = PlanProblem(wall_maps, WALL_START, motion=BASE_ONLY, budget=budget)
        return ContactAwareAStar(IMPACT).plan(problem, np.random.default_rng(0))

    free, priced = run(0), run(1000)
    assert free.status is PlanStatus.BUDGET_EXHAUSTED and free.expansions == 3000
    assert priced.status is PlanStatus.BUDGET_EXHAUSTED
    built = int(priced.message.split(" and ")[1].split()[0])
    # Checked at every pop: the pop that ends it may have built one arrangement more, after
    # one more expansion.
    assert built >= 2 and 3000 <= priced.expansions + 1000 * built <= 3000 + 1000


def test_a_later_travel_height_gets_only_the_steps_left(wall_maps):
    """The heights of one plan share the budget: a search that starts with 20 of 50 steps
    used by an earlier height stops after 30 expansions."""
    import time

    budget = Budget(steps=50, arrangement_steps=0)
    problem = PlanProblem(wall_maps, WALL_START, motion=BASE_ONLY, budget=budget)
    planner = ContactAwareAStar(IMPACT)
    search = planner._search_at(problem, time.perf_counter(), spent=20)
    result = search.run(planner.name)
    assert result.status is PlanStatus.BUDGET_EXHAUSTED and result.expansions == 30
    assert search.steps(result.expansions) == 50


def test_the_wall_clock_cap_is_named_when_it_ends_the_search(wall_maps):
    budget = Budget(time_s=1e-9)
    problem = PlanProblem(wall_maps, WALL_START, motion=BASE_ONLY, budget=budget)
    result = ContactAwareAStar(IMPACT).plan(problem, np.random.default_rng(0))
    assert result.status is PlanStatus.BUDGET_EXHAUSTED and result.expansions == 512
    assert result.message.startswith("the 1e-09 s wall-clock cap was reached after 512")


def test_a_push_may_carry_an_object_partly_but_not_mostly_off_the_map():
    """A 4 x 4 footprint against the map's far edge (rows 6-9 of 10): a shift of 2 rows
    leaves half of it on the map, 3 rows leave a quarter; a forbidden cell still blocks."""
    fp = np.zeros((10, 10), dtype=bool)
    fp[6:10, 3:7] = True
    forbidden = np.zeros((10, 10), dtype=bool)
    forbidden[7, 9] = True  # 3 columns past the footprint's last column (6)
    blocked = _blocked_shifts(fp, forbidden)
    centre = (9, 9)  # shift (0, 0) in the 'full' correlation

    def at(di: int, dj: int) -> bool:
        return bool(blocked[centre[0] + di, centre[1] + dj])

    assert not at(0, 0) and not at(2, 0) and at(3, 0) and at(4, 0)
    assert not at(-6, 0) and not at(0, 2) and at(0, 3)  # into the forbidden cell
    assert not at(0, -5) and at(0, -6)  # half off the near side, then more


def test_an_odd_footprint_keeps_more_than_half_on_the_map():
    """3 cells in a row against the far edge: 2 on the map is more than half, 1 is not."""
    fp = np.zeros((6, 6), dtype=bool)
    fp[3:6, 2] = True
    blocked = _blocked_shifts(fp, np.zeros((6, 6), dtype=bool))
    assert not blocked[5 + 1, 5] and blocked[5 + 2, 5]


def test_the_travel_heights_share_one_step_budget(wall_maps):
    """With the raised travel height too, the budget is for the whole plan: the raised
    height uses up its 50 steps, and the base height gets no fresh 50."""
    motion = MotionConfig(arm_reach=False)
    budget = Budget(steps=50, arrangement_steps=0)
    problem = PlanProblem(wall_maps, WALL_START, motion=motion, budget=budget)
    result = ContactAwareAStar(IMPACT).plan(problem, np.random.default_rng(0))
    assert result.status is PlanStatus.BUDGET_EXHAUSTED and result.expansions == 50
    assert result.message == "the 50-step budget ran out after 50 expansions and 1 arrangement"


def _near_cells(maps, footprint, result, margin: int) -> int:
    """The most cells of `footprint` grown by `margin` under the hand along the plan."""
    from scipy import ndimage

    grown = ndimage.binary_dilation(footprint, iterations=margin) if margin else footprint
    pts = [(w.x, w.y, w.yaw) for w in result.waypoints]
    dense = [
        (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), b[2])
        for a, b in zip(pts[:-1], pts[1:], strict=True)
        for t in np.linspace(0, 1, 40)
    ]
    return max(_cells_under_gripper(maps, grown, *p) for p in dense)


def test_a_graze_margin_keeps_the_hand_a_cell_off_a_box_it_could_pass_beside():
    """A soft box stands across the straight way to the target, open on both sides: the
    shortest way passes right beside it, the hand's cells next to the box's. Priced as
    contact within one cell (`graze_margin_cells`), the plan keeps a cell of air between."""
    shape = (60, 80)
    box = rect(shape, 24, 34, 25, 55)
    maps = make_maps(shape, {"target": (disc(shape, 52, 40, 3), -1), "box": (box, 2)}, "target")
    start = ToolPose(0.08, 0.40, 0.0)
    config = AStarConfig(max_pushes=0, graze_margin_cells=0)
    hugging = solve(maps, start, config=config)
    assert hugging.status is PlanStatus.FOUND
    assert _near_cells(maps, box, hugging, 0) == 0 and _near_cells(maps, box, hugging, 1) > 0
    clear = solve(maps, start, config=config.model_copy(update={"graze_margin_cells": 1}))
    assert clear.status is PlanStatus.FOUND
    assert _near_cells(maps, box, clear, 1) == 0
    assert clear.cost.total > hugging.cost.total  # the air costs a little travel


def _corridor_past_a_box(glass_beyond: bool):
    """The only way to the target runs along +x between a high-cost wall and a soft box,
    20 cells apart, the hand 21 cells across (one yaw bin, no pushes): it passes only by
    brushing the box. With `glass_beyond` a glass stands 1 cell past the box's far end, set
    back 2 cells from the way, so the hand passes it without touching it."""
    shape = (60, 120)
    objects = {
        "target": (disc(shape, 54, 60, 3), -1),
        "box": (rect(shape, 24, 31, 69, 80), 2),
        "wall": (rect(shape, 20, 36, 0, 49), 9),
        "wall_beyond": (rect(shape, 20, 36, 80, 120), 9),
    }
    if glass_beyond:
        objects["glass"] = (rect(shape, 32, 36, 71, 80), 9)
    return make_maps(shape, objects, "target")


def test_a_move_that_would_drag_a_box_into_a_glass_is_refused_by_the_directional_search():
    """Brushing the box while moving along +x drags it along +x (`drag_m`, 3 cm): with the
    glass 1 cm past its end, IMPACT has no plan; without the glass, or without the
    directional check (the A* without direction), the brushing way is taken."""
    start = ToolPose(0.08, 0.60, 0.0)
    drag = AStarConfig(yaw_bins=1, max_pushes=0, drag_m=0.03)
    glass = _corridor_past_a_box(glass_beyond=True)
    assert solve(glass, start, config=drag.model_copy(update={"drag_m": 0.0})).found
    assert solve(glass, start, config=drag).status is PlanStatus.NO_PATH
    assert solve(glass, start, options=NODIR, config=drag).found
    assert solve(_corridor_past_a_box(glass_beyond=False), start, config=drag).found


@pytest.mark.parametrize("at_fingers", [True, False])
def test_the_goal_is_where_the_target_rises_above_the_fingertips(at_fingers):
    """A bottle: a base 0.08 m tall (radius 6 cells) under a neck 0.20 m tall (radius 1).
    At 0.10 m the fingertips (0.092 m) pass over the base: with `touch_at_fingers` the goal
    is exactly the placements whose hand covers a neck cell; without, a hand over the base
    alone is a goal too."""
    from impact.costmap.build import build_cost_maps
    from impact.perception.fusion import EMPTY, TABLE, LabelledVoxels
    from impact.perception.grid import VoxelGrid
    from impact.planning.gripper import yaw_of_bin
    from impact.planning.layers import _Correlator

    shape, nz = (60, 80), 40
    base, neck = disc(shape, 40, 40, 6), disc(shape, 40, 40, 1)
    labels = np.full((*shape, nz), EMPTY, dtype=np.int16)
    labels[:, :, 0] = 1
    labels[:, :, 1:8][base] = 0
    labels[:, :, 1:20][neck] = 0
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.01, (*shape, nz))
    voxels = LabelledVoxels(grid, labels, ("target", TABLE), {"target": 100, TABLE: 100})
    maps = build_cost_maps(voxels, {"target": -1}, "target", np.random.default_rng(0))
    config = AStarConfig(touch_at_fingers=at_fingers)
    problem = PlanProblem(maps, ToolPose(0.1, 0.4, 0.0), config=config, motion=HAND_MADE)
    layers = build_layers(maps, maps.M_prime, (), (), problem.gripper, config, 0.10, None, False)
    for b in (0, 4):
        hand = problem.gripper.kernel(yaw_of_bin(b, 12), 0.01)
        over_neck = _Correlator(shape, (hand,)).apply(neck)[0] > 0.5
        if at_fingers:
            assert np.array_equal(layers.goal[b], over_neck)
        else:
            assert (layers.goal[b] & ~over_neck).any() and over_neck[layers.goal[b]].any()


def test_a_placement_a_cell_beside_a_box_costs_w_contact_more_with_the_graze_margin(wall_maps):
    """Where the hand covers no cell of the box but one of the box grown by a cell, P(s)
    with `graze_margin_cells` 1 is P(s) without it plus w_contact, per state and tabulated."""
    problem = PlanProblem(wall_maps, WALL_START, motion=HAND_MADE)
    searches = {}
    for graze in (0, 1):
        config = AStarConfig(graze_margin_cells=graze)
        layers = build_layers(
            wall_maps, wall_maps.M_prime, ("box",), ("wall_a", "wall_b"), problem.gripper,
            config, arm_reach=False,
        )  # fmt: skip
        p = dataclasses.replace(problem, config=config)
        searches[graze] = (layers, _Search(layers, p, IMPACT, 0.0))
    layers, search = searches[1]
    box = layers.objects[0]
    disp = ((0, 0),)
    table, _ = search.placements(search.state(0, 0, 0, disp)[3])
    ny = layers.shape[1]
    checked = 0
    for b in (0, 3, 6):
        beside = box.graze[b] & ~box.hit[b] & ~layers.invalid[b]
        for i, j in np.argwhere(beside)[:40]:
            i, j = int(i), int(j)
            without = searches[0][1].penalty(i, j, b, disp)
            assert search.penalty(i, j, b, disp) == pytest.approx(without + 3.0)
            assert table[b][i * ny + j] == pytest.approx(without + 3.0)
            checked += 1
    assert checked > 40


def test_the_penalised_cost_to_go_pays_each_step_and_the_cell_it_enters():
    """A row of four cells, the goal at the end: from the first, three steps of λ_m = 1 and
    what entering cells 1, 2 and 3 costs (2 + 0.5 + 0); a cell no yaw fits cuts the row."""
    enter = np.array([[0.0, 2.0, 0.5, 0.0]])
    goal = np.array([[False, False, False, True]])
    assert penalised_cost_to_go(enter, goal, 1.0)[0].tolist() == pytest.approx([5.5, 2.5, 1, 0])
    enter[0, 1] = math.inf
    h = penalised_cost_to_go(enter, goal, 1.0)[0]
    assert math.isinf(h[0]) and math.isinf(h[1]) and h[2] == pytest.approx(1.0)
    # Two rows: the straight way pays 2 to enter the middle cell, the diagonal way round
    # pays nothing but the steps (√2 + √2 = 2.83 < 1 + 2 + 1).
    enter = np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])
    goal = np.array([[False, False, True], [False, False, False]])
    assert penalised_cost_to_go(enter, goal, 1.0)[0, 0] == pytest.approx(2 * math.sqrt(2))


class _UniformCost(PythonLoopSearch):
    """The same search with h = 0: Dijkstra over the same successors, the optimum to check
    (the Python loop, which calls the h below; the compiled one computes h itself)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.h = [0.0 if math.isfinite(h) else h for h in self.h]

    def arrangement_h(self, s, pushes) -> float:
        return 0.0


@pytest.mark.parametrize(
    ("objects", "start", "options"),
    [
        (WALL, WALL_START, IMPACT),  # pushes the box out of the gap
        (WALL, WALL_START, NODIR),
        (GAP, ToolPose(0.08, 0.40, 0.0), IMPACT),  # turns to pass the gap
    ],
)
def test_the_arrangement_heuristic_keeps_the_optimum_and_expands_fewer_states(
    objects, start, options, monkeypatch
):
    """h counts the least P(s) of the cells ahead and the floor of a push still to come: the
    plan's cost is the uniform-cost search's to the last digit, in fewer expansions."""
    shape = S if objects is WALL else N
    maps = make_maps(shape, objects, "target")
    informed = solve(maps, start, options)
    monkeypatch.setattr("impact.planning.astar._Search", _UniformCost)
    uniform = solve(maps, start, options)
    assert informed.status is PlanStatus.FOUND and uniform.status is PlanStatus.FOUND
    assert informed.cost.total == pytest.approx(uniform.cost.total, abs=1e-9)
    assert informed.expansions < uniform.expansions


def test_a_plan_that_may_still_push_is_bounded_below_by_a_push_or_the_way_as_it_stands(wall_maps):
    """At the start, with pushes left, h is at least the relaxed h and at most the way with
    the box left where it is; with no push allowed, the way as it stands (every P(s) on it)."""
    problem = PlanProblem(wall_maps, WALL_START, motion=HAND_MADE)
    layers = build_layers(
        wall_maps, wall_maps.M_prime, ("box",), ("wall_a", "wall_b"), problem.gripper,
        problem.config, arm_reach=False,
    )  # fmt: skip
    search = _Search(layers, problem, IMPACT, 0.0)
    start = search.state(*wall_maps.grid.cell_of_xy(0.08, 0.60), 0, ((0, 0),))
    at = start[0] * search.ny + start[1]
    stay = search.cost_to_go(start[3])[at]
    relaxed = search.h[at]
    assert math.isfinite(stay) and stay > relaxed
    with_push = search.arrangement_h(start, (0,))
    assert with_push == pytest.approx(max(relaxed, min(stay, relaxed + search.push_floor)))
    assert search.push_floor >= problem.config.lambda_p
    assert search.arrangement_h(start, (problem.config.max_pushes,)) == stay
