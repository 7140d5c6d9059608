"""Simplified collision parts: few vertices, within tolerance of the full hulls, same bottom."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh

from impact.scene.assets import AssetModel, asset_geometry, asset_keys, build_asset
from impact.scene.meshes import (
    HULL_TOLERANCE_M,
    MAX_PART_VERTICES,
    box,
    convex_part,
    footprint,
    hull_deviation,
    revolved_solid,
    simplified_part,
)

OBJ_ROUNDING_M = 1e-6  # cache files write coordinates with 6 decimals


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> dict[str, AssetModel]:
    cache = tmp_path_factory.mktemp("assets")
    return {key: build_asset(key, cache_dir=cache) for key in asset_keys()}


def _collision_parts(model: AssetModel) -> list[trimesh.Trimesh]:
    root = ET.parse(model.urdf).getroot()
    names = [c.find("geometry/mesh").get("filename") for c in root.iter("collision")]
    return [trimesh.load(Path(model.urdf.parent) / n, force="mesh") for n in names]


def test_a_cut_corner_is_as_far_as_the_cut_plane() -> None:
    """A unit cube without one corner: the corner is 1/sqrt(3) from the cut face."""
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    cube, cut = convex_part(corners), convex_part(corners[:-1])  # drops (1, 1, 1)
    assert hull_deviation(cube, cut) == pytest.approx(1.0 / np.sqrt(3.0))
    assert hull_deviation(cube, cube) == pytest.approx(0.0, abs=1e-12)


def test_a_box_is_left_as_it_is() -> None:
    part = box((0.1, 0.2, 0.3)).collision[0]
    assert simplified_part(part) is part


def test_a_fine_cylinder_keeps_its_bounds_and_bottom_within_tolerance() -> None:
    """A 256-sided 5 cm cylinder: 2 mm of chord sag allows a 16-gon (sag 0.96 mm), not 8."""
    angles = np.linspace(0.0, 2.0 * np.pi, 256, endpoint=False)
    ring = np.column_stack([0.05 * np.cos(angles), 0.05 * np.sin(angles)])
    points = np.vstack([np.column_stack([ring, np.full(256, z)]) for z in (0.0, 0.1)])
    part = convex_part(points)
    simple = simplified_part(part, max_vertices=300, tolerance_m=0.002)
    assert hull_deviation(part, simple) <= 0.002
    np.testing.assert_allclose(simple.bounds, part.bounds, atol=1e-12)
    assert np.sum(np.isclose(simple.vertices[:, 2], 0.0)) == 256  # the face it stands on
    top = np.sum(np.isclose(simple.vertices[:, 2], 0.1))
    assert 8 < top <= 256


def test_too_many_vertices_needed_leaves_the_part_whole() -> None:
    ball = revolved_solid([(0.0001, 0.0), (0.05, 0.05), (0.0001, 0.1)]).collision[0]
    assert simplified_part(ball, max_vertices=10, tolerance_m=1e-6) is ball


@pytest.mark.parametrize("key", asset_keys())
def test_every_part_is_small_and_within_tolerance_of_its_full_hull(
    models: dict[str, AssetModel], key: str
) -> None:
    full = asset_geometry(key).collision
    parts = _collision_parts(models[key])
    assert len(parts) == len(full)
    for i, (whole, part) in enumerate(zip(full, parts, strict=True)):
        assert len(part.vertices) <= MAX_PART_VERTICES, (key, i)
        # A subset of the full hull's vertices, so it lies inside the full hull ...
        offsets = np.linalg.norm(part.vertices[:, None] - whole.vertices[None], axis=2)
        assert offsets.min(axis=1).max() <= OBJ_ROUNDING_M, (key, i)
        # ... and no full-hull vertex is more than the tolerance outside it.
        assert hull_deviation(whole, part) <= HULL_TOLERANCE_M + OBJ_ROUNDING_M, (key, i)


@pytest.mark.parametrize("key", asset_keys())
def test_footprint_and_height_come_from_the_full_geometry(
    models: dict[str, AssetModel], key: str
) -> None:
    geometry = asset_geometry(key)
    np.testing.assert_allclose(models[key].footprint_xy, footprint(geometry), atol=1e-8)
    assert models[key].height_m == pytest.approx(geometry.collision_bounds()[1, 2], abs=1e-8)


@pytest.mark.parametrize("key", ["volleyball", "pickleball", "plush_toy", "soup_can"])
def test_the_flat_bottom_is_kept_whole(models: dict[str, AssetModel], key: str) -> None:
    """The small flat a ball or a can stands on survives simplification vertex for vertex."""
    full = asset_geometry(key).collision
    parts = _collision_parts(models[key])
    lowest = min(range(len(full)), key=lambda i: full[i].bounds[0, 2])
    whole, part = full[lowest], parts[lowest]
    on_floor = whole.vertices[np.isclose(whole.vertices[:, 2], 0.0, atol=1e-9)]
    assert len(on_floor) >= 3
    kept = part.vertices[np.isclose(part.vertices[:, 2], 0.0, atol=OBJ_ROUNDING_M)]
    assert len(kept) == len(on_floor)
