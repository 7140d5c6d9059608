"""The lower surface of a convex polytope seen from below, exactly, per grid cell.

A convex polytope is {p : n_i · p <= d_i}. Over a point (x, y) its lowest point is the
largest bound of the facets facing down (n_z < 0), z >= (d_i - n_x x - n_y y) / n_z, and the
vertical line meets the polytope where that is at most the smallest bound of the facets
facing up (and it is within the vertical facets).

Over a whole cell square the lowest point is the lowest vertex of the polytope cut by the
cell's vertical prism, and those vertices are of three kinds: the polytope's own vertices
inside the prism, its edges crossing the prism's sides, and the prism's vertical edges
(the cell corners) meeting its lower surface. `lowest_over_cells` takes the lowest of all
three per cell: exact, and no convex hull to rebuild per pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

_VERTICAL = 1e-9  # |n_z| below this: a vertical facet, bounding x-y only
_ON_M = 1e-9  # tolerance for lying on a boundary [m]
_STEEP = 1e-4  # |n_z| below this: a wall, left to its neighbours by the rasterisers


@dataclass(frozen=True, eq=False)
class Planes:
    """Facets of a convex polytope: unit `normals` (F, 3) and `offsets` (F,) [m], the
    polytope being n · p <= d for every facet."""

    normals: np.ndarray
    offsets: np.ndarray


@dataclass(frozen=True, eq=False)
class Polytope:
    """A convex polytope: its `vertices` (V, 3) [m], its triangular facets `faces` (F, 3)
    vertex indices with their `planes`, and its `edges` (E, 2) vertex indices with the two
    facets on either side, `edge_faces` (E, 2) (a triangulated hull: coplanar neighbours
    are harmless)."""

    vertices: np.ndarray
    faces: np.ndarray
    planes: Planes
    edges: np.ndarray
    edge_faces: np.ndarray

    def moved(self, transform: np.ndarray) -> Polytope:
        """The polytope under the rigid transform (4, 4)."""
        r, t = transform[:3, :3], transform[:3, 3]
        normals = self.planes.normals @ r.T
        return Polytope(
            self.vertices @ r.T + t,
            self.faces,
            Planes(normals, self.planes.offsets + normals @ t),
            self.edges,
            self.edge_faces,
        )


def convex_polytope(points: np.ndarray) -> Polytope:
    """The convex hull of points (V, 3) [m] as a Polytope."""
    hull = ConvexHull(np.asarray(points, dtype=float))
    tri, neighbours = hull.simplices, hull.neighbors
    # Edge i of triangle s is opposite its vertex i, shared with neighbours[s, i]; each edge
    # is listed once, from the triangle with the smaller index.
    s, i = np.nonzero(np.arange(len(tri))[:, None] < neighbours)
    edges = np.column_stack([tri[s, (i + 1) % 3], tri[s, (i + 2) % 3]])
    # Re-index onto the hull's own vertices so that interior points are dropped.
    used = np.unique(tri)
    index = np.full(len(hull.points), -1)
    index[used] = np.arange(used.size)
    eq = hull.equations
    return Polytope(
        np.ascontiguousarray(hull.points[used]),
        index[tri],
        Planes(np.ascontiguousarray(eq[:, :3]), -eq[:, 3]),
        index[edges],
        np.column_stack([s, neighbours[s, i]]),
    )


def _bounds(planes: Planes, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per point (N,): the lowest and highest z of the vertical line through xy (N, 2)
    inside the polytope, and whether it meets the polytope at all."""
    n, d = planes.normals, planes.offsets
    down, up = n[:, 2] < -_VERTICAL, n[:, 2] > _VERTICAL
    side = ~(down | up)
    xy1 = np.column_stack([xy, np.ones(len(xy))])

    def bound(rows: np.ndarray, by: np.ndarray | float) -> np.ndarray:
        # Each facet's bound as a linear function of (x, y, 1): (d - n_x x - n_y y) / by.
        return (xy1 @ (np.column_stack([-n[rows, :2], d[rows]]) / by).T).reshape(len(xy), -1)

    low = bound(down, n[down, 2][:, None]).max(axis=1, initial=-np.inf)
    high = bound(up, n[up, 2][:, None]).min(axis=1, initial=np.inf)
    inside = (bound(side, 1.0) >= -_ON_M).all(axis=1)
    return low, high, inside & (low <= high + _ON_M)


def lower_surface(planes: Planes, xy: np.ndarray) -> np.ndarray:
    """Height [m] of the polytope's lowest point over each point xy (N, 2) [m] (N,); +inf
    where the vertical line misses the polytope."""
    low, _, meets = _bounds(planes, np.asarray(xy, float).reshape(-1, 2))
    return np.where(meets, low, np.inf)


def _crossings(p: np.ndarray, q: np.ndarray, axis: np.ndarray, start: np.ndarray, cell_m: float):
    """Points (K, 3) where segments p -> q (E, 3) cross the lines x_axis = start + k cell_m
    (integer k; `axis` (E,) 0 or 1 and `start` (E,) [m] per segment), ends included."""
    rows = np.arange(len(p))
    pa, qa = p[rows, axis], q[rows, axis]
    lo, hi = np.minimum(pa, qa), np.maximum(pa, qa)
    k0 = np.ceil((lo - start) / cell_m - 1e-12).astype(np.int64)
    k1 = np.floor((hi - start) / cell_m + 1e-12).astype(np.int64)
    count = np.where(hi > lo, np.maximum(k1 - k0 + 1, 0), 0)  # lines along an edge: skip
    edge = np.repeat(rows, count)
    k = k0[edge] + np.arange(edge.size) - np.repeat(np.cumsum(count) - count, count)
    t = (start[edge] + k * cell_m - pa[edge]) / (qa[edge] - pa[edge])
    return p[edge] + np.clip(t, 0.0, 1.0)[:, None] * (q[edge] - p[edge])


def _cells_holding(u: np.ndarray, grow: float) -> tuple[np.ndarray, np.ndarray]:
    """The first and last cell c whose interval [c - 1/2 - grow, c + 1/2 + grow] holds u
    (all in cells, grow < 1/2): at most two, equal unless u is near a boundary."""
    return (
        np.ceil(u - 0.5 - grow - 1e-9).astype(np.int64),
        np.floor(u + 0.5 + grow + 1e-9).astype(np.int64),
    )


def _lower_surface_on_lattices(
    poly: Polytope, origins: np.ndarray, step_m: float, shape: tuple[int, int]
) -> np.ndarray:
    """The polytope's lowest point over each point origins[s] + (i, j) * step_m of S
    lattices of one shape [m] (S, *shape), +inf where the vertical line misses it. Each
    facet facing down is the lower surface over its own projection, so each lattice point
    takes the plane of the facet it projects into, found by scanning the projected
    triangles row by row: one plane per point rather than the largest of all of them."""
    n, d = poly.planes.normals, poly.planes.offsets
    # Nearly vertical facets are left to their neighbours: extrapolated by even a rounding
    # error, their steep planes would be far off.
    down = np.flatnonzero(n[:, 2] < -_STEEP)
    tri = poly.vertices[poly.faces[down]][:, :, :2]  # (T, 3, 2)
    # Items: (triangle, lattice, row j) for the rows within the triangle's y range.
    t, lattice = (a.ravel() for a in np.meshgrid(np.arange(len(tri)), np.arange(len(origins))))
    x0, y0 = origins[lattice, 0], origins[lattice, 1]
    j0 = np.maximum(np.ceil((tri[t, :, 1].min(axis=1) - y0) / step_m - 1e-9), 0).astype(np.int64)
    j1 = np.minimum(np.floor((tri[t, :, 1].max(axis=1) - y0) / step_m + 1e-9), shape[1] - 1).astype(
        np.int64
    )
    rows = np.maximum(j1 - j0 + 1, 0)
    item = np.repeat(np.arange(len(t)), rows)
    j = j0[item] + np.arange(item.size) - np.repeat(np.cumsum(rows) - rows, rows)
    y = y0[item] + j * step_m
    # The triangle's x extent on the row: over its edges that span y (ends included).
    corner = tri[t[item]]  # (N, 3, 2)
    p, q = corner, corner[:, [1, 2, 0]]
    lo_y, hi_y = np.minimum(p[..., 1], q[..., 1]), np.maximum(p[..., 1], q[..., 1])
    spans = (lo_y <= y[:, None] + _ON_M) & (hi_y >= y[:, None] - _ON_M)
    dy = q[..., 1] - p[..., 1]
    flat_edge = np.abs(dy) < 1e-15
    frac = np.clip((y[:, None] - p[..., 1]) / np.where(flat_edge, 1.0, dy), 0.0, 1.0)
    x_at = p[..., 0] + frac * (q[..., 0] - p[..., 0])
    # An edge along the row contributes both its ends.
    x_lo = np.where(spans, np.where(flat_edge, np.minimum(p[..., 0], q[..., 0]), x_at), np.inf)
    x_hi = np.where(spans, np.where(flat_edge, np.maximum(p[..., 0], q[..., 0]), x_at), -np.inf)
    xo = x0[item]
    i0 = np.maximum(np.ceil((x_lo.min(axis=1) - _ON_M - xo) / step_m), 0).astype(np.int64)
    i1 = np.minimum(np.floor((x_hi.max(axis=1) + _ON_M - xo) / step_m), shape[0] - 1)
    cols = np.maximum(i1.astype(np.int64) - i0 + 1, 0)
    point = np.repeat(np.arange(item.size), cols)
    i = i0[point] + np.arange(point.size) - np.repeat(np.cumsum(cols) - cols, cols)
    f = down[t[item[point]]]
    x = xo[point] + i * step_m
    z = (d[f] - n[f, 0] * x - n[f, 1] * y[point]) / n[f, 2]
    out = np.full((len(origins), *shape), np.inf)
    flat = (lattice[item[point]] * shape[0] + i) * shape[1] + j[point]
    np.minimum.at(out.reshape(-1), flat, z)
    return out


def lowest_over_cells(
    poly: Polytope, centre_xy: tuple[float, float], cell_m: float, grow_m: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The polytope's lowest point over each cell it reaches, on the grid whose cell (a, b)
    is the square of side `cell_m` [m] centred at centre_xy + (a, b) * cell_m, each square
    grown by `grow_m` [m] (< cell_m / 2) on every side: cells a (P,), b (P,) int and
    heights [m] (P,). Growing the squares by g is growing the polytope sideways by g."""
    cx, cy = centre_xy
    g = grow_m / cell_m
    n, v = poly.planes.normals, poly.vertices
    down = n[:, 2] < -_VERTICAL
    # The lowest point over a cell is on the lower surface: only edges of facets facing
    # down can hold it (and the vertices; all are kept, there are few).
    lower = poly.edges[down[poly.edge_faces].any(axis=1)]
    p, q = v[lower[:, 0]], v[lower[:, 1]]
    # Edge crossings of the grown squares' sides: lines x (or y) = c - cell / 2 + s + k cell,
    # for both axes and both sides at once.
    families = [
        (axis, centre - cell_m / 2 + s)
        for axis, centre in ((0, cx), (1, cy))
        for s in sorted({-grow_m, grow_m})
    ]
    m = len(p)
    points = np.concatenate(
        [
            v,
            _crossings(
                np.tile(p, (len(families), 1)),
                np.tile(q, (len(families), 1)),
                np.repeat([f[0] for f in families], m),
                np.repeat([f[1] for f in families], m),
                cell_m,
            ),
        ]
    )
    a0 = _cells_holding((v[:, 0].min() - cx) / cell_m, g)[0]
    a1 = _cells_holding((v[:, 0].max() - cx) / cell_m, g)[1]
    b0 = _cells_holding((v[:, 1].min() - cy) / cell_m, g)[0]
    b1 = _cells_holding((v[:, 1].max() - cy) / cell_m, g)[1]
    shape = (a1 - a0 + 1, b1 - b0 + 1)

    # The grown squares' corners: cell (a, b)'s corner on side (sa, sb) (0 low, 1 high) is
    # lattice corner (a + sa, b + sb) moved out by g along each axis. Ungrown, one lattice
    # serves all four.
    shifts = sorted({-g, g})
    origins = np.array(
        [
            (cx + (a0 - 0.5 + sx) * cell_m, cy + (b0 - 0.5 + sy) * cell_m)
            for sx in shifts
            for sy in shifts
        ]
    )
    corner_z = _lower_surface_on_lattices(poly, origins, cell_m, (shape[0] + 1, shape[1] + 1))
    lowest = np.full(shape, np.inf)
    for sa in (0, 1):
        for sb in (0, 1):
            # Lattice (sa, sb) when grown; the one lattice otherwise.
            z = corner_z[min(sa, len(shifts) - 1) * len(shifts) + min(sb, len(shifts) - 1)]
            np.minimum(lowest, z[sa : sa + shape[0], sb : sb + shape[1]], out=lowest)

    # Vertices and edge crossings: into every cell whose grown square holds them.
    ua = _cells_holding((points[:, 0] - cx) / cell_m, g)
    ub = _cells_holding((points[:, 1] - cy) / cell_m, g)
    flat = np.concatenate([(ia - a0) * shape[1] + (ib - b0) for ia in ua for ib in ub])
    np.minimum.at(lowest.reshape(-1), flat, np.tile(points[:, 2], 4))  # a view of `lowest`
    a, b = np.nonzero(np.isfinite(lowest))
    return a + a0, b + b0, lowest[a, b]
