"""Compiled loops of the robot model (numba, compiled on first use and cached on disk).

`arm_meets` asks, for every tool cell of a grid and every column that stands on it, whether
the column comes up into the arm: millions of look-ups a grid, which numpy can only do as
one large array per reach bin, with a Python round trip per bin. Here the whole grid is one
call. The arithmetic is the numpy version's, operation for operation (the same turned
offsets, rounded the same way, against the same padded radius; only the bound that prunes
columns far from the base uses the C library's hypot where numpy's caller used Python's,
and a pruned column cannot meet the arm either way): checked against that version, which it
replaced, on every bundled scene at 41 heights, 34 million tool cells with the same answer
(docs/architecture.md, "Benchmark runs", "Throughput"). `tests/robot/test_compiled.py`
keeps the numpy forms as oracles; `tests/robot/test_arm_meets.py` checks the per-cell
definition. `wrist_meets` (link 7) is the same kind of loop, one comparison per link cell.

Imported on first use, not with the package: numba takes a third of a second to import.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def jit(func):
    """numba's njit with its disk cache; where numba finds nowhere to write one (a read-only
    install without a user cache folder) it compiles in every process instead of failing."""
    try:
        return njit(cache=True, nogil=True)(func)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return njit(nogil=True)(func)


@jit
def arm_meets_grid(
    tool_i,
    tool_j,
    cos_b,
    sin_b,
    order,
    bin_start,
    bin_reach,
    field_start,
    field_d,
    field_l,
    field_under,
    cand_i,
    cand_j,
    cand_top,
    origin_i,
    origin_j,
    highest,
    out,
):
    """out[m] = whether tool cell m meets a candidate column (see `occupancy.arm_meets`).

    Tools are grouped by reach bin: bin b holds tools order[bin_start[b]:bin_start[b + 1]]
    and the field cells field_*[field_start[b]:field_start[b + 1]] of reach `bin_reach[b]`
    cells. Candidates: the grid cells (cand_i, cand_j) whose top cand_top is finite."""
    n_bins = bin_reach.shape[0]
    n_cand = cand_i.shape[0]
    sel_i = np.empty(n_cand, np.int64)
    sel_j = np.empty(n_cand, np.int64)
    sel_top = np.empty(n_cand, np.float64)
    for b in range(n_bins):
        t0, t1 = bin_start[b], bin_start[b + 1]
        if t1 == t0:
            continue
        f0, f1 = field_start[b], field_start[b + 1]
        # The field's cells that some top reaches (the others cannot meet anything).
        lowest = np.inf
        d_lo, d_hi, d_abs, l_abs = 1 << 40, -(1 << 40), 0, 0
        for p in range(f0, f1):
            if field_under[p] < highest:
                lowest = min(lowest, field_under[p])
                d_lo = min(d_lo, field_d[p])
                d_hi = max(d_hi, field_d[p])
                d_abs = max(d_abs, abs(field_d[p]))
                l_abs = max(l_abs, abs(field_l[p]))
        if lowest == np.inf:  # no cell kept
            continue
        # Candidates above the field's lowest cell and within its reach of the base.
        k = bin_reach[b]
        along = max(abs(k + 1.0 + d_hi), abs(k - 1.0 + d_lo))
        bound = math.hypot(along, l_abs + 1.0)
        n = 0
        for q in range(n_cand):
            if cand_top[q] > lowest:
                x = (origin_i + cand_i[q]) + 0.5
                y = (origin_j + cand_j[q]) + 0.5
                if math.hypot(x, y) <= bound:
                    sel_i[n] = cand_i[q]
                    sel_j[n] = cand_j[q]
                    sel_top[n] = cand_top[q]
                    n += 1
        if n == 0:
            continue
        # The radius of the numpy version's padded table: every offset fits, turned or not.
        gi_lo, gi_hi = sel_i[:n].min(), sel_i[:n].max()
        gj_lo, gj_hi = sel_j[:n].min(), sel_j[:n].max()
        ti_lo, ti_hi = 1 << 40, -(1 << 40)
        tj_lo, tj_hi = 1 << 40, -(1 << 40)
        for t in range(t0, t1):
            m = order[t]
            ti_lo, ti_hi = min(ti_lo, tool_i[m]), max(ti_hi, tool_i[m])
            tj_lo, tj_hi = min(tj_lo, tool_j[m]), max(tj_hi, tool_j[m])
        span_i = max(gi_hi - ti_lo, ti_hi - gi_lo)
        span_j = max(gj_hi - tj_lo, tj_hi - gj_lo)
        radius = max(math.ceil(math.hypot(span_i, span_j)) + 1, d_abs, l_abs)
        # The kept cells in a box (d_lo..d_hi, -l_abs..l_abs), +inf elsewhere.
        width = 2 * l_abs + 1
        box = np.full((d_hi - d_lo + 1) * width, np.inf)
        for p in range(f0, f1):
            if field_under[p] < highest:
                box[(field_d[p] - d_lo) * width + field_l[p] + l_abs] = field_under[p]
        shift = radius + 0.5
        for t in range(t0, t1):
            m = order[t]
            c, s = cos_b[m], sin_b[m]
            ti, tj = float(tool_i[m]), float(tool_j[m])
            # numpy: d = c gi + s gj + (r + 1/2 - c ti - s tj), lat = c gj - s gi +
            # (r + 1/2 + s ti - c tj), each truncated: the offset rounded, plus r.
            d_const = (shift - c * ti) - s * tj
            l_const = (shift + s * ti) - c * tj
            hit = False
            for q in range(n):
                gi, gj = float(sel_i[q]), float(sel_j[q])
                d = c * gi
                d += s * gj
                d += d_const
                lat = c * gj
                lat -= s * gi
                lat += l_const
                di = np.int64(d) - radius
                li = np.int64(lat) - radius
                if di < d_lo or di > d_hi or li < -l_abs or li > l_abs:
                    continue
                if sel_top[q] > box[(di - d_lo) * width + li + l_abs]:
                    hit = True
                    break
            out[m] = hit


@jit
def wrist_meets_box(tops, dx, dy, z, i0, i1, j0, j1, out):
    """out[i, j] = whether some link cell p stands over a column taller than z[p]:
    tops[i + dx[p], j + dy[p]] > z[p] (off the grid never), for the tool cells of the box
    [i0, i1) x [j0, j1) (see `occupancy.wrist_meets`)."""
    nx, ny = tops.shape
    for i in range(i0, i1):
        for j in range(j0, j1):
            for p in range(dx.shape[0]):
                ti, tj = i + dx[p], j + dy[p]
                if 0 <= ti < nx and 0 <= tj < ny and tops[ti, tj] > z[p]:
                    out[i, j] = True
                    break


def warm() -> None:
    """Load every kernel here in this process (compiling it on the first run on a machine):
    a bench worker does it once, so the trials it forks inherit them instead of paying
    numba's import and load, about half a second, each."""
    empty_i, empty_f = np.zeros(0, np.int64), np.zeros(0)
    one = np.zeros(1, np.int64)
    arm_meets_grid(
        *(empty_i, empty_i, empty_f, empty_f, empty_i, one, empty_i, one, empty_i, empty_i),
        *(empty_f, empty_i, empty_i, empty_f, 0.0, 0.0, 0.0, np.zeros(0, np.bool_)),
    )
    grid, cells = np.zeros((1, 1)), np.zeros((1, 1), np.bool_)
    wrist_meets_box(grid, empty_i, empty_i, empty_f, 0, 0, 0, 0, cells)
