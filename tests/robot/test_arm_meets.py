"""`arm_meets` against a slow per-cell reference, and on cases with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from impact.robot.occupancy import arm_field, arm_meets, wrist_cells, wrist_meets

CELL_M = 0.01


def _reference(tops, origin, cell, cells, tool_z) -> np.ndarray:
    """The definition, one tool cell and one grid cell at a time: grid cell g meets the arm
    of tool cell t when its top is above the field cell nearest to g's centre in t's radial
    frame."""
    out = []
    for ti, tj in cells:
        tx, ty = origin[0] + (ti + 0.5) * cell, origin[1] + (tj + 0.5) * cell
        field = arm_field(math.hypot(tx, ty), tool_z, cell)
        under = {
            (int(d), int(lat)): h
            for d, lat, h in zip(field.d_cells, field.l_cells, field.under_m, strict=True)
        }
        b = math.atan2(ty, tx)
        hit = False
        for gi in range(tops.shape[0]):
            for gj in range(tops.shape[1]):
                top = tops[gi, gj]
                if not top > -math.inf:  # -inf and NaN: nothing stands there
                    continue
                di, dj = gi - ti, gj - tj
                d = math.floor(math.cos(b) * di + math.sin(b) * dj + 0.5)
                lat = math.floor(math.cos(b) * dj - math.sin(b) * di + 0.5)
                if top > under.get((d, lat), math.inf):
                    hit = True
                    break
            if hit:
                break
        out.append(hit)
    return np.array(out)


def _clutter(rng, shape, objects: int, tallest: float) -> np.ndarray:
    tops = np.full(shape, -np.inf)
    for _ in range(objects):
        i, j = rng.integers(0, shape[0] - 2), rng.integers(0, shape[1] - 2)
        w, h = rng.integers(1, 5, 2)
        tops[i : i + w, j : j + h] = rng.uniform(0.02, tallest)
    tops[rng.random(shape) < 0.05] = 0.0  # bare table
    tops[rng.random(shape) < 0.02] = np.nan
    return tops


@pytest.mark.parametrize(
    ("seed", "origin"), [(0, (0.30, -0.25)), (1, (0.50, 0.10)), (2, (0.66, -0.12))]
)
@pytest.mark.parametrize("tool_z", [0.04, 0.10])
def test_arm_meets_agrees_with_the_reference(seed, origin, tool_z):
    """Random tops on small grids whose tool cells reach 0.3-0.84 m at bearings up to ~40
    degrees: near the base, mid-reach, and out to where planar IK changes elbow branch and
    then reaches no more (those cells never meet)."""
    rng = np.random.default_rng(seed)
    shape = (18, 22)
    tops = _clutter(rng, shape, objects=4, tallest=0.30)
    cells = np.argwhere(np.ones(shape, bool))[rng.choice(shape[0] * shape[1], 60, replace=False)]
    fast = arm_meets(tops, origin, CELL_M, cells, tool_z)
    slow = _reference(tops, origin, CELL_M, cells, tool_z)
    assert fast.tolist() == slow.tolist()


def test_an_empty_table_never_meets_the_arm():
    cells = np.argwhere(np.ones((30, 40), bool))
    for tops in (np.full((30, 40), -np.inf), np.zeros((30, 40)), np.full((30, 40), np.nan)):
        assert not arm_meets(tops, (0.3, -0.2), CELL_M, cells, 0.04).any()
    assert arm_meets(np.zeros((30, 40)), (0.3, -0.2), CELL_M, np.zeros((0, 2), int), 0.04).size == 0


def test_a_post_meets_the_arm_where_it_stands_under_it():
    """A single 1 cm column behind the tool, toward the base: it meets the arm once it is
    taller than the field's height over it, whatever the bearing (field turned with it)."""
    for bearing in np.radians([-40.0, 0.0, 25.0]):
        reach = 0.55
        tool = reach * np.array([math.cos(bearing), math.sin(bearing)])
        origin = tool - (20.5 * CELL_M, 20.5 * CELL_M)  # tool at cell (20, 20), centred
        post = tool - 0.12 * np.array([math.cos(bearing), math.sin(bearing)])
        cell = np.floor((post - origin) / CELL_M).astype(int)
        field = arm_field(reach, 0.04, CELL_M)
        # The field cell nearest to the post's cell centre, as arm_meets looks it up.
        centre = origin + (cell + 0.5) * CELL_M - tool
        d = math.floor(
            (math.cos(bearing) * centre[0] + math.sin(bearing) * centre[1]) / CELL_M + 0.5
        )
        lat = math.floor(
            (math.cos(bearing) * centre[1] - math.sin(bearing) * centre[0]) / CELL_M + 0.5
        )
        (p,) = np.flatnonzero((field.d_cells == d) & (field.l_cells == lat))
        under = field.under_m[p]
        for top, meets in ((under - 0.005, False), (under + 0.005, True)):
            tops = np.full((41, 41), -np.inf)
            tops[tuple(cell)] = top
            assert arm_meets(tops, origin, CELL_M, np.array([[20, 20]]), 0.04).tolist() == [meets]


def test_an_unreachable_tool_cell_never_meets():
    """A tool 1 m out is beyond planar IK: its field is empty and it never meets."""
    assert not arm_field(1.0, 0.04).reachable
    tops = np.full((10, 10), 0.6)
    assert not arm_meets(tops, (0.95, -0.05), CELL_M, np.array([[5, 5]]), 0.04).any()


def test_arm_field_is_cached_per_bin_and_read_only():
    a, b = arm_field(0.5549, 0.04), arm_field(0.5451, 0.0449)
    assert a is b and a.reach_m == pytest.approx(0.55) and a.tool_z_m == pytest.approx(0.04)
    assert a.reachable and a.lowest_m() > 0.04
    with pytest.raises(ValueError):
        a.under_m[0] = 0.0
    with pytest.raises(ValueError):
        arm_field(0.5, 0.04, cell_m=0.0)


def test_the_wrist_sits_a_tenth_above_the_tool_and_turns_with_the_yaw():
    """Link 7's flange sits 0.105 m above the tool: its lowest point over the tool's own
    cell is that, less PyBullet's 1 mm margin, at every yaw. Its shape is not round: across
    the line at 90° it is at most 4 cells either side, at 0° up to 9 (the union of yaw and
    yaw + π, since the planners' yaws are meaningful modulo π)."""
    for yaw in np.radians([0.0, 37.0, 90.0, 150.0]):
        dx, dy, above = wrist_cells(float(yaw))
        (p,) = np.flatnonzero((dx == 0) & (dy == 0))
        assert above[p] == pytest.approx(0.105 - 0.001, abs=0.001)
    _, dy90, _ = wrist_cells(math.pi / 2)
    _, dy0, _ = wrist_cells(0.0)
    assert np.abs(dy90).max() <= 4 < np.abs(dy0).max()


def test_wrist_meets_a_post_under_it_only_when_tall_enough():
    tops = np.full((40, 40), -np.inf)
    tops[20, 25] = 0.30  # 5 cells to the side (+y) of the tool cell (20, 20)
    at_0 = wrist_meets(tops, 0.01, 0.10, 0.0)
    at_90 = wrist_meets(tops, 0.01, 0.10, math.pi / 2)
    assert at_0[20, 20] and not at_90[20, 20]
    tops[20, 25] = 0.19  # below the flange (0.10 + 0.104 m)
    assert not wrist_meets(tops, 0.01, 0.10, 0.0).any()


@pytest.mark.parametrize("seed", range(4))
def test_wrist_meets_is_the_column_by_column_definition(seed):
    """Random objects, some near the grid's edges: a tool cell meets exactly where some cell
    of link 7's shape at that yaw lies over a column taller than the tool's height plus
    that cell's height above it, every cell of the grid checked one by one."""
    rng = np.random.default_rng(seed)
    nx, ny = 30, 34
    tops = np.full((nx, ny), -np.inf)
    for _ in range(3):
        i, j = rng.integers(0, nx - 3), rng.integers(0, ny - 3)
        tops[i : i + rng.integers(1, 4), j : j + rng.integers(1, 4)] = rng.uniform(0.1, 0.4)
    tops[rng.integers(0, nx), ny - 1] = rng.uniform(0.2, 0.4)  # a post on the last column
    tops[nx - 1, rng.integers(0, ny)] = rng.uniform(0.2, 0.4)  # and on the last row
    yaw, tool_z = float(rng.uniform(0, math.pi)), float(rng.uniform(0.02, 0.12))
    dx, dy, above = wrist_cells(yaw, 0.01)
    want = np.zeros((nx, ny), bool)
    for ci in range(nx):
        for cj in range(ny):
            ti, tj = ci + dx, cj + dy
            on = (ti >= 0) & (ti < nx) & (tj >= 0) & (tj < ny)
            want[ci, cj] = bool((tops[ti[on], tj[on]] > tool_z + above[on]).any())
    got = wrist_meets(tops, 0.01, tool_z, yaw)
    assert want.any() and (got == want).all()


@pytest.mark.parametrize("tool_z", [0.04, 0.10])
def test_arm_meets_agrees_with_the_reference_around_the_base(tool_z):
    """A grid from behind the base out to 0.36 m: columns around the base axis meet link 1
    (its underside is 0.14 m up), seen from tools on every side of it."""
    rng = np.random.default_rng(7)
    shape = (44, 30)
    origin = (-0.08, -0.15)
    tops = _clutter(rng, shape, objects=5, tallest=0.30)
    tops[6:10, 13:17] = 0.16  # around the base axis, under link 1
    i, j = np.indices(shape)
    reach = np.hypot(origin[0] + (i + 0.5) * CELL_M, origin[1] + (j + 0.5) * CELL_M)
    far = np.argwhere(reach > 0.26)
    cells = far[rng.choice(len(far), 40, replace=False)]
    fast = arm_meets(tops, origin, CELL_M, cells, tool_z)
    assert fast.tolist() == _reference(tops, origin, CELL_M, cells, tool_z).tolist()
    assert fast.any()
