"""Precomputed search layers: validity, placement penalty P(s) and goal, per yaw bin.

The gripper's footprint is correlated once per yaw bin with each map layer, so evaluating a
state costs a few array look-ups. Objects whose top stays below the hand at travel height
meet only the fingers. Low-cost objects can be displaced by pushes; their layers
are kept per object and looked up at (cell - displacement), which is exact because moving an
object translates its contribution (paper Sec. IV-B-2: the state carries D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import fft as sfft
from scipy import ndimage, signal

from impact.costmap.maps import CostMaps
from impact.costmap.push import boundary_cells, reverse_normals
from impact.planning.config import AStarConfig
from impact.planning.gripper import FINGERTIP_BELOW_TOOL_M, GripperFootprint, yaw_of_bin
from impact.robot.kinematics import planar_reachable
from impact.robot.occupancy import arm_meets, wrist_meets


@dataclass(frozen=True)
class ObjectLayer:
    """One pushable (low-cost) object's contribution, at zero displacement.

    mean[b], hit[b], count[b], over_max[b]: (nx, ny) per yaw bin; over_max marks placements that are
    invalid because they overlap more than `max_brush_cells` of the object or a cell of M'
    above `max_cell_cost`. blocked: (2nx-1, 2ny-1) bool over
    displacements (dx + nx - 1, dy + ny - 1): the object would touch a high-cost object or the
    target, or leave less than half of it on the map. boundary: (K, 2) cells, normals (K, 2),
    values (K,).
    """

    name: str
    footprint: np.ndarray
    mean: tuple[np.ndarray, ...]
    hit: tuple[np.ndarray, ...]
    count: tuple[np.ndarray, ...]  # per bin: the object's cells under the gripper
    # per bin: its cells grown by AStarConfig.contact_margin_cells under the gripper
    # (`move_contact` "leave"; the same as `count` otherwise)
    near_count: tuple[np.ndarray, ...]
    # per bin: the gripper within AStarConfig.graze_margin_cells of the object (all False at 0)
    graze: tuple[np.ndarray, ...]
    over_max: tuple[np.ndarray, ...]
    blocked: np.ndarray
    boundary: np.ndarray
    normals: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class SearchLayers:
    """Everything the A* looks up, on the maps' 2D grid."""

    shape: tuple[int, int]
    bins: int
    invalid: tuple[np.ndarray, ...]  # per bin: the gripper leaves the map or hits a fixed cell
    base_mean: tuple[np.ndarray, ...]  # per bin: mean cost of the fixed cells under it
    proximity: tuple[np.ndarray, ...]  # per bin: proximity penalty toward high-cost cells
    goal: tuple[np.ndarray, ...]  # per bin: the fingers touch the target
    heuristic: np.ndarray  # (nx, ny) admissible cost-to-go; inf where no goal is reachable
    objects: tuple[ObjectLayer, ...]
    kernel_cells: tuple[int, ...]  # cells under the gripper per bin


@lru_cache(maxsize=32)
def _gripper_correlator(
    shape: tuple[int, int], gripper: GripperFootprint, cell_m: float, bins: int
) -> _Correlator:
    """The hand's kernels per yaw bin, then the fingers': the same for every plan on maps of
    one shape."""
    hand = [gripper.kernel(yaw_of_bin(b, bins), cell_m) for b in range(bins)]
    fingers = [gripper.kernel(yaw_of_bin(b, bins), cell_m, fingers=True) for b in range(bins)]
    return _Correlator(shape, (*hand, *fingers))


class _Correlator:
    """Σ over each of a set of odd-sized kernels centred at each cell of an (nx, ny) map, in
    the frequency domain: each kernel's spectrum is taken once (the gripper's, once per map
    shape: `_gripper_correlator`), each layer's once, and one inverse transform gives a
    layer's sums under every kernel asked for (the same sums as correlating kernel by
    kernel; a layer build asks for some 20 layers under 24 kernels). A kernel cell off the
    map reads `outside`."""

    def __init__(self, shape: tuple[int, int], kernels: tuple[np.ndarray, ...]) -> None:
        self.shape = shape
        self.r = max(k.shape[0] // 2 for k in kernels)
        # The map padded by r, convolved in full with a (2r + 1)-sized kernel.
        self.fshape = tuple(sfft.next_fast_len(n + 4 * self.r, real=True) for n in shape)
        size = 2 * self.r + 1
        flipped = np.zeros((len(kernels), size, size))
        for i, k in enumerate(kernels):
            o = self.r - k.shape[0] // 2  # a smaller kernel sits in the middle
            flipped[i, o : o + k.shape[0], o : o + k.shape[1]] = k[::-1, ::-1]
        self.spectra = sfft.rfft2(flipped, self.fshape)
        self.spectra.setflags(write=False)

    def apply(
        self, layer: np.ndarray, outside: float = 0.0, kernels: list[int] | None = None
    ) -> list[np.ndarray]:
        """The sums of `layer` under each kernel (or those indexed by `kernels`), in order."""
        r, (nx, ny) = self.r, self.shape
        padded = np.pad(np.asarray(layer, dtype=float), r, constant_values=outside)
        spectra = self.spectra if kernels is None else self.spectra[kernels]
        full = sfft.irfft2(sfft.rfft2(padded, self.fshape)[None] * spectra, self.fshape)
        out = full[:, 2 * r : 2 * r + nx, 2 * r : 2 * r + ny]
        return list(np.where(np.abs(out) < 1e-9, 0.0, out))


def build_layers(
    maps: CostMaps,
    values: np.ndarray,
    pushable: tuple[str, ...],
    fixed_obstacles: tuple[str, ...],
    gripper: GripperFootprint,
    config: AStarConfig,
    travel_height_m: float = 0.04,
    goal: tuple[np.ndarray, ...] | None = None,
    arm_reach: bool = True,
) -> SearchLayers:
    """Layers for one search.

    values: the 2D map the search prices cells with (M or M'). pushable: objects that may be
    displaced (their cells are priced and penalised as contact). fixed_obstacles: objects the
    gripper may never overlap. goal: per yaw bin, (nx, ny) bool where the search ends, in
    place of "the gripper touches the target at travel height" (a checked last descent).
    arm_reach: tool cells where the executor's posture cannot hold the tool at this height
    are invalid (`MotionConfig.arm_reach`).
    """
    nx, ny = maps.grid.shape_2d
    cell = maps.grid.cell_m
    bins = config.yaw_bins
    target = maps.footprints[maps.target]
    fixed = np.zeros((nx, ny), dtype=bool)
    fixed_low = np.zeros((nx, ny), dtype=bool)  # below the hand: only the fingers meet them
    low = _low_objects(maps, travel_height_m, gripper.hand_above_tool_m)
    for n in fixed_obstacles:
        fixed |= maps.footprints[n]
        if n in low:
            fixed_low |= maps.footprints[n]
    # The arm above the hand (`impact.robot.occupancy`, from the Panda's URDF): links 1-6
    # at the executor's posture, and link 7 turned with each yaw bin; they meet a column
    # where its top is above their lowest surface there, whatever the object's height.
    all_cells = np.argwhere(np.ones((nx, ny), dtype=bool))
    origin_xy = maps.grid.origin[:2]

    def arm_over(names) -> np.ndarray:
        """(nx, ny) bool: tool cells where the arm meets one of `names`."""
        tops = maps.tops_m(names)
        if not np.isfinite(tops).any():
            return np.zeros((nx, ny), dtype=bool)
        return arm_meets(tops, origin_xy, cell, all_cells, travel_height_m).reshape(nx, ny)

    def wrist_over(names) -> list[np.ndarray]:
        """Per yaw bin, (nx, ny) bool: tool cells where link 7 meets one of `names`."""
        tops = maps.tops_m(names)
        yaws = [yaw_of_bin(b, config.yaw_bins) for b in range(config.yaw_bins)]
        return [wrist_meets(tops, cell, travel_height_m, y) for y in yaws]

    # The arm may not meet a tall target either: only the gripper is meant to touch it.
    # Where the executor's posture cannot hold the tool at this height (near the base), the
    # arm model does not hold either: no placement there.
    arm_blocked = arm_over((*fixed_obstacles, maps.target))
    if arm_reach:
        arm_blocked |= ~reachable_cells(maps, travel_height_m)
    wrist_blocked = wrist_over((*fixed_obstacles, maps.target))
    movable = np.zeros((nx, ny), dtype=bool)
    for n in pushable:
        movable |= maps.footprints[n]
    # Cells of neither kind (empty, the target) are priced where they are.
    static_values = np.where(movable | fixed, 0.0, values)
    over_max_static = (values > config.max_cell_cost) & ~movable & ~fixed_low
    dist_fixed = ndimage.distance_transform_edt(~fixed) * cell if fixed.any() else None

    target_tall = maps.target not in low
    # The gripper touches the target where the target stands above its fingertips: with
    # `touch_at_fingers`, the cells whose column ends more than half a cell past them (a
    # bottle's neck at its top, a bowl's rim), else its whole footprint seen from above.
    # Counted in whole voxels, a column ending exactly half a cell past them is not (at a
    # last descent, fingertips 1.5 cm below the top: the top layer of voxels only).
    reached = target
    if config.touch_at_fingers:
        fingertips_m = travel_height_m - FINGERTIP_BELOW_TOOL_M
        past = (fingertips_m - maps.grid.origin[2]) / cell + 0.5 + 1e-6  # voxels up
        above = target & (maps.column_tops(maps.target) > past)
        reached = above if above.any() else target
    kernels = [gripper.kernel(yaw_of_bin(b, bins), cell) for b in range(bins)]
    finger_kernels = [gripper.kernel(yaw_of_bin(b, bins), cell, fingers=True) for b in range(bins)]
    kcount = [int(k.sum()) for k in kernels]
    correlator = _gripper_correlator((nx, ny), gripper, cell, bins)
    hand = list(range(bins))
    fingers = list(range(bins, 2 * bins))

    def under(layer: np.ndarray, which: list[int], outside: float = 0.0) -> list[np.ndarray]:
        """Per yaw bin, the sum of `layer` under the hand's (or the fingers') cells."""
        return correlator.apply(layer, outside, which)

    off_map = [c > 0.5 for c in under(np.zeros((nx, ny)), hand, outside=1.0)]
    blocked = [
        (c > 0.5) | (f > 0.5)
        for c, f in zip(
            under((fixed & ~fixed_low) | over_max_static, hand),
            under(fixed_low, fingers),
            strict=True,
        )
    ]
    invalid = [off_map[b] | arm_blocked | wrist_blocked[b] | blocked[b] for b in range(bins)]
    base_mean = [c / n for c, n in zip(under(static_values, hand), kcount, strict=True)]
    proximity = []
    for k in kernels:
        if dist_fixed is not None and config.proximity_m > 0:
            nearest = ndimage.grey_erosion(dist_fixed, footprint=k, mode="nearest")
            proximity.append(config.w_proximity * np.clip(1 - nearest / config.proximity_m, 0, 1))
        else:
            proximity.append(np.zeros((nx, ny)))
    # Reaching = touching the target with the gripper: the hand, where the target is
    # tall enough to meet it at travel height, else the fingers (paper Sec. V-D).
    touch = [c > 0.5 for c in under(reached, hand if target_tall else fingers)]

    goal = tuple(touch) if goal is None else goal
    heuristic = relaxed_cost_to_go(invalid, list(goal), config.lambda_m)

    high_or_target = fixed | target
    objects = []
    for name in pushable:
        fp = maps.footprints[name]
        vals = np.where(fp, values, 0.0)
        # The hand passes over a low object: only the fingers touch (and push) it, and they
        # may brush it by the same share of their cells as the whole gripper may.
        touching = fingers if name in low else hand
        brush = config.max_brush_cells * (
            finger_kernels[0].sum() / kernels[0].sum() if name in low else 1.0
        )
        mean = tuple(c / n for c, n in zip(under(vals, touching), kcount, strict=True))
        under_fp = under(fp, touching)
        count = tuple(np.rint(c).astype(int) for c in under_fp)
        near_count = count
        if config.move_contact == "leave" and config.contact_margin_cells > 0:
            grown = ndimage.binary_dilation(fp, iterations=config.contact_margin_cells)
            near_count = tuple(np.rint(c).astype(int) for c in under(grown, touching))
        if config.graze_margin_cells > 0:
            near = ndimage.binary_dilation(fp, iterations=config.graze_margin_cells)
            graze = tuple(c > 0.5 for c in under(near, touching))
        else:
            graze = tuple(np.zeros((nx, ny), dtype=bool) for _ in touching)
        arm_hit = arm_over((name,))
        wrist_hit = wrist_over((name,))
        hit = tuple((c > 0) | arm_hit | w for c, w in zip(count, wrist_hit, strict=True))
        # A placement may brush a pushable object, not stand in it: moving through an object
        # would push it in ways the search does not model; displacing it is Push's job.
        over = tuple(
            (c > 0.5) | (n > brush + 0.5)
            for c, n in zip(
                under(fp & (values > config.max_cell_cost), touching), under_fp, strict=True
            )
        )
        blocked = _blocked_shifts(fp, high_or_target)
        edge = boundary_cells(fp)
        cells = np.argwhere(edge)
        normals = maps.normals[edge]
        if np.isnan(normals).any():  # isotropic maps carry no normals: derive them here
            normals = reverse_normals(fp, maps.config.normal_smoothing_cells)[edge]
        objects.append(
            ObjectLayer(
                name,
                fp,
                mean,
                hit,
                count,
                near_count,
                graze,
                over,
                blocked,
                cells,
                np.nan_to_num(normals),
                values[edge],
            )
        )
    return SearchLayers(
        shape=(nx, ny),
        bins=bins,
        invalid=tuple(invalid),
        base_mean=tuple(base_mean),
        proximity=tuple(proximity),
        goal=tuple(goal),
        heuristic=heuristic,
        objects=tuple(objects),
        kernel_cells=tuple(kcount),
    )


def reachable_cells(maps: CostMaps, tool_z_m: float) -> np.ndarray:
    """(nx, ny) bool: the map's cells over whose centre the executor's planar posture holds
    the tool at height `tool_z_m` [m] (`robot.kinematics.planar_reachable`)."""
    ii, jj = np.indices(maps.grid.shape_2d)
    return planar_reachable(maps.grid.cell_centre_xy(ii, jj), tool_z_m)


def relaxed_cost_to_go(
    invalid: list[np.ndarray], goal: list[np.ndarray], per_cell: float
) -> np.ndarray:
    """h: per_cell x the 8-connected grid distance to the nearest goal cell, through cells
    where the gripper fits at some yaw (fixed obstacles never move, so every real path stays
    in them). Admissible and consistent; infinite where no goal can be reached at all."""
    free = ~np.logical_and.reduce(invalid)
    enter = np.where(free, 0.0, math.inf)  # only the steps are paid
    return penalised_cost_to_go(enter, np.logical_or.reduce(goal), per_cell)


def penalised_cost_to_go(enter: np.ndarray, goal: np.ndarray, per_cell: float) -> np.ndarray:
    """The least cost from each cell to a goal cell when every step pays per_cell x its
    length plus `enter` of the cell it enters (a Move's C(a) + P(s) with P at its least over
    the yaw bins; inf where no yaw fits), 8-connected: a lower bound on what Moves and
    Rotates spend, consistent (each step's bound is below the step's cost). Infinite where
    no goal can be reached at all."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    free = np.isfinite(enter)
    goals = goal & free
    nx, ny = free.shape
    index = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, weights = [], [], []
    # Dijkstra runs from the goals outwards, so an edge a -> b is the Move b -> a and pays
    # what entering a costs.
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        sa = (slice(max(0, -di), nx - max(0, di)), slice(max(0, -dj), ny - max(0, dj)))
        sb = (slice(max(0, di), nx - max(0, -di)), slice(max(0, dj), ny - max(0, -dj)))
        both = free[sa] & free[sb]
        ia, ib = index[sa][both], index[sb][both]
        step = per_cell * math.hypot(di, dj)
        rows += [ia, ib]
        cols += [ib, ia]
        weights += [step + enter[sa][both], step + enter[sb][both]]
    n = nx * ny
    source = n  # a virtual node joined to every goal cell at cost 0
    g_idx = index[goals]
    rows.append(np.full(len(g_idx), source))
    cols.append(g_idx)
    weights.append(np.zeros(len(g_idx)))
    graph = coo_matrix(
        (np.concatenate(weights) + 1e-12, (np.concatenate(rows), np.concatenate(cols))),
        shape=(n + 1, n + 1),
    ).tocsr()
    return dijkstra(graph, directed=True, indices=source)[:n].reshape(nx, ny)


def _low_objects(maps: CostMaps, travel_height_m: float, hand_above_m: float) -> set[str]:
    """Objects whose top stays below the hand when the tool is at travel height: the hand
    passes over them, and only the fingers can touch or push them."""
    reach = travel_height_m + hand_above_m
    return {n for n in maps.names if maps.top_m(n) <= reach}


def _blocked_shifts(fp: np.ndarray, forbidden: np.ndarray) -> np.ndarray:
    """Displacements that put the footprint on a forbidden cell or mostly off the map: past
    the map's edge the table goes on (M' scores such a push outcome safe), but an object
    must keep at least half its cells where the cameras watch."""
    overlap = signal.fftconvolve(forbidden.astype(float), fp[::-1, ::-1].astype(float), "full")
    blocked = overlap > 0.5
    on_map = signal.fftconvolve(np.ones(fp.shape), fp[::-1, ::-1].astype(float), "full")
    blocked |= 2 * np.rint(on_map) < fp.sum()
    return blocked
