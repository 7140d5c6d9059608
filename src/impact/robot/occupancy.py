"""The arm above the hand (links 1-6, and link 7 with the yaw) as height fields around the
tool, and which tool cells of a grid they meet.

The planners see objects as columns (each fills its cells from its lowest to its highest
voxel), so what matters of the arm is, over each x-y cell, its lowest point. The executor
holds the arm in the vertical plane through the base axis and the tool (`planar_ik`), so
the arm's shape depends on the tool's reach and height only: `arm_field` computes it once
per (reach, height) at bearing 0, in the tool's radial frame (d along the line from the base
through the tool, l across it, counter-clockwise positive, both in cells from the tool
centre), and `arm_meets` turns it to each tool cell's bearing.

How a field is derived: forward kinematics of the planar IK places each link's convex
collision hull (the URDF's meshes, as PyBullet collides them), and `lowest_over_cells`
gives each hull's lowest point over every cell square, exactly. PyBullet meets every hull
1 mm (its collision margin) further out: the squares are grown by it and the heights
lowered by it. Link 7 turns with joint 7, which takes the tool's yaw: it is fixed to the
hand, so its shape around the tool depends on the yaw only, and it is `wrist_cells` /
`wrist_meets` per yaw (an earlier revision swept it about its axis, a disc 19 cm across
that closed 14 cm gaps the real wrist passes). The hand and fingers are
`impact.robot.hand.GRIPPER`'s boxes.
A field serves a reach bin of one cell (tools from k - 1/2 to k + 1/2 cells from the base
axis): it is the union of the fields at both ends of the bin, because near full stretch
planar IK changes elbow branch within a centimetre of reach (see `_arm_field`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np

from impact.robot.envelope import (
    Polytope,
    convex_polytope,
    lowest_over_cells,
)
from impact.robot.field_cache import level
from impact.robot.kinematics import joint7, link_transforms, planar_ik
from impact.robot.urdf import COLLISION_MARGIN_M, panda_urdf

__all__ = ["ARM_LINKS", "ArmField", "arm_field", "arm_meets", "wrist_cells", "wrist_meets"]

ARM_LINKS = tuple(f"panda_link{i}" for i in range(1, 7))  # posed by the tool's position alone
WRIST_LINK = "panda_link7"  # turns with the hand: its shape around the tool is the yaw's
_PROFILE_STEP_M = 0.0005  # radial resolution of link 7's swept profile


@dataclass(frozen=True, eq=False)
class ArmField:
    """The arm's lowest surface over the cells around a tool at distance `reach_m` [m] from
    the base axis and height `tool_z_m` [m], the arm in its plane at bearing 0.

    Cell p is centred at (d_cells[p], l_cells[p]) * cell_m from the tool centre in the
    radial frame (d toward the tool from the base, l counter-clockwise across); under_m[p]
    is the absolute height [m] of the arm's lowest point anywhere over that cell's square.
    Arrays (P,), sorted by (d, l), read-only; empty where the planar posture cannot reach
    the tool pose (`reachable` False). `reach_m` is the centre of the bin of reaches the
    field holds for, [reach_m - cell_m / 2, reach_m + cell_m / 2]."""

    reach_m: float
    tool_z_m: float
    cell_m: float
    d_cells: np.ndarray
    l_cells: np.ndarray
    under_m: np.ndarray

    @property
    def reachable(self) -> bool:
        """Whether the executor's planar posture reaches some reach of this bin (the field is
        empty otherwise; the executor then falls back to PyBullet's null-space IK, whose
        posture this does not model)."""
        return self.under_m.size > 0

    def lowest_m(self) -> float:
        """The arm's lowest point over the field [m] (+inf if the field is empty)."""
        return float(self.under_m.min(initial=np.inf))


def _quantised(value_m: float, cell_m: float) -> int:
    """Nearest whole number of cells (halves up; the same in every caller)."""
    return math.floor(value_m / cell_m + 0.5)


def arm_field(reach_m: float, tool_z_m: float, cell_m: float = 0.01) -> ArmField:
    """The arm's height field for a tool at `reach_m` [m] from the base axis and height
    `tool_z_m` [m], on cells of `cell_m` [m], computed once per bin (cached).

    The reach is rounded to the nearest multiple of the cell, and the field holds for every
    reach in that bin (`reach_m` reports the bin's centre). The height is rounded to the
    nearest multiple of the cell too (`tool_z_m` reports it): give heights on the cells, as
    the arm follows the tool up and down. Empty (`reachable` False) where planar IK reaches
    neither end of the bin; no error is raised, so that whole grids can be asked."""
    if cell_m <= 0:
        raise ValueError(f"cell_m must be positive, got {cell_m}")
    return _arm_field(_quantised(reach_m, cell_m), _quantised(tool_z_m, cell_m), float(cell_m))


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def _arm_field(reach_cells: int, z_cells: int, cell_m: float) -> ArmField:
    """The field of reach bin `reach_cells` at height `z_cells`: from the height's table
    of every reach bin (`field_cache.level`, kept on disk), or computed where the bin lies
    outside that table."""
    fields = level(z_cells, cell_m, _computed_field)
    field = fields.get(reach_cells)
    return field if field is not None else _computed_field(reach_cells, z_cells, cell_m)


def _computed_field(reach_cells: int, z_cells: int, cell_m: float) -> ArmField:
    """The field of reach bin k = `reach_cells` (tools from k - 1/2 to k + 1/2 cells from
    the base): the union of the fields at both ends of the bin. Within a bin the arm moves
    by little, except where planar IK changes elbow branch: from 0.777-0.788 m of reach
    (depending on the height) to the end of its reach (~0.80 m) it takes the solution with
    joint 4 near 0 and the elbow some 0.16 m lower, and in the bin where it changes, the two
    ends hold one branch each."""
    parts = [_field_at(2 * reach_cells + end, z_cells, cell_m) for end in (-1, 1)]
    d, lat, under = (np.concatenate(c) for c in zip(*parts, strict=True))
    # One height per cell: the lowest of the links over it.
    order = np.lexsort((under, lat, d))
    d, lat, under = d[order], lat[order], under[order]
    first = np.ones(d.size, bool)
    first[1:] = (d[1:] != d[:-1]) | (lat[1:] != lat[:-1])
    return ArmField(
        reach_cells * cell_m,
        z_cells * cell_m,
        cell_m,
        _frozen(d[first].astype(np.int64)),
        _frozen(lat[first].astype(np.int64)),
        # float32 values, so that a field read back from the disk cache is the same bits
        _frozen(under[first].astype(np.float32).astype(np.float64)),
    )


@lru_cache(maxsize=256)  # bin ends shared by neighbouring bins of one height
def _field_at(reach_halves: int, z_cells: int, cell_m: float):
    """Cells (d, l) and heights [m] (with repeats) of links 1-6 for a tool exactly
    `reach_halves` half cells from the base axis and `z_cells` cells high (empty arrays
    where planar IK has no solution). Bin ends are shared by neighbouring bins: cached."""
    reach, z = reach_halves * cell_m / 2, z_cells * cell_m
    q = planar_ik((reach, 0.0, z), 0.0)
    if q is None:
        return _frozen(np.zeros(0, np.int64)), _frozen(np.zeros(0, np.int64)), _frozen(np.zeros(0))
    frames = link_transforms(q)
    parts = [_convex_cells(frames[link], link, reach, cell_m) for link in ARM_LINKS]
    d, lat, under = (np.concatenate(c) for c in zip(*parts, strict=True))
    # PyBullet meets each hull its collision margin further out: sideways through the grown
    # cell squares, downward here.
    return _frozen(d), _frozen(lat), _frozen(under - COLLISION_MARGIN_M)


def _cell_centres(lo: np.ndarray, hi: np.ndarray, reach: float, cell_m: float):
    """Integer (d, l) cells whose centres lie in the world x-y box [lo, hi] at bearing 0,
    and those centres (N, 2) [m]."""
    d = np.arange(
        math.ceil((lo[0] - reach) / cell_m - 1e-9), math.floor((hi[0] - reach) / cell_m + 1e-9) + 1
    )
    lat = np.arange(math.ceil(lo[1] / cell_m - 1e-9), math.floor(hi[1] / cell_m + 1e-9) + 1)
    dd, ll = (a.ravel() for a in np.meshgrid(d, lat, indexing="ij"))
    return dd, ll, np.column_stack([reach + dd * cell_m, ll * cell_m])


@cache
def _link_polytopes(link: str) -> tuple[Polytope, ...]:
    """The link's collision hulls as polytopes in its own frame (built once)."""
    return tuple(convex_polytope(h.vertices) for h in panda_urdf().link_hulls(link))


def _convex_cells(frame: np.ndarray, link: str, reach: float, cell_m: float):
    """Cells (d, l) and heights [m] of one rigid link's hulls at its world frame (4, 4)."""
    out = [
        lowest_over_cells(poly.moved(frame), (reach, 0.0), cell_m, COLLISION_MARGIN_M)
        for poly in _link_polytopes(link)
    ]
    return tuple(np.concatenate(c) for c in zip(*out, strict=True))


# A tool pose the planar posture reaches, at which link 7 is surveyed around the tool: its
# shape there depends on the tool's yaw only (link 7 is fixed to the hand).
_WRIST_SURVEY_POSE = (0.55, 0.10)  # reach [m], tool height [m]


@lru_cache(maxsize=256)
def wrist_cells(yaw_rad: float, cell_m: float = 0.01) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Link 7 (the wrist flange, which turns with the hand) around a tool whose gripper yaw
    is `yaw_rad` [rad] modulo π: world-aligned cell offsets dx, dy (P,) int from the tool
    cell and the link's lowest point over each, as a height above the tool [m] (P,). The
    gripper is symmetric under a half turn but link 7 is not, and the planners' yaws are
    meaningful modulo π, so this is the union of link 7 at yaw and at yaw + π."""
    reach, z = _WRIST_SURVEY_POSE
    parts = []
    base = planar_ik((reach, 0.0, z), 0.0)
    for turn in (0.0, math.pi):
        q = np.array(base, dtype=float)
        # Joint 7 beyond its limits too: the shape around the tool is what is wanted here.
        q[6] = joint7(0.0, yaw_rad + turn)
        frame = link_transforms(q)[WRIST_LINK]
        parts.append(_convex_cells(frame, WRIST_LINK, reach, cell_m))
    d, lat, under = (np.concatenate(c) for c in zip(*parts, strict=True))
    order = np.lexsort((under, lat, d))
    d, lat, under = d[order], lat[order], under[order]
    first = np.ones(d.size, bool)
    first[1:] = (d[1:] != d[:-1]) | (lat[1:] != lat[:-1])
    above = (under[first] - COLLISION_MARGIN_M - z).astype(np.float32).astype(np.float64)
    return _frozen(d[first]), _frozen(lat[first]), _frozen(above)


def wrist_meets(tops_m: np.ndarray, cell_m: float, tool_z_m: float, yaw_rad: float) -> np.ndarray:
    """(nx, ny) bool: tool cells of a grid where link 7, with the tool at height `tool_z_m`
    [m] and gripper yaw `yaw_rad` [rad] (modulo π), comes down into a column of `tops_m`
    (nx, ny) heights [m] (-inf where empty); off-grid cells never meet."""
    tops = np.nan_to_num(np.asarray(tops_m, float), nan=-np.inf)
    nx, ny = tops.shape
    meets = np.zeros((nx, ny), bool)
    dx, dy, above = wrist_cells(float(yaw_rad), float(cell_m))
    # meets[c] = whether tops[c + o] > z[o] for some link cell o (compiled), for the tool
    # cells in the box round the columns taller than the lowest link cell, grown by the
    # link's extent: no other cell can meet. Link cells above the tallest column cannot
    # meet anything.
    from impact.robot.compiled import wrist_meets_box

    z = tool_z_m + above
    low = z < tops.max()
    if not low.any():  # (an empty grid's max is -inf)
        return meets
    dx, dy, z = dx[low], dy[low], z[low]
    r = int(max(np.abs(dx).max(), np.abs(dy).max()))
    rows, cols = np.nonzero(tops > z.min())
    i0, i1 = max(0, rows.min() - r), min(nx, rows.max() + 1 + r)
    j0, j1 = max(0, cols.min() - r), min(ny, cols.max() + 1 + r)
    wrist_meets_box(
        np.ascontiguousarray(tops),
        np.ascontiguousarray(dx, np.int64),
        np.ascontiguousarray(dy, np.int64),
        np.ascontiguousarray(z, np.float64),
        int(i0),
        int(i1),
        int(j0),
        int(j1),
        meets,
    )
    return meets


def arm_meets(
    tops_m: np.ndarray,
    origin_xy: tuple[float, float] | np.ndarray,
    cell_m: float,
    cells: np.ndarray,
    tool_z_m: float,
) -> np.ndarray:
    """Whether the arm (links 1-6), with the tool at height `tool_z_m` [m] over each of the
    tool cells `cells` (N, 2) int of a grid, comes down into what stands on the grid (N,)
    bool.

    Grid: cell (i, j) is centred at origin_xy + (i + 0.5, j + 0.5) * cell_m [m]; `tops_m`
    (nx, ny) is the height [m] of the top of whatever stands in each column (-inf, 0 or NaN
    where nothing does). A tool cell meets where some grid cell g has its top above the
    arm: tops_m[g] > under_m of the field cell nearest to g's centre in the tool cell's
    radial frame, the field being `arm_field` at the tool cell's own reach, turned to its
    bearing atan2(y, x): (d, l) = round(R(-bearing) (g - tool)), in cells. Each grid cell is
    looked up in the field (rather than each field cell dropped on the grid), so that a
    turned field has no holes. Tool cells the planar posture cannot reach never meet (see
    `ArmField.reachable`). The loop over tool cells and columns is compiled
    (`impact.robot.compiled.arm_meets_grid`)."""
    from impact.robot.compiled import arm_meets_grid

    tops = np.nan_to_num(np.asarray(tops_m, float), nan=-np.inf)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    meets = np.zeros(len(cells), bool)
    if cells.size == 0 or tops.size == 0:
        return meets
    origin = np.asarray(origin_xy, float) / cell_m  # the grid in cells, from the base
    tool_xy = origin + cells + 0.5
    reach_cells = np.floor(np.hypot(*tool_xy.T) + 0.5).astype(np.int64)
    bearing = np.arctan2(tool_xy[:, 1], tool_xy[:, 0])
    z_cells = _quantised(tool_z_m, cell_m)
    reaches, group = np.unique(reach_cells, return_inverse=True)
    fields = [_arm_field(int(k), z_cells, float(cell_m)) for k in reaches]
    field_start = np.zeros(len(fields) + 1, np.int64)
    field_start[1:] = np.cumsum([f.under_m.size for f in fields])
    order = np.argsort(group, kind="stable")
    bin_start = np.zeros(len(reaches) + 1, np.int64)
    bin_start[1:] = np.cumsum(np.bincount(group, minlength=len(reaches)))
    cand_i, cand_j = np.nonzero(tops > -np.inf)
    arm_meets_grid(
        np.array(cells[:, 0]),  # copies: writable and contiguous, as the kernel is compiled
        np.array(cells[:, 1]),
        np.cos(bearing),
        np.sin(bearing),
        order,
        bin_start,
        reaches.astype(np.int64),
        field_start,
        np.concatenate([f.d_cells for f in fields]),
        np.concatenate([f.l_cells for f in fields]),
        np.concatenate([f.under_m for f in fields]),
        cand_i.astype(np.int64),
        cand_j.astype(np.int64),
        tops[cand_i, cand_j],
        float(origin[0]),
        float(origin[1]),
        float(tops.max()),
        meets,
    )
    return meets
