"""The compiled search loop (`planning.compiled`) against the Python loop it replaced
(`astar_oracle.PythonLoopSearch`): the same plan, expansion for expansion, on every kind of
problem the planner meets."""

from __future__ import annotations

import numpy as np
import pytest
from astar_oracle import PythonLoopSearch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from synthetic import disc, make_maps, rect
from test_astar import (
    BASE_ONLY,
    CF,
    GAP,
    GLASS,
    HAND_MADE,
    IMPACT,
    NODIR,
    WALL,
    WALL_START,
    G,
    N,
    S,
    _corridor_past_a_box,
    _low_target_behind_a_low_wall,
)

from impact.planning import astar
from impact.planning import compiled as kernels
from impact.planning.astar import ContactAwareAStar
from impact.planning.config import AStarConfig, Budget
from impact.planning.types import PlanProblem, PlanStatus, ToolPose


def both(maps, start, options=IMPACT, config=None, motion=BASE_ONLY, budget=None):
    """The plan with the compiled loop and with the Python loop."""
    problem = PlanProblem(
        maps, start, config=config or AStarConfig(), motion=motion, budget=budget or Budget()
    )
    compiled = ContactAwareAStar(options).plan(problem, np.random.default_rng(0))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(astar, "_Search", PythonLoopSearch)
        python = ContactAwareAStar(options).plan(problem, np.random.default_rng(0))
    return compiled, python


def assert_same(compiled, python):
    assert compiled.status is python.status
    assert compiled.message == python.message
    assert compiled.expansions == python.expansions
    assert compiled.arrangements == python.arrangements
    assert compiled.primitives == python.primitives
    assert compiled.waypoints == python.waypoints
    assert compiled.cost == python.cost  # every term, to the bit
    assert compiled.travel_height_m == python.travel_height_m


@pytest.fixture(scope="module")
def maps():
    return {
        "wall": make_maps(S, WALL, "target"),
        "glass": make_maps(G, GLASS, "target"),
        "gap": make_maps(N, GAP, "target"),
    }


CASES = [
    ("wall", WALL_START, IMPACT, {}),  # pushes the box out of the gap
    ("wall", WALL_START, IMPACT, {"move_contact": "no_deeper"}),
    ("wall", WALL_START, IMPACT, {"move_contact": "leave"}),
    ("wall", WALL_START, IMPACT, {"lambda_p": 300.0}),  # detours instead
    ("wall", WALL_START, IMPACT, {"push_fractions": (1.0,), "max_pushes": 1}),
    ("wall", WALL_START, NODIR, {}),
    ("wall", WALL_START, CF, {}),
    ("glass", ToolPose(0.08, 0.45, 0.0), IMPACT, {}),  # refuses the push into the glass
    ("glass", ToolPose(0.08, 0.45, 0.0), NODIR, {}),
    ("gap", ToolPose(0.08, 0.40, 0.0), IMPACT, {}),  # rotates through the gap
    ("gap", ToolPose(0.08, 0.40, 0.0), IMPACT, {"yaw_bins": 1}),  # no rotation at all
    ("gap", ToolPose(0.08, 0.40, 0.0), IMPACT, {"yaw_bins": 4, "max_rotate_bins": 2}),
    ("gap", ToolPose(0.29, 0.10, 0.0), IMPACT, {}),  # a transit first: many sources
]


@pytest.mark.parametrize(("name", "start", "options", "update"), CASES)
def test_the_compiled_loop_plans_as_the_python_loop(maps, name, start, options, update):
    config = AStarConfig().model_copy(update=update)
    compiled, python = both(maps[name], start, options, config)
    assert_same(compiled, python)


def test_the_same_with_a_checked_last_descent_and_a_drag_refused():
    """A goal whose last descent is checked (`GOAL_CHECK`), and Moves refused because they
    would drag a box into a glass (the drag mask)."""
    start = ToolPose(0.10, 0.30, 0.0)
    for beside in (False, True):
        assert_same(*both(_low_target_behind_a_low_wall(beside), start, motion=HAND_MADE))
    drag = AStarConfig(yaw_bins=1, max_pushes=0, drag_m=0.03)
    for glass in (True, False):
        corridor = _corridor_past_a_box(glass_beyond=glass)
        for options in (IMPACT, NODIR):
            assert_same(*both(corridor, ToolPose(0.08, 0.60, 0.0), options, drag))


@pytest.mark.parametrize(
    "budget", [Budget(steps=50, arrangement_steps=0), Budget(steps=3000, arrangement_steps=1000)]
)
def test_the_same_when_the_step_budget_ends_the_search(maps, budget):
    compiled, python = both(maps["wall"], WALL_START, budget=budget)
    assert compiled.status is PlanStatus.BUDGET_EXHAUSTED
    assert_same(compiled, python)


def test_the_same_when_the_wall_clock_cap_ends_the_search(maps):
    """Checked every 512th expansion (the loop's `TIME` event): a cap already past stops
    both loops there, with the same message; a cap far off lets them go on past it."""
    compiled, python = both(maps["wall"], WALL_START, budget=Budget(time_s=1e-9))
    assert compiled.status is PlanStatus.BUDGET_EXHAUSTED and compiled.expansions == 512
    assert_same(compiled, python)
    compiled, python = both(maps["wall"], WALL_START)
    assert compiled.found and compiled.expansions > 512
    assert_same(compiled, python)


def test_the_queue_and_the_state_table_grow_without_changing_the_plan(maps, monkeypatch):
    """From 16 entries, the queue, the nodes and the state -> node table double many times
    (the table rehashed each time), and the arrangements' table slots too."""
    full = both(maps["wall"], WALL_START)
    monkeypatch.setattr(astar._Loop, "CAPACITY", 16)
    small = both(maps["wall"], WALL_START)
    assert small[0].arrangements > 4  # past the first 4 table slots
    assert_same(small[0], full[1])
    assert_same(small[1], full[1])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    blocks=st.lists(
        st.tuples(
            st.integers(8, 30),
            st.integers(0, 36),
            st.integers(2, 8),
            st.integers(2, 10),
            st.sampled_from([1, 2, 7, 9]),  # pushable (low cost) or not
        ),
        max_size=4,
    ),
    bins=st.sampled_from([1, 4, 12]),
    rule=st.sampled_from(["brush", "no_deeper", "leave"]),
    options=st.sampled_from([IMPACT, NODIR, CF]),
)
def test_the_same_on_random_clutter(blocks, bins, rule, options):
    shape = (40, 44)
    objects = {"target": (disc(shape, 34, 22, 2), -1)}
    for k, (x, y, w, h, cost) in enumerate(blocks):
        objects[f"b{k}"] = (rect(shape, x, x + w, y, y + h) & ~disc(shape, 34, 22, 4), cost)
    objects = {n: v for n, v in objects.items() if v[0].any()}
    maps = make_maps(shape, objects, "target")
    config = AStarConfig(yaw_bins=bins, move_contact=rule, drag_m=0.02)
    assert_same(*both(maps, ToolPose(0.05, 0.22, 0.0), options, config))


def test_warming_loads_the_signatures_a_plan_uses(maps, monkeypatch):
    """`warm` calls each kernel with the argument types a search passes, so a bench worker
    that warms compiles or loads nothing more when it plans."""
    kernels.warm()
    before = {f: len(f.signatures) for f in kernels.KERNELS}
    monkeypatch.setattr(astar._Loop, "CAPACITY", 16)  # rehash too
    assert both(maps["wall"], WALL_START)[0].found
    assert {f: len(f.signatures) for f in kernels.KERNELS} == before
    assert all(n == 1 for n in before.values())
