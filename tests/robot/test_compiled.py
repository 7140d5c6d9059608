"""The compiled loops of the robot model against the numpy forms they replaced, bit for bit
(`impact.robot.compiled`): those forms are kept here as oracles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from impact.robot.occupancy import (
    _arm_field,
    _quantised,
    arm_meets,
    wrist_cells,
    wrist_meets,
)

CELL_M = 0.01


def _numpy_arm_meets(tops_m, origin_xy, cell_m, cells, tool_z_m) -> np.ndarray:
    """`arm_meets` as it was before d175a30: one vectorised block per reach bin."""
    tops = np.nan_to_num(np.asarray(tops_m, float), nan=-np.inf)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    meets = np.zeros(len(cells), bool)
    if cells.size == 0 or tops.size == 0:
        return meets
    highest = tops.max()
    origin = np.asarray(origin_xy, float) / cell_m
    tool_xy = origin + cells + 0.5
    reach_cells = np.floor(np.hypot(*tool_xy.T) + 0.5).astype(np.int64)
    bearing = np.arctan2(tool_xy[:, 1], tool_xy[:, 0])
    z_cells = _quantised(tool_z_m, cell_m)
    for k in np.unique(reach_cells):
        field = _arm_field(int(k), z_cells, float(cell_m))
        keep = field.under_m < highest
        if not keep.any():
            continue
        gi, gj = np.nonzero(tops > field.under_m[keep].min())
        d, lat = field.d_cells[keep], field.l_cells[keep]
        along = max(abs(k + 1.0 + d.max()), abs(k - 1.0 + d.min()))
        near = np.hypot(*(origin[:, None] + np.stack([gi, gj]) + 0.5)) <= math.hypot(
            along, np.abs(lat).max() + 1.0
        )
        gi, gj = gi[near], gj[near]
        if gi.size == 0:
            continue
        group = np.flatnonzero(reach_cells == k)
        tools = cells[group]
        span_i = max(gi.max() - tools[:, 0].min(), tools[:, 0].max() - gi.min())
        span_j = max(gj.max() - tools[:, 1].min(), tools[:, 1].max() - gj.min())
        radius = math.ceil(math.hypot(span_i, span_j)) + 1
        r = max(radius, int(np.abs(d).max()), int(np.abs(lat).max()))
        table = np.full((2 * r + 1, 2 * r + 1), np.inf)
        table[d + r, lat + r] = field.under_m[keep]
        c, s = np.cos(bearing[group]), np.sin(bearing[group])
        ti, tj = tools[:, 0].astype(float), tools[:, 1].astype(float)
        fi, fj = gi.astype(float), gj.astype(float)
        dd = np.multiply.outer(c, fi)
        dd += np.multiply.outer(s, fj)
        dd += (r + 0.5 - c * ti - s * tj)[:, None]
        ll = np.multiply.outer(c, fj)
        ll -= np.multiply.outer(s, fi)
        ll += (r + 0.5 + s * ti - c * tj)[:, None]
        index = dd.astype(np.int64) * table.shape[1] + ll.astype(np.int64)
        meets[group] = (tops[gi, gj][None, :] > table.reshape(-1)[index]).any(axis=1)
    return meets


def _numpy_wrist_meets(tops_m, cell_m, tool_z_m, yaw_rad) -> np.ndarray:
    """`wrist_meets` as it was from d54a41b to d175a30: a grey dilation."""
    tops = np.nan_to_num(np.asarray(tops_m, float), nan=-np.inf)
    nx, ny = tops.shape
    meets = np.zeros((nx, ny), bool)
    dx, dy, above = wrist_cells(float(yaw_rad), float(cell_m))
    z = tool_z_m + above
    low = z < tops.max()
    if not low.any():
        return meets
    dx, dy, z = dx[low], dy[low], z[low]
    r = int(max(np.abs(dx).max(), np.abs(dy).max()))
    footprint = np.zeros((2 * r + 1, 2 * r + 1), bool)
    structure = np.full(footprint.shape, -np.inf)
    footprint[r - dx, r - dy] = True
    structure[r - dx, r - dy] = -z
    rows, cols = np.nonzero(tops > z.min())
    i0, i1 = max(0, rows.min() - r), min(nx, rows.max() + 1 + r)
    j0, j1 = max(0, cols.min() - r), min(ny, cols.max() + 1 + r)
    dilated = ndimage.grey_dilation(
        tops[i0:i1, j0:j1], footprint=footprint, structure=structure, mode="constant", cval=-np.inf
    )
    meets[i0:i1, j0:j1] = dilated > 0
    return meets


def _clutter(rng, shape, objects: int) -> np.ndarray:
    """Columns of random sizes and heights (up to 0.4 m) on bare table, with some NaN."""
    tops = np.full(shape, -np.inf)
    for _ in range(objects):
        i, j = rng.integers(0, shape[0] - 3), rng.integers(0, shape[1] - 3)
        w, h = rng.integers(2, 9, 2)
        tops[i : i + w, j : j + h] = rng.uniform(0.03, 0.40)
    tops[rng.random(shape) < 0.03] = 0.0
    tops[rng.random(shape) < 0.01] = np.nan
    return tops


@pytest.mark.parametrize("seed", range(3))
def test_compiled_arm_meets_is_the_numpy_form(seed):
    """A bundled-size grid (65 x 80 at 1 cm) of random clutter, every tool cell, heights
    from the table to 0.40 m: the same answer in every cell."""
    rng = np.random.default_rng(seed)
    shape = (65, 80)
    origin = (0.20 + 0.05 * seed, -0.40 + 0.013 * seed)
    tops = _clutter(rng, shape, objects=7)
    cells = np.argwhere(np.ones(shape, bool))
    met = 0
    for z in (0.0, 0.02, 0.04, 0.07, 0.10, 0.16, 0.25, 0.40):
        got = arm_meets(tops, origin, CELL_M, cells, z)
        assert np.array_equal(got, _numpy_arm_meets(tops, origin, CELL_M, cells, z)), z
        met += int(got.sum())
    assert met > 0


@pytest.mark.parametrize("seed", range(3))
def test_compiled_wrist_meets_is_the_numpy_form(seed):
    rng = np.random.default_rng(10 + seed)
    tops = _clutter(rng, (65, 80), objects=7)
    met = 0
    for z in (0.02, 0.04, 0.10, 0.16, 0.25):
        for yaw in np.linspace(0.0, math.pi, 7, endpoint=False):
            got = wrist_meets(tops, CELL_M, z, float(yaw))
            assert np.array_equal(got, _numpy_wrist_meets(tops, CELL_M, z, float(yaw)))
            met += int(got.sum())
    assert met > 0
