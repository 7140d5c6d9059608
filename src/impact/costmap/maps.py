"""The cost grids V (3D) and M = max_z V (2D) from labelled voxels and object costs."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from impact.costmap.config import COST_MAX, COST_MIN, TARGET_COST, CostMapConfig
from impact.perception.fusion import EMPTY, TABLE, LabelledVoxels
from impact.perception.grid import VoxelGrid


@dataclass(frozen=True)
class CostMaps:
    """Everything the planners search, on one grid.

    V: (nx, ny, nz) cost per voxel (empty 0, table 10, target -1). M: (nx, ny) = max_z V over
    the slices above `ignore_below_m`, target cells -1. M_prime: M with push safety on the
    boundaries of low-cost objects. f_s: (nx, ny) aggregated push safety in [0, 1] on those
    boundaries, NaN elsewhere. normals: (nx, ny, 2) unit reverse surface normals (into the
    object) on those boundaries, NaN elsewhere. footprints: name -> (nx, ny) bool.
    """

    grid: VoxelGrid
    costs: dict[str, int]
    target: str
    V: np.ndarray
    M: np.ndarray
    M_prime: np.ndarray
    f_s: np.ndarray
    normals: np.ndarray
    footprints: dict[str, np.ndarray]
    owner: np.ndarray  # (nx, ny) int16 index into `label_names` of who sets M there, or -1
    names: tuple[str, ...]
    labels: np.ndarray  # (nx, ny, nz) int16 fused voxel labels, index into `label_names`
    label_names: tuple[str, ...]
    config: CostMapConfig

    def is_low_cost(self, name: str) -> bool:
        c = self.costs[name]
        return name != self.target and COST_MIN <= c <= self.config.low_cost_max

    def is_high_cost(self, name: str) -> bool:
        return name != self.target and self.costs[name] > self.config.low_cost_max

    def top_m(self, name: str) -> float:
        """Height [m] of the top of an object's highest voxel (0 when it has none)."""
        idx = self.label_names.index(name)
        ks = np.nonzero((self.labels == idx).any(axis=(0, 1)))[0]
        return float((ks.max() + 1) * self.grid.cell_m + self.grid.origin[2]) if len(ks) else 0.0

    def column_tops(self, name: str) -> np.ndarray:
        """(nx, ny) int: per cell, how many voxels up the object's highest one ends (0 where
        it has none)."""
        idx = self.label_names.index(name)
        mine = self.labels == idx
        return np.where(
            mine.any(axis=2), self.labels.shape[2] - np.argmax(mine[:, :, ::-1], axis=2), 0
        )

    def tops_m(self, names) -> np.ndarray:
        """(nx, ny) height [m] of the top face of the highest voxel of any of `names` per
        cell, -inf where none of them has a voxel (what the arm above the hand may meet)."""
        tops = np.zeros(self.grid.shape_2d, dtype=int)
        for n in names:
            tops = np.maximum(tops, self.column_tops(n))
        return np.where(tops > 0, tops * self.grid.cell_m + self.grid.origin[2], -np.inf)

    @property
    def low_cost_objects(self) -> tuple[str, ...]:
        return tuple(n for n in self.names if self.is_low_cost(n))

    @property
    def high_cost_objects(self) -> tuple[str, ...]:
        return tuple(n for n in self.names if self.is_high_cost(n))


def check_costs(costs: Mapping[str, int], names: tuple[str, ...], target: str) -> dict[str, int]:
    """Costs for exactly the mapped objects, integers 0..10 with the target at -1."""
    out = {}
    for name in names:
        if name not in costs:
            raise ValueError(f"object '{name}' has no cost")
        c = costs[name]
        if isinstance(c, bool) or int(c) != c:
            raise ValueError(f"object '{name}': cost {c!r} is not an integer")
        c = int(c)
        if name == target:
            if c != TARGET_COST:
                raise ValueError(f"object '{name}' is the target; its cost must be -1, got {c}")
        elif not COST_MIN <= c <= COST_MAX:
            raise ValueError(f"object '{name}': cost {c} is outside {COST_MIN}..{COST_MAX}")
        out[name] = c
    if target not in names:
        raise ValueError(f"the target '{target}' is not in the maps (no camera saw it)")
    return out


def cost_volume(
    voxels: LabelledVoxels, costs: Mapping[str, int], config: CostMapConfig
) -> np.ndarray:
    """V: each voxel's object cost; free space 0, the table `table_cost`."""
    lut = np.zeros(len(voxels.names) + 1, dtype=np.float32)  # last entry: EMPTY
    for i, name in enumerate(voxels.names):
        lut[i] = config.table_cost if name == TABLE else float(costs.get(name, 0))
    return lut[np.where(voxels.labels == EMPTY, len(voxels.names), voxels.labels)]


def flatten(
    V: np.ndarray, voxels: LabelledVoxels, target: str, config: CostMapConfig
) -> tuple[np.ndarray, np.ndarray]:
    """M = max over z of V above `ignore_below_m`, with target cells -1; and who owns each cell."""
    k0 = int(np.ceil(config.ignore_below_m / voxels.grid.cell_m - 1e-9))
    upper = V[:, :, k0:]
    labels = voxels.labels[:, :, k0:]
    if upper.shape[2] == 0:
        raise ValueError("ignore_below_m leaves no slice of the grid")
    M = upper.max(axis=2)
    # The owner is the costliest object in the column; a 0-cost object still owns its cells.
    key = np.where(labels == EMPTY, -np.inf, upper)
    k = key.argmax(axis=2)
    owner = np.take_along_axis(labels, k[:, :, None], axis=2)[:, :, 0].astype(np.int16)
    t = voxels.index(target)
    # table voxels live below ignore_below_m, so `owner` names objects only
    on_target = (labels == t).any(axis=2)
    M = np.where(on_target, float(TARGET_COST), M).astype(np.float32)
    owner[on_target] = t
    return M, owner
