"""The lowest point of a convex polytope over grid cells, against an independent exact
construction (the convex hull of the polytope Minkowski-summed with the cell square,
evaluated at the cell centre), and on shapes with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from impact.robot.envelope import (
    Planes,
    convex_polytope,
    lower_surface,
    lowest_over_cells,
)
from impact.robot.kinematics import link_transforms, planar_ik
from impact.robot.occupancy import ARM_LINKS, _link_polytopes


def _reference(vertices, centre, cell, grow) -> dict[tuple[int, int], float]:
    """Per cell: the lowest point of hull(vertices) + square(cell / 2 + grow), at the cell
    centre: the lowest point of the polytope over the grown cell square."""
    h = cell / 2 + grow
    square = np.array([[-1, -1, 0], [-1, 1, 0], [1, -1, 0], [1, 1, 0]]) * h
    points = (vertices[:, None] + square[None]).reshape(-1, 3)
    eq = ConvexHull(points).equations
    lo = np.floor((points[:, :2].min(0) - centre) / cell) - 1
    hi = np.ceil((points[:, :2].max(0) - centre) / cell) + 1
    a, b = (m.ravel() for m in np.meshgrid(*map(np.arange, lo, hi + 1), indexing="ij"))
    z = lower_surface(Planes(eq[:, :3], -eq[:, 3]), np.column_stack([a, b]) * cell + centre)
    ok = np.isfinite(z)
    return {(int(i), int(j)): float(v) for i, j, v in zip(a[ok], b[ok], z[ok], strict=True)}


def _cells(poly, centre, cell, grow) -> dict[tuple[int, int], float]:
    a, b, z = lowest_over_cells(poly, tuple(centre), cell, grow)
    return {(int(i), int(j)): float(v) for i, j, v in zip(a, b, z, strict=True)}


def _assert_same(mine: dict, ref: dict) -> None:
    assert set(mine) == set(ref)
    assert max(abs(mine[k] - ref[k]) for k in ref) < 1e-9


@pytest.mark.parametrize("grow", [0.0, 0.001, 0.003])
def test_random_polytopes_match_the_minkowski_construction(grow):
    rng = np.random.default_rng(int(grow * 1e4))
    for _ in range(25):
        points = rng.normal(size=(rng.integers(5, 40), 3)) * rng.uniform(0.01, 0.08, 3)
        rot = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
        points = points @ rot.T + rng.uniform(-0.05, 0.05, 3)
        cell = float(rng.choice([0.01, 0.02]))
        centre = rng.uniform(-0.01, 0.01, 2)
        _assert_same(
            _cells(convex_polytope(points), centre, cell, grow),
            _reference(points, centre, cell, grow),
        )


@pytest.mark.parametrize("grow", [0.0, 0.001])
def test_the_arm_links_match_the_minkowski_construction(grow):
    """Links 1-6 at executor postures, including the far reach where the elbow branch
    changes; cell centres are offset from the reach like the fields'."""
    for reach, z in ((0.35, 0.04), (0.62, 0.10), (0.785, 0.04), (0.70, 0.25)):
        frames = link_transforms(planar_ik((reach, 0.0, z), 0.0))
        for link in ARM_LINKS:
            (poly,) = _link_polytopes(link)
            moved = poly.moved(frames[link])
            _assert_same(
                _cells(moved, (reach, 0.0), 0.01, grow),
                _reference(moved.vertices, np.array([reach, 0.0]), 0.01, grow),
            )


def test_a_tilted_box_has_its_known_lowest_points():
    """A 0.1 x 0.1 x 0.02 m slab tilted 45 degrees about y: its underside falls 1 m per m
    of x, so the lowest point over a 1 cm cell is on the cell's high-x edge."""
    half = np.array([0.05, 0.05, 0.01])
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    tilt = Rotation.from_euler("y", 45, degrees=True).as_matrix()
    box = corners * half @ tilt.T + [0.0, 0.0, 0.5]
    cells = _cells(convex_polytope(box), np.array([0.0, 0.0]), 0.01, 0.0)
    # Underside: the face z' = -0.01, i.e. z = 0.5 - x - 0.01 * sqrt(2).
    checked = 0
    for (a, b), z in cells.items():
        if abs(a) <= 2 and abs(b) <= 3:
            x_high = (a + 0.5) * 0.01
            assert z == pytest.approx(0.5 - x_high - 0.01 * math.sqrt(2), abs=1e-12)
            checked += 1
    assert checked == 5 * 7


def test_the_lower_surface_of_a_cube():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (2, 3)], float)
    poly = convex_polytope(cube)
    xy = np.array([[0.5, 0.5], [0.0, 1.0], [1.5, 0.5]])
    assert lower_surface(poly.planes, xy).tolist() == [2.0, 2.0, math.inf]
