"""Procedural geometry for the asset library: revolved solids and shells, boxes, lofts, compounds.

Every collision part is a closed convex mesh (PyBullet uses the convex hull of each collision
mesh, so a non-convex shape must be split into convex parts before it reaches the simulator).
All lengths are metres; the upright axis is +z.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

SECTIONS = 32  # angular resolution of revolved visuals and solid collision parts
WALL_SECTORS = 16  # convex wedges around the axis of a revolved container wall
_SECTOR_ARC_POINTS = 3  # points per wedge arc (the chord sag at 16 sectors is ~2% of r)
# The convex parts written for the simulator are simplified (`simplified_part`): a subset of
# each hull's vertices, at most MAX_PART_VERTICES, within HULL_TOLERANCE_M of the full hull.
# Fewer vertices make Bullet's collision tests cheaper (the 21 cm ball: 544 -> 263 vertices).
MAX_PART_VERTICES = 300
HULL_TOLERANCE_M = 0.002  # metres: largest distance of a dropped hull vertex from the kept hull


@dataclass(frozen=True, eq=False)
class Geometry:
    """One asset's meshes in its own frame: visual parts and convex collision parts, metres."""

    visual: tuple[trimesh.Trimesh, ...]
    collision: tuple[trimesh.Trimesh, ...]
    density: tuple[float, ...]  # relative density of each collision part (1 = uniform)

    def transformed(self, matrix: np.ndarray) -> Geometry:
        """The same geometry under a 4x4 affine transform (convexity is preserved)."""
        move = [m.copy().apply_transform(matrix) for m in (*self.visual, *self.collision)]
        n = len(self.visual)
        return Geometry(tuple(move[:n]), tuple(move[n:]), self.density)

    def collision_bounds(self) -> np.ndarray:
        """(2, 3) axis-aligned bounds of all collision parts, metres."""
        points = np.vstack([m.vertices for m in self.collision])
        return np.array([points.min(axis=0), points.max(axis=0)])


def compound(*parts: Geometry) -> Geometry:
    """One rigid geometry from several: visuals and collision parts are concatenated."""
    return Geometry(
        tuple(m for p in parts for m in p.visual),
        tuple(m for p in parts for m in p.collision),
        tuple(d for p in parts for d in p.density),
    )


def with_density(geometry: Geometry, density: float) -> Geometry:
    """The geometry with every collision part at this relative density."""
    return Geometry(geometry.visual, geometry.collision, (density,) * len(geometry.collision))


def convex_part(points: np.ndarray) -> trimesh.Trimesh:
    """The convex hull of (N, 3) points as a closed, outward-oriented mesh, metres."""
    hull = trimesh.convex.convex_hull(np.asarray(points, dtype=float))
    if not hull.is_volume or hull.volume <= 0.0:
        raise ValueError(f"degenerate convex part from {len(points)} points")
    return hull


def hull_deviation(original: trimesh.Trimesh, simplified: trimesh.Trimesh) -> float:
    """Largest distance [m] of an `original` hull vertex from the `simplified` hull.

    For a simplified hull inside the original (its vertices a subset) this is their Hausdorff
    distance: the distance to a convex body is convex, so its maximum is at a vertex.
    """
    return float(_gaps(np.asarray(original.vertices), simplified).max())


_SEED_DIRECTIONS = np.array(
    [d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(d)]
)  # 26 directions: the first kept vertices are the part's extremes along them


def simplified_part(
    part: trimesh.Trimesh,
    max_vertices: int = MAX_PART_VERTICES,
    tolerance_m: float = HULL_TOLERANCE_M,
) -> trimesh.Trimesh:
    """A convex part with fewer vertices: a subset of its hull's, within `tolerance_m` of it.

    Greedy insertion (as in quickhull): start from the extremes along 26 directions and the
    flat bottom the part stands on, then keep adding the vertex farthest from the kept hull
    until every vertex is within `tolerance_m`. The axis-aligned bounds and the bottom face
    are kept exactly. Returns `part` itself if that needs more than `max_vertices`.
    """
    points = np.asarray(part.vertices)
    kept = set(np.argmax(points @ _SEED_DIRECTIONS.T, axis=0).tolist())
    bottom = np.flatnonzero(points[:, 2] <= points[:, 2].min() + 1e-9)
    spread = np.ptp(points[bottom, :2], axis=0).max()
    if spread > tolerance_m:  # a real face, not a pole: it is what the part rests on
        kept.update(bottom.tolist())
    order = sorted(kept)
    while len(order) <= max_vertices:
        if len(order) == len(points):
            return part
        hull = convex_part(points[order])
        gaps = _plane_gaps(points, hull)
        if gaps.max() <= tolerance_m:  # the exact distance can exceed the plane distance
            gaps = _gaps(points, hull)
            if gaps.max() <= tolerance_m:
                return hull
        order.append(int(np.argmax(gaps)))
    return part


def _plane_gaps(points: np.ndarray, hull: trimesh.Trimesh) -> np.ndarray:
    """(N,) largest height [m] of each point above the hull's face planes, 0 inside: a lower
    bound of its distance from the hull."""
    offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])
    return np.maximum((points @ hull.face_normals.T - offsets).max(axis=1), 0.0)


def _gaps(points: np.ndarray, hull: trimesh.Trimesh) -> np.ndarray:
    """(N,) distance [m] of each point from a convex hull, 0 inside it."""
    gaps = _plane_gaps(points, hull)
    outside = np.flatnonzero(gaps > 0.0)
    triangles = np.asarray(hull.triangles)
    pairs_p = np.repeat(points[outside], len(triangles), axis=0)
    pairs_t = np.tile(triangles, (len(outside), 1, 1))
    closest = trimesh.triangles.closest_point(pairs_t, pairs_p)
    distance = np.linalg.norm(closest - pairs_p, axis=1).reshape(len(outside), len(triangles))
    gaps[outside] = distance.min(axis=1)
    return gaps


def _convex(points: np.ndarray) -> Geometry:
    part = convex_part(points)
    return Geometry((part,), (part,), (1.0,))


def box(
    extents: Sequence[float], center: Sequence[float] = (0, 0, 0), yaw: float = 0.0
) -> Geometry:
    """A box of (x, y, z) extents centred at `center`, turned by `yaw` radians about +z."""
    half = np.asarray(extents, dtype=float) / 2.0
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return _convex(corners @ rot.T + np.asarray(center, dtype=float))


def loft(sections: Iterable[tuple[np.ndarray, float]]) -> Geometry:
    """The convex hull of planar (K, 2) outlines placed at heights z: one convex part, metres."""
    points = [np.column_stack([xy, np.full(len(xy), z)]) for xy, z in sections]
    return _convex(np.vstack(points))


def rounded_rect(width: float, depth: float, radius: float, arc_points: int = 6) -> np.ndarray:
    """(K, 2) counter-clockwise outline of a width x depth rectangle with rounded corners."""
    hx, hy = width / 2.0 - radius, depth / 2.0 - radius
    outline = []
    for cx, cy, start in ((hx, hy, 0.0), (-hx, hy, 90.0), (-hx, -hy, 180.0), (hx, -hy, 270.0)):
        angles = np.radians(np.linspace(start, start + 90.0, arc_points))
        corner = np.column_stack([np.cos(angles), np.sin(angles)]) * radius
        outline.append(corner + np.array([cx, cy]))
    return np.vstack(outline)


def _ring(r: float, z: float, a0: float, a1: float, n: int) -> np.ndarray:
    angles = np.linspace(a0, a1, n)
    return np.column_stack([r * np.cos(angles), r * np.sin(angles), np.full(n, z)])


def _revolved_hull(profile: np.ndarray, sections: int = SECTIONS) -> trimesh.Trimesh:
    angles = (0.0, 2.0 * np.pi * (sections - 1) / sections)
    return convex_part(np.vstack([_ring(r, z, *angles, sections) for r, z in profile]))


def revolve_visual(profile: Sequence[tuple[float, float]]) -> trimesh.Trimesh:
    """A closed surface of revolution about +z from an (r, z) outline starting and ending at r=0."""
    return trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=SECTIONS)


def concave_runs(profile: np.ndarray) -> list[np.ndarray]:
    """Split an (r, z) outline (z non-decreasing) where r(z) stops being concave.

    On each returned run r(z) is concave, so the run's solid of revolution is convex.
    """
    cuts = [0]
    steps = np.diff(profile[:, ::-1], axis=0)  # (dz, dr) of each segment
    for i in range(1, len(profile) - 1):
        (dz1, dr1), (dz2, dr2) = steps[i - 1], steps[i]
        # A left turn in the (z, r) plane is a convex kink of r(z): the solid is concave there.
        if dz1 * dr2 - dr1 * dz2 > 1e-12:
            cuts.append(i)
    cuts.append(len(profile) - 1)
    return [profile[a : b + 1] for a, b in itertools.pairwise(cuts)]


def revolved_solid(profile: Sequence[tuple[float, float]]) -> Geometry:
    """A solid of revolution from its outer (r, z) outline, split into convex slabs.

    The outline runs bottom to top with r > 0 (the flat ends close it); metres.
    """
    outline = np.asarray(profile, dtype=float)
    if np.any(np.diff(outline[:, 1]) < 0) or np.any(outline[:, 0] < 0):
        raise ValueError("a revolved outline needs z non-decreasing and r >= 0")
    parts = tuple(_revolved_hull(run) for run in concave_runs(outline))
    closed = [(0.0, outline[0, 1]), *map(tuple, outline), (0.0, outline[-1, 1])]
    return Geometry((revolve_visual(closed),), parts, (1.0,) * len(parts))


def revolved_shell(
    outer: Sequence[tuple[float, float]],
    inner: Sequence[tuple[float, float]],
    sectors: int = WALL_SECTORS,
) -> Geometry:
    """An open-topped container of revolution: a convex base plus convex wall wedges.

    `outer` is the outside (r, z) outline from the bottom (z = 0) to the rim, `inner` the
    cavity outline from its floor (r_floor, z_floor) up to the rim at the same height; each
    inner segment becomes a band of `sectors` wedges, so the cavity stays open. Metres.
    """
    out, inn = np.asarray(outer, dtype=float), np.asarray(inner, dtype=float)
    outer_at = np.interp(inn[:, 1], out[:, 1], out[:, 0])
    if abs(out[-1, 1] - inn[-1, 1]) > 1e-9 or np.any(inn[:, 0] >= outer_at):
        raise ValueError("the cavity must lie inside the outer outline and end at the rim height")
    z_floor = inn[0, 1]
    below = out[out[:, 1] < z_floor]
    base_outline = np.vstack([below, [[np.interp(z_floor, out[:, 1], out[:, 0]), z_floor]]])
    parts = [_revolved_hull(run) for run in concave_runs(base_outline)]
    step = 2.0 * np.pi / sectors
    for ((ri0, z0), (ri1, z1)), (ro0, ro1) in zip(
        itertools.pairwise(inn), itertools.pairwise(outer_at), strict=True
    ):
        for k in range(sectors):
            a = (k * step, (k + 1) * step, _SECTOR_ARC_POINTS)
            rings = [_ring(ri0, z0, *a), _ring(ro0, z0, *a), _ring(ri1, z1, *a), _ring(ro1, z1, *a)]
            parts.append(convex_part(np.vstack(rings)))
    closed = [(0.0, out[0, 1]), *map(tuple, out), *map(tuple, inn[::-1]), (0.0, z_floor)]
    return Geometry((revolve_visual(closed),), tuple(parts), (1.0,) * len(parts))


def ellipsoid(
    radii: Sequence[float], center: Sequence[float] = (0, 0, 0), flat: float = 0.0
) -> Geometry:
    """An ellipsoid with (a, b, c) radii at `center`, its bottom cut flat `flat` metres up."""
    a, b, c = radii
    t = np.linspace(-np.pi / 2.0, np.pi / 2.0, 17)
    z = np.sin(t)
    z[0] = -1.0 + min(flat / c, 1.0)
    z = np.unique(np.clip(z, z[0], 1.0))
    unit = [(float(np.sqrt(max(0.0, 1.0 - zi * zi))), float(zi)) for zi in z]
    unit = [(max(r, 1e-4), zi) for r, zi in unit]  # the poles stay a small flat disc
    solid = revolved_solid(unit)
    matrix = np.diag([a, b, c, 1.0])
    matrix[:3, 3] = center
    return solid.transformed(matrix)


def fit_to_size(geometry: Geometry, size: Sequence[float]) -> Geometry:
    """Scale and move geometry so its collision bounds are `size` (x, y, z), centred in x-y, z >= 0.

    The result follows the object-frame convention: the footprint's bounding box is centred on
    the origin and the lowest point sits at z = 0.
    """
    lo, hi = geometry.collision_bounds()
    scale = np.asarray(size, dtype=float) / (hi - lo)
    matrix = np.diag([*scale, 1.0])
    matrix[:3, 3] = -scale * np.array([(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]])
    return geometry.transformed(matrix)


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body properties: mass kg, COM (3,) m, inertia (3, 3) kg m^2 about the COM."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def mass_properties(geometry: Geometry, mass: float) -> MassProperties:
    """Mass properties of the collision parts, each at its relative density, scaled to `mass` kg."""
    masses, coms, inertias = [], [], []
    for part, density in zip(geometry.collision, geometry.density, strict=True):
        props = trimesh.triangles.mass_properties(part.triangles, density=density)
        masses.append(props.mass)
        coms.append(np.asarray(props.center_mass))
        inertias.append(np.asarray(props.inertia))
    m = np.asarray(masses)
    com = (m[:, None] * np.asarray(coms)).sum(axis=0) / m.sum()
    inertia = np.zeros((3, 3))
    for mi, ci, ii in zip(m, coms, inertias, strict=True):
        d = ci - com
        inertia += ii + mi * (d @ d * np.eye(3) - np.outer(d, d))  # parallel-axis theorem
    factor = mass / m.sum()
    return MassProperties(mass, com, inertia * factor)


def footprint(geometry: Geometry) -> np.ndarray:
    """(K, 2) counter-clockwise convex hull of the collision parts projected on x-y, metres."""
    xy = np.vstack([m.vertices[:, :2] for m in geometry.collision])
    hull = ConvexHull(xy)
    ring = xy[hull.vertices]  # scipy orders 2-D hull vertices counter-clockwise
    start = int(np.lexsort((ring[:, 1], ring[:, 0]))[0])
    return np.roll(ring, -start, axis=0)


def read_obj_objects(path: Path) -> list[trimesh.Trimesh]:
    """The meshes of each `o`/`g` object in a Wavefront OBJ file (positions and faces only)."""
    vertices: list[list[float]] = []
    groups: list[list[list[int]]] = []
    for line in path.read_text().splitlines():
        head, _, rest = line.partition(" ")
        if head == "v":
            vertices.append([float(x) for x in rest.split()[:3]])
        elif head in ("o", "g"):
            groups.append([])
        elif head == "f":
            if not groups:
                groups.append([])
            idx = [int(tok.split("/")[0]) for tok in rest.split()]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            groups[-1].extend([idx[0], idx[j], idx[j + 1]] for j in range(1, len(idx) - 1))
    points = np.asarray(vertices)
    meshes = []
    for faces in filter(None, groups):
        f = np.asarray(faces)
        used, inverse = np.unique(f, return_inverse=True)
        meshes.append(trimesh.Trimesh(points[used], inverse.reshape(f.shape), process=False))
    if not meshes:
        raise ValueError(f"no faces in {path}")
    return meshes


# Procedural catalogue geometry: one recipe per asset key, metres, near the real size;
# `fit_to_size` then maps each onto its spec's exact bounding box: these fix proportions.


def _mass_shares(parts: Sequence[Geometry], shares: Sequence[float]) -> Geometry:
    """A compound whose sub-geometries carry the given fractions of the total mass."""
    weighted = [
        with_density(p, s / sum(m.volume for m in p.collision))
        for p, s in zip(parts, shares, strict=True)
    ]
    return compound(*weighted)


def _wine_glass() -> Geometry:
    foot = revolved_solid([(0.0375, 0.0), (0.0375, 0.004), (0.005, 0.010)])
    stem = revolved_solid([(0.005, 0.010), (0.0045, 0.090)])
    outside = [(0.0045, 0.090), (0.012, 0.097), (0.028, 0.112), (0.037, 0.130), (0.040, 0.152),
               (0.039, 0.175), (0.036, 0.195), (0.034, 0.210)]  # fmt: skip
    inside = [(0.003, 0.100), (0.026, 0.114), (0.0375, 0.152), (0.0365, 0.175), (0.0335, 0.195),
              (0.0318, 0.210)]  # fmt: skip
    solid = revolved_solid(outside)  # the bowl collides solid: walls this thin would tunnel
    shown = revolved_shell(outside, inside, sectors=4).visual
    bowl = Geometry(shown, solid.collision, solid.density)
    return _mass_shares([foot, stem, bowl], [0.30, 0.15, 0.55])


_BOWL_OUTER = [(0.036, 0.0), (0.040, 0.004), (0.055, 0.012), (0.068, 0.024), (0.076, 0.038),
               (0.0795, 0.053)]  # fmt: skip
_BOWL_INNER = [(0.038, 0.008), (0.054, 0.020), (0.066, 0.034), (0.0730, 0.053)]
_BOWL_NEST = 0.012  # rise of each nested bowl in a stack


def _bowl_stack() -> Geometry:
    top = 2 * _BOWL_NEST
    outer = [*_BOWL_OUTER, (0.0795, 0.053 + top)]
    inner = [(r, z + top) for r, z in _BOWL_INNER]
    body = revolved_shell(outer, inner)
    shells = [revolved_shell(_BOWL_OUTER, _BOWL_INNER).visual[0] for _ in range(3)]
    visual = tuple(m.apply_translation([0.0, 0.0, i * _BOWL_NEST]) for i, m in enumerate(shells))
    return Geometry(visual, body.collision, body.density)


def _pitcher() -> Geometry:
    body = revolved_shell(
        [(0.058, 0.0), (0.062, 0.004), (0.065, 0.080), (0.065, 0.160), (0.062, 0.220)],
        [(0.057, 0.008), (0.059, 0.080), (0.059, 0.160), (0.056, 0.220)],
    )
    handle = compound(
        box((0.043, 0.018, 0.015), (0.0835, 0.0, 0.1775)),
        box((0.043, 0.018, 0.015), (0.0835, 0.0, 0.0575)),
        box((0.013, 0.018, 0.105), (0.0985, 0.0, 0.1175)),
    )
    return compound(body, handle)


def _spray_bottle() -> Geometry:
    body = revolved_solid(
        [(0.036, 0.0), (0.0375, 0.004), (0.0375, 0.150), (0.030, 0.165), (0.016, 0.175),
         (0.016, 0.185)]
    )  # fmt: skip
    head = box((0.072, 0.032, 0.040), (0.014, 0.0, 0.205))
    trigger = box((0.012, 0.016, 0.030), (0.042, 0.0, 0.170))
    return compound(body, with_density(compound(head, trigger), 0.3))


def _power_drill() -> Geometry:
    battery = with_density(box((0.100, 0.075, 0.055), (0.0, 0.0, 0.0275)), 2.0)
    grip_top = rounded_rect(0.042, 0.036, 0.012) + np.array([0.012, 0.0])  # leans forward
    grip = loft([(rounded_rect(0.045, 0.040, 0.012), 0.055), (grip_top, 0.160)])
    along_x = trimesh.transformations.rotation_matrix(np.pi / 2.0, [0.0, 1.0, 0.0])
    barrel = revolved_solid([(0.032, -0.055), (0.032, 0.085), (0.024, 0.100)]).transformed(along_x)
    chuck = revolved_solid([(0.018, 0.100), (0.018, 0.130), (0.012, 0.145)]).transformed(along_x)
    lift = trimesh.transformations.translation_matrix([0.0, 0.0, 0.185])
    return compound(battery, grip, barrel.transformed(lift), chuck.transformed(lift))


def _book_stack() -> Geometry:
    return compound(
        box((0.240, 0.170, 0.030), (0.0, 0.0, 0.015)),
        box((0.225, 0.160, 0.025), (0.004, -0.003, 0.0425), yaw=np.radians(4.0)),
        box((0.200, 0.145, 0.035), (-0.006, 0.004, 0.0725), yaw=np.radians(-3.0)),
    )


def _plush_toy() -> Geometry:
    return compound(
        ellipsoid((0.045, 0.040, 0.050), (0.0, 0.0, 0.050), flat=0.010),
        ellipsoid((0.035, 0.035, 0.035), (0.0, 0.0, 0.125)),
        ellipsoid((0.012, 0.012, 0.012), (0.0, 0.026, 0.155)),
        ellipsoid((0.012, 0.012, 0.012), (0.0, -0.026, 0.155)),
    )


def _paper_cup() -> Geometry:
    """A solid frustum to collide with (paper is too thin for a wall), an open cup to render."""
    outer = [(0.0275, 0.0), (0.0405, 0.095)]
    solid = revolved_solid(outer)
    shown = revolved_shell(outer, [(0.0262, 0.002), (0.0393, 0.095)], sectors=4)
    return Geometry(shown.visual, solid.collision, solid.density)


def _ball(radius: float, flat_radius: float) -> Geometry:
    depth = radius - np.sqrt(radius**2 - flat_radius**2)
    return ellipsoid((radius, radius, radius), (0.0, 0.0, radius), flat=depth)


def _chips_bag() -> Geometry:
    edge, full = rounded_rect(0.120, 0.190, 0.015), rounded_rect(0.150, 0.220, 0.015)
    return loft([(edge, 0.0), (full, 0.025), (edge, 0.050)])


def _mustard_bottle() -> Geometry:
    oval = rounded_rect(0.085, 0.050, 0.024)
    body = loft([(oval * 0.96, 0.0), (oval, 0.006), (oval, 0.135), (oval * [0.55, 0.6], 0.150)])
    cap = revolved_solid([(0.014, 0.150), (0.014, 0.165), (0.004, 0.175)])
    return compound(body, cap)


PROCEDURAL = {  # asset key -> geometry recipe (pybullet_data models live in assets.py)
    "wine_glass": _wine_glass,
    "glass_bottle": lambda: revolved_solid(
        [
            (0.036, 0.0),
            (0.038, 0.004),
            (0.038, 0.190),
            (0.036, 0.205),
            (0.028, 0.225),
            (0.016, 0.245),
            (0.0135, 0.260),
            (0.0135, 0.290),
            (0.015, 0.292),
            (0.015, 0.300),
        ]
    ),
    "vase": lambda: revolved_solid(
        [
            (0.040, 0.0),
            (0.048, 0.020),
            (0.058, 0.070),
            (0.060, 0.100),
            (0.055, 0.140),
            (0.040, 0.180),
            (0.026, 0.200),
            (0.024, 0.215),
            (0.030, 0.235),
            (0.032, 0.240),
        ]
    ),
    "bowl": lambda: revolved_shell(_BOWL_OUTER, _BOWL_INNER),
    "bowl_stack": _bowl_stack,
    "plate": lambda: revolved_shell(
        [(0.085, 0.0), (0.088, 0.006), (0.110, 0.014), (0.125, 0.021), (0.129, 0.024)],
        [(0.082, 0.007), (0.100, 0.016), (0.118, 0.024)],
    ),
    "paper_cup": _paper_cup,
    "sugar_box": lambda: box((0.038, 0.089, 0.175), (0.0, 0.0, 0.0875)),
    "cereal_box": lambda: box((0.070, 0.190, 0.280), (0.0, 0.0, 0.140)),
    "pudding_box": lambda: box((0.110, 0.089, 0.035), (0.0, 0.0, 0.0175)),
    "soup_can": lambda: revolved_solid(
        [(0.031, 0.0), (0.033, 0.003), (0.033, 0.098), (0.031, 0.101)]
    ),
    "matcha_can": lambda: revolved_solid(
        [(0.034, 0.0), (0.035, 0.002), (0.035, 0.063), (0.036, 0.064), (0.036, 0.085)]
    ),
    "spice_jar": lambda: revolved_solid(
        [
            (0.0215, 0.0),
            (0.0225, 0.003),
            (0.0225, 0.080),
            (0.019, 0.085),
            (0.0205, 0.086),
            (0.0205, 0.105),
        ]
    ),
    "glue_bottle": lambda: revolved_solid(
        [
            (0.020, 0.0),
            (0.021, 0.003),
            (0.021, 0.095),
            (0.016, 0.105),
            (0.011, 0.108),
            (0.0125, 0.109),
            (0.0125, 0.122),
            (0.005, 0.135),
            (0.0025, 0.145),
        ]
    ),
    "mustard_bottle": _mustard_bottle,
    "ranch_bottle": lambda: revolved_solid(
        [
            (0.031, 0.0),
            (0.0325, 0.004),
            (0.0325, 0.125),
            (0.028, 0.145),
            (0.018, 0.160),
            (0.016, 0.165),
            (0.0185, 0.166),
            (0.0185, 0.195),
            (0.016, 0.200),
        ]
    ),
    "soda_bottle": lambda: revolved_solid(
        [
            (0.029, 0.0),
            (0.0325, 0.008),
            (0.0325, 0.115),
            (0.029, 0.135),
            (0.019, 0.160),
            (0.0125, 0.175),
            (0.0125, 0.180),
            (0.0145, 0.181),
            (0.0145, 0.205),
        ]
    ),
    "spray_bottle": _spray_bottle,
    "pitcher": _pitcher,
    "power_drill": _power_drill,
    "wood_blocks": lambda: compound(
        box((0.05, 0.05, 0.05), (-0.025, 0.0, 0.025)),
        box((0.05, 0.05, 0.05), (0.025, 0.0, 0.025)),
        box((0.05, 0.05, 0.05), (0.0, 0.010, 0.075)),
    ),
    "plush_toy": _plush_toy,
    "foam_block": lambda: box((0.100, 0.100, 0.050), (0.0, 0.0, 0.025)),
    "sponge": lambda: box((0.072, 0.114, 0.014), (0.0, 0.0, 0.007)),
    "chips_bag": _chips_bag,
    "book_stack": _book_stack,
    "pickleball": lambda: _ball(0.037, 0.006),
    "volleyball": lambda: _ball(0.105, 0.010),
    "cardboard_box": lambda: box((0.250, 0.180, 0.120), (0.0, 0.0, 0.060)),
}
