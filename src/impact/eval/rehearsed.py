"""A plan rehearsed among the perceived shapes before it runs (`impact_rehearse`).

The A*'s plan runs first in `sim.rehearsal`'s world, built from the fused voxels alone. When
the gripper reaches the target there and no high-cost object moves, the plan stands. Else
the pushable objects that ended away from where the plan put them (dragged along by a
Move, or pushed somewhere else than d = D cos(φ)^γ says), or failing those the ones the
gripper touched, become fixed obstacles, and the A* plans again: at most `MAX_REHEARSALS`
rehearsals. When no rehearsed plan passes, the first plan runs, as IMPACT would run it.
"""

from __future__ import annotations

import dataclasses
import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from impact.perception.fusion import TABLE, LabelledVoxels
from impact.planning.protocol import Planner
from impact.planning.types import PlanProblem, PlanResult, Push
from impact.sim.config import SimConfig
from impact.sim.rehearsal import PerceivedHull, RehearsalVerdict, rehearse
from impact.sim.world import as_waypoints

MAX_REHEARSALS = 3


@dataclass(frozen=True)
class Rehearsed:
    """The plan to run, the seconds spent rehearsing and re-planning, and what was seen."""

    plan: PlanResult
    seconds: float
    notes: tuple[str, ...]


SIDE_CELLS = 0.45  # a hull reaches this many cells beside its outer voxel centres


def perceived_hulls(voxels: LabelledVoxels) -> tuple[PerceivedHull, ...]:
    """Every seen object as the convex hull of its voxels: ±`SIDE_CELLS` of a cell beside
    each voxel centre (objects in neighbouring cells do not overlap), ±half a cell up and
    down; an object whose lowest voxel is in the first layer above the table's stands on
    it and reaches down to z = 0, one resting on another keeps its own bottom. Objects no
    camera saw, and slivers without volume, have none."""
    g = voxels.grid
    h, v = SIDE_CELLS * g.cell_m, 0.5 * g.cell_m
    corners = np.array([(a * h, b * h, c * v) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
    table_top = g.origin[2] + 2 * g.cell_m  # the table's voxel layer and the one above it
    out = []
    for k, name in enumerate(voxels.names):
        if name == TABLE or name in voxels.missing:
            continue
        idx = np.argwhere(voxels.labels == k)
        if len(idx) == 0:
            continue
        centres = np.asarray(g.origin) + (idx + 0.5) * g.cell_m
        pts = (centres[:, None, :] + corners[None, :, :]).reshape(-1, 3)
        if pts[:, 2].min() <= table_top:
            floor = pts.copy()
            floor[:, 2] = 0.0
            pts = np.concatenate([np.maximum(pts, [-np.inf, -np.inf, 0.0]), floor])
        pts = np.unique(np.round(pts, 6), axis=0)
        try:
            hull = ConvexHull(pts)
        except QhullError:  # a flat sliver: no volume to push
            continue
        vertices = pts[hull.vertices]
        out.append(PerceivedHull(name, vertices, float(hull.volume), _centroid(pts, hull)))
    return tuple(out)


def _centroid(pts: np.ndarray, hull: ConvexHull) -> np.ndarray:
    """The volume centroid (3,) [m] of a convex hull: tetrahedra from an inner point."""
    inner = pts[hull.vertices].mean(axis=0)
    tri = pts[hull.simplices]  # (F, 3, 3)
    vol = np.abs(
        np.einsum("ij,ij->i", tri[:, 0] - inner, np.cross(tri[:, 1] - inner, tri[:, 2] - inner))
    )
    cent = (inner + tri.sum(axis=1)) / 4.0
    return (cent * vol[:, None]).sum(axis=0) / vol.sum()


def predicted_displacements(plan: PlanResult) -> dict[str, tuple[float, float]]:
    """Per pushed object, the sum of the plan's push displacements (x, y) [m]."""
    out: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])
    for p in plan.primitives:
        if isinstance(p, Push):
            out[p.object][0] += p.displacement[0]
            out[p.object][1] += p.displacement[1]
    return {k: (v[0], v[1]) for k, v in out.items()}


def rehearsed_plan(
    problem: PlanProblem,
    plan: PlanResult,
    planner: Planner,
    voxels: LabelledVoxels,
    sim: SimConfig,
    rng: np.random.Generator,
) -> Rehearsed:
    """Rehearse `plan` (found) and re-plan around what it disturbed; see the module doc."""
    t0 = time.perf_counter()
    maps = problem.maps
    hulls = perceived_hulls(voxels)
    guarded = maps.high_cost_objects
    start = (problem.start.x, problem.start.y, problem.motion.approach_height_m, problem.start.yaw)
    notes: list[str] = []
    if maps.target not in {h.name for h in hulls}:
        note = "no rehearsal: the target has no perceived shape; ran the plan"
        return Rehearsed(plan, time.perf_counter() - t0, (note,))
    avoid: set[str] = set(problem.avoid)
    low = set(maps.low_cost_objects)
    current = plan
    for k in range(MAX_REHEARSALS):
        rollout = rehearse(hulls, as_waypoints(current.waypoints), start, maps.target, sim)
        verdict = RehearsalVerdict.of(rollout, predicted_displacements(current), guarded)
        if verdict.passed:
            if k:
                notes.append(f"rehearsal {k + 1} passed, avoiding {', '.join(sorted(avoid))}")
            return Rehearsed(current, time.perf_counter() - t0, tuple(notes))
        culprits = (set(verdict.strayed) & low) - avoid
        if not culprits:
            seconds = rollout.contact_seconds()
            culprits = {n for n in low if seconds.get(n, 0.0) > 0} - avoid
        notes.append(_why(k + 1, verdict, culprits))
        if not culprits or k + 1 == MAX_REHEARSALS:
            break
        avoid |= culprits
        again = planner.plan(dataclasses.replace(problem, avoid=frozenset(avoid)), rng)
        if not again.found:
            notes.append(f"no plan avoiding {', '.join(sorted(avoid))}: {again.message}")
            break
        current = again
    notes.append("no rehearsed plan passed; ran the first plan")
    return Rehearsed(plan, time.perf_counter() - t0, tuple(notes))


def _why(k: int, v: RehearsalVerdict, culprits: set[str]) -> str:
    parts = [] if v.reached else [f"ended {v.end.value}"]
    parts += [f"'{n}' moved {m * 100:.1f} cm" for n, m in sorted(v.moved_guarded.items())]
    parts += [f"'{n}' {m * 100:.1f} cm off" for n, m in sorted(v.strayed.items())]
    then = f"; avoiding {', '.join(sorted(culprits))}" if culprits else ""
    return f"rehearsal {k} failed: {', '.join(parts) or 'no reason'}{then}"
