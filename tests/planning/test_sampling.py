"""OMPL RRT and RRT* over V: real OMPL, seeded, iteration budgets."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import disc, make_maps, rect

from impact.planning.config import MotionConfig
from impact.planning.sampling import SamplingOptions, SamplingPlanner, build_grids
from impact.planning.types import PlanProblem, PlanStatus, ToolPose

S = (50, 60)
OBJECTS = {
    "target": (disc(S, 42, 30, 3), -1),
    "glass": (disc(S, 25, 18, 4), 9),
    "box": (rect(S, 22, 30, 26, 40), 3),
}


@pytest.fixture(scope="module")
def problem():
    maps = make_maps(S, OBJECTS, "target", height_cells=12)
    # Hand-made maps lie in no robot's frame: the arm's reach is not checked on them.
    return PlanProblem(maps, ToolPose(0.05, 0.30, 0.0), motion=MotionConfig(arm_reach=False))


def plan(problem, options, seed=0):
    return SamplingPlanner(options).plan(problem, np.random.default_rng(seed))


@pytest.mark.parametrize("algorithm", ["rrt", "rrtstar"])
def test_same_seed_same_path(problem, algorithm):
    options = SamplingOptions(algorithm, algorithm, iterations=600)
    a, b = plan(problem, options, 3), plan(problem, options, 3)
    assert a.status is PlanStatus.FOUND
    assert a.waypoints == b.waypoints
    c = plan(problem, options, 4)
    assert c.waypoints != a.waypoints


def test_rrtstar_longer_budget_is_never_costlier(problem):
    short = plan(problem, SamplingOptions("rrtstar", iterations=300), 5)
    long = plan(problem, SamplingOptions("rrtstar", iterations=1500), 5)
    assert short.status is PlanStatus.FOUND and long.status is PlanStatus.FOUND
    assert long.cost.path <= short.cost.path + 1e-9


def test_paths_avoid_forbidden_voxels(problem):
    options = SamplingOptions("cf_rrt", "rrt", collision_free=True, iterations=3000)
    grids = build_grids(problem, options)
    result = plan(problem, options)
    assert result.status is PlanStatus.FOUND
    pts = np.array([(w.x, w.y, w.z) for w in result.waypoints])[:-2]  # before the final touch
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        for t in np.linspace(0, 1, 40):
            p = a + t * (b - a)
            idx = np.floor((p - grids.origin) / grids.cell).astype(int)
            assert not grids.blocked[tuple(idx)], p


def test_provider_costs_allow_low_cost_voxels_only(problem):
    with_costs = build_grids(problem, SamplingOptions("rrt", "rrt"))
    free = build_grids(problem, SamplingOptions("cf_rrt", "rrt", collision_free=True))
    assert free.blocked.sum() > with_costs.blocked.sum()
    assert with_costs.cost.max() > 0  # the box's voxels carry its cost


def test_tiny_budget_is_reported_as_exhausted(problem):
    result = plan(problem, SamplingOptions("rrtstar", iterations=2))
    assert result.status is PlanStatus.BUDGET_EXHAUSTED
    assert result.waypoints == ()


def test_registry_pairs_every_method_with_a_fitting_planner():
    from impact.eval.methods import GROUPS, METHODS, check_registry

    check_registry()
    assert len(GROUPS["paper"]) == 9 and len(GROUPS["ablation"]) == 3  # Table I with LAPP
    assert set(GROUPS["all"]) == set(METHODS)


def test_the_motion_cost_distance_is_ompls_own_bit_for_bit():
    """The RRT* objective sums the squared differences in OMPL's order instead of calling
    si.distance (half a million calls per solve): on this platform the two must agree."""
    import math

    from ompl import base as ob

    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(-1.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    rng = np.random.default_rng(11)
    a, b = space.allocState(), space.allocState()
    for _ in range(2000):
        p, q = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        for i in range(3):
            a[i], b[i] = float(p[i]), float(q[i])
        dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
        assert math.sqrt(dx * dx + dy * dy + dz * dz) == space.distance(a, b)


def test_without_costs_ompls_length_objective_plans_the_same_path(problem, monkeypatch):
    """Collision-free RRT* (no cost anywhere) with OMPL's C++ path-length objective and
    with the Python objective of cost-weighted length: the same path and cost, state for
    state, for two seeds."""
    from impact.planning import sampling

    options = SamplingOptions("cf_rrtstar", "rrtstar", iterations=600, collision_free=True)
    fast = [plan(problem, options, seed) for seed in (1, 2)]
    monkeypatch.setattr(sampling, "LENGTH_WHEN_COST_FREE", False)
    slow = [plan(problem, options, seed) for seed in (1, 2)]
    for a, b in zip(fast, slow, strict=True):
        assert a.status is PlanStatus.FOUND
        assert a.waypoints == b.waypoints and a.cost == b.cost
