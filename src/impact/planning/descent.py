"""The way down from the start (an extension of paper Sec. IV-B-2's planar search): where
the search begins, and the transit that gets the tool there.

The A* searches at a travel height. Its start is the start pose's cell when the gripper fits
there; otherwise a transit flies from the start, above what stands below, to the nearest
free descent points and comes down there (`start_states`). Functions of the running search
(`astar._Search`), whose placements, layers and grid they read.
"""

from __future__ import annotations

import math

import numpy as np

from impact.planning.gripper import FINGERTIP_BELOW_TOOL_M, yaw_of_bin
from impact.robot.kinematics import planar_reach_between_m
from impact.robot.occupancy import arm_meets


def inside_at_start_height(search, si: int, sj: int, sb: int) -> str:
    """Why the gripper at the start pose itself meets an object, or "" when it does not."""
    maps, m = search.problem.maps, search.problem.motion
    k = search.problem.gripper.kernel(yaw_of_bin(sb, search.cfg.yaw_bins), search.grid.cell_m)
    r = k.shape[0] // 2
    lowest = m.approach_height_m - FINGERTIP_BELOW_TOOL_M
    for n in maps.names:
        tops = maps.column_tops(n)
        under = window(tops, si, sj, r)[k]
        if under.max() == 0:
            continue
        top = under.max() * search.grid.cell_m + maps.grid.origin[2]
        if top > lowest:
            return (
                f"the gripper at the start pose ({search.problem.start.x:.3f}, "
                f"{search.problem.start.y:.3f}, {m.approach_height_m:.2f} m) is inside "
                f"'{n}' (its perceived top is {top:.2f} m)"
            )
    return ""


def start_states(search, si: int, sj: int, sb: int) -> tuple[list[tuple[tuple, float]], str]:
    """The states the search begins from, with their g, or none and why.

    The start itself when the gripper fits there at travel height; else the free descent
    points (valid placements touching no pushable object; the target may be beside) within
    `descent_margin_m` of the nearest one, reached by a transit above what stands below
    and priced like a Move (λ_m per cell, λ_r per 45° turned on the way) plus their P(s).
    A transit is a way down, not across: the search stays the paper's planar one, so a
    descent point is never chosen for being nearer the target than the start's own free
    region."""
    cfg, ny = search.cfg, search.ny
    disp0 = ((0, 0),) * search.n_obj
    anywhere = search.opts.descend_anywhere
    start_ok = search.penalty(si, sj, sb, disp0) is not None and _holds_down(search)
    if start_ok and not anywhere:
        return [(search.state(si, sj, sb, disp0), 0.0)], ""
    table, _ = search.placements(0)
    free = []
    for b in range(search.L.bins):
        ok = np.isfinite(np.asarray(table[b]).reshape(search.L.shape))
        for o in search.L.objects:
            ok &= ~o.hit[b]
        ii, jj = np.nonzero(ok)
        if len(ii):
            free.append((b, ii, jj, np.asarray(table[b])[ii * ny + jj]))
    if not free:
        return [], "the gripper fits nowhere on the map at travel height"
    d_min = min(np.hypot(ii - si, jj - sj).min() for _, ii, jj, _ in free)
    limit = math.inf if anywhere else d_min + cfg.descent_margin_m / search.grid.cell_m
    half = max(1, search.L.bins // 2)
    sources, search.transits = [], {}
    if start_ok:  # only with descend_anywhere: the start itself is one of the sources
        sources.append((search.state(si, sj, sb, disp0), 0.0))
    for b, ii, jj, p in free:
        d = np.hypot(ii - si, jj - sj)
        near = (d <= limit + 1e-9) & np.isfinite(search.L.heuristic[ii, jj])
        turn = min((b - sb) % search.L.bins, (sb - b) % search.L.bins)
        turns = math.ceil(min(turn, half) / cfg.max_rotate_bins)
        for i, j, dd, pp in zip(ii[near], jj[near], d[near], p[near], strict=True):
            if start_ok and i == si and j == sj and b == sb:
                continue
            c = cfg.lambda_m * float(dd) + cfg.lambda_r * turns
            s = search.state(int(i), int(j), b, disp0)
            search.transits[s] = (c, float(pp))
            sources.append((s, c + float(pp)))
    if not sources:
        return [], "the target cannot be reached from the free descent points nearest the start"
    hand_r = search.problem.gripper.kernel(0.0, search.grid.cell_m).shape[0] // 2
    tops = search.problem.maps.tops_m(search.problem.maps.names)
    height = transit_height_within(search, tops, si, sj, limit + hand_r)
    ends = np.unique(np.array([(si, sj), *((s[0], s[1]) for s, _ in sources)]), axis=0)
    height = arm_clear_height(search, tops, ends, height)
    # The arm must hold the tool all the way: up from the start to the transit height,
    # and down at the descent point to the travel height (`MotionConfig.arm_reach`).
    if search.problem.motion.arm_reach:
        m, start = search.problem.motion, search.problem.start
        near, far = planar_reach_between_m(m.approach_height_m, height)
        if not near <= math.hypot(start.x, start.y) <= far:
            return (
                [],
                f"the arm cannot hold the tool over the start at the transit height "
                f"({height:.2f} m)",
            )
        near, far = planar_reach_between_m(m.travel_height_m, height)
        sources = [
            (s, g0)
            for s, g0 in sources
            if s not in search.transits
            or near <= math.hypot(*search.grid.cell_centre_xy(s[0], s[1])) <= far
        ]
        if not sources:
            return (
                [],
                "the arm cannot hold the tool on the way down at the descent points "
                "nearest the start",
            )
    search.transit_height = height
    return sources, ""


def _holds_down(search) -> bool:
    """Whether the arm holds the tool all the way down from the start pose to the travel
    height over the start (always, for a start at travel height or without
    `MotionConfig.arm_reach`)."""
    m, start = search.problem.motion, search.problem.start
    if not m.arm_reach or m.approach_height_m <= m.travel_height_m + 1e-9:
        return True
    near, far = planar_reach_between_m(m.travel_height_m, m.approach_height_m)
    return near <= math.hypot(start.x, start.y) <= far


def arm_clear_height(search, tops: np.ndarray, cells: np.ndarray, height: float) -> float:
    """The lowest height [m] from `height` up, in steps of a cell, at which links 1-6
    (`robot.occupancy`) meet none of the columns `tops` (nx, ny) [m] with the tool over any
    of `cells` (the two ends of every transit); at most 0.2 m above the tallest object.
    Link 7 sits 0.10 m above the tool, so at transit height it clears what the hand does."""
    if not np.isfinite(tops).any():
        return height
    cell, origin = search.grid.cell_m, search.grid.origin[:2]
    ceiling = float(np.nanmax(np.where(np.isfinite(tops), tops, np.nan))) + 0.2
    while height < ceiling and arm_meets(tops, origin, cell, cells, height).any():
        height += cell
    return height


def transit_height_within(search, tops: np.ndarray, si: int, sj: int, radius_cells: float) -> float:
    """Tool height [m] of a transit near (si, sj): the start height, or higher where a
    column of `tops` (nx, ny) [m] within `radius_cells` (inf: anywhere) stands taller than
    the fingertips would clear."""
    m = search.problem.motion
    ii, jj = np.indices(search.L.shape)
    near = np.hypot(ii - si, jj - sj) <= radius_cells
    tallest = float(np.maximum(tops[near], 0.0).max()) if near.any() else 0.0
    return max(m.approach_height_m, tallest + FINGERTIP_BELOW_TOOL_M + m.transit_clearance_m)


def window(a: np.ndarray, i: int, j: int, r: int) -> np.ndarray:
    """The (2r+1, 2r+1) window of `a` centred on cell (i, j); cells off the grid are 0."""
    ii = np.arange(i - r, i + r + 1)[:, None]
    jj = np.arange(j - r, j + r + 1)[None, :]
    inside = (ii >= 0) & (ii < a.shape[0]) & (jj >= 0) & (jj < a.shape[1])
    return np.where(inside, a[np.clip(ii, 0, a.shape[0] - 1), np.clip(jj, 0, a.shape[1] - 1)], 0)
